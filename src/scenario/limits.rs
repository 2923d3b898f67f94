//! Bounded resources: the memory and the work of a command, estimated from the scenario
//! before anything is allocated or run, and refused with the key that drives the estimate
//! when they pass a limit (`[limits]`).
//!
//! A mistyped size (`sample_time = 1e-12`, `duration = 1e12`, `truth.substeps = 1e9`,
//! `truth.actuator.delay_samples = 1e15`, `nn.composite.taps = 1e6`) would otherwise abort
//! the process on a failed allocation or run for ever. The estimate is a sum of items, each
//! tied to the key that sets its size:
//!
//! | item | key | memory | work per run |
//! |---|---|---|---|
//! | recorded samples `N = duration / sample_time + 1` | `sample_time` or `signal.duration` (`limits.trace_rows` beyond it) | `min(N, trace_rows) 8 c_t + 200 kB` bytes per controller (the trace for the figures, `c_t = 1 + n_d + 4 n_y + 2 n_u` columns with the running ISE; the time series streams to disk and the metrics are running sums, so a longer run needs no more) | `N` controller steps (39) and numerical-substructure steps |
//! | truth integration | `truth.substeps` | - | `N substeps` RK4 steps |
//! | actuator transport delay | `truth.actuator.delay_samples` | `16 delay_samples` bytes | - |
//! | basis (16) of laws (18), (32): `N_b = n_d taps + bias` | `nn.basis.taps` | `N_b^2 (1 + n_u)` + `2 n_x N_b` numbers (law 32) | `2 N_b^3 / 3 + 2 N_b^2 n_u + 4 n_x N_b` flop per step (law 32) |
//! | basis delay line `(taps - 1) tap_spacing + 1` samples | `nn.basis.tap_spacing` (or `taps`) | `n_d` numbers per slot | - |
//! | composite weights `p = N n_u` | `nn.composite.taps` (or the velocity / rate taps) | `4 p^2` numbers | `p^3 / 3 + 8 p^2` flop per step |
//! | composite tap ring buffers | the spacing (or taps) of the longest channel | `n_y n_q n_u` numbers per slot | - |
//! | ISO 8608 road cosines | `signal.components` | 24 bytes each | `40 n_d components` flop per sample |
//! | design of a transfer-function plant with `n` states | `tf` | `320 (2n)^2` bytes | `200 (2n)^3` flop |
//! | sweep: samples x controllers | `sweep.samples` | one run per worker thread, 200 bytes per row | the runs |
//!
//! Work is counted in floating-point operations (flop), roughly: one RK4 substep of the
//! rigid-body truth is taken as 600 flop; the paper scenario (4 controllers, 20 s at 1 kHz)
//! is about 1.1e9 flop. The defaults refuse what would need more than 8 GB
//! ([`Limits::memory_mb`] = 8192) or about a day of computing ([`Limits::work`] = 1e14
//! flop); both can be raised in `[limits]`:
//!
//! ```toml
//! [limits]
//! memory_mb = 32000
//! work = 1e15
//! disk_mb = 20000
//! wall_s = 3600
//! ```
//!
//! The output on disk is estimated per file, rows x columns x [`BYTES_PER_VALUE`]:
//! `timeseries-<controller>.csv` of a run (one row per sample, `2 + n_d + 4 n_y + 2 n_u`
//! columns with `uf_active`, a structure's other floors and reference outputs and a component plant's `f_m`
//! and `u_da` (`n_y + n_u`); keyed as the samples
//! above), a sweep's `sweep.csv` (one row per sample and controller, `4 + params + 5 n_y +
//! 13` columns, counted twice: the partial folder's rows and the final file; keyed
//! `sweep.samples`) and a fixed [`OTHER_FILES_BYTES`] for the figures, `summary.csv` and the
//! report. It is refused beyond [`Limits::disk_mb`] (default [`DEFAULT_DISK_MB`]) and beyond
//! the free space of the output's file system ([`Estimate::check_disk`]).
//!
//! The wall time is the work at [`FLOP_PER_S`], a rate measured on the whole paper run;
//! the CLI prints it for a command predicted to take more than a minute
//! ([`Estimate::wall_note`]) and refuses it beyond [`Limits::wall_s`] (no limit by default).
//!
//! The estimate is an upper-bound model of what the current code holds at once (a `run`
//! keeps every controller's bounded trace until all runs finished), within a factor of
//! about 2 of the measured peak.

use serde::{Deserialize, Serialize};

use super::Scenario;
use super::checks::plant_excitations;
use super::components::NumericalConfig;
use super::sweep::SweepConfig;
use crate::config::human::rounded as num;
use crate::config::{ConfigError, positive};
use crate::controller::WorkDims;
use crate::design::DesignMethod;
use crate::model::PlantKind;

/// `[limits]`: the largest memory and work a command may be estimated to need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Largest estimated memory (MB = 1e6 bytes).
    pub memory_mb: f64,
    /// Largest estimated work (floating-point operations).
    pub work: f64,
    /// Rows a run keeps in memory per controller for its figures (every sample of a shorter
    /// run; a longer one keeps four rows per bucket of samples, [`crate::sim::Trace`]).
    /// The time series on disk and the metrics always have every sample.
    pub trace_rows: usize,
    /// Largest estimated output on disk (MB = 1e6 bytes); the free space of the output's
    /// file system bounds it further. Serialized only when not the default (a sweep's hash
    /// does not change with the key's existence).
    #[serde(skip_serializing_if = "is_default_disk")]
    pub disk_mb: f64,
    /// Longest estimated wall time (s) of a command ([`FLOP_PER_S`]); no limit when unset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_s: Option<f64>,
}

fn is_default_disk(mb: &f64) -> bool {
    *mb == DEFAULT_DISK_MB
}

/// Default of [`Limits::memory_mb`].
pub const DEFAULT_MEMORY_MB: f64 = 8192.0;
/// Default of [`Limits::work`] (flop).
pub const DEFAULT_WORK: f64 = 1e14;
/// Default of [`Limits::trace_rows`]: 262 s at 1 kHz at the full rate, about 32 MB per
/// controller of the QM rig.
pub const DEFAULT_TRACE_ROWS: usize = 1 << 18;
/// Smallest [`Limits::trace_rows`] (two buckets of four rows).
pub const MIN_TRACE_ROWS: usize = 8;
/// Default of [`Limits::disk_mb`]: 2 GB, which a laptop survives (the paper run writes
/// 4 x 6 MB of time series and 21 MB of figures).
pub const DEFAULT_DISK_MB: f64 = 2000.0;
/// Bytes a value takes in a CSV file, separator included: the shortest round-trip form
/// (ryu) of an `f64` is at most 24 characters (`-1.2345678901234567e-100`); the paper's
/// time series average 20.
pub const BYTES_PER_VALUE: f64 = 24.0;
/// The files of a command besides the time series and `sweep.csv`: the figures (PNG and
/// SVG; the paper run's 34 files are 21 MB), `summary.csv`, the report and the scenario.
pub const OTHER_FILES_BYTES: f64 = 50e6;
/// The rate (flop/s) the wall time is estimated at, measured on the paper run: `cargo run
/// --release -- run configs/paper.toml` (1.12e9 flop by this estimate, plots included)
/// took 1.4-1.9 s wall on the two shared cores (load average 4.6), and the same run at
/// `--set signal.duration=200 --set signal.ramp_time=200 --no-plots` (1.12e10 flop) 16.0 s:
/// 7.0e8 flop/s.
pub const FLOP_PER_S: f64 = 7e8;
/// Estimated wall time (s) beyond which the CLI says how long a command will take.
pub const WALL_NOTE_S: f64 = 60.0;

impl Default for Limits {
    fn default() -> Self {
        Self {
            memory_mb: DEFAULT_MEMORY_MB,
            work: DEFAULT_WORK,
            trace_rows: DEFAULT_TRACE_ROWS,
            disk_mb: DEFAULT_DISK_MB,
            wall_s: None,
        }
    }
}

impl Limits {
    /// True for the defaults (then left out of the serialized scenario, so that the hash of
    /// a sweep's scenario does not change with the section's existence).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Every limit finite and > 0, and at least [`MIN_TRACE_ROWS`] trace rows.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("memory_mb", self.memory_mb)?;
        positive("work", self.work)?;
        positive("disk_mb", self.disk_mb)?;
        if let Some(w) = self.wall_s {
            positive("wall_s", w)?;
        }
        if self.trace_rows < MIN_TRACE_ROWS {
            return Err(ConfigError::new(
                "trace_rows",
                format!("must be at least {MIN_TRACE_ROWS}, got {}", self.trace_rows),
            ));
        }
        Ok(())
    }
}

/// One part of an estimate, tied to the key that sets its size.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    /// The dotted key path (`truth.substeps`).
    pub key: String,
    /// What is counted, with the numbers (`4 runs x 20001 samples x 8 RK4 substeps`).
    pub what: String,
    /// Memory (bytes).
    pub bytes: f64,
    /// Work (flop).
    pub flop: f64,
}

/// One output file of an estimate, tied to the key that sets its size.
#[derive(Debug, Clone, PartialEq)]
pub struct FileItem {
    /// The key that sets the rows (`sample_time`, `sweep.samples`).
    pub key: String,
    /// What is counted (`timeseries-lqr.csv: 20001 rows x 15 columns`).
    pub what: String,
    /// Size (bytes).
    pub bytes: f64,
}

/// The estimated resources of a command, item by item.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Estimate {
    /// The items.
    pub items: Vec<Item>,
    /// The output files (besides [`OTHER_FILES_BYTES`]).
    pub files: Vec<FileItem>,
    /// The key that sets the samples of a run and their count, when the estimate is one of
    /// a run of known length (the key named for too much work at an ordinary cost per
    /// sample).
    pub samples: Option<(String, f64)>,
}

/// Work per sample (flop, all controllers together) below which too much work of an
/// abnormally long run is blamed on the number of samples rather than on the largest
/// per-sample item: 20 times the paper's four controllers (about 5e4 flop per sample).
const ORDINARY_FLOP_PER_SAMPLE: f64 = 1e6;
/// Samples of a run beyond which, at an ordinary cost per sample, the sample count is named
/// for too much work: 100 times the paper's 20 001.
const ABNORMAL_SAMPLES: f64 = 2e6;

/// Memory of the process before any scenario-dependent allocation (binary, design).
const BASE_BYTES: f64 = 30e6;
/// Buffers of one streamed time series (the CSV chunk, the file buffer) and the running
/// metrics (the delay's correlation window).
const STREAM_BYTES: f64 = 200e3;

impl Estimate {
    fn push(&mut self, key: impl Into<String>, what: String, bytes: f64, flop: f64) {
        self.items.push(Item {
            key: key.into(),
            what,
            bytes,
            flop,
        });
    }

    /// Total memory (bytes).
    pub fn bytes(&self) -> f64 {
        BASE_BYTES + self.items.iter().map(|i| i.bytes).sum::<f64>()
    }

    /// Total work (flop).
    pub fn flop(&self) -> f64 {
        self.items.iter().map(|i| i.flop).sum()
    }

    /// Refuses an estimate beyond `limits`, naming the key of the largest item.
    ///
    /// # Errors
    /// A [`ConfigError`] on that key with the estimate, the item and the limit.
    pub fn check(&self, limits: &Limits) -> Result<(), ConfigError> {
        let bytes = self.bytes();
        // NaN (from an absurd size) counts as too much
        if bytes.is_nan() || bytes > limits.memory_mb * 1e6 {
            let worst = self.largest(|i| i.bytes);
            return Err(ConfigError::new(
                worst.map_or("limits.memory_mb", |w| w.key.as_str()),
                format!(
                    "estimated memory {} MB{} exceeds the limit of {} MB; lower it, or raise \
                     `limits.memory_mb` if this is meant",
                    num(bytes / 1e6),
                    worst.map_or(String::new(), |w| format!(" ({})", w.what)),
                    num(limits.memory_mb)
                ),
            ));
        }
        let flop = self.flop();
        if flop.is_nan() || flop > limits.work {
            let worst = self.largest(|i| i.flop);
            // an ordinary cost per sample: the number of samples is the mistake
            let key = self.work_key();
            return Err(ConfigError::new(
                key,
                format!(
                    "estimated work {} flop{} exceeds the limit of {} flop (about {} on 2 cores); \
                     lower it, or raise `limits.work` if this is meant",
                    num(flop),
                    worst.map_or(String::new(), |w| format!(" ({})", w.what)),
                    num(limits.work),
                    duration_text(flop / FLOP_PER_S)
                ),
            ));
        }
        self.check_disk(limits, None)?;
        if let Some(wall) = limits.wall_s
            && (self.wall_s().is_nan() || self.wall_s() > wall)
        {
            return Err(ConfigError::new(
                self.work_key(),
                format!(
                    "estimated wall time {} ({} flop at {} flop/s) exceeds the limit of {} s; \
                     lower it, or raise `limits.wall_s` if this is meant",
                    duration_text(self.wall_s()),
                    num(flop),
                    num(FLOP_PER_S),
                    num(wall)
                ),
            ));
        }
        Ok(())
    }

    /// The key blamed for too much work: the sample count of an abnormally long run at an
    /// ordinary cost per sample, else the largest item's.
    fn work_key(&self) -> &str {
        let flop = self.flop();
        let worst = self.largest(|i| i.flop);
        match &self.samples {
            Some((key, n)) if *n > ABNORMAL_SAMPLES && flop / n < ORDINARY_FLOP_PER_SAMPLE => {
                key.as_str()
            }
            _ => worst.map_or("limits.work", |w| w.key.as_str()),
        }
    }

    /// Total output on disk (bytes), [`OTHER_FILES_BYTES`] included.
    pub fn disk_bytes(&self) -> f64 {
        OTHER_FILES_BYTES + self.files.iter().map(|f| f.bytes).sum::<f64>()
    }

    /// Estimated wall time (s) at [`FLOP_PER_S`].
    pub fn wall_s(&self) -> f64 {
        self.flop() / FLOP_PER_S
    }

    /// The line the CLI prints for a command predicted to take more than [`WALL_NOTE_S`]
    /// (`None` for a shorter one).
    pub fn wall_note(&self) -> Option<String> {
        let wall = self.wall_s();
        (wall > WALL_NOTE_S).then(|| {
            format!(
                "estimated wall time about {} ({} flop at {} flop/s; `{}` sets most of it)",
                duration_text(wall),
                num(self.flop()),
                num(FLOP_PER_S),
                self.work_key()
            )
        })
    }

    /// Refuses an output beyond [`Limits::disk_mb`] or beyond `free` (the bytes available
    /// on the output's file system, and the folder named), naming the key of the largest
    /// file.
    ///
    /// # Errors
    /// A [`ConfigError`] on that key with the estimate, the file and the limit.
    pub fn check_disk(
        &self,
        limits: &Limits,
        free: Option<(f64, &std::path::Path)>,
    ) -> Result<(), ConfigError> {
        let bytes = self.disk_bytes();
        let limit = limits.disk_mb * 1e6;
        let worst = self
            .files
            .iter()
            .filter(|f| f.bytes > 0.0)
            .max_by(|a, b| a.bytes.total_cmp(&b.bytes));
        let key = worst.map_or("limits.disk_mb", |w| w.key.as_str());
        let what = worst.map_or(String::new(), |w| format!(" ({})", w.what));
        if bytes.is_nan() || bytes > limit {
            return Err(ConfigError::new(
                key,
                format!(
                    "estimated output {} MB{what} exceeds the limit of {} MB; lower it, or \
                     raise `limits.disk_mb` if this is meant",
                    num(bytes / 1e6),
                    num(limits.disk_mb)
                ),
            ));
        }
        if let Some((free, dir)) = free
            && bytes > free
        {
            return Err(ConfigError::new(
                key,
                format!(
                    "estimated output {} MB{what} exceeds the {} MB free on the file system \
                     of {} (`limits.disk_mb` = {} MB); lower it, or free space",
                    num(bytes / 1e6),
                    num(free / 1e6),
                    dir.display(),
                    num(limits.disk_mb)
                ),
            ));
        }
        Ok(())
    }

    fn largest(&self, by: impl Fn(&Item) -> f64) -> Option<&Item> {
        self.items
            .iter()
            .filter(|i| by(i) > 0.0)
            .max_by(|a, b| by(a).total_cmp(&by(b)))
    }
}

fn duration_text(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else if s < 3.0 * 86400.0 {
        format!("{:.0} h", s / 3600.0)
    } else {
        format!("{:.2e} days", s / 86400.0)
    }
}

/// Channel and state counts of a scenario, as `f64` (sizes are multiplied in `f64`, so an
/// absurd value cannot overflow).
struct Dims {
    nd: f64,
    ny: f64,
    nu: f64,
    /// States of the augmented system (36) (and of the controller (39)).
    n_aug: f64,
    /// States of the closed loop (12).
    n_cl: f64,
    /// Time-series columns besides `t, d, z1, z2, y, u, uf, ise`: a structure's other floors,
    /// (at most) its reference structure's outputs, and a component plant's `f_m` and `u_da`.
    extra: f64,
}

fn dims(sc: &Scenario) -> Dims {
    let nd = plant_excitations(sc) as f64;
    let mut extra = 0.0;
    let (ny, nu, n_plant) = match (sc.plant, &sc.tf, &sc.components) {
        (PlantKind::Components, _, Some(c)) => {
            // the numerical substructure's states and 5 servo-hydraulic states per interface
            let (states, n_if) = match &c.numerical {
                NumericalConfig::Structure(s) => {
                    let (n, n_if) = (s.n_dofs() as f64, s.interface_dofs.len() as f64);
                    extra = (n - n_if).max(0.0) + n;
                    (2.0 * n, n_if)
                }
                NumericalConfig::StateSpace(s) => (
                    s.a.len() as f64,
                    s.b.first()
                        .map_or(0, |r| r.len().saturating_sub(s.n_excitations))
                        as f64,
                ),
            };
            // the fed-back interface force `f_m` and the D/A command `u_da` of every channel
            extra += 2.0 * n_if;
            (n_if, n_if, states + 5.0 * n_if)
        }
        (PlantKind::Tf, Some(tf), _) => {
            let order = |m: &Vec<Vec<super::TfEntry>>| -> f64 {
                m.iter()
                    .flatten()
                    .map(|e| e.den.len().saturating_sub(1) as f64)
                    .sum()
            };
            let ny = tf.g1.len() as f64;
            let nu = tf.g0.first().map_or(0, Vec::len) as f64;
            (ny, nu, order(&tf.g0) + order(&tf.g1) + order(&tf.g2))
        }
        _ => (2.0, 2.0, 16.0),
    };
    let delay = match sc.design.method {
        DesignMethod::Discrete => sc.design.delay_samples as f64 * nu,
        DesignMethod::Continuous => 0.0,
    };
    let n_aug = n_plant + delay;
    Dims {
        nd,
        ny,
        nu,
        n_aug,
        n_cl: 2.0 * n_aug,
        extra,
    }
}

/// Samples of one run, `round(duration / sample_time) + 1`.
fn samples(duration: f64, ts: f64) -> f64 {
    (duration / ts).round() + 1.0
}

/// The key blamed for the sample count of a test of `duration` s: the one further from the
/// paper's value (1 ms, 20 s); `signal.path` for a duration that a file (a road, a
/// ground-motion record) sets.
fn sample_key(sc: &Scenario, duration: f64, duration_is_a_key: bool) -> &'static str {
    let finer = 1e-3 / sc.sample_time;
    let longer = duration / 20.0;
    match (longer > finer, duration_is_a_key) {
        (true, true) => "signal.duration",
        (true, false) => "signal.path",
        (false, _) => "sample_time",
    }
}

/// The estimate of running every controller of `sc` once, in parallel, for a test of
/// `duration` s (`None`: the duration is not known yet, e.g. a road CSV that sets it; the
/// items that scale with it are left out); `keep` says whether the traces of all runs are
/// held at once (`dss-nn run`) or one trace per worker (a sweep sample).
fn run_estimate(sc: &Scenario, duration: Option<f64>, keep: bool) -> Estimate {
    let d = dims(sc);
    let mut e = Estimate::default();
    let runs = sc.controllers.len() as f64;
    let n = duration.map_or(0.0, |t| samples(t, sc.sample_time));
    let duration_key = sc.signal.duration().is_some();
    if let Some(t) = duration {
        // a trace row: t, d, z1, z2, y, u, uf and the running ISE; at most trace_rows rows
        // (the time series streams to disk, the metrics are running sums)
        let per_row = 8.0 * (1.0 + d.nd + 4.0 * d.ny + 2.0 * d.nu);
        let rows = n.min(sc.limits.trace_rows as f64);
        let held = if keep { runs } else { 1.0 };
        let step = 2.0 * d.n_aug * (d.n_aug + d.nd + d.ny) + 2.0 * d.nu * d.n_aug + 200.0;
        // the key of the bytes: the sample count below the bound, the bound above it
        let samples_key = sample_key(sc, t, duration_key);
        e.samples = Some((samples_key.to_string(), n));
        let key = if n > sc.limits.trace_rows as f64 {
            "limits.trace_rows"
        } else {
            samples_key
        };
        e.push(
            key,
            format!(
                "{} runs x {} samples ({} s / {} s), {} trace rows x {} bytes",
                num(held),
                num(n),
                num(t),
                num(sc.sample_time),
                num(rows),
                num(per_row)
            ),
            held * (rows * per_row + STREAM_BYTES),
            runs * n * step,
        );
        if keep {
            // `run` streams one time series per controller: a header and a row per sample
            // t, d, z1, z2, y, u, u_f, the guard's uf_active, the running ISE, the extras
            let columns = 2.0 + d.nd + 4.0 * d.ny + 2.0 * d.nu + d.extra;
            for c in &sc.controllers {
                e.files.push(FileItem {
                    key: samples_key.to_string(),
                    what: format!(
                        "timeseries-{}.csv: {} rows x {} columns x {} bytes",
                        c.id(),
                        num(n + 1.0),
                        num(columns),
                        num(BYTES_PER_VALUE)
                    ),
                    bytes: (n + 1.0) * columns * BYTES_PER_VALUE,
                });
            }
        }
    }
    // the truth model's own items (truth/)
    for (key, what, bytes, flop) in sc.truth.spec().work(runs, n, d.nu) {
        e.push(key, what, bytes, flop);
    }
    if let Some((key, what, bytes, flop)) = sc.signal.spec().work(n, runs, d.nd) {
        e.push(key, what, bytes, flop);
    }
    // each kind's own memory and work (controller/kinds/)
    let kd = WorkDims {
        nd: d.nd,
        ny: d.ny,
        nu: d.nu,
        n_aug: d.n_aug,
        n_cl: d.n_cl,
    };
    for &c in &sc.controllers {
        for item in c.spec().work(&sc.nn, &kd, n) {
            e.push(item.key, item.what, item.bytes, item.flop);
        }
    }
    // the design: fixed (and negligible) for the QM rig, unless a discrete design's delay
    // or a transfer-function plant sets its size
    let design_key = match (sc.plant, sc.design.method) {
        (PlantKind::Tf, _) => Some("tf"),
        (PlantKind::Components, _) => Some("components.numerical"),
        (PlantKind::Qm, DesignMethod::Discrete) if sc.design.delay_samples > 0 => {
            Some("design.delay_samples")
        }
        _ => None,
    };
    if let Some(key) = design_key {
        let n2 = d.n_cl;
        e.push(
            key,
            format!("design: closed loop (12) of {} states", num(n2)),
            320.0 * n2 * n2,
            200.0 * n2.powi(3),
        );
    }
    e
}

/// The estimate of `dss-nn run` (and `design`) of `sc`: every controller in parallel, all
/// traces held until the files are written; `duration` as for the signal (`None` when a
/// road CSV sets it and the file has not been read).
pub fn estimate_run(sc: &Scenario, duration: Option<f64>) -> Estimate {
    run_estimate(sc, duration, true)
}

/// The estimate of a sweep of `cfg` over `sc` on `threads` worker threads: `threads`
/// samples at a time, each running the controllers one after the other; the runs' work
/// and 200 bytes per `sweep.csv` row.
pub fn estimate_sweep(sc: &Scenario, cfg: &SweepConfig, threads: usize) -> Estimate {
    estimate_sweep_of(sc, cfg, threads, sc.signal.duration())
}

/// As [`estimate_sweep`] for samples of `duration` s (`None`: not known yet).
fn estimate_sweep_of(
    sc: &Scenario,
    cfg: &SweepConfig,
    threads: usize,
    duration: Option<f64>,
) -> Estimate {
    let one = run_estimate(sc, duration, false);
    let s = cfg.samples as f64;
    let par = (threads.max(1) as f64).min(s);
    let rows = s * sc.controllers.len() as f64;
    let mut e = Estimate::default();
    e.push(
        "sweep.samples",
        format!(
            "{} samples x {} controllers, {} at a time",
            num(s),
            sc.controllers.len(),
            num(par)
        ),
        par * one.bytes() + 200.0 * rows,
        s * one.flop(),
    );
    // sweep.csv: sample, controller, the parameters, status, the metrics (5 per output, 4
    // scalars, at most 9 criteria), detail; the partial folder holds the same rows
    let columns = 4.0 + cfg.params.len() as f64 + 5.0 * dims(sc).ny + 13.0;
    e.files.push(FileItem {
        key: "sweep.samples".into(),
        what: format!(
            "sweep.csv and its partial rows: 2 x {} rows x {} columns x {} bytes",
            num(rows + 1.0),
            num(columns),
            num(BYTES_PER_VALUE)
        ),
        bytes: 2.0 * (rows + 1.0) * columns * BYTES_PER_VALUE,
    });
    e
}

/// Refuses a run of `sc` beyond its limits (the duration from the signal section; see
/// [`check_run_duration`] once a road file has set it).
///
/// # Errors
/// A [`ConfigError`] naming the key that drives the estimate.
pub fn check_run(sc: &Scenario) -> Result<(), ConfigError> {
    estimate_run(sc, sc.signal.duration()).check(&sc.limits)
}

/// As [`check_run`] for a test of `duration` s (the built signal's).
///
/// # Errors
/// As [`check_run`].
pub fn check_run_duration(sc: &Scenario, duration: f64) -> Result<Estimate, ConfigError> {
    let e = estimate_run(sc, Some(duration));
    e.check(&sc.limits)?;
    Ok(e)
}

/// Refuses a sweep beyond the limits: first one sample's runs (naming their key), then the
/// whole sweep (naming `sweep.samples`).
///
/// # Errors
/// A [`ConfigError`] naming the key that drives the estimate.
pub fn check_sweep(sc: &Scenario, cfg: &SweepConfig, threads: usize) -> Result<(), ConfigError> {
    check_sweep_duration(sc, cfg, threads, sc.signal.duration()).map(|_| ())
}

/// As [`check_sweep`] for samples of `duration` s (the built signal's: a record sets it),
/// returning the whole sweep's estimate (for [`Estimate::check_disk`] against the free
/// space and [`Estimate::wall_note`]).
///
/// # Errors
/// As [`check_sweep`].
pub fn check_sweep_duration(
    sc: &Scenario,
    cfg: &SweepConfig,
    threads: usize,
    duration: Option<f64>,
) -> Result<Estimate, ConfigError> {
    run_estimate(sc, duration, false).check(&sc.limits)?;
    let e = estimate_sweep_of(sc, cfg, threads, duration);
    e.check(&sc.limits)?;
    Ok(e)
}

/// Worker threads a sweep uses by default: one per core.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
