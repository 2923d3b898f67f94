//! Parallel efficiency of a robustness sweep: a 40-sample sweep of configs/paper-sweep.toml
//! (the 4 controllers of the scenario per sample) on 1 and on 2 threads. Efficiency = t(1) / (2 t(2)).
//!
//! Each iteration is a whole sweep, so the chirp is shortened to `DSS_SWEEP_BENCH_SECONDS`
//! (default 5 s instead of 20 s; the work per sample scales with it, the parallel structure
//! does not):
//!
//! ```text
//! cargo bench --bench sweep -- --warm-up-time 1 --measurement-time 2
//! ```

use std::hint::black_box;
use std::path::Path;

use criterion::Criterion;
use dss_nn::scenario::Scenario;
use dss_nn::signal::SignalConfig;
use dss_nn::sim::Setup;
use dss_nn::sweep::{Shard, run_sweep};

fn bench(c: &mut Criterion) {
    let seconds: f64 = std::env::var("DSS_SWEEP_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5.0);
    let mut sc = Scenario::load(Path::new("configs/paper-sweep.toml")).expect("paper-sweep.toml");
    if let SignalConfig::Chirp(ch) = &mut sc.signal {
        ch.duration = seconds;
        ch.ramp_time = seconds;
    }
    let cfg = {
        let mut c = sc.sweep.clone().expect("[sweep]");
        c.samples = 40;
        c
    };
    let setup = Setup::new(&sc).expect("design");
    let mut g = c.benchmark_group("sweep-40");
    g.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        g.bench_function(format!("threads-{threads}"), |b| {
            b.iter(|| {
                let t = pool
                    .install(|| run_sweep(&setup, &cfg, Shard::ALL, &|| {}))
                    .expect("sweep");
                black_box(t.rows.len())
            })
        });
    }
    g.finish();
}

fn main() {
    // No HTML plots: criterion's plotters would need a registered font.
    let mut c = Criterion::default().without_plots().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
