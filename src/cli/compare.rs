//! `dss-nn compare DIR DIR...`: the summaries of run folders side by side with the ratios
//! to the first (on stdout and in `compare.md`, `compare.csv`) and overlays of their DSS
//! errors and running ISE (`compare-dss-error-y<i>`, `compare-ise`, PNG and SVG), written
//! into the output folder under its manifest ([`super::outputs`]).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use dss_nn::plot;

use super::outputs;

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
    let mut texts: Vec<(String, Vec<u8>)> = vec![
        (
            "compare.csv".into(),
            plot::compare_csv(&runs, &rows)?.into_bytes(),
        ),
        (
            "compare.md".into(),
            plot::compare_markdown(&runs, &rows, &figs).into_bytes(),
        ),
    ];
    for f in &figs {
        texts.push((
            format!("{}.png", f.stem),
            f.figure
                .render_png()
                .with_context(|| format!("plot {}", f.stem))?,
        ));
        texts.push((
            format!("{}.svg", f.stem),
            f.figure
                .render_svg()
                .with_context(|| format!("plot {}", f.stem))?
                .into_bytes(),
        ));
    }
    texts.push((
        outputs::RUN_JSON.into(),
        outputs::run_json("compare", None)?.into_bytes(),
    ));
    outputs::write_all(&dir, &texts, |written| {
        if super::interrupt::requested() {
            bail!(
                "interrupted: {} complete file(s) written to {}",
                written.len(),
                dir.display()
            );
        }
        Ok(())
    })?;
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
