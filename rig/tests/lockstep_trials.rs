//! ILC trials on the simulated stage through the safety supervisor, on a virtual clock:
//! ten trials learn as the simulator's trials do, to the bit; a trial whose link is cut ends
//! the series with a category-0 stop and keeps the last good feed-forward.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use xytune_core::hw::{
    Capabilities, Command, ErrorKind, Feedback, Stage, StageStats, StopCategory,
};
use xytune_core::ilc::trials::{self, Learner, Step};
use xytune_core::ilc::{FeedForward, IlcSpec};
use xytune_core::presets;
use xytune_core::safety::{SafetyLimits, StopReason};
use xytune_core::scenario::Scenario;
use xytune_core::sim_stage::{SimStage, SimStageError};
use xytune_rig::clock::MockClock;
use xytune_rig::simulated_stage;
use xytune_rig::stage_run::RunOptions;
use xytune_rig::stage_trials::run_series;

/// The robustness-ilc preset, 3 s of a 3 s circle, `trials` trials.
fn scenario(trials: u32) -> Scenario {
    let mut s = presets::robustness_ilc();
    s.duration = 3.0;
    s.time_law = xytune_core::timelaw::TimeLaw::Paper { period: 3.0 };
    s.ilc = Some(IlcSpec {
        trials,
        ..s.ilc.unwrap()
    });
    s
}

fn limits(s: &Scenario) -> SafetyLimits {
    let plan = xytune_core::control_loop::ControlLoop::new(s).unwrap();
    SafetyLimits::for_scenario(s, plan.plan())
}

/// The simulated stage, its link cut (every read fails) from cycle `at` on.
struct Cut {
    inner: SimStage,
    at: Option<u64>,
    cycle: u64,
}

impl Stage for Cut {
    type Error = SimStageError;
    fn capabilities(&self) -> Capabilities {
        self.inner.capabilities()
    }
    fn read_feedback(&mut self) -> Result<Feedback, Self::Error> {
        let k = self.cycle;
        self.cycle += 1;
        if self.at.is_some_and(|at| k >= at) {
            return Err(SimStageError(ErrorKind::LinkLost));
        }
        self.inner.read_feedback()
    }
    fn write_command(&mut self, cmd: &Command) -> Result<(), Self::Error> {
        self.inner.write_command(cmd)
    }
    fn stop(&mut self, category: StopCategory) -> Result<(), Self::Error> {
        self.inner.stop(category)
    }
    fn reset(&mut self) -> Result<(), Self::Error> {
        self.inner.reset()
    }
    fn statistics(&self) -> StageStats {
        self.inner.statistics()
    }
}

#[test]
fn ten_trials_through_the_supervisor_learn_as_the_simulator_does() {
    let s = scenario(10);
    let mut learner = Learner::new(&s).unwrap();
    let mut saved: Vec<(u32, FeedForward)> = Vec::new();
    let series = run_series(
        &mut learner,
        limits(&s),
        |_, trial| simulated_stage(trial).map_err(|e| e.to_string()),
        MockClock::new(),
        &RunOptions::new(s.steps()),
        |trial, ff| {
            saved.push((trial, ff.clone()));
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(series.stop, None);
    assert_eq!(series.trials.len(), 10);
    let sim = trials::run(&s).unwrap();
    for (i, t) in series.trials.iter().enumerate() {
        let m = t.metrics.unwrap();
        println!(
            "trial {i}: ATE {:.3} µm, contour max {:.3} µm",
            m.ate * 1e6,
            m.contour_max * 1e6
        );
        assert_eq!(m, sim.metrics[i], "trial {i}");
        assert_eq!(t.step, Some(sim.steps[i]));
        assert_eq!(t.scenario.seed, learner.scenario_of(i as u32).seed);
    }
    assert_eq!(series.trials[9].report.trace, sim.last);
    assert_eq!(saved.len(), 10);
    assert_eq!(saved.last().unwrap().1, sim.feedforward);
    assert!(saved.iter().enumerate().all(|(i, (t, _))| *t == i as u32));
}

#[test]
fn a_cut_link_ends_the_series_and_keeps_the_last_good_feedforward() {
    let s = scenario(5);
    let mut learner = Learner::new(&s).unwrap();
    let mut saved: Vec<FeedForward> = Vec::new();
    let series = run_series(
        &mut learner,
        limits(&s),
        |trial, sc| {
            let at = (trial == 3).then_some(1500);
            Ok(Cut {
                inner: simulated_stage(sc).map_err(|e| e.to_string())?,
                at,
                cycle: 0,
            })
        },
        MockClock::new(),
        &RunOptions::new(s.steps()),
        |_, ff| {
            saved.push(ff.clone());
            Ok(())
        },
    )
    .unwrap();
    let (trial, e) = series.stop.expect("the cut trips");
    assert_eq!(trial, 3);
    assert_eq!(e.category, StopCategory::Cat0);
    assert_eq!(
        e.reason,
        StopReason::Stage {
            kind: ErrorKind::LinkLost
        }
    );
    assert_eq!(series.trials.len(), 4, "trial 4 never ran");
    let cut = &series.trials[3];
    assert_eq!(
        (cut.metrics, cut.step),
        (None, None),
        "nothing learned from it"
    );
    assert!(cut.report.trace.len() < s.steps());
    // Three trials completed and were saved; the last saved is what trial 3 ran with, and
    // the learner still holds it.
    assert_eq!(saved.len(), 3);
    assert_eq!(learner.next_trial(), 3);
    assert_eq!(learner.feedforward(), saved.last().unwrap());
    assert!(learner.feedforward().peak() > 0.0);
    assert!(series.trials[..3]
        .iter()
        .all(|t| t.step == Some(Step::Learned)));
}
