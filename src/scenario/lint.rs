//! What is probably wrong in a valid scenario: warnings that `dss-nn run` and `sweep` print,
//! and refuse with `--strict`.
//!
//! They compare the excitation, sampled as the run samples it (`t_k = k ts`, `k = 0..=N`),
//! with the rig and the controllers:
//! - amplitude beyond the actuator stroke: `max_k |d_j[k]| > truth.actuator.stroke_limit[j]`
//!   (the actuators follow the wheels, which follow `d` below the wheel-hop frequency);
//! - rate beyond the actuator's velocity limit: `max_k |d_j[k] - d_j[k-1]| / ts >
//!   truth.actuator.velocity_limit[j]`, `d_j[-1] = 0` (an ideal step needs `A / ts`: use
//!   `fade_in`);
//! - an excitation frequency at or above the Nyquist frequency `1 / (2 ts)` (chirp `f0`,
//!   `f1`; sine frequency; `n_max speed` of an ISO 8608 road): it aliases;
//! - a delay longer than the test: a channel delay `tau_j >= duration` (that wheel never
//!   moves) or the truth's transport delay `delay_samples ts >= duration`;
//! - the composite law's `input_scale` far from `1 / max|d|` (outside a factor of 3): its
//!   basis saturates or is almost linear (`input_scale = "auto"` sets `1 / max|d|`).
//!
//! [`length_warnings`] needs the excitation's length alone, so it can be said before the size
//! limits: a ground-motion record longer than [`MAX_RECORD_S`] (a time column in ms reads
//! 1000 times too long). [`plant_warnings`] adds the checks of a component plant and its
//! record, which need the plant's models and the whole excitation:
//! - the peak ground acceleration of a ground-motion record outside `[1e-3 g, 2 g]`
//!   (`g = 9.80665 m/s²`): a record in cm/s² (gal) is 100 times too large, one in g about
//!   10 times too small;
//! - the actuator's stroke against the interface displacement the test needs, estimated by
//!   the linear reference structure's response to the record (ZOH at `ts`, no control, no
//!   transfer-system dynamics): `max_k |x_r,i[k]| > truth.stroke_limit`;
//! - the numerical substructure's highest mode `ω_max = max |λ(A_N)|` against the
//!   integrator: RK4 is stable on the imaginary axis for `ω_max ts < 2√2 ≈ 2.83`, and a mode
//!   above the Nyquist frequency (`ω_max / 2π ≥ 1 / (2 ts)`) is not resolved by the sampled
//!   loop (either integrator).

use std::fmt;

use super::{NumericalIntegration, Scenario};
use crate::config::human;
use crate::design::DesignWeights;
use crate::lti::DiscreteBlock;
use crate::model::PlantKind;
use crate::signal::{Excitation, ExcitationQuantity};
use crate::truth::TruthConfig;

/// Standard gravity (m/s²), the unit `g` of the peak ground acceleration.
const G: f64 = 9.80665;
/// The longest plausible ground-motion record (s).
pub const MAX_RECORD_S: f64 = 600.0;
/// RK4's stability bound on the imaginary axis, `|λ ts| < 2√2`.
const RK4_LIMIT: f64 = 2.0 * std::f64::consts::SQRT_2;

/// A probable mistake: the key and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// Dotted key path (`signal.amplitude`).
    pub key: String,
    /// The problem, with the numbers.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: {}", self.key, self.message)
    }
}

/// The excitation as the run samples it: per channel the largest `|d_j[k]|` (m) and the
/// largest backward difference `|d_j[k] - d_j[k-1]| / ts` (m/s), over `k = 0..=N` with
/// `d_j[-1] = 0` (the rig starts at rest: a signal that starts at a non-zero value jumps).
#[derive(Debug, Clone, PartialEq)]
pub struct SignalStats {
    /// `max_k |d_j[k]|` per channel (m).
    pub max_abs: Vec<f64>,
    /// `max_k |d_j[k] - d_j[k-1]| / ts` per channel (m/s).
    pub max_rate: Vec<f64>,
    /// The test duration (s).
    pub duration: f64,
}

impl SignalStats {
    /// Samples `signal` at `t_k = k ts`, `k = 0..=round(duration / ts)` (as a run does), in
    /// blocks on the rayon pool (the maxima do not depend on the order).
    pub fn of(signal: &dyn Excitation, ts: f64) -> Self {
        #[cfg(feature = "parallel")]
        use rayon::prelude::*;
        const BLOCK: usize = 4096;
        let nd = signal.n_channels();
        let n = (signal.duration() / ts).round() as usize;
        #[cfg(feature = "parallel")]
        let blocks = (0..n / BLOCK + 1).into_par_iter();
        #[cfg(not(feature = "parallel"))]
        let blocks = 0..n / BLOCK + 1;
        let blocks: Vec<(Vec<f64>, Vec<f64>)> = blocks
            .map(|b| {
                let (lo, hi) = (b * BLOCK, ((b + 1) * BLOCK).min(n + 1));
                let (mut max_abs, mut max_rate) = (vec![0.0_f64; nd], vec![0.0_f64; nd]);
                let (mut d, mut prev) = (vec![0.0; nd], vec![0.0; nd]);
                if lo > 0 {
                    signal.eval((lo - 1) as f64 * ts, &mut prev);
                }
                for k in lo..hi {
                    signal.eval(k as f64 * ts, &mut d);
                    for j in 0..nd {
                        max_abs[j] = max_abs[j].max(d[j].abs());
                        max_rate[j] = max_rate[j].max((d[j] - prev[j]).abs() / ts);
                    }
                    prev.copy_from_slice(&d);
                }
                (max_abs, max_rate)
            })
            .collect();
        let fold = |rate: bool| {
            (0..nd)
                .map(|j| {
                    blocks
                        .iter()
                        .map(|b| if rate { b.1[j] } else { b.0[j] })
                        .fold(0.0, f64::max)
                })
                .collect()
        };
        Self {
            max_abs: fold(false),
            max_rate: fold(true),
            duration: signal.duration(),
        }
    }

    /// `max_j max_k |d_j[k]|` (m).
    pub fn peak(&self) -> f64 {
        self.max_abs.iter().copied().fold(0.0, f64::max)
    }
}

/// The warnings of `sc` with its excitation sampled as `stats`.
pub fn warnings(sc: &Scenario, stats: &SignalStats) -> Vec<Warning> {
    let mut out = Vec::new();
    let mut warn = |key: &str, message: String| {
        out.push(Warning {
            key: key.to_string(),
            message,
        })
    };
    let ts = sc.sample_time;
    let mm = |v: f64| format!("{} mm", human(v * 1e3));
    {
        for (j, (&peak, &rate)) in stats.max_abs.iter().zip(&stats.max_rate).enumerate() {
            let (stroke, velocity) = sc.truth.spec().actuator_limits(j);
            if let Some(s) = stroke
                && peak > s
            {
                warn(
                    sc.signal.spec().amplitude_key(),
                    format!(
                        "max |d{}| = {} exceeds the actuator stroke `truth.actuator.stroke_limit[{j}]` \
                         = {}: the actuator will sit at its end stop",
                        j + 1,
                        mm(peak),
                        mm(s)
                    ),
                );
            }
            if let Some(v) = velocity
                && rate > v
            {
                let hint = sc.signal.spec().rate_hint();
                warn(
                    sc.signal.spec().amplitude_key(),
                    format!(
                        "the rate of d{} reaches {} m/s, beyond the actuator's velocity limit \
                         `truth.actuator.velocity_limit[{j}]` = {} m/s{hint}",
                        j + 1,
                        human(rate),
                        human(v)
                    ),
                );
            }
        }
        let delay_samples = sc.truth.spec().delay_samples();
        let delay = delay_samples as f64 * ts;
        if delay_samples > 0 && delay >= stats.duration {
            warn(
                "truth.actuator.delay_samples",
                format!(
                    "{} samples = {} s of transport delay, not shorter than the test ({} s): \
                     no command reaches the rig",
                    delay_samples,
                    human(delay),
                    human(stats.duration)
                ),
            );
        }
    }
    let nyquist = 0.5 / ts;
    if let Some((f, key)) = sc.signal.highest_frequency_hz()
        && f >= nyquist
    {
        warn(
            &format!("signal.{key}"),
            format!(
                "{} Hz is not below the Nyquist frequency {} Hz of sample_time = {} s: \
                 the sampled excitation aliases",
                human(f),
                human(nyquist),
                human(ts)
            ),
        );
    }
    if let Ok(delays) = sc.signal.channel_delays() {
        for (j, &tau) in delays.iter().enumerate() {
            if tau >= stats.duration {
                warn(
                    &format!("signal.{}", sc.signal.delay_key()),
                    format!(
                        "channel {} is delayed by {} s, not less than the test duration {} s: \
                         d{} stays zero",
                        j + 1,
                        human(tau),
                        human(stats.duration),
                        j + 1
                    ),
                );
            }
        }
    }
    // a component plant designed with the QM rig's weights (the section left out)
    if sc.plant == PlantKind::Components
        && sc.design == DesignWeights::default()
        && sc.controllers.iter().any(|c| c.is_dss())
    {
        let d = DesignWeights::default();
        warn(
            "design",
            format!(
                "the design weights are the QM rig's defaults (lqr_r = {}, kalman_rn = {}), \
                 not tuned for a component plant: set `design.lqr_r` and `design.kalman_rn` \
                 (the vRTHS cases use lqr_r = 1e-5, kalman_rn = 3; \
                 configs/components-template.toml)",
                human(d.lqr_r),
                human(d.kalman_rn)
            ),
        );
    }
    let peak = stats.peak();
    // each kind's own warnings (controller/kinds/)
    for c in &sc.controllers {
        for (key, message) in c.spec().lint(&sc.nn, peak, sc.signal.spec().quantity()) {
            warn(&key, message);
        }
    }
    out
}

/// The warnings that need the excitation's length alone (not its samples): checked before
/// the size limits, which a record in ms would trip first (module docs).
pub fn length_warnings(sc: &Scenario, duration: f64) -> Vec<Warning> {
    let mut out = Vec::new();
    if sc.signal.spec().quantity() == ExcitationQuantity::Acceleration && duration > MAX_RECORD_S {
        out.push(Warning {
            key: "signal.path".into(),
            message: format!(
                "the record lasts {} s, longer than the {} s of any earthquake record: the \
                 time column `t` must be in s (a time in ms reads 1000 times too long)",
                human(duration),
                human(MAX_RECORD_S)
            ),
        });
    }
    out
}

/// The warnings of a component plant and its record (module docs); empty for other plants.
/// `signal` is the built excitation, sampled at `t_k = k ts` as the run samples it.
pub fn plant_warnings(sc: &Scenario, signal: &dyn Excitation, stats: &SignalStats) -> Vec<Warning> {
    let mut out = Vec::new();
    let mut warn = |key: &str, message: String| {
        out.push(Warning {
            key: key.to_string(),
            message,
        })
    };
    let ts = sc.sample_time;
    if sc.signal.spec().quantity() == ExcitationQuantity::Acceleration {
        let pga = stats.peak();
        let key = sc.signal.spec().amplitude_key();
        if pga > 2.0 * G {
            warn(
                key,
                format!(
                    "the peak ground acceleration is {} m/s² = {} g, beyond the 2 g of the \
                     strongest records tested: the record must be in m/s² (a record in cm/s² \
                     needs a scale 0.01 times this one)",
                    human(pga),
                    human(pga / G)
                ),
            );
        } else if pga > 0.0 && pga < 1e-3 * G {
            warn(
                key,
                format!(
                    "the peak ground acceleration is {} m/s² = {} g, below 0.001 g: the record \
                     must be in m/s² (a record in g needs a scale 9.80665 times this one)",
                    human(pga),
                    human(pga / G)
                ),
            );
        }
    }
    let Some(models) = sc.components.as_ref().and_then(|c| c.models().ok()) else {
        return out;
    };
    if let (Some(reference), TruthConfig::ServoHydraulic(truth)) = (&models.reference, &sc.truth)
        && stats.duration <= MAX_RECORD_S
        && let Ok(peaks) = linear_peaks(reference, signal, ts, models.n_interface)
    {
        for (i, &x) in peaks.iter().enumerate() {
            if x > truth.stroke_limit {
                warn(
                    "truth.stroke_limit",
                    format!(
                        "the reference structure's interface displacement {} reaches {} mm \
                         under this excitation (a linear estimate without control), beyond \
                         the actuator's stroke of {} mm: lower `{}` or use a longer stroke",
                        i + 1,
                        human(x * 1e3),
                        human(truth.stroke_limit * 1e3),
                        sc.signal.spec().amplitude_key()
                    ),
                );
            }
        }
    }
    let omega = models
        .numerical
        .a()
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    let integration = sc.components.as_ref().map(|c| c.integration);
    if integration == Some(NumericalIntegration::Rk4) && omega * ts >= RK4_LIMIT {
        warn(
            "components.integration",
            format!(
                "the numerical substructure's highest mode, {} rad/s ({} Hz), gives ω ts = {}, \
                 beyond RK4's stability limit 2.83 at sample_time = {} s: its state grows \
                 without bound (use a smaller sample_time, or integration = \"zoh\")",
                human(omega),
                human(omega / std::f64::consts::TAU),
                human(omega * ts),
                human(ts)
            ),
        );
    }
    let nyquist = 0.5 / ts;
    if omega / std::f64::consts::TAU >= nyquist {
        warn(
            "components.numerical",
            format!(
                "the numerical substructure's highest mode, {} Hz, is not below the Nyquist \
                 frequency {} Hz of sample_time = {} s: the sampled loop cannot follow it",
                human(omega / std::f64::consts::TAU),
                human(nyquist),
                human(ts)
            ),
        );
    }
    out
}

/// The largest `|y_i[k]|` of the first `n` outputs of `sys` driven by `signal` on its first
/// inputs (the others zero), ZOH at `ts` over the test.
fn linear_peaks(
    sys: &crate::lti::StateSpace,
    signal: &dyn Excitation,
    ts: f64,
    n: usize,
) -> Result<Vec<f64>, crate::lti::LtiError> {
    let mut block = DiscreteBlock::zoh(sys, ts)?;
    let nd = signal.n_channels();
    let mut u = vec![0.0; block.n_inputs()];
    let mut d = vec![0.0; nd];
    let mut y = vec![0.0; block.n_outputs()];
    let mut peaks = vec![0.0_f64; n.min(y.len())];
    let steps = (signal.duration() / ts).round() as usize;
    for k in 0..=steps {
        signal.eval(k as f64 * ts, &mut d);
        let m = nd.min(u.len());
        u[..m].copy_from_slice(&d[..m]);
        block.output(&u, &mut y);
        for (p, v) in peaks.iter_mut().zip(&y) {
            *p = p.max(v.abs());
        }
        block.advance(&u);
    }
    Ok(peaks)
}
