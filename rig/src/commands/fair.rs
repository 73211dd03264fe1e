//! `xytune reproduce --fair`: Table 2 with every controller tuned by the same optimiser,
//! budget, seed, objective, training contours and plants (see
//! [`xytune_core::tune::fair`]), each tuned scenario then scored on all four contours, plus
//! the ablation (the conventional CMAC at DFCMACSMC's tuned gains with r₁ scaled to the same
//! effective adaptation gain) and each row's stability margins.

use std::process::ExitCode;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use xytune_core::health::Health;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::Scenario;
use xytune_core::tune::fair::{Contender, FairRun, FairSpec, GainChange, Phase, Row};
use xytune_core::tune::margin::{margin, Margin, MarginAxis, ATE_GROWTH};
use xytune_core::tune::{PlantSet, StopRule, TuneSpec};

use crate::input::{load_scenario, InvalidInput};
use crate::report;
use xytune_rig::tuning;

/// What `reproduce --fair` was asked.
#[derive(Debug, Clone)]
pub struct FairArgs {
    /// One base scenario (default: the reproduction and robustness presets).
    pub scenario: Option<String>,
    /// Evaluations per contender.
    pub budget: usize,
    /// The seeds: one whole comparison per seed.
    pub seed: Vec<u64>,
    /// Training contours, comma-separated.
    pub train: String,
    /// Plants tuned on.
    pub plants: PlantSet,
    /// Threads (default: one per core).
    pub jobs: Option<usize>,
    /// Scoring window.
    pub skip: Option<f64>,
    /// Loop delay in place of each base scenario's, control periods.
    pub loop_delay: Option<u32>,
    /// JSON output.
    pub json: bool,
}

/// One contender's row of a fair table.
#[derive(Debug, Serialize)]
pub struct FairRow {
    /// Contender id (`cmac_smc`, `dfcmacsmc`, `pid_ff`, `ablation`).
    pub id: String,
    /// Row label.
    pub label: String,
    /// Its gains before and after tuning, by path.
    pub gains: Vec<GainChange>,
    /// The training objective at the start and after the tune, µm (the index in µm).
    pub objective_start_um: f64,
    /// See `objective_start_um`.
    pub objective_tuned_um: f64,
    /// Scores on each contour, in [`ContourPreset::ALL`] order.
    pub contours: Vec<ContourScore>,
    /// Mean ATE over the four contours, µm.
    pub average_ate_um: f64,
    /// Mean TESD over the four contours, µm.
    pub average_tesd_um: f64,
    /// How far the plant can move before the row's gains fail.
    pub margins: Vec<Margin>,
    /// The tuned scenario, as a share token.
    pub token: String,
}

/// A row's score on one contour.
#[derive(Debug, Serialize)]
pub struct ContourScore {
    /// Contour name.
    pub contour: &'static str,
    /// Not among the training contours.
    pub held_out: bool,
    /// ATE, µm.
    pub ate_um: f64,
    /// TESD, µm.
    pub tesd_um: f64,
    /// Largest contour error, µm.
    pub contour_max_um: f64,
    /// The run's health state (`ok`, `diverged`, …; see `xytune_core::health`).
    pub health: &'static str,
}

/// The fair table of one base scenario.
#[derive(Debug, Serialize)]
pub struct FairTable {
    /// Which base.
    pub base: String,
    /// What every tune shared.
    pub spec: FairSpec,
    /// The ablation's r₁ multiplier: DFCMACSMC's mean Σξ² over the binary network's.
    pub gain_ratio: f64,
    /// The rows: the tuned contenders, then the ablation.
    pub rows: Vec<FairRow>,
}

/// `xytune reproduce --fair`.
pub fn fair(args: &FairArgs) -> Result<ExitCode> {
    let bases: Vec<(String, Scenario)> = match &args.scenario {
        Some(s) => vec![(s.clone(), load_scenario(s)?)],
        None => vec![
            ("reproduction preset".into(), presets::reproduction()),
            ("robustness preset".into(), presets::robustness()),
        ],
    };
    let bases = bases
        .into_iter()
        .map(|(name, s)| {
            let s = crate::commands::reproduce::with_loop_delay(s, args.loop_delay)?;
            let name = match args.loop_delay {
                Some(d) => format!(
                    "{name}, {d} period{} of loop delay",
                    if d == 1 { "" } else { "s" }
                ),
                None => name,
            };
            Ok((name, s))
        })
        .collect::<Result<Vec<_>>>()?;
    if args.jobs == Some(0) {
        return Err(InvalidInput("--jobs 0: must be at least 1 thread".into()).into());
    }
    if args.budget == 0 {
        return Err(InvalidInput("--budget 0: must be at least 1 evaluation".into()).into());
    }
    let train = crate::commands::tune::parse_contours("--train", &args.train)?;
    let first = &bases[0].1;
    let window = crate::input::skip_window(args.skip, first)?.unwrap_or_default();
    anyhow::ensure!(
        !args.seed.is_empty(),
        InvalidInput("--seed: give at least one seed".into())
    );
    let pool = tuning::pool(args.jobs.unwrap_or(0)).context("cannot start the thread pool")?;
    let mut tables = Vec::new();
    for (name, base) in &bases {
        for &seed in &args.seed {
            let spec = FairSpec {
                budget: args.budget,
                seed,
                train: train.clone(),
                plants: args.plants,
                window,
                ..FairSpec::default()
            };
            tables.push(fair_table(name, base, &spec, &pool)?);
        }
    }
    if args.json {
        report::print_json(&tables)?;
    } else {
        for t in &tables {
            print_table(t);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Tune every contender of `base`, score it, add the ablation and the margins: the steps
/// of [`FairRun`] (the dashboard's "Fair comparison" runs the same), each batch evaluated
/// in `pool`.
pub fn fair_table(
    name: &str,
    base: &Scenario,
    spec: &FairSpec,
    pool: &rayon::ThreadPool,
) -> Result<FairTable> {
    let mut run =
        FairRun::new(spec.clone(), base).map_err(|e| InvalidInput(format!("{name}: {e}")))?;
    let mut bar: Option<(Phase, ProgressBar)> = None;
    while !run.is_done() {
        let phase = run.phase();
        if bar.as_ref().map(|b| b.0) != Some(phase) {
            if let Some((_, b)) = bar.take() {
                b.finish_and_clear();
            }
            let what = match phase {
                Phase::Tune(c) => format!("{name}: {}", c.label()),
                _ => format!("{name}: scoring every row on the four contours"),
            };
            let len = match phase {
                Phase::Tune(_) => spec.budget,
                _ => Contender::ALL.len() + 1,
            };
            bar = Some((phase, progress_bar(len, &what)));
        }
        let jobs = run.ask();
        let work: Vec<(TuneSpec, Scenario)> = jobs
            .into_iter()
            .map(|j| (run.spec().clone(), j.scenario))
            .collect();
        let evals = tuning::evaluate_all(pool, &work);
        run.tell(&evals)
            .with_context(|| format!("{name}: the fair comparison stopped"))?;
        if let (Some((_, b)), Some(t)) = (&bar, run.tuner()) {
            b.set_position(t.evaluations() as u64);
        }
    }
    if let Some((_, b)) = bar {
        b.finish_and_clear();
    }
    let table = run
        .outcome()
        .context("the fair comparison ended without a table")?;
    let rows = pool.install(|| {
        table
            .rows
            .into_par_iter()
            .map(|r| report_row(r, &ContourPreset::ALL))
            .collect::<Vec<_>>()
    });
    Ok(FairTable {
        base: name.to_string(),
        spec: spec.clone(),
        gain_ratio: table.gain_ratio,
        rows,
    })
}

/// A row in the report's units (µm), with its stability margins and share token.
fn report_row(r: Row, contours: &[ContourPreset]) -> FairRow {
    let stop = StopRule::default();
    let margins = MarginAxis::ALL
        .par_iter()
        .map(|&a| margin(&r.scenario, contours, stop, a))
        .collect();
    let contours: Vec<ContourScore> = r
        .scores
        .iter()
        .map(|c| ContourScore {
            contour: c.contour.name(),
            held_out: c.held_out,
            ate_um: c.ate * 1e6,
            tesd_um: c.tesd * 1e6,
            contour_max_um: c.contour_max * 1e6,
            health: health_of(&r.scenario.clone().with_contour(c.contour)),
        })
        .collect();
    let n = contours.len() as f64;
    FairRow {
        average_ate_um: contours.iter().map(|c| c.ate_um).sum::<f64>() / n,
        average_tesd_um: contours.iter().map(|c| c.tesd_um).sum::<f64>() / n,
        contours,
        id: r.id,
        label: r.label,
        gains: r.gains,
        objective_start_um: r.objective_start.map_or(f64::NAN, |v| v * 1e6),
        objective_tuned_um: r.objective_tuned.map_or(f64::NAN, |v| v * 1e6),
        margins,
        token: r.scenario.to_token(),
    }
}

fn progress_bar(len: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{what} [{{bar:30}}] {{pos}}/{{len}} evaluations, ETA {{eta}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

fn print_table(t: &FairTable) {
    let s = &t.spec;
    let train: Vec<&str> = s.train.iter().map(|c| c.name()).collect();
    println!(
        "Fair comparison on the {} — every controller tuned with {} evaluations, seed {}, on {} ({} plants), mean {}",
        t.base,
        s.budget,
        s.seed,
        train.join(" + "),
        match s.plants {
            PlantSet::Nominal => "nominal",
            PlantSet::Robust => "robust",
        },
        s.objective.index.id(),
    );
    print!("{:<44}", "ATE / TESD µm (* held out)");
    for p in ContourPreset::ALL {
        let mark = if s.held_out(p) { "*" } else { "" };
        print!(" {:>17}", format!("{}{mark}", p.name()));
    }
    println!(" {:>17}", "average");
    for r in &t.rows {
        print!("{:<44}", r.label);
        for c in &r.contours {
            print!(" {:>17}", format!("{:.2} / {:.2}", c.ate_um, c.tesd_um));
        }
        println!(
            " {:>17}",
            format!("{:.2} / {:.2}", r.average_ate_um, r.average_tesd_um)
        );
    }
    println!("\nTuned gains (start -> tuned):");
    for r in &t.rows {
        let g: Vec<String> = r
            .gains
            .iter()
            .map(|g| {
                let short = g.path.rsplit('.').next().unwrap_or(&g.path);
                format!("{short} {:.4e} -> {:.4e}", g.start, g.tuned)
            })
            .collect();
        println!("  {:<17} {}", r.id, g.join(", "));
    }
    println!(
        "\nStability margins, all four contours (largest change that passes; fails: contour error over {:.0} mm, {} periods saturated, or mean ATE over {}x the unchanged plant's):",
        StopRule::default().contour_limit * 1e3,
        StopRule::default().saturation_cycles,
        ATE_GROWTH
    );
    println!(
        "  {:<17} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "", "mass up", "mass down", "friction up", "K_t down", "backlash"
    );
    for r in &t.rows {
        print!("  {:<17}", r.id);
        for m in &r.margins {
            let v = match m.axis {
                MarginAxis::Backlash => format!("{:.4} A", m.passes),
                _ => format!("x{:.3}", m.passes),
            };
            let v = if m.fails.is_none() {
                format!(">{v}")
            } else {
                v
            };
            print!(" {v:>12}");
        }
        println!();
    }
    println!();
}

/// The health state of `s`'s run (`unknown` if it cannot be run).
fn health_of(s: &Scenario) -> &'static str {
    xytune_core::sim::run(s)
        .ok()
        .and_then(|t| Health::of(s, &t).ok())
        .map_or("unknown", |h| h.state.id())
}
