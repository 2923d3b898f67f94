//! `dss-nn sweep` (a robustness sweep, or one shard of it) and `dss-nn merge` (shards into
//! the files of the whole sweep). See `docs/sweeps.md`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use dss_nn::sweep::{Manifest, Shard, SweepTable, merge_dirs, run_sweep, write_dir};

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
}

fn progress_bar(len: u64, quiet: bool) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if quiet || !std::io::stderr().is_terminal() {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} samples  {elapsed_precise} (eta {eta})")
    {
        pb.set_style(style);
    }
    pb
}

fn print_summary(dir: &Path, table: &SweepTable) {
    println!("{} rows -> {}", table.rows.len(), dir.display());
    println!(
        "{:<20} {:>4} {:>4} {:>13} {:>13} {:>13} {:>9} {:>9}",
        "controller", "ok", "bad", "median ISE", "p90 ISE", "worst ISE", "win/lqr", "med ratio"
    );
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4e}"));
    for s in table.summary() {
        println!(
            "{:<20} {:>4} {:>4} {:>13} {:>13} {:>13} {:>9} {:>9}",
            s.controller,
            s.ok,
            s.diverged + s.failed,
            opt(s.median_ise_total),
            opt(s.p90_ise_total),
            opt(s.worst_ise_total),
            s.win_rate_vs_lqr
                .map_or("-".into(), |w| format!("{:.0} %", 100.0 * w)),
            s.median_ise_ratio_vs_lqr
                .map_or("-".into(), |r| format!("{r:.3}")),
        );
    }
}

/// Runs a sweep (or one shard) and writes its directory.
pub fn cmd_sweep(args: SweepArgs) -> Result<()> {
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
    let (sc, setup) = super::run::load(&args.scenario)?;
    let Some(mut cfg) = sc.sweep.clone() else {
        bail!(
            "{}: no [sweep] section: add one (see configs/paper-sweep.toml)",
            args.scenario.display()
        );
    };
    if let Some(n) = args.samples {
        cfg.samples = n;
    }
    let base = args.scenario.parent().unwrap_or(Path::new("."));
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = args.threads {
        builder = builder.num_threads(t);
    }
    let pool = builder.build().context("starting the worker threads")?;
    let pb = progress_bar(shard.samples(cfg.samples).len() as u64, args.quiet);
    let table = pool
        .install(|| {
            run_sweep(&setup, &cfg, base, shard, &|| {
                pb.inc(1);
                // Ctrl-C: nothing has been written yet (the files come after all samples).
                if super::interrupt::requested() {
                    eprintln!(
                        "Error: interrupted: no sweep file was written; rerun the sweep, or run it \
                         in slices with --shard i/n (each shard is deterministic) and merge them"
                    );
                    std::process::exit(super::interrupt::EXIT_CODE.into());
                }
            })
        })
        .with_context(|| format!("{}", args.scenario.display()))?;
    pb.finish_and_clear();
    let dir = args.out.unwrap_or_else(|| sc.output_dir().join("sweep"));
    let manifest = Manifest::new(&sc, &cfg, shard, &table);
    write_dir(&dir, &table, &manifest)?;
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
    Ok(())
}

/// Merges shard directories into the files of the whole sweep.
pub fn cmd_merge(dirs: &[PathBuf], out: &Path, quiet: bool) -> Result<()> {
    let (table, manifest) = merge_dirs(dirs)?;
    write_dir(out, &table, &manifest)?;
    if !quiet {
        println!(
            "merged {} shards of scenario {}",
            dirs.len(),
            manifest.scenario
        );
        print_summary(out, &table);
    }
    Ok(())
}
