//! Tests of the controller diagnostics: known answers for the accumulators, and the replay
//! of a trace against what the loop fed its controllers.

use super::*;
use crate::cmac::Association;
use crate::control::PidGains;
use crate::cross_coupling::CrossCoupling;
use crate::presets;
use crate::sim::{self, Simulation};

fn layout() -> CmacLayout {
    CmacLayout::default()
}

#[test]
fn inputs_inside_one_block_visit_nothing_and_one_cell_per_layer() {
    for basis in [Basis::Binary, Basis::Gaussian] {
        let mut acc = NetworkAccumulator::new(layout(), basis);
        // A few µm of error against a 10 mm range: z within ±0.001.
        for k in 0..1000 {
            let a = k as f64 * 0.01;
            acc.record([1e-3 * a.sin(), 5e-4 * a.cos()]);
        }
        let d = acc.finish();
        assert!(d.visited_e <= 1e-3 && d.visited_e > 9e-4, "{d:?}");
        assert!(d.visited_edot <= 5e-4 && d.visited_edot > 4e-4, "{d:?}");
        assert_eq!(d.state_cells, 4, "{basis:?}: one cell per layer");
        assert_eq!(d.cells_total, 4 * 10 * 10);
        let want = if basis == Basis::Binary { 4 } else { 4 * 25 };
        assert_eq!(d.cells, want, "{basis:?}");
    }
}

#[test]
fn a_sweep_of_the_range_visits_all_of_it_and_every_cell() {
    for basis in [Basis::Binary, Basis::Gaussian] {
        let mut acc = NetworkAccumulator::new(layout(), basis);
        // Steps of 0.01 in z, finer than the narrowest edge block (1/8 of 2/9).
        for i in 0..=200 {
            for j in 0..=200 {
                acc.record([i as f64 / 100.0 - 1.0, j as f64 / 100.0 - 1.0]);
            }
        }
        // Beyond the range counts as its edge.
        acc.record([3.0, -7.0]);
        let d = acc.finish();
        assert_eq!(d.visited_e, 1.0);
        assert_eq!(d.visited_edot, 1.0);
        assert_eq!(d.state_cells, d.cells_total);
        assert_eq!(d.cells, d.cells_total);
    }
}

#[test]
fn mean_strength_at_the_origin_is_the_networks_known_value() {
    let at_origin = |layout: CmacLayout, basis| {
        let mut acc = NetworkAccumulator::new(layout, basis);
        for _ in 0..3 {
            acc.record([0.0, 0.0]);
        }
        acc.finish().mean_strength_sq
    };
    assert_eq!(at_origin(layout(), Basis::Binary), 4.0);
    assert!((at_origin(layout(), Basis::Gaussian) - 6.284).abs() < 1e-3);
    let active = CmacLayout {
        association: Association::Active,
        ..layout()
    };
    let want = 2.0 * (-4.0 * 0.125f64.powi(2)).exp() + 2.0 * (-4.0 * 0.375f64.powi(2)).exp();
    assert!((at_origin(active, Basis::Gaussian) - want).abs() < 1e-12);
    let empty = NetworkAccumulator::new(layout(), Basis::Binary).finish();
    assert_eq!(
        (empty.visited_e, empty.cells, empty.mean_strength_sq),
        (0.0, 0, 0.0)
    );
}

#[test]
fn term_shares_by_hand() {
    // a = 1, 1 → RMS 1; b = 0, 2 → RMS √2. Shares 1/(1 + √2) and √2/(1 + √2).
    let mut acc = TermAccumulator::new(["a", "b"]);
    acc.record([1.0, 0.0]);
    acc.record([-1.0, 2.0]);
    let t = acc.finish();
    let r2 = 2f64.sqrt();
    assert_eq!(t[0].term, "a");
    assert!((t[0].rms_a - 1.0).abs() < 1e-15);
    assert!((t[1].rms_a - r2).abs() < 1e-15);
    assert!((t[0].share - 1.0 / (1.0 + r2)).abs() < 1e-15);
    assert!((t[1].share - r2 / (1.0 + r2)).abs() < 1e-15);
    let zero = TermAccumulator::new(["a"]).finish();
    assert_eq!((zero[0].rms_a, zero[0].share), (0.0, 0.0));
}

/// A one-second run of `kind` on the reproduction preset.
fn short(kind: ControllerKind) -> Scenario {
    let mut s = presets::reproduction().with_controller(kind);
    s.duration = 1.0;
    s
}

/// The network's inputs as the loop formed them, cycle by cycle, from its records.
fn live_inputs(s: &Scenario) -> (Trace, Vec<[[f64; 2]; AXES]>) {
    let mut sim = Simulation::new(s).unwrap();
    let mut trace = Trace::default();
    let mut inputs = vec![];
    for _ in 0..s.steps() {
        let rec = sim.step();
        trace.push(&rec);
        inputs.push(std::array::from_fn(|i| {
            [
                rec.reference.pos[i] - rec.feedback.pos[i],
                rec.reference.vel[i] - rec.velocity[i],
            ]
        }));
    }
    (trace, inputs)
}

#[test]
fn the_replay_sees_what_the_controllers_saw() {
    for kind in [ControllerKind::Dfcmacsmc, ControllerKind::CmacSmc] {
        let s = short(kind);
        let (trace, inputs) = live_inputs(&s);
        let c = &s.gains.cmac;
        let basis = if kind == ControllerKind::Dfcmacsmc {
            Basis::Gaussian
        } else {
            Basis::Binary
        };
        let d = Diagnostics::of(&s, &trace).unwrap();
        for (i, axis) in d.axes().into_iter().enumerate() {
            let mut live = NetworkAccumulator::new(c.layout, basis);
            for (k, inp) in inputs.iter().enumerate() {
                let [e, edot] = inp[i];
                // The controller's sliding variable, to the bit.
                let s_k = if i == 0 { trace.sx[k] } else { trace.sy[k] };
                assert_eq!((-(c.c1 * e + edot)).to_bits(), s_k.to_bits());
                live.record([e / c.e_range, edot / c.edot_range]);
            }
            assert_eq!(axis.network, Some(live.finish()), "{kind:?} axis {i}");
            assert_eq!(axis.samples, s.steps());
        }
    }
}

#[test]
fn pid_terms_add_up_to_the_recorded_feedback() {
    let s = short(ControllerKind::PidFf);
    let (trace, inputs) = live_inputs(&s);
    let p: PidGains = s.gains.pid_x;
    let mut integral = 0.0f64;
    let (mut sp, mut si, mut sd, mut sf) = (0.0, 0.0, 0.0, 0.0);
    for (k, inp) in inputs.iter().enumerate() {
        let [e, edot] = inp[0];
        integral = (integral + p.ki * e * s.control_period).clamp(-p.i_limit, p.i_limit);
        let own = p.kp * e + integral + p.kd * edot;
        assert_eq!(own.to_bits(), trace.ux_fb[k].to_bits(), "cycle {k}");
        sp += (p.kp * e).powi(2);
        si += integral.powi(2);
        sd += (p.kd * edot).powi(2);
        sf += trace.ux_eq[k].powi(2);
    }
    let n = inputs.len() as f64;
    let want = [sp, si, sd, sf].map(|v| (v / n).sqrt());
    let d = Diagnostics::of(&s, &trace).unwrap();
    let names: Vec<&str> = d.x.terms.iter().map(|t| t.term.as_str()).collect();
    assert_eq!(names, ["p", "i", "d", "feedforward"]);
    for (t, w) in d.x.terms.iter().zip(want) {
        assert!((t.rms_a - w).abs() <= 1e-12 * w.max(1e-12), "{t:?} vs {w}");
    }
    let total: f64 = d.x.terms.iter().map(|t| t.share).sum();
    assert!((total - 1.0).abs() < 1e-12);
    assert_eq!(d.x.network, None);
    assert_eq!(d.x.outside_boundary, None);
}

#[test]
fn the_shipped_preset_barely_moves_the_network_and_stays_in_the_boundary_layer() {
    let s = short(ControllerKind::CmacSmc);
    let d = Diagnostics::of(&s, &sim::run(&s).unwrap()).unwrap();
    let n = d.x.network.unwrap();
    assert!(n.visited_e < 0.01 && n.visited_edot < 0.1, "{n:?}");
    assert_eq!(n.mean_strength_sq, 4.0);
    assert!(n.state_cells <= 8, "{n:?}");
    assert_eq!(d.x.outside_boundary, Some(0.0));
    let names: Vec<&str> = d.x.terms.iter().map(|t| t.term.as_str()).collect();
    assert_eq!(names, ["adaptive", "switching"]);
}

#[test]
fn cross_coupling_is_a_term_of_its_own_when_on() {
    let mut s = short(ControllerKind::PidFf);
    s.gains.ccc = CrossCoupling { kp: 100.0, kd: 0.1 };
    let d = Diagnostics::of(&s, &sim::run(&s).unwrap()).unwrap();
    let last = d.x.terms.last().unwrap();
    assert_eq!(last.term, "cross_coupling");
    assert!(last.rms_a > 0.0);
    let mut smc = short(ControllerKind::Smc);
    smc.gains.ccc = s.gains.ccc;
    let d = Diagnostics::of(&smc, &sim::run(&smc).unwrap()).unwrap();
    let names: Vec<&str> = d.y.terms.iter().map(|t| t.term.as_str()).collect();
    assert_eq!(names, ["equivalent", "switching", "cross_coupling"]);
    assert!(d.y.outside_boundary.is_some());
}

#[test]
fn summaries_read_as_documented() {
    let a = AxisDiagnostics {
        network: Some(NetworkDiagnostics {
            visited_e: 0.00246,
            visited_edot: 0.006,
            cells: 100,
            state_cells: 4,
            cells_total: 400,
            mean_strength_sq: 6.2838,
        }),
        outside_boundary: Some(0.0),
        terms: vec![
            TermShare {
                term: "adaptive".into(),
                rms_a: 0.269,
                share: 0.994,
            },
            TermShare {
                term: "switching".into(),
                rms_a: 0.0017,
                share: 0.006,
            },
        ],
        u_rms_a: 0.269,
        samples: 10,
    };
    assert_eq!(
        a.network_summary().unwrap(),
        "visited 0.246 % of e, 0.600 % of ė range; 100 of 400 cells (4 held the state); \
         mean Σξ² 6.284; |s|>Φ 0.0 %"
    );
    assert_eq!(
        a.terms_summary(),
        "adaptive 99.4 %, switching 0.6 % of Σ RMS (u 0.2690 A rms)"
    );
    let sgn = AxisDiagnostics {
        outside_boundary: None,
        ..a.clone()
    };
    assert!(sgn.network_summary().unwrap().ends_with("|s|>Φ n/a (sgn)"));
    let smc = AxisDiagnostics {
        network: None,
        outside_boundary: Some(0.25),
        ..a
    };
    assert_eq!(smc.network_summary(), None);
    assert!(smc.terms_summary().ends_with("; |s|>Φ 25.0 %"));
}
