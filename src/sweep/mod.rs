//! Robustness sweeps: Monte Carlo over an uncertain rig (the physical substructure) and
//! excitation, every listed controller on every sample.
//!
//! The sweep itself is a section of the scenario (`crate::scenario::sweep`: sample count,
//! seed, parameter distributions over the key paths of `crate::scenario::key_path`). This
//! module uses a scenario and its `[sweep]` section, in one direction:
//!
//! - `draws`: the SplitMix64 draws of sample `k` and the sampled scenario;
//! - `table`: the rows (one per sample and controller), `sweep.csv`, `sweep-summary.csv`
//!   and the per-controller statistics;
//! - `cdf`: the ISE distributions (empirical CDF) as data (drawn by
//!   `crate::plot::sweep`: `plot` is above `sweep`);
//! - `shards`: which samples a shard runs, manifests, the checks of a merge;
//! - `run`: every controller on every sample of a shard, in parallel;
//! - `dir`: writing a sweep directory and reading shard directories back;
//! - `resume`: the completed samples of a running sweep on disk, to resume after an
//!   interruption;
//! - `error`: the error type, [`SweepError`].
//!
//! Order of use: `draws` and `table` use no sibling but `error`; `cdf` and `shards` use
//! `table`; `run` uses `draws`, `shards` and `table`; `dir` uses `cdf`, `shards` and
//! `table`; `resume` uses `dir`, `shards` and `table`.

mod cdf;
mod dir;
mod draws;
mod error;
mod resume;
mod run;
mod shards;
mod table;

pub use cdf::{CDF_PNG, CDF_STEM, CDF_SVG, IseCdf, ise_cdfs};
pub use dir::read_manifest;
pub use draws::MAX_REJECTIONS;
pub use resume::{PARTIAL_DIR, sweep_files};
pub use shards::{
    InputFile, MANIFEST_FORMAT, MANIFEST_JSON, ShardSet, input_files, input_mismatch, scenario_hash,
};
pub use table::{SUMMARY_CSV, SWEEP_CSV, quantile, summary_csv};

pub use dir::{PlotFiles, merge_dirs, write_dir};
pub use error::SweepError;
pub use resume::Partial;
pub use run::{
    empty_table, run_sample, run_sample_until, run_samples, run_samples_until, run_sweep,
};
pub use shards::{Manifest, Shard};
pub use table::{ControllerSummary, SampleStatus, SweepRow, SweepTable};
