use crate::study::{
    percentile, presets, Dist, Outcome, Stats, Study, Summary, SweepValues, Uncertain,
};

fn small() -> Study {
    let mut s = presets()[1].1.clone();
    s.base.duration = 0.03;
    s
}

#[test]
fn the_presets_validate_and_round_trip() {
    for (name, s) in presets() {
        s.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(Study::from_json(&s.to_json()).unwrap(), s, "{name}");
    }
}

#[test]
fn every_run_index_names_one_combination_once() {
    let s = small();
    assert_eq!(s.points(), 5);
    assert_eq!(s.runs(), 5 * 4 * 2 * 2);
    let mut seen = std::collections::HashSet::new();
    for i in 0..s.runs() {
        let id = s.run_id(i);
        assert!(
            seen.insert((id.point, id.sample, id.contour, id.controller)),
            "{id:?}"
        );
        assert!(id.point < 5 && id.sample < 4);
    }
    let last = s.run_id(s.runs() - 1);
    assert_eq!((last.point, last.sample), (4, 3));
    let c1: Vec<f64> = (0..5).map(|p| s.point_values(p)[0].1).collect();
    assert_eq!(c1[0], 30.0);
    assert!((c1[2] - 300.0).abs() < 1e-9 && c1[4] == 3000.0, "{c1:?}");
}

#[test]
fn a_sample_is_drawn_from_the_seed_and_its_index_alone() {
    let mut s = presets()[0].1.clone();
    s.samples = 2000;
    let all: Vec<Vec<f64>> = (0..s.samples).map(|i| s.sample_draws(i)).collect();
    // Drawn alone, out of order: the same.
    assert_eq!(s.sample_draws(1234), all[1234]);
    assert_eq!(s.sample_draws(7), all[7]);
    assert_ne!(all[0], all[1]);
    for d in all.iter().flatten() {
        assert!((0.7..=1.3).contains(d), "{d}");
    }
    let mean = all.iter().map(|d| d[0]).sum::<f64>() / all.len() as f64;
    assert!(
        (mean - 1.0).abs() < 0.02,
        "uniform on [0.7, 1.3]: mean {mean}"
    );
    // Another seed, other draws.
    s.seed = 1;
    assert_ne!(s.sample_draws(7), all[7]);
}

#[test]
fn a_relative_field_is_the_base_value_times_the_draw() {
    let s = presets()[0].1.clone();
    for i in [0u64, 17, 799] {
        let id = s.run_id(i);
        let (scenario, values) = s.scenario_of(&id).unwrap();
        let d = s.sample_draws(id.sample);
        assert_eq!(
            scenario.plant.mismatch.mass,
            s.base.plant.mismatch.mass * d[0]
        );
        assert_eq!(
            scenario.plant.mismatch.friction,
            s.base.plant.mismatch.friction * d[1]
        );
        assert_eq!(
            values[0],
            (
                "plant.mismatch.mass".to_string(),
                scenario.plant.mismatch.mass
            )
        );
        assert_eq!(scenario.controller, id.controller);
    }
}

#[test]
fn the_statistics_of_a_known_sample_are_known() {
    let v: Vec<f64> = (1..=20).rev().map(f64::from).collect();
    let st = Stats::of(&v);
    assert_eq!(st.mean, 10.5);
    assert_eq!(st.median, 10.5);
    // (20 − 1)·0.95 = 18.05: between the 19th and 20th smallest.
    assert!((st.p95 - 19.05).abs() < 1e-12, "{}", st.p95);
    assert_eq!(st.worst, 20.0);
    assert_eq!(percentile(&[3.0], 0.95), 3.0);
    assert_eq!(percentile(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.5), 3.0);
}

#[test]
fn a_summary_does_not_depend_on_the_order_or_on_duplicates() {
    let s = small();
    let outcomes: Vec<Outcome> = (0..s.runs()).map(|i| s.run(&s.run_id(i))).collect();
    assert!(
        outcomes.iter().all(|o| o.indices.is_some()),
        "every run made"
    );
    let a = Summary::of(&s, &outcomes);
    let mut shuffled: Vec<Outcome> = outcomes.iter().rev().cloned().collect();
    shuffled.extend(outcomes[..10].iter().cloned());
    let b = Summary::of(&s, &shuffled);
    assert_eq!(a, b);
    assert_eq!(a.runs as u64, s.runs());
    assert_eq!(a.groups.len(), 5 * 2 * 2);
    // Each group's ATE statistics are those of its four samples, by hand.
    let g = &a.groups[3];
    let ate: Vec<f64> = outcomes
        .iter()
        .filter(|o| o.point == g.point && o.contour == g.contour && o.controller == g.controller)
        .map(|o| o.indices.unwrap().ate_um)
        .collect();
    assert_eq!(ate.len(), 4);
    assert_eq!(g.indices[0].1, Stats::of(&ate));
    let worst = ate.iter().copied().fold(f64::MIN, f64::max);
    let run = g.worst_run.unwrap();
    assert_eq!(outcomes[run as usize].indices.unwrap().ate_um, worst);
}

#[test]
fn hostile_studies_are_refused_naming_the_problem() {
    let good = presets()[0].1.to_json();
    let cases: Vec<(String, &str, &str)> = vec![
        (
            good.replace("\"lo\": 0.7", "\"lo\": NaN"),
            "vary[0].dist.lo",
            "expected value",
        ),
        (
            good.replacen("\"lo\": 0.7", "\"lo\": 1.5", 1),
            "vary[0].dist",
            "lo 1.5 is above hi 1.3",
        ),
        (
            good.replace("\"samples\": 50", "\"samples\": 1000000000"),
            "samples",
            "1000000000 must be 1 to",
        ),
        (
            good.replace("plant.mismatch.mass", "plant.mismatch.mas"),
            "vary[0].path",
            "unknown field path 'plant.mismatch.mas'",
        ),
        (
            good.replace("\"version\": 1", "\"version\": 9"),
            "version",
            "unknown study version 9",
        ),
        (
            good.replacen("\"relative\": true", "\"relative\": true, \"spread\": 2", 1),
            "vary[0]",
            "unknown field `spread`",
        ),
        (
            good.replace("\"contours\": [", "\"contours\": [\"circle\", "),
            "contours",
            "given twice",
        ),
    ];
    for (text, field, says) in cases {
        let e = Study::from_json(&text).unwrap_err();
        assert!(e.field.starts_with(field), "{field}: {e}");
        assert!(e.message.contains(says), "{says}: {e}");
    }
    // A log-uniform touching zero, a normal without spread, bounds the field refuses.
    let mut s = presets()[0].1.clone();
    s.vary[0].dist = Dist::LogUniform { lo: 0.0, hi: 1.0 };
    assert!(s
        .validate()
        .unwrap_err()
        .message
        .contains("must be positive"));
    s.vary[0].dist = Dist::Normal {
        mean: 1.0,
        std: 0.0,
        lo: 0.5,
        hi: 1.5,
    };
    assert!(s
        .validate()
        .unwrap_err()
        .message
        .contains("std 0 must be positive"));
    s.vary[0] = Uncertain {
        path: "plant.current_limit".into(),
        relative: false,
        dist: Dist::Uniform { lo: -1.0, hi: 2.0 },
    };
    assert_eq!(s.validate().unwrap_err().field, "vary[0].dist");
    let mut t = small();
    t.sweep[0].values = SweepValues::Linear {
        from: 1.0,
        to: 2.0,
        n: 1,
    };
    assert_eq!(t.validate().unwrap_err().field, "sweep[0].values");
}

#[test]
fn a_study_without_contours_runs_the_base_scenarios_own() {
    let mut s = small();
    s.contours.clear();
    s.validate().unwrap();
    assert_eq!(s.runs(), 5 * 4 * 2);
    // A custom contour: the heart with a point moved.
    let mut spec = crate::nurbs::ContourPreset::Heart.spec();
    spec.points[2][0] += 0.002;
    s.base.contour = spec.clone();
    let id = s.run_id(3);
    assert_eq!(id.contour, None);
    let (scenario, _) = s.scenario_of(&id).unwrap();
    assert_eq!(scenario.contour, spec);
    let outcomes: Vec<Outcome> = (0..s.runs()).map(|i| s.run(&s.run_id(i))).collect();
    let summary = Summary::of(&s, &outcomes);
    assert_eq!(summary.groups.len(), 5 * 2);
    assert!(summary
        .groups
        .iter()
        .all(|g| g.contour.is_none() && g.runs == 4));
}
