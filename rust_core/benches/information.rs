//! Information-core costs at the paper's size (K = 256, wide sensor σ = 5):
//! one Bayes update (eq. (4)) and one information-value recomputation (eq. (7)).
use criterion::{criterion_group, criterion_main, Criterion};
use rust_core::info::{information_value, Belief, SensorModel};
use std::hint::black_box;

fn bench_information(c: &mut Criterion) {
    let wide = SensorModel::gaussian(5.0, 256).expect("sigma 5 over 256 classes is a valid sensor");
    let mut belief = Belief::uniform(256).expect("256 classes are valid");
    belief
        .update(15, &wide)
        .expect("reading 15 is possible under a uniform belief");
    let prior = belief.probabilities().to_vec();

    let uniform = vec![1.0 / 256.0; 256];
    c.bench_function("information_value K=256 wide, uniform prior", |b| {
        b.iter(|| information_value(black_box(&uniform), black_box(&wide)))
    });
    c.bench_function("information_value K=256 wide, after one reading", |b| {
        b.iter(|| information_value(black_box(&prior), black_box(&wide)))
    });
    c.bench_function("bayes_update K=256 wide", |b| {
        b.iter_batched_ref(
            || Belief::uniform(256).expect("256 classes are valid"),
            |fresh| {
                fresh
                    .bayes_update(black_box(14), &wide)
                    .expect("reading 14 is possible under a uniform belief")
            },
            criterion::BatchSize::SmallInput,
        )
    });
    c.bench_function("build gaussian sensor K=256", |b| {
        b.iter(|| {
            SensorModel::gaussian(black_box(5.0), 256)
                .expect("sigma 5 over 256 classes is a valid sensor")
        })
    });
}

criterion_group!(benches, bench_information);
criterion_main!(benches);
