//! Criterion benchmark: study runs per second natively, on one thread and on two.
//!
//! The first 16 runs of `assets/studies/robustness-mass-friction.json` (its first sample on
//! the four contours with the four controllers: 10 s runs of the robustness preset), made
//! as `xytune study run` makes them, in a rayon pool. Criterion's throughput line reads in
//! runs per second ("elem/s").

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use criterion::{criterion_group, Criterion, Throughput};
    use rayon::prelude::*;
    use xytune_core::study;
    use xytune_rig::tuning;

    fn runs(c: &mut Criterion) {
        let s = study::presets()[0].1.clone();
        let ids: Vec<u64> = (0..16).collect();
        let mut g = c.benchmark_group("study_runs");
        g.throughput(Throughput::Elements(ids.len() as u64));
        g.sample_size(10);
        for threads in [1, 2] {
            let Ok(pool) = tuning::pool(threads) else {
                continue;
            };
            g.bench_function(format!("{threads}_thread"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        ids.par_iter()
                            .map(|&i| s.run(&s.run_id(i)))
                            .collect::<Vec<_>>()
                    })
                })
            });
        }
        g.finish();
    }

    criterion_group!(benches, runs);
}

#[cfg(not(target_arch = "wasm32"))]
criterion::criterion_main!(native::benches);
