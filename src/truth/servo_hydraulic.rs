//! Servo-hydraulic truth: the transfer system of the virtual RTHS benchmark (servo-valve,
//! actuator with control-structure interaction, linear specimen; the equations (1)-(3) of
//! [`crate::model::servo_hydraulic`]) as a simulated physical substructure with one channel.
//!
//! # One sample
//! - The command `u_k` passes the D/A converter (saturation at `±command_span`, then the
//!   quantizer `command_quantum`; 0 = off; benchmark: 3.8 and 2⁻¹⁸) and is held over
//!   `[t_k, t_{k+1})`; the gain `g` acts on the converted value.
//! - The state `[v, v', F, x, ẋ]` is integrated continuously by classical RK4 with `substeps`
//!   steps of `ts / substeps` (the benchmark's model: one step of 1/4096 s). RK4 on this linear
//!   system has a global error `O(h⁴)` in the step `h`: against the exact zero-order hold of
//!   the same model, halving `h` divides the error by about 16.
//! - After the step the exact state is checked against the limits of the set-up: `|F| >
//!   force_limit` (benchmark 8900 N), `|x| > stroke_limit` (7 mm) or `|ẋ| > velocity_limit`
//!   (0.3 m/s) gives [`TruthError::LimitExceeded`] (the state has advanced; the run fails). With
//!   `on_limit = "clip"` the force state is instead saturated at `±force_limit` after every
//!   RK4 substep (a relief valve); stroke and velocity remain errors.
//!
//! # Outputs
//! `z2 = [x]` (m, the LVDT) and `f = [F]` (N, the load cell), with the scenario's sensor model;
//! both are states (no feedthrough), so the held input does not enter the outputs at `t_k`.
//! The servo loop and the CSI use the noise-free displacement.

use serde::{Deserialize, Serialize};

use super::sensor::Converter;
use super::{PhysicalSubstructure, SensorConfig, SensorModel, TruthError};
use crate::config::human::{rounded, sig4};
use crate::config::{ConfigError, non_negative, positive};
use crate::model::PlantKind;
use crate::model::servo_hydraulic::{
    N_SERVO_STATES, STATE_DISPLACEMENT, STATE_FORCE, STATE_VALVE, STATE_VALVE_RATE, STATE_VELOCITY,
    ServoHydraulicParams, SpecimenParams,
};

type State = [f64; N_SERVO_STATES];

/// What an exceeded force limit does (`on_limit = "fail" | "clip"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum OnLimit {
    /// Every exceeded limit is an error: the run fails.
    #[default]
    Fail,
    /// The force saturates at the limit; stroke and velocity limits remain errors.
    Clip,
}

/// Configuration of the servo-hydraulic truth (`model = "servo-hydraulic"`): integration,
/// D/A converter and limits. The model parameters live in the plant section
/// (`[components.transfer]`, `[components.specimen]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoHydraulicTruthConfig {
    /// RK4 steps per sample (>= 1).
    pub substeps: usize,
    /// D/A saturation of the command (m), 0 = none.
    pub command_span: f64,
    /// D/A quantizer step of the command (m), 0 = none.
    pub command_quantum: f64,
    /// Actuator force limit (N).
    pub force_limit: f64,
    /// Stroke limit `|x|` (m).
    pub stroke_limit: f64,
    /// Velocity limit `|ẋ|` (m/s).
    pub velocity_limit: f64,
    /// What an exceeded force limit does.
    pub on_limit: OnLimit,
}

impl Default for ServoHydraulicTruthConfig {
    fn default() -> Self {
        Self {
            substeps: 1,
            command_span: 0.0,
            command_quantum: 0.0,
            force_limit: 8900.0,
            stroke_limit: 7e-3,
            velocity_limit: 0.3,
            on_limit: OnLimit::Fail,
        }
    }
}

impl ServoHydraulicTruthConfig {
    /// Rejects invalid values, naming the key (e.g. `force_limit`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.substeps == 0 {
            return Err(ConfigError::new("substeps", "must be >= 1, got 0"));
        }
        non_negative("command_span", self.command_span)?;
        non_negative("command_quantum", self.command_quantum)?;
        positive("force_limit", self.force_limit)?;
        positive("stroke_limit", self.stroke_limit)?;
        positive("velocity_limit", self.velocity_limit)
    }
}

/// The servo-hydraulic transfer system on its specimen (see the module documentation).
#[derive(Debug)]
pub struct ServoHydraulicTruth {
    a1b0: f64,
    beta1: f64,
    beta2: f64,
    a2: f64,
    a3: f64,
    gain: f64,
    m_e: f64,
    c_e: f64,
    k_e: f64,
    dac: Converter,
    force_limit: f64,
    stroke_limit: f64,
    velocity_limit: f64,
    clip: bool,
    substeps: usize,
    ts: f64,
    x: State,
    /// The D/A output held over the current interval (m, before the gain).
    u_held: f64,
    k: u64,
    sensors: SensorModel,
}

impl ServoHydraulicTruth {
    /// Builds the model for `params`, `specimen` and the sample period `ts`.
    ///
    /// # Errors
    /// [`TruthError::Config`] for invalid values (key paths relative to their section: the
    /// truth keys, the parameter and specimen keys, the sensor keys, `ts`).
    pub fn new(
        cfg: &ServoHydraulicTruthConfig,
        sensors: &SensorConfig,
        params: &ServoHydraulicParams,
        specimen: &SpecimenParams,
        ts: f64,
    ) -> Result<Self, TruthError> {
        positive("ts", ts)?;
        cfg.validate()?;
        params.validate()?;
        specimen.validate()?;
        sensors.validate()?;
        Ok(Self {
            a1b0: params.a1b0,
            beta1: params.beta1,
            beta2: params.beta2,
            a2: params.a2,
            a3: params.a3,
            gain: params.gain,
            m_e: specimen.m_e,
            c_e: specimen.c_e(),
            k_e: specimen.k_e,
            dac: Converter::new(cfg.command_span, cfg.command_quantum),
            force_limit: cfg.force_limit,
            stroke_limit: cfg.stroke_limit,
            velocity_limit: cfg.velocity_limit,
            clip: cfg.on_limit == OnLimit::Clip,
            substeps: cfg.substeps,
            ts,
            x: [0.0; N_SERVO_STATES],
            u_held: 0.0,
            k: 0,
            sensors: SensorModel::new(sensors, ts),
        })
    }

    /// The state `[v, v', F, x, ẋ]` (N/s, N/s², N, m, m/s) at the current time.
    pub fn state(&self) -> [f64; N_SERVO_STATES] {
        self.x
    }

    /// Specimen displacement `x` (m).
    pub fn displacement(&self) -> f64 {
        self.x[STATE_DISPLACEMENT]
    }

    /// Specimen velocity `ẋ` (m/s).
    pub fn velocity(&self) -> f64 {
        self.x[STATE_VELOCITY]
    }

    /// Actuator force `F` (N).
    pub fn force(&self) -> f64 {
        self.x[STATE_FORCE]
    }

    /// The command held over the current interval as the D/A put it out (m, before `g`).
    pub fn held_command(&self) -> f64 {
        self.u_held
    }

    /// The sensor model (its resolved noise levels).
    pub fn sensors(&self) -> &SensorModel {
        &self.sensors
    }

    /// `dx/dt` with the valve input `w = g u` held.
    #[inline]
    fn derivative(&self, x: &State, w: f64) -> State {
        let mut dx = [0.0; N_SERVO_STATES];
        dx[STATE_VALVE] = x[STATE_VALVE_RATE];
        dx[STATE_VALVE_RATE] = -self.beta2 * x[STATE_VALVE] - self.beta1 * x[STATE_VALVE_RATE]
            + self.a1b0 * (w - x[STATE_DISPLACEMENT]);
        dx[STATE_FORCE] = x[STATE_VALVE] - self.a3 * x[STATE_FORCE] - self.a2 * x[STATE_VELOCITY];
        dx[STATE_DISPLACEMENT] = x[STATE_VELOCITY];
        dx[STATE_VELOCITY] =
            (x[STATE_FORCE] - self.c_e * x[STATE_VELOCITY] - self.k_e * x[STATE_DISPLACEMENT])
                / self.m_e;
        dx
    }

    /// One classical RK4 step of length `h` with `w` held.
    fn rk4_substep(&self, x: &mut State, w: f64, h: f64) {
        let stage =
            |x: &State, k: &State, a: f64| -> State { std::array::from_fn(|i| x[i] + a * k[i]) };
        let k1 = self.derivative(x, w);
        let k2 = self.derivative(&stage(x, &k1, 0.5 * h), w);
        let k3 = self.derivative(&stage(x, &k2, 0.5 * h), w);
        let k4 = self.derivative(&stage(x, &k3, h), w);
        for i in 0..N_SERVO_STATES {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        if self.clip {
            x[STATE_FORCE] = x[STATE_FORCE].clamp(-self.force_limit, self.force_limit);
        }
    }

    /// The first limit the current state exceeds: force, stroke, velocity.
    fn check_limits(&self) -> Result<(), TruthError> {
        let t = self.time();
        for (quantity, unit, value, limit) in [
            ("actuator force", "N", self.force(), self.force_limit),
            ("stroke", "m", self.displacement(), self.stroke_limit),
            ("velocity", "m/s", self.velocity(), self.velocity_limit),
        ] {
            if value.abs() > limit {
                return Err(TruthError::LimitExceeded {
                    quantity,
                    unit,
                    value,
                    limit,
                    t,
                });
            }
        }
        Ok(())
    }
}

/// Panics with a clear message unless both output slices have one element.
fn check_one_channel(z2: &[f64], f: &[f64]) {
    assert_eq!(
        z2.len(),
        1,
        "servo-hydraulic truth outputs: z2 must have 1 element"
    );
    assert_eq!(
        f.len(),
        1,
        "servo-hydraulic truth outputs: f must have 1 element"
    );
}

impl PhysicalSubstructure for ServoHydraulicTruth {
    fn n_channels(&self) -> usize {
        1
    }

    fn sample_time(&self) -> f64 {
        self.ts
    }

    fn time(&self) -> f64 {
        self.k as f64 * self.ts
    }

    fn measure(&mut self, z2: &mut [f64], f: &mut [f64]) {
        self.exact_outputs(z2, f);
        self.sensors.apply(z2, f);
    }

    fn exact_outputs(&self, z2: &mut [f64], f: &mut [f64]) {
        check_one_channel(z2, f);
        z2[0] = self.displacement();
        f[0] = self.force();
    }

    fn advance(&mut self, u: &[f64]) -> Result<(), TruthError> {
        let t = self.time();
        if u.len() != 1 {
            return Err(TruthError::Dimension {
                what: "advance: u",
                expected: 1,
                got: u.len(),
            });
        }
        if !u[0].is_finite() {
            return Err(TruthError::NonFiniteInput {
                t,
                channel: 0,
                value: u[0],
            });
        }
        self.u_held = self.dac.convert(u[0]);
        let w = self.gain * self.u_held;
        let h = self.ts / self.substeps as f64;
        let mut x = self.x;
        for _ in 0..self.substeps {
            self.rk4_substep(&mut x, w, h);
        }
        self.x = x;
        self.k += 1;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(TruthError::NonFinite { t: self.time() });
        }
        self.check_limits()
    }

    fn applied_command(&self, u: &[f64], out: &mut [f64]) {
        assert_eq!(
            u.len(),
            out.len(),
            "applied_command: u and out differ in length"
        );
        for (o, &v) in out.iter_mut().zip(u) {
            *o = self.dac.convert(v);
        }
    }

    fn reset(&mut self) {
        self.x = [0.0; N_SERVO_STATES];
        self.u_held = 0.0;
        self.k = 0;
        self.sensors.reset();
    }
}

impl super::TruthSpec for ServoHydraulicTruthConfig {
    fn model(&self) -> &'static str {
        "servo-hydraulic"
    }
    fn plant(&self) -> PlantKind {
        PlantKind::Components
    }
    fn role(&self) -> &'static str {
        "the transfer system of `[components.transfer]`"
    }
    fn validate(&self) -> Result<(), ConfigError> {
        ServoHydraulicTruthConfig::validate(self)
    }
    fn summary(&self) -> String {
        format!(
            "servo-hydraulic truth: {} RK4 substeps, force limit {} N, stroke {} mm, velocity {} m/s",
            self.substeps,
            sig4(self.force_limit),
            sig4(self.stroke_limit * 1e3),
            sig4(self.velocity_limit)
        )
    }
    fn work(&self, runs: f64, n: f64, nu: f64) -> Vec<(&'static str, String, f64, f64)> {
        vec![(
            "truth.substeps",
            format!(
                "truth: {} runs x {} samples x {} RK4 substeps",
                rounded(runs),
                rounded(n),
                self.substeps
            ),
            0.0,
            runs * n * self.substeps as f64 * 320.0 * nu,
        )]
    }
    fn build(
        &self,
        sensors: &SensorConfig,
        plant: super::TruthPlant<'_>,
        ts: f64,
    ) -> Result<Box<dyn super::PhysicalSubstructure>, TruthError> {
        let super::TruthPlant::ServoHydraulic { params, specimen } = plant else {
            return Err(TruthError::Plant(
                "`servo-hydraulic` needs a servo-hydraulic transfer system (`plant = \"components\"`)"
                    .into(),
            ));
        };
        params
            .validate()
            .map_err(|e| e.within(super::SERVO_HYDRAULIC_SECTION))?;
        specimen
            .validate()
            .map_err(|e| e.within(super::SPECIMEN_SECTION))?;
        sensors.validate().map_err(|e| e.within("sensors"))?;
        ServoHydraulicTruthConfig::validate(self).map_err(|e| e.within("truth"))?;
        Ok(Box::new(ServoHydraulicTruth::new(
            self, sensors, params, specimen, ts,
        )?))
    }
}
