//! The rows of a sweep, its files, its summary statistics, shard manifests and their merge.
//!
//! # Files of a sweep directory
//! - `sweep.csv`: one row per sample and controller, sorted by sample index, then by the
//!   scenario's controller order:
//!   `sample,controller,<param columns>,status,ise_y1..,ise_total,rms_y..,nrms_percent_y..,
//!   peak_percent_y..,delay_s_y..,max_abs_uf,weight_norm,min_eig_l,detail` (the metric columns and units
//!   of `summary.csv`, see [`crate::sim::files`]). A parameter column is named by its path,
//!   with `/nominal` appended when it is relative (it then holds the factor). `status` is `ok`,
//!   `diverged` (the run stopped early) or `failed` (the sample could not be run, e.g. its
//!   scenario is invalid); the metrics of a row that is not `ok` are empty fields (a partial
//!   run's ISE would flatter it) and `detail` says what happened.
//! - `sweep-summary.csv`: one row per controller over the samples of the file:
//!   `controller,samples,ok,diverged,failed,median_ise_total,p90_ise_total,worst_ise_total,
//!   wins_vs_lqr,win_rate_vs_lqr,median_ise_ratio_vs_lqr`. The quantiles are over the `ok`
//!   samples, linearly interpolated between order statistics (numpy's default:
//!   `q(p) = x_(h) + (h - floor h)(x_(h+1) - x_(h))`, `h = (n - 1) p`, 0-based); `worst` is the
//!   largest `ok` ISE. A controller *wins* sample `k` when it is `ok` there and its ISE total
//!   is below `lqr`'s, or `lqr` is not `ok` there; the win rate is wins / samples (a diverged
//!   or failed sample of the controller is a loss). The ratio is the median over samples
//!   where both are `ok` of `ISE_c / ISE_lqr`. The `lqr` row and scenarios without `lqr`
//!   leave the comparison fields empty.
//! - `sweep-ise-cdf.png` / `.svg`: empirical CDF of the ISE totals per controller
//!   ([`super::plot`]).
//! - `sweep-manifest.json`: scenario name and hash, sample count, seed, shard `i/n`,
//!   controllers, parameter columns and row count. It is written last: a directory with a
//!   manifest holds a finished run.
//!
//! Numbers use [`format_f64`] (shortest round trip), so reading `sweep.csv` back gives the
//! identical `f64` values, and a merge of shards rewrites exactly the bytes an unsharded run
//! writes.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::run::SweepError;
use super::{Shard, SweepConfig};
use crate::scenario::Scenario;
use crate::sim::files::SummaryRow;
use crate::sim::output::{format_f64, write_atomic};

/// File names of a sweep directory.
pub const SWEEP_CSV: &str = "sweep.csv";
/// Per-controller statistics.
pub const SUMMARY_CSV: &str = "sweep-summary.csv";
/// The shard manifest.
pub const MANIFEST_JSON: &str = "sweep-manifest.json";
/// The ISE distribution plot (PNG).
pub const CDF_PNG: &str = "sweep-ise-cdf.png";
/// The ISE distribution plot (SVG).
pub const CDF_SVG: &str = "sweep-ise-cdf.svg";

/// Version of the manifest layout.
pub const MANIFEST_FORMAT: u32 = 1;

/// How one controller run of a sample ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleStatus {
    /// All samples ran.
    Ok,
    /// The run stopped early (diverging weights, non-finite values, truth blow-up).
    Diverged,
    /// The sample could not be run (invalid sampled scenario, truth or signal not built).
    Failed,
}

impl SampleStatus {
    /// The `status` field.
    pub fn as_str(&self) -> &'static str {
        match self {
            SampleStatus::Ok => "ok",
            SampleStatus::Diverged => "diverged",
            SampleStatus::Failed => "failed",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        match s {
            "ok" => Some(Self::Ok),
            "diverged" => Some(Self::Diverged),
            "failed" => Some(Self::Failed),
            _ => None,
        }
    }
}

/// One `sweep.csv` row: one controller on one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// Sample index `k` (0-based).
    pub sample: usize,
    /// Controller id.
    pub controller: String,
    /// The draws, one per parameter column.
    pub values: Vec<f64>,
    /// How the run ended.
    pub status: SampleStatus,
    /// The metrics in column order ([`metric_columns`]); all `None` unless `ok`, and `None`
    /// where `summary.csv` has an empty field.
    pub metrics: Vec<Option<f64>>,
    /// Free text: why a run diverged or failed (empty when `ok`).
    pub detail: String,
}

impl SweepRow {
    /// The ISE total (m^2 s) of an `ok` row.
    pub fn ise_total(&self, n_outputs: usize) -> Option<f64> {
        if self.status == SampleStatus::Ok {
            self.metrics.get(n_outputs).copied().flatten()
        } else {
            None
        }
    }
}

/// The metric column names for `n_outputs` DSS outputs, in the order of `summary.csv`.
pub fn metric_columns(n_outputs: usize) -> Vec<String> {
    let mut v: Vec<String> = (1..=n_outputs).map(|i| format!("ise_y{i}")).collect();
    v.push("ise_total".into());
    for name in ["rms_y", "nrms_percent_y", "peak_percent_y", "delay_s_y"] {
        v.extend((1..=n_outputs).map(|i| format!("{name}{i}")));
    }
    v.push("max_abs_uf".into());
    v.push("weight_norm".into());
    v.push("min_eig_l".into());
    v
}

/// The metrics of a summary row in [`metric_columns`] order.
pub fn metrics_of(r: &SummaryRow) -> Vec<Option<f64>> {
    let mut v: Vec<Option<f64>> = r.ise.iter().map(|x| Some(*x)).collect();
    v.push(Some(r.ise_total));
    v.extend(r.rms.iter().map(|x| Some(*x)));
    v.extend(r.nrms_percent.iter().copied());
    v.extend(r.peak_percent.iter().copied());
    v.extend(r.delay_s.iter().copied());
    v.push(Some(r.max_abs_uf));
    v.push(Some(r.weight_norm));
    v.push(r.min_eig_l);
    v
}

/// All rows of a sweep (or of one shard) with their layout.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// Parameter column names.
    pub columns: Vec<String>,
    /// Number of DSS outputs `y` (channels of the metrics).
    pub n_outputs: usize,
    /// Controller ids in the scenario's order (the row order within a sample).
    pub controllers: Vec<String>,
    /// The rows, sorted by sample, then controller order.
    pub rows: Vec<SweepRow>,
}

fn clean_detail(s: &str) -> String {
    s.replace(['\n', '\r'], " ").replace('"', "'")
}

impl SweepTable {
    /// Sorts the rows by sample index, then by controller order.
    pub fn sort(&mut self) {
        let pos = |c: &str| {
            self.controllers
                .iter()
                .position(|x| x == c)
                .unwrap_or(usize::MAX)
        };
        let mut keyed: Vec<(usize, usize, SweepRow)> = std::mem::take(&mut self.rows)
            .into_iter()
            .map(|r| (r.sample, pos(&r.controller), r))
            .collect();
        keyed.sort_by_key(|(s, c, _)| (*s, *c));
        self.rows = keyed.into_iter().map(|(_, _, r)| r).collect();
    }

    /// The distinct sample indices, ascending.
    pub fn sample_indices(&self) -> Vec<usize> {
        self.rows
            .iter()
            .map(|r| r.sample)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect()
    }

    /// The text of `sweep.csv`.
    ///
    /// # Errors
    /// A non-finite draw or metric (never written as `NaN`).
    pub fn to_csv(&self) -> Result<String, SweepError> {
        let metrics = metric_columns(self.n_outputs);
        let mut out = String::from("sample,controller");
        for c in self
            .columns
            .iter()
            .chain(std::iter::once(&"status".to_string()))
        {
            out.push(',');
            out.push_str(c);
        }
        for c in &metrics {
            out.push(',');
            out.push_str(c);
        }
        out.push_str(",detail\n");
        for (n, r) in self.rows.iter().enumerate() {
            let _ = write!(out, "{},{}", r.sample, r.controller);
            for (v, name) in r.values.iter().zip(&self.columns) {
                out.push(',');
                put_num(&mut out, *v, name, n + 1)?;
            }
            out.push(',');
            out.push_str(r.status.as_str());
            for (v, name) in r.metrics.iter().zip(&metrics) {
                out.push(',');
                if let Some(v) = v {
                    put_num(&mut out, *v, name, n + 1)?;
                }
            }
            let _ = writeln!(out, ",\"{}\"", clean_detail(&r.detail));
        }
        Ok(out)
    }

    /// Parses `sweep.csv` text written by [`SweepTable::to_csv`]; `controllers` gives the
    /// row order (from the manifest); `origin` names the file in messages.
    ///
    /// # Errors
    /// [`SweepError::Csv`] naming the line and problem.
    pub fn from_csv(text: &str, controllers: &[String], origin: &Path) -> Result<Self, SweepError> {
        let err = |line: u64, problem: String| SweepError::Csv {
            path: origin.to_path_buf(),
            line,
            problem,
        };
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(text.as_bytes());
        let mut records = rd.records();
        let header = records
            .next()
            .ok_or_else(|| err(1, "empty file".into()))?
            .map_err(|e| err(1, e.to_string()))?;
        let h: Vec<&str> = header.iter().collect();
        let status_at = h.iter().position(|c| *c == "status");
        let (Some(status_at), true) = (
            status_at,
            h.len() >= 4 && h[0] == "sample" && h[1] == "controller" && h.last() == Some(&"detail"),
        ) else {
            return Err(err(
                1,
                "not a sweep.csv header (sample,controller,...,status,...,detail)".into(),
            ));
        };
        let columns: Vec<String> = h[2..status_at].iter().map(|s| s.to_string()).collect();
        let n_metrics = h.len() - status_at - 2;
        // Per output: ise, rms, nrms, peak, delay; plus ise_total, max_abs_uf, weight_norm,
        // min_eig_l.
        if n_metrics < 4 || !(n_metrics - 4).is_multiple_of(5) {
            return Err(err(
                1,
                format!("{n_metrics} metric columns do not fit 5 n + 4"),
            ));
        }
        let n_outputs = (n_metrics - 4) / 5;
        let metrics = metric_columns(n_outputs);
        if h[status_at + 1..h.len() - 1]
            != metrics.iter().map(String::as_str).collect::<Vec<_>>()[..]
        {
            return Err(err(
                1,
                format!("metric columns differ from {}", metrics.join(",")),
            ));
        }
        let mut rows = Vec::new();
        for (n, rec) in records.enumerate() {
            let line = n as u64 + 2;
            let rec = rec.map_err(|e| err(line, e.to_string()))?;
            if rec.len() != h.len() {
                return Err(err(
                    line,
                    format!("{} fields, header has {}", rec.len(), h.len()),
                ));
            }
            let num = |i: usize| -> Result<f64, SweepError> {
                rec[i]
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        err(
                            line,
                            format!("column `{}`: not a finite number: {:?}", h[i], &rec[i]),
                        )
                    })
            };
            let sample = rec[0].parse::<usize>().map_err(|_| {
                err(
                    line,
                    format!("sample index {:?} is not an integer", &rec[0]),
                )
            })?;
            let controller = rec[1].to_string();
            if !controllers.contains(&controller) {
                return Err(err(
                    line,
                    format!(
                        "controller `{controller}` is not one of {}",
                        controllers.join(", ")
                    ),
                ));
            }
            let values = (2..status_at).map(num).collect::<Result<Vec<_>, _>>()?;
            let status = SampleStatus::parse(&rec[status_at]).ok_or_else(|| {
                err(
                    line,
                    format!("status {:?} is not ok, diverged or failed", &rec[status_at]),
                )
            })?;
            let mut m = Vec::with_capacity(n_metrics);
            for i in status_at + 1..h.len() - 1 {
                m.push(if rec[i].is_empty() {
                    None
                } else {
                    Some(num(i)?)
                });
            }
            rows.push(SweepRow {
                sample,
                controller,
                values,
                status,
                metrics: m,
                detail: rec[h.len() - 1].to_string(),
            });
        }
        Ok(Self {
            columns,
            n_outputs,
            controllers: controllers.to_vec(),
            rows,
        })
    }

    /// The per-controller statistics (see the module documentation).
    pub fn summary(&self) -> Vec<ControllerSummary> {
        let samples = self.sample_indices();
        let ny = self.n_outputs;
        let ise_of = |c: &str, k: usize| -> Option<f64> {
            self.rows
                .iter()
                .find(|r| r.sample == k && r.controller == c)
                .and_then(|r| r.ise_total(ny))
        };
        let has_lqr = self.controllers.iter().any(|c| c == "lqr");
        self.controllers
            .iter()
            .map(|c| {
                let rows: Vec<&SweepRow> =
                    self.rows.iter().filter(|r| &r.controller == c).collect();
                let count = |s: SampleStatus| rows.iter().filter(|r| r.status == s).count();
                let mut ok: Vec<f64> = rows.iter().filter_map(|r| r.ise_total(ny)).collect();
                ok.sort_by(f64::total_cmp);
                let compare = has_lqr && c != "lqr";
                let (wins, ratios) = if compare {
                    let mut wins = 0;
                    let mut ratios = Vec::new();
                    for &k in &samples {
                        let (mine, lqr) = (ise_of(c, k), ise_of("lqr", k));
                        match (mine, lqr) {
                            (Some(a), Some(b)) => {
                                if a < b {
                                    wins += 1;
                                }
                                if b > 0.0 {
                                    ratios.push(a / b);
                                }
                            }
                            (Some(_), None) => wins += 1,
                            _ => {}
                        }
                    }
                    ratios.sort_by(f64::total_cmp);
                    (Some(wins), ratios)
                } else {
                    (None, Vec::new())
                };
                ControllerSummary {
                    controller: c.clone(),
                    samples: rows.len(),
                    ok: count(SampleStatus::Ok),
                    diverged: count(SampleStatus::Diverged),
                    failed: count(SampleStatus::Failed),
                    median_ise_total: quantile(&ok, 0.5),
                    p90_ise_total: quantile(&ok, 0.9),
                    worst_ise_total: ok.last().copied(),
                    wins_vs_lqr: wins,
                    win_rate_vs_lqr: wins
                        .filter(|_| !samples.is_empty())
                        .map(|w| w as f64 / samples.len() as f64),
                    median_ise_ratio_vs_lqr: if compare {
                        quantile(&ratios, 0.5)
                    } else {
                        None
                    },
                }
            })
            .collect()
    }
}

fn put_num(out: &mut String, v: f64, column: &str, row: usize) -> Result<(), SweepError> {
    if !v.is_finite() {
        return Err(SweepError::NonFinite {
            column: column.to_string(),
            row,
        });
    }
    format_f64(v, out);
    Ok(())
}

/// Quantile `p` of ascending `x` by linear interpolation between order statistics
/// (numpy's default); `None` for an empty slice.
pub fn quantile(x: &[f64], p: f64) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    let h = (x.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(x.len() - 1);
    Some(x[lo] + (h - lo as f64) * (x[hi] - x[lo]))
}

/// One `sweep-summary.csv` row.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSummary {
    /// Controller id.
    pub controller: String,
    /// Samples run.
    pub samples: usize,
    /// Samples that completed.
    pub ok: usize,
    /// Samples that diverged.
    pub diverged: usize,
    /// Samples that could not be run.
    pub failed: usize,
    /// Median ISE total over the `ok` samples (m^2 s).
    pub median_ise_total: Option<f64>,
    /// 90th percentile.
    pub p90_ise_total: Option<f64>,
    /// Largest.
    pub worst_ise_total: Option<f64>,
    /// Samples won against `lqr`.
    pub wins_vs_lqr: Option<usize>,
    /// Wins / samples.
    pub win_rate_vs_lqr: Option<f64>,
    /// Median of `ISE_c / ISE_lqr` over samples where both are `ok`.
    pub median_ise_ratio_vs_lqr: Option<f64>,
}

/// The text of `sweep-summary.csv`.
///
/// # Errors
/// A non-finite statistic.
pub fn summary_csv(rows: &[ControllerSummary]) -> Result<String, SweepError> {
    let mut out = String::from(
        "controller,samples,ok,diverged,failed,median_ise_total,p90_ise_total,worst_ise_total,\
         wins_vs_lqr,win_rate_vs_lqr,median_ise_ratio_vs_lqr\n",
    );
    for (n, r) in rows.iter().enumerate() {
        let _ = write!(
            out,
            "{},{},{},{},{}",
            r.controller, r.samples, r.ok, r.diverged, r.failed
        );
        for (name, v) in [
            ("median_ise_total", r.median_ise_total),
            ("p90_ise_total", r.p90_ise_total),
            ("worst_ise_total", r.worst_ise_total),
        ] {
            out.push(',');
            if let Some(v) = v {
                put_num(&mut out, v, name, n + 1)?;
            }
        }
        out.push(',');
        if let Some(w) = r.wins_vs_lqr {
            let _ = write!(out, "{w}");
        }
        for (name, v) in [
            ("win_rate_vs_lqr", r.win_rate_vs_lqr),
            ("median_ise_ratio_vs_lqr", r.median_ise_ratio_vs_lqr),
        ] {
            out.push(',');
            if let Some(v) = v {
                put_num(&mut out, v, name, n + 1)?;
            }
        }
        out.push('\n');
    }
    Ok(out)
}

/// The manifest of a sweep directory (`sweep-manifest.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Layout version ([`MANIFEST_FORMAT`]).
    pub format: u32,
    /// Scenario name.
    pub scenario: String,
    /// FNV-1a 64 hash of the scenario (with the effective sample count) as JSON, `fnv1a64:<hex>`.
    pub scenario_hash: String,
    /// Samples of the whole sweep.
    pub samples: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// The shard, `i/n` (`1/1` for a whole sweep or a merge).
    pub shard: String,
    /// Controller ids in order.
    pub controllers: Vec<String>,
    /// Parameter columns.
    pub columns: Vec<String>,
    /// Rows in `sweep.csv`.
    pub rows: usize,
}

/// FNV-1a 64-bit hash.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The scenario hash of the manifest: FNV-1a 64 of the scenario's JSON with `[sweep]`
/// replaced by `cfg` (so a `--samples` override counts).
pub fn scenario_hash(sc: &Scenario, cfg: &SweepConfig) -> String {
    let mut s = sc.clone();
    s.sweep = Some(cfg.clone());
    // Serializing plain data to a string cannot fail.
    let json = serde_json::to_string(&s).unwrap_or_default();
    format!("fnv1a64:{:016x}", fnv1a64(json.as_bytes()))
}

impl Manifest {
    /// The manifest of `table`, the result of `shard` of the sweep `cfg` of `sc`.
    pub fn new(sc: &Scenario, cfg: &SweepConfig, shard: Shard, table: &SweepTable) -> Self {
        Self {
            format: MANIFEST_FORMAT,
            scenario: sc.name.clone(),
            scenario_hash: scenario_hash(sc, cfg),
            samples: cfg.samples,
            seed: cfg.seed,
            shard: shard.to_string(),
            controllers: table.controllers.clone(),
            columns: table.columns.clone(),
            rows: table.rows.len(),
        }
    }

    fn read(dir: &Path) -> Result<Self, SweepError> {
        let path = dir.join(MANIFEST_JSON);
        let text = std::fs::read_to_string(&path).map_err(|e| SweepError::Merge(format!(
            "{}: cannot read {MANIFEST_JSON} ({e}): not a sweep output directory, or its run did not finish",
            dir.display()
        )))?;
        serde_json::from_str(&text)
            .map_err(|e| SweepError::Merge(format!("{}: invalid manifest: {e}", path.display())))
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes the files of a sweep directory atomically, the manifest last (a stale manifest
/// is removed first, so an interrupted rewrite never looks finished).
///
/// # Errors
/// I/O failures with the path, non-finite values, plot failures.
pub fn write_dir(dir: &Path, table: &SweepTable, manifest: &Manifest) -> Result<(), SweepError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mpath = dir.join(MANIFEST_JSON);
    match std::fs::remove_file(&mpath) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_err(&mpath)(e)),
        _ => {}
    }
    let csv = table.to_csv()?;
    let summary = summary_csv(&table.summary())?;
    let svg = super::plot::cdf_svg(table)?;
    let put = |name: &str, bytes: &[u8]| -> Result<(), SweepError> {
        let p = dir.join(name);
        write_atomic(&p, bytes).map_err(io_err(&p))
    };
    put(SWEEP_CSV, csv.as_bytes())?;
    put(SUMMARY_CSV, summary.as_bytes())?;
    put(CDF_SVG, svg.as_bytes())?;
    super::plot::cdf_png(table, &dir.join(CDF_PNG))?;
    let mut json = serde_json::to_string_pretty(manifest)
        .map_err(|e| SweepError::Merge(format!("manifest: {e}")))?;
    json.push('\n');
    put(MANIFEST_JSON, json.as_bytes())
}

/// Reads shard directories and combines them into the table and manifest of the whole
/// sweep: exactly what one unsharded run produces.
///
/// # Errors
/// [`SweepError::Merge`] when a directory has no manifest, the shards come from different
/// scenarios, sample counts, seeds, controllers or parameters, a shard is given twice or
/// missing, or a `sweep.csv` does not hold the rows its manifest promises.
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<(SweepTable, Manifest), SweepError> {
    let Some(first_dir) = dirs.first() else {
        return Err(SweepError::Merge("no shard directories given".into()));
    };
    let first = Manifest::read(first_dir)?;
    let first_shard: Shard = first
        .shard
        .parse()
        .map_err(|e| SweepError::Merge(format!("{}: manifest: {e}", first_dir.display())))?;
    let n = first_shard.count;
    let mut by_index: Vec<Option<&PathBuf>> = vec![None; n];
    let mut tables = Vec::new();
    for dir in dirs {
        let m = Manifest::read(dir)?;
        let mismatch = |what: &str, a: &dyn std::fmt::Debug, b: &dyn std::fmt::Debug| {
            SweepError::Merge(format!(
                "{} and {} are not shards of the same sweep: {what} {a:?} vs {b:?}",
                first_dir.display(),
                dir.display()
            ))
        };
        if m.format != first.format {
            return Err(mismatch("manifest format", &first.format, &m.format));
        }
        if m.scenario_hash != first.scenario_hash {
            return Err(mismatch(
                "scenario hash (scenario files differ)",
                &first.scenario_hash,
                &m.scenario_hash,
            ));
        }
        if m.samples != first.samples {
            return Err(mismatch("sample count", &first.samples, &m.samples));
        }
        if m.seed != first.seed {
            return Err(mismatch("seed", &first.seed, &m.seed));
        }
        if m.controllers != first.controllers {
            return Err(mismatch("controllers", &first.controllers, &m.controllers));
        }
        if m.columns != first.columns {
            return Err(mismatch("parameters", &first.columns, &m.columns));
        }
        let shard: Shard = m
            .shard
            .parse()
            .map_err(|e| SweepError::Merge(format!("{}: manifest: {e}", dir.display())))?;
        if shard.count != n {
            return Err(mismatch("shard count", &first.shard, &m.shard));
        }
        if let Some(other) = by_index[shard.index - 1] {
            return Err(SweepError::Merge(format!(
                "shard {shard} given twice: {} and {}",
                other.display(),
                dir.display()
            )));
        }
        by_index[shard.index - 1] = Some(dir);
        let path = dir.join(SWEEP_CSV);
        let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
        let t = SweepTable::from_csv(&text, &m.controllers, &path)?;
        if t.columns != m.columns {
            return Err(SweepError::Merge(format!(
                "{}: parameter columns differ from its manifest",
                path.display()
            )));
        }
        let expected: BTreeSet<(usize, &str)> = shard
            .samples(m.samples)
            .into_iter()
            .flat_map(|k| m.controllers.iter().map(move |c| (k, c.as_str())))
            .collect();
        let got: BTreeSet<(usize, &str)> = t
            .rows
            .iter()
            .map(|r| (r.sample, r.controller.as_str()))
            .collect();
        if t.rows.len() != m.rows || got != expected || got.len() != t.rows.len() {
            return Err(SweepError::Merge(format!(
                "{}: holds {} rows, shard {shard} of {} samples x {} controllers needs {} \
                 (one per sample {{k : k mod {n} = {}}} and controller)",
                path.display(),
                t.rows.len(),
                m.samples,
                m.controllers.len(),
                expected.len(),
                shard.index - 1
            )));
        }
        if let Some(t0) = tables.first().map(|t: &SweepTable| t.n_outputs)
            && t0 != t.n_outputs
        {
            return Err(SweepError::Merge(format!(
                "{}: {} outputs, other shards {t0}",
                path.display(),
                t.n_outputs
            )));
        }
        tables.push(t);
    }
    let missing: Vec<String> = by_index
        .iter()
        .enumerate()
        .filter(|(_, d)| d.is_none())
        .map(|(i, _)| format!("{}/{n}", i + 1))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Merge(format!(
            "incomplete set of shards: missing {} of {n}",
            missing.join(", ")
        )));
    }
    let mut merged = SweepTable {
        columns: first.columns.clone(),
        n_outputs: tables[0].n_outputs,
        controllers: first.controllers.clone(),
        rows: tables.into_iter().flat_map(|t| t.rows).collect(),
    };
    merged.sort();
    let manifest = Manifest {
        shard: Shard::ALL.to_string(),
        rows: merged.rows.len(),
        ..first
    };
    Ok((merged, manifest))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_matches_numpy_linear() {
        // numpy.quantile([1, 2, 4, 8], [0.5, 0.9]) = [3.0, 6.8]
        let x = [1.0, 2.0, 4.0, 8.0];
        assert_eq!(quantile(&x, 0.5), Some(3.0));
        assert!((quantile(&x, 0.9).unwrap() - 6.8).abs() < 1e-12);
        assert_eq!(quantile(&[5.0], 0.9), Some(5.0));
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn fnv_reference() {
        // FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c (reference test vector).
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    }
}
