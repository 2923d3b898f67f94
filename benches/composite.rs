//! `compensator/lqr-nn-composite`: one sample of the composite filtered-regressor compensator
//! alone at the default size of configs/paper.toml (2 channels: 6 displacement taps, 2
//! velocity-channel taps and a bias per wheel, 34 weights; the nominal `G_yu` of the paper
//! closed loop, 32 states, minimal 26, balanced-truncated to 12). The whole controller step
//! with this compensator is `step/lqr-nn-composite` in `benches/step.rs`.
//!
//! `cargo bench --bench composite` (knobs: `COMPOSITE_SLICES`, `COMPOSITE_NO_NEWTON`,
//! `COMPOSITE_RATE_TAPS`, `COMPOSITE_VELOCITY_TAPS`, see below).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dss_nn::nn::CompositeCompensator;
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

fn bench(c: &mut Criterion) {
    let sc =
        Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let cl = &setup.closed_loop();
    let mut law = sc.nn.composite.clone();
    if let Ok(k) = std::env::var("COMPOSITE_SLICES") {
        law.newton_slices = k.parse().unwrap();
    }
    if std::env::var("COMPOSITE_NO_NEWTON").is_ok() {
        law.rate = 0.0;
    }
    // COMPOSITE_RATE_TAPS=0: the displacement-only basis (N = 13, 26 weights)
    if let Some(t) = std::env::var("COMPOSITE_RATE_TAPS")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        law.rate_taps = t;
    }
    // COMPOSITE_VELOCITY_TAPS=0: without the velocity channels
    if let Some(t) = std::env::var("COMPOSITE_VELOCITY_TAPS")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        law.velocity_taps = t;
    }
    let velocity = sc.rig.strut_velocity_model().unwrap();
    let mut comp = CompositeCompensator::with_velocity_model(
        &law,
        2,
        &cl.a,
        &cl.b_u,
        &cl.c,
        sc.sample_time,
        sc.nn.weight_bound,
        Some(&velocity),
    )
    .unwrap();
    let mut k = 0u64;
    let mut uf = [0.0; 2];
    c.bench_function("compensator/lqr-nn-composite", |b| {
        b.iter(|| {
            k += 1;
            let t = k as f64 * 1e-3;
            let d = [2.5e-3 * (40.0 * t).sin(), 2.5e-3 * (40.0 * t + 1.0).sin()];
            let y = [1e-5 * (40.0 * t + 0.3).sin(), 1e-5 * (40.0 * t).cos()];
            let st = comp.step(black_box(&d), black_box(&y), &[], &mut uf);
            black_box((st, uf))
        })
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
