#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use xytune_core::presets;
use xytune_core::tune::evaluate;

fn short(seconds: f64) -> Scenario {
    let mut s = presets::reproduction();
    s.duration = seconds;
    s
}

#[test]
fn the_free_gains_follow_the_controller() {
    let mut s = presets::reproduction();
    let cmac = [
        "gains.cmac.r1",
        "gains.cmac.c1",
        "gains.cmac.eta",
        "gains.cmac.e_range",
        "gains.cmac.edot_range",
    ];
    s.gains.cmac.switching = Switching::Sign;
    assert_eq!(free_paths(&s), cmac);
    s.gains.cmac.switching = Switching::Boundary { phi: 5e-3 };
    assert_eq!(free_paths(&s).len(), 6);
    assert_eq!(free_paths(&s)[3], "gains.cmac.switching.phi");
    s.controller = ControllerKind::CmacSmc;
    assert_eq!(free_paths(&s).len(), 6);
    s.controller = ControllerKind::PidFf;
    assert_eq!(free_paths(&s).len(), 6);
    assert!(free_paths(&s)
        .iter()
        .all(|p| p.ends_with(".kp") || p.ends_with(".ki") || p.ends_with(".kd")));
    s.controller = ControllerKind::Smc;
    assert_eq!(
        free_paths(&s),
        ["gains.smc.c1", "gains.smc.eta", "gains.smc.phi"]
    );
    // Every one is a dashboard field, and every one is tunable by the core.
    for kind in ControllerKind::ALL {
        s.controller = kind;
        assert_eq!(free_fields(&s).len(), free_paths(&s).len(), "{kind:?}");
        let spec = TuneSettings::new(&s).spec(&s).unwrap();
        assert_eq!(spec.free.len(), free_paths(&s).len(), "{kind:?}");
    }
}

#[test]
fn the_settings_become_a_spec_in_si_units() {
    let s = presets::reproduction();
    let mut t = TuneSettings::new(&s);
    for f in free_fields(&s) {
        t.update(&f, &s, |c| c.free = f.key == "gains.cmac.e_range");
    }
    let e = field_of("gains.cmac.e_range").unwrap();
    t.update(&e, &s, |c| {
        c.min = "5".into(); // µm
        c.max = "2,5e3".into();
        c.scale = Scale::Linear;
    });
    // A comma is ambiguous (decimal mark or thousands separator): refused, never guessed.
    let refused = t.spec(&s).unwrap_err();
    assert!(refused.contains("comma"), "{refused}");
    t.update(&e, &s, |c| {
        c.max = "2.5e3".into();
        c.scale = Scale::Linear;
    });
    t.contours = [false, true, false, true];
    t.plants = PlantSet::Robust;
    t.index = Index::ContourMax;
    t.aggregate = Aggregate::Worst;
    t.budget = " 30 ".into();
    t.seed = "7".into();
    let spec = t.spec(&s).unwrap();
    assert_eq!(spec.free.len(), 1);
    let p = &spec.free[0];
    assert_eq!(p.path, "gains.cmac.e_range");
    assert_eq!(p.scale, Scale::Linear);
    assert!((p.min.unwrap() - 5e-6).abs() < 1e-18);
    assert!((p.max.unwrap() - 2.5e-3).abs() < 1e-15);
    assert_eq!(spec.contours, [ContourPreset::Bowknot, ContourPreset::Star]);
    assert_eq!(spec.plants, PlantSet::Robust);
    assert_eq!(spec.objective.index, Index::ContourMax);
    assert_eq!(spec.objective.aggregate, Aggregate::Worst);
    assert_eq!((spec.budget, spec.seed), (30, 7));
    assert_eq!(spec.base, s);
}

#[test]
fn the_defaults_are_the_core_suggestion_and_the_scenarios_contour() {
    let s = presets::reproduction();
    let t = TuneSettings::new(&s);
    assert_eq!(t.contours, [true, false, false, false]);
    let c1 = field_of("gains.cmac.c1").unwrap();
    let c = t.choice(&c1, &s);
    assert!(c.free);
    assert_eq!(c.scale, Scale::Log);
    let v = s.gains.cmac.c1;
    assert_eq!(parse_number(&c.min).unwrap(), v / 10.0);
    assert_eq!(parse_number(&c.max).unwrap(), v * 10.0);
    let star = s.clone().with_contour(ContourPreset::Star);
    assert_eq!(
        TuneSettings::new(&star).contours,
        [false, false, false, true]
    );
}

#[test]
fn bad_settings_are_refused_with_a_message_naming_what_is_wrong() {
    let s = presets::reproduction();
    let c1 = field_of("gains.cmac.c1").unwrap();
    let refused = |f: &dyn Fn(&mut TuneSettings)| {
        let mut t = TuneSettings::new(&s);
        f(&mut t);
        t.spec(&s).unwrap_err()
    };
    let none = refused(&|t| {
        for f in free_fields(&s) {
            t.update(&f, &s, |c| c.free = false);
        }
    });
    assert!(none.contains("no gain is free"), "{none}");
    let empty = refused(&|t| t.update(&c1, &s, |c| c.max = c.min.clone()));
    assert!(
        empty.contains("Surface slope c₁") && empty.contains("empty range"),
        "{empty}"
    );
    let inverted = refused(&|t| {
        t.update(&c1, &s, |c| {
            c.min = "300".into();
            c.max = "30".into();
        })
    });
    assert!(inverted.contains("above the maximum"), "{inverted}");
    let log0 = refused(&|t| t.update(&c1, &s, |c| c.min = "0".into()));
    assert!(log0.contains("log scale"), "{log0}");
    let text = refused(&|t| t.update(&c1, &s, |c| c.max = "lots".into()));
    assert!(
        text.contains("maximum") && text.contains("not a number"),
        "{text}"
    );
    let outside = refused(&|t| {
        t.update(&c1, &s, |c| {
            c.max = "1e9".into();
        })
    });
    assert!(outside.contains("gains.cmac.c1"), "{outside}");
    let contours = refused(&|t| t.contours = [false; 4]);
    assert!(contours.contains("no training contour"), "{contours}");
    for (b, want) in [
        ("0", "at least 1"),
        ("-3", "not a whole"),
        ("", "not a whole"),
    ] {
        let e = refused(&|t| t.budget = b.into());
        assert!(e.starts_with("budget:") && e.contains(want), "{b:?}: {e}");
    }
    let big = refused(&|t| t.budget = "1000000".into());
    assert!(big.contains("at most"), "{big}");
    let seed = refused(&|t| t.seed = "-1".into());
    assert!(seed.starts_with("seed:"), "{seed}");
}

/// Drive a tune of `spec`, handing back each generation's objectives in the order `order`
/// gives (a permutation of positions), the base's last.
fn drive(spec: &TuneSpec, order: impl Fn(usize) -> Vec<usize>) -> Driver {
    let (mut d, jobs) = Driver::start(spec.clone()).unwrap();
    let mut pending = jobs;
    let base = pending.remove(0);
    assert_eq!(base.index, BASE);
    let mut done = false;
    while !pending.is_empty() {
        let values: Vec<(usize, f64)> = pending
            .iter()
            .map(|j| (j.index, evaluate(spec, &j.scenario).objective))
            .collect();
        let perm = order(values.len());
        let mut next = Vec::new();
        for k in perm {
            let (i, v) = values[k];
            match d.record(i, v).unwrap() {
                Next::Evaluate(jobs) => next = jobs,
                Next::Wait => {}
                Next::Done => done = true,
            }
        }
        pending = next;
    }
    assert!(!done, "not done before the base is in");
    assert_eq!(
        d.record(BASE, evaluate(spec, &base.scenario).objective)
            .unwrap(),
        Next::Done
    );
    assert!(d.is_done());
    d
}

#[test]
fn the_result_does_not_depend_on_the_order_evaluations_come_back_in() {
    let mut spec = TuneSpec::new(
        short(0.1),
        vec![
            FreeParam::bounded("gains.cmac.c1", Scale::Log, 30.0, 3000.0),
            FreeParam::bounded("gains.cmac.eta", Scale::Log, 1.0, 1000.0),
        ],
    );
    spec.budget = 14; // two generations of 6 and one cut to 2
    spec.seed = 3;
    let forward = drive(&spec, |n| (0..n).collect());
    let backward = drive(&spec, |n| (0..n).rev().collect());
    let shuffled = drive(&spec, |n| (0..n).map(|k| (k * 5 + 2) % n).collect());
    assert_eq!(forward.evaluations(), (14, 14));
    assert_eq!(forward.history(), backward.history());
    assert_eq!(forward.history(), shuffled.history());
    assert_eq!(forward.best(), shuffled.best());
    // The same as the core's own loop.
    let mut tuner = Tuner::new(spec.clone()).unwrap();
    while !tuner.is_done() {
        let v: Vec<f64> = tuner
            .ask()
            .iter()
            .map(|c| evaluate(&spec, &c.scenario).objective)
            .collect();
        tuner.tell(&v).unwrap();
    }
    assert_eq!(tuner.history(), forward.history());
    let out = forward.outcome().unwrap();
    assert_eq!(out.before, evaluate(&spec, &spec.base).objective);
    assert_eq!(out.after, tuner.best().unwrap().objective);
    match &out.tuned {
        Some(s) => {
            assert!(out.after < out.before);
            assert_eq!(s, &tuner.best().unwrap().candidate.scenario);
            assert!(!gain_changes(&spec.base, s).is_empty());
        }
        None => assert!(out.after >= out.before),
    }
}

#[test]
fn a_tune_no_better_than_the_base_applies_nothing_and_strays_are_refused() {
    let mut spec = TuneSpec::new(
        short(0.05),
        vec![FreeParam::bounded(
            "gains.cmac.c1",
            Scale::Log,
            30.0,
            3000.0,
        )],
    );
    spec.budget = 3;
    let (mut d, jobs) = Driver::start(spec).unwrap();
    assert!(d.record(12345, 1.0).is_err());
    assert!(d.outcome().is_none());
    // The base scores better than anything.
    assert_eq!(d.record(BASE, 0.0).unwrap(), Next::Wait);
    // Every candidate (the start point's generation, then the optimiser's) scores worse.
    let mut queue: Vec<usize> = jobs[1..].iter().map(|j| j.index).collect();
    let mut last = Next::Wait;
    while let Some(i) = queue.pop() {
        last = d.record(i, 1e-6).unwrap();
        if let Next::Evaluate(more) = &last {
            queue.extend(more.iter().map(|j| j.index));
        }
    }
    assert_eq!(last, Next::Done);
    let out = d.outcome().unwrap();
    assert_eq!((out.before, out.after, out.tuned), (0.0, 1e-6, None));
}

#[test]
fn objectives_read_as_micrometres_or_penalties_and_the_eta_is_the_rate_so_far() {
    assert_eq!(objective_text(1.234_56e-6), "1.235 µm");
    assert_eq!(objective_text(2.5e6), "diverged (penalty)");
    assert_eq!(objective_text(4e6), "invalid (penalty)");
    assert_eq!(eta_s(0.0, 0, 10), None);
    assert_eq!(eta_s(2000.0, 4, 10), Some(3.0));
    assert_eq!(eta_s(2000.0, 10, 10), Some(0.0));
}

#[test]
fn the_curve_keeps_the_steps_of_the_best_only() {
    let h: Vec<Progress> = [5.0, 5.0, 3.0, 3.0, 3.0, 2.0, 2.0]
        .iter()
        .enumerate()
        .map(|(k, &best)| Progress {
            evaluations: k + 1,
            best,
        })
        .collect();
    let mut whole = Vec::new();
    extend_curve(&mut whole, &h);
    assert_eq!(
        whole,
        [
            (1.0, 5.0),
            (2.0, 5.0),
            (3.0, 5.0),
            (3.0, 3.0),
            (5.0, 3.0),
            (6.0, 3.0),
            (6.0, 2.0),
            (7.0, 2.0)
        ]
    );
    // Extended a point at a time, the same curve.
    let mut parts = Vec::new();
    for p in h.chunks(1) {
        extend_curve(&mut parts, p);
    }
    assert_eq!(parts, whole);
}
