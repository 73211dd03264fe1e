//! Criterion benchmark: tuner evaluations per second natively, on one thread and on two.
//!
//! One generation of the tuner's default size for four free gains (λ = 8) of the
//! reproduction preset (DFCMACSMC, the circle, the nominal plant, the full 10 s run), each
//! candidate the preset itself so that every evaluation runs to the end (a diverging
//! candidate stops early and costs less). Criterion's throughput line reads in
//! evaluations per second ("elem/s").

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use criterion::{criterion_group, Criterion, Throughput};
    use xytune_core::nurbs::ContourPreset;
    use xytune_core::presets;
    use xytune_core::scenario::Scenario;
    use xytune_core::tune::{FreeParam, TuneSpec};
    use xytune_rig::tuning;

    fn evaluations(c: &mut Criterion) {
        let base = presets::reproduction();
        let free = [
            "gains.cmac.r1",
            "gains.cmac.c1",
            "gains.cmac.eta",
            "gains.cmac.switching.phi",
        ]
        .iter()
        .map(|p| FreeParam::suggested(p, &base))
        .collect::<Result<Vec<_>, _>>()
        .unwrap_or_default();
        let spec = TuneSpec {
            contours: vec![ContourPreset::Circle],
            ..TuneSpec::new(base.clone(), free)
        };
        let jobs: Vec<(TuneSpec, Scenario)> =
            (0..8).map(|_| (spec.clone(), base.clone())).collect();
        let mut g = c.benchmark_group("tune_evaluations");
        g.throughput(Throughput::Elements(jobs.len() as u64));
        g.sample_size(10);
        for threads in [1, 2] {
            let Ok(pool) = tuning::pool(threads) else {
                continue;
            };
            g.bench_function(format!("{threads}_thread"), |b| {
                b.iter(|| tuning::evaluate_all(&pool, &jobs))
            });
        }
        g.finish();
    }

    criterion_group!(benches, evaluations);
}

#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_main!(native::benches);
