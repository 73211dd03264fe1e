//! `xytune tune`: CMA-ES over free scenario fields (the core's [`xytune_core::tune`]),
//! candidates evaluated in a rayon pool, the result shown on the training and held-out
//! contours.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context as _, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use xytune_core::nurbs::ContourPreset;
use xytune_core::scenario::Scenario;
use xytune_core::tune::objective::COMPLETED_CAP;
use xytune_core::tune::{
    Aggregate, Dimension, Evaluation, Failure, FreeParam, Index, Objective, PlantSet, Scale,
    StopRule, TuneSpec, Tuner,
};
use xytune_rig::tuning;

use crate::cli::{AggregateArg, IndexArg, TuneArgs};
use crate::input::{load_scenario, skip_window, InvalidInput};
use crate::report;

/// `xytune tune`.
pub fn tune(args: &TuneArgs) -> Result<ExitCode> {
    let base = load_scenario(&args.scenario)?;
    let train = parse_contours("--train", &args.train)?;
    let validate = match &args.validate {
        Some(v) => parse_contours("--validate", v)?,
        None => Vec::new(),
    };
    if args.budget == 0 {
        return Err(InvalidInput("--budget 0: must be at least 1 evaluation".into()).into());
    }
    if args.jobs == Some(0) {
        return Err(InvalidInput("--jobs 0: must be at least 1 thread".into()).into());
    }
    let free = args
        .free
        .iter()
        .map(|f| parse_free(f, &base))
        .collect::<Result<Vec<_>>>()?;
    let window = skip_window(args.skip, &base)?.unwrap_or_default();
    let spec = TuneSpec {
        contours: train.clone(),
        plants: args.plants.into(),
        objective: Objective {
            index: match args.objective {
                IndexArg::Ate => Index::Ate,
                IndexArg::Rms => Index::Rms,
                IndexArg::ContourMean => Index::ContourMean,
                IndexArg::ContourMax => Index::ContourMax,
            },
            aggregate: match args.aggregate {
                AggregateArg::Mean => Aggregate::Mean,
                AggregateArg::Worst => Aggregate::Worst,
            },
            effort_weight: args.effort_weight,
            chattering_weight: args.chattering_weight,
        },
        stop: StopRule::default(),
        window,
        budget: args.budget,
        seed: args.seed,
        ..TuneSpec::new(base, free)
    };
    let mut tuner = Tuner::new(spec.clone()).map_err(|e| InvalidInput(e.to_string()))?;
    let pool = tuning::pool(args.jobs.unwrap_or(0)).context("cannot start the thread pool")?;

    let bar = ProgressBar::new(spec.budget as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} evaluations, ETA {eta} · best {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let started = Instant::now();
    tuning::run_in_pool(&mut tuner, &pool, |t| {
        bar.set_position(t.evaluations() as u64);
        if let Some(b) = t.best() {
            bar.set_message(objective_text(b.objective, &spec));
        }
    });
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let best = tuner
        .best()
        .context("the tune evaluated nothing")?
        .candidate
        .scenario
        .clone();

    let report = summarise(&tuner, &pool, &best, &train, &validate);
    eprintln!(
        "xytune tune: {} evaluations in {wall:.1} s ({:.1}/s) on {} threads",
        tuner.evaluations(),
        tuner.evaluations() as f64 / wall.max(1e-9),
        pool.current_num_threads()
    );
    if args.json {
        report::print_json(&report)?;
    } else {
        print_summary(&report);
    }
    if let Some(path) = &args.out {
        let mut tuned = best;
        if tuned.name.len() + 8 <= 200 {
            tuned.name.push_str(" (tuned)");
        }
        std::fs::write(path, tuned.to_json() + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
        if !args.json {
            println!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Contour names, comma-separated.
pub(crate) fn parse_contours(flag: &str, list: &str) -> Result<Vec<ContourPreset>> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let c = ContourPreset::from_name(name).ok_or_else(|| {
            InvalidInput(format!(
                "{flag}: unknown contour {name:?} (circle, bowknot, heart or star)"
            ))
        })?;
        if out.contains(&c) {
            return Err(InvalidInput(format!("{flag}: {name} given twice")).into());
        }
        out.push(c);
    }
    Ok(out)
}

/// `PATH[:lin|:log][=MIN..MAX]`.
fn parse_free(arg: &str, base: &Scenario) -> Result<FreeParam> {
    let bad = |why: String| InvalidInput(format!("--free {arg}: {why}"));
    let (head, bounds) = match arg.split_once('=') {
        Some((h, b)) => (h, Some(b)),
        None => (arg, None),
    };
    let (path, scale) = match head.rsplit_once(':') {
        Some((p, "lin")) => (p, Some(Scale::Linear)),
        Some((p, "log")) => (p, Some(Scale::Log)),
        Some((_, s)) => return Err(bad(format!("unknown scale {s:?} (lin or log)")).into()),
        None => (head, None),
    };
    let path = path.trim();
    if path.is_empty() {
        return Err(bad("no field path".into()).into());
    }
    let invalid = |e: xytune_core::tune::TuneError| InvalidInput(e.to_string());
    let Some(bounds) = bounds else {
        return Ok(match scale {
            Some(scale) => FreeParam::new(path, scale),
            None => FreeParam::suggested(path, base).map_err(invalid)?,
        });
    };
    let (lo, hi) = bounds
        .split_once("..")
        .ok_or_else(|| bad(format!("bounds {bounds:?} are not MIN..MAX")))?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| bad(format!("{s:?} is not a number")))
    };
    let (min, max) = (num(lo)?, num(hi)?);
    let scale = scale.unwrap_or(if min > 0.0 { Scale::Log } else { Scale::Linear });
    Ok(FreeParam::bounded(path, scale, min, max))
}

/// An objective for people: µm for a completed candidate, else a penalty.
fn objective_text(objective: f64, spec: &TuneSpec) -> String {
    if objective < COMPLETED_CAP {
        format!("{:.4} µm", objective * 1e6)
    } else {
        let _ = spec;
        "none completed (penalty)".into()
    }
}

/// One free field before and after.
#[derive(Debug, Serialize)]
struct FieldReport {
    path: String,
    scale: Scale,
    min: f64,
    max: f64,
    before: f64,
    after: f64,
}

/// A set of runs scored before and after.
#[derive(Debug, Serialize)]
struct Score {
    /// The objective in µm (None: the candidate failed).
    before_um: Option<f64>,
    after_um: Option<f64>,
    /// Why it failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    before_failure: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    after_failure: Option<String>,
}

impl Score {
    fn new(before: &Evaluation, after: &Evaluation) -> Self {
        let um = |e: &Evaluation| e.failure.is_none().then_some(e.objective * 1e6);
        Score {
            before_um: um(before),
            after_um: um(after),
            before_failure: before.failure.as_ref().map(failure_text),
            after_failure: after.failure.as_ref().map(failure_text),
        }
    }
}

#[derive(Debug, Serialize)]
struct ContourReport {
    contour: &'static str,
    held_out: bool,
    #[serde(flatten)]
    score: Score,
}

/// What `xytune tune` prints.
#[derive(Debug, Serialize)]
struct TuneReport {
    scenario: String,
    controller: &'static str,
    objective: &'static str,
    aggregate: Aggregate,
    plants: PlantSet,
    budget: usize,
    evaluations: usize,
    /// Evaluations that got a penalty (stopped early or invalid).
    failed_evaluations: usize,
    population: usize,
    seed: u64,
    free: Vec<FieldReport>,
    /// The objective on the training contours (what was minimised).
    train: Score,
    /// The same objective on the held-out contours (None without `--validate`).
    validation: Option<Score>,
    /// Each contour alone (aggregated over the plant set).
    contours: Vec<ContourReport>,
    /// The best objective after each evaluation (SI, m; ≥ 10⁶ is a penalty).
    best_history: Vec<f64>,
}

fn summarise(
    tuner: &Tuner,
    pool: &rayon::ThreadPool,
    best: &Scenario,
    train: &[ContourPreset],
    validate: &[ContourPreset],
) -> TuneReport {
    let spec = tuner.spec();
    let on = |contours: Vec<ContourPreset>| TuneSpec {
        contours,
        ..spec.clone()
    };
    let mut sets: Vec<TuneSpec> = vec![on(train.to_vec())];
    if !validate.is_empty() {
        sets.push(on(validate.to_vec()));
    }
    let each: Vec<(ContourPreset, bool)> = train
        .iter()
        .map(|c| (*c, false))
        .chain(validate.iter().map(|c| (*c, true)))
        .collect();
    sets.extend(each.iter().map(|(c, _)| on(vec![*c])));
    let jobs: Vec<(TuneSpec, Scenario)> = sets
        .iter()
        .flat_map(|s| [(s.clone(), spec.base.clone()), (s.clone(), best.clone())])
        .collect();
    let evals = tuning::evaluate_all(pool, &jobs);
    let score = |i: usize| Score::new(&evals[2 * i], &evals[2 * i + 1]);
    let offset = sets.len() - each.len();
    let best_values: Vec<f64> = tuner
        .best()
        .map(|b| b.candidate.values.clone())
        .unwrap_or_default();
    let before_values = tuner.space().initial_values();
    TuneReport {
        scenario: spec.base.name.clone(),
        controller: spec.base.controller.id(),
        objective: spec.objective.index.id(),
        aggregate: spec.objective.aggregate,
        plants: spec.plants,
        budget: spec.budget,
        evaluations: tuner.evaluations(),
        failed_evaluations: tuner.failures(),
        population: tuner.population(),
        seed: spec.seed,
        free: tuner
            .space()
            .dimensions()
            .iter()
            .zip(before_values.iter().zip(&best_values))
            .map(|(d, (b, a))| field_report(d, *b, *a))
            .collect(),
        train: score(0),
        validation: (!validate.is_empty()).then(|| score(1)),
        contours: each
            .iter()
            .enumerate()
            .map(|(k, (c, held_out))| ContourReport {
                contour: c.name(),
                held_out: *held_out,
                score: score(offset + k),
            })
            .collect(),
        best_history: tuner.history().iter().map(|p| p.best).collect(),
    }
}

fn field_report(d: &Dimension, before: f64, after: f64) -> FieldReport {
    FieldReport {
        path: d.path.clone(),
        scale: d.scale,
        min: d.min,
        max: d.max,
        before,
        after,
    }
}

fn failure_text(f: &Failure) -> String {
    match f {
        Failure::Invalid { message } => format!("invalid scenario: {message}"),
        Failure::ContourError { run, cycle } => {
            format!("contour error over the limit at period {cycle} of run {run}")
        }
        Failure::Saturated { run, cycle } => {
            format!("current saturated too long, stopped at period {cycle} of run {run}")
        }
        Failure::NonFinite { run, cycle } => {
            format!("non-finite command or position at period {cycle} of run {run}")
        }
    }
}

fn print_summary(r: &TuneReport) {
    let um = |v: Option<f64>| v.map_or_else(|| "failed".to_string(), |v| format!("{v:.4}"));
    println!("scenario    {}", r.scenario);
    println!("controller  {}", r.controller);
    println!(
        "objective   {:?} {} over the training contours x {:?} plants; {} evaluations ({} stopped early or invalid), population {}, seed {}",
        r.aggregate, r.objective, r.plants, r.evaluations, r.failed_evaluations, r.population, r.seed
    );
    println!();
    println!("{:<32} {:>14} {:>14}   range", "field", "before", "after");
    for f in &r.free {
        let scale = match f.scale {
            Scale::Linear => "lin",
            Scale::Log => "log",
        };
        println!(
            "{:<32} {:>14.6} {:>14.6}   {scale} [{}, {}]",
            f.path, f.before, f.after, f.min, f.max
        );
    }
    println!();
    println!(
        "{:<22} {:>14} {:>14}",
        format!("{} (µm)", r.objective),
        "before",
        "after"
    );
    for c in &r.contours {
        let role = if c.held_out { "held-out" } else { "train" };
        println!(
            "{:<22} {:>14} {:>14}",
            format!("{} ({role})", c.contour),
            um(c.score.before_um),
            um(c.score.after_um)
        );
    }
    println!(
        "{:<22} {:>14} {:>14}",
        "train objective",
        um(r.train.before_um),
        um(r.train.after_um)
    );
    if let Some(v) = &r.validation {
        println!(
            "{:<22} {:>14} {:>14}",
            "validation objective",
            um(v.before_um),
            um(v.after_um)
        );
    }
    for (name, s) in
        std::iter::once(("train", &r.train)).chain(r.validation.iter().map(|v| ("validation", v)))
    {
        for (when, f) in [("before", &s.before_failure), ("after", &s.after_failure)] {
            if let Some(f) = f {
                println!("{name} {when}: {f}");
            }
        }
    }
}
