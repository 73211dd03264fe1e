//! The fair comparison's tables for the docs, rendered from `xytune reproduce --fair
//! --json` (see [`crate::figures`] for the markers; a `fair ARGS…` block holds these).

use std::fmt::Write as _;

use serde::Deserialize;

/// What † marks in the generated fair tables.
pub const DIVERGED_RUN: &str = "† diverged: the tracking error went over 1 mm or is still growing at the end (the run's `health` in `xytune sim --json`).";

/// One base scenario's fair table, as `reproduce --fair --json` prints it (the fields the
/// docs use).
#[derive(Debug, Clone, Deserialize)]
pub struct Table {
    /// Which base.
    pub base: String,
    /// What the tunes shared.
    pub spec: Spec,
    /// The ablation's r₁ multiplier.
    pub gain_ratio: f64,
    /// The rows.
    pub rows: Vec<FairRow>,
}

/// The shared settings of a fair table.
#[derive(Debug, Clone, Deserialize)]
pub struct Spec {
    /// Evaluations per contender.
    pub budget: usize,
    /// Seed.
    pub seed: u64,
    /// Training contours.
    pub train: Vec<String>,
    /// `nominal` or `robust`.
    pub plants: String,
}

/// One contender.
#[derive(Debug, Clone, Deserialize)]
pub struct FairRow {
    /// Id.
    pub id: String,
    /// Label.
    pub label: String,
    /// Gains before and after.
    pub gains: Vec<Gain>,
    /// Per contour, in table order.
    pub contours: Vec<Score>,
    /// Mean ATE, µm.
    pub average_ate_um: f64,
    /// Mean TESD, µm.
    pub average_tesd_um: f64,
    /// Margins, in [`MARGIN_COLUMNS`] order.
    pub margins: Vec<Margin>,
}

/// A gain before and after.
#[derive(Debug, Clone, Deserialize)]
pub struct Gain {
    /// Dotted path.
    pub path: String,
    /// Start value, SI.
    pub start: f64,
    /// Tuned value, SI.
    pub tuned: f64,
}

/// A contour's score.
#[derive(Debug, Clone, Deserialize)]
pub struct Score {
    /// Name.
    pub contour: String,
    /// Not trained on.
    pub held_out: bool,
    /// ATE, µm.
    pub ate_um: f64,
    /// TESD, µm.
    pub tesd_um: f64,
    /// The run's health state (absent in output from before it existed).
    #[serde(default)]
    pub health: Option<String>,
}

impl Score {
    fn diverged(&self) -> bool {
        self.health.as_deref() == Some("diverged")
    }
}

/// A stability margin.
#[derive(Debug, Clone, Deserialize)]
pub struct Margin {
    /// Axis id.
    pub axis: String,
    /// Largest change that passes.
    pub passes: f64,
    /// Smallest that fails, if any.
    pub fails: Option<f64>,
}

/// Margin axes and their headings, in the order `reproduce --fair` reports them.
pub const MARGIN_COLUMNS: [(&str, &str); 5] = [
    ("mass_up", "mass heavier"),
    ("mass_down", "mass lighter"),
    ("friction_up", "friction higher"),
    ("kt_down", "K_t lower"),
    ("backlash", "backlash added"),
];

/// Parse `reproduce --fair --json`.
pub fn parse(json: &str) -> Result<Vec<Table>, serde_json::Error> {
    serde_json::from_str(json)
}

/// The markdown of every table: per base scenario (in order of first appearance), the
/// full table of its first seed, then, when it ran under several seeds, their spread.
pub fn render(tables: &[Table]) -> String {
    let mut t = String::new();
    let mut bases: Vec<&str> = Vec::new();
    for table in tables {
        if !bases.contains(&table.base.as_str()) {
            bases.push(&table.base);
        }
    }
    for base in bases {
        let of_base: Vec<&Table> = tables.iter().filter(|x| x.base == base).collect();
        render_one(&mut t, of_base[0]);
        if of_base.len() > 1 {
            render_seeds(&mut t, &of_base);
        }
    }
    t
}

/// Each row's average ATE / TESD and its worst contour under every seed.
fn render_seeds(t: &mut String, tables: &[&Table]) {
    let _ = write!(
        t,
        "**{}**, every seed — average ATE / TESD in µm over the four contours; in brackets \
         the worst contour's ATE.\n\n| controller |",
        tables[0].base
    );
    for x in tables {
        let _ = write!(t, " seed {} |", x.spec.seed);
    }
    t.push_str("\n|---|");
    for _ in tables {
        t.push_str("---|");
    }
    t.push('\n');
    for (k, r) in tables[0].rows.iter().enumerate() {
        let _ = write!(t, "| {} |", r.label_without_ratio());
        for x in tables {
            match x.rows.get(k) {
                Some(row) => {
                    let worst = row
                        .contours
                        .iter()
                        .max_by(|a, b| a.ate_um.total_cmp(&b.ate_um));
                    let w = worst.map_or(String::new(), |c| {
                        format!(" ({:.2} {})", c.ate_um, c.contour)
                    });
                    let _ = write!(
                        t,
                        " {:.2} / {:.2}{w} |",
                        row.average_ate_um, row.average_tesd_um
                    );
                }
                None => t.push_str(" — |"),
            }
        }
        t.push('\n');
    }
    t.push('\n');
}

impl FairRow {
    /// The label without the ablation's ratio (which differs by seed).
    fn label_without_ratio(&self) -> &str {
        self.label.split(", r1 x").next().unwrap_or(&self.label)
    }
}

fn render_one(t: &mut String, table: &Table) {
    let s = &table.spec;
    let _ = writeln!(
        t,
        "**{}** — each controller tuned with {} evaluations (seed {}) on {}, {} plant; \
         ATE / TESD in µm, * held out of training.\n",
        table.base,
        s.budget,
        s.seed,
        s.train.join(" + "),
        s.plants
    );
    let Some(first) = table.rows.first() else {
        return;
    };
    t.push_str("| controller |");
    for c in &first.contours {
        let mark = if c.held_out { "*" } else { "" };
        let _ = write!(t, " {}{mark} |", c.contour);
    }
    t.push_str(" average |\n|---|");
    for _ in 0..=first.contours.len() {
        t.push_str("---|");
    }
    t.push('\n');
    let mut any_diverged = false;
    for r in &table.rows {
        let _ = write!(t, "| {} |", r.label);
        for c in &r.contours {
            let mark = if c.diverged() { " †" } else { "" };
            any_diverged |= c.diverged();
            let _ = write!(t, " {:.2} / {:.2}{mark} |", c.ate_um, c.tesd_um);
        }
        let _ = writeln!(
            t,
            " **{:.2} / {:.2}** |",
            r.average_ate_um, r.average_tesd_um
        );
    }
    if any_diverged {
        let _ = writeln!(t, "\n{}", DIVERGED_RUN);
    }
    t.push_str("\n| stability margin (largest change that passes) |");
    for (_, name) in MARGIN_COLUMNS {
        let _ = write!(t, " {name} |");
    }
    t.push_str("\n|---|---|---|---|---|---|\n");
    for r in &table.rows {
        let _ = write!(t, "| {} |", r.label);
        for (axis, _) in MARGIN_COLUMNS {
            let cell = r.margins.iter().find(|m| m.axis == axis).map_or_else(
                || "—".to_string(),
                |m| {
                    let v = if axis == "backlash" {
                        format!("{:.1} mA", m.passes * 1e3)
                    } else {
                        format!("×{:.2}", m.passes)
                    };
                    if m.fails.is_none() {
                        format!("≥ {v}")
                    } else {
                        v
                    }
                },
            );
            let _ = write!(t, " {cell} |");
        }
        t.push('\n');
    }
    t.push_str("\n| tuned gains (start → tuned, SI) | |\n|---|---|\n");
    for r in &table.rows {
        let g: Vec<String> = r
            .gains
            .iter()
            .map(|g| {
                let short = g.path.strip_prefix("gains.").unwrap_or(&g.path);
                format!("{short} {} → {}", sig(g.start), sig(g.tuned))
            })
            .collect();
        let _ = writeln!(t, "| {} | {} |", r.label, g.join(", "));
    }
    t.push('\n');
}

/// Four significant digits.
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = 3 - v.abs().log10().floor() as i32;
    if (0..=6).contains(&digits) {
        format!("{v:.*}", digits as usize)
    } else if digits < 0 && v.abs() < 1e7 {
        format!("{v:.0}")
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const JSON: &str = r#"[{"base":"b","spec":{"budget":5,"seed":1,"train":["circle"],
        "plants":"nominal","objective":{},"window":{"skip":0}},"gain_ratio":1.5,
        "rows":[{"id":"cmac_smc","label":"CMAC SMC",
        "gains":[{"path":"gains.cmac.r1","start":0.5,"tuned":0.6651}],
        "contours":[{"contour":"circle","held_out":false,"ate_um":1.234,"tesd_um":5.0},
                    {"contour":"star","held_out":true,"ate_um":2.0,"tesd_um":7.0}],
        "average_ate_um":1.617,"average_tesd_um":6.0,
        "margins":[{"axis":"mass_up","passes":3.037,"fails":3.1},
                   {"axis":"backlash","passes":0.2,"fails":null}]}]}]"#;

    #[test]
    fn a_table_renders_every_cell_from_the_json() {
        let out = render(&parse(JSON).unwrap());
        assert!(
            out.contains("| controller | circle | star* | average |"),
            "{out}"
        );
        assert!(out.contains("| CMAC SMC | 1.23 / 5.00 | 2.00 / 7.00 | **1.62 / 6.00** |"));
        assert!(
            out.contains("| CMAC SMC | ×3.04 | — | — | — | ≥ 200.0 mA |"),
            "{out}"
        );
        assert!(out.contains("cmac.r1 0.5000 → 0.6651"), "{out}");
    }

    #[test]
    fn a_diverged_run_is_marked() {
        let mut t = parse(JSON).unwrap();
        assert!(!render(&t).contains('†'));
        t[0].rows[0].contours[1].health = Some("diverged".into());
        let out = render(&t);
        assert!(
            out.contains("| CMAC SMC | 1.23 / 5.00 | 2.00 / 7.00 † |"),
            "{out}"
        );
        assert!(out.contains(DIVERGED_RUN), "{out}");
    }

    #[test]
    fn several_seeds_add_their_spread() {
        let one = parse(JSON).unwrap();
        let mut two = one.clone();
        two.push(one[0].clone());
        two[1].spec.seed = 7;
        two[1].rows[0].average_ate_um = 9.5;
        let out = render(&two);
        assert_eq!(out.matches("| controller | circle |").count(), 1, "{out}");
        assert!(out.contains("| controller | seed 1 | seed 7 |"), "{out}");
        assert!(
            out.contains("| CMAC SMC | 1.62 / 6.00 (2.00 star) | 9.50 / 6.00 (2.00 star) |"),
            "{out}"
        );
    }

    #[test]
    fn significant_digits() {
        assert_eq!(sig(330.3), "330.3");
        assert_eq!(sig(5e5), "500000");
        assert_eq!(sig(0.01), "0.01000");
        assert_eq!(sig(1e-7), "1.000e-7");
    }
}
