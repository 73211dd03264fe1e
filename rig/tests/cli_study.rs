//! `xytune study`, run as a user would: one process, two jobs and three shards merge to the
//! same bytes; a killed run resumes without duplicates; hostile study files and arguments
//! exit 2 naming the problem.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod cli;
use cli::xytune;

/// `name` in the scratch directory, removed if a file of that name is there.
fn tmp(name: &str) -> PathBuf {
    let p = cli::tmp(name);
    let _ = std::fs::remove_file(&p);
    p
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf8")
}

/// Preset `name` with runs of `duration` seconds, written to a file.
fn study_file(name: &str, duration: f64, file: &str) -> PathBuf {
    let (code, json, err) = xytune(&["study", "preset", name]);
    assert_eq!(code, 0, "{err}");
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["base"]["duration"] = serde_json::json!(duration);
    let path = tmp(file);
    std::fs::write(&path, v.to_string()).unwrap();
    path
}

fn merged(files: &[&Path], flag: &str) -> String {
    let mut args = vec!["study", "merge"];
    args.extend(files.iter().map(|f| s(f)));
    if !flag.is_empty() {
        args.push(flag);
    }
    let (code, out, err) = xytune(&args);
    assert_eq!(code, 0, "{err}");
    out
}

#[test]
fn one_process_two_jobs_and_three_shards_merge_to_the_same_bytes() {
    let study = study_file("reproduction-c1-sweep", 0.4, "sweep.json");
    let one = tmp("one.jsonl");
    let (code, _, err) = xytune(&["study", "run", s(&study), "--jobs", "1", "--out", s(&one)]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("80 runs of shard 0/1 made"), "{err}");
    let two = tmp("two.jsonl");
    let (code, _, err) = xytune(&["study", "run", s(&study), "--jobs", "2", "--out", s(&two)]);
    assert_eq!(code, 0, "{err}");
    let shards: Vec<PathBuf> = (0..3)
        .map(|k| {
            let out = tmp(&format!("shard{k}.jsonl"));
            let shard = format!("{k}/3");
            let (code, _, err) = xytune(&[
                "study",
                "run",
                s(&study),
                "--shard",
                &shard,
                "--out",
                s(&out),
            ]);
            assert_eq!(code, 0, "{err}");
            out
        })
        .collect();
    let shard_refs: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
    for flag in ["", "--json", "--csv"] {
        let a = merged(&[&one], flag);
        assert_eq!(a, merged(&[&two], flag), "two jobs, {flag}");
        assert_eq!(a, merged(&shard_refs, flag), "three shards, {flag}");
    }
    let summary: serde_json::Value = serde_json::from_str(&merged(&[&one], "--json")).unwrap();
    assert_eq!(summary["runs"], 80);
    assert_eq!(summary["groups"].as_array().unwrap().len(), 5 * 2 * 2);
    let token = summary["groups"][0]["worst_token"].as_str().unwrap();
    let (code, _, err) = xytune(&["sim", "--scenario", token]);
    assert_eq!(code, 0, "the worst run's token is a scenario: {err}");
    // A shard alone is part of the study.
    let part: serde_json::Value =
        serde_json::from_str(&merged(&shard_refs[..1], "--json")).unwrap();
    assert_eq!(part["runs"], 27);
    assert_eq!(part["of"], 80);
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count())
}

#[test]
fn a_killed_run_resumes_without_duplicates_and_gives_the_same_summary() {
    let study = study_file("robustness-mass-friction", 1.0, "robust.json");
    let whole = tmp("whole.jsonl");
    let (code, _, err) = xytune(&["study", "run", s(&study), "--jobs", "2", "--out", s(&whole)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(lines(&whole), 801);

    let cut = tmp("cut.jsonl");
    let mut child = Command::new(env!("CARGO_BIN_EXE_xytune"))
        .args(["study", "run", s(&study), "--jobs", "1", "--out", s(&cut)])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while lines(&cut) < 100 && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    let _ = child.wait();
    let before = lines(&cut);
    assert!(
        (100..801).contains(&before),
        "killed midway: {before} lines"
    );
    // A torn last line, as a kill inside a write leaves it.
    let mut text = std::fs::read_to_string(&cut).unwrap();
    text.push_str("{\"run\": 7, \"poi");
    std::fs::write(&cut, text).unwrap();

    let (code, _, err) = xytune(&["study", "run", s(&study), "--jobs", "2", "--out", s(&cut)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(&format!("{} were there already", before - 1)),
        "{err}"
    );
    let text = std::fs::read_to_string(&cut).unwrap();
    let mut runs: Vec<u64> = text
        .lines()
        .skip(1)
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["run"]
                .as_u64()
                .unwrap()
        })
        .collect();
    assert_eq!(runs.len(), 800, "every run once");
    runs.sort_unstable();
    runs.dedup();
    assert_eq!(runs.len(), 800, "no duplicates");
    assert_eq!(merged(&[&cut], "--json"), merged(&[&whole], "--json"));
    // Run again: nothing to do.
    let (code, _, err) = xytune(&["study", "run", s(&study), "--out", s(&cut)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("0 runs of shard 0/1 made, 800 were there already"),
        "{err}"
    );
}

#[test]
fn hostile_studies_and_arguments_exit_2_naming_the_problem() {
    let (_, good, _) = xytune(&["study", "preset", "robustness-mass-friction"]);
    let cases = [
        (
            good.replace("\"lo\": 0.7", "\"lo\": NaN"),
            "vary[0].dist.lo",
        ),
        (
            good.replacen("\"lo\": 0.7", "\"lo\": 1.5", 1),
            "lo 1.5 is above hi 1.3",
        ),
        (
            good.replace("\"samples\": 50", "\"samples\": 1000000000"),
            "samples: 1000000000 must be 1 to",
        ),
        (
            good.replace("plant.mismatch.mass", "plant.mismatch.mas"),
            "unknown field path 'plant.mismatch.mas'",
        ),
        (
            good.replace("\"version\": 1", "\"version\": 2"),
            "unknown study version 2",
        ),
        ("{".to_string(), "invalid study"),
    ];
    for (i, (text, says)) in cases.iter().enumerate() {
        let f = tmp(&format!("hostile{i}.json"));
        std::fs::write(&f, text).unwrap();
        for command in ["plan", "run"] {
            let out = tmp(&format!("hostile{i}.jsonl"));
            let (code, stdout, err) = xytune(
                &["study", command, s(&f), "--out", s(&out)]
                    [..if command == "plan" { 3 } else { 5 }],
            );
            assert_eq!(code, 2, "{command} {says}: {err}");
            assert!(err.contains(says), "{command}: {says}: {err}");
            assert!(stdout.is_empty());
        }
    }
    let study = study_file("reproduction-c1-sweep", 0.2, "args.json");
    for (shard, says) in [
        ("3/3", "K must be below N"),
        ("1/0", "N must be at least 1"),
        ("a/2", "K is not a whole number"),
        ("2", "give K/N"),
    ] {
        let (code, _, err) = xytune(&[
            "study",
            "run",
            s(&study),
            "--shard",
            shard,
            "--out",
            s(&tmp("x.jsonl")),
        ]);
        assert_eq!(code, 2, "{shard}: {err}");
        assert!(err.contains(says), "{shard}: {err}");
    }
    // Results of another study are neither resumed nor merged with this one's.
    let other = study_file("reproduction-c1-sweep", 0.3, "other.json");
    let out = tmp("mixed.jsonl");
    let (code, _, err) = xytune(&[
        "study",
        "run",
        s(&other),
        "--shard",
        "0/8",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = xytune(&["study", "run", s(&study), "--out", s(&out)]);
    assert_eq!(code, 2);
    assert!(err.contains("holds results of another study"), "{err}");
    let mine = tmp("mine.jsonl");
    let (code, _, err) = xytune(&[
        "study",
        "run",
        s(&study),
        "--shard",
        "0/8",
        "--out",
        s(&mine),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = xytune(&["study", "merge", s(&mine), s(&out)]);
    assert_eq!(code, 2);
    assert!(err.contains("results of different studies"), "{err}");
    let garbage = tmp("garbage.jsonl");
    std::fs::write(&garbage, "not json\n").unwrap();
    let (code, _, err) = xytune(&["study", "merge", s(&garbage)]);
    assert_eq!(code, 2);
    assert!(err.contains("line 1 is not a study's header"), "{err}");
}

#[test]
fn gnu_parallel_fans_the_shards_out_and_merges_them_to_the_same_bytes() {
    let study = study_file("reproduction-c1-sweep", 0.4, "parallel.json");
    let one = tmp("parallel-one.jsonl");
    let (code, _, err) = xytune(&["study", "run", s(&study), "--out", s(&one)]);
    assert_eq!(code, 0, "{err}");
    let dir = tmp("parallel-out");
    let _ = std::fs::remove_dir_all(&dir);
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scripts/cluster/study-parallel.sh"
    );
    let run = Command::new("bash")
        .args([script, s(&study), "3", s(&dir)])
        .env("XYTUNE", env!("CARGO_BIN_EXE_xytune"))
        .output()
        .expect("bash");
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        run.status.success(),
        "the fan-out failed (GNU parallel is installed by scripts/setup.sh): {err}"
    );
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert_eq!(summary, merged(&[&one], "--json"));
    assert_eq!(
        std::fs::read_to_string(dir.join("summary.txt")).unwrap(),
        merged(&[&one], "")
    );
    for k in 0..3 {
        assert!(dir.join(format!("shard-{k}.jsonl")).exists());
    }
    // A bad shard count is refused before anything runs.
    let bad = Command::new("bash")
        .args([script, s(&study), "0", s(&dir)])
        .env("XYTUNE", env!("CARGO_BIN_EXE_xytune"))
        .output()
        .expect("bash");
    assert_eq!(bad.status.code(), Some(2));
}
