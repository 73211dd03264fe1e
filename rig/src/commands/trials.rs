//! `xytune run --trials N`: ILC trials back to back on a stage, each through the safety
//! supervisor, the learned feed-forward saved after each completed trial
//! ([`xytune_rig::stage_trials`]).

use std::process::ExitCode;

use std::cell::RefCell;

use anyhow::{Context as _, Result};
use serde::Serialize;
use xytune_core::approach::approach;
use xytune_core::ilc::trials::{Learner, Step};
use xytune_core::ilc::FeedForward;
use xytune_core::metrics::ScoringWindow;
use xytune_core::scenario::Scenario;
use xytune_rig::clock::{MockClock, MonotonicClock};
use xytune_rig::stage_trials::{self, Borrowed, SavedFeedForward, Series, SeriesError};
use xytune_rig::{runlog, simulated_stage};

use super::stage::{
    connect_udp, move_stage, parse_stage, resume, run_options, setup_error, StageArg,
    EXIT_SAFETY_STOP,
};
use crate::cli::RunArgs;
use crate::input::{load_scenario, InvalidInput};
use crate::report::{self, MoveReport, Provenance, RunSummary};

/// How a stage's error says the move before a trial ended in a safety stop.
const APPROACH_STOPPED: &str = "safety stop during the move to the contour's start";

/// One trial as `--json` reports it.
#[derive(Debug, Serialize)]
struct TrialLine {
    trial: u32,
    /// The trial's seed.
    seed: u64,
    completed: bool,
    ate_um: f64,
    contour_max_um: f64,
    /// `learned`, `guarded` or `held`; absent for a trial ended by a safety stop.
    #[serde(skip_serializing_if = "Option::is_none")]
    after: Option<Step>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stop: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    log: Option<String>,
}

#[derive(Debug, Serialize)]
struct SeriesLine {
    trials: Vec<TrialLine>,
    best_trial: Option<usize>,
    guarded_at: Option<usize>,
    /// Where the feed-forward was saved, and over how many trials in all it was learned.
    ilc_out: Option<String>,
    trials_learned: u32,
}

/// `xytune run --trials N`: exit status 0 when every trial completed, 3 when a safety stop
/// ended the series.
pub fn run_trials(args: &RunArgs, trials: u32) -> Result<ExitCode> {
    let mut s = load_scenario(&args.scenario)?;
    let Some(ilc) = s.ilc.as_mut() else {
        return Err(InvalidInput(
            "--trials needs a scenario with an `ilc` section (the learning law; docs/ilc.md)"
                .into(),
        )
        .into());
    };
    ilc.trials = trials;
    s.validate()?;
    let stage = parse_stage(&args.stage)?;
    if args.lockstep && !matches!(stage, StageArg::Sim) {
        return Err(InvalidInput("--lockstep needs --stage sim".into()).into());
    }
    let limits = super::limits::for_run(&s, args.limits.as_deref())?;
    let mut learner = Learner::new(&s)?;
    let learned_before = match &args.ilc_from {
        Some(path) => resume(&mut learner, &s, path)?,
        None => 0,
    };
    if let Some(root) = &args.log {
        // Checked before the first trial, not after the last.
        std::fs::create_dir_all(root)
            .with_context(|| format!("cannot create the log directory {}", root.display()))?;
    }
    let (opts, spin) = run_options(args, &s);
    let mut completed = 0;
    let save = |trial: u32, ff: &FeedForward| -> Result<(), String> {
        completed = trial + 1;
        let Some(out) = &args.ilc_out else {
            return Ok(());
        };
        let file = SavedFeedForward::new(ff, s.control_period, learned_before + trial + 1);
        let json = serde_json::to_vec(&file).map_err(|e| e.to_string())?;
        runlog::write_atomic(out, &json).map_err(|e| format!("{}: {e}", out.display()))
    };
    let series = match &stage {
        StageArg::Sim => {
            let stage_for =
                |_: u32, trial: &Scenario| simulated_stage(trial).map_err(|e| e.to_string());
            if args.lockstep {
                stage_trials::run_series(
                    &mut learner,
                    limits,
                    stage_for,
                    MockClock::new(),
                    &opts,
                    save,
                )
            } else {
                let clock = MonotonicClock::new(spin);
                stage_trials::run_series(&mut learner, limits, stage_for, clock, &opts, save)
            }
        }
        StageArg::Udp(addr) => {
            let clock = MonotonicClock::new(spin);
            let link = RefCell::new(connect_udp(addr, &s, clock)?);
            let start = xytune_core::control_loop::ControlLoop::new(&s)?
                .plan()
                .sample(0.0)
                .pos;
            let start = [start[0], start[1]];
            // Refused before anything moves when the start cannot be reached safely.
            approach(&s, link.borrow().last_position(), start, &limits)
                .map_err(|e| InvalidInput(format!("cannot reach the contour's start: {e}")))?;
            // Each trial begins with the move from where the last one left the stage.
            let stage_for = |_: u32, trial: &Scenario| {
                let mut l = link.borrow_mut();
                let from = l.last_position();
                match move_stage(trial, &mut *l, from, start, limits, clock, &opts) {
                    Ok(Some(MoveReport {
                        stop: Some(stop), ..
                    })) => Err(format!("{APPROACH_STOPPED}: {stop}")),
                    Ok(_) => Ok(Borrowed(l)),
                    Err(e) => Err(e.to_string()),
                }
            };
            stage_trials::run_series(&mut learner, limits, stage_for, clock, &opts, save)
        }
    }
    .map_err(|e| match e {
        SeriesError::Setup(e) => setup_error(e),
        other => anyhow::Error::from(other),
    });
    let series = match series {
        Ok(series) => series,
        Err(e) if e.to_string().contains(APPROACH_STOPPED) => {
            eprintln!("xytune: {e}; the series ended there");
            return Ok(ExitCode::from(EXIT_SAFETY_STOP));
        }
        Err(e) => return Err(e),
    };
    report_series(
        args,
        &s,
        &learner,
        &series,
        learned_before + completed,
        limits,
    )
}

fn report_series(
    args: &RunArgs,
    s: &Scenario,
    learner: &Learner,
    series: &Series,
    trials_learned: u32,
    limits: xytune_core::safety::SafetyLimits,
) -> Result<ExitCode> {
    let provenance = Provenance::of_this_process(limits);
    let mut lines = Vec::new();
    for (i, t) in series.trials.iter().enumerate() {
        let m = report::metrics(&t.scenario, &t.report.trace, ScoringWindow::default())?;
        let log = match &args.log {
            Some(root) => {
                let summary = RunSummary::new(&args.stage, &t.scenario, &m, &t.report, None, None)
                    .with_provenance(&provenance);
                let json = serde_json::to_string_pretty(&summary)?;
                let dir = runlog::write_run_log(
                    root,
                    &t.scenario.to_token(),
                    &t.report.trace,
                    &t.report.events,
                    &json,
                )
                .with_context(|| format!("cannot write the run log under {}", root.display()))?;
                Some(dir.display().to_string())
            }
            None => None,
        };
        let scored = t.metrics.unwrap_or(m);
        lines.push(TrialLine {
            trial: i as u32,
            seed: t.scenario.seed,
            completed: t.report.stop.is_none(),
            ate_um: scored.ate * 1e6,
            contour_max_um: scored.contour_max * 1e6,
            after: t.step,
            stop: t.report.stop_message.clone(),
            log,
        });
    }
    let out = SeriesLine {
        trials: lines,
        best_trial: learner.best_trial(),
        guarded_at: learner.guarded_at(),
        ilc_out: args.ilc_out.as_ref().map(|p| p.display().to_string()),
        trials_learned,
    };
    if args.json {
        report::print_json(&out)?;
    } else {
        println!("scenario    {}", s.name);
        println!("trial   ATE µm   contour max µm   then");
        for l in &out.trials {
            let then = match (&l.stop, l.after) {
                (Some(stop), _) => format!("safety stop: {stop}"),
                (None, Some(Step::Learned)) => "learned".into(),
                (None, Some(Step::Guarded)) => "guard: learning stopped, best kept".into(),
                (None, Some(Step::Held)) | (None, None) => "held".into(),
            };
            println!(
                "{:5} {:8.3} {:16.3}   {then}",
                l.trial, l.ate_um, l.contour_max_um
            );
        }
        if let Some(p) = &out.ilc_out {
            println!("feed-forward saved to {p} (learned over {trials_learned} trials)");
        }
    }
    match series.stop {
        Some((trial, e)) => {
            eprintln!("xytune: safety stop in trial {trial}: {e}; the series ended there");
            Ok(ExitCode::from(EXIT_SAFETY_STOP))
        }
        None => Ok(ExitCode::SUCCESS),
    }
}
