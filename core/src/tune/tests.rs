#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::objective::{COMPLETED_CAP, EARLY_STOP_BASE, INVALID_PENALTY};
use super::*;
use crate::nurbs::ContourPreset;
use crate::presets;
use crate::scenario::Scenario;

/// The reproduction preset cut to `seconds`.
fn short(seconds: f64) -> Scenario {
    let mut s = presets::reproduction();
    s.duration = seconds;
    s
}

fn drive(tuner: &mut Tuner) {
    let spec = tuner.spec().clone();
    while !tuner.is_done() {
        let values: Vec<f64> = tuner
            .ask()
            .iter()
            .map(|c| evaluate(&spec, &c.scenario).objective)
            .collect();
        tuner.tell(&values).unwrap();
    }
}

#[test]
fn penalties_rank_below_every_completed_run_and_later_failures_rank_better() {
    let spec = TuneSpec::new(
        short(0.5),
        vec![FreeParam::new("gains.cmac.c1", Scale::Linear)],
    );
    let good = evaluate(&spec, &spec.base);
    assert!(good.failure.is_none(), "{good:?}");
    assert!(
        good.objective > 0.0 && good.objective < 1e-4,
        "{}",
        good.objective
    );
    assert_eq!(good.runs.len(), 1);
    assert_eq!(good.cycles, 500);
    // A learning rate far too high: the network blows up and the run is stopped.
    let diverging = |r1: f64| {
        let mut s = spec.base.clone();
        s.gains.cmac.r1 = r1;
        evaluate(&spec, &s)
    };
    let fast = diverging(1e5);
    let slow = diverging(300.0);
    for e in [&fast, &slow] {
        assert!(e.failure.is_some(), "{e:?}");
        assert!(e.objective > EARLY_STOP_BASE && e.objective <= EARLY_STOP_BASE + COMPLETED_CAP);
        assert!(e.cycles < 500, "{}", e.cycles);
    }
    assert!(fast.cycles < slow.cycles, "{} {}", fast.cycles, slow.cycles);
    assert!(
        slow.objective < fast.objective,
        "failing later ranks better"
    );
    // Saturation: a 10 mA current limit cannot hold the load.
    let mut weak = spec.base.clone();
    weak.plant.current_limit = 0.01;
    let sat = evaluate(&spec, &weak);
    assert!(
        matches!(sat.failure, Some(Failure::Saturated { cycle: 200, .. })),
        "{sat:?}"
    );
    // Invalid: the worst of all.
    let mut bad = spec.base.clone();
    bad.gains.cmac.c1 = -1.0;
    let inv = evaluate(&spec, &bad);
    assert_eq!(inv.objective, INVALID_PENALTY);
    assert!(
        matches!(&inv.failure, Some(Failure::Invalid { message }) if message.contains("gains.cmac.c1"))
    );
    assert!(INVALID_PENALTY > fast.objective);
}

#[test]
fn runs_cover_contours_times_plants_and_aggregate_by_mean_or_worst() {
    // PID+FF: the shipped CMAC gains diverge under the loop-delay variant.
    let mut spec = TuneSpec::new(
        short(0.3).with_controller(crate::scenario::ControllerKind::PidFf),
        vec![FreeParam::new("gains.pid_x.kp", Scale::Linear)],
    );
    spec.contours = vec![ContourPreset::Circle, ContourPreset::Star];
    spec.plants = PlantSet::Robust;
    let mean = evaluate(&spec, &spec.base);
    assert!(mean.failure.is_none(), "{:?}", mean.failure);
    assert_eq!(mean.runs.len(), 16);
    assert_eq!(mean.runs[0].contour, Some(ContourPreset::Circle));
    assert_eq!(mean.runs[15].plant, PlantVariant::LoopDelay);
    assert_eq!(mean.runs[15].contour, Some(ContourPreset::Star));
    let scores: Vec<f64> = mean.runs.iter().map(|r| r.score).collect();
    let avg = scores.iter().sum::<f64>() / 16.0;
    assert!(
        (mean.objective - avg).abs() <= 1e-18,
        "{} {avg}",
        mean.objective
    );
    spec.objective.aggregate = Aggregate::Worst;
    let worst = evaluate(&spec, &spec.base);
    assert_eq!(worst.objective, scores.iter().copied().fold(0.0, f64::max));
    // Weights add the effort and chattering terms.
    spec.objective = Objective {
        index: Index::ContourMax,
        aggregate: Aggregate::Mean,
        effort_weight: 1e-6,
        chattering_weight: 1e-5,
    };
    let w = evaluate(&spec, &spec.base);
    let r = &w.runs[0];
    let expected = r.metrics.contour_max + 1e-6 * r.metrics.effort + 1e-5 * r.chattering_rms;
    assert_eq!(r.score, expected);
    assert!(r.chattering_rms > 0.0 && r.metrics.effort > 0.0);
}

#[test]
fn a_tune_is_a_pure_function_of_its_spec() {
    let mut spec = TuneSpec::new(
        short(0.2),
        vec![
            FreeParam::bounded("gains.cmac.c1", Scale::Log, 30.0, 3000.0),
            FreeParam::bounded("gains.cmac.eta", Scale::Log, 1.0, 1000.0),
        ],
    );
    spec.budget = 20;
    spec.seed = 5;
    let run = |spec: &TuneSpec| {
        let mut t = Tuner::new(spec.clone()).unwrap();
        drive(&mut t);
        t
    };
    let mut a = run(&spec);
    assert!(a.ask().is_empty(), "the budget is spent");
    // Through JSON, as a browser would post it.
    let b = run(&serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap());
    let (ba, bb) = (a.best().unwrap(), b.best().unwrap());
    assert_eq!(ba.objective.to_bits(), bb.objective.to_bits());
    assert_eq!(ba.candidate, bb.candidate);
    assert_eq!(a.history(), b.history());
    assert_eq!(a.evaluations(), 20);
    assert_eq!(a.history().len(), 20);
    assert!(a.history().windows(2).all(|w| w[1].best <= w[0].best));
    spec.seed = 6;
    let c = run(&spec);
    assert_ne!(c.best().unwrap().candidate.values, ba.candidate.values);
}

#[test]
fn ask_and_tell_keep_candidates_and_budget_in_order() {
    let mut spec = TuneSpec::new(
        short(0.05),
        vec![FreeParam::bounded(
            "gains.cmac.c1",
            Scale::Log,
            30.0,
            3000.0,
        )],
    );
    spec.budget = 10;
    let mut t = Tuner::new(spec.clone()).unwrap();
    assert_eq!(t.population(), 4);
    let start = t.ask();
    assert_eq!(start.len(), 1, "the start point first");
    assert_eq!(start[0].scenario, spec.base);
    assert_eq!(start[0].values, [300.0]);
    t.tell(&[4.0]).unwrap();
    let first = t.ask();
    assert_eq!(first, t.ask(), "asking again gives the same generation");
    assert_eq!(
        first.iter().map(|c| c.index).collect::<Vec<_>>(),
        [1, 2, 3, 4]
    );
    for c in &first {
        assert!(c.unit.iter().all(|u| (0.0..=1.0).contains(u)));
        assert_eq!(c.scenario.gains.cmac.c1, c.values[0]);
    }
    assert!(matches!(
        t.tell(&[1.0; 3]),
        Err(TuneError::TellMismatch {
            expected: 4,
            got: 3
        })
    ));
    t.tell(&[4.0, 3.0, f64::NAN, 5.0]).unwrap();
    assert_eq!(t.failures(), 1, "NaN counts as invalid");
    assert_eq!(t.best().unwrap().candidate.index, 2);
    assert_eq!(t.tell(&[]), Err(TuneError::NothingAsked));
    let _ = t.ask();
    t.tell(&[1.0; 4]).unwrap();
    let last = t.ask();
    assert_eq!(last.len(), 1, "the budget cuts the last generation");
    t.tell(&[0.5]).unwrap();
    assert!(t.is_done());
    assert_eq!(t.best().unwrap().objective, 0.5);
    assert_eq!(t.history().len(), 10);
    assert_eq!(t.history()[0].best, 4.0);
}

#[test]
fn spec_errors() {
    let base = short(0.1);
    let free = vec![FreeParam::new("gains.cmac.c1", Scale::Linear)];
    let mut spec = TuneSpec::new(base.clone(), free.clone());
    spec.budget = 0;
    assert_eq!(Tuner::new(spec).unwrap_err(), TuneError::ZeroBudget);
    let mut spec = TuneSpec::new(base.clone(), free.clone());
    spec.sigma0 = 0.0;
    assert!(Tuner::new(spec).unwrap_err().to_string().contains("sigma0"));
    let mut bad = base.clone();
    bad.plant.x.mass = -1.0;
    let e = Tuner::new(TuneSpec::new(bad, free)).unwrap_err();
    assert!(e.to_string().contains("plant.x.mass"), "{e}");
    let e = Tuner::new(TuneSpec::new(
        base,
        vec![FreeParam::new("nonesuch.c1", Scale::Linear)],
    ))
    .unwrap_err();
    assert_eq!(e.to_string(), "nonesuch.c1: unknown field");
}
