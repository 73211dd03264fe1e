use super::*;
use crate::plant::AxisParams;

fn sine(n: usize, f: f64, ts: f64) -> Vec<f64> {
    (0..n)
        .map(|k| (std::f64::consts::TAU * f * k as f64 * ts).sin())
        .collect()
}

#[test]
fn q_filter_passes_a_constant_and_keeps_phase() {
    let ts = 1e-3;
    let c = zero_phase_lowpass(&[0.7; 500], 20.0, ts);
    assert!(c.iter().all(|v| (v - 0.7).abs() < 1e-12), "{:?}", &c[..3]);
    // 2 Hz, a decade below the cut-off: amplitude kept within 0.1 %, no lag (the
    // cross-correlation peaks at zero shift), away from the ends.
    let x = sine(4000, 2.0, ts);
    let y = zero_phase_lowpass(&x, 20.0, ts);
    for k in 1000..3000 {
        assert!((y[k] - x[k]).abs() < 2e-3, "k = {k}: {} vs {}", y[k], x[k]);
    }
    // 200 Hz, a decade above: attenuated to about (1/100)² ≈ −80 dB.
    let x = sine(4000, 200.0, ts);
    let y = zero_phase_lowpass(&x, 20.0, ts);
    let peak = y[1000..3000].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(peak < 1e-3, "{peak}");
}

#[test]
fn q_filter_is_minus_six_db_at_its_cutoff() {
    let ts = 1e-3;
    let x = sine(8000, 25.0, ts);
    let y = zero_phase_lowpass(&x, 25.0, ts);
    let peak = y[2000..6000].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!((peak - 0.5).abs() < 5e-3, "{peak}");
}

#[test]
fn a_symmetric_pulse_stays_centred() {
    let mut x = vec![0.0; 1001];
    x[500] = 1.0;
    let y = zero_phase_lowpass(&x, 30.0, 1e-3);
    let argmax = (0..y.len()).max_by(|a, b| y[*a].total_cmp(&y[*b])).unwrap();
    assert_eq!(argmax, 500);
    for d in 1..100 {
        assert!((y[500 - d] - y[500 + d]).abs() < 1e-9, "d = {d}");
    }
}

#[test]
fn the_first_trial_keeps_the_seed_and_later_ones_differ() {
    assert_eq!(trial_seed(42, 0), 42);
    let seeds: Vec<u64> = (0..20).map(|j| trial_seed(42, j)).collect();
    let mut unique = seeds.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), seeds.len());
    assert_ne!(trial_seed(42, 1), trial_seed(43, 1));
}

fn trace_with_error(ex: Vec<f64>, ey: Vec<f64>) -> Trace {
    Trace {
        t: (0..ex.len()).map(|k| k as f64 * 1e-3).collect(),
        ex,
        ey,
        ..Trace::default()
    }
}

fn axis() -> AxisParams {
    AxisParams {
        kt: 1.0,
        mass: 0.5,
        viscous: 2.0,
        load: 0.0,
        coulomb: 0.0,
        stiction: 0.0,
        stribeck_velocity: 1.0,
        backlash: 0.0,
    }
}

#[test]
fn p_type_leads_adds_and_bounds() {
    let spec = IlcSpec {
        trials: 2,
        law: IlcLaw::P { gain: 100.0 },
        lead: 2,
        cutoff: None,
        bound: 0.25,
        guard: 0.2,
    };
    let ex: Vec<f64> = (0..10).map(|k| k as f64 * 1e-3).collect();
    let trace = trace_with_error(ex, vec![-0.01; 10]);
    let ff = FeedForward {
        u: [vec![0.1; 10], vec![0.0; 10]],
    };
    let next = learn(&spec, &ff, &trace, [&axis(), &axis()], 1e-3);
    for k in 0..10 {
        let lead = (k + 2).min(9) as f64 * 1e-3;
        assert!(
            (next.u[0][k] - (0.1 + 100.0 * lead).min(0.25)).abs() < 1e-12,
            "k {k}"
        );
        assert_eq!(next.u[1][k], -0.25, "bounded below");
    }
}

#[test]
fn model_inverse_is_the_nominal_plant_inverted() {
    let spec = IlcSpec {
        trials: 2,
        law: IlcLaw::ModelInverse { fraction: 0.5 },
        lead: 0,
        cutoff: None,
        bound: 100.0,
        guard: 0.2,
    };
    // e = a·t² + c·t: ë = 2a, ė = 2a·t + c; u = M/K_t·ë + B/K_t·ė.
    let (a, c, ts) = (3.0, 0.2, 1e-3);
    let e: Vec<f64> = (0..50)
        .map(|k| {
            let t = k as f64 * ts;
            a * t * t + c * t
        })
        .collect();
    let trace = trace_with_error(e, vec![0.0; 50]);
    let next = learn(
        &spec,
        &FeedForward::zeros(50),
        &trace,
        [&axis(), &axis()],
        ts,
    );
    let p = axis();
    for k in 1..49 {
        let t = k as f64 * ts;
        let want = 0.5 * (p.mass * 2.0 * a + p.viscous * (2.0 * a * t + c)) / p.kt;
        assert!(
            (next.u[0][k] - want).abs() < 1e-9,
            "k {k}: {} vs {want}",
            next.u[0][k]
        );
        assert_eq!(next.u[1][k], 0.0);
    }
}

#[test]
fn feedforward_past_its_end_is_zero() {
    let ff = FeedForward {
        u: [vec![1.0, -2.0], vec![]],
    };
    assert_eq!(ff.at(0, 1), -2.0);
    assert_eq!(ff.at(0, 2), 0.0);
    assert_eq!(ff.at(1, 0), 0.0);
    assert_eq!(ff.peak(), 2.0);
}
