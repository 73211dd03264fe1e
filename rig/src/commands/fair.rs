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
use xytune_core::diagnostics::Diagnostics;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::Scenario;
use xytune_core::sim;
use xytune_core::tune::fair::{ablation, Contender, FairSpec};
use xytune_core::tune::margin::{margin, Margin, MarginAxis, ATE_GROWTH};
use xytune_core::tune::{PlantSet, StopRule, Tuner};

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

/// A gain before and after.
#[derive(Debug, Serialize)]
pub struct GainChange {
    /// Dotted path.
    pub path: String,
    /// SI value at the start.
    pub start: f64,
    /// SI value tuned.
    pub tuned: f64,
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
    if args.jobs == Some(0) {
        return Err(InvalidInput("--jobs 0: must be at least 1 thread".into()).into());
    }
    if args.budget == 0 {
        return Err(InvalidInput("--budget 0: must be at least 1 evaluation".into()).into());
    }
    let train = crate::commands::tune::parse_contours("--train", &args.train)?;
    let first = &bases[0].1;
    let window = crate::input::scoring_window(args.skip, first)?.unwrap_or_default();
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

/// Tune every contender of `base`, score it, add the ablation and the margins.
pub fn fair_table(
    name: &str,
    base: &Scenario,
    spec: &FairSpec,
    pool: &rayon::ThreadPool,
) -> Result<FairTable> {
    let mut tuned = Vec::new();
    for c in Contender::ALL {
        let tspec = spec
            .tune_spec(c, base)
            .map_err(|e| InvalidInput(format!("{name}: {e}")))?;
        let mut tuner = Tuner::new(tspec.clone()).map_err(|e| InvalidInput(e.to_string()))?;
        let bar = progress_bar(spec.budget, &format!("{name}: {}", c.label()));
        tuning::run_in_pool(&mut tuner, pool, |t| {
            bar.set_position(t.evaluations() as u64)
        });
        bar.finish_and_clear();
        let first = tuner.history().first().map_or(f64::NAN, |p| p.best);
        let best = tuner.best().context("the tune evaluated nothing")?;
        let gains = tuner
            .space()
            .dimensions()
            .iter()
            .zip(tuner.space().initial_values())
            .zip(&best.candidate.values)
            .map(|((d, start), &tuned)| GainChange {
                path: d.path.clone(),
                start,
                tuned,
            })
            .collect();
        tuned.push((
            c.id().to_string(),
            c.label().to_string(),
            gains,
            first,
            best.objective,
            best.candidate.scenario.clone(),
        ));
    }
    let dfc = tuned
        .iter()
        .find(|t| t.0 == Contender::Dfcmacsmc.id())
        .map(|t| t.5.clone())
        .context("no DFCMACSMC row")?;
    let gain_ratio = adaptation_gain_ratio(&dfc)?;
    let abl = ablation(&dfc, gain_ratio);
    let r1 = |s: &Scenario| s.gains.cmac.r1;
    tuned.push((
        "ablation".into(),
        format!("CMAC SMC at DFCMACSMC's gains, r1 x{gain_ratio:.3}"),
        vec![GainChange {
            path: "gains.cmac.r1".into(),
            start: r1(&dfc),
            tuned: r1(&abl),
        }],
        f64::NAN,
        f64::NAN,
        abl,
    ));
    let rows = pool.install(|| {
        tuned
            .into_par_iter()
            .map(|(id, label, gains, start, after, s)| {
                score_row(id, label, gains, start, after, &s, spec)
            })
            .collect::<Result<Vec<_>>>()
    })?;
    Ok(FairTable {
        base: name.to_string(),
        spec: spec.clone(),
        gain_ratio,
        rows,
    })
}

fn score_row(
    id: String,
    label: String,
    gains: Vec<GainChange>,
    start: f64,
    after: f64,
    s: &Scenario,
    spec: &FairSpec,
) -> Result<FairRow> {
    let mut contours = Vec::new();
    for p in ContourPreset::ALL {
        let on = s.clone().with_contour(p);
        let m = report::metrics(&on, &sim::run(&on)?, spec.window)?;
        contours.push(ContourScore {
            contour: p.name(),
            held_out: spec.held_out(p),
            ate_um: m.ate * 1e6,
            tesd_um: m.tesd * 1e6,
            contour_max_um: m.contour_max * 1e6,
        });
    }
    let n = contours.len() as f64;
    let stop = StopRule::default();
    let margins = MarginAxis::ALL
        .par_iter()
        .map(|&a| margin(s, &ContourPreset::ALL, stop, a))
        .collect();
    Ok(FairRow {
        id,
        label,
        gains,
        objective_start_um: start * 1e6,
        objective_tuned_um: after * 1e6,
        average_ate_um: contours.iter().map(|c| c.ate_um).sum::<f64>() / n,
        average_tesd_um: contours.iter().map(|c| c.tesd_um).sum::<f64>() / n,
        contours,
        margins,
        token: s.to_token(),
    })
}

/// DFCMACSMC's mean effective adaptation gain Σξ² over its run on the circle (both axes'
/// mean), divided by the binary network's (one cell per layer at strength 1: Σξ² = layers).
fn adaptation_gain_ratio(dfc: &Scenario) -> Result<f64> {
    let on = dfc.clone().with_contour(ContourPreset::Circle);
    let trace = sim::run(&on)?;
    let d = Diagnostics::of(&on, &trace)?;
    let layers = on.gains.cmac.layout.layers as f64;
    let g: Vec<f64> = d
        .axes()
        .iter()
        .filter_map(|a| a.network.as_ref().map(|n| n.mean_strength_sq))
        .collect();
    anyhow::ensure!(!g.is_empty(), "DFCMACSMC's run has no network diagnostics");
    Ok(g.iter().sum::<f64>() / g.len() as f64 / layers)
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
        print!("{:>16}", format!("{}{mark}", p.name()));
    }
    println!("{:>16}", "average");
    for r in &t.rows {
        print!("{:<44}", r.label);
        for c in &r.contours {
            print!("{:>16}", format!("{:.2} / {:.2}", c.ate_um, c.tesd_um));
        }
        println!(
            "{:>16}",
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
        println!("  {:<12} {}", r.id, g.join(", "));
    }
    println!(
        "\nStability margins, all four contours (largest change that passes; fails: contour error over {:.0} mm, {} periods saturated, or mean ATE over {}x the unchanged plant's):",
        StopRule::default().contour_limit * 1e3,
        StopRule::default().saturation_cycles,
        ATE_GROWTH
    );
    println!(
        "  {:<12} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "", "mass up", "mass down", "friction up", "K_t down", "backlash"
    );
    for r in &t.rows {
        print!("  {:<12}", r.id);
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
