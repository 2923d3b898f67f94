//! Benchmarks of the design-time solvers: `care/{16,32,50}` and `lyap/{16,32,50}` on seeded
//! random systems (CARE: unstable A with spectral radius ~2, 2 inputs, Q = I, R = I; lyap:
//! Hurwitz A with negative definite symmetric part, Q > 0).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dss_nn::lti::lyap;
use dss_nn::lti::riccati::care;
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

fn randn(rng: &mut StdRng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| StandardNormal.sample(rng))
}

fn bench_care(c: &mut Criterion) {
    let mut group = c.benchmark_group("care");
    for n in [16usize, 32, 50] {
        let mut rng = StdRng::seed_from_u64(1000 + n as u64);
        let a = randn(&mut rng, n, n) * (2.0 / (n as f64).sqrt());
        let b = randn(&mut rng, n, 2);
        let q = DMatrix::identity(n, n);
        let r = DMatrix::identity(2, 2);
        care(&a, &b, &q, &r).expect("benchmark CARE must be solvable");
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
            bch.iter(|| care(black_box(&a), black_box(&b), black_box(&q), black_box(&r)))
        });
    }
    group.finish();
}

fn bench_lyap(c: &mut Criterion) {
    let mut group = c.benchmark_group("lyap");
    for n in [16usize, 32, 50] {
        let mut rng = StdRng::seed_from_u64(2000 + n as u64);
        let m = randn(&mut rng, n, n);
        let s = randn(&mut rng, n, n);
        let a =
            -(&m * m.transpose() / n as f64 + DMatrix::identity(n, n) * 0.1) + (&s - s.transpose());
        let p = randn(&mut rng, n, n);
        let q = &p * p.transpose() + DMatrix::identity(n, n);
        lyap(&a, &q).expect("benchmark Lyapunov equation must be solvable");
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
            bch.iter(|| lyap(black_box(&a), black_box(&q)))
        });
    }
    group.finish();
}

// No HTML plots: criterion's plotters backend would look for a system font, and this crate
// enables plotters' ab_glyph backend without registering one for criterion.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_care, bench_lyap
}
criterion_main!(benches);
