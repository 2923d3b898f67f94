//! The files a run or a design writes (CSV and JSON), each written atomically.
//!
//! - `timeseries-<controller>.csv`: `t,d1,d2,z1_1,z1_2,z2_1,z2_2,y1,y2,u1,u2,uf1,uf2,uf_active,ise_y1,ise_y2`
//!   (SI units; channel counts follow the plant; `u_f` is the NN compensation added to the
//!   control, as applied; `uf_active` the guard's fade factor of it, 0..1, 1 for a row
//!   without a guard; `ise_*` is the running ISE, [`RunningIse`]); a component plant's
//!   structure adds its other floors `yn_2,yn_3,...` (`z1_1` is floor 1, `y_n1`) and the
//!   reference structure's response `xr_1,xr_2,...`.
//! - `summary.csv`: one row per controller, `controller,status,diverged_at_s,<metric
//!   columns>` with the metric columns of [`SummaryRow::metric_columns`]; the columns follow
//!   the scenario, never the outcome. A run that stopped early has `diverged_at_s` (s, the
//!   last completed sample) and every metric empty.
//! - `adaptation-<controller>.csv` of an adaptive row ([`adaptation_csv`]): the learned
//!   parameters over the run, at most [`ADAPTATION_ROWS`](super::ADAPTATION_ROWS) rows on a
//!   regular grid plus the last sample (`super::adaptation`); an NN row
//!   `t,weight_norm,uf_active,w1_1,...,wN_nu` (`vec(W)` column by column, the weights that made
//!   `u_f` at `t`, the first row the initial weights), the ATS row `t,a0_1,a1_1,a2_1,...`
//!   (1, s, s² per channel).
//! - `bode.csv`: `system,output,input,freq_hz,magnitude,phase_deg`.
//! - the `margins` key of `design.json` ([`margins_json`]) and its terminal summary
//!   ([`margins_summary`]): per break point (`input_u`, `output_y`) and channel the gain,
//!   phase, delay and balanced disk margins of [`LoopMargins`]; frequencies in Hz, infinite
//!   values as `null` (never NaN).
//!
//! Every CSV file is built by [`CsvTable`] (shortest round-trip numbers; a non-finite value
//! is an [`OutputError`], never a silent `NaN` in a file). The time series of `dss-nn run`
//! is streamed while the run runs ([`TimeseriesStream`], bounded memory), with the bytes of
//! [`timeseries_csv`] (which needs a full-rate trace); [`summarize`] reads the metrics the
//! run accumulated from every sample, never the (possibly bounded) trace.

use std::path::Path;

use nalgebra::{Complex, DMatrix};

use super::executor::{RunObserver, Sample};
use super::metrics::MetricsError;
use super::run::RunResult;
use super::summary::SummaryRow;
use super::trace::{RunningIse, flat_row};
use crate::controller::ControllerKind;
use crate::design::{BreakPoint, LoopMargins};
use crate::io::OutputError;
use crate::io::atomic::{AtomicWriter, SinkFactory, write_atomic};
use crate::io::table::{CsvStream, CsvTable};

/// The metrics of a run could not be computed.
#[derive(Debug, thiserror::Error)]
#[error("metrics: {controller}: {source}")]
pub struct SummaryError {
    /// Controller id.
    pub controller: String,
    /// The failing metric.
    #[source]
    pub source: MetricsError,
}

/// The CSV text of a run's time series, from a full-rate trace (the CLI streams the file
/// while the run runs instead, [`TimeseriesStream`], with the same bytes).
///
/// # Errors
/// [`OutputError::NonFinite`] for a NaN or infinite sample, [`OutputError::Decimated`] for
/// a bounded trace of a longer run (its rows are not the time series).
pub fn timeseries_csv(r: &RunResult) -> Result<String, OutputError> {
    let tr = &r.trace;
    let file = format!("timeseries-{}.csv", r.controller.id());
    if !tr.is_full_rate() {
        return Err(OutputError::Decimated {
            path: file.into(),
            decimation: tr.decimation,
        });
    }
    let dims = (tr.d.len(), tr.y.len(), tr.u.len());
    let header = super::summary::timeseries_columns(
        dims,
        tr.others.len(),
        tr.reference.len(),
        (tr.f_m.len(), tr.u_da.len()),
    );
    let cols: Vec<&[f64]> = std::iter::once(&tr.t)
        .chain(&tr.d)
        .chain(&tr.z1)
        .chain(&tr.z2)
        .chain(&tr.y)
        .chain(&tr.u)
        .chain(&tr.uf)
        .chain(std::iter::once(&tr.uf_active))
        .chain(&tr.ise)
        .chain(&tr.others)
        .chain(&tr.reference)
        .chain(&tr.f_m)
        .chain(&tr.u_da)
        .map(Vec::as_slice)
        .collect();
    let mut table = CsvTable::new(file, &header);
    table.reserve(tr.len() * cols.len() * 24);
    for k in 0..tr.len() {
        for c in &cols {
            table.number(c[k])?;
        }
        table.end_row()?;
    }
    Ok(table.into_text())
}

/// The file name and CSV text of `adaptation-<controller>.csv` (module docs), `None` for a
/// row that does not adapt.
///
/// # Errors
/// [`OutputError::NonFinite`] for a NaN or infinite parameter (a row that diverged keeps its
/// last good parameters, so this does not happen in a run's history).
pub fn adaptation_csv(r: &RunResult) -> Result<Option<(String, String)>, OutputError> {
    let Some(h) = &r.adaptation else {
        return Ok(None);
    };
    let file = format!("adaptation-{}.csv", r.controller.id());
    let cols: Vec<&[f64]> = std::iter::once(&h.t)
        .chain(h.kind.is_weights().then_some(&h.weight_norm))
        .chain(h.kind.is_weights().then_some(&h.uf_active))
        .chain(&h.values)
        .map(Vec::as_slice)
        .collect();
    let mut table = CsvTable::new(file.clone(), h.kind.csv_columns());
    table.reserve(h.len() * cols.len() * 24);
    for k in 0..h.len() {
        for c in &cols {
            table.number(c[k])?;
        }
        table.end_row()?;
    }
    Ok(Some((file, table.into_text())))
}

/// The observer that writes `timeseries-<controller>.csv` as the run goes: one row per
/// sample, the running ISE integrated on the way ([`RunningIse`]), in chunks through a
/// [`CsvStream`] (bounded memory, the same bytes as [`timeseries_csv`]). The file is
/// complete but not in place until the [`CsvStream`] of [`finish`](Self::finish) is
/// committed; dropped, it leaves nothing.
#[derive(Debug)]
pub struct TimeseriesStream {
    dims: (usize, usize, usize),
    writer: Option<AtomicWriter>,
    stream: Option<CsvStream>,
    ise: RunningIse,
    /// `t` and the flat row of the sample being written.
    row: Vec<f64>,
    error: Option<OutputError>,
}

impl TimeseriesStream {
    /// Starts `dir/timeseries-<controller>.csv` (a temporary file until committed) for
    /// `(nd, ny, nu)` channels at sample period `ts`.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file (a missing or unwritable folder).
    pub fn create(
        dir: &Path,
        controller: ControllerKind,
        ts: f64,
        dims: (usize, usize, usize),
    ) -> Result<Self, OutputError> {
        Self::create_with(dir, controller, ts, dims, None)
    }

    /// As [`create`](Self::create), the bytes written through `sink` when given (a test
    /// hook: [`crate::io::atomic::full_disk_after`], a disk that fills up).
    ///
    /// # Errors
    /// As [`create`](Self::create).
    pub fn create_with(
        dir: &Path,
        controller: ControllerKind,
        ts: f64,
        dims: (usize, usize, usize),
        sink: Option<&SinkFactory>,
    ) -> Result<Self, OutputError> {
        let path = dir.join(format!("timeseries-{}.csv", controller.id()));
        let writer = AtomicWriter::create_with(&path, sink)
            .map_err(|source| OutputError::Io { path, source })?;
        Ok(Self {
            dims,
            writer: Some(writer),
            stream: None,
            ise: RunningIse::new(ts, dims.1),
            row: Vec::new(),
            error: None,
        })
    }

    /// Writes the header once the first sample (or the end) told the counts of the extra
    /// columns.
    fn open(&mut self, n_others: usize, n_reference: usize, n_extra: (usize, usize)) {
        if let Some(w) = self.writer.take() {
            let header =
                super::summary::timeseries_columns(self.dims, n_others, n_reference, n_extra);
            self.stream = Some(CsvStream::with_writer(w, header));
        }
    }

    /// The file of the samples seen, complete, to be committed.
    ///
    /// # Errors
    /// The first error of a row ([`OutputError::NonFinite`] naming the column and row,
    /// [`OutputError::Io`]).
    pub fn finish(mut self) -> Result<CsvStream, OutputError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.open(0, 0, (0, 0));
        Ok(self.stream.take().expect("opened"))
    }
}

impl RunObserver for TimeseriesStream {
    fn should_stop(&self) -> bool {
        self.error.is_some()
    }
    fn sample(&mut self, s: &Sample<'_>) {
        if self.error.is_some() {
            return;
        }
        self.open(
            s.outputs.len().saturating_sub(s.y.len()),
            s.reference.len(),
            (s.f_m.len(), s.u_da.len()),
        );
        self.row.clear();
        self.row.push(s.t);
        flat_row(s, self.ise.push(s.y), &mut self.row);
        if let Some(stream) = &mut self.stream
            && let Err(e) = stream.number_row(&self.row)
        {
            self.error = Some(e);
        }
    }
}

/// Computes the summary of a run (over the samples it completed) from the metrics it
/// accumulated.
///
/// # Errors
/// [`SummaryError`] when a channel's metrics cannot be computed (non-finite samples).
pub fn summarize(r: &RunResult) -> Result<SummaryRow, SummaryError> {
    let ny = r.trace.y.len();
    let mut row = SummaryRow {
        controller: r.controller.id().to_string(),
        status: r.status.to_string(),
        diverged_at_s: r.status.stopped_at(),
        ise: Vec::with_capacity(ny),
        ise_total: 0.0,
        rms: Vec::new(),
        nrms_percent: Vec::new(),
        peak_percent: Vec::new(),
        delay_s: Vec::new(),
        max_abs_uf: r.nn.as_ref().map_or(0.0, |n| n.max_abs_uf),
        weight_norm: r.nn.as_ref().map_or(0.0, |n| n.final_weight_norm),
        min_eig_l: r.nn.as_ref().and_then(|n| n.min_eig_l),
        fallbacks: r.nn.as_ref().and_then(|n| n.fallbacks),
        criteria: None,
    };
    // the benchmark's criteria, over a completed run with a reference structure; undefined
    // criteria (a constant signal) and those of a run that stopped early are empty fields,
    // as the other metrics: the columns follow the scenario, not the outcome
    if let Some(c) = &r.metrics.criteria {
        row.criteria = Some(match c {
            Ok(c) if r.status == super::run::RunStatus::Completed => c.values(),
            _ => [None; 9],
        });
    }
    if r.metrics.samples == 0 {
        for _ in 0..ny {
            row.ise.push(0.0);
            row.rms.push(0.0);
            row.nrms_percent.push(None);
            row.peak_percent.push(None);
            row.delay_s.push(None);
        }
        return Ok(row);
    }
    let channels = r.metrics.sync.as_ref().map_err(|source| SummaryError {
        controller: r.controller.id().to_string(),
        source: source.clone(),
    })?;
    for m in channels {
        row.ise_total += m.ise;
        row.ise.push(m.ise);
        row.rms.push(m.rms);
        row.nrms_percent.push(m.nrms_percent);
        row.peak_percent.push(m.peak_percent);
        row.delay_s.push(m.delay_s);
    }
    Ok(row)
}

/// The CSV text of `summary.csv` (the header follows the first row's output count).
///
/// # Errors
/// [`OutputError::NonFinite`] for a NaN or infinite metric, [`OutputError::RowLength`] for
/// rows with different output counts.
pub fn summary_csv(rows: &[SummaryRow]) -> Result<String, OutputError> {
    let ny = rows.first().map_or(0, SummaryRow::n_outputs);
    let criteria = rows.iter().any(SummaryRow::has_criteria);
    let header = ["controller", "status", "diverged_at_s"]
        .map(String::from)
        .into_iter()
        .chain(SummaryRow::metric_columns(ny, criteria));
    let mut table = CsvTable::new("summary.csv", header);
    for r in rows {
        table.text(&r.controller);
        table.quoted(&r.status);
        table.optional(r.diverged_at_s)?;
        for v in r.metrics() {
            table.optional(v)?;
        }
        if criteria && !r.has_criteria() {
            // a run that stopped early has no criteria: empty fields
            for _ in 0..super::summary::CRITERIA_COLUMNS.len() {
                table.optional(None)?;
            }
        }
        table.end_row()?;
    }
    Ok(table.into_text())
}

/// One system's frequency response for `bode.csv`.
pub struct BodeEntry<'a> {
    /// System name (`K_y`, `K_d`, `G1`, `Gu`).
    pub system: &'a str,
    /// Responses, one matrix per frequency.
    pub response: &'a [DMatrix<Complex<f64>>],
}

/// The CSV text of `bode.csv`: magnitude as absolute value, phase in degrees in (-180, 180].
///
/// # Errors
/// [`OutputError::NonFinite`] for a NaN or infinite frequency, magnitude or phase.
pub fn bode_csv(freq_hz: &[f64], entries: &[BodeEntry<'_>]) -> Result<String, OutputError> {
    let mut table = CsvTable::new(
        "bode.csv",
        [
            "system",
            "output",
            "input",
            "freq_hz",
            "magnitude",
            "phase_deg",
        ],
    );
    for e in entries {
        let (p, m) = e.response.first().map_or((0, 0), |g| g.shape());
        for i in 0..p {
            for j in 0..m {
                for (fi, f) in freq_hz.iter().enumerate() {
                    let g = e.response[fi][(i, j)];
                    let mut phase = g.im.atan2(g.re).to_degrees();
                    if phase <= -180.0 {
                        phase += 360.0;
                    }
                    table.text(e.system);
                    table.count(i + 1);
                    table.count(j + 1);
                    table.number(*f)?;
                    table.number(g.norm())?;
                    table.number(phase)?;
                    table.end_row()?;
                }
            }
        }
    }
    Ok(table.into_text())
}

/// Writes `text` to `dir/name` atomically.
///
/// # Errors
/// [`OutputError::Io`] naming the file.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<(), OutputError> {
    let path = dir.join(name);
    write_atomic(&path, text.as_bytes()).map_err(|source| OutputError::Io { path, source })
}

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// A finite number, `null` for `+∞` (no crossover / unbounded), an error for NaN or `-∞`.
fn finite_or_null(key: String, v: f64) -> Result<serde_json::Value, OutputError> {
    if v.is_finite() {
        Ok(serde_json::json!(v))
    } else if v == f64::INFINITY {
        Ok(serde_json::Value::Null)
    } else {
        Err(OutputError::NonFinite {
            path: "design.json".into(),
            column: key,
            row: 0,
            value: v,
        })
    }
}

fn point_key(p: BreakPoint) -> &'static str {
    match p {
        BreakPoint::Input => "input_u",
        BreakPoint::Output => "output_y",
    }
}

/// The `margins` value of `design.json`: `{"note", "input_u": [..], "output_y": [..]}`, one
/// object per channel with `channel` (1-based), `gain_margin_db`, `gain_margin_freq_hz`,
/// `phase_margin_deg`, `phase_margin_freq_hz`, `delay_margin_s`, `delay_margin_freq_hz`,
/// `disk_margin_alpha`, `disk_margin_freq_hz`, `disk_gain_range` (`[low, high]`, absolute) and
/// `disk_phase_deg`.
///
/// # Errors
/// [`OutputError::NonFinite`] naming the key if a value is NaN (infinities become `null`).
pub fn margins_json(m: &LoopMargins) -> Result<serde_json::Value, OutputError> {
    let mut by_point = serde_json::Map::new();
    for (point, ch, mm) in m.iter() {
        let key = |k: &str| format!("margins.{}[{ch}].{k}", point_key(point));
        let hz = |w: Option<f64>| w.map_or(f64::INFINITY, |w| w / TWO_PI);
        let entry = serde_json::json!({
            "channel": ch + 1,
            "gain_margin_db": finite_or_null(key("gain_margin_db"), mm.gain_margin_db())?,
            "gain_margin_freq_hz": finite_or_null(key("gain_margin_freq_hz"), hz(mm.gain_margin_omega))?,
            "phase_margin_deg": finite_or_null(key("phase_margin_deg"), mm.phase_margin_deg)?,
            "phase_margin_freq_hz": finite_or_null(key("phase_margin_freq_hz"), hz(mm.phase_margin_omega))?,
            "delay_margin_s": finite_or_null(key("delay_margin_s"), mm.delay_margin)?,
            "delay_margin_freq_hz": finite_or_null(key("delay_margin_freq_hz"), hz(mm.delay_margin_omega))?,
            "disk_margin_alpha": finite_or_null(key("disk_margin_alpha"), mm.disk.alpha)?,
            "disk_margin_freq_hz": finite_or_null(key("disk_margin_freq_hz"), mm.disk.omega / TWO_PI)?,
            "disk_gain_range": [
                finite_or_null(key("disk_gain_range[0]"), mm.disk.gain_range[0])?,
                finite_or_null(key("disk_gain_range[1]"), mm.disk.gain_range[1])?,
            ],
            "disk_phase_deg": finite_or_null(key("disk_phase_deg"), mm.disk.phase_deg)?,
        });
        by_point
            .entry(point_key(point))
            .or_insert_with(|| serde_json::Value::Array(Vec::new()))
            .as_array_mut()
            .expect("inserted as an array")
            .push(entry);
    }
    let mut v = serde_json::Map::new();
    v.insert(
        "note".into(),
        serde_json::json!(
            "loop broken at one channel of the plant input u (L = K_y Gu) or output y (L = Gu K_y), \
             the other channels closed; negative feedback, margins of 1 + L = 0 for the continuous \
             design; gain margin at the phase crossover with the smallest |dB|, phase margin with the \
             smallest |deg|, delay margin = min over gain crossovers of (PM mod 360 deg)/omega; \
             balanced disk margin alpha = 1/||S - 1/2||inf with its gain range (absolute) and phase; \
             null = infinite (no crossover, or an unbounded upper gain)"
        ),
    );
    v.extend(by_point);
    Ok(serde_json::Value::Object(v))
}

/// The margins as lines for the terminal, one per break point and channel.
pub fn margins_summary(m: &LoopMargins) -> String {
    let num = |v: f64, unit: &str, digits: usize| {
        if v.is_finite() {
            format!("{v:.digits$}{unit}")
        } else {
            "inf".to_string()
        }
    };
    let at = |w: Option<f64>| w.map_or(String::new(), |w| format!(" at {:.3} Hz", w / TWO_PI));
    let mut s =
        String::from("stability margins (loop broken at one channel, the others closed):\n");
    for (point, ch, mm) in m.iter() {
        let d = &mm.disk;
        s.push_str(&format!(
            "  {point} channel {}: GM {}{}, PM {}{}, delay margin {}, disk alpha {:.3} (gain {:.3}..{}, phase +-{:.1} deg)\n",
            ch + 1,
            num(mm.gain_margin_db(), " dB", 2),
            at(mm.gain_margin_omega),
            num(mm.phase_margin_deg, " deg", 1),
            at(mm.phase_margin_omega),
            num(mm.delay_margin * 1e3, " ms", 2),
            d.alpha,
            d.gain_range[0],
            num(d.gain_range[1], "", 3),
            d.phase_deg,
        ));
    }
    s
}
