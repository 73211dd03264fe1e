//! Unit and property tests of the NURBS curves.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use crate::Vec2;
use proptest::prelude::*;

fn base() -> (usize, Vec<Vec2>, Vec<f64>, Vec<f64>) {
    (
        2,
        vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ],
        vec![1.0; 4],
        vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0],
    )
}

fn err(degree: usize, pts: Vec<Vec2>, w: Vec<f64>, k: Vec<f64>) -> NurbsError {
    Nurbs::try_new(degree, pts, w, k).unwrap_err()
}

fn line_points(n: usize) -> Vec<Vec2> {
    (0..n)
        .map(|i| Vec2::new(i as f64, (i * i) as f64))
        .collect()
}

/// `p` lies on the segment `a`–`b` (to rounding).
fn on_segment(p: Vec2, a: Vec2, b: Vec2) -> bool {
    let (ab, ap) = (b - a, p - a);
    let t = ap.dot(&ab) / ab.norm_squared();
    let cross = (ab.x * ap.y - ab.y * ap.x).abs();
    (-1e-12..=1.0 + 1e-12).contains(&t) && cross <= 1e-12 * (1.0 + ab.norm_squared())
}

/// Interior knots of the presets and of `c`, for avoiding derivative jumps.
fn near_knot(c: &Nurbs, u: f64, h: f64) -> bool {
    c.knots().iter().any(|k| (k - u).abs() < 3.0 * h)
}

#[test]
fn presets_build_and_names_round_trip() {
    for p in ContourPreset::ALL {
        let built = p.spec().build().unwrap();
        assert_eq!(built, p.curve(), "{}", p.name());
        assert_eq!(ContourPreset::from_name(p.name()), Some(p));
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(json, format!("\"{}\"", p.name()));
        let back: ContourPreset = serde_json::from_str(&json).unwrap();
        assert_eq!(back, p);
        let spec_json = serde_json::to_string(&p.spec()).unwrap();
        let spec: NurbsSpec = serde_json::from_str(&spec_json).unwrap();
        assert_eq!(spec, p.spec());
        assert_eq!(built.to_spec(), p.spec());
        assert_eq!(built.domain(), (0.0, 1.0));
    }
    assert_eq!(ContourPreset::from_name("Circle"), None);
    assert_eq!(ContourPreset::from_name("square"), None);
}

#[test]
fn presets_are_clamped() {
    for p in ContourPreset::ALL {
        let c = p.curve();
        let first = c.points()[0];
        let last = c.points()[c.points().len() - 1];
        assert!((c.point(0.0) - first).norm() < 1e-15, "{}", p.name());
        assert!((c.point(1.0) - last).norm() < 1e-15, "{}", p.name());
        // Clamping of the parameter.
        assert_eq!(c.point(-3.0), c.point(0.0));
        assert_eq!(c.point(7.0), c.point(1.0));
        assert_eq!(c.point(f64::NAN), c.point(0.0));
    }
}

#[test]
fn circle_preset_is_exact() {
    let c = ContourPreset::Circle.curve();
    let mut worst: f64 = 0.0;
    for k in 0..=20_000 {
        let u = k as f64 / 20_000.0;
        let d = c.derivatives(u);
        worst = worst.max((d.point.norm() - 0.025).abs());
        // The velocity is tangent: perpendicular to the radius.
        assert!(d.point.dot(&d.d1).abs() < 1e-15, "u = {u}");
    }
    assert!(worst < 1e-12, "worst radius error {worst}");
    for p in c.sample(1001) {
        assert!((p.norm() - 0.025).abs() < 1e-12);
    }
    // Quarter points land on the axes (the parameterisation is not uniform in angle,
    // but symmetric).
    assert!((c.point(0.25) - Vec2::new(0.0, 0.025)).norm() < 1e-15);
    assert!((c.point(0.5) - Vec2::new(-0.025, 0.0)).norm() < 1e-15);
    assert!((c.point(0.75) - Vec2::new(0.0, -0.025)).norm() < 1e-15);
}

#[test]
fn a_short_strongly_weighted_span_matches_its_finite_differences() {
    // Found by prop_derivatives_match_fd: a weight of 48 against its neighbours on a span of
    // 0.002, where a step of 1e-6 of the domain left a truncation error of 1.1e-6 relative.
    let mut pts = vec![Vec2::zeros(); 8];
    pts[3] = Vec2::new(0.0, 0.277_552_897_729_887_45);
    let mut ws = vec![0.1; 8];
    ws[2] = 4.841_880_967_581_392;
    let knots = vec![
        0.0,
        0.0,
        0.030_983_001_653_909_98,
        0.059_169_897_976_190_27,
        0.062_518_582_638_928_07,
        0.064_497_662_075_430_15,
        0.084_622_429_165_868_93,
        0.093_797_927_875_519_69,
        0.1,
        0.1,
    ];
    let c = Nurbs::try_new(1, pts, ws, knots).unwrap();
    check_derivatives_fd(&c, 37);
}

#[test]
fn circle_with_textbook_weights_is_not_a_circle() {
    // Replacing 0.5 by √2/2 breaks it: the square-polygon circle needs w = 1/2.
    let mut spec = ContourPreset::Circle.spec();
    for w in &mut spec.weights {
        if *w == 0.5 {
            *w = std::f64::consts::FRAC_1_SQRT_2;
        }
    }
    let c = spec.build().unwrap();
    let worst = c
        .sample(1001)
        .iter()
        .map(|p| (p.norm() - 0.025).abs())
        .fold(0.0, f64::max);
    assert!(worst > 1e-4, "{worst}");
}

/// The width of the knot span that holds `u` (the domain's when none does).
fn span_width(c: &Nurbs, u: f64) -> f64 {
    let k = c.knots();
    k.windows(2)
        .find(|w| w[0] <= u && u < w[1])
        .map_or(c.domain().1 - c.domain().0, |w| w[1] - w[0])
}

fn check_derivatives_fd(c: &Nurbs, n: usize) {
    let (a, b) = c.domain();
    let h_domain = 1e-6 * (b - a);
    let scale = c
        .points()
        .iter()
        .map(|p| p.norm())
        .fold(0.0, f64::max)
        .max(1e-300)
        / (b - a);
    for k in 1..n {
        let u = a + (b - a) * k as f64 / n as f64 + 0.123_456 * (b - a) / n as f64;
        // The step scales with the span: a short span of a strongly weighted curve bends
        // fast, and a step sized to the whole domain then has a truncation error (h² times
        // the third derivative) above the tolerance.
        let h = h_domain.min(1e-6 * span_width(c, u));
        if u >= b || near_knot(c, u, h_domain) {
            continue;
        }
        let d = c.derivatives(u);
        let dm = c.derivatives(u - h);
        let dp = c.derivatives(u + h);
        let fd1 = (dp.point - dm.point) / (2.0 * h);
        let fd2 = (dp.d1 - dm.d1) / (2.0 * h);
        let tol1 = 1e-6 * d.d1.norm().max(scale);
        let tol2 = 1e-5 * d.d2.norm().max(scale);
        assert!(
            (fd1 - d.d1).norm() <= tol1,
            "d1 at u={u}: {fd1} vs {}",
            d.d1
        );
        assert!(
            (fd2 - d.d2).norm() <= tol2,
            "d2 at u={u}: {fd2} vs {}",
            d.d2
        );
        assert_eq!(d.point, c.point(u));
    }
}

#[test]
fn derivatives_match_finite_differences_on_presets() {
    for p in ContourPreset::ALL {
        check_derivatives_fd(&p.curve(), 500);
    }
}

#[test]
fn every_degree_has_a_partition_of_unity_and_true_derivatives() {
    // Each degree has its own copy of the basis algorithm: check them all.
    for degree in 1..=MAX_DEGREE {
        let n = degree + 4;
        let pts = (0..n)
            .map(|i| {
                let a = i as f64 * 0.9;
                Vec2::new(a.cos() * (1.0 + 0.1 * i as f64), a.sin())
            })
            .collect();
        let weights = (0..n).map(|i| 1.0 + 0.3 * (i % 3) as f64).collect();
        let inner = n - degree - 1;
        let knots = (0..=degree)
            .map(|_| 0.0)
            .chain((1..=inner).map(|i| i as f64 / (inner + 1) as f64))
            .chain((0..=degree).map(|_| 1.0))
            .collect();
        let c = Nurbs::try_new(degree, pts, weights, knots).unwrap();
        for k in 0..=40 {
            let b = c.basis(k as f64 / 40.0);
            assert!(
                (b.iter().sum::<f64>() - 1.0).abs() < 1e-14,
                "degree {degree}"
            );
            assert!(b.iter().all(|&x| x >= 0.0));
            assert!(b.iter().filter(|&&x| x != 0.0).count() <= degree + 1);
        }
        check_derivatives_fd(&c, 200);
    }
}

#[test]
fn degree_one_is_a_polyline() {
    let pts = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(1.0, 2.0),
    ];
    let c = Nurbs::try_new(1, pts, vec![1.0; 3], vec![0.0, 0.0, 0.5, 1.0, 1.0]).unwrap();
    assert!((c.point(0.25) - Vec2::new(0.5, 0.0)).norm() < 1e-15);
    assert!((c.point(0.75) - Vec2::new(1.0, 1.0)).norm() < 1e-15);
    let d = c.derivatives(0.75);
    assert!((d.d1 - Vec2::new(0.0, 4.0)).norm() < 1e-12);
    assert_eq!(d.d2, Vec2::zeros());
    assert!((c.arc_length() - 3.0).abs() < 1e-13);
    assert_eq!(c.basis(0.5), vec![0.0, 1.0, 0.0]);
}

#[test]
fn basis_has_one_entry_per_point() {
    let c = ContourPreset::Star.curve();
    let b = c.basis(0.33);
    assert_eq!(b.len(), 13);
    assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    assert_eq!(b.iter().filter(|&&x| x != 0.0).count(), 3);
    // At the C0 knot the curve interpolates control point 2.
    assert!((c.point(0.1) - c.points()[2]).norm() < 1e-15);
    assert!((c.point(0.8) - c.points()[10]).norm() < 1e-15);
}

#[test]
fn every_error_variant() {
    let (p, pts, w, k) = base();
    assert!(Nurbs::try_new(p, pts.clone(), w.clone(), k.clone()).is_ok());

    assert_eq!(
        err(0, pts.clone(), w.clone(), k.clone()),
        NurbsError::DegreeZero
    );
    assert_eq!(
        err(8, pts.clone(), w.clone(), k.clone()),
        NurbsError::DegreeTooHigh { degree: 8, max: 7 }
    );
    assert_eq!(
        err(
            2,
            pts[..2].to_vec(),
            vec![1.0; 2],
            vec![0.0, 0.0, 0.0, 1.0, 1.0]
        ),
        NurbsError::TooFewPoints {
            degree: 2,
            min: 3,
            got: 2
        }
    );
    let many = line_points(257);
    let many_knots = {
        let mut v = vec![0.0; 3];
        v.extend((1..255).map(|i| i as f64));
        v.extend([255.0; 3]);
        v
    };
    assert_eq!(
        err(2, many, vec![1.0; 257], many_knots),
        NurbsError::TooManyPoints { got: 257, max: 256 }
    );
    assert_eq!(
        err(2, pts.clone(), vec![1.0; 3], k.clone()),
        NurbsError::WeightCount {
            points: 4,
            weights: 3
        }
    );
    let e = err(2, pts.clone(), w.clone(), k[..6].to_vec());
    assert_eq!(
        e,
        NurbsError::KnotCount {
            expected: 7,
            got: 6
        }
    );
    assert_eq!(
        e.to_string(),
        "knots has 6 entries, expected 7 (points + degree + 1)"
    );
    let mut bad = pts.clone();
    bad[1].y = f64::NAN;
    let e = err(2, bad, w.clone(), k.clone());
    assert!(matches!(
        e,
        NurbsError::NonFinitePoint {
            index: 1,
            coord: 1,
            ..
        }
    ));
    assert_eq!(e.to_string(), "points[1][1] = NaN is not finite");
    let mut bw = w.clone();
    bw[2] = f64::INFINITY;
    assert_eq!(
        err(2, pts.clone(), bw, k.clone()),
        NurbsError::NonFiniteWeight {
            index: 2,
            value: f64::INFINITY
        }
    );
    let mut bk = k.clone();
    bk[3] = f64::NAN;
    assert!(matches!(
        err(2, pts.clone(), w.clone(), bk),
        NurbsError::NonFiniteKnot { index: 3, .. }
    ));
    let mut bw = w.clone();
    bw[0] = 0.0;
    let e = err(2, pts.clone(), bw, k.clone());
    assert_eq!(
        e,
        NurbsError::NonPositiveWeight {
            index: 0,
            value: 0.0
        }
    );
    assert_eq!(e.to_string(), "weights[0] = 0 must be positive");
    let mut bw = w.clone();
    bw[3] = -2.0;
    assert!(matches!(
        err(2, pts.clone(), bw, k.clone()),
        NurbsError::NonPositiveWeight { index: 3, .. }
    ));
    let e = err(
        2,
        line_points(5),
        vec![1.0; 5],
        vec![0.0, 0.0, 0.0, 0.5, 0.2, 1.0, 1.0, 1.0],
    );
    assert_eq!(
        e,
        NurbsError::DecreasingKnots {
            index: 4,
            value: 0.2,
            prev: 0.5
        }
    );
    assert_eq!(
        e.to_string(),
        "knots[4] = 0.2 is less than knots[3] = 0.5 (knots must be non-decreasing)"
    );
    let e = err(
        2,
        pts.clone(),
        w.clone(),
        vec![0.0, 0.0, 0.1, 0.5, 1.0, 1.0, 1.0],
    );
    assert!(matches!(
        e,
        NurbsError::NotClamped {
            end: KnotEnd::Start,
            index: 2,
            ..
        }
    ));
    assert_eq!(
        e.to_string(),
        "knots[2] = 0.1 differs from knots[0] = 0 (the first degree + 1 = 3 knots must be \
         equal: clamped ends)"
    );
    assert!(matches!(
        err(
            2,
            pts.clone(),
            w.clone(),
            vec![0.0, 0.0, 0.0, 0.5, 0.9, 1.0, 1.0]
        ),
        NurbsError::NotClamped {
            end: KnotEnd::End,
            index: 4,
            reference: 6,
            ..
        }
    ));
    assert_eq!(
        err(2, pts.clone(), w.clone(), vec![0.5; 7]),
        NurbsError::ZeroDomain {
            start: 0.5,
            end: 0.5
        }
    );
    assert_eq!(
        err(
            2,
            pts.clone(),
            w.clone(),
            vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
        ),
        NurbsError::EndMultiplicity {
            end: KnotEnd::Start,
            value: 0.0,
            multiplicity: 4,
            max: 3
        }
    );
    assert!(matches!(
        err(
            2,
            pts.clone(),
            w.clone(),
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]
        ),
        NurbsError::EndMultiplicity {
            end: KnotEnd::End,
            multiplicity: 4,
            ..
        }
    ));
    let e = err(
        2,
        line_points(6),
        vec![1.0; 6],
        vec![0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0],
    );
    assert_eq!(
        e,
        NurbsError::InteriorMultiplicity {
            index: 3,
            value: 0.5,
            multiplicity: 3,
            degree: 2
        }
    );
    assert!(e.to_string().contains("discontinuous"));
    let c = Nurbs::try_new(p, pts, w, k).unwrap();
    assert!(matches!(
        c.with_point_moved(4, Vec2::zeros()),
        Err(NurbsError::IndexOutOfRange {
            index: 4,
            len: 4,
            ..
        })
    ));
    assert!(matches!(
        c.with_point_inserted(3),
        Err(NurbsError::IndexOutOfRange { index: 3, .. })
    ));
    assert!(matches!(
        c.with_point_removed(9),
        Err(NurbsError::IndexOutOfRange { index: 9, .. })
    ));
    assert!(matches!(
        c.with_weight(9, 1.0),
        Err(NurbsError::IndexOutOfRange { index: 9, .. })
    ));
    assert!(matches!(
        c.with_weight(1, -1.0),
        Err(NurbsError::NonPositiveWeight { index: 1, .. })
    ));
    assert!(matches!(
        c.with_point_moved(1, Vec2::new(f64::INFINITY, 0.0)),
        Err(NurbsError::NonFinitePoint {
            index: 1,
            coord: 0,
            ..
        })
    ));
    // Removing down to degree + 1 = 3 points is fine, below is refused.
    let c3 = c.with_point_removed(1).unwrap();
    assert_eq!(c3.points().len(), 3);
    assert_eq!(
        c3.with_point_removed(0),
        Err(NurbsError::TooFewPoints {
            degree: 2,
            min: 3,
            got: 2
        })
    );
}

#[test]
fn spec_with_too_many_points_rejected_before_other_checks() {
    let spec = NurbsSpec {
        degree: 2,
        points: vec![[0.0, 0.0]; 10_000],
        weights: vec![],
        knots: vec![],
    };
    assert_eq!(
        spec.build(),
        Err(NurbsError::TooManyPoints {
            got: 10_000,
            max: MAX_CONTROL_POINTS
        })
    );
}

#[test]
fn closest_point_on_curve_is_zero_distance() {
    for p in ContourPreset::ALL {
        let c = p.curve();
        for k in 0..=97 {
            let u = k as f64 / 97.0;
            let q = c.point(u);
            let cp = c.closest_point(q);
            assert!(cp.distance < 1e-12, "{} u={u}: {}", p.name(), cp.distance);
            assert!((cp.point - c.point(cp.u)).norm() < 1e-18);
        }
        // Corner points of the star, exactly at the knots.
        let cp = c.closest_point(c.point(0.1));
        assert!(cp.distance < 1e-12);
    }
}

#[test]
fn closest_point_tricky_curves() {
    // Sharp corner: the samples descend straight through the knot.
    let sharp = Nurbs::try_new(
        1,
        vec![
            Vec2::new(0.0, -0.134_413_394_860_999_37),
            Vec2::new(0.0, 0.866_514_467_148_433_3),
            Vec2::new(0.152_592_291_418_781_25, 0.0),
            Vec2::new(0.0, 0.0),
        ],
        vec![3.450_042_136_097_172, 4.695_988_312_709_349, 0.1, 0.1],
        vec![
            0.0,
            0.0,
            0.070_562_710_215_826_11,
            0.092_279_612_054_196_48,
            0.1,
            0.1,
        ],
    )
    .unwrap();
    let q = sharp.point(0.070_070_549_640_325_95);
    assert!(sharp.closest_point(q).distance < 1e-12);
    assert!(sharp.closest_point_near(q, 0.07, 0.01).distance < 1e-12);
    // Tight turn: a local maximum of the distance between two samples.
    let turn = Nurbs::try_new(
        3,
        [
            [0.144_199_052_636_912_3, 0.085_984_125_692_387_03],
            [0.0, 0.944_714_792_191_032_5],
            [0.780_482_336_209_202_3, 0.731_167_865_456_002_5],
            [-0.444_737_576_951_496_46, -0.487_258_038_685_517_4],
            [0.0, 0.0],
            [0.0, 0.0],
        ]
        .iter()
        .map(|p| Vec2::new(p[0], p[1]))
        .collect(),
        vec![
            4.467_743_003_713_807_5,
            2.687_593_399_829_377,
            1.040_427_072_598_505_4,
            3.822_856_472_559_600_6,
            0.1,
            0.1,
        ],
        vec![
            0.0,
            0.0,
            0.0,
            0.0,
            0.063_809_717_058_434_02,
            0.063_809_717_058_434_02,
            0.1,
            0.1,
            0.1,
            0.1,
        ],
    )
    .unwrap();
    let q = turn.point(0.028_863_773_397_396_81);
    assert!(turn.closest_point(q).distance < 1e-12);
    // Hook at the end, near-cusp tip, and branches retracing a line with a very
    // uneven parameterisation.
    type Case<'a> = (usize, &'a [[f64; 2]], &'a [f64], &'a [f64], f64);
    let cases: [Case; 3] = [
        (
            2,
            &[
                [0.911_431_200_272_323_3, 0.203_157_983_395_099_86],
                [-0.280_748_704_522_730_1, -0.532_973_341_683_267_3],
                [-0.239_078_457_965_411_05, -0.497_492_834_875_799_87],
            ],
            &[2.687_597_779_342_116, 0.834_662_530_393_031, 0.1],
            &[0.0, 0.0, 0.0, 0.1, 0.1, 0.1],
            0.097_586_836_732_399_45,
        ),
        (
            2,
            &[
                [0.088_910_543_276_523_53, 0.415_051_803_542_650_64],
                [-0.650_356_120_106_872_5, -0.597_480_751_976_364_1],
                [-0.090_824_403_396_700_93, 0.173_864_986_773_210_8],
                [0.0, 0.0],
                [0.0, 0.0],
                [0.0, 0.0],
                [0.0, 0.0],
            ],
            &[
                0.966_689_286_816_712_7,
                2.909_782_234_716_369,
                2.974_576_369_968_682_7,
                0.1,
                0.1,
                0.1,
                0.1,
            ],
            &[
                0.0,
                0.0,
                0.0,
                0.037_303_380_737_654_28,
                0.037_303_380_737_654_28,
                0.069_141_805_017_452_55,
                0.081_111_052_660_686_66,
                0.1,
                0.1,
                0.1,
            ],
            0.015_376_463_797_424_175,
        ),
        (
            3,
            &[
                [0.0, 0.0],
                [0.586_633_363_284_416_2, -0.877_986_039_575_855_4],
                [0.0, 0.0],
                [0.0, 0.615_510_097_389_571_7],
                [0.0, -0.656_481_426_678_504_5],
                [0.0, 0.0],
                [0.0, 0.0],
                [0.0, 0.0],
                [0.0, 0.0],
                [0.0, 0.0],
                [0.0, 0.0],
            ],
            &[
                1.288_459_178_595_909,
                4.315_130_998_411_313_5,
                4.334_541_464_459_247,
                4.090_216_224_362_333,
                0.1,
                0.1,
                0.1,
                0.1,
                0.1,
                0.1,
                0.1,
            ],
            &[
                0.0,
                0.0,
                0.0,
                0.0,
                0.011_228_542_652_213_128,
                0.041_747_785_181_408_98,
                0.041_747_785_181_408_98,
                0.041_747_785_181_408_98,
                0.081_007_251_097_364_06,
                0.081_007_251_097_364_06,
                0.081_007_251_097_364_06,
                0.1,
                0.1,
                0.1,
                0.1,
            ],
            0.041_535_345_069_804_7,
        ),
    ];
    for (degree, pts, w, k, u) in cases {
        let c = Nurbs::try_new(
            degree,
            pts.iter().map(|p| Vec2::new(p[0], p[1])).collect(),
            w.to_vec(),
            k.to_vec(),
        )
        .unwrap();
        let q = c.point(u);
        assert!(c.closest_point(q).distance < 1e-12, "u = {u}");
    }
}

#[test]
fn closest_point_off_circle() {
    let c = ContourPreset::Circle.curve();
    for k in 0..50 {
        let th = k as f64 * 0.1371;
        let q = Vec2::new(th.cos(), th.sin()) * 0.03;
        let cp = c.closest_point(q);
        assert!((cp.distance - 0.005).abs() < 1e-12, "{}", cp.distance);
        assert!((cp.point - q * (0.025 / 0.03)).norm() < 1e-12);
        let inside = q * (0.02 / 0.03);
        assert!((c.closest_point(inside).distance - 0.005).abs() < 1e-12);
    }
}

#[test]
fn closest_point_near_agrees_with_global() {
    for p in ContourPreset::ALL {
        let c = p.curve();
        for k in 1..60 {
            let u = k as f64 / 60.0 + 0.003;
            let d = c.derivatives(u);
            let normal = Vec2::new(-d.d1.y, d.d1.x).normalize();
            let q = d.point + normal * 2e-4;
            let g = c.closest_point(q);
            let l = c.closest_point_near(q, u + 0.01, 0.05);
            assert!(
                (g.distance - l.distance).abs() < 1e-12,
                "{} u={u}: {} vs {}",
                p.name(),
                g.distance,
                l.distance
            );
            assert!(l.distance <= 2e-4 + 1e-12);
        }
    }
    let c = ContourPreset::Circle.curve();
    let q = Vec2::new(0.03, 0.0);
    assert!((c.closest_point_near(q, f64::NAN, 0.1).distance - 0.005).abs() < 1e-12);
    let z = c.closest_point_near(q, 0.3, 0.0);
    assert_eq!(z.u, 0.3);
}

#[test]
fn arc_lengths() {
    let c = ContourPreset::Circle.curve();
    let l = c.arc_length();
    let exact = 2.0 * std::f64::consts::PI * 0.025;
    assert!((l - exact).abs() <= 1e-9 * exact, "{l} vs {exact}");
    assert!((l - exact).abs() <= 1e-13, "{l} vs {exact}");
    let half = c.arc_length_between(0.0, 0.5);
    assert!((half - exact / 2.0).abs() < 1e-14);
    assert!((c.arc_length_between(0.5, 0.0) + half).abs() < 1e-15);
    for p in ContourPreset::ALL {
        let c = p.curve();
        let l = c.arc_length();
        // Polyline of dense samples is a lower bound, converging from below.
        let pts = c.sample(200_001);
        let poly: f64 = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        assert!(poly <= l * (1.0 + 1e-12));
        assert!((l - poly) / l < 1e-8, "{}: {l} vs {poly}", p.name());
        let split = c.arc_length_between(0.0, 0.37) + c.arc_length_between(0.37, 1.0);
        assert!((split - l).abs() <= 1e-13 * l);
    }
}

#[test]
fn sample_counts() {
    let c = ContourPreset::Heart.curve();
    assert!(c.sample(0).is_empty());
    assert_eq!(c.sample(1), vec![c.point(0.0)]);
    let s = c.sample(5);
    assert_eq!(s.len(), 5);
    assert_eq!(s[0], c.point(0.0));
    assert_eq!(s[2], c.point(0.5));
    assert_eq!(s[4], c.point(1.0));
}

#[test]
fn editing_keeps_valid_curves() {
    let c = ContourPreset::Star.curve();
    let ins = c.with_point_inserted(5).unwrap();
    assert_eq!(ins.points().len(), 14);
    assert!(on_segment(ins.points()[6], c.points()[5], c.points()[6]));
    assert_eq!(ins.domain(), c.domain());
    let rem = c.with_point_removed(0).unwrap();
    assert_eq!(rem.points().len(), 12);
    assert_eq!(rem.points()[0], c.points()[1]);
    let mv = c.with_point_moved(3, Vec2::new(0.1, 0.2)).unwrap();
    assert_eq!(mv.points()[3], Vec2::new(0.1, 0.2));
    assert_eq!(mv.knots(), c.knots());
    let w = c.with_weight(3, 2.0).unwrap();
    assert_eq!(w.weights()[3], 2.0);
    // Degree 1: averaging reproduces Greville = knots.
    let poly = Nurbs::try_new(
        1,
        line_points(3),
        vec![1.0; 3],
        vec![0.0, 0.0, 0.5, 1.0, 1.0],
    )
    .unwrap();
    let p2 = poly.with_point_inserted(0).unwrap();
    assert_eq!(p2.knots(), &[0.0, 0.0, 0.25, 0.5, 1.0, 1.0]);
    let full =
        (0..MAX_CONTROL_POINTS).fold(poly, |acc, _| acc.with_point_inserted(0).unwrap_or(acc));
    assert_eq!(full.points().len(), MAX_CONTROL_POINTS);
    assert!(matches!(
        full.with_point_inserted(0),
        Err(NurbsError::TooManyPoints { .. })
    ));
}

/// Random valid curves: degree 1..=5, up to degree + 8 points, random interior knots
/// with multiplicities up to the degree, random domain.
fn curve_strategy() -> impl Strategy<Value = Nurbs> {
    (1usize..=5)
        .prop_flat_map(|p| (Just(p), p + 1..=p + 8))
        .prop_flat_map(|(p, n)| {
            let interior = n - p - 1;
            (
                Just(p),
                prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0), n),
                prop::collection::vec(0.1f64..5.0, n),
                prop::collection::vec((0.05f64..1.0, 1usize..=p), interior + 1),
                -10.0f64..10.0,
                0.1f64..10.0,
            )
        })
        .prop_map(|(p, pts, ws, gaps, a, len)| {
            let n = pts.len();
            let interior = n - p - 1;
            let mut cum = Vec::new();
            let mut acc = 0.0;
            let mut gi = 0;
            while cum.len() < interior {
                acc += gaps[gi].0;
                for _ in 0..gaps[gi].1 {
                    if cum.len() < interior {
                        cum.push(acc);
                    }
                }
                gi += 1;
            }
            let total = acc + gaps[gi].0;
            let mut knots = vec![a; p + 1];
            knots.extend(cum.iter().map(|c| a + len * c / total));
            knots.extend(vec![a + len; p + 1]);
            Nurbs::try_new(
                p,
                pts.into_iter().map(|(x, y)| Vec2::new(x, y)).collect(),
                ws,
                knots,
            )
            .unwrap()
        })
}

proptest! {
    // No regression files: the interesting shrunk cases are unit tests above.
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn prop_quadratic_basis_is_the_general_algorithm_to_the_bit(
        c in curve_strategy().prop_filter("quadratic", |c| c.degree() == 2),
        t in 0.0f64..=1.0,
        nd in 0usize..=2,
    ) {
        let (a, b) = c.domain();
        // Inside the domain, at its ends, and at every knot (a span's left end).
        let mut us = vec![a + (b - a) * t, a, b];
        us.extend(c.knots().iter().copied());
        for u in us {
            let span = c.knot_vector().span(u);
            let fast = c.knot_vector().basis_ders_quadratic(span, u, nd);
            let general = c.knot_vector().basis_ders_of::<3>(span, u, nd);
            prop_assert_eq!(fast.map(|r| r.map(f64::to_bits)), general.map(|r| r.map(f64::to_bits)));
        }
    }

    #[test]
    fn prop_partition_of_unity(c in curve_strategy(), t in 0.0f64..=1.0) {
        let (a, b) = c.domain();
        let u = a + (b - a) * t;
        let basis = c.basis(u);
        prop_assert_eq!(basis.len(), c.points().len());
        prop_assert!(basis.iter().all(|&x| x >= -1e-15));
        prop_assert!((basis.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn prop_clamped_ends(c in curve_strategy()) {
        let (a, b) = c.domain();
        let n = c.points().len();
        prop_assert!((c.point(a) - c.points()[0]).norm() < 1e-12);
        prop_assert!((c.point(b) - c.points()[n - 1]).norm() < 1e-12);
    }

    #[test]
    fn prop_weight_scaling_invariance(
        c in curve_strategy(),
        scale in 1e-3f64..1e3,
        t in 0.0f64..=1.0,
    ) {
        let (a, b) = c.domain();
        let u = a + (b - a) * t;
        let scaled = Nurbs::try_new(
            c.degree(),
            c.points().to_vec(),
            c.weights().iter().map(|w| w * scale).collect(),
            c.knots().to_vec(),
        ).unwrap();
        let d0 = c.derivatives(u);
        let d1 = scaled.derivatives(u);
        prop_assert!((d0.point - d1.point).norm() < 1e-12);
        prop_assert!((d0.d1 - d1.d1).norm() < 1e-9 * (1.0 + d0.d1.norm()));
    }

    #[test]
    fn prop_derivatives_match_fd(c in curve_strategy()) {
        check_derivatives_fd(&c, 37);
    }

    #[test]
    fn prop_insert_builds(c in curve_strategy(), pick in 0usize..1000) {
        let n = c.points().len();
        let after = pick % (n - 1);
        let ins = c.with_point_inserted(after).unwrap();
        prop_assert_eq!(ins.points().len(), n + 1);
        prop_assert_eq!(ins.domain(), c.domain());
        prop_assert!(on_segment(ins.points()[after + 1], c.points()[after], c.points()[after + 1]));
        prop_assert!(ins.to_spec().build().is_ok());
        // The curve is unchanged (knot insertion), relative to its size.
        let size = c.points().iter().map(|p| p.norm()).fold(1.0, f64::max);
        let (a, b) = c.domain();
        for i in 0..=200 {
            let u = a + (b - a) * i as f64 / 200.0;
            prop_assert!((ins.point(u) - c.point(u)).norm() < 1e-12 * size);
        }
        // And back down to as many points.
        let back = ins.with_point_removed(after + 1).unwrap();
        prop_assert_eq!(back.points().len(), n);
    }

    #[test]
    fn prop_remove_refuses_below_min(c in curve_strategy(), pick in 0usize..1000) {
        let n = c.points().len();
        let index = pick % n;
        match c.with_point_removed(index) {
            Ok(r) => {
                prop_assert!(n > c.degree() + 1);
                prop_assert_eq!(r.points().len(), n - 1);
                prop_assert!(r.to_spec().build().is_ok());
            }
            Err(e) => {
                prop_assert_eq!(n, c.degree() + 1);
                prop_assert_eq!(e, NurbsError::TooFewPoints {
                    degree: c.degree(), min: c.degree() + 1, got: n - 1
                });
            }
        }
    }

    #[test]
    fn prop_closest_point_of_curve_point(c in curve_strategy(), t in 0.0f64..=1.0) {
        let (a, b) = c.domain();
        let q = c.point(a + (b - a) * t);
        prop_assert!(c.closest_point(q).distance < 1e-9);
    }
}

#[test]
fn knot_vector_checks_the_knot_rules_alone() {
    let (degree, pts, w, k) = base();
    let kv = KnotVector::try_new(degree, pts.len(), k.clone()).unwrap();
    assert_eq!(kv.as_slice(), &k[..]);
    assert_eq!((kv.degree(), kv.points()), (2, 4));
    let curve = Nurbs::try_new(degree, pts.clone(), w.clone(), k.clone()).unwrap();
    assert_eq!(curve.knot_vector(), &kv);
    assert_eq!(kv.domain(), curve.domain());
    // The same first error as the curve's constructor, for knot-only faults (compared as
    // messages: a NaN value is not equal to itself).
    for bad in [
        vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
        vec![0.0, 0.0, 0.0, f64::NAN, 1.0, 1.0, 1.0],
        vec![0.0, 0.0, 0.0, 0.7, 0.5, 1.0, 1.0],
        vec![0.0, 0.0, 0.1, 0.5, 1.0, 1.0, 1.0],
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ] {
        assert_eq!(
            KnotVector::try_new(degree, pts.len(), bad.clone())
                .unwrap_err()
                .to_string(),
            err(degree, pts.clone(), w.clone(), bad).to_string()
        );
    }
    assert_eq!(
        KnotVector::try_new(0, 4, k.clone()).unwrap_err(),
        NurbsError::DegreeZero
    );
    assert!(matches!(
        KnotVector::try_new(2, 2, k).unwrap_err(),
        NurbsError::TooFewPoints { .. }
    ));
}
