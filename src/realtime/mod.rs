//! Real-time DSS control: a fixed-rate loop that steps a [`DssController`](crate::controller::DssController)
//! against a rig.
//!
//! - [`RigIo`]: one sample of rig I/O (read `d`, `z1`, `z2`; write `u`), implemented by a real
//!   rig's drivers or by the simulated rig [`crate::sim::SimRig`] for loopback runs.
//! - [`FixedRateRunner`]: calls a [`RigIo`] implementation and the controller at a fixed
//!   period, recording compute time and wake-up lateness per cycle.
//!
//! The controller itself lives in [`crate::controller`]; the same object is stepped by the
//! simulation loop (`crate::sim::executor`), so simulation and rig share one implementation.
//! `y = z1 - z2` (numerical minus physical output, m). Time in seconds.

mod runner;

pub use runner::{FixedRateRunner, LoopReport, RigIo, RunnerConfig, RunnerError, TimingStats};
