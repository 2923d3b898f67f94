//! `dss-nn run`: the closed-loop DSS test of a scenario, one run per listed controller.
//!
//! Writes, into the output directory, through the one write path ([`super::write`]):
//! `timeseries-<id>.csv` (streamed while the controllers run), `summary.csv`,
//! `adaptation-<id>.csv` of every adaptive row (its learned parameters, decimated), the plots
//! of [`dss_nn::plot::run_figures`] and [`dss_nn::plot::adaptation_figures`] as PNG and SVG
//! (unless `--no-plots`), `report.md`,
//! `scenario.resolved.toml`, `run.json` ([`super::provenance`]) and the folder's
//! `manifest.txt`, all committed together once every run finished. A progress bar per
//! controller is drawn on stderr when it is a terminal and `--quiet` is not given.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget};
use rayon::prelude::*;

use dss_nn::io::table::CsvStream;
use dss_nn::plot::NamedFigure;

use dss_nn::scenario::Scenario;
use dss_nn::signal::{Chirp, Excitation};
use dss_nn::sim::Setup;
use dss_nn::sim::SummaryRow;
use dss_nn::sim::files;
use dss_nn::sim::{ComponentRig, RunResult, RunStatus, run_with_parts};

use super::progress::{BarObserver, progress_bar, show_progress};
use super::provenance;
use super::scenario::{Overrides, check_length, check_warnings, load};
use super::write::{Outputs, check_room};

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
    /// Fail ([`RowsFailed`]) when any row stopped early, not only when every row did.
    pub fail_on_row_failure: bool,
}

/// Rows of a run or sweep that stopped early (diverged, or tripped a limit of the rig) or
/// could not be run: an error when every row did (the test produced nothing), or any with
/// `--fail-on-row-failure`. The files are written first; the binary exits with [`RowsFailed::EXIT_CODE`].
#[derive(Debug, thiserror::Error)]
#[error(
    "{failed} of {total} rows stopped early or failed (see the status column of {}); the files were written",
    summary.display()
)]
pub struct RowsFailed {
    /// Rows that stopped early.
    pub failed: usize,
    /// Rows of the run.
    pub total: usize,
    /// The run's `summary.csv`.
    pub summary: PathBuf,
}

impl RowsFailed {
    /// The exit code of a run whose rows failed (1 is an error before or while writing,
    /// 130 an interruption).
    pub const EXIT_CODE: u8 = 3;
}

/// Runs every controller of the scenario `path` (with `overrides`) and writes the CSVs, the
/// plots (if `plots`), `report.md`, `scenario.resolved.toml` and `run.json` as one commit
/// of the output folder (see [`super::write`]).
pub fn cmd_run(path: &Path, overrides: &Overrides, args: RunArgs) -> Result<()> {
    let (sc, setup) = load(path, overrides)?;
    run_and_write(path, &sc, &setup, None, args)
}

/// Draw `k` of a sweep as the rig of a run ([`run_and_write`]): the sampled scenario (its
/// truth, sensors and signal) and its component rig (the drawn specimen changes the numerical
/// substructure too), under the nominal design, exactly as the sweep runs the sample.
pub struct SweepDraw {
    /// The sample index.
    pub k: usize,
    /// The sampled scenario (without its `[sweep]`).
    pub scenario: Scenario,
    /// Its component rig (`None` for the other plants).
    pub parts: Option<ComponentRig>,
    /// What was drawn, for the report and the terminal.
    pub note: String,
}

/// Runs every controller of `sc` (designed as `setup`) on the scenario's rig, or on the rig
/// of a sweep's draw, and writes the run's folder as one commit (module docs).
pub fn run_and_write(
    path: &Path,
    sc: &Scenario,
    setup: &Setup,
    draw: Option<&SweepDraw>,
    args: RunArgs,
) -> Result<()> {
    let RunArgs {
        out,
        quiet,
        plots,
        strict,
        fail_on_row_failure,
    } = args;
    let rig = Rig {
        scenario: draw.map_or(sc, |d| &d.scenario),
        parts: match draw {
            Some(d) => d.parts.as_ref(),
            None => setup.components(),
        },
    };
    let signal = match draw {
        None => setup.signal(),
        Some(d) => dss_nn::signal::build_signal(&d.scenario.signal, sc.base_dir())
            .map_err(dss_nn::sim::SetupError::Signal),
    }
    .with_context(|| format!("{}", path.display()))?;
    let dir = match out {
        Some(dir) => dir,
        None => run_folder(sc)?,
    };
    // a road file sets the duration: the limits once more, before anything runs, and the
    // output against the free space of the folder's file system
    // a record in ms is said before the size limits it trips; the warnings that sample the
    // whole excitation after them (a road file of 1e9 s is refused, not sampled)
    check_length(sc, path, signal.as_ref(), strict)?;
    let estimate = dss_nn::scenario::limits::check_run_duration(sc, signal.duration())
        .with_context(|| format!("{}", path.display()))?;
    check_room(&estimate, sc, path, &dir)?;
    check_warnings(sc, path, signal.as_ref(), strict)?;
    // Fail early on a truth that does not fit the plant, before any run starts.
    setup
        .truth_of(rig.scenario)
        .with_context(|| format!("{}", path.display()))?;
    let mut out = Outputs::open(&dir)?;
    let (results, series) = simulate(path, sc, setup, &rig, signal.as_ref(), &out, quiet)?;
    // every byte of every time series on the disk before any file is in place (a full
    // disk fails here and leaves the folder as it was)
    for (file, &c) in series.into_iter().zip(&sc.controllers) {
        let writer = file
            .into_writer()
            .with_context(|| format!("writing the time series of {}", c.id()))?;
        out.stage(writer)
            .with_context(|| format!("writing the time series of {}", c.id()))?;
    }
    let mut rows = Vec::new();
    for (r, &c) in results.iter().zip(&sc.controllers) {
        if r.status != RunStatus::Completed {
            eprintln!("warning: {}: {}", c.id(), r.status);
        }
        rows.push(files::summarize(r)?);
    }
    out.put("summary.csv", files::summary_csv(&rows)?)?;
    let mut adaptation = Vec::new();
    for r in &results {
        if let Some((name, text)) = files::adaptation_csv(r)? {
            out.put(&name, text)?;
            adaptation.push(name);
        }
    }
    let (figs, mut notes) = if plots {
        run_figures(sc, &results)?
    } else {
        (
            Vec::new(),
            vec!["Plots were not written (--no-plots).".to_string()],
        )
    };
    let bar = progress_bar(show_progress(quiet), "plots", "figures");
    bar.set_length(figs.len() as u64);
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
        bar.inc(1);
    }
    bar.finish_and_clear();
    let control = dss_nn::plot::control_unit(sc.plant);
    if let Some(d) = draw {
        notes.insert(0, d.note.clone());
    }
    let md = run_report(sc, signal.duration(), &rows, &figs, &adaptation, &notes);
    out.put("report.md", md)?;
    out.put(provenance::RESOLVED, provenance::resolved_text(sc)?)?;
    out.put(
        provenance::RUN_JSON,
        provenance::run_json(
            if draw.is_some() {
                "sweep --sample"
            } else {
                "run"
            },
            Some((path, sc)),
        )?,
    )?;
    out.commit()?;

    if !quiet {
        println!("scenario {} -> {}", sc.name, dir.display());
        if let Some(d) = draw {
            println!("{}", d.note);
        }
        print!("{}", dss_nn::plot::summary_text(&rows, control));
    }
    let failed = rows.iter().filter(|r| !r.completed()).count();
    if failed > 0 && (failed == rows.len() || fail_on_row_failure) {
        return Err(RowsFailed {
            failed,
            total: rows.len(),
            summary: dir.join("summary.csv"),
        }
        .into());
    }
    Ok(())
}

/// The folder of a run without `--out`: the scenario's output folder, unless it holds the
/// run of another resolved scenario (another `--set`, other controllers): then
/// `<folder>-<8 hex digits of the FNV-1a hash of the resolved scenario>`, said on stderr,
/// so that no run silently replaces another. A folder without a resolved scenario, or with
/// this one, is written as it is (a rerun replaces its own results).
fn run_folder(sc: &Scenario) -> Result<PathBuf> {
    let dir = sc.output_dir();
    let Ok(existing) = std::fs::read_to_string(dir.join(provenance::RESOLVED)) else {
        return Ok(dir);
    };
    let resolved = provenance::resolved_text(sc)?;
    if existing == resolved {
        return Ok(dir);
    }
    let hash = dss_nn::io::fnv1a64(resolved.as_bytes());
    let mut name = dir.file_name().unwrap_or_default().to_os_string();
    name.push(format!("-{:08x}", hash >> 32));
    let other = dir.with_file_name(name);
    // on stderr even with --quiet, as the warnings: where the results went
    eprintln!(
        "note: {} holds a run of another scenario (its {} differs): this run goes to {} \
         (--out chooses the folder)",
        dir.display(),
        provenance::RESOLVED,
        other.display()
    );
    Ok(other)
}

/// Every controller of the scenario on its own copy of the same truth (same seed), in
/// parallel: the runs are independent, so the results are those of sequential runs, bit
/// for bit. The time series stream into temporary files of the folder as the samples come
/// (bounded memory); an error or Ctrl-C in any run removes them all.
/// The rig the controllers run on: the scenario's own, or a sweep draw's.
struct Rig<'a> {
    /// The scenario whose truth, sensors and signal the rig has.
    scenario: &'a Scenario,
    /// Its component parts (numerical substructure, reference structure).
    parts: Option<&'a ComponentRig>,
}

fn simulate(
    path: &Path,
    sc: &Scenario,
    setup: &Setup,
    rig: &Rig<'_>,
    signal: &dyn Excitation,
    out: &Outputs,
    quiet: bool,
) -> Result<(Vec<RunResult>, Vec<CsvStream>)> {
    let dims = setup.closed_loop().channels();
    let streams = sc
        .controllers
        .iter()
        .map(|&c| {
            files::TimeseriesStream::create_with(out.dir(), c, sc.sample_time, dims, out.sink())
        })
        .collect::<Result<Vec<_>, _>>()?;
    let progress = show_progress(quiet);
    let multi = indicatif::MultiProgress::new();
    if !progress {
        multi.set_draw_target(ProgressDrawTarget::hidden());
    }
    let bars: Vec<ProgressBar> = sc
        .controllers
        .iter()
        .map(|c| multi.add(progress_bar(progress, c.id(), "samples")))
        .collect();
    let runs: Vec<Result<(RunResult, CsvStream)>> = sc
        .controllers
        .par_iter()
        .zip(bars.par_iter())
        .zip(streams.into_par_iter())
        .map(|((&c, bar), mut stream)| {
            let mut truth = setup
                .truth_of(rig.scenario)
                .with_context(|| format!("{}", path.display()))?;
            let mut obs = (BarObserver(bar.clone()), &mut stream);
            let r = run_with_parts(setup, rig.parts, c, truth.as_mut(), signal, &mut obs);
            obs.0.0.finish();
            // a file error stops the run: report it rather than the stop
            let file = stream
                .finish()
                .with_context(|| format!("writing the time series of {}", c.id()))?;
            let r = r.with_context(|| format!("running {}", c.id()))?;
            Ok((r, file))
        })
        .collect();
    // the first error; the other runs' temporary files go with their streams
    let mut results = Vec::new();
    let mut series = Vec::new();
    for r in runs {
        let (r, file) = r?;
        results.push(r);
        series.push(file);
    }
    Ok((results, series))
}

/// The figures of a run and the notes on those it leaves out.
fn run_figures(sc: &Scenario, results: &[RunResult]) -> Result<(Vec<NamedFigure>, Vec<String>)> {
    let mut notes = Vec::new();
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
    let figs = dss_nn::plot::run_figures(
        results,
        sc.sample_time,
        chirp.as_ref(),
        sc.signal.quantity(),
    );
    notes.extend(dss_nn::plot::spectrum_note(results));
    let mut figs = figs;
    figs.extend(dss_nn::plot::adaptation_figures(results));
    Ok((figs, notes))
}

/// The text of `report.md`: the test, the summary table, the figures, the data files (the
/// time series, `summary.csv`, then the `adaptation` files).
fn run_report(
    sc: &Scenario,
    duration: f64,
    rows: &[SummaryRow],
    figs: &[NamedFigure],
    adaptation: &[String],
    notes: &[String],
) -> String {
    let data: Vec<String> = sc
        .controllers
        .iter()
        .map(|c| format!("timeseries-{}.csv", c.id()))
        .chain(std::iter::once("summary.csv".to_string()))
        .chain(adaptation.iter().cloned())
        .collect();
    let test = dss_nn::scenario::describe::test_lines(sc, duration);
    let head = dss_nn::plot::ReportHead {
        name: &sc.name,
        description: &sc.description,
        test: &test,
        control: dss_nn::plot::control_unit(sc.plant),
    };
    dss_nn::plot::run_report(&head, rows, figs, &data, notes)
}
