//! `dss-nn` command-line interface: `run` a closed-loop DSS test from a scenario, `design`
//! the controller and write its frequency responses, `sweep` over uncertain rigs (and
//! `merge` shards), `compare` run folders.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

#[derive(Parser)]
#[command(
    name = "dss-nn",
    version,
    about = "DSS control with adaptive NN feedforward compensation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the closed-loop test of a scenario for each listed controller and write
    /// time series and summary CSVs, PNG/SVG plots and report.md.
    Run {
        /// Scenario file (TOML), e.g. configs/paper.toml.
        scenario: PathBuf,
        #[command(flatten)]
        overrides: cli::scenario::OverrideArgs,
        /// Output directory (default: `output.dir` of the scenario, else out/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors (no progress bars, no summary).
        #[arg(long)]
        quiet: bool,
        /// Do not write the PNG/SVG plots.
        #[arg(long)]
        no_plots: bool,
        /// Refuse the scenario's warnings (amplitude beyond the actuator's stroke or
        /// velocity limit, a frequency above Nyquist, a delay longer than the test, the
        /// composite law's input_scale far from 1/max|d|) instead of printing them.
        #[arg(long)]
        strict: bool,
        /// Exit with code 3 when any row stopped early (diverged or tripped a limit), not
        /// only when every row did; the files are written either way.
        #[arg(long)]
        fail_on_row_failure: bool,
    },
    /// Design the LQR/Kalman controller of a scenario; write bode.csv, design.json and
    /// the Bode plots of K_y, K_d.
    Design {
        /// Scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        overrides: cli::scenario::OverrideArgs,
        /// Output directory (default: out/<name>/design).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Frequencies in Hz, comma separated (default: 61 points log-spaced 0.1-100 Hz).
        #[arg(long, value_delimiter = ',')]
        freq_hz: Option<Vec<f64>>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Do not write the Bode plots (bode-K.png, bode-K.svg).
        #[arg(long)]
        no_plots: bool,
        /// Also export the scenario's controllers as they run (JSON + one CSV per matrix,
        /// one folder per controller id) into this directory, for `from_export` and the C API.
        #[arg(long, value_name = "DIR")]
        export: Option<PathBuf>,
    },
    /// Robustness sweep: every controller on every sample of the scenario's `[sweep]`
    /// section (in parallel); writes sweep.csv, sweep-summary.csv and the ISE CDF plot.
    Sweep {
        /// Scenario file (TOML) with a `[sweep]` section, e.g. configs/paper-sweep.toml.
        scenario: PathBuf,
        #[command(flatten)]
        overrides: cli::scenario::OverrideArgs,
        /// Output directory (default: out/<name>/sweep).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Number of samples (overrides `sweep.samples`).
        #[arg(long)]
        samples: Option<usize>,
        /// Run only shard i of n (1-based): the samples k with k mod n = i - 1.
        #[arg(long, value_name = "i/n")]
        shard: Option<String>,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar and no table.
        #[arg(long)]
        quiet: bool,
        /// Run only the samples without a complete result in the output folder (after an
        /// interruption); the files equal those of an uninterrupted sweep.
        #[arg(long)]
        resume: bool,
        /// Refuse the scenario's warnings instead of printing them (see `run --strict`).
        #[arg(long)]
        strict: bool,
        /// Run only sample K (0-based, as in sweep.csv) as a run: every controller on that
        /// draw's rig under the nominal design, exactly as the sweep runs it, writing the
        /// run's files (timeseries-<id>.csv, summary.csv, figures, report.md) into --out
        /// (default: out/<name>/sweep-sample-K).
        #[arg(long, value_name = "K", conflicts_with_all = ["shard", "resume"])]
        sample: Option<usize>,
        /// With --sample: do not write the PNG/SVG plots.
        #[arg(long, requires = "sample")]
        no_plots: bool,
        /// Exit with code 3 when any row is not ok (diverged, limit or failed), not only
        /// when every row is not; the files are written either way.
        #[arg(long)]
        fail_on_row_failure: bool,
    },
    /// Compare run folders: their summary.csv side by side with the ratios to the first,
    /// and overlays of the DSS errors and running ISE (compare.md, compare.csv, plots).
    Compare {
        /// Output folders of `dss-nn run` (two or more; the first is the reference), each
        /// optionally `DIR=LABEL`.
        #[arg(required = true, num_args = 2..)]
        dirs: Vec<PathBuf>,
        /// The runs' labels in the tables and legends, one per folder in order
        /// (default: the scenario names, or the folder names when those are equal).
        #[arg(long, value_delimiter = ',', value_name = "LABELS")]
        label: Vec<String>,
        /// Output directory (default: out/compare).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Do not write the overlay plots.
        #[arg(long)]
        no_plots: bool,
    },
    /// Merge the output directories of the shards of a sweep into the files of the whole
    /// sweep (identical to an unsharded run).
    Merge {
        /// Shard output directories (all n of them).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    cli::interrupt::install();
    let result = match cli.command {
        Command::Run {
            scenario,
            overrides,
            out,
            quiet,
            no_plots,
            strict,
            fail_on_row_failure,
        } => cli::scenario::Overrides::parse(&overrides).and_then(|overrides| {
            cli::run::cmd_run(
                &scenario,
                &overrides,
                cli::run::RunArgs {
                    out,
                    quiet,
                    plots: !no_plots,
                    strict,
                    fail_on_row_failure,
                },
            )
        }),
        Command::Design {
            scenario,
            overrides,
            out,
            freq_hz,
            quiet,
            no_plots,
            export,
        } => cli::scenario::Overrides::parse(&overrides).and_then(|overrides| {
            cli::design::cmd_design(
                &scenario, &overrides, out, freq_hz, quiet, !no_plots, export,
            )
        }),
        Command::Sweep {
            scenario,
            overrides,
            out,
            samples,
            shard,
            threads,
            quiet,
            resume,
            strict,
            sample,
            no_plots,
            fail_on_row_failure,
        } => cli::scenario::Overrides::parse(&overrides).and_then(|overrides| {
            cli::sweep::cmd_sweep(
                cli::sweep::SweepArgs {
                    scenario,
                    out,
                    samples,
                    shard,
                    threads,
                    quiet,
                    resume,
                    strict,
                    sample,
                    plots: !no_plots,
                    fail_on_row_failure,
                },
                &overrides,
            )
        }),
        Command::Merge { dirs, out, quiet } => cli::merge::cmd_merge(&dirs, &out, quiet),
        Command::Compare {
            dirs,
            label,
            out,
            quiet,
            no_plots,
        } => cli::compare::cmd_compare(&dirs, &label, out, quiet, !no_plots),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // the chain once: a cause whose text its context already quotes is not repeated
            let mut message = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !message.contains(&c) {
                    message.push_str(": ");
                    message.push_str(&c);
                }
            }
            eprintln!("Error: {message}");
            if cli::interrupt::requested() {
                ExitCode::from(cli::interrupt::EXIT_CODE)
            } else if e.downcast_ref::<cli::run::RowsFailed>().is_some() {
                ExitCode::from(cli::run::RowsFailed::EXIT_CODE)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
