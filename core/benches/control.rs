//! Criterion benchmarks: one control update per controller, one 10 s simulation, the
//! metrics of a run, the whole `xytune reproduce` workload (4 contours × 3 controllers),
//! and the re-run of that simulation after a control point is moved.

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::hint::black_box;

    use criterion::{criterion_group, Criterion};
    use xytune_core::control::{AxisMeasurement, AxisReference, Controller as _};
    use xytune_core::control_loop::AxisController;
    use xytune_core::metrics::Metrics;
    use xytune_core::nurbs::ContourPreset;
    use xytune_core::presets;
    use xytune_core::resume::Rerun;
    use xytune_core::scenario::ControllerKind;
    use xytune_core::sim;

    fn control_update(c: &mut Criterion) {
        let mut g = c.benchmark_group("control_update");
        for kind in ControllerKind::ALL {
            let s = presets::reproduction().with_controller(kind);
            let mut ctrl = AxisController::for_axis(&s, 0);
            let mut k = 0u64;
            g.bench_function(kind.id(), |b| {
                b.iter(|| {
                    k += 1;
                    let t = k as f64 * 1e-3;
                    let r = AxisReference {
                        pos: 0.025 * t.sin(),
                        vel: 0.025 * t.cos(),
                        acc: 0.0,
                    };
                    let m = AxisMeasurement {
                        pos: r.pos - 2e-6 * (t * 7.0).sin(),
                        vel: r.vel,
                    };
                    black_box(ctrl.update(black_box(&r), black_box(&m), 1e-3))
                })
            });
        }
        g.finish();
    }

    fn simulation(c: &mut Criterion) {
        let mut g = c.benchmark_group("simulation");
        g.sample_size(20);
        let s = presets::reproduction();
        g.bench_function("circle_dfcmacsmc_10s", |b| {
            b.iter(|| black_box(sim::run(black_box(&s))))
        });
        let trace = sim::run(&s).unwrap_or_default();
        let curve = ContourPreset::Circle.curve();
        g.bench_function("metrics_10s", |b| {
            b.iter(|| black_box(Metrics::of(&trace, &curve)))
        });
        // Each iteration moves one control point of the circle (back and forth by 0.1 mm)
        // and re-runs: point 1's span starts at u = 0 (all 10 000 periods again), point 4's
        // at u = 0.5 (the last 5 000), point 6's at u = 0.75 (the last 2 500).
        for point in [1, 4, 6] {
            let mut edited = s.clone();
            let mut rerun = Rerun::new();
            let _ = rerun.run(&edited);
            let mut k = 0u32;
            g.bench_function(format!("rerun_after_moving_point_{point}"), |b| {
                b.iter(|| {
                    k += 1;
                    edited.contour.points[point][0] += if k % 2 == 1 { 1e-4 } else { -1e-4 };
                    black_box(rerun.run(black_box(&edited)).map(|(t, r)| (t.len(), r)))
                })
            });
        }
        g.bench_function("reproduce_all", |b| {
            b.iter(|| {
                let mut total = 0.0;
                for p in ContourPreset::ALL {
                    for kind in [
                        ControllerKind::CmacSmc,
                        ControllerKind::Dfcmacsmc,
                        ControllerKind::PidFf,
                    ] {
                        let s = presets::for_contour(p).with_controller(kind);
                        if let Ok(t) = sim::run(&s) {
                            total += Metrics::of(&t, &p.curve()).ate;
                        }
                    }
                }
                black_box(total)
            })
        });
        g.finish();
    }

    criterion_group!(benches, control_update, simulation);
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    native::benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
}
