//! Benchmarks of the LTI state-space core: ZOH discretization (augmented matrix exponential)
//! and Hessenberg-based frequency response of a random stable n = 32, m = 4, p = 4 system.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dss_nn::lti::Discretization;
use dss_nn::lti::{StateSpace, TimeBase};
use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Random stable system: A = A0 - (Gershgorin bound + 0.5) I.
fn random_stable(n: usize, m: usize, p: usize, seed: u64) -> StateSpace {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut draw =
        |r: usize, c: usize| DMatrix::<f64>::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0));
    let a0 = draw(n, n);
    let shift = (0..n)
        .map(|i| a0.row(i).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
        + 0.5;
    let a = a0 - DMatrix::identity(n, n) * shift;
    StateSpace::new(a, draw(n, m), draw(p, n), draw(p, m), TimeBase::Continuous)
        .expect("valid random system")
}

fn bench(c: &mut Criterion) {
    let sys = random_stable(32, 4, 4, 1);
    c.bench_function("c2d/zoh/32", |b| {
        b.iter(|| black_box(&sys).c2d(black_box(1e-3), Discretization::Zoh))
    });
    let omega: Vec<f64> = (0..100)
        .map(|k| 10f64.powf(-2.0 + 5.0 * k as f64 / 99.0))
        .collect();
    c.bench_function("freq_response/32x4x4/100", |b| {
        b.iter(|| black_box(&sys).freq_response(black_box(&omega)))
    });
}

// No HTML plots: criterion's plotters backend would look for a system font, and this crate
// enables plotters' ab_glyph backend without registering one for criterion.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
