//! `dss-nn run`: the closed-loop DSS test of a scenario, one run per listed controller.
//!
//! Writes, into the output directory, every file atomically: `timeseries-<id>.csv`,
//! `summary.csv`, the plots of [`dss_nn::plot::run_figures`] as PNG and SVG
//! (unless `--no-plots`), `report.md`, `scenario.resolved.toml`, `run.json` and the
//! folder's `manifest.txt` ([`super::outputs`]). A progress bar per controller is drawn on stderr
//! when it is a terminal and `--quiet` is not given.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use dss_nn::io::manifest::OutputFiles;
use dss_nn::plot;
use dss_nn::scenario::Scenario;
use dss_nn::scenario::overrides::Override;
use dss_nn::signal::Chirp;
use dss_nn::sim::Setup;
use dss_nn::sim::files;
use dss_nn::sim::{RunObserver, run_controller};

use super::outputs;

/// `--set key.path=value` (repeatable) and `--controllers a,b` of `run`, `design` and
/// `sweep`: overrides of the scenario's keys, applied before it is parsed
/// ([`dss_nn::scenario::overrides`]).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct OverrideArgs {
    /// Override a key of the scenario, e.g. `--set design.lqr_r=1e-5` or
    /// `--set truth.actuator.gain[1]=40` (repeatable; later ones win; the same key paths and
    /// checks as the TOML file).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Run only these controllers (comma-separated ids), instead of the scenario's list.
    #[arg(long, value_delimiter = ',', value_name = "IDS")]
    pub controllers: Vec<String>,
}

/// The overrides of this invocation (set once by `main`, read by [`load`]).
static OVERRIDES: std::sync::OnceLock<Vec<Override>> = std::sync::OnceLock::new();

/// Parses and records the overrides of this invocation for [`load`].
///
/// # Errors
/// A malformed `--set` (no `=`, empty key).
pub fn set_overrides(args: OverrideArgs) -> Result<()> {
    let mut v = args
        .set
        .iter()
        .map(|s| Override::parse(s).map_err(anyhow::Error::msg))
        .collect::<Result<Vec<_>>>()?;
    if !args.controllers.is_empty() {
        v.push(Override::controllers(&args.controllers));
    }
    let _ = OVERRIDES.set(v);
    Ok(())
}

/// Loads and validates a scenario (with this invocation's `--set` / `--controllers`) and
/// designs its controller.
pub fn load(path: &Path) -> Result<(Scenario, Setup)> {
    let sc = Scenario::load_with(path, OVERRIDES.get().map_or(&[], Vec::as_slice))?;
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

/// The fault-injection hook of the tests: with `DSS_NN_FAULT_DISK_FULL_AFTER=<bytes>` in
/// the environment the time series are written to a disk that fills up after that many
/// bytes of each file ([`dss_nn::io::atomic::full_disk_after`], `ENOSPC`), to test what a
/// full disk leaves behind without a small file system.
fn fault_sink() -> Result<Option<dss_nn::io::atomic::SinkFactory>> {
    const VAR: &str = "DSS_NN_FAULT_DISK_FULL_AFTER";
    let Some(v) = std::env::var_os(VAR) else {
        return Ok(None);
    };
    let n: u64 = v
        .to_str()
        .and_then(|v| v.trim().parse().ok())
        .with_context(|| format!("{VAR}={v:?}: expected a number of bytes"))?;
    Ok(Some(dss_nn::io::atomic::full_disk_after(n)))
}

/// Options of `dss-nn run`.
pub struct RunArgs {
    /// Output directory (default `output.dir`, else `out/<name>`).
    pub out: Option<PathBuf>,
    /// No progress bars, no summary.
    pub quiet: bool,
    /// Write the PNG/SVG plots.
    pub plots: bool,
    /// Refuse the scenario's warnings.
    pub strict: bool,
}

/// Runs every controller of the scenario and writes the CSVs, the plots (if `plots`),
/// `report.md`, `scenario.resolved.toml` and `run.json`, each atomically, under the folder's
/// manifest (stale files of an earlier run removed once the new ones are in place).
pub fn cmd_run(path: &Path, args: RunArgs) -> Result<()> {
    let RunArgs {
        out,
        quiet,
        plots,
        strict,
    } = args;
    let (sc, setup) = load(path)?;
    let signal = setup
        .signal()
        .with_context(|| format!("{}", path.display()))?;
    let dir = out.unwrap_or_else(|| sc.output_dir());
    // a road file sets the duration: the limits once more, before anything runs, and the
    // output against the free space of the folder's file system
    let estimate = dss_nn::scenario::limits::check_run_duration(&sc, signal.duration())
        .with_context(|| format!("{}", path.display()))?;
    outputs::check_disk_and_note(&estimate, &sc, path, &dir)?;
    outputs::check_warnings(&sc, path, signal.as_ref(), strict)?;
    // Fail early on a truth that does not fit the plant, before any run starts.
    setup
        .truth()
        .with_context(|| format!("{}", path.display()))?;
    let ts = sc.sample_time;
    let progress = show_progress(quiet);
    let mut texts = Vec::new();
    let mut rows = Vec::new();
    let mut results = Vec::new();
    // The time series stream into the folder while the controllers run (bounded memory):
    // the manifest first, then one temporary file per controller, committed only once every
    // run has finished (an error or Ctrl-C removes them all and writes nothing).
    let series: Vec<String> = sc
        .controllers
        .iter()
        .map(|c| format!("timeseries-{}.csv", c.id()))
        .collect();
    let sink = fault_sink()?;
    let mut manifest = OutputFiles::begin(&dir, series.iter().cloned())?;
    let dims = setup.closed_loop().channels();
    let streams = match sc
        .controllers
        .iter()
        .map(|&c| files::TimeseriesStream::create_with(&dir, c, ts, dims, sink.as_ref()))
        .collect::<Result<Vec<_>, _>>()
    {
        Ok(s) => s,
        Err(e) => {
            manifest.abandon();
            return Err(e.into());
        }
    };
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
    type Done = (dss_nn::sim::RunResult, dss_nn::io::table::CsvStream);
    let runs: Vec<Result<Done>> = sc
        .controllers
        .par_iter()
        .zip(bars.par_iter())
        .zip(streams.into_par_iter())
        .map(|((&c, bar), mut stream)| {
            let mut truth = setup
                .truth()
                .with_context(|| format!("{}", path.display()))?;
            let mut obs = (BarObserver(bar.clone()), &mut stream);
            let r = run_controller(&setup, c, truth.as_mut(), signal.as_ref(), &mut obs);
            obs.0.0.finish();
            // a file error stops the run: report it rather than the stop
            let file = stream
                .finish()
                .with_context(|| format!("writing the time series of {}", c.id()))?;
            let r = r.with_context(|| format!("running {}", c.id()))?;
            Ok((r, file))
        })
        .collect();
    // a failed or interrupted run: the temporary files are gone with the streams, and the
    // folder is left as it was
    if runs.iter().any(Result::is_err) {
        manifest.abandon();
        return Err(runs.into_iter().find_map(Result::err).expect("an error"));
    }
    let mut done = Vec::new();
    for (r, &c) in runs.into_iter().zip(&sc.controllers) {
        let (r, mut file) = r?;
        // every byte on the disk before any file is in place (a full disk fails here)
        if let Err(e) = file.sync() {
            manifest.abandon();
            return Err(e).with_context(|| format!("writing the time series of {}", c.id()));
        }
        if let dss_nn::sim::RunStatus::Diverged { .. } = &r.status {
            eprintln!("warning: {}: {}", c.id(), r.status);
        }
        rows.push(files::summarize(&r)?);
        results.push(r);
        done.push(file);
    }
    let mut written = Vec::new();
    for (file, name) in done.into_iter().zip(&series) {
        check_interrupt(&dir, &written)?;
        file.commit()?;
        written.push(name.clone());
    }
    texts.push(("summary.csv".into(), files::summary_csv(&rows)?));

    let mut notes = Vec::new();
    let mut figs = Vec::new();
    if plots {
        let full_rate = results.iter().all(|r| r.trace.is_full_rate());
        let chirp = match sc.signal.spec().chirp() {
            Some(_) if !full_rate => {
                notes.push(format!(
                    "No error-vs-frequency plot: its sliding windows need every sample, and the \
                     figures of this run keep at most limits.trace_rows = {} rows per controller \
                     (the time-series CSVs have every sample; the other figures show the \
                     envelope of every sample).",
                    sc.limits.trace_rows
                ));
                None
            }
            Some(c) => Some(Chirp::new(c).context("signal")?),
            None => {
                notes.push(
                    "No error-vs-frequency plot: the excitation is not a chirp, so it has no \
                     instantaneous frequency."
                        .to_string(),
                );
                None
            }
        };
        figs = plot::run_figures(&results, ts, chirp.as_ref(), sc.signal.quantity());
        notes.extend(plot::spectrum_note(&results));
    } else {
        notes.push("Plots were not written (--no-plots).".to_string());
    }
    let data: Vec<String> = series
        .iter()
        .chain(texts.iter().map(|(n, _)| n))
        .cloned()
        .collect();
    let test = dss_nn::scenario::describe::test_lines(&sc, signal.duration());
    let control = plot::control_unit(sc.plant);
    let head = plot::ReportHead {
        name: &sc.name,
        description: &sc.description,
        test: &test,
        control,
    };
    let md = plot::run_report(&head, &rows, &figs, &data, &notes);
    // written last: the report, and what made the run
    let last: Vec<(String, String)> = vec![
        ("report.md".into(), md),
        (outputs::RESOLVED.into(), outputs::resolved_text(&sc)?),
        (
            outputs::RUN_JSON.into(),
            outputs::run_json("run", Some((path, &sc)))?,
        ),
    ];
    let names = texts.iter().chain(&last).map(|(n, _)| n.clone()).chain(
        figs.iter()
            .flat_map(|f| [format!("{}.png", f.stem), format!("{}.svg", f.stem)]),
    );
    manifest.add(names)?;
    for (name, text) in &texts {
        check_interrupt(&dir, &written)?;
        files::write_file(&dir, name, text)?;
        written.push(name.clone());
    }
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
    for (name, text) in &last {
        check_interrupt(&dir, &written)?;
        files::write_file(&dir, name, text)?;
        written.push(name.clone());
    }
    manifest.finish()?;

    if !quiet {
        println!("scenario {} -> {}", sc.name, dir.display());
        print!("{}", plot::summary_text(&rows, control));
    }
    Ok(())
}
