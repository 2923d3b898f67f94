//! Design of the paper scenario: blocks -> (36) -> LQR + Kalman -> (39) -> closed loop (12)
//! with P and F, discretization of the controller, numerical substructure and observer.
//!
//! `cargo bench --bench design`

use criterion::{Criterion, criterion_group, criterion_main};
use dss_nn::design::{ClosedLoop, DssPlant, LqgDesign};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use std::hint::black_box;

fn paper() -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/paper.toml");
    Scenario::load(std::path::Path::new(path)).expect("paper scenario")
}

fn bench(c: &mut Criterion) {
    let sc = paper();
    let blocks = sc.rig.blocks().unwrap();
    let plant = DssPlant::new(blocks.g0, blocks.g1, blocks.g2).unwrap();
    let mut g = c.benchmark_group("design");
    g.bench_function("lqg/paper", |b| {
        b.iter(|| {
            let d = LqgDesign::new(black_box(&plant), &sc.design).unwrap();
            ClosedLoop::new(&d).unwrap()
        })
    });
    g.bench_function("setup/paper", |b| {
        b.iter(|| Setup::new(black_box(&sc)).unwrap())
    });
    g.finish();
}

// No HTML plots: criterion's plotters backend would look for a system font, and this crate
// enables plotters' ab_glyph backend without registering one for criterion.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
