//! `dss-nn sweep`: a robustness sweep, or one shard of it; `--resume` after an
//! interruption. Its files go through the one write path ([`super::write`]) in the folder
//! it locked when it began (its finished samples are kept there meanwhile). See
//! `docs/sweeps.md`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use dss_nn::io::lock::FolderLock;
use dss_nn::sweep::{
    Manifest, Partial, PlotFiles, Shard, SweepTable, empty_table, run_samples_until, write_dir,
};

use super::progress::samples_bar;
use super::provenance;
use super::scenario::{Overrides, check_length, check_warnings, load};
use super::write::{Outputs, check_room};

/// Options of `dss-nn sweep`.
pub struct SweepArgs {
    /// Scenario file with a `[sweep]` section.
    pub scenario: PathBuf,
    /// Output directory (default `<output dir of the scenario>/sweep`).
    pub out: Option<PathBuf>,
    /// Overrides `sweep.samples`.
    pub samples: Option<usize>,
    /// `i/n`: run only the samples `k` with `k mod n = i - 1`.
    pub shard: Option<String>,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// No progress bar and no table.
    pub quiet: bool,
    /// Run only the samples without a complete result in the output folder.
    pub resume: bool,
    /// Refuse the nominal scenario's warnings.
    pub strict: bool,
    /// Run only draw `k`, as a run: its time series, summary and figures.
    pub sample: Option<usize>,
    /// With `sample`: write the PNG/SVG plots.
    pub plots: bool,
    /// Fail ([`super::run::RowsFailed`]) when any row is not `ok`, not only when every row
    /// is not.
    pub fail_on_row_failure: bool,
}

/// The sweep's table on stdout: per controller, the counts and the ISE statistics; for a
/// scenario with a reference structure a second table, the median and worst of the
/// benchmark's criteria J1-J9 over the `ok` samples (J1 in ms, the others in %).
pub fn print_summary(dir: &Path, table: &SweepTable) {
    println!("{} rows -> {}", table.rows.len(), dir.display());
    println!(
        "{:<20} {:>4} {:>4} {:>13} {:>13} {:>13} {:>9} {:>9}",
        "controller", "ok", "bad", "median ISE", "p90 ISE", "worst ISE", "win/lqr", "med ratio"
    );
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4e}"));
    let summary = table.summary();
    for s in &summary {
        println!(
            "{:<20} {:>4} {:>4} {:>13} {:>13} {:>13} {:>9} {:>9}",
            s.controller,
            s.ok,
            s.diverged + s.limit + s.failed,
            opt(s.median_ise_total),
            opt(s.p90_ise_total),
            opt(s.worst_ise_total),
            s.win_rate_vs_lqr
                .map_or("-".into(), |w| format!("{:.0} %", 100.0 * w)),
            s.median_ise_ratio_vs_lqr
                .map_or("-".into(), |r| format!("{r:.3}")),
        );
    }
    print!("{}", criteria_text(&summary));
}

/// The J1-J9 table of a sweep's summary (median / worst of each criterion per controller),
/// empty when the scenario has no reference structure.
pub fn criteria_text(summary: &[dss_nn::sweep::ControllerSummary]) -> String {
    use std::fmt::Write as _;
    if summary.iter().all(|s| s.criteria.is_empty()) {
        return String::new();
    }
    let mut out = String::from("\nJ1 (ms), J2-J9 (%): median / worst over the ok samples\n");
    let _ = write!(out, "{:<20}", "controller");
    for j in 1..=9 {
        let _ = write!(out, " {:>13}", format!("J{j}"));
    }
    out.push('\n');
    for s in summary {
        let _ = write!(out, "{:<20}", s.controller);
        for (j, &(median, worst)) in s.criteria.iter().enumerate() {
            let digits = if j == 0 { 1 } else { 2 };
            let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.digits$}"));
            let _ = write!(out, " {:>13}", format!("{}/{}", f(median), f(worst)));
        }
        out.push('\n');
    }
    out
}

/// Runs a sweep (or one shard) and writes its directory. Every finished sample is kept in
/// `<out>/sweep-partial/` until the sweep's files are written ([`dss_nn::sweep::resume`]),
/// so an interrupted sweep resumes with `--resume`.
pub fn cmd_sweep(args: SweepArgs, overrides: &Overrides) -> Result<()> {
    let shard: Shard = match &args.shard {
        Some(s) => s.parse().map_err(anyhow::Error::msg).context("--shard")?,
        None => Shard::ALL,
    };
    if args.threads == Some(0) {
        bail!("--threads must be >= 1");
    }
    if args.samples == Some(0) {
        bail!("--samples must be >= 1");
    }
    let (sc, setup) = load(&args.scenario, overrides)?;
    let Some(mut cfg) = sc.sweep.clone() else {
        bail!(
            "{}: no [sweep] section: add one (see configs/paper-sweep.toml)",
            args.scenario.display()
        );
    };
    if let Some(n) = args.samples {
        cfg.samples = n;
    }
    if let Some(k) = args.sample {
        return sweep_sample(&args, &sc, &setup, &cfg, k);
    }
    // the built signal's duration (a record sets it) for the limits
    let signal = setup
        .signal()
        .with_context(|| format!("{}", args.scenario.display()))?;
    check_length(&sc, &args.scenario, signal.as_ref(), args.strict)?;
    let duration = signal.duration();
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = args.threads {
        builder = builder.num_threads(t);
    }
    let pool = builder.build().context("starting the worker threads")?;
    let dir = args.out.unwrap_or_else(|| sc.output_dir().join("sweep"));
    let layout = empty_table(&setup, &cfg);
    let manifest = Manifest::new(&sc, &cfg, shard, &layout)?;
    // refuse a sweep beyond the limits before the partial folder is touched
    let estimate = pool
        .install(|| {
            dss_nn::scenario::limits::check_sweep_duration(
                &sc,
                &cfg,
                rayon::current_num_threads(),
                Some(duration),
            )
        })
        .map_err(dss_nn::sweep::SweepError::Config)
        .with_context(|| format!("{}", args.scenario.display()))?;
    check_room(&estimate, &sc, &args.scenario, &dir)?;
    // the warnings that sample the whole excitation, once the limits passed
    check_warnings(&sc, &args.scenario, signal.as_ref(), args.strict)?;
    drop(signal);
    // the folder is this command's until it ends: its finished samples, then its files
    let lock = FolderLock::acquire(&dir)?;
    let (partial, done) = Partial::open(&dir, &manifest, &layout, shard, args.resume)?;
    let done_samples: std::collections::BTreeSet<usize> = done.iter().map(|r| r.sample).collect();
    let todo: Vec<usize> = shard
        .samples(cfg.samples)
        .into_iter()
        .filter(|k| !done_samples.contains(k))
        .collect();
    if args.resume && !args.quiet {
        eprintln!(
            "resuming: {} of {} samples complete in {}, {} to run",
            done_samples.len(),
            done_samples.len() + todo.len(),
            partial.dir().display(),
            todo.len()
        );
    }
    let pb = samples_bar(todo.len() as u64, args.quiet);
    // one sample file at a time: a Ctrl-C exits between two files, never during one
    let save_error = std::sync::Mutex::new(None);
    // the samples poll the Ctrl-C flag while they simulate: an interrupted sample stops
    // within a few hundred simulated samples and is not kept
    let interrupted = || super::interrupt::requested();
    let new_rows = pool
        .install(|| {
            run_samples_until(
                &setup,
                &cfg,
                &todo,
                &|k, rows| {
                    let Ok(mut slot) = save_error.lock() else {
                        return;
                    };
                    if let Err(e) = partial.save(k, rows) {
                        slot.get_or_insert(e);
                    }
                    pb.inc(1);
                },
                &interrupted,
            )
        })
        .with_context(|| format!("{}", args.scenario.display()))?;
    pb.finish_and_clear();
    if interrupted() {
        // no unwinding past exit: the lock file goes now
        lock.remove_file();
        eprintln!(
            "Error: interrupted: the finished samples are kept in {}; rerun the same command \
             with --resume to run only the others (no sweep file was written)",
            partial.dir().display()
        );
        std::process::exit(super::interrupt::EXIT_CODE.into());
    }
    if let Some(e) = save_error.into_inner().ok().flatten() {
        return Err(e).context("keeping a finished sample for --resume");
    }
    let mut table = SweepTable {
        rows: done.into_iter().chain(new_rows).collect(),
        ..layout
    };
    table.sort();
    let started = manifest;
    let manifest = Manifest::new(&sc, &cfg, shard, &table)?;
    if let Some(why) = dss_nn::sweep::input_mismatch(&started, &manifest) {
        // its samples were run on two different files: none of them is kept for a resume
        partial.finish()?;
        bail!(
            "the file {why} while the sweep ran: its samples were run on different data and \
             were removed; run the sweep again (no sweep file was written)"
        );
    }
    let mut out = Outputs::open_locked(&lock)?;
    stage_sweep_dir(
        &mut out,
        &table,
        &manifest,
        Some((&args.scenario, &sc)),
        "sweep",
    )?;
    out.commit()?;
    partial.finish()?;
    let bad: Vec<_> = table.rows.iter().filter(|r| !r.detail.is_empty()).collect();
    for r in bad.iter().take(10) {
        eprintln!(
            "warning: sample {} {}: {} ({})",
            r.sample,
            r.controller,
            r.status.as_str(),
            r.detail
        );
    }
    if bad.len() > 10 {
        eprintln!(
            "warning: {} more rows not ok (see the detail column of sweep.csv)",
            bad.len() - 10
        );
    }
    if !args.quiet {
        if shard != Shard::ALL {
            println!("shard {shard} of {} samples", cfg.samples);
        }
        print_summary(&dir, &table);
    }
    let failed = table
        .rows
        .iter()
        .filter(|r| r.status != dss_nn::sweep::SampleStatus::Ok)
        .count();
    if failed > 0 && (failed == table.rows.len() || args.fail_on_row_failure) {
        return Err(super::run::RowsFailed {
            failed,
            total: table.rows.len(),
            summary: dir.join(dss_nn::sweep::SWEEP_CSV),
        }
        .into());
    }
    Ok(())
}

/// `sweep --sample k`: draw `k` run as `dss-nn run` runs a scenario (every controller, the
/// time series, `summary.csv`, the figures, `report.md`) on the sample's rig under the
/// nominal design, exactly as the sweep runs it; its summary rows equal the sample's rows of
/// `sweep.csv`. Default folder `<output dir>/sweep-sample-<k>`.
fn sweep_sample(
    args: &SweepArgs,
    sc: &dss_nn::scenario::Scenario,
    setup: &dss_nn::sim::Setup,
    cfg: &dss_nn::scenario::SweepConfig,
    k: usize,
) -> Result<()> {
    if k >= cfg.samples {
        bail!(
            "--sample {k}: the sweep has {} samples (0 .. {})",
            cfg.samples,
            cfg.samples - 1
        );
    }
    cfg.validate(sc)
        .map_err(|e| e.within("sweep"))
        .with_context(|| format!("{}", args.scenario.display()))?;
    let (values, sampled) = cfg.sample(sc, k);
    let sampled = sampled
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("sample {k} of {}", args.scenario.display()))?;
    let parts = setup
        .component_rig_of(&sampled)
        .with_context(|| format!("sample {k} of {}", args.scenario.display()))?;
    let drawn: Vec<String> = cfg
        .columns()
        .iter()
        .zip(&values)
        .map(|(c, v)| format!("{c} = {v}"))
        .collect();
    let note = format!(
        "Sample {k} of the sweep (seed {}): {}; the controllers are designed on the nominal \
         scenario, as in the sweep.",
        cfg.seed,
        drawn.join(", ")
    );
    let draw = super::run::SweepDraw {
        k,
        scenario: sampled,
        parts,
        note,
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| sc.output_dir().join(format!("sweep-sample-{}", draw.k)));
    super::run::run_and_write(
        &args.scenario,
        sc,
        setup,
        Some(&draw),
        super::run::RunArgs {
            out: Some(out),
            quiet: args.quiet,
            plots: args.plots,
            strict: args.strict,
            fail_on_row_failure: args.fail_on_row_failure,
        },
    )
}

/// Stages a sweep folder's files: the sweep's ([`write_dir`]), the resolved scenario (of a
/// sweep, not of a merge) and `run.json`.
pub fn stage_sweep_dir(
    out: &mut Outputs,
    table: &SweepTable,
    manifest: &Manifest,
    scenario: Option<(&Path, &dss_nn::scenario::Scenario)>,
    command: &str,
) -> Result<()> {
    let fig = dss_nn::plot::ise_cdf_figure(table);
    let plots = PlotFiles {
        png: fig.render_png().context("plot sweep-ise-cdf")?,
        svg: fig.render_svg().context("plot sweep-ise-cdf")?,
    };
    write_dir(out.files(), table, manifest, &plots)?;
    if let Some((_, sc)) = scenario {
        out.put(provenance::RESOLVED, provenance::resolved_text(sc)?)?;
    }
    out.put(
        provenance::RUN_JSON,
        provenance::run_json(command, scenario)?,
    )?;
    Ok(())
}
