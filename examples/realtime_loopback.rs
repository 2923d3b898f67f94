//! Runs the paper's controllers at 1 kHz in wall-clock time against the simulated rig
//! (rigid-body truth + numerical wheels behind the `RigIo` trait) and prints the loop timing
//! and the DSS error.
//!
//! ```text
//! cargo run --release --example realtime_loopback -- [seconds] [config.toml]
//! ```
//! Defaults: 5 s, configs/paper.toml.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};
use dss_nn::realtime::{FixedRateRunner, RunnerConfig};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use dss_nn::sim::SimRig;
use dss_nn::sim::metrics::{ise, rms};

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = match args.next() {
        Some(s) => s.parse().with_context(|| format!("seconds: {s:?}"))?,
        None => 5.0,
    };
    let path = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml"));
    let sc = Scenario::load(&path)?;
    let setup = Setup::new(&sc).with_context(|| format!("designing {}", path.display()))?;
    let ts = sc.sample_time;
    println!(
        "{}: {seconds} s at {:.0} Hz per controller (the signal lasts {} s)",
        path.display(),
        1.0 / ts,
        setup.signal()?.duration()
    );
    println!(
        "{:<20} {:>7} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>11} {:>11}",
        "controller",
        "cycles",
        "miss",
        "step p50",
        "step p99",
        "step max",
        "late p50",
        "late p99",
        "late max",
        "ISE y",
        "RMS y"
    );
    for &kind in &sc.controllers {
        let cycles = (seconds / ts).round() as usize;
        let signal = setup.signal()?;
        let mut truth = setup.truth()?;
        let mut rig = SimRig::with_record(&setup, truth.as_mut(), signal.as_ref(), cycles);
        let mut ctrl = setup.controller(kind)?;
        let mut runner = FixedRateRunner::new(
            RunnerConfig::new(Duration::from_secs_f64(ts), cycles),
            ctrl.n_excitation(),
            ctrl.n_error(),
            ctrl.n_control(),
        );
        let rep = runner.run(&mut ctrl, &mut rig)?;
        let us = |s: f64| format!("{:.2}us", s * 1e6);
        let ise_total: f64 = rig.y().iter().map(|y| ise(y, ts)).sum();
        let rms_all: f64 =
            (rig.y().iter().map(|y| rms(y).powi(2)).sum::<f64>() / rig.y().len() as f64).sqrt();
        println!(
            "{:<20} {:>7} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>11.4e} {:>11.4e}",
            kind.id(),
            rep.cycles,
            rep.deadline_misses,
            us(rep.step.p50),
            us(rep.step.p99),
            us(rep.step.max),
            us(rep.lateness.p50),
            us(rep.lateness.p99),
            us(rep.lateness.max),
            ise_total,
            rms_all
        );
        if let Some((k, st)) = rep.first_fault {
            println!("  stopped at cycle {k}: {st}");
        }
    }
    Ok(())
}
