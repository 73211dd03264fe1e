//! Resuming an edited scenario from the last checkpoint before its reference changes.
//!
//! A NURBS contour has local support: dragging one control point changes the reference
//! only over a few knot spans, and until the reference first changes, the run of the
//! edited scenario is the run of the old one. [`Rerun`] keeps the last run's trace, its
//! reference samples and a checkpoint of the whole simulation every few hundred periods;
//! for a scenario that differs from the last one only in its contour, time law or
//! duration, it compares the new reference with the old one period by period (bit for
//! bit) and continues from the last checkpoint before the first difference. Anything
//! else that changed (a gain, the plant, the seed...) means a run from the start.
//!
//! The result is the same trace, to the bit, as [`crate::sim::run`] of the scenario (the
//! state at a checkpoint is a function of the scenario's other fields and the reference
//! samples before it, all of which are the same); the tests check this for edits all
//! over the contour.

use crate::nurbs::NurbsSpec;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::{Simulation, Trace};
use crate::timelaw::{Reference, ReferencePlan, TimeLaw};

/// Periods between checkpoints, at least.
const CHECKPOINT_EVERY: usize = 250;
/// Checkpoints per run, at most (longer runs space them further apart).
const MAX_CHECKPOINTS: usize = 64;

/// One period's reference as bits: position, velocity, acceleration (x, y) and the curve
/// parameter. Compared bit for bit, so that even −0.0 against 0.0 counts as a change.
type ReferenceBits = [u64; 7];

fn bits(r: &Reference, param: f64) -> ReferenceBits {
    [
        r.pos[0].to_bits(),
        r.pos[1].to_bits(),
        r.vel[0].to_bits(),
        r.vel[1].to_bits(),
        r.acc[0].to_bits(),
        r.acc[1].to_bits(),
        param.to_bits(),
    ]
}

/// The reference of `plan` at `t` as the control loop samples it.
fn reference_bits(plan: &ReferencePlan, t: f64) -> ReferenceBits {
    bits(&plan.sample(t), plan.param_at(t))
}

/// What the last run leaves for the next one.
#[derive(Debug, Clone)]
struct Kept {
    /// The scenario with the fields a resumed run may differ in set to fixed values.
    rest: String,
    trace: Trace,
    references: Vec<ReferenceBits>,
    /// The simulation before period `k`, for some `k ≥ 1`, in increasing `k`.
    checkpoints: Vec<(usize, Simulation)>,
    /// Each trial's indices when the run was a series of ILC trials (empty otherwise).
    trials: Vec<crate::metrics::Metrics>,
}

/// The scenario's fields other than the contour, time law, duration and name, as JSON
/// (which tells −0.0 from 0.0 and every other bit of a number apart).
fn rest_of(s: &Scenario) -> String {
    let mut rest = s.clone();
    rest.name.clear();
    rest.contour = NurbsSpec {
        degree: 0,
        points: Vec::new(),
        weights: Vec::new(),
        knots: Vec::new(),
    };
    rest.time_law = TimeLaw::Paper { period: 1.0 };
    rest.duration = 0.0;
    rest.to_json()
}

/// How a [`Rerun::run`] went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resumed {
    /// Periods taken from the previous run unchanged (0: a run from the start).
    pub reused: usize,
    /// Periods in the run.
    pub periods: usize,
}

/// Runs scenarios one after another, each from the last checkpoint its predecessor
/// shares with it (see the module documentation).
#[derive(Debug, Clone, Default)]
pub struct Rerun {
    kept: Option<Kept>,
}

impl Rerun {
    /// Nothing kept yet: the first run is from the start.
    pub fn new() -> Self {
        Rerun::default()
    }

    /// Each trial's indices of the last run when it was a series of ILC trials (in the
    /// scenario's scoring window), else none.
    pub fn trials(&self) -> &[crate::metrics::Metrics] {
        self.kept.as_ref().map_or(&[], |k| &k.trials)
    }

    /// Validate and run `scenario`, reusing what the previous run shares with it. The
    /// trace is the one [`crate::sim::run`] gives for it (with an `ilc` section, the last
    /// trial's, as [`crate::ilc::trials::run`] gives it). On an invalid scenario the
    /// previous run stays kept.
    pub fn run(&mut self, scenario: &Scenario) -> Result<(&Trace, Resumed), ScenarioError> {
        if scenario.ilc.is_some() {
            // A series of ILC trials: each trial depends on the whole of the one before, so
            // nothing is resumed; the trace is the last trial's ([`crate::ilc::trials`]).
            let trials = crate::ilc::trials::run(scenario)?;
            let periods = trials.last.len();
            let kept = self.kept.insert(Kept {
                rest: rest_of(scenario),
                trace: trials.last,
                references: Vec::new(),
                checkpoints: Vec::new(),
                trials: trials.metrics,
            });
            return Ok((&kept.trace, Resumed { reused: 0, periods }));
        }
        let fresh = Simulation::new(scenario)?;
        let steps = scenario.steps();
        let every = CHECKPOINT_EVERY.max(steps.div_ceil(MAX_CHECKPOINTS));
        let rest = rest_of(scenario);
        let period = scenario.control_period;
        let (mut sim, mut trace, mut references, mut checkpoints, start) =
            match self.kept.take().filter(|k| k.rest == rest) {
                Some(mut kept) => {
                    // Periods whose reference is unchanged, from the start.
                    let plan = fresh.control().plan();
                    let limit = kept.references.len().min(steps);
                    let same = (0..limit)
                        .take_while(|&k| {
                            reference_bits(plan, k as f64 * period) == kept.references[k]
                        })
                        .count();
                    kept.checkpoints.retain(|(k, _)| *k <= same);
                    match kept.checkpoints.last() {
                        Some((k, cp)) => {
                            let k = *k;
                            let sim = cp.clone().with_plan_of(fresh);
                            kept.references.truncate(k);
                            kept.trace.truncate(k);
                            (sim, kept.trace, kept.references, kept.checkpoints, k)
                        }
                        None => (
                            fresh,
                            Trace::with_capacity(steps),
                            Vec::new(),
                            Vec::new(),
                            0,
                        ),
                    }
                }
                None => (
                    fresh,
                    Trace::with_capacity(steps),
                    Vec::new(),
                    Vec::new(),
                    0,
                ),
            };
        for k in start..steps {
            if k > 0 && k % every == 0 && checkpoints.last().is_none_or(|(c, _)| *c < k) {
                checkpoints.push((k, sim.clone()));
            }
            let record = sim.step();
            references.push(bits(&record.reference, record.param));
            trace.push(&record);
        }
        let kept = self.kept.insert(Kept {
            rest,
            trace,
            references,
            checkpoints,
            trials: Vec::new(),
        });
        Ok((
            &kept.trace,
            Resumed {
                reused: start,
                periods: steps,
            },
        ))
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::presets;
    use crate::scenario::ControllerKind;
    use proptest::prelude::*;

    fn short(mut s: Scenario) -> Scenario {
        s.duration = 2.0;
        s.time_law = TimeLaw::Paper { period: 2.0 };
        s
    }

    fn full(s: &Scenario) -> Trace {
        crate::sim::run(s).expect("a valid scenario")
    }

    #[test]
    fn an_edit_late_in_the_contour_reuses_the_start_and_gives_the_full_run() {
        let mut a = short(presets::reproduction());
        let mut rerun = Rerun::new();
        let (t, r) = rerun.run(&a).expect("valid");
        assert_eq!(r.reused, 0);
        assert_eq!(*t, full(&a));
        // The circle's last span: the first ~3/4 of the run is unchanged.
        let n = a.contour.points.len();
        a.contour.points[n - 2][0] += 2e-3;
        let (t, r) = rerun.run(&a).expect("valid");
        assert!(r.reused >= r.periods / 2, "{r:?}");
        assert_eq!(*t, full(&a));
    }

    #[test]
    fn other_edits_run_from_the_start() {
        let a = short(presets::reproduction());
        let mut rerun = Rerun::new();
        rerun.run(&a).expect("valid");
        let mut b = a.clone();
        b.gains.cmac.eta *= 1.5;
        let (t, r) = rerun.run(&b).expect("valid");
        assert_eq!(r.reused, 0);
        assert_eq!(*t, full(&b));
        let c = b.clone().with_controller(ControllerKind::PidFf);
        let (t, r) = rerun.run(&c).expect("valid");
        assert_eq!(r.reused, 0);
        assert_eq!(*t, full(&c));
    }

    #[test]
    fn a_longer_run_continues_a_shorter_one() {
        let a = short(presets::reproduction());
        let mut rerun = Rerun::new();
        rerun.run(&a).expect("valid");
        let mut b = a.clone();
        b.duration = 3.0;
        let (t, r) = rerun.run(&b).expect("valid");
        assert!(r.reused >= 1750, "{r:?}");
        assert_eq!(*t, full(&b));
        // And a shorter one is a prefix.
        let (t, _) = rerun.run(&a).expect("valid");
        assert_eq!(*t, full(&a));
    }

    #[test]
    fn an_invalid_scenario_keeps_the_last_run() {
        let a = short(presets::reproduction());
        let mut rerun = Rerun::new();
        rerun.run(&a).expect("valid");
        let mut bad = a.clone();
        bad.contour.weights[1] = f64::NAN;
        assert!(rerun.run(&bad).is_err());
        let mut b = a.clone();
        let n = b.contour.points.len();
        b.contour.points[n - 2][1] -= 1e-3;
        let (t, r) = rerun.run(&b).expect("valid");
        assert!(r.reused > 0, "{r:?}");
        assert_eq!(*t, full(&b));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        /// A sequence of control-point moves, feed-rate changes and duration changes,
        /// each re-run from its predecessor, always gives the run from the start.
        #[test]
        fn resumed_runs_equal_full_runs(
            edits in proptest::collection::vec((0usize..64, -2e-3f64..2e-3, 0u8..4), 1..4),
            feed in prop::bool::ANY,
        ) {
            let mut s = short(presets::for_contour(crate::nurbs::ContourPreset::Star));
            s.controller = ControllerKind::Dfcmacsmc;
            if feed {
                s.time_law = TimeLaw::Feedrate { feed: 0.05, accel: 0.5, jerk: 10.0 };
            }
            let mut rerun = Rerun::new();
            rerun.run(&s).expect("valid");
            for (i, d, kind) in edits {
                match kind {
                    0 | 1 => {
                        let k = i % s.contour.points.len();
                        s.contour.points[k][kind as usize] += d;
                    }
                    2 => s.duration = 1.5 + d.abs() * 500.0,
                    _ => {
                        let k = i % s.contour.weights.len();
                        s.contour.weights[k] *= 1.0 + d * 100.0;
                    }
                }
                let (t, _) = rerun.run(&s).expect("valid");
                prop_assert!(*t == full(&s), "differs after editing with {i} {d} {kind}");
            }
        }
    }
}
