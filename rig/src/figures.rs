//! The docs' comparison tables, generated from `xytune reproduce --json` so that they cannot
//! drift from what the command prints.
//!
//! A page marks each generated table with a pair of HTML comments:
//!
//! ```text
//! <!-- figures: reproduce --scenario assets/scenarios/robustness.json --skip 0.5 -->
//! …the table, replaced on every regeneration…
//! <!-- figures: end -->
//! ```
//!
//! The opening marker names what the table shows:
//!
//! * `reproduce ARGS…`: the ATE / TESD table of `xytune reproduce ARGS… --json`, one row per
//!   contour and an average row, with the paper's Table 2 beside it;
//! * `contour A B`: the mean contour error under scenario A against scenario B (each run
//!   through `xytune reproduce --scenario`), per contour and controller, ATE in brackets;
//! * `fair ARGS…`: the tables of `xytune reproduce --fair ARGS… --json`
//!   ([`crate::fair_figures`]). A fair comparison tunes every controller, which takes
//!   minutes, so [`update`] leaves these blocks as they are and [`update_with`] regenerates
//!   them when its caller runs them (`make figures`; the ignored test `fair_tables`).
//!
//! [`update`] rewrites every marked block of a page; how a `reproduce` is run is the
//! caller's (`xytune figures` runs its own binary, the test runs the built one), so this
//! module stays pure text.

use std::fmt::Write as _;

use serde::Deserialize;
use thiserror::Error;

use crate::paper::{TABLE2 as PAPER_TABLE2, TABLE2_AVERAGE as PAPER_TABLE2_AVERAGE};

/// Opening marker prefix of a generated block.
const OPEN: &str = "<!-- figures: ";
/// Closing marker of a generated block.
const CLOSE: &str = "<!-- figures: end -->";

/// The controllers of a reproduction, in table order: JSON id and column heading.
const CONTROLLERS: [(&str, &str); 3] = [
    ("cmac_smc", "conventional CMAC SMC"),
    ("dfcmacsmc", "DFCMACSMC"),
    ("pid_ff", "PID+FF"),
];

/// One row of `xytune reproduce --json` (the fields the tables use; others are ignored).
#[derive(Debug, Clone, Deserialize)]
pub struct Row {
    /// Contour name (`circle`, `bowknot`, `heart`, `star`).
    pub contour: String,
    /// Controller id (`cmac_smc`, `dfcmacsmc`, `pid_ff`).
    pub controller: String,
    /// Average tracking error, µm.
    pub ate_um: f64,
    /// Tracking error standard deviation, µm.
    pub tesd_um: f64,
    /// Mean contour error, µm.
    pub contour_mean_um: f64,
    /// The run's health (absent in output from before it existed: read as ok).
    #[serde(default)]
    pub health: Option<RowHealth>,
}

/// The part of a row's `health` the tables use.
#[derive(Debug, Clone, Deserialize)]
pub struct RowHealth {
    /// `ok`, `diverged`, ….
    pub state: String,
}

impl Row {
    fn diverged(&self) -> bool {
        self.health.as_ref().is_some_and(|h| h.state == "diverged")
    }

    /// "ATE / TESD", marked † when the run diverged.
    fn ate_tesd(&self) -> String {
        let mark = if self.diverged() { " †" } else { "" };
        format!("{:.2} / {:.2}{mark}", self.ate_um, self.tesd_um)
    }
}

/// The note under a reproduction table with a diverged run.
const DIVERGED_NOTE: &str = "† diverged: the tracking error went over 1 mm or is still growing at the end (the run's `health` in `xytune sim --json`); no improvement is claimed between runs that diverged.";

/// What went wrong while regenerating a page.
#[derive(Debug, Error)]
pub enum FiguresError {
    /// An opening marker without its closing marker.
    #[error("line {line}: `{marker}` has no closing `{CLOSE}`")]
    Unclosed {
        /// 1-based line of the opening marker.
        line: usize,
        /// The opening marker.
        marker: String,
    },
    /// A marker that names no known table.
    #[error(
        "line {line}: `{marker}` names no table (expected `reproduce ARGS…`, `contour A B` or `fair ARGS…`)"
    )]
    Unknown {
        /// 1-based line of the marker.
        line: usize,
        /// The marker.
        marker: String,
    },
    /// The rows of a reproduction lack a contour × controller cell.
    #[error("no row for {contour} × {controller} in the output of `reproduce {args}`")]
    Missing {
        /// Contour name.
        contour: String,
        /// Controller id.
        controller: String,
        /// The reproduction's arguments.
        args: String,
    },
    /// Running a reproduction failed.
    #[error("`reproduce {args}`: {message}")]
    Run {
        /// The reproduction's arguments.
        args: String,
        /// What the runner said.
        message: String,
    },
}

/// Parse the output of `xytune reproduce --json`.
pub fn parse_rows(json: &str) -> Result<Vec<Row>, serde_json::Error> {
    serde_json::from_str(json)
}

/// Rewrite every generated block of `page` but the `fair` ones, which are kept as they
/// are. `reproduce` runs `xytune reproduce` with the given arguments (without `--json`)
/// and returns its rows.
pub fn update<F>(page: &str, reproduce: F) -> Result<String, FiguresError>
where
    F: FnMut(&[String]) -> Result<Vec<Row>, String>,
{
    update_with(page, reproduce, |_: &[String]| Ok(None))
}

/// [`update`], and each `fair ARGS…` block rewritten from what `fair` returns for its
/// arguments: the JSON of `xytune reproduce --fair ARGS… --json`, or `None` to keep the
/// block as it is.
pub fn update_with<F, G>(page: &str, mut reproduce: F, mut fair: G) -> Result<String, FiguresError>
where
    F: FnMut(&[String]) -> Result<Vec<Row>, String>,
    G: FnMut(&[String]) -> Result<Option<String>, String>,
{
    let mut out = String::with_capacity(page.len());
    let mut lines = page.lines().enumerate();
    while let Some((i, line)) = lines.next() {
        out.push_str(line);
        out.push('\n');
        let Some(spec) = marker_spec(line) else {
            continue;
        };
        // Take the old body up to the closing marker.
        let mut closed = false;
        let mut old = String::new();
        for (_, body) in lines.by_ref() {
            if body.trim() == CLOSE {
                closed = true;
                break;
            }
            old.push_str(body);
            old.push('\n');
        }
        if !closed {
            return Err(FiguresError::Unclosed {
                line: i + 1,
                marker: line.trim().to_string(),
            });
        }
        let body = match spec.split_first() {
            Some((kind, args)) if kind == "fair" => {
                let json = fair(args).map_err(|message| FiguresError::Run {
                    args: format!("--fair {}", args.join(" ")),
                    message,
                })?;
                match json {
                    None => old,
                    Some(json) => {
                        let tables =
                            crate::fair_figures::parse(&json).map_err(|e| FiguresError::Run {
                                args: format!("--fair {}", args.join(" ")),
                                message: e.to_string(),
                            })?;
                        crate::fair_figures::render(&tables)
                    }
                }
            }
            _ => render(&spec, i + 1, line, &mut reproduce)?,
        };
        out.push_str(&body);
        out.push_str(CLOSE);
        out.push('\n');
    }
    if !page.ends_with('\n') {
        out.pop();
    }
    Ok(out)
}

/// The words of an opening marker, or `None` for any other line (the closing one included).
fn marker_spec(line: &str) -> Option<Vec<String>> {
    let rest = line.trim().strip_prefix(OPEN)?.strip_suffix("-->")?;
    let words: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
    (words != ["end"]).then_some(words)
}

/// The table body for one marker.
fn render<F>(
    spec: &[String],
    line: usize,
    marker: &str,
    run: &mut F,
) -> Result<String, FiguresError>
where
    F: FnMut(&[String]) -> Result<Vec<Row>, String>,
{
    let mut rows_of = |args: &[String]| {
        run(args).map_err(|message| FiguresError::Run {
            args: args.join(" "),
            message,
        })
    };
    match spec.split_first() {
        Some((kind, args)) if kind == "reproduce" => {
            let rows = rows_of(args)?;
            reproduce_table(&rows, &args.join(" "))
        }
        Some((kind, files)) if kind == "contour" && files.len() == 2 => {
            let args = |f: &String| vec!["--scenario".to_string(), f.clone()];
            let before = rows_of(&args(&files[0]))?;
            let after = rows_of(&args(&files[1]))?;
            contour_table(&before, &after, &files.join(" "))
        }
        _ => Err(FiguresError::Unknown {
            line,
            marker: marker.trim().to_string(),
        }),
    }
}

/// The row of `contour` × `controller`.
fn cell<'a>(
    rows: &'a [Row],
    contour: &str,
    controller: &str,
    args: &str,
) -> Result<&'a Row, FiguresError> {
    rows.iter()
        .find(|r| r.contour == contour && r.controller == controller)
        .ok_or_else(|| FiguresError::Missing {
            contour: contour.to_string(),
            controller: controller.to_string(),
            args: args.to_string(),
        })
}

/// Signed relative change of `new` against `old`, in per cent (negative: lower).
fn change(old: f64, new: f64) -> String {
    let pct = 100.0 * (new / old - 1.0);
    let sign = if pct < 0.0 { "−" } else { "+" };
    format!("{sign}{:.1} %", pct.abs())
}

/// The ATE / TESD table of one reproduction.
fn reproduce_table(rows: &[Row], args: &str) -> Result<String, FiguresError> {
    let mut t = String::from(
        "| contour | conventional CMAC SMC | DFCMACSMC | PID+FF | DFCMACSMC's ATE against the conventional | paper: conventional — DFCMACSMC |\n\
         |---|---|---|---|---|---|\n",
    );
    let mut sums = [[0.0; 2]; 3];
    let mut any_diverged = false;
    let n = PAPER_TABLE2.len() as f64;
    for (contour, conv, dfc) in PAPER_TABLE2 {
        let mut cells = Vec::with_capacity(3);
        for (k, (id, _)) in CONTROLLERS.iter().enumerate() {
            let r = cell(rows, contour, id, args)?;
            sums[k][0] += r.ate_um / n;
            sums[k][1] += r.tesd_um / n;
            any_diverged |= r.diverged();
            cells.push(r);
        }
        let _ = writeln!(
            t,
            "| {contour} | {} | {} | {} | {} | {:.2} / {:.2} — {:.2} / {:.2} |",
            cells[0].ate_tesd(),
            cells[1].ate_tesd(),
            cells[2].ate_tesd(),
            compared(cells[0], cells[1]),
            conv[0],
            conv[1],
            dfc[0],
            dfc[1],
        );
    }
    let cmac_diverged = rows
        .iter()
        .any(|r| r.diverged() && r.controller != "pid_ff");
    let (conv, dfc) = PAPER_TABLE2_AVERAGE;
    let mark = |k: usize| {
        let id = CONTROLLERS[k].0;
        if rows.iter().any(|r| r.controller == id && r.diverged()) {
            " †"
        } else {
            ""
        }
    };
    let _ = writeln!(
        t,
        "| **average** | **{:.2} / {:.2}**{} | **{:.2} / {:.2}**{} | **{:.2} / {:.2}**{} | {} | {:.2} / {:.2} — {:.2} / {:.2} |",
        sums[0][0],
        sums[0][1],
        mark(0),
        sums[1][0],
        sums[1][1],
        mark(1),
        sums[2][0],
        sums[2][1],
        mark(2),
        if cmac_diverged {
            "— (diverged)".to_string()
        } else {
            change(sums[0][0], sums[1][0])
        },
        conv[0],
        conv[1],
        dfc[0],
        dfc[1],
    );
    if any_diverged {
        let _ = writeln!(t, "\n{DIVERGED_NOTE}");
    }
    Ok(t)
}

/// DFCMACSMC's ATE against the conventional controller's, unless either diverged.
fn compared(conv: &Row, dfc: &Row) -> String {
    if conv.diverged() || dfc.diverged() {
        "— (diverged)".into()
    } else {
        change(conv.ate_um, dfc.ate_um)
    }
}

/// Mean contour error before → after per contour and controller, ATE in brackets.
fn contour_table(before: &[Row], after: &[Row], args: &str) -> Result<String, FiguresError> {
    let mut t = String::from("| contour |");
    for (_, name) in CONTROLLERS {
        let _ = write!(t, " {name} |");
    }
    t.push_str("\n|---|---|---|---|\n");
    let n = PAPER_TABLE2.len() as f64;
    let mut sums = [[0.0; 2]; 3];
    for (contour, _, _) in PAPER_TABLE2 {
        let _ = write!(t, "| {contour} |");
        for (k, (id, _)) in CONTROLLERS.iter().enumerate() {
            let (b, a) = (
                cell(before, contour, id, args)?,
                cell(after, contour, id, args)?,
            );
            sums[k][0] += b.contour_mean_um / n;
            sums[k][1] += a.contour_mean_um / n;
            let _ = write!(
                t,
                " {:.2} → {:.2} ({:.2} → {:.2}) |",
                b.contour_mean_um, a.contour_mean_um, b.ate_um, a.ate_um
            );
        }
        t.push('\n');
    }
    t.push_str("| **average** |");
    for [b, a] in sums {
        let _ = write!(t, " **{b:.2} → {a:.2} ({})** |", change(b, a));
    }
    t.push('\n');
    Ok(t)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn rows(scale: f64) -> Vec<Row> {
        let mut v = vec![];
        for (i, (contour, _, _)) in PAPER_TABLE2.iter().enumerate() {
            for (k, (id, _)) in CONTROLLERS.iter().enumerate() {
                let x = scale * (1.0 + i as f64 + 0.5 * k as f64);
                v.push(Row {
                    contour: contour.to_string(),
                    controller: id.to_string(),
                    ate_um: x,
                    tesd_um: 2.0 * x,
                    contour_mean_um: 0.5 * x,
                    health: None,
                });
            }
        }
        v
    }

    fn fake(args: &[String]) -> Result<Vec<Row>, String> {
        match args.join(" ").as_str() {
            "" | "--scenario a.json" => Ok(rows(1.0)),
            "--scenario b.json" => Ok(rows(0.5)),
            other => Err(format!("unexpected {other:?}")),
        }
    }

    #[test]
    fn a_reproduce_block_is_replaced_by_its_table() {
        let page = "intro\n<!-- figures: reproduce -->\nstale\n<!-- figures: end -->\nafter\n";
        let out = update(page, fake).unwrap();
        assert!(out.starts_with("intro\n<!-- figures: reproduce -->\n| contour |"));
        assert!(out.ends_with("<!-- figures: end -->\nafter\n"));
        assert!(!out.contains("stale"));
        // circle: 1.00 / 2.00, 1.50 / 3.00, 2.00 / 4.00; DFCMACSMC 50 % above.
        assert!(out.contains("| circle | 1.00 / 2.00 | 1.50 / 3.00 | 2.00 / 4.00 | +50.0 % | 50.04 / 17.53 — 22.51 / 7.92 |"));
        // average of 1..4 = 2.5 for the first controller.
        assert!(out.contains("| **average** | **2.50 / 5.00** |"), "{out}");
        // Regenerating a generated page changes nothing.
        assert_eq!(update(&out, fake).unwrap(), out);
    }

    #[test]
    fn a_diverged_run_is_marked_and_no_improvement_is_claimed_for_it() {
        let mut r = rows(1.0);
        let ok = reproduce_table(&r, "").unwrap();
        assert!(!ok.contains('†'));
        for row in r
            .iter_mut()
            .filter(|r| r.contour == "star" && r.controller == "cmac_smc")
        {
            row.health = Some(RowHealth {
                state: "diverged".into(),
            });
        }
        let t = reproduce_table(&r, "").unwrap();
        let star = t.lines().find(|l| l.starts_with("| star |")).unwrap();
        assert!(star.contains("4.00 / 8.00 † |"), "{star}");
        assert!(star.contains("| — (diverged) |"), "{star}");
        let circle = t.lines().find(|l| l.starts_with("| circle |")).unwrap();
        assert!(
            circle.contains("+50.0 %"),
            "the others still compare: {circle}"
        );
        let avg = t.lines().find(|l| l.starts_with("| **average**")).unwrap();
        assert!(
            avg.contains("— (diverged)") && avg.contains("** †"),
            "{avg}"
        );
        assert!(t.contains(DIVERGED_NOTE));
    }

    #[test]
    fn a_contour_block_compares_two_scenarios() {
        let page = "<!-- figures: contour a.json b.json -->\n<!-- figures: end -->";
        let out = update(page, fake).unwrap();
        assert!(
            out.contains("| circle | 0.50 → 0.25 (1.00 → 0.50) |"),
            "{out}"
        );
        assert!(out.contains("(−50.0 %)"));
        assert!(!out.ends_with('\n'));
    }

    #[test]
    fn broken_markers_and_failed_runs_are_named() {
        let e = update("<!-- figures: reproduce -->\nno end\n", fake).unwrap_err();
        assert!(matches!(e, FiguresError::Unclosed { line: 1, .. }), "{e}");
        let e = update("x\n<!-- figures: plot -->\n<!-- figures: end -->\n", fake).unwrap_err();
        assert!(matches!(e, FiguresError::Unknown { line: 2, .. }), "{e}");
        let e = update(
            "<!-- figures: reproduce --skip 9 -->\n<!-- figures: end -->\n",
            fake,
        )
        .unwrap_err();
        assert!(e.to_string().contains("unexpected \"--skip 9\""), "{e}");
        let short = |_: &[String]| Ok(rows(1.0)[..5].to_vec());
        let e = update(
            "<!-- figures: reproduce -->\n<!-- figures: end -->\n",
            short,
        )
        .unwrap_err();
        assert!(matches!(e, FiguresError::Missing { .. }), "{e}");
    }

    #[test]
    fn pages_without_markers_are_unchanged() {
        for page in ["", "a", "a\n", "a\n\nb\n", "<!-- figures: end -->\n"] {
            assert_eq!(update(page, fake).unwrap(), page);
        }
    }
}
