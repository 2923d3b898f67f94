//! Real-time DSS control: an allocation-free controller object, a fixed-rate loop for a real
//! rig, and a simulated rig for loopback tests.
//!
//! - [`DssController`]: the ZOH-discretized LQR/Kalman 2-DOF controller (39),
//!   `x̂[k+1] = A x̂[k] + B_d d[k] + B_y y[k]`, `u[k] = -K x̂[k] + u_f[k]` (eq. (2) plus the
//!   compensation), with the optional NN compensator `u_f = Wᵀ Φ(d)` (16) adapted by law (18)
//!   or (32), and for law (32) the source of the closed-loop state `x` of (12). Its
//!   [`DssController::step`] is the per-sample work of the simulation loop
//!   ([`crate::sim::run::run_controller`] calls it), so simulation and rig share one
//!   implementation.
//! - [`FixedRateRunner`]: calls a [`RigIo`] implementation and the controller at a fixed
//!   period, recording compute time and wake-up lateness per cycle.
//! - [`SimulatedRig`]: a [`RigIo`] backed by the truth model and the numerical substructure,
//!   for loopback runs in wall-clock time.
//!
//! Sign conventions are those of [`crate::nn`]: `u_f` is *added* to the linear control and
//! enters the closed loop (12) as `-u_f`. `y = z1 - z2` (numerical minus physical output, m).
//! Time in seconds.

mod controller;
mod loopback;
mod runner;

pub use controller::{ControllerError, DssController, Fault, StepStatus};
pub use loopback::SimulatedRig;
pub use runner::{FixedRateRunner, LoopReport, RigIo, RunnerConfig, RunnerError, TimingStats};
