//! The comparison tables in the README and docs/reproduction.md are what `xytune reproduce
//! --json` prints now. Regenerate them with `make figures` (`scripts/figures.sh`, which runs
//! this test with `UPDATE_FIGURES=1`, the way expect-test and insta update their snapshots).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use xytune_rig::figures::{self, Row};

/// The pages that hold generated tables, relative to the workspace root.
const PAGES: [&str; 2] = ["README.md", "docs/reproduction.md"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// `xytune reproduce ARGS --json`, run by the built binary from the workspace root; each
/// distinct argument list is run once.
fn reproducer() -> impl FnMut(&[String]) -> Result<Vec<Row>, String> {
    let mut seen: HashMap<Vec<String>, Vec<Row>> = HashMap::new();
    move |args: &[String]| {
        if let Some(rows) = seen.get(args) {
            return Ok(rows.clone());
        }
        let out = Command::new(env!("CARGO_BIN_EXE_xytune"))
            .current_dir(root())
            .arg("reproduce")
            .args(args)
            .arg("--json")
            .output()
            .map_err(|e| e.to_string())?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).into_owned());
        }
        let rows = figures::parse_rows(&String::from_utf8_lossy(&out.stdout))
            .map_err(|e| e.to_string())?;
        seen.insert(args.to_vec(), rows.clone());
        Ok(rows)
    }
}

/// `xytune reproduce --fair ARGS --json`, run by the built binary: its JSON.
fn fair_runner(args: &[String]) -> Result<Option<String>, String> {
    let out = Command::new(env!("CARGO_BIN_EXE_xytune"))
        .current_dir(root())
        .args(["reproduce", "--fair"])
        .args(args)
        .arg("--json")
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    Ok(Some(String::from_utf8_lossy(&out.stdout).into_owned()))
}

/// The first line where two texts differ, for the failure message.
fn first_difference(a: &str, b: &str) -> String {
    a.lines()
        .zip(b.lines())
        .enumerate()
        .find(|(_, (x, y))| x != y)
        .map(|(i, (x, y))| format!("line {}:\n  page:    {x}\n  command: {y}", i + 1))
        .unwrap_or_else(|| "(a page and its regeneration differ in length)".to_string())
}

#[test]
fn the_docs_tables_are_what_reproduce_prints_now() {
    let update = std::env::var_os("UPDATE_FIGURES").is_some();
    let mut run = reproducer();
    let mut stale = vec![];
    for page in PAGES {
        let path = root().join(page);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("<!-- figures: reproduce"),
            "{page} has no generated table"
        );
        let fresh = figures::update(&text, &mut run).unwrap_or_else(|e| panic!("{page}: {e}"));
        if fresh != text {
            if update {
                std::fs::write(&path, &fresh).unwrap();
                eprintln!("figures: rewrote {page}");
            } else {
                stale.push(format!("{page}: {}", first_difference(&text, &fresh)));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "tables differ from what `xytune reproduce` prints now; run `make figures`:\n{}",
        stale.join("\n")
    );
}

/// A number edited by hand in a generated table is found and put back.
#[test]
fn a_hand_edited_table_is_caught() {
    let path = root().join("docs/reproduction.md");
    let text = std::fs::read_to_string(path).unwrap();
    let mut run = reproducer();
    let fresh = figures::update(&text, &mut run).unwrap();
    let row = fresh
        .lines()
        .find(|l| l.starts_with("| circle |"))
        .expect("a circle row");
    let edited_row = row.replacen("| circle | ", "| circle | 9", 1);
    let edited = fresh.replacen(row, &edited_row, 1);
    assert_ne!(edited, fresh);
    assert_eq!(figures::update(&edited, &mut run).unwrap(), fresh);
}

/// The fair comparison's tables are what `xytune reproduce --fair` prints now. Each tunes
/// every controller (minutes in a release build), so this is not run by `make test`: run it
/// with `cargo test --release -p xytune-rig --test figures -- --ignored`, and regenerate with
/// `make figures`.
#[test]
#[ignore = "tunes every controller: minutes in a release build (make figures)"]
fn fair_tables_are_what_reproduce_fair_prints_now() {
    let update = std::env::var_os("UPDATE_FIGURES").is_some();
    let mut stale = vec![];
    for page in PAGES {
        let path = root().join(page);
        let text = std::fs::read_to_string(&path).unwrap();
        let fresh = figures::update_with(&text, reproducer(), fair_runner)
            .unwrap_or_else(|e| panic!("{page}: {e}"));
        if fresh != text {
            if update {
                std::fs::write(&path, &fresh).unwrap();
                eprintln!("figures: rewrote {page} (fair tables)");
            } else {
                stale.push(format!("{page}: {}", first_difference(&text, &fresh)));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "fair tables differ from what `xytune reproduce --fair` prints now; run `make figures`:\n{}",
        stale.join("\n")
    );
}
