//! `xytune study plan|run|merge`: Monte-Carlo robustness studies and sweeps
//! ([`xytune_core::study`]), sharded and resumable.
//!
//! A results file is JSON lines: the first holds the study (`{"study": …}`), each other one
//! run's [`Outcome`]. `run` appends whole lines and flushes after each batch; a run killed
//! midway leaves at most one torn last line, which the next `run` on the file cuts off before
//! it makes the runs that are missing.

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{BufRead as _, BufReader, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context as _, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use xytune_core::study::{Group, Outcome, Study, Summary, INDEX_NAMES};

use crate::cli::StudyCommand;
use crate::input::InvalidInput;
use xytune_rig::tuning;

/// Runs made between two flushes of the results file.
const BATCH: usize = 32;

/// Run `xytune study …`.
pub fn study(c: StudyCommand) -> Result<ExitCode> {
    match c {
        StudyCommand::Plan { study, jobs } => plan(&study, jobs),
        StudyCommand::Run {
            study,
            shard,
            jobs,
            out,
        } => run(&study, shard.as_deref(), jobs, &out),
        StudyCommand::Merge { files, json, csv } => merge(&files, json, csv),
        StudyCommand::Preset { name, list } => preset(name.as_deref(), list),
    }
}

fn preset(name: Option<&str>, list: bool) -> Result<ExitCode> {
    let all = xytune_core::study::presets();
    match name {
        Some(name) if !list => {
            let (_, s) = all.iter().find(|(n, _)| *n == name).ok_or_else(|| {
                let names: Vec<&str> = all.iter().map(|(n, _)| *n).collect();
                InvalidInput(format!(
                    "no study preset {name} (there are: {})",
                    names.join(", ")
                ))
            })?;
            println!("{}", s.to_json());
        }
        _ => {
            for (n, _) in &all {
                println!("{n}");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn load(path: &Path) -> Result<Study> {
    let text = crate::input::read_capped(path, xytune_core::study::MAX_JSON_LEN)?;
    Study::from_json(&text).with_context(|| format!("invalid study in {}", path.display()))
}

fn threads(jobs: Option<usize>) -> Result<usize> {
    match jobs {
        Some(0) => Err(InvalidInput("--jobs 0: must be at least 1 thread".into()).into()),
        Some(j) => Ok(j),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// `K/N` → (K, N), 0 ≤ K < N.
pub fn parse_shard(text: &str) -> Result<(u64, u64)> {
    let bad = |why: &str| InvalidInput(format!("--shard {text}: {why}"));
    let (k, n) = text
        .split_once('/')
        .ok_or_else(|| bad("give K/N, e.g. 0/3"))?;
    let k: u64 = k
        .trim()
        .parse()
        .map_err(|_| bad("K is not a whole number"))?;
    let n: u64 = n
        .trim()
        .parse()
        .map_err(|_| bad("N is not a whole number"))?;
    if n == 0 {
        return Err(bad("N must be at least 1").into());
    }
    if k >= n {
        return Err(bad("K must be below N (shards are 0 to N − 1)").into());
    }
    Ok((k, n))
}

fn plan(path: &Path, jobs: Option<usize>) -> Result<ExitCode> {
    let s = load(path)?;
    let jobs = threads(jobs)?;
    let pairs = (s.contours.len() * s.controllers.len()) as u64;
    println!("study       {}", s.name);
    println!(
        "runs        {} = {} grid point(s) × {} samples × {} contour(s) × {} controller(s)",
        s.runs(),
        s.points(),
        s.samples,
        s.contours.len(),
        s.controllers.len()
    );
    // One timed run of each contour and controller, first sample, first point.
    let t0 = Instant::now();
    for i in 0..pairs.min(s.runs()) {
        let _ = s.run(&s.run_id(i));
    }
    let per_run = t0.elapsed().as_secs_f64() / pairs.max(1) as f64;
    let one = per_run * s.runs() as f64;
    println!(
        "per run     {:.1} ms (timed on {pairs} runs here)",
        per_run * 1e3
    );
    println!(
        "estimate    {} on 1 thread, {} with {jobs} (if they scale)",
        duration(one),
        duration(one / jobs as f64)
    );
    Ok(ExitCode::SUCCESS)
}

fn duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// The first line of a results file of `s`.
fn header(s: &Study) -> String {
    serde_json::json!({ "study": s }).to_string()
}

/// What a results file holds: its study's header line and the outcomes of its complete
/// lines, and the byte length of those lines (a torn last line is past it).
struct Results {
    header: String,
    outcomes: Vec<Outcome>,
    complete: u64,
}

fn read_results(path: &Path) -> Result<Results> {
    let file = File::open(path)
        .map_err(|e| InvalidInput(format!("cannot read {}: {e}", path.display())))?;
    let mut reader = BufReader::new(file);
    let mut line = String::new();
    let mut header = None;
    let mut outcomes = Vec::new();
    let mut complete = 0u64;
    for number in 1.. {
        line.clear();
        let n = reader
            .read_line(&mut line)
            .with_context(|| format!("cannot read {}", path.display()))?;
        if n == 0 {
            break;
        }
        if !line.ends_with('\n') {
            // Torn by a kill: made again.
            break;
        }
        let text = line.trim_end();
        if header.is_none() {
            let v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
                InvalidInput(format!(
                    "{}: line 1 is not a study's header: {e}",
                    path.display()
                ))
            })?;
            if v.get("study").is_none() {
                return Err(InvalidInput(format!(
                    "{}: line 1 is not a study's header",
                    path.display()
                ))
                .into());
            }
            header = Some(text.to_string());
        } else {
            let o: Outcome = serde_json::from_str(text).map_err(|e| {
                InvalidInput(format!(
                    "{}: line {number} is not a run's outcome: {e}",
                    path.display()
                ))
            })?;
            outcomes.push(o);
        }
        complete += n as u64;
    }
    Ok(Results {
        header: header.ok_or_else(|| {
            InvalidInput(format!("{}: empty, not a results file", path.display()))
        })?,
        outcomes,
        complete,
    })
}

fn run(path: &Path, shard: Option<&str>, jobs: Option<usize>, out: &Path) -> Result<ExitCode> {
    let s = load(path)?;
    let (k, n) = shard.map(parse_shard).transpose()?.unwrap_or((0, 1));
    let jobs = threads(jobs)?;
    let head = header(&s);
    let mut done = HashSet::new();
    if out.exists() && std::fs::metadata(out)?.len() > 0 {
        let r = read_results(out)?;
        if r.header != head {
            return Err(InvalidInput(format!(
                "{} holds results of another study (its first line differs): give another --out",
                out.display()
            ))
            .into());
        }
        // Cut a torn last line off.
        OpenOptions::new()
            .write(true)
            .open(out)
            .and_then(|f| f.set_len(r.complete))
            .with_context(|| format!("cannot repair {}", out.display()))?;
        done.extend(r.outcomes.iter().map(|o| o.run));
    } else {
        std::fs::write(out, format!("{head}\n"))
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    let todo: Vec<u64> = (k..s.runs())
        .step_by(n as usize)
        .filter(|i| !done.contains(i))
        .collect();
    let mine = (k..s.runs()).step_by(n as usize).count();
    let mut file = OpenOptions::new()
        .append(true)
        .open(out)
        .with_context(|| format!("cannot append to {}", out.display()))?;
    let pool = tuning::pool(jobs).context("cannot start the thread pool")?;
    let bar = ProgressBar::new(mine as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} runs, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_position((mine - todo.len()) as u64);
    for batch in todo.chunks(BATCH.max(jobs)) {
        let outcomes: Vec<Outcome> =
            pool.install(|| batch.par_iter().map(|&i| s.run(&s.run_id(i))).collect());
        let mut text = String::new();
        for o in &outcomes {
            text.push_str(&serde_json::to_string(o)?);
            text.push('\n');
        }
        file.write_all(text.as_bytes())
            .and_then(|()| file.flush())
            .with_context(|| format!("cannot append to {}", out.display()))?;
        bar.inc(batch.len() as u64);
    }
    bar.finish_and_clear();
    eprintln!(
        "{}: {} runs of shard {k}/{n} made, {} were there already",
        out.display(),
        todo.len(),
        mine - todo.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// A group with its worst run as a scenario token, for the JSON summary.
#[derive(Serialize)]
struct MergedGroup<'a> {
    #[serde(flatten)]
    group: &'a Group,
    worst_token: Option<String>,
}

#[derive(Serialize)]
struct Merged<'a> {
    study: &'a str,
    runs: usize,
    of: u64,
    groups: Vec<MergedGroup<'a>>,
}

fn merge(files: &[PathBuf], json: bool, csv: bool) -> Result<ExitCode> {
    let mut header: Option<(String, &PathBuf)> = None;
    let mut outcomes = Vec::new();
    for f in files {
        let r = read_results(f)?;
        match &header {
            Some((h, first)) if *h != r.header => {
                return Err(InvalidInput(format!(
                    "{} and {} are results of different studies",
                    first.display(),
                    f.display()
                ))
                .into())
            }
            Some(_) => {}
            None => header = Some((r.header.clone(), f)),
        }
        outcomes.extend(r.outcomes);
    }
    let Some((header, first)) = header else {
        return Err(InvalidInput("no results files".into()).into());
    };
    let v: serde_json::Value = serde_json::from_str(&header)?;
    let study = Study::from_json(&v["study"].to_string())
        .with_context(|| format!("invalid study in {}", first.display()))?;
    let summary = Summary::of(&study, &outcomes);
    let token = |g: &Group| {
        g.worst_run
            .and_then(|r| study.scenario_of(&study.run_id(r)).ok())
            .map(|(s, _)| s.to_token())
    };
    if json {
        let merged = Merged {
            study: &summary.study,
            runs: summary.runs,
            of: summary.of,
            groups: summary
                .groups
                .iter()
                .map(|g| MergedGroup {
                    group: g,
                    worst_token: token(g),
                })
                .collect(),
        };
        crate::report::print_json(&merged)?;
    } else if csv {
        let mut w = csv::Writer::from_writer(std::io::stdout());
        w.write_record([
            "point",
            "at",
            "contour",
            "controller",
            "runs",
            "failed",
            "index",
            "mean",
            "median",
            "p95",
            "worst",
            "worst_run",
        ])?;
        for g in &summary.groups {
            for (name, st) in &g.indices {
                w.write_record([
                    g.point.to_string(),
                    at_text(g),
                    contour_name(g).to_string(),
                    g.controller.id().to_string(),
                    g.runs.to_string(),
                    g.failed.to_string(),
                    name.clone(),
                    st.mean.to_string(),
                    st.median.to_string(),
                    st.p95.to_string(),
                    st.worst.to_string(),
                    g.worst_run.map(|r| r.to_string()).unwrap_or_default(),
                ])?;
            }
        }
        w.flush()?;
    } else {
        print_summary(&summary, &token);
    }
    Ok(ExitCode::SUCCESS)
}

/// The group's contour: a preset's name, or the base scenario's own.
fn contour_name(g: &Group) -> &'static str {
    g.contour.map_or("base contour", |c| c.name())
}

fn at_text(g: &Group) -> String {
    g.at.iter()
        .map(|(p, v)| format!("{p}={v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn print_summary(s: &Summary, token: &dyn Fn(&Group) -> Option<String>) {
    println!("study  {}", s.study);
    println!("runs   {} of {}", s.runs, s.of);
    for g in &s.groups {
        println!();
        let at = at_text(g);
        let unhealthy: Vec<String> = g
            .unhealthy
            .iter()
            .map(|(h, n)| format!("{n} {h}"))
            .collect();
        println!(
            "{} · {}{}{} — {} runs{}{}",
            contour_name(g),
            g.controller.label(),
            if at.is_empty() { "" } else { " · " },
            at,
            g.runs,
            if g.failed > 0 {
                format!(", {} not made", g.failed)
            } else {
                String::new()
            },
            if unhealthy.is_empty() {
                String::new()
            } else {
                format!(" ({})", unhealthy.join(", "))
            },
        );
        println!(
            "  {:<20} {:>12} {:>12} {:>12} {:>12}",
            "index", "mean", "median", "p95", "worst"
        );
        for ((name, st), label) in g.indices.iter().zip(INDEX_NAMES) {
            debug_assert_eq!(name, label);
            println!(
                "  {:<20} {:>12.4} {:>12.4} {:>12.4} {:>12.4}",
                name, st.mean, st.median, st.p95, st.worst
            );
        }
        if let (Some(r), Some(t)) = (g.worst_run, token(g)) {
            println!("  worst run {r}: {t}");
        }
    }
}
