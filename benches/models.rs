//! One ArmPam step, and one step with its analytic Jacobians (ns per call).

use criterion::{criterion_group, criterion_main, Criterion};
use goalassist_benches::default_arm_pam;
use ilqr::Dynamics;
use nalgebra::SVector;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let plant = default_arm_pam();
    let x = SVector::<f64, 8>::from([0.2, 0.9, 3.0, 4.0, 0.3, 0.5, 0.3, 0.5]);
    let u = SVector::<f64, 2>::new(0.4, 0.6);
    c.bench_function("armpam_step", |b| b.iter(|| plant.step(black_box(&x), black_box(&u), 1e-3)));
    c.bench_function("armpam_step_and_jacobians", |b| b.iter(|| plant.linearize(black_box(&x), black_box(&u), 1e-3)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
