//! Comparing runs (`dss-nn compare DIR DIR...`): the `summary.csv` of each output folder
//! side by side with the ratios to the first, and overlays of their DSS errors and running
//! ISE, so that two rigs or two tunings can be compared without a spreadsheet.
//!
//! A run folder is read by its files' headers, not by position: `summary.csv`
//! (`controller,status,<metrics>`: every numeric column is compared, an empty field is an
//! undefined metric) and `timeseries-<controller>.csv` (the columns `t`, `y<i>` and
//! `ise_y<i>`; the others are not read). The label of a run is the scenario name in its
//! `run.json`, else the folder's name; runs of one scenario are labelled by their folders
//! (when those differ), else get `#2`, `#3`, ... appended; `compare --label` names them. A time
//! series is read streaming and, beyond [`COMPARE_ROWS`] rows, kept as the M4 envelope of
//! buckets of rows (what the overlays draw), so comparing hour-long runs needs bounded memory.
//!
//! Outputs:
//! - the table (text, Markdown, `compare.csv`): one row per controller and metric, one
//!   column per run, then one ratio column per later run, `value / value of the first run`
//!   (empty when either is undefined or the first is 0);
//! - `compare-dss-error-y<i>`: one panel per controller, `y_i(t)` of every run (mm);
//! - `compare-ise`: one panel per controller, the total running ISE `Σ_i ∫ y_i² dt` of every
//!   run (mm² s).

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use super::figures::NamedFigure;
use crate::io::FileError;
use crate::io::OutputError;
use crate::io::table::CsvTable;
use crate::sim::M4Bucket;

/// Why run folders could not be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A file could not be read or does not have the expected content.
    #[error(transparent)]
    File(#[from] FileError),
    /// The output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// One controller's recorded DSS error.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Controller id.
    pub controller: String,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// `y_i(t)` per channel (m).
    pub y: Vec<Vec<f64>>,
    /// Running ISE per channel (m² s).
    pub ise: Vec<Vec<f64>>,
}

/// One `summary.csv` row.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryLine {
    /// Controller id.
    pub controller: String,
    /// `ok` or why it stopped.
    pub status: String,
    /// The metric columns' values (`None`: empty field).
    pub values: Vec<Option<f64>>,
}

/// A run folder as read.
#[derive(Debug, Clone, PartialEq)]
pub struct RunDir {
    /// Label in tables and legends.
    pub label: String,
    /// The folder.
    pub dir: PathBuf,
    /// Metric column names of its `summary.csv`.
    pub metrics: Vec<String>,
    /// Its `summary.csv` rows.
    pub summary: Vec<SummaryLine>,
    /// Its time series, in the order of `summary`.
    pub series: Vec<Series>,
}

fn read(path: &Path) -> Result<String, CompareError> {
    Ok(
        std::fs::read_to_string(path).map_err(|source| FileError::Io {
            path: path.to_path_buf(),
            source,
        })?,
    )
}

fn records(path: &Path, text: &str) -> Result<(Vec<String>, Vec<csv::StringRecord>), CompareError> {
    let err = |line: u64, problem: String| {
        CompareError::File(FileError::Content {
            path: path.to_path_buf(),
            line,
            problem,
        })
    };
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| err(1, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, r) in rd.records().enumerate() {
        let r = r.map_err(|e| err(i as u64 + 2, e.to_string()))?;
        if r.len() != header.len() {
            return Err(err(
                i as u64 + 2,
                format!("{} fields, header has {}", r.len(), header.len()),
            ));
        }
        rows.push(r);
    }
    Ok((header, rows))
}

/// Rows of a time series a comparison keeps (per run and controller): every row of a
/// shorter file, else the M4 envelope ([`M4Bucket`]) of buckets of rows, so that comparing
/// long runs needs bounded memory.
pub const COMPARE_ROWS: usize = 1 << 16;

/// Reads the `t`, `y<i>` and `ise_y<i>` columns of a time series, streaming: one pass
/// counts the rows, the second keeps at most [`COMPARE_ROWS`] of them.
fn read_series(path: &Path, controller: &str) -> Result<Series, CompareError> {
    let io_err = |source| {
        CompareError::File(FileError::Io {
            path: path.to_path_buf(),
            source,
        })
    };
    let csv_err = |line: u64, problem: String| {
        CompareError::File(FileError::Content {
            path: path.to_path_buf(),
            line,
            problem,
        })
    };
    let open = || File::open(path).map(BufReader::new).map_err(io_err);
    let mut lines = 0usize;
    for chunk in open()?.split(b'\n') {
        chunk.map_err(io_err)?;
        lines += 1;
    }
    let rows = lines.saturating_sub(1);
    let k = if rows <= COMPARE_ROWS {
        1
    } else {
        rows.div_ceil(COMPARE_ROWS / 4)
    };
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(open()?);
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| csv_err(1, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let t_at = col("t").ok_or_else(|| csv_err(1, "no `t` column".into()))?;
    let ys: Vec<usize> = (1..).map_while(|i| col(&format!("y{i}"))).collect();
    let ises: Vec<usize> = (1..).map_while(|i| col(&format!("ise_y{i}"))).collect();
    if ys.is_empty() {
        return Err(csv_err(1, "no `y1` column".into()));
    }
    let cap = rows.min(COMPARE_ROWS);
    let mut out = Series {
        controller: controller.to_string(),
        t: Vec::with_capacity(cap),
        y: vec![Vec::with_capacity(cap); ys.len()],
        ise: vec![Vec::with_capacity(cap); ises.len()],
    };
    let mut keep = |t: f64, row: &[f64]| {
        out.t.push(t);
        for (c, v) in out.y.iter_mut().chain(out.ise.iter_mut()).zip(row) {
            c.push(*v);
        }
    };
    let mut rec = csv::StringRecord::new();
    let mut bucket = M4Bucket::default();
    let mut values = Vec::with_capacity(ys.len() + ises.len());
    let mut line = 1u64;
    while rd
        .read_record(&mut rec)
        .map_err(|e| csv_err(line + 1, e.to_string()))?
    {
        line += 1;
        if rec.len() != header.len() {
            return Err(csv_err(
                line,
                format!("{} fields, header has {}", rec.len(), header.len()),
            ));
        }
        let t = number(path, line, "t", &rec[t_at])?;
        values.clear();
        for &j in ys.iter().chain(&ises) {
            values.push(number(path, line, &header[j], &rec[j])?);
        }
        if k == 1 {
            keep(t, &values);
        } else {
            bucket.push(t, &values);
            if bucket.len() == k {
                bucket.flush(&mut keep);
            }
        }
    }
    bucket.flush(&mut keep);
    Ok(out)
}

fn number(path: &Path, line: u64, column: &str, s: &str) -> Result<f64, CompareError> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| {
            CompareError::File(FileError::Content {
                path: path.to_path_buf(),
                line,
                problem: format!("column `{column}`: not a finite number: {s:?}"),
            })
        })
}

/// The label of a run folder: the scenario of its `run.json`, else the folder name.
fn label_of(dir: &Path) -> String {
    let from_json = std::fs::read_to_string(dir.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v.get("scenario")?.as_str().map(str::to_string));
    from_json.unwrap_or_else(|| {
        dir.file_name().map_or_else(
            || dir.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    })
}

/// Reads the `summary.csv` and the time series of the run folder `dir`, once settled
/// ([`crate::io::journal::settle`]: the files of one run).
///
/// # Errors
/// [`CompareError`] naming the file: missing, not a `summary.csv`, a time series without
/// `t` or `y1`, a non-numeric value; the folder cannot be settled.
pub fn read_run(dir: &Path) -> Result<RunDir, CompareError> {
    if dir.is_dir() {
        crate::io::journal::settle(dir)?;
    }
    let path = dir.join("summary.csv");
    let text = read(&path)?;
    let (header, rows) = records(&path, &text)?;
    if header.len() < 2 || header[0] != "controller" || header[1] != "status" {
        return Err(FileError::Content {
            path,
            line: 1,
            problem: "not a summary.csv of dss-nn run (controller,status,...)".into(),
        }
        .into());
    }
    let metrics = header[2..].to_vec();
    let mut summary = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let line = i as u64 + 2;
        let mut values = Vec::with_capacity(metrics.len());
        // a run that stopped early has no metrics of the test (summary.csv of older
        // versions wrote those of the partial run): only its diverged_at_s is kept
        let completed = &r[1] == "ok";
        for (j, m) in metrics.iter().enumerate() {
            let s = &r[j + 2];
            values.push(if s.is_empty() || (!completed && m != "diverged_at_s") {
                None
            } else {
                Some(number(&path, line, m, s)?)
            });
        }
        summary.push(SummaryLine {
            controller: r[0].to_string(),
            status: r[1].to_string(),
            values,
        });
    }
    let mut series = Vec::new();
    for s in &summary {
        let path = dir.join(format!("timeseries-{}.csv", s.controller));
        series.push(read_series(&path, &s.controller)?);
    }
    Ok(RunDir {
        label: label_of(dir),
        dir: dir.to_path_buf(),
        metrics,
        summary,
        series,
    })
}

/// Reads every folder and makes the labels unique: runs of one scenario are labelled by
/// their folder names when those differ, else `#2`, `#3`, ... is appended. Errors: as
/// [`read_run`].
pub fn read_runs(dirs: &[PathBuf]) -> Result<Vec<RunDir>, CompareError> {
    let mut runs: Vec<RunDir> = dirs.iter().map(|d| read_run(d)).collect::<Result<_, _>>()?;
    let folder = |r: &RunDir| r.dir.file_name().map(|n| n.to_string_lossy().into_owned());
    let unique = |labels: &[Option<String>]| {
        labels.iter().all(Option::is_some)
            && (1..labels.len()).all(|i| !labels[..i].contains(&labels[i]))
    };
    let names: Vec<Option<String>> = runs.iter().map(folder).collect();
    let clash = (1..runs.len()).any(|i| runs[..i].iter().any(|r| r.label == runs[i].label));
    if clash && unique(&names) {
        for (r, n) in runs.iter_mut().zip(names) {
            r.label = n.unwrap_or_default();
        }
    }
    for i in 1..runs.len() {
        let base = runs[i].label.clone();
        let mut n = 1;
        while runs[..i].iter().any(|r| r.label == runs[i].label) {
            n += 1;
            runs[i].label = format!("{base}#{n}");
        }
    }
    Ok(runs)
}

/// One row of the comparison: a controller's metric in every run.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRow {
    /// Controller id.
    pub controller: String,
    /// Metric column (`status` for the status row).
    pub metric: String,
    /// The value in each run (`None`: undefined, or the run lacks the controller).
    pub values: Vec<Option<f64>>,
    /// The status text in each run (the `status` row only).
    pub texts: Vec<String>,
}

impl CompareRow {
    /// `value / first value` of each later run.
    pub fn ratios(&self) -> Vec<Option<f64>> {
        let first = self.values.first().copied().flatten();
        self.values
            .iter()
            .skip(1)
            .map(|v| match (first, *v) {
                (Some(a), Some(b)) if a != 0.0 => Some(b / a),
                _ => None,
            })
            .collect()
    }
}

/// The rows of the comparison: for every controller (in the order they first appear), its
/// status, then every metric column (in the order they first appear).
pub fn compare_rows(runs: &[RunDir]) -> Vec<CompareRow> {
    let mut controllers: Vec<&str> = Vec::new();
    let mut metrics: Vec<&str> = Vec::new();
    for r in runs {
        for s in &r.summary {
            if !controllers.contains(&s.controller.as_str()) {
                controllers.push(&s.controller);
            }
        }
        for m in &r.metrics {
            if !metrics.contains(&m.as_str()) {
                metrics.push(m);
            }
        }
    }
    let line = |r: &RunDir, c: &str| r.summary.iter().find(|s| s.controller == c).cloned();
    let mut out = Vec::new();
    for c in controllers {
        out.push(CompareRow {
            controller: c.to_string(),
            metric: "status".into(),
            values: vec![None; runs.len()],
            texts: runs
                .iter()
                .map(|r| line(r, c).map_or("-".into(), |l| l.status))
                .collect(),
        });
        for m in &metrics {
            let values = runs
                .iter()
                .map(|r| {
                    let l = line(r, c)?;
                    let j = r.metrics.iter().position(|x| x == m)?;
                    l.values[j]
                })
                .collect();
            out.push(CompareRow {
                controller: c.to_string(),
                metric: m.to_string(),
                values,
                texts: Vec::new(),
            });
        }
    }
    out
}

fn clean_label(s: &str) -> String {
    s.replace([',', '"', '\n', '\r', '|'], "_")
}

/// The text of `compare.csv`: `controller,metric,<label 1>,...,<label n>,<label 2>/<label
/// 1>,...`; the status row holds the status texts and no ratios.
///
/// # Errors
/// A non-finite value (never written as `NaN`).
pub fn compare_csv(runs: &[RunDir], rows: &[CompareRow]) -> Result<String, OutputError> {
    let labels: Vec<String> = runs.iter().map(|r| clean_label(&r.label)).collect();
    let header = ["controller".to_string(), "metric".to_string()]
        .into_iter()
        .chain(labels.iter().cloned())
        .chain(labels.iter().skip(1).map(|l| format!("{l}/{}", labels[0])));
    let mut t = CsvTable::new("compare.csv", header);
    for r in rows {
        t.text(&r.controller);
        t.text(&r.metric);
        if r.metric == "status" {
            for s in &r.texts {
                t.quoted(s);
            }
            for _ in 1..runs.len() {
                t.empty();
            }
        } else {
            for v in &r.values {
                t.optional(*v)?;
            }
            for v in r.ratios() {
                t.optional(v)?;
            }
        }
        t.end_row()?;
    }
    Ok(t.into_text())
}

/// A value as the tables show it: percentages (`nrms_percent_*`, `peak_percent_*`, J2-J9)
/// with two decimals, J1 in ms with one, everything else in four significant digits.
fn cell(metric: &str, v: Option<f64>) -> String {
    let percent = metric.contains("percent")
        || (metric.len() == 2 && metric.starts_with('j') && metric != "j1");
    v.map_or("-".into(), |v| {
        if percent {
            format!("{v:.2} %")
        } else if metric == "j1_ms" {
            format!("{v:.1} ms")
        } else {
            format!("{v:.4e}")
        }
    })
}

fn ratio_cell(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.3}"))
}

/// The comparison as cells: header, then one line per row.
fn cells(runs: &[RunDir], rows: &[CompareRow]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut h = vec!["controller".to_string(), "metric".to_string()];
    h.extend(runs.iter().map(|r| r.label.clone()));
    h.extend(
        runs.iter()
            .skip(1)
            .map(|r| format!("{} / {}", r.label, runs[0].label)),
    );
    let body = rows
        .iter()
        .map(|r| {
            let mut c = vec![r.controller.clone(), r.metric.clone()];
            if r.metric == "status" {
                c.extend(r.texts.iter().cloned());
                c.extend((1..runs.len()).map(|_| String::new()));
            } else {
                c.extend(r.values.iter().map(|v| cell(&r.metric, *v)));
                c.extend(r.ratios().into_iter().map(ratio_cell));
            }
            c
        })
        .collect();
    (h, body)
}

/// The comparison as a fixed-width text table.
pub fn compare_text(runs: &[RunDir], rows: &[CompareRow]) -> String {
    let (h, body) = cells(runs, rows);
    let mut width: Vec<usize> = h.iter().map(|s| s.chars().count()).collect();
    for r in &body {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut out = String::new();
    for line in std::iter::once(&h).chain(&body) {
        let mut l = String::new();
        for (k, c) in line.iter().enumerate() {
            let pad = width[k].saturating_sub(c.chars().count());
            if k < 2 {
                l.push_str(&format!("{c}{}  ", " ".repeat(pad)));
            } else {
                l.push_str(&format!("{}{c}  ", " ".repeat(pad)));
            }
        }
        out.push_str(l.trim_end());
        out.push('\n');
    }
    out
}

/// `compare.md`: the runs, the table and the figures (embedded by relative links).
pub fn compare_markdown(runs: &[RunDir], rows: &[CompareRow], figures: &[NamedFigure]) -> String {
    let (h, body) = cells(runs, rows);
    let esc = |s: &str| s.replace('|', "\\|");
    let mut out = String::from("# Comparison of DSS runs\n\n");
    for (i, r) in runs.iter().enumerate() {
        out.push_str(&format!("{}. `{}`: {}\n", i + 1, r.label, r.dir.display()));
    }
    out.push_str(&format!(
        "\nRatios are to the first run, `{}`.\n\n",
        runs.first().map_or("", |r| r.label.as_str())
    ));
    out.push_str(&format!(
        "| {} |\n|{}\n",
        h.iter().map(|s| esc(s)).collect::<Vec<_>>().join(" | "),
        h.iter()
            .enumerate()
            .map(|(k, _)| if k < 2 { "---|" } else { "---:|" })
            .collect::<String>()
    ));
    for r in &body {
        out.push_str(&format!(
            "| {} |\n",
            r.iter().map(|s| esc(s)).collect::<Vec<_>>().join(" | ")
        ));
    }
    for f in figures {
        let title = super::text::plain(&f.figure.title);
        out.push_str(&format!(
            "\n## {}\n\n{}\n\n![{}]({}.png)\n\n[SVG]({}.svg)\n",
            title,
            f.caption,
            title.replace(['[', ']'], ""),
            f.stem,
            f.stem
        ));
    }
    out
}
