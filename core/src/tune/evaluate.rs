//! Evaluating a candidate: its runs simulated period by period, stopped early on
//! divergence, scored and aggregated as [`super::objective`] describes.

use super::objective::{
    Aggregate, Evaluation, Failure, RunScore, COMPLETED_CAP, EARLY_STOP_BASE, INVALID_PENALTY,
};
use super::plants::PlantVariant;
use super::spec::TuneSpec;
use crate::metrics::{contour_distance, Metrics, ScoringWindow};
use crate::nurbs::ContourPreset;
use crate::scenario::Scenario;
use crate::sim::{Simulation, Trace};

/// The runs of a candidate, in order: for each contour of the spec (or the scenario's own
/// contour if the spec lists none), each plant of its set.
pub fn runs_of(
    spec: &TuneSpec,
    candidate: &Scenario,
) -> Vec<(Option<ContourPreset>, PlantVariant, Scenario)> {
    let contours: Vec<Option<ContourPreset>> = if spec.contours.is_empty() {
        vec![None]
    } else {
        spec.contours.iter().copied().map(Some).collect()
    };
    let mut out = Vec::new();
    for c in contours {
        let on = match c {
            Some(p) => candidate.clone().with_contour(p),
            None => candidate.clone(),
        };
        for v in spec.plants.variants() {
            out.push((c, *v, v.apply(&on)));
        }
    }
    out
}

/// Evaluate `candidate` under `spec`: simulate each run, stopping at the first that
/// diverges. A pure function of its arguments: the same inputs give the same bits on any
/// thread, in any process, natively or in wasm.
///
/// Objective: with every run completed, the aggregated score, capped at [`COMPLETED_CAP`].
/// If run r stops early after d of the candidate's C control periods in all (the runs
/// before it counted whole), the objective is `EARLY_STOP_BASE + COMPLETED_CAP·(1 − d/C)`
/// and the remaining runs are skipped: any failure ranks below any completed candidate,
/// and one that fails later ranks better. An invalid candidate costs [`INVALID_PENALTY`].
pub fn evaluate(spec: &TuneSpec, candidate: &Scenario) -> Evaluation {
    let runs = runs_of(spec, candidate);
    let invalid = |message: String| Evaluation {
        objective: INVALID_PENALTY,
        runs: Vec::new(),
        failure: Some(Failure::Invalid { message }),
        cycles: 0,
    };
    for (_, _, s) in &runs {
        if let Err(e) = s.validate() {
            return invalid(e.to_string());
        }
    }
    let total: u64 = runs.iter().map(|(_, _, s)| s.steps() as u64).sum();
    let mut done = 0u64;
    let mut scores = Vec::with_capacity(runs.len());
    for (r, (contour, plant, s)) in runs.iter().enumerate() {
        match run_one(s, spec, r) {
            Ok((metrics, chattering_rms, cycles)) => {
                done += cycles;
                let o = &spec.objective;
                let score = o.index.of(&metrics)
                    + o.effort_weight * metrics.effort
                    + o.chattering_weight * chattering_rms;
                if !score.is_finite() {
                    return early(
                        scores,
                        Failure::NonFinite {
                            run: r,
                            cycle: cycles,
                        },
                        done,
                        total,
                    );
                }
                scores.push(RunScore {
                    contour: *contour,
                    plant: *plant,
                    metrics,
                    chattering_rms,
                    score,
                });
            }
            Err((failure, cycles)) => {
                done += cycles;
                return early(scores, failure, done, total);
            }
        }
    }
    let values = scores.iter().map(|r| r.score);
    let objective = match spec.objective.aggregate {
        Aggregate::Mean => values.sum::<f64>() / scores.len().max(1) as f64,
        Aggregate::Worst => values.fold(0.0, f64::max),
    };
    Evaluation {
        objective: objective.min(COMPLETED_CAP),
        runs: scores,
        failure: None,
        cycles: done,
    }
}

fn early(runs: Vec<RunScore>, failure: Failure, done: u64, total: u64) -> Evaluation {
    let progress = if total == 0 {
        0.0
    } else {
        done as f64 / total as f64
    };
    Evaluation {
        objective: EARLY_STOP_BASE + COMPLETED_CAP * (1.0 - progress.clamp(0.0, 1.0)),
        runs,
        failure: Some(failure),
        cycles: done,
    }
}

/// Simulate one (validated) run period by period; its metrics, chattering RMS and
/// periods run, or why and when it stopped.
fn run_one(
    s: &Scenario,
    spec: &TuneSpec,
    run: usize,
) -> Result<(Metrics, f64, u64), (Failure, u64)> {
    let invalid = |e: String| (Failure::Invalid { message: e }, 0);
    let curve = s.contour.build().map_err(|e| invalid(e.to_string()))?;
    let mut sim = Simulation::new(s).map_err(|e| invalid(e.to_string()))?;
    let steps = s.steps();
    let (lo, hi) = curve.domain();
    let search = 0.05 * (hi - lo);
    let limit = spec.stop.contour_limit;
    let i_max = s.plant.current_limit;
    let mut trace = Trace::with_capacity(steps);
    let mut saturated = 0u32;
    for k in 0..steps {
        let rec = sim.step();
        let cycle = k as u64 + 1;
        let [ux, uy] = rec.command.current;
        let (x, y) = (rec.feedback.pos[0], rec.feedback.pos[1]);
        if !(ux.is_finite() && uy.is_finite() && x.is_finite() && y.is_finite()) {
            return Err((Failure::NonFinite { run, cycle }, cycle));
        }
        // The contour error is at most the tracking error: only look for it when the
        // tracking error is over the limit.
        let (ex, ey) = (rec.reference.pos[0] - x, rec.reference.pos[1] - y);
        if libm::hypot(ex, ey) > limit
            && contour_distance(&curve, crate::Vec2::new(x, y), rec.param, search) > limit
        {
            return Err((Failure::ContourError { run, cycle }, cycle));
        }
        if ux.abs() >= i_max || uy.abs() >= i_max {
            saturated += 1;
            if saturated >= spec.stop.saturation_cycles {
                return Err((Failure::Saturated { run, cycle }, cycle));
            }
        } else {
            saturated = 0;
        }
        trace.push(&rec);
    }
    let metrics = Metrics::of_window(&trace, &curve, spec.window);
    Ok((metrics, chattering_rms(&trace, spec.window), steps as u64))
}

/// RMS over the scored samples of the command's change from the previous period,
/// √(mean(Δu_x² + Δu_y²)), A (0 with fewer than two scored samples).
pub fn chattering_rms(trace: &Trace, window: ScoringWindow) -> f64 {
    let scored = window.range(&trace.t);
    let (i0, i1) = (scored.start.max(1), scored.end);
    let n = i1.saturating_sub(i0);
    if n == 0 {
        return 0.0;
    }
    let sum: f64 = (i0..i1)
        .map(|i| {
            let dx = trace.ux[i] - trace.ux[i - 1];
            let dy = trace.uy[i] - trace.uy[i - 1];
            dx * dx + dy * dy
        })
        .sum();
    (sum / n as f64).sqrt()
}
