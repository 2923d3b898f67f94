//! `dss-nn run`: the closed-loop DSS test of a scenario, one run per listed controller.
//!
//! Writes, into the output directory, every file atomically: `timeseries-<id>.csv`,
//! `summary.csv`, the plots of [`dss_nn::plot::figures::run_figures`] as PNG and SVG
//! (unless `--no-plots`) and `report.md`. A progress bar per controller is drawn on stderr
//! when it is a terminal and `--quiet` is not given.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use dss_nn::plot::{figures, report};
use dss_nn::scenario::Scenario;
use dss_nn::signal::{Chirp, SignalConfig};
use dss_nn::sim::files;
use dss_nn::sim::run::{RunObserver, run_controller};
use dss_nn::sim::setup::Setup;

/// Loads and validates a scenario and designs its controller.
pub fn load(path: &Path) -> Result<(Scenario, Setup)> {
    let sc = Scenario::load(path)?;
    let setup = Setup::new(&sc).with_context(|| format!("designing {}", path.display()))?;
    Ok((sc, setup))
}

/// Whether progress bars are drawn: not `--quiet` and stderr is a terminal.
pub fn show_progress(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// A progress bar (or a hidden one) with the style of this binary.
pub fn progress_bar(visible: bool, prefix: &str, unit: &str) -> ProgressBar {
    if !visible {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    let template = format!(
        "{{prefix:>20}} [{{bar:36.cyan/blue}}] {{pos:>6}}/{{len}} {unit} {{elapsed_precise}} eta {{eta}}"
    );
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(prefix.to_string());
    bar
}

/// Drives a progress bar from [`RunObserver::progress`].
struct BarObserver(ProgressBar);

impl RunObserver for BarObserver {
    fn progress(&mut self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
    fn should_stop(&self) -> bool {
        super::interrupt::requested()
    }
}

/// Stops between two files when Ctrl-C arrived, saying what was completed.
fn check_interrupt(dir: &Path, written: &[String]) -> Result<()> {
    if super::interrupt::requested() {
        anyhow::bail!(
            "interrupted: {} complete file(s) written to {} ({}); nothing else was touched",
            written.len(),
            dir.display(),
            if written.is_empty() {
                "none".to_string()
            } else {
                written.join(", ")
            }
        );
    }
    Ok(())
}

/// Runs every controller of the scenario and writes the CSVs, the plots (if `plots`) and
/// `report.md`, each atomically.
pub fn cmd_run(path: &Path, out: Option<PathBuf>, quiet: bool, plots: bool) -> Result<()> {
    let (sc, setup) = load(path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let signal = setup
        .signal(base)
        .with_context(|| format!("{}", path.display()))?;
    // Fail early on a truth that does not fit the plant, before any run starts.
    setup
        .truth()
        .with_context(|| format!("{}", path.display()))?;
    let ts = sc.sample_time;
    let progress = show_progress(quiet);
    let mut texts = Vec::new();
    let mut rows = Vec::new();
    let mut results = Vec::new();
    // The controllers run in parallel, each on its own copy of the same truth (same seed):
    // the runs are independent, so the results are those of sequential runs, bit for bit.
    let multi = indicatif::MultiProgress::new();
    if !progress {
        multi.set_draw_target(ProgressDrawTarget::hidden());
    }
    let bars: Vec<ProgressBar> = sc
        .controllers
        .iter()
        .map(|c| multi.add(progress_bar(progress, c.id(), "samples")))
        .collect();
    let runs: Vec<Result<dss_nn::sim::run::RunResult>> = sc
        .controllers
        .par_iter()
        .zip(bars.par_iter())
        .map(|(&c, bar)| {
            let mut truth = setup
                .truth()
                .with_context(|| format!("{}", path.display()))?;
            let mut obs = BarObserver(bar.clone());
            let r = run_controller(&setup, c, truth.as_mut(), signal.as_ref(), &mut obs)
                .with_context(|| format!("running {}", c.id()))?;
            obs.0.finish();
            Ok(r)
        })
        .collect();
    for (r, &c) in runs.into_iter().zip(&sc.controllers) {
        let r = r?;
        if let dss_nn::sim::run::RunStatus::Diverged { .. } = &r.status {
            eprintln!("warning: {}: {}", c.id(), r.status);
        }
        texts.push((
            format!("timeseries-{}.csv", c.id()),
            files::timeseries_csv(&r, ts)?,
        ));
        rows.push(files::summarize(&r, ts)?);
        results.push(r);
    }
    texts.push(("summary.csv".into(), files::summary_csv(&rows)?));
    let dir = out.unwrap_or_else(|| sc.output_dir());
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    for (name, text) in &texts {
        check_interrupt(&dir, &written)?;
        files::write_file(&dir, name, text)?;
        written.push(name.clone());
    }

    let mut notes = Vec::new();
    let mut figs = Vec::new();
    if plots {
        let chirp = match &sc.signal {
            SignalConfig::Chirp(c) => Some(Chirp::new(c).context("signal")?),
            _ => {
                notes.push(
                    "No error-vs-frequency plot: the excitation is not a chirp, so it has no \
                     instantaneous frequency."
                        .to_string(),
                );
                None
            }
        };
        figs = figures::run_figures(&results, ts, chirp.as_ref());
        let bar = progress_bar(progress, "plots", "figures");
        bar.set_length(figs.len() as u64);
        for f in &figs {
            check_interrupt(&dir, &written)?;
            f.figure
                .write(&dir, &f.stem)
                .with_context(|| format!("plot {}", f.stem))?;
            written.push(format!("{}.png/.svg", f.stem));
            bar.inc(1);
        }
        bar.finish_and_clear();
    } else {
        notes.push("Plots were not written (--no-plots).".to_string());
    }
    let data: Vec<String> = texts.iter().map(|(n, _)| n.clone()).collect();
    let md = report::run_report(&sc.name, &sc.description, &rows, &figs, &data, &notes);
    files::write_file(&dir, "report.md", &md)?;

    if !quiet {
        println!("scenario {} -> {}", sc.name, dir.display());
        print!("{}", report::summary_text(&rows));
    }
    Ok(())
}
