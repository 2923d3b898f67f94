//! Whole runs of the paper scenario (20 s at 1 kHz, rigid-body truth with 8 RK4 substeps):
//! `run/paper/<kind>` one controller, `run/paper/all-with-design` the design and every
//! controller of configs/paper.toml (four), sequentially.
//!
//! `cargo bench --bench run`

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dss_nn::scenario::{ControllerKind, Scenario};
use dss_nn::sim::run::{Quiet, run_controller};
use dss_nn::sim::setup::Setup;

fn bench(c: &mut Criterion) {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/paper.toml"));
    let sc = Scenario::load(path).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let signal = dss_nn::signal::build_signal(&sc.signal, path.parent().unwrap()).unwrap();
    let mut truth = setup.truth().unwrap();
    let mut g = c.benchmark_group("run");
    g.sample_size(10);
    for kind in [
        ControllerKind::Lqr,
        ControllerKind::LqrNnEmod,
        ControllerKind::LqrNnParamError,
    ] {
        g.bench_function(format!("paper/{}", kind.id()), |b| {
            b.iter(|| {
                run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap()
            })
        });
    }
    g.bench_function("paper/all-with-design", |b| {
        b.iter(|| {
            let setup = Setup::new(&sc).unwrap();
            for &kind in &sc.controllers {
                run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap();
            }
        })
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
