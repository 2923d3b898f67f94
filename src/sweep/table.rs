//! The rows of a sweep, the text of its two CSV files and its summary statistics.
//!
//! - `sweep.csv`: one row per sample and controller, sorted by sample index, then by the
//!   scenario's controller order:
//!   `sample,controller,<param columns>,status,<metric columns>,detail`, with the metric
//!   columns and units of `summary.csv` ([`SummaryRow::metric_columns`]). A parameter column
//!   is named by its path, with `/nominal` appended when it is relative (it then holds the
//!   factor). `status` is `ok`, `diverged` (the run stopped early), `limit` (it stopped on a
//!   limit of the set-up: stroke, velocity or force) or `failed` (the sample could not be
//!   run, e.g. its scenario is invalid); the metrics of a row that is not `ok` are empty fields (a partial run's ISE would flatter it) and `detail` says what happened.
//! - `sweep-summary.csv`: one row per controller over the samples of the file:
//!   `controller,samples,ok,diverged,limit,failed,median_ise_total,p90_ise_total,worst_ise_total,
//!   wins_vs_lqr,win_rate_vs_lqr,median_ise_ratio_vs_lqr`. The quantiles are over the `ok`
//!   samples, linearly interpolated between order statistics (numpy's default:
//!   `q(p) = x_(h) + (h - floor h)(x_(h+1) - x_(h))`, `h = (n - 1) p`, 0-based); `worst` is the
//!   largest `ok` ISE. A controller *wins* sample `k` when it is `ok` there and its ISE total
//!   is below `lqr`'s, or `lqr` is not `ok` there; the win rate is wins / samples (a diverged
//!   or failed sample of the controller is a loss). The ratio is the median over samples
//!   where both are `ok` of `ISE_c / ISE_lqr`. The `lqr` row and scenarios without `lqr`
//!   leave the comparison fields empty.
//!
//! Both files are written by [`CsvTable`] (shortest round-trip numbers), so reading
//! `sweep.csv` back gives the identical `f64` values, and a merge of shards rewrites exactly
//! the bytes an unsharded run writes.

use std::collections::BTreeSet;
use std::path::Path;

use super::error::SweepError;
use crate::io::FileError;
use crate::io::table::CsvTable;
use crate::sim::{CRITERIA_COLUMNS, SummaryRow};

/// The per-sample table of a sweep directory.
pub const SWEEP_CSV: &str = "sweep.csv";
/// The per-controller statistics of a sweep directory.
pub const SUMMARY_CSV: &str = "sweep-summary.csv";

/// How one controller run of a sample ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleStatus {
    /// All samples ran.
    Ok,
    /// The run stopped early (diverging weights, non-finite values, truth blow-up).
    Diverged,
    /// The run stopped on a limit of the set-up (stroke, velocity, force).
    Limit,
    /// The sample could not be run (invalid sampled scenario, truth or signal not built).
    Failed,
}

impl SampleStatus {
    /// The `status` field.
    pub fn as_str(&self) -> &'static str {
        match self {
            SampleStatus::Ok => "ok",
            SampleStatus::Diverged => "diverged",
            SampleStatus::Limit => "limit",
            SampleStatus::Failed => "failed",
        }
    }

    /// The row status of a run that stopped early, `None` when it completed.
    pub fn of_stopped(status: &crate::sim::RunStatus) -> Option<Self> {
        match status {
            crate::sim::RunStatus::Completed => None,
            crate::sim::RunStatus::Diverged { .. } => Some(Self::Diverged),
            crate::sim::RunStatus::LimitExceeded { .. } => Some(Self::Limit),
        }
    }

    fn parse(s: &str) -> Option<Self> {
        match s {
            "ok" => Some(Self::Ok),
            "diverged" => Some(Self::Diverged),
            "limit" => Some(Self::Limit),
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
    /// The metrics in column order ([`SummaryRow::metric_columns`]); all `None` unless `ok`,
    /// and `None` where `summary.csv` has an empty field.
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

/// All rows of a sweep (or of one shard) with their layout.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// Parameter column names.
    pub columns: Vec<String>,
    /// Number of DSS outputs `y` (channels of the metrics).
    pub n_outputs: usize,
    /// Whether the metrics end with the criteria columns J1-J9 (a reference structure).
    pub criteria: bool,
    /// Controller ids in the scenario's order (the row order within a sample).
    pub controllers: Vec<String>,
    /// The rows, sorted by sample, then controller order.
    pub rows: Vec<SweepRow>,
}

/// A detail on one line (the CSV writer turns `"` into `'`).
fn clean_detail(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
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
        let header = ["sample", "controller"]
            .into_iter()
            .map(String::from)
            .chain(self.columns.iter().cloned())
            .chain(std::iter::once("status".to_string()))
            .chain(SummaryRow::metric_columns(self.n_outputs, self.criteria))
            .chain(std::iter::once("detail".to_string()));
        let mut t = CsvTable::new(SWEEP_CSV, header);
        for r in &self.rows {
            t.count(r.sample);
            t.text(&r.controller);
            for v in &r.values {
                t.number(*v)?;
            }
            t.text(r.status.as_str());
            for v in &r.metrics {
                t.optional(*v)?;
            }
            t.quoted(&clean_detail(&r.detail));
            t.end_row()?;
        }
        Ok(t.into_text())
    }

    /// Parses `sweep.csv` text written by [`SweepTable::to_csv`]; `controllers` gives the
    /// row order (from the manifest); `origin` names the file in messages.
    ///
    /// # Errors
    /// [`SweepError::File`] naming the line and problem.
    pub fn from_csv(text: &str, controllers: &[String], origin: &Path) -> Result<Self, SweepError> {
        let err = |line: u64, problem: String| {
            SweepError::File(FileError::Content {
                path: origin.to_path_buf(),
                line,
                problem,
            })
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
        let Some((n_outputs, criteria)) = SummaryRow::n_outputs_of(n_metrics) else {
            return Err(err(
                1,
                format!("{n_metrics} metric columns are those of summary.csv for no output count"),
            ));
        };
        let metrics = SummaryRow::metric_columns(n_outputs, criteria);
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
                    format!(
                        "status {:?} is not ok, diverged, limit or failed",
                        &rec[status_at]
                    ),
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
            criteria,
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
                let n_base = SummaryRow::metric_columns(ny, false).len();
                let criteria = if self.criteria {
                    (0..CRITERIA_COLUMNS.len())
                        .map(|j| {
                            let mut v: Vec<f64> = rows
                                .iter()
                                .filter(|r| r.status == SampleStatus::Ok)
                                .filter_map(|r| r.metrics.get(n_base + j).copied().flatten())
                                .collect();
                            v.sort_by(f64::total_cmp);
                            // the criteria are rounded (0.1 ms, 0.01 %): a median of two
                            // is printed to 1e-6, not as 2.7750000000000004
                            let median = quantile(&v, 0.5).map(|q| (q * 1e6).round() / 1e6);
                            (median, v.last().copied())
                        })
                        .collect()
                } else {
                    Vec::new()
                };
                ControllerSummary {
                    criteria,
                    controller: c.clone(),
                    samples: rows.len(),
                    ok: count(SampleStatus::Ok),
                    diverged: count(SampleStatus::Diverged),
                    limit: count(SampleStatus::Limit),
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
    /// Samples that stopped on a limit of the set-up (stroke, velocity, force).
    pub limit: usize,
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
    /// Median and worst (largest) of each criterion J1-J9 over the `ok` samples; empty
    /// without a reference structure.
    pub criteria: Vec<(Option<f64>, Option<f64>)>,
}

/// The text of `sweep-summary.csv`.
///
/// # Errors
/// A non-finite statistic.
pub fn summary_csv(rows: &[ControllerSummary]) -> Result<String, SweepError> {
    let with_criteria = rows.iter().any(|r| !r.criteria.is_empty());
    let criteria_cols = CRITERIA_COLUMNS
        .iter()
        .flat_map(|c| [format!("median_{c}"), format!("worst_{c}")])
        .filter(|_| with_criteria);
    let mut t = CsvTable::new(
        SUMMARY_CSV,
        [
            "controller",
            "samples",
            "ok",
            "diverged",
            "limit",
            "failed",
            "median_ise_total",
            "p90_ise_total",
            "worst_ise_total",
            "wins_vs_lqr",
            "win_rate_vs_lqr",
            "median_ise_ratio_vs_lqr",
        ]
        .into_iter()
        .map(String::from)
        .chain(criteria_cols),
    );
    for r in rows {
        t.text(&r.controller);
        t.count(r.samples);
        t.count(r.ok);
        t.count(r.diverged);
        t.count(r.limit);
        t.count(r.failed);
        t.optional(r.median_ise_total)?;
        t.optional(r.p90_ise_total)?;
        t.optional(r.worst_ise_total)?;
        match r.wins_vs_lqr {
            Some(w) => t.count(w),
            None => t.empty(),
        }
        t.optional(r.win_rate_vs_lqr)?;
        t.optional(r.median_ise_ratio_vs_lqr)?;
        if with_criteria {
            for j in 0..CRITERIA_COLUMNS.len() {
                let (median, worst) = r.criteria.get(j).copied().unwrap_or((None, None));
                t.optional(median)?;
                t.optional(worst)?;
            }
        }
        t.end_row()?;
    }
    Ok(t.into_text())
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
}
