//! The files a run or a design writes (CSV and JSON), each written atomically.
//!
//! - `timeseries-<controller>.csv`: `t,d1,d2,z1_1,z1_2,z2_1,z2_2,y1,y2,u1,u2,uf1,uf2,ise_y1,ise_y2`
//!   (SI units; channel counts follow the plant; `ise_*` is the running ISE).
//! - `summary.csv`: one row per controller, `controller,status,ise_y1,ise_y2,ise_total,...`.
//! - `bode.csv`: `system,output,input,freq_hz,magnitude,phase_deg`.
//!
//! Numbers are printed with Rust's shortest round-trip formatting; a non-finite value is an
//! error, never a silent `NaN` in a file.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{Complex, DMatrix};

use super::metrics::{running_ise, sync_metrics};
use super::output::{format_f64, write_atomic};
use super::run::RunResult;

/// A file could not be written, or a value to write was not finite.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// I/O failure with the path.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// A metric could not be computed.
    #[error("metrics: {0}")]
    Metrics(String),
    /// A value was NaN or infinite.
    #[error("{file}: non-finite value in column `{column}` at row {row}")]
    NonFinite {
        /// The file.
        file: String,
        /// The column.
        column: String,
        /// The data row (1-based, header excluded).
        row: usize,
    },
}

fn put(path: &Path, text: &str) -> Result<(), FileError> {
    write_atomic(path, text.as_bytes()).map_err(|source| FileError::Io {
        path: path.display().to_string(),
        source,
    })
}

fn num(out: &mut String, v: f64, file: &str, column: &str, row: usize) -> Result<(), FileError> {
    if !v.is_finite() {
        return Err(FileError::NonFinite {
            file: file.to_string(),
            column: column.to_string(),
            row,
        });
    }
    format_f64(v, out);
    Ok(())
}

/// The CSV text of a run's time series.
pub fn timeseries_csv(r: &RunResult, ts: f64) -> Result<String, FileError> {
    let tr = &r.trace;
    let file = format!("timeseries-{}.csv", r.controller.id());
    let mut cols: Vec<(String, &[f64])> = vec![("t".into(), &tr.t)];
    let ny = tr.y.len();
    let mut ise_cols: Vec<Vec<f64>> = Vec::with_capacity(ny);
    for y in &tr.y {
        let mut out = vec![0.0; y.len()];
        if !y.is_empty() {
            running_ise(y, ts, &mut out).map_err(|e| FileError::Metrics(e.to_string()))?;
        }
        ise_cols.push(out);
    }
    for (i, c) in tr.d.iter().enumerate() {
        cols.push((format!("d{}", i + 1), c));
    }
    for (i, c) in tr.z1.iter().enumerate() {
        cols.push((format!("z1_{}", i + 1), c));
    }
    for (i, c) in tr.z2.iter().enumerate() {
        cols.push((format!("z2_{}", i + 1), c));
    }
    for (i, c) in tr.y.iter().enumerate() {
        cols.push((format!("y{}", i + 1), c));
    }
    for (i, c) in tr.u.iter().enumerate() {
        cols.push((format!("u{}", i + 1), c));
    }
    for (i, c) in tr.uf.iter().enumerate() {
        cols.push((format!("uf{}", i + 1), c));
    }
    for (i, c) in ise_cols.iter().enumerate() {
        cols.push((format!("ise_y{}", i + 1), c));
    }
    let mut out = String::with_capacity(tr.len() * cols.len() * 24);
    let header: Vec<&str> = cols.iter().map(|(n, _)| n.as_str()).collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for k in 0..tr.len() {
        for (j, (name, c)) in cols.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            num(&mut out, c[k], &file, name, k + 1)?;
        }
        out.push('\n');
    }
    Ok(out)
}

/// Per-controller summary numbers (one `summary.csv` row).
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// Controller id.
    pub controller: String,
    /// `ok` or `diverged at t = ...`.
    pub status: String,
    /// ISE per channel (m^2 s).
    pub ise: Vec<f64>,
    /// Sum of the channel ISEs.
    pub ise_total: f64,
    /// RMS error per channel (m).
    pub rms: Vec<f64>,
    /// RMS error as % of the RMS of z1, per channel (None when z1 is zero).
    pub nrms_percent: Vec<Option<f64>>,
    /// Peak error as % of the peak of z1, per channel (None when z1 is zero).
    pub peak_percent: Vec<Option<f64>>,
    /// Synchronization delay of z2 behind z1 from the cross-correlation peak (s), None when
    /// it cannot be located.
    pub delay_s: Vec<Option<f64>>,
    /// Largest |u_f| (0 for `lqr`).
    pub max_abs_uf: f64,
    /// Final ‖W‖_F (0 for `lqr`).
    pub weight_norm: f64,
    /// Smallest eigenvalue of the filtered regressor matrix `L` at the end (the persistent
    /// excitation monitor of Remark 4; None for `lqr` and law (18), which have no `L`).
    pub min_eig_l: Option<f64>,
}

/// Computes the summary of a run (over the samples it completed).
pub fn summarize(r: &RunResult, ts: f64) -> Result<SummaryRow, FileError> {
    let tr = &r.trace;
    let ny = tr.y.len();
    let mut row = SummaryRow {
        controller: r.controller.id().to_string(),
        status: r.status.to_string(),
        ise: Vec::with_capacity(ny),
        ise_total: 0.0,
        rms: Vec::new(),
        nrms_percent: Vec::new(),
        peak_percent: Vec::new(),
        delay_s: Vec::new(),
        max_abs_uf: r.nn.as_ref().map_or(0.0, |n| n.max_abs_uf),
        weight_norm: r.nn.as_ref().map_or(0.0, |n| n.final_weight_norm),
        min_eig_l: r.nn.as_ref().and_then(|n| n.min_eig_l),
    };
    for i in 0..ny {
        if tr.is_empty() {
            row.ise.push(0.0);
            row.rms.push(0.0);
            row.nrms_percent.push(None);
            row.peak_percent.push(None);
            row.delay_s.push(None);
            continue;
        }
        let m = sync_metrics(&tr.z1[i], &tr.z2[i], ts)
            .map_err(|e| FileError::Metrics(format!("{}: {e}", r.controller.id())))?;
        row.ise_total += m.ise;
        row.ise.push(m.ise);
        row.rms.push(m.rms);
        row.nrms_percent.push(m.nrms_percent);
        row.peak_percent.push(m.peak_percent);
        row.delay_s.push(m.delay_s);
    }
    Ok(row)
}

/// The CSV text of `summary.csv`.
pub fn summary_csv(rows: &[SummaryRow]) -> Result<String, FileError> {
    let ny = rows.first().map_or(0, |r| r.ise.len());
    let mut header = vec!["controller".to_string(), "status".to_string()];
    for i in 1..=ny {
        header.push(format!("ise_y{i}"));
    }
    header.push("ise_total".into());
    for name in ["rms_y", "nrms_percent_y", "peak_percent_y", "delay_s_y"] {
        for i in 1..=ny {
            header.push(format!("{name}{i}"));
        }
    }
    header.push("max_abs_uf".into());
    header.push("weight_norm".into());
    header.push("min_eig_l".into());
    let mut out = header.join(",");
    out.push('\n');
    for (k, r) in rows.iter().enumerate() {
        let _ = write!(out, "{},\"{}\"", r.controller, r.status.replace('"', "'"));
        let mut vals: Vec<(String, Option<f64>)> = Vec::new();
        for (i, v) in r.ise.iter().enumerate() {
            vals.push((format!("ise_y{}", i + 1), Some(*v)));
        }
        vals.push(("ise_total".into(), Some(r.ise_total)));
        for (i, v) in r.rms.iter().enumerate() {
            vals.push((format!("rms_y{}", i + 1), Some(*v)));
        }
        for (name, v) in [
            ("nrms_percent_y", &r.nrms_percent),
            ("peak_percent_y", &r.peak_percent),
            ("delay_s_y", &r.delay_s),
        ] {
            for (i, x) in v.iter().enumerate() {
                vals.push((format!("{name}{}", i + 1), *x));
            }
        }
        vals.push(("max_abs_uf".into(), Some(r.max_abs_uf)));
        vals.push(("weight_norm".into(), Some(r.weight_norm)));
        vals.push(("min_eig_l".into(), r.min_eig_l));
        for (name, v) in vals {
            out.push(',');
            // An undefined metric (zero reference, no correlation peak) is an empty field.
            if let Some(v) = v {
                num(&mut out, v, "summary.csv", &name, k + 1)?;
            }
        }
        out.push('\n');
    }
    Ok(out)
}

/// One system's frequency response for `bode.csv`.
pub struct BodeEntry<'a> {
    /// System name (`K_y`, `K_d`, `G1`, `Gu`).
    pub system: &'a str,
    /// Responses, one matrix per frequency.
    pub response: &'a [DMatrix<Complex<f64>>],
}

/// The CSV text of `bode.csv`: magnitude as absolute value, phase in degrees in (-180, 180].
pub fn bode_csv(freq_hz: &[f64], entries: &[BodeEntry<'_>]) -> Result<String, FileError> {
    let mut out = String::from("system,output,input,freq_hz,magnitude,phase_deg\n");
    let mut row = 0;
    for e in entries {
        let (p, m) = e.response.first().map_or((0, 0), |g| g.shape());
        for i in 0..p {
            for j in 0..m {
                for (fi, f) in freq_hz.iter().enumerate() {
                    row += 1;
                    let g = e.response[fi][(i, j)];
                    let mut phase = g.im.atan2(g.re).to_degrees();
                    if phase <= -180.0 {
                        phase += 360.0;
                    }
                    let _ = write!(out, "{},{},{},", e.system, i + 1, j + 1);
                    num(&mut out, *f, "bode.csv", "freq_hz", row)?;
                    out.push(',');
                    num(&mut out, g.norm(), "bode.csv", "magnitude", row)?;
                    out.push(',');
                    num(&mut out, phase, "bode.csv", "phase_deg", row)?;
                    out.push('\n');
                }
            }
        }
    }
    Ok(out)
}

/// Writes `text` to `dir/name` atomically.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<(), FileError> {
    put(&dir.join(name), text)
}
