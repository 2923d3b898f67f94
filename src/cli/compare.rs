//! `dss-nn compare DIR DIR...`: the summaries of run folders side by side with the ratios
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
pub fn cmd_compare(dirs: &[PathBuf], out: Option<PathBuf>, quiet: bool, plots: bool) -> Result<()> {
    if dirs.len() < 2 {
        bail!("compare needs at least two run folders, got {}", dirs.len());
    }
    let runs = plot::read_runs(dirs).context("reading the run folders")?;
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
