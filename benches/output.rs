//! The output path: `output/timeseries` formats the time series of one controller of the
//! paper scenario (20 s at 1 kHz, 20 001 rows, 15 columns) as `timeseries-<id>.csv` text
//! (criterion reports MB/s of CSV text); `output/timeseries-write` also writes it atomically
//! to a temporary directory.
//!
//! `cargo bench --bench output`

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dss_nn::scenario::{ControllerKind, Scenario};
use dss_nn::sim::files::{timeseries_csv, write_file};
use dss_nn::sim::run::{Quiet, run_controller};
use dss_nn::sim::setup::Setup;

fn bench(c: &mut Criterion) {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/paper.toml"));
    let sc = Scenario::load(path).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let run = run_controller(
        &setup,
        ControllerKind::LqrNnEmod,
        truth.as_mut(),
        signal.as_ref(),
        &mut Quiet,
    )
    .unwrap();
    let ts = sc.sample_time;
    let bytes = timeseries_csv(&run, ts).unwrap().len() as u64;
    let dir = std::env::temp_dir().join(format!("dss-nn-bench-output-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut g = c.benchmark_group("output");
    g.sample_size(20);
    g.throughput(Throughput::Bytes(bytes));
    g.bench_function("timeseries", |b| {
        b.iter(|| timeseries_csv(&run, ts).unwrap())
    });
    g.bench_function("timeseries-write", |b| {
        b.iter(|| {
            let text = timeseries_csv(&run, ts).unwrap();
            write_file(&dir, "timeseries-lqr-nn-emod.csv", &text).unwrap()
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

// No HTML plots (see benches/run.rs).
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
