//! Using dss-nn from your own code: load a scenario, design the controller, and run it
//! against the simulated rig through the sample loop (no wall-clock timing), with an
//! observer of your own next to the recorder, then print the ISE.
//!
//! ```text
//! cargo run --release --example library
//! ```

use std::path::Path;

use anyhow::Result;
use dss_nn::controller::ControllerKind;
use dss_nn::scenario::Scenario;
use dss_nn::sim::Recorder;
use dss_nn::sim::Setup;
use dss_nn::sim::SimRig;
use dss_nn::sim::metrics::ise;
use dss_nn::sim::{Executor, RunObserver, Sample};

/// An observer of your own: the largest |y| seen.
#[derive(Default)]
struct PeakError(f64);

impl RunObserver for PeakError {
    fn sample(&mut self, s: &Sample<'_>) {
        self.0 = s.y.iter().fold(self.0, |m, v| m.max(v.abs()));
    }
}

fn main() -> Result<()> {
    // A scenario from a file (or `Scenario::default()`: the paper's values, built in code);
    // its relative paths (a road CSV) are relative to the file's directory, as for the CLI.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml");
    let sc = Scenario::load(&path)?;
    // Design (36)-(39), closed loop (12), observer, discretization: built once.
    let setup = Setup::new(&sc)?;
    let ts = sc.sample_time;
    let signal = setup.signal()?;
    let mut truth = setup.truth()?;
    for kind in [ControllerKind::Lqr, ControllerKind::LqrNnEmod] {
        let mut ctrl = setup.controller(kind)?;
        // The rig resets the truth: one truth and one signal serve every controller.
        let mut rig = SimRig::new(&setup, truth.as_mut(), signal.as_ref());
        let n = rig.signal_samples() - 1;
        let mut recorder = Recorder::new(ts, 2, 2, 2, n + 1);
        let mut peak = PeakError::default();
        let outcome = Executor::new(&mut rig, &mut ctrl, n)
            .observe(&mut recorder)
            .observe(&mut peak)
            .run()?;
        let y = &recorder.trace().y;
        println!(
            "{:<12} {}: ISE y1 = {:.4e} m^2 s over {:.1} s, max |y| = {:.3e} m, final ||W||_F = {:.3e}",
            kind.id(),
            outcome.status,
            ise(&y[0], ts),
            n as f64 * ts,
            peak.0,
            ctrl.weights().map_or(0.0, |w| w.norm())
        );
    }
    Ok(())
}
