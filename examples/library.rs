//! Using dss-nn from your own code: load a scenario, design the controller, and step it in a
//! loop against the simulated rig (no wall-clock timing), then print the ISE.
//!
//! ```text
//! cargo run --release --example library
//! ```

use std::path::Path;

use anyhow::Result;
use dss_nn::realtime::{DssController, RigIo, SimulatedRig, StepStatus};
use dss_nn::scenario::{ControllerKind, Scenario};
use dss_nn::sim::metrics::ise;
use dss_nn::sim::setup::{Setup, build_truth};

fn main() -> Result<()> {
    // A scenario from a file (or `Scenario::default()`: the paper's values, built in code).
    let sc = Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml"))?;
    // Design (36)-(39), closed loop (12), observer, discretization.
    let setup = Setup::new(&sc)?;
    let ts = sc.sample_time;
    for kind in [ControllerKind::Lqr, ControllerKind::LqrNnEmod] {
        let mut ctrl = DssController::new(&setup, kind)?;
        let signal = dss_nn::signal::build_signal(&sc.signal, Path::new("."))?;
        let mut rig = SimulatedRig::new(&setup, build_truth(&sc, &setup)?, signal, 0);
        let n = rig.signal_samples();
        let (mut d, mut z1, mut z2, mut u, mut uf) =
            ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
        let mut y_front = Vec::with_capacity(n);
        for k in 0..n as u64 {
            rig.read(k, &mut d, &mut z1, &mut z2)?;
            match ctrl.step_measured(&d, &z1, &z2, &mut u, &mut uf) {
                StepStatus::Ok => {}
                other => anyhow::bail!("{} at sample {k}: {other}", kind.id()),
            }
            rig.write(k, &u)?;
            y_front.push(z1[0] - z2[0]);
        }
        println!(
            "{:<12} ISE y1 = {:.4e} m^2 s over {:.1} s, final ||W||_F = {:.3e}",
            kind.id(),
            ise(&y_front, ts),
            (n - 1) as f64 * ts,
            ctrl.weights().map_or(0.0, |w| w.norm())
        );
    }
    Ok(())
}
