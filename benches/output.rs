//! The output path: `output/timeseries` formats the time series of one controller of the
//! paper scenario (20 s at 1 kHz, 20 001 rows, 15 columns) as `timeseries-<id>.csv` text
//! (criterion reports MB/s of CSV text); `output/timeseries-write` also writes it atomically
//! to a temporary directory; `output/timeseries-stream` writes it as `dss-nn run` does, row by
//! row through [`TimeseriesStream`] (the run's samples replayed from its trace), and commits it.
//! Compare with `run/paper/all-with-design` of `cargo bench --bench run` (the four controllers'
//! runs without any file) for the share of writing in a `run --no-plots`.
//!
//! `cargo bench --bench output`

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dss_nn::controller::ControllerKind;
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use dss_nn::sim::files::{TimeseriesStream, timeseries_csv, write_file};
use dss_nn::sim::{Quiet, run_controller};
use dss_nn::sim::{RunObserver, Sample};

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
    let bytes = timeseries_csv(&run).unwrap().len() as u64;
    let dir = std::env::temp_dir().join(format!("dss-nn-bench-output-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut g = c.benchmark_group("output");
    g.sample_size(20);
    g.throughput(Throughput::Bytes(bytes));
    g.bench_function("timeseries", |b| b.iter(|| timeseries_csv(&run).unwrap()));
    g.bench_function("timeseries-write", |b| {
        b.iter(|| {
            let text = timeseries_csv(&run).unwrap();
            write_file(&dir, "timeseries-lqr-nn-emod.csv", &text).unwrap()
        })
    });
    let tr = &run.trace;
    let dims = (tr.d.len(), tr.y.len(), tr.u.len());
    g.bench_function("timeseries-stream", |b| {
        b.iter(|| {
            let mut stream =
                TimeseriesStream::create(&dir, ControllerKind::LqrNnEmod, ts, dims).unwrap();
            let col = |c: &[Vec<f64>], k: usize| -> [f64; 2] { [c[0][k], c[1][k]] };
            for k in 0..tr.len() {
                let (d, z1, z2) = (col(&tr.d, k), col(&tr.z1, k), col(&tr.z2, k));
                let (y, u, uf) = (col(&tr.y, k), col(&tr.u, k), col(&tr.uf, k));
                stream.sample(&Sample {
                    k,
                    t: tr.t[k],
                    d: &d,
                    z1: &z1,
                    z2: &z2,
                    y: &y,
                    u: &u,
                    uf: &uf,
                    uf_active: tr.uf_active[k],
                    parameters: &[],
                    outputs: &z1,
                    reference: &[],
                    f_m: &[],
                    u_da: &[],
                });
            }
            stream.finish().unwrap().commit().unwrap()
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
