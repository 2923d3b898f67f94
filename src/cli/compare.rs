//! `dss-nn compare DIR[=LABEL] DIR[=LABEL]... [--label a,b,...]`: the summaries of run folders side by side with the ratios
//! to the first (on stdout and in `compare.md`, `compare.csv`) and overlays of their DSS
//! errors and running ISE (`compare-dss-error-y<i>`, `compare-ise`, PNG and SVG), written
//! into the output folder through the one write path ([`super::write`]). Each run folder is
//! settled before it is read (a commit a killed command left there completed,
//! [`dss_nn::plot::read_run`]).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use dss_nn::plot;

use super::provenance;
use super::write::Outputs;

/// Compares the run folders `dirs` (at least two) and writes the comparison into `out`
/// (default `out/compare`).
pub fn cmd_compare(
    args: &[PathBuf],
    labels: &[String],
    out: Option<PathBuf>,
    quiet: bool,
    plots: bool,
) -> Result<()> {
    if args.len() < 2 {
        bail!("compare needs at least two run folders, got {}", args.len());
    }
    let (dirs, named) = split_labels(args);
    let mut runs = plot::read_runs(&dirs).context("reading the run folders")?;
    if !labels.is_empty() && labels.len() != runs.len() {
        bail!(
            "--label: {} labels for {} run folders (give one per folder, in order)",
            labels.len(),
            runs.len()
        );
    }
    for (i, r) in runs.iter_mut().enumerate() {
        if let Some(l) = labels.get(i).or(named[i].as_ref()) {
            r.label = l.trim().to_string();
        }
    }
    for (i, r) in runs.iter().enumerate() {
        if r.label.is_empty() {
            bail!("the label of {} is empty", r.dir.display());
        }
        if runs[..i].iter().any(|o| o.label == r.label) {
            bail!(
                "the label `{}` names two run folders ({} and {}): labels must differ",
                r.label,
                runs[..i]
                    .iter()
                    .find(|o| o.label == r.label)
                    .map_or(String::new(), |o| o.dir.display().to_string()),
                r.dir.display()
            );
        }
    }
    let rows = plot::compare_rows(&runs);
    let figs = if plots {
        plot::compare_figures(&runs)
    } else {
        Vec::new()
    };
    let dir = out.unwrap_or_else(|| Path::new("out").join("compare"));
    let mut out = Outputs::open(&dir)?;
    out.put("compare.csv", plot::compare_csv(&runs, &rows)?)?;
    out.put("compare.md", plot::compare_markdown(&runs, &rows, &figs))?;
    for f in &figs {
        let what = || format!("plot {}", f.stem);
        out.put(
            &format!("{}.png", f.stem),
            f.figure.render_png().with_context(what)?,
        )?;
        out.put(
            &format!("{}.svg", f.stem),
            f.figure.render_svg().with_context(what)?,
        )?;
    }
    out.put(provenance::RUN_JSON, provenance::run_json("compare", None)?)?;
    out.commit()?;
    if !quiet {
        println!(
            "{} runs compared -> {} (ratios to `{}`)",
            runs.len(),
            dir.display(),
            runs[0].label
        );
        print!("{}", plot::compare_text(&runs, &rows));
    }
    Ok(())
}

/// `DIR=LABEL` arguments: the folder and its label. An argument that is an existing path is
/// a folder even when it holds `=`; otherwise it splits at its last `=`.
fn split_labels(args: &[PathBuf]) -> (Vec<PathBuf>, Vec<Option<String>>) {
    args.iter()
        .map(|a| {
            let text = a.to_string_lossy();
            match text.rsplit_once('=') {
                Some((dir, label)) if !a.exists() && !dir.is_empty() => {
                    (PathBuf::from(dir), Some(label.to_string()))
                }
                _ => (a.clone(), None),
            }
        })
        .unzip()
}
