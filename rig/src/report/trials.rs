//! The report of a series of ILC trials ([`xytune_core::ilc`]).

use serde::Serialize;
use xytune_core::ilc::trials::{Step, Trials};
use xytune_core::study::Indices;

/// One trial of a series, in the report's units.
#[derive(Debug, Serialize)]
pub struct TrialReport {
    /// Trial number, from 0 (the run with no learned feed-forward).
    trial: usize,
    /// The trial's indices in µm, A and A/s.
    #[serde(flatten)]
    indices: Indices,
    /// What the learner did after the trial: `learned`, `guarded` or `held`.
    after: Step,
}

/// The series as a whole.
#[derive(Debug, Serialize)]
pub struct SeriesReport {
    /// Trial with the lowest ATE, from 0.
    pub best_trial: usize,
    /// The trial at which the divergence guard stopped learning, if it did.
    guarded_at: Option<usize>,
    /// Largest |u_ff| of the feed-forward a next trial would run with, A.
    feedforward_peak_a: f64,
}

impl TrialReport {
    /// Each trial of `t`, in order.
    pub fn all(t: &Trials) -> Vec<TrialReport> {
        t.metrics
            .iter()
            .zip(&t.steps)
            .enumerate()
            .map(|(trial, (m, after))| TrialReport {
                trial,
                indices: Indices::of(m),
                after: *after,
            })
            .collect()
    }
}

impl SeriesReport {
    /// The outcome of `t`.
    pub fn of(t: &Trials) -> SeriesReport {
        SeriesReport {
            best_trial: t.best,
            guarded_at: t.guarded_at,
            feedforward_peak_a: t.feedforward.peak(),
        }
    }
}

/// "first → last (best b at trial i)" of the ATE over `trials`, the best being trial `best`.
pub fn ate_summary(trials: &[TrialReport], best: usize) -> Option<String> {
    let (first, last) = (trials.first()?, trials.last()?);
    Some(format!(
        "{:.3} → {:.3} (best {:.3} at trial {best})",
        first.indices.ate_um,
        last.indices.ate_um,
        trials.get(best).map_or(f64::NAN, |b| b.indices.ate_um)
    ))
}

/// Print a series' trials as `xytune sim` does: one line per trial.
pub fn print_trials(t: &Trials) {
    println!("trial   ATE µm   max µm   contour max µm   then");
    for (i, (m, after)) in t.metrics.iter().zip(&t.steps).enumerate() {
        let after = match after {
            Step::Learned => "learned",
            Step::Guarded => "guard: learning stopped, best kept",
            Step::Held => "held",
        };
        let best = if i == t.best { " (best)" } else { "" };
        println!(
            "{i:5} {:8.3} {:8.3} {:16.3}   {after}{best}",
            m.ate * 1e6,
            m.max * 1e6,
            m.contour_max * 1e6
        );
    }
    println!(
        "last trial below; learned feed-forward peaks at {:.4} A",
        t.feedforward.peak()
    );
}
