use super::*;

/// PAPER_X with constant friction (F_s = F_c, so the Stribeck curve is flat) unless changed.
fn flat(viscous: f64, friction: f64) -> AxisParams {
    AxisParams {
        viscous,
        coulomb: friction,
        stiction: friction,
        load: 0.0,
        ..AxisParams::PAPER_X
    }
}

fn run(p: &AxisParams, s: &mut AxisState, force: f64, t: f64, n: usize) {
    let h = t / n as f64;
    for _ in 0..n {
        step_exact(p, s, force, h);
    }
}

fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

#[test]
fn series_and_closed_form_agree_where_they_meet() {
    let z = 0.1;
    let closed = (z + libm::expm1(-z)) / (z * z);
    assert!(rel(phi2(z * (1.0 - 1e-15)), closed) < 1e-14);
    assert_eq!(phi2(0.0), 0.5);
    assert_eq!(phi1(0.0), 1.0);
    // φ₂ against a quadruple-precision-free check: φ₂(1) = e⁻¹ exactly.
    assert!(rel(phi2(1.0), libm::exp(-1.0)) < 1e-15);
}

#[test]
fn constant_force_with_viscous_friction_matches_the_closed_form() {
    // No Coulomb friction: from rest, x(t) = v∞ (t − τ (1 − e^{−t/τ})), τ = M/B.
    let p = flat(0.1, 0.0);
    let (f, t) = (0.01, 0.05);
    let tau = p.mass / p.viscous;
    let vinf = f / p.viscous;
    let x = vinf * (t - tau * (1.0 - (-t / tau).exp()));
    let v = vinf * (1.0 - (-t / tau).exp());
    for n in [1, 7, 500] {
        let mut s = AxisState::default();
        run(&p, &mut s, f, t, n);
        assert!(rel(s.pos, x) < 1e-12, "n = {n}: {} vs {x}", s.pos);
        assert!(rel(s.vel, v) < 1e-12, "n = {n}: {} vs {v}", s.vel);
    }
}

#[test]
fn sliding_axis_with_coulomb_friction_matches_the_closed_form() {
    // Moving forward at v0 under F > F_c: v̇ = a − k v with a = (F − F_c)/M.
    let p = flat(0.1, 0.15);
    let (v0, f, t) = (2e-3, 0.4, 0.02);
    let (a, k) = ((f - 0.15) / p.mass, p.viscous / p.mass);
    let vinf = a / k;
    let v = vinf + (v0 - vinf) * (-k * t).exp();
    let x = vinf * t + (v0 - vinf) * (1.0 - (-k * t).exp()) / k;
    let mut s = AxisState {
        vel: v0,
        ..Default::default()
    };
    run(&p, &mut s, f, t, 20);
    assert!(rel(s.pos, x) < 1e-12, "{} vs {x}", s.pos);
    assert!(rel(s.vel, v) < 1e-12, "{} vs {v}", s.vel);
}

#[test]
fn frictionless_massive_limit_is_exact_for_b_zero() {
    // B = 0, no friction: x = a t²/2 with no first-order error (Euler's a·t·h/2 is gone).
    let p = flat(0.0, 0.0);
    let (f, t) = (0.01, 0.2);
    let mut s = AxisState::default();
    run(&p, &mut s, f, t, 2000);
    let a = f / p.mass;
    assert!(rel(s.pos, 0.5 * a * t * t) < 1e-12, "{}", s.pos);
    assert!(rel(s.vel, a * t) < 1e-12);
}

#[test]
fn stop_time_under_friction_deceleration_is_located() {
    // B = 0: a coasting axis stops after τ = v0·M/F_s, having covered v0·τ/2.
    let p = flat(0.0, 0.24);
    let v0 = 5e-3;
    let tau = v0 * p.mass / 0.24;
    let a = -0.24 / p.mass;
    assert!(rel(stop_time(v0, a, 0.0), tau) < 1e-15);
    // One sub-step longer than τ: stops exactly there and stays (|F| = 0 ≤ F_s).
    let mut s = AxisState {
        vel: v0,
        ..Default::default()
    };
    step_exact(&p, &mut s, 0.0, 3.0 * tau);
    assert_eq!(s.vel, 0.0);
    assert!(s.stuck);
    assert!(rel(s.pos, 0.5 * v0 * tau) < 1e-12, "{}", s.pos);
    // Stopping just short of τ: still moving, at the closed-form speed.
    let mut s = AxisState {
        vel: v0,
        ..Default::default()
    };
    step_exact(&p, &mut s, 0.0, 0.999 * tau);
    assert!(rel(s.vel, v0 + a * 0.999 * tau) < 1e-9, "{}", s.vel);
    assert!(!s.stuck);
    // With viscous friction: τ = ln(1 + k·v0·M/F_s)/k, and v(τ) = 0.
    let p = flat(0.1, 0.24);
    let k = p.viscous / p.mass;
    let want = libm::log1p(k * v0 / (0.24 / p.mass)) / k;
    let got = stop_time(v0, a, k);
    assert!(rel(got, want) < 1e-14, "{got} vs {want}");
    let (_, v) = linear_motion(v0, a, k, got);
    assert!(v.abs() < 1e-15 * v0.max(1.0), "{v}");
}

#[test]
fn at_rest_below_stiction_nothing_moves() {
    let p = AxisParams::PAPER_X;
    for f in [0.0, 0.239, -0.24, 0.24] {
        let mut s = AxisState::default();
        run(&p, &mut s, f, 0.5, 5000);
        assert_eq!((s.pos, s.vel), (0.0, 0.0), "F = {f}");
        assert!(s.stuck);
    }
}

#[test]
fn a_stop_under_a_small_opposing_force_stays_stuck() {
    // Moving forward, a −0.1 N force (|F| < F_s) and friction stop it; it then stays put.
    let p = flat(0.1, 0.24);
    let (v0, f) = (1e-3, -0.1);
    let a = (f - 0.24) / p.mass;
    let k = p.viscous / p.mass;
    let tau = stop_time(v0, a, k);
    let (dx, _) = linear_motion(v0, a, k, tau);
    let mut s = AxisState {
        vel: v0,
        ..Default::default()
    };
    run(&p, &mut s, f, 0.1, 100);
    assert_eq!(s.vel, 0.0);
    assert!(s.stuck);
    assert!(rel(s.pos, dx) < 1e-12);
    // The closed form x(τ) = v∞τ + (v0 − v∞)(1 − e^{−kτ})/k, v∞ = a/k (which cancels, so
    // it is itself good to only ~1e-9 here).
    let vinf = a / k;
    let want = vinf * tau + (v0 - vinf) * (1.0 - (-k * tau).exp()) / k;
    assert!(rel(dx, want) < 1e-8, "{dx} vs {want}");
}

#[test]
fn above_stiction_it_breaks_away_against_static_friction() {
    // From rest, F = 0.3 N > F_s = 0.24 N: over one step the friction is F_s.
    let p = AxisParams {
        load: 0.0,
        ..AxisParams::PAPER_X
    };
    let (f, h) = (0.3, 1e-4);
    let (a, k) = ((f - p.stiction) / p.mass, p.viscous / p.mass);
    let v = a / k * (1.0 - (-k * h).exp());
    let mut s = AxisState::default();
    step_exact(&p, &mut s, f, h);
    assert!(!s.stuck);
    // The held magnitude is the Stribeck curve at the step's mid-time, F_s to within
    // (F_s − F_c)·(v/V_s)² ≈ 10⁻⁹ N here; the Coulomb value would give 2.5× the speed.
    assert!(rel(s.vel, v) < 1e-6, "{} vs {v}", s.vel);
    // Backwards too.
    let mut s = AxisState::default();
    step_exact(&p, &mut s, -f, h);
    assert!(rel(s.vel, -v) < 1e-6);
    assert!(s.pos < 0.0);
}

#[test]
fn reversal_stops_then_breaks_away_within_one_step() {
    // Moving forward at v0, F = −0.5 N: stop at τ, then accelerate backwards against F_s for
    // the rest of the step.
    let p = flat(0.1, 0.2);
    let (v0, f, h) = (1e-4, -0.5, 1e-3);
    let k = p.viscous / p.mass;
    let a1 = (f - 0.2) / p.mass;
    let tau = stop_time(v0, a1, k);
    assert!(tau < h);
    let (dx1, _) = linear_motion(v0, a1, k, tau);
    let a2 = (f + 0.2) / p.mass;
    let (dx2, v2) = linear_motion(0.0, a2, k, h - tau);
    let mut s = AxisState {
        vel: v0,
        ..Default::default()
    };
    step_exact(&p, &mut s, f, h);
    assert!(rel(s.vel, v2) < 1e-12, "{} vs {v2}", s.vel);
    assert!(rel(s.pos, dx1 + dx2) < 1e-12);
    assert!(s.vel < 0.0 && !s.stuck);
}

#[test]
fn oscillating_force_around_zero_speed_does_not_chatter() {
    let p = AxisParams::PAPER_Y;
    let mut s = AxisState::default();
    for k in 0..10_000 {
        let f = if k % 2 == 0 { 0.19 } else { -0.19 };
        step_exact(&p, &mut s, f, 1e-4);
    }
    assert_eq!(s.pos, 0.0);
}

#[test]
fn halving_the_step_changes_a_stribeck_run_by_little() {
    // The Stribeck magnitude is the only thing held per step (at its mid-step value): with
    // a Stribeck velocity a thousand times lower than the paper's, halving the step moves
    // the result by under 10⁻³ relative, and second order: the change quarters.
    let p = AxisParams {
        stribeck_velocity: 0.01,
        ..AxisParams::PAPER_X
    };
    let go = |n: usize| {
        let mut s = AxisState::default();
        run(&p, &mut s, 0.35, 0.05, n);
        s
    };
    let (a, b, c) = (go(500), go(1000), go(2000));
    let (d1, d2) = ((a.pos - b.pos).abs(), (b.pos - c.pos).abs());
    assert!(d1 < 1e-3 * b.pos, "{d1} vs {}", b.pos);
    assert!((3.0..5.0).contains(&(d1 / d2)), "{d1} {d2}");
}

#[test]
fn sub_step_count_reads_a_whole_ratio_as_whole() {
    assert_eq!(substep_count(1e-3, 1e-6), 1000);
    assert_eq!(substep_count(1e-3, 2e-6), 500);
    assert_eq!(substep_count(1e-3, 1e-4), 10);
    assert_eq!(substep_count(1e-3, 5e-5), 20);
    assert_eq!(substep_count(1e-3, 3e-4), 4);
    assert_eq!(substep_count(1e-3, 1e-3), 1);
    assert_eq!(substep_count(1e-3, 0.999e-3), 2);
    // Euler keeps its original count, quirks and all.
    assert_eq!(Integrator::Euler.substeps(1e-3, 2e-6), 501);
    assert_eq!(Integrator::Euler.substeps(1e-3, 1e-4), 10);
    assert_eq!(Integrator::Exact.substeps(1e-3, 2e-6), 500);
}

#[test]
fn ids_round_trip() {
    for i in Integrator::ALL {
        assert_eq!(Integrator::from_id(i.id()), Some(i));
        let json = serde_json::to_string(&i).unwrap();
        assert_eq!(json, format!("\"{}\"", i.id()));
    }
    assert_eq!(Integrator::default(), Integrator::Euler);
    assert_eq!(Integrator::from_id("rk4"), None);
}
