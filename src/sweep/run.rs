//! Running a sweep: every controller on every sample of a shard, samples in parallel.
//!
//! The design ([`Setup`]) depends only on the parts of the scenario a sweep cannot sample
//! (rig, design weights, sample time, NN settings), so one setup serves every sample; each
//! sample builds its own truth model and signal from its sampled scenario and runs the
//! controllers one after the other on them, exactly as `dss-nn run` does
//! ([`crate::sim::run_controller`], then [`crate::sim::files::summarize`]); draws come
//! from [`super::draws`].
//!
//! Samples are distributed over the current rayon thread pool (install a pool with the
//! wanted thread count around the call; without the default feature `parallel` they run in
//! order). A sample's rows depend only on the setup, the scenario and
//! its index, and the rows are collected in sample order, so the result is the same for any
//! thread count. A sample that fails (invalid sampled scenario, truth or signal that cannot
//! be built, a metric that cannot be computed, even a panic) becomes `failed` rows; a run that
//! stops early becomes a `diverged` row; neither stops the sweep.

use std::panic::{AssertUnwindSafe, catch_unwind};

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use super::error::SweepError;
use super::shards::Shard;
use super::table::{SampleStatus, SweepRow, SweepTable};
use crate::scenario::Scenario;
use crate::scenario::SweepConfig;
use crate::signal::build_signal;
use crate::sim::Setup;
use crate::sim::SummaryRow;
use crate::sim::files::summarize;
use crate::sim::{RunObserver, run_with_parts};

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// The rows of sample `k`, one per controller of `setup.scenario` in its order.
///
/// `setup` must be built from the scenario `cfg` belongs to; a relative road file of the
/// signal is resolved against the scenario's [`Scenario::base_dir`].
pub fn run_sample(setup: &Setup, cfg: &SweepConfig, k: usize) -> Vec<SweepRow> {
    run_sample_until(setup, cfg, k, &|| false).unwrap_or_default()
}

/// A run observer that stops the run when `stop` says so.
struct StopWhen<'a>(&'a (dyn Fn() -> bool + Sync));

impl RunObserver for StopWhen<'_> {
    fn should_stop(&self) -> bool {
        (self.0)()
    }
}

/// As [`run_sample`], polling `stop` while the controllers run (every
/// `<dyn RunObserver>::EVERY` samples): `None` once it returns `true`, so that an
/// interrupted sample is never taken for a finished one.
pub fn run_sample_until(
    setup: &Setup,
    cfg: &SweepConfig,
    k: usize,
    stop: &(dyn Fn() -> bool + Sync),
) -> Option<Vec<SweepRow>> {
    let base = &setup.scenario;
    let ny = setup.closed_loop.c.nrows();
    let n_metrics = SummaryRow::metric_columns(ny, setup.has_reference()).len();
    let (values, sampled) = cfg.sample(base, k);
    let row = |c: &str, status, metrics: Vec<Option<f64>>, detail: String| SweepRow {
        sample: k,
        controller: c.to_string(),
        values: values.clone(),
        status,
        metrics,
        detail,
    };
    let failed_all = |detail: String| -> Vec<SweepRow> {
        base.controllers
            .iter()
            .map(|c| {
                row(
                    c.id(),
                    SampleStatus::Failed,
                    vec![None; n_metrics],
                    detail.clone(),
                )
            })
            .collect()
    };
    let sc = match sampled {
        Ok(sc) => sc,
        Err(e) => return Some(failed_all(format!("sampled scenario: {e}"))),
    };
    let work = || -> Result<Vec<SweepRow>, String> {
        let signal = build_signal(&sc.signal, base.base_dir()).map_err(|e| e.to_string())?;
        let mut truth = setup.truth_of(&sc).map_err(|e| e.to_string())?;
        // a component plant's sample changes the numerical substructure too (the specimen's
        // share); the design stays the nominal one
        let parts = setup.component_rig_of(&sc).map_err(|e| e.to_string())?;
        let mut rows = Vec::with_capacity(sc.controllers.len());
        for &c in &sc.controllers {
            let run = match run_with_parts(
                setup,
                parts.as_ref(),
                c,
                truth.as_mut(),
                signal.as_ref(),
                &mut StopWhen(stop),
            ) {
                Ok(r) => r,
                Err(e) => {
                    rows.push(row(
                        c.id(),
                        SampleStatus::Failed,
                        vec![None; n_metrics],
                        e.to_string(),
                    ));
                    continue;
                }
            };
            if let Some(status) = SampleStatus::of_stopped(&run.status) {
                rows.push(row(
                    c.id(),
                    status,
                    vec![None; n_metrics],
                    run.status.to_string(),
                ));
                continue;
            }
            match summarize(&run) {
                Ok(s) => {
                    let m = s.metrics();
                    if m.iter().flatten().all(|v| v.is_finite()) {
                        rows.push(row(c.id(), SampleStatus::Ok, m, String::new()));
                    } else {
                        rows.push(row(
                            c.id(),
                            SampleStatus::Failed,
                            vec![None; n_metrics],
                            "non-finite metric".into(),
                        ));
                    }
                }
                Err(e) => rows.push(row(
                    c.id(),
                    SampleStatus::Failed,
                    vec![None; n_metrics],
                    e.to_string(),
                )),
            }
        }
        Ok(rows)
    };
    let rows = match catch_unwind(AssertUnwindSafe(work)) {
        Ok(Ok(rows)) => rows,
        Ok(Err(e)) => failed_all(e),
        Err(p) => failed_all(format!("panic: {}", panic_message(p.as_ref()))),
    };
    // a run stopped by `stop` reads as failed: the sample did not finish
    (!stop()).then_some(rows)
}

/// Runs shard `shard` of the sweep `cfg` of `setup.scenario` on the current rayon pool;
/// `progress` is called once per finished sample (from worker threads).
///
/// # Errors
/// [`SweepError::Config`] when `cfg` does not fit the scenario or passes its limits
/// (`scenario::limits::check_sweep` with the pool's thread count).
pub fn run_sweep(
    setup: &Setup,
    cfg: &SweepConfig,
    shard: Shard,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepTable, SweepError> {
    let rows = run_samples(setup, cfg, &shard.samples(cfg.samples), &|_, _| progress())?;
    Ok(SweepTable {
        rows,
        ..empty_table(setup, cfg)
    })
}

/// The layout of the sweep `cfg` of `setup.scenario`'s table, without rows.
pub fn empty_table(setup: &Setup, cfg: &SweepConfig) -> SweepTable {
    SweepTable {
        columns: cfg.columns(),
        n_outputs: setup.closed_loop.c.nrows(),
        criteria: setup.has_reference(),
        controllers: setup
            .scenario
            .controllers
            .iter()
            .map(|c| c.id().to_string())
            .collect(),
        rows: Vec::new(),
    }
}

/// Runs the samples `samples` of the sweep `cfg` on the current rayon pool and returns their
/// rows in the order of `samples`; `done` is called with each finished sample's index and
/// rows, from worker threads (e.g. to keep them on disk, `super::resume`).
///
/// # Errors
/// As [`run_sweep`].
pub fn run_samples(
    setup: &Setup,
    cfg: &SweepConfig,
    samples: &[usize],
    done: &(dyn Fn(usize, &[SweepRow]) + Sync),
) -> Result<Vec<SweepRow>, SweepError> {
    run_samples_until(setup, cfg, samples, done, &|| false)
}

/// As [`run_samples`], stopping early when `stop` returns `true` (polled while each sample
/// simulates, e.g. a Ctrl-C flag): the samples that finished before are returned (and were
/// passed to `done`), an interrupted one is neither returned nor passed to `done`, and the
/// samples not started yet are skipped. The caller tells an early stop by `stop()`.
///
/// # Errors
/// As [`run_sweep`].
pub fn run_samples_until(
    setup: &Setup,
    cfg: &SweepConfig,
    samples: &[usize],
    done: &(dyn Fn(usize, &[SweepRow]) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<SweepRow>, SweepError> {
    let sc: &Scenario = &setup.scenario;
    cfg.validate(sc).map_err(|e| e.within("sweep"))?;
    #[cfg(feature = "parallel")]
    let (threads, samples) = (rayon::current_num_threads(), samples.par_iter());
    #[cfg(not(feature = "parallel"))]
    let (threads, samples) = (1, samples.iter());
    crate::scenario::limits::check_sweep(sc, cfg, threads)?;
    let rows: Vec<Vec<SweepRow>> = samples
        .filter_map(|&k| {
            if stop() {
                return None;
            }
            let r = run_sample_until(setup, cfg, k, stop)?;
            done(k, &r);
            Some(r)
        })
        .collect();
    Ok(rows.into_iter().flatten().collect())
}
