//! Whole runs of the paper scenario (20 s at 1 kHz, rigid-body truth with 8 RK4 substeps):
//! `run/paper/<kind>` one controller, `run/paper/all-with-design` the design and every
//! controller of configs/paper.toml (four), sequentially.
//!
//! `run/vrths-case1`: the vRTHS benchmark's case 1 (41.18 s of El Centro at 4096 Hz,
//! 168 674 samples) from the scenario to the recorded traces of every row of
//! `configs/vrths-case1.toml` (`pi-lead`, `lqr`, the adaptive rows, `ideal`), the design
//! included, the rows run in parallel as `dss-nn run` does (rayon, each row its own truth),
//! without files.
//! `run/vrths-case1/<kind>` one row alone.
//!
//! `cargo bench --bench run`

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dss_nn::controller::ControllerKind;
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use dss_nn::sim::{Quiet, run_controller};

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
    vrths(&mut g);
    g.finish();
}

fn vrths(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    use rayon::prelude::*;
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/vrths-case1.toml"
    ));
    let sc = Scenario::load(path).unwrap();
    g.bench_function("vrths-case1", |b| {
        b.iter(|| {
            let setup = Setup::new(&sc).unwrap();
            let signal = setup.signal().unwrap();
            let runs: Vec<_> = sc
                .controllers
                .par_iter()
                .map(|&kind| {
                    let mut truth = setup.truth().unwrap();
                    run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet)
                        .unwrap()
                })
                .collect();
            assert_eq!(runs.len(), sc.controllers.len());
            runs
        })
    });
    let setup = Setup::new(&sc).unwrap();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    for &kind in &sc.controllers {
        g.bench_function(format!("vrths-case1/{}", kind.id()), |b| {
            b.iter(|| {
                run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap()
            })
        });
    }
}

// No HTML plots: criterion's plotters backend would look for a system font, and this crate
// enables plotters' ab_glyph backend without registering one for criterion.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
