//! Fixed-rate control loop for a real (or simulated) rig.
//!
//! # Schedule
//! Cycle `k` is due at the absolute deadline `t_0 + k T` (`T` the period, `t_0` the start).
//! The loop waits for the deadline, then reads the rig ([`RigIo::read`]), steps the
//! controller ([`DssController::step_measured`]) and writes `u` ([`RigIo::write`]). A cycle
//! whose write ends after the next deadline `t_0 + (k + 1) T` is a *deadline miss*; a late
//! cycle is not skipped, the next one starts at once (the schedule stays absolute, so
//! sample `k` always belongs to `t_0 + k T`).
//!
//! # Sleep strategy
//! `std::thread::sleep` until `spin_margin` (default 200 µs) before the deadline, then a busy
//! wait on [`Instant::now`] with [`std::hint::spin_loop`]. The OS sleep alone wakes up
//! 50 µs … several ms late on a general-purpose kernel; the spin absorbs that at the cost of
//! one core busy for `spin_margin` per cycle. For hard real time use a PREEMPT_RT kernel,
//! an isolated core and `SCHED_FIFO` (outside this crate).
//!
//! # Records
//! Per cycle: wake-up lateness (actual start minus deadline), controller step time and whole
//! cycle time (read + step + write), in nanoseconds, into buffers preallocated by
//! [`FixedRateRunner::new`]: the loop does not allocate.

use std::time::{Duration, Instant};

use crate::controller::{DssController, StepStatus};

/// Rig I/O for one sample. Implementations should not block longer than necessary and
/// should not allocate on the success path.
pub trait RigIo {
    /// The rig's error type.
    type Error: std::error::Error;
    /// Number of excitation channels `nd`.
    fn n_excitation(&self) -> usize;
    /// Number of DSS error channels `ny` (outputs of each substructure).
    fn n_error(&self) -> usize;
    /// Number of control channels `nu`.
    fn n_control(&self) -> usize;
    /// Reads sample `k`: excitation `d[k]`, numerical-substructure output `z1[k]` and measured
    /// physical-substructure output `z2[k]` (m).
    fn read(
        &mut self,
        k: u64,
        d: &mut [f64],
        z1: &mut [f64],
        z2: &mut [f64],
    ) -> Result<(), Self::Error>;
    /// Writes the control `u[k]`, to be held until the next write.
    fn write(&mut self, k: u64, u: &[f64]) -> Result<(), Self::Error>;
    /// Number of entries of the target state the rig provides: `2 ny` (the numerical
    /// substructure's interface displacements, then velocities), or 0 (the default) for a
    /// rig that provides none. An RTHS target computes the numerical substructure itself,
    /// so it has this state exactly at every sample.
    fn n_target(&self) -> usize {
        0
    }
    /// Reads the target state of sample `k` (after [`read`](Self::read), before
    /// [`write`](Self::write)) into `target` ([`n_target`](Self::n_target) entries, m and
    /// m/s). The default provides none and leaves `target` alone.
    fn read_target(&mut self, _k: u64, _target: &mut [f64]) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Loop settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunnerConfig {
    /// Sample period `T`.
    pub period: Duration,
    /// Number of cycles to run.
    pub cycles: usize,
    /// Spin (busy-wait) this long before each deadline instead of sleeping.
    pub spin_margin: Duration,
    /// Stop at the first step whose status is not [`StepStatus::Ok`].
    pub stop_on_fault: bool,
}

impl RunnerConfig {
    /// `cycles` cycles at `period`, 200 µs spin margin, stop on the first fault.
    pub fn new(period: Duration, cycles: usize) -> Self {
        Self {
            period,
            cycles,
            spin_margin: Duration::from_micros(200),
            stop_on_fault: true,
        }
    }
}

/// Why the loop stopped before its last cycle.
#[derive(Debug, thiserror::Error)]
pub enum RunnerError<E: std::error::Error> {
    /// Rig and controller channel counts differ.
    #[error("rig {what} channels: controller has {controller}, rig has {rig}")]
    Channels {
        /// `"excitation"`, `"error"`, `"control"` or `"target-state"`.
        what: &'static str,
        /// The controller's count.
        controller: usize,
        /// The rig's count.
        rig: usize,
    },
    /// The period is zero.
    #[error("the loop period must be > 0")]
    ZeroPeriod,
    /// The rig failed at cycle `k`.
    #[error("rig I/O at cycle {k}: {source}")]
    Rig {
        /// The cycle.
        k: u64,
        /// The rig's error.
        #[source]
        source: E,
    },
}

/// Order statistics of one per-cycle quantity, in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimingStats {
    /// Median.
    pub p50: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Maximum.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

impl TimingStats {
    /// Statistics of nanosecond samples; sorts `ns` in place (no allocation). Zero when empty.
    pub fn from_nanos(ns: &mut [u64]) -> Self {
        if ns.is_empty() {
            return Self::default();
        }
        ns.sort_unstable();
        let n = ns.len();
        let rank = |p: f64| ns[((p * n as f64).ceil() as usize).clamp(1, n) - 1] as f64 * 1e-9;
        let sum: f64 = ns.iter().map(|&v| v as f64).sum();
        Self {
            p50: rank(0.5),
            p99: rank(0.99),
            max: ns[n - 1] as f64 * 1e-9,
            mean: sum / n as f64 * 1e-9,
        }
    }
}

/// What a loop run did.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopReport {
    /// Cycles completed (read, step and write done).
    pub cycles: usize,
    /// Cycles whose write ended after the next deadline.
    pub deadline_misses: usize,
    /// Wake-up lateness: start of the cycle minus its deadline.
    pub lateness: TimingStats,
    /// Controller step time.
    pub step: TimingStats,
    /// Whole cycle: read + step + write.
    pub cycle: TimingStats,
    /// The first non-Ok step status and its cycle, if any.
    pub first_fault: Option<(u64, StepStatus)>,
}

/// Runs a [`DssController`] against a [`RigIo`] at a fixed period (see the module docs).
#[derive(Debug, Clone)]
pub struct FixedRateRunner {
    config: RunnerConfig,
    lateness_ns: Vec<u64>,
    step_ns: Vec<u64>,
    cycle_ns: Vec<u64>,
    d: Vec<f64>,
    z1: Vec<f64>,
    z2: Vec<f64>,
    u: Vec<f64>,
    uf: Vec<f64>,
    target: Vec<f64>,
}

fn nanos(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

impl FixedRateRunner {
    /// Preallocates the timing buffers for `config.cycles` cycles and the signal buffers for
    /// `nd`, `ny`, `nu` channels.
    pub fn new(config: RunnerConfig, nd: usize, ny: usize, nu: usize) -> Self {
        let n = config.cycles;
        Self {
            config,
            lateness_ns: Vec::with_capacity(n),
            step_ns: Vec::with_capacity(n),
            cycle_ns: Vec::with_capacity(n),
            d: vec![0.0; nd],
            z1: vec![0.0; ny],
            z2: vec![0.0; ny],
            u: vec![0.0; nu],
            uf: vec![0.0; nu],
            target: Vec::new(),
        }
    }

    /// The settings.
    pub fn config(&self) -> &RunnerConfig {
        &self.config
    }

    /// Runs `config.cycles` cycles (fewer on a fault with `stop_on_fault`). On a step that is
    /// not Ok the controller's held output (see [`StepStatus`]) is still written.
    ///
    /// # Errors
    /// [`RunnerError::Channels`] before the loop when the counts differ,
    /// [`RunnerError::ZeroPeriod`], [`RunnerError::Rig`] when the rig fails (the loop stops).
    pub fn run<R: RigIo>(
        &mut self,
        ctrl: &mut DssController,
        rig: &mut R,
    ) -> Result<LoopReport, RunnerError<R::Error>> {
        for (what, controller, r) in [
            ("excitation", ctrl.n_excitation(), rig.n_excitation()),
            ("error", ctrl.n_error(), rig.n_error()),
            ("control", ctrl.n_control(), rig.n_control()),
        ] {
            if controller != r {
                return Err(RunnerError::Channels {
                    what,
                    controller,
                    rig: r,
                });
            }
        }
        // a controller that reads the target state needs a rig that provides it
        if ctrl.n_target() > 0 && rig.n_target() != ctrl.n_target() {
            return Err(RunnerError::Channels {
                what: "target-state",
                controller: ctrl.n_target(),
                rig: rig.n_target(),
            });
        }
        let period = self.config.period;
        if period.is_zero() {
            return Err(RunnerError::ZeroPeriod);
        }
        self.d.resize(ctrl.n_excitation(), 0.0);
        self.z1.resize(ctrl.n_error(), 0.0);
        self.z2.resize(ctrl.n_error(), 0.0);
        self.u.resize(ctrl.n_control(), 0.0);
        self.uf.resize(ctrl.n_control(), 0.0);
        self.target.resize(ctrl.n_target(), 0.0);
        self.lateness_ns.clear();
        self.step_ns.clear();
        self.cycle_ns.clear();
        let mut misses = 0;
        let mut first_fault = None;
        let t0 = Instant::now();
        let mut deadline = t0;
        for k in 0..self.config.cycles as u64 {
            wait_until(deadline, self.config.spin_margin);
            let start = Instant::now();
            rig.read(k, &mut self.d, &mut self.z1, &mut self.z2)
                .map_err(|source| RunnerError::Rig { k, source })?;
            if !self.target.is_empty() {
                rig.read_target(k, &mut self.target)
                    .map_err(|source| RunnerError::Rig { k, source })?;
            }
            let s0 = Instant::now();
            let st = ctrl.step_measured_with_target(
                &self.d,
                &self.z1,
                &self.z2,
                &self.target,
                &mut self.u,
                &mut self.uf,
            );
            let s1 = Instant::now();
            rig.write(k, &self.u)
                .map_err(|source| RunnerError::Rig { k, source })?;
            let end = Instant::now();
            let next = deadline + period;
            if end > next {
                misses += 1;
            }
            self.lateness_ns
                .push(nanos(start.saturating_duration_since(deadline)));
            self.step_ns.push(nanos(s1 - s0));
            self.cycle_ns.push(nanos(end - start));
            deadline = next;
            if !st.is_ok() && first_fault.is_none() {
                first_fault = Some((k, st));
                if self.config.stop_on_fault {
                    break;
                }
            }
        }
        Ok(LoopReport {
            cycles: self.cycle_ns.len(),
            deadline_misses: misses,
            lateness: TimingStats::from_nanos(&mut self.lateness_ns),
            step: TimingStats::from_nanos(&mut self.step_ns),
            cycle: TimingStats::from_nanos(&mut self.cycle_ns),
            first_fault,
        })
    }
}

/// Sleeps until `spin` before `deadline`, then spins until `deadline`.
fn wait_until(deadline: Instant, spin: Duration) {
    let now = Instant::now();
    if deadline <= now {
        return;
    }
    let left = deadline - now;
    if left > spin {
        std::thread::sleep(left - spin);
    }
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}
