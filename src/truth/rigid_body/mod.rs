//! Rigid-body truth: the QM body as one rigid body in heave and pitch on two struts, driven by
//! two hydraulic actuators with optional nonlinear effects.
//!
//! # Equations (SI units, up positive, `j = 1` front, `2` rear)
//! - Body (mass `m3`, pitch inertia `J`, centre of mass at `L1` behind the front end and `L2`
//!   ahead of the rear end): `m3 y_b'' = F1 + F2`, `J theta'' = L1 F1 - L2 F2`; end
//!   displacements `y_b31 = y_b + L1 theta`, `y_b32 = y_b - L2 theta`.
//! - Strut force on the body, with `delta = y3j - y_b3j` and `v = y3j' - y_b3j'` (positive =
//!   compression):
//!   `F_j = k3j delta + k3j_cubic delta^3 + c3j(v) v + F_cj tanh(v / v_f)` where
//!   `c3j(v) = c3j [rho_j + (1 - rho_j) (1 + tanh(v / v_s)) / 2]`: `c3j` in compression and
//!   `rho_j c3j` in rebound, switched smoothly over `v_s` (`rebound_ratio = 1`: linear damper).
//!   Friction `F_cj tanh(v / v_f)` opposes the motion of the body relative to the strut base.
//! - The load cell at the strut base reads `f3j = F_j` (force on the wheel hub, positive down).
//!   Without friction and nonlinearities this equals the paper's eqs. (5)-(6) with the coupled
//!   end accelerations: `[F1; F2] = [[P2, P3], [P3, P1]] [y_b31''; y_b32'']`. Unlike the paper's
//!   design model (decoupled end masses `m3j = m3 Lj / L`), the two ends are coupled through
//!   the body, as in a real rig.
//! - Actuator `j`: optional transport delay of `n` whole samples on the command
//!   (`u_j(t) -> u_j(t - n ts)`), optional first-order lag `tau_j w_j' = u_j - w_j`, then
//!   `y3j' = sat_v(-p_j y3j + g_j w_j)` (`w_j = u_j` without lag), clipped to
//!   `|y3j'| <= v_max,j` (servo-valve flow limit) and set to zero when pushing into a stroke end
//!   `|y3j| = s_max,j`; `y3j` is clamped to `[-s_max,j, s_max,j]` after every RK4 substep.
//!
//! State `[y31, y32, w1, w2, y_b, y_b', theta, theta']`, integrated by classical RK4 with
//! `substeps` steps per sample and the (delayed) input held over the sample.

use serde::{Deserialize, Serialize};

use super::{
    N_CHANNELS, PhysicalSubstructure, SensorConfig, SensorModel, TruthError, check_input,
    check_outputs,
};
use crate::config::{ConfigError, non_negative, positive};
use crate::model::QmParams;

mod spec;

const NX: usize = 8;
type State = [f64; NX];

/// Body parameter perturbations (multiplying the rig values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodyConfig {
    /// Scale of the body mass `m3` (-).
    pub mass_scale: f64,
    /// Scale of the pitch inertia `J` (-).
    pub inertia_scale: f64,
}

impl Default for BodyConfig {
    fn default() -> Self {
        Self {
            mass_scale: 1.0,
            inertia_scale: 1.0,
        }
    }
}

impl BodyConfig {
    /// Rejects non-positive or non-finite scales.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("mass_scale", self.mass_scale)?;
        positive("inertia_scale", self.inertia_scale)
    }
}

/// Strut perturbations and nonlinearities, per channel `[front, rear]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StrutConfig {
    /// Scale of the stiffness `k3j` (-).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub stiffness_scale: [f64; 2],
    /// Scale of the damping `c3j` (-).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub damping_scale: [f64; 2],
    /// Progressive spring coefficient `k3j_cubic` (N/m^3), force `k3j_cubic delta^3`.
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub cubic_stiffness: [f64; 2],
    /// Rebound / compression damping ratio `rho_j` (-), 1 = symmetric.
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub rebound_ratio: [f64; 2],
    /// Velocity scale `v_s` of the smooth compression/rebound switch (m/s).
    pub damping_switch_velocity: f64,
    /// Coulomb friction level `F_cj` (N), 0 = none.
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub coulomb_friction: [f64; 2],
    /// Velocity scale `v_f` of the smoothed friction `tanh(v / v_f)` (m/s).
    pub friction_velocity: f64,
}

impl Default for StrutConfig {
    fn default() -> Self {
        Self {
            stiffness_scale: [1.0; 2],
            damping_scale: [1.0; 2],
            cubic_stiffness: [0.0; 2],
            rebound_ratio: [1.0; 2],
            damping_switch_velocity: 1e-2,
            coulomb_friction: [0.0; 2],
            friction_velocity: 1e-3,
        }
    }
}

impl StrutConfig {
    /// Rejects invalid values, naming the field (e.g. `stiffness_scale[1]`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for j in 0..N_CHANNELS {
            positive(&format!("stiffness_scale[{j}]"), self.stiffness_scale[j])?;
            positive(&format!("damping_scale[{j}]"), self.damping_scale[j])?;
            non_negative(&format!("cubic_stiffness[{j}]"), self.cubic_stiffness[j])?;
            positive(&format!("rebound_ratio[{j}]"), self.rebound_ratio[j])?;
            non_negative(&format!("coulomb_friction[{j}]"), self.coulomb_friction[j])?;
        }
        positive("damping_switch_velocity", self.damping_switch_velocity)?;
        positive("friction_velocity", self.friction_velocity)
    }
}

/// Actuator effects, per channel `[front, rear]`; every effect defaults to off / nominal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorConfig {
    /// Gain `g_j` of `g_j / (s + p_j)` (1/s); absent = the rig's `actuator_gain`.
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::config::channels::optional"
    )]
    pub gain: Option<[f64; 2]>,
    /// Pole `p_j` (rad/s); absent = the rig's `actuator_pole`.
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::config::channels::optional"
    )]
    pub pole: Option<[f64; 2]>,
    /// Extra first-order lag time constant in series (s), 0 = none.
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub lag: [f64; 2],
    /// Velocity (servo-valve flow) limit `|y3j'| <= v_max` (m/s); absent = none.
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::config::channels::optional"
    )]
    pub velocity_limit: Option<[f64; 2]>,
    /// Stroke limit `|y3j| <= s_max` (m); absent = none.
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::config::channels::optional"
    )]
    pub stroke_limit: Option<[f64; 2]>,
    /// Transport delay of the commands in whole samples.
    pub delay_samples: usize,
}

impl ActuatorConfig {
    /// Rejects invalid values, naming the field (e.g. `gain[0]`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for j in 0..N_CHANNELS {
            if let Some(g) = self.gain {
                positive(&format!("gain[{j}]"), g[j])?;
            }
            if let Some(p) = self.pole {
                positive(&format!("pole[{j}]"), p[j])?;
            }
            non_negative(&format!("lag[{j}]"), self.lag[j])?;
            if let Some(v) = self.velocity_limit {
                positive(&format!("velocity_limit[{j}]"), v[j])?;
            }
            if let Some(s) = self.stroke_limit {
                positive(&format!("stroke_limit[{j}]"), s[j])?;
            }
        }
        Ok(())
    }
}

/// Configuration of the rigid-body truth (the default truth of the paper scenario).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RigidBodyConfig {
    /// RK4 steps per sample (>= 1).
    pub substeps: usize,
    /// Body perturbations.
    pub body: BodyConfig,
    /// Strut perturbations and nonlinearities.
    pub strut: StrutConfig,
    /// Actuator effects.
    pub actuator: ActuatorConfig,
}

impl Default for RigidBodyConfig {
    fn default() -> Self {
        Self {
            substeps: 8,
            body: BodyConfig::default(),
            strut: StrutConfig::default(),
            actuator: ActuatorConfig::default(),
        }
    }
}

impl RigidBodyConfig {
    /// Rejects invalid values; paths relative to this section (e.g. `actuator.gain[0]`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.substeps == 0 {
            return Err(ConfigError::new("substeps", "must be >= 1, got 0"));
        }
        self.body.validate().map_err(|e| e.within("body"))?;
        self.strut.validate().map_err(|e| e.within("strut"))?;
        self.actuator.validate().map_err(|e| e.within("actuator"))
    }
}

/// Rigid-body coordinates of the QM body.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyState {
    /// Heave of the centre of mass `y_b` (m).
    pub heave: f64,
    /// Heave velocity `y_b'` (m/s).
    pub heave_rate: f64,
    /// Pitch `theta` (rad), positive = front end up.
    pub pitch: f64,
    /// Pitch rate `theta'` (rad/s).
    pub pitch_rate: f64,
}

/// Resolved per-channel constants.
#[derive(Debug, Clone, Copy)]
struct Channel {
    k: f64,
    k_cubic: f64,
    c: f64,
    rebound_ratio: f64,
    friction: f64,
    gain: f64,
    pole: f64,
    lag: f64,
    /// `exp(-h / (2 lag))` and `exp(-h / lag)` for the RK4 substep `h` (1 without lag).
    lag_decay: [f64; 2],
    v_max: f64,
    s_max: f64,
}

/// The rigid-body truth model (see the module documentation).
#[derive(Debug)]
pub struct RigidBodyTruth {
    ch: [Channel; N_CHANNELS],
    m3: f64,
    j: f64,
    l1: f64,
    l2: f64,
    v_switch: f64,
    v_friction: f64,
    substeps: usize,
    ts: f64,
    x: State,
    u_held: [f64; N_CHANNELS],
    delay_line: Vec<[f64; N_CHANNELS]>,
    delay_pos: usize,
    k: u64,
    sensors: SensorModel,
}

impl RigidBodyTruth {
    /// Builds the model for `params` and sample period `ts`.
    ///
    /// # Errors
    /// [`TruthError::Config`] for invalid values (paths relative to the section).
    pub fn new(
        cfg: &RigidBodyConfig,
        sensors: &SensorConfig,
        params: &QmParams,
        ts: f64,
    ) -> Result<Self, TruthError> {
        positive("ts", ts)?;
        cfg.validate()?;
        params.validate()?;
        sensors.validate()?;
        let (s, a) = (&cfg.strut, &cfg.actuator);
        let gain = a.gain.unwrap_or(params.actuator_gain);
        let pole = a.pole.unwrap_or(params.actuator_pole);
        let inf = [f64::INFINITY; 2];
        let v_max = a.velocity_limit.unwrap_or(inf);
        let s_max = a.stroke_limit.unwrap_or(inf);
        let h = ts / cfg.substeps as f64;
        let decay = |lag: f64, t: f64| if lag > 0.0 { (-t / lag).exp() } else { 1.0 };
        let ch = std::array::from_fn(|j| Channel {
            k: params.k3[j] * s.stiffness_scale[j],
            k_cubic: s.cubic_stiffness[j],
            c: params.c3[j] * s.damping_scale[j],
            rebound_ratio: s.rebound_ratio[j],
            friction: s.coulomb_friction[j],
            gain: gain[j],
            pole: pole[j],
            lag: a.lag[j],
            lag_decay: [decay(a.lag[j], 0.5 * h), decay(a.lag[j], h)],
            v_max: v_max[j],
            s_max: s_max[j],
        });
        Ok(Self {
            ch,
            m3: params.m3 * cfg.body.mass_scale,
            j: params.j * cfg.body.inertia_scale,
            l1: params.l1,
            l2: params.l2,
            v_switch: s.damping_switch_velocity,
            v_friction: s.friction_velocity,
            substeps: cfg.substeps,
            ts,
            x: [0.0; NX],
            u_held: [0.0; N_CHANNELS],
            delay_line: vec![[0.0; N_CHANNELS]; a.delay_samples],
            delay_pos: 0,
            k: 0,
            sensors: SensorModel::new(sensors, ts),
        })
    }

    /// Actuator displacements `[y31, y32]` (m).
    pub fn actuator_displacements(&self) -> [f64; 2] {
        [self.x[0], self.x[1]]
    }

    /// Actuator velocities `[y31', y32']` (m/s) at the current state and held input.
    pub fn actuator_velocities(&self) -> [f64; 2] {
        std::array::from_fn(|j| self.actuator_velocity(&self.x, &self.u_held, j))
    }

    /// Body coordinates.
    pub fn body_state(&self) -> BodyState {
        BodyState {
            heave: self.x[4],
            heave_rate: self.x[5],
            pitch: self.x[6],
            pitch_rate: self.x[7],
        }
    }

    /// Sets the body coordinates (actuator and lag states, time and held input unchanged).
    pub fn set_body_state(&mut self, b: BodyState) {
        self.x[4] = b.heave;
        self.x[5] = b.heave_rate;
        self.x[6] = b.pitch;
        self.x[7] = b.pitch_rate;
    }

    /// Sets the actuator displacements `[y31, y32]` (m), e.g. to start a test displaced.
    pub fn set_actuator_displacements(&mut self, y3: [f64; 2]) {
        self.x[0] = y3[0];
        self.x[1] = y3[1];
    }

    /// Body end displacements `[y_b31, y_b32]` (m).
    pub fn end_displacements(&self) -> [f64; 2] {
        self.ends(&self.x).0
    }

    /// Body end accelerations `[y_b31'', y_b32'']` (m/s^2) at the current state and held input.
    pub fn end_accelerations(&self) -> [f64; 2] {
        let dx = self.derivative(&self.x, &self.u_held);
        [dx[5] + self.l1 * dx[7], dx[5] - self.l2 * dx[7]]
    }

    /// Strut forces on the body `[F1, F2]` (N) at the current state and held input; equal to
    /// the load-cell readings `f`.
    pub fn strut_forces(&self) -> [f64; 2] {
        self.forces(&self.x, &self.u_held)
    }

    /// Mechanical energy of body and struts (J): `m3 y_b'^2 / 2 + J theta'^2 / 2 +
    /// sum_j (k3j delta_j^2 / 2 + k3j_cubic delta_j^4 / 4)`.
    pub fn mechanical_energy(&self) -> f64 {
        let (pos, _) = self.ends(&self.x);
        let mut e = 0.5 * self.m3 * self.x[5].powi(2) + 0.5 * self.j * self.x[7].powi(2);
        for ((c, &y3), &yb) in self.ch.iter().zip(&self.x[..N_CHANNELS]).zip(&pos) {
            let d = y3 - yb;
            e += 0.5 * c.k * d * d + 0.25 * c.k_cubic * d.powi(4);
        }
        e
    }

    /// End displacements and velocities of the body.
    fn ends(&self, x: &State) -> ([f64; 2], [f64; 2]) {
        (
            [x[4] + self.l1 * x[6], x[4] - self.l2 * x[6]],
            [x[5] + self.l1 * x[7], x[5] - self.l2 * x[7]],
        )
    }

    fn actuator_velocity(&self, x: &State, u: &[f64; N_CHANNELS], j: usize) -> f64 {
        let w = if self.ch[j].lag > 0.0 { x[2 + j] } else { u[j] };
        self.actuator_velocity_with(x, w, j)
    }

    /// `y3j'` for the valve command `w` (the lag output, or `u` without lag).
    fn actuator_velocity_with(&self, x: &State, w: f64, j: usize) -> f64 {
        let c = &self.ch[j];
        let v = (-c.pole * x[j] + c.gain * w).clamp(-c.v_max, c.v_max);
        if (x[j] >= c.s_max && v > 0.0) || (x[j] <= -c.s_max && v < 0.0) {
            0.0
        } else {
            v
        }
    }

    fn strut_force(&self, j: usize, delta: f64, v: f64) -> f64 {
        let c = &self.ch[j];
        let damping = if c.rebound_ratio == 1.0 {
            c.c
        } else {
            let sigma = 0.5 * (1.0 + (v / self.v_switch).tanh());
            c.c * (c.rebound_ratio + (1.0 - c.rebound_ratio) * sigma)
        };
        let mut f = c.k * delta + damping * v;
        if c.k_cubic != 0.0 {
            f += c.k_cubic * delta * delta * delta;
        }
        if c.friction != 0.0 {
            f += c.friction * (v / self.v_friction).tanh();
        }
        f
    }

    fn forces_with(&self, x: &State, v3: &[f64; 2]) -> [f64; 2] {
        let (pos, vel) = self.ends(x);
        std::array::from_fn(|j| self.strut_force(j, x[j] - pos[j], v3[j] - vel[j]))
    }

    fn forces(&self, x: &State, u: &[f64; N_CHANNELS]) -> [f64; 2] {
        let v3 = std::array::from_fn(|j| self.actuator_velocity(x, u, j));
        self.forces_with(x, &v3)
    }

    /// State derivative with the lag outputs `w` given: the lag states themselves are
    /// advanced in closed form by [`Self::rk4_substep`] (their derivative is left 0 here).
    fn derivative(&self, x: &State, w: &[f64; N_CHANNELS]) -> State {
        let v3: [f64; 2] = std::array::from_fn(|j| self.actuator_velocity_with(x, w[j], j));
        let f = self.forces_with(x, &v3);
        let mut dx = [0.0; NX];
        dx[..N_CHANNELS].copy_from_slice(&v3);
        dx[4] = x[5];
        dx[5] = (f[0] + f[1]) / self.m3;
        dx[6] = x[7];
        dx[7] = (self.l1 * f[0] - self.l2 * f[1]) / self.j;
        dx
    }

    /// One RK4 substep of length `h` with `u` held. The lag `tau w' = u - w` sees only the
    /// held `u`, so it is advanced exactly, `w(s) = u + (w0 - u) e^(-s/tau)`, and its
    /// values at the stage times feed the RK4 stages: stable for any `tau > 0` (explicit RK4
    /// on the lag alone would need `h < 2.785 tau`).
    fn rk4_substep(&self, x: &mut State, u: &[f64; N_CHANNELS], h: f64) {
        let w_at = |stage: usize| -> [f64; N_CHANNELS] {
            std::array::from_fn(|j| {
                let c = &self.ch[j];
                if c.lag > 0.0 {
                    let decay = if stage == 0 {
                        1.0
                    } else {
                        c.lag_decay[stage - 1]
                    };
                    u[j] + (x[2 + j] - u[j]) * decay
                } else {
                    u[j]
                }
            })
        };
        let (w0, w_half, w_end) = (w_at(0), w_at(1), w_at(2));
        let stage =
            |x: &State, k: &State, a: f64| -> State { std::array::from_fn(|i| x[i] + a * k[i]) };
        let k1 = self.derivative(x, &w0);
        let k2 = self.derivative(&stage(x, &k1, 0.5 * h), &w_half);
        let k3 = self.derivative(&stage(x, &k2, 0.5 * h), &w_half);
        let k4 = self.derivative(&stage(x, &k3, h), &w_end);
        for i in 0..NX {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        for j in 0..N_CHANNELS {
            if self.ch[j].lag > 0.0 {
                x[2 + j] = w_end[j];
            }
        }
        for (y3, c) in x.iter_mut().zip(&self.ch) {
            *y3 = y3.clamp(-c.s_max, c.s_max);
        }
    }
}

impl PhysicalSubstructure for RigidBodyTruth {
    fn n_channels(&self) -> usize {
        N_CHANNELS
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
        check_outputs(z2, f);
        z2.copy_from_slice(&self.x[..N_CHANNELS]);
        f.copy_from_slice(&self.forces(&self.x, &self.u_held));
    }

    fn advance(&mut self, u: &[f64]) -> Result<(), TruthError> {
        check_input(u, self.time())?;
        let u_now = [u[0], u[1]];
        self.u_held = if self.delay_line.is_empty() {
            u_now
        } else {
            let out = self.delay_line[self.delay_pos];
            self.delay_line[self.delay_pos] = u_now;
            self.delay_pos = (self.delay_pos + 1) % self.delay_line.len();
            out
        };
        let h = self.ts / self.substeps as f64;
        let mut x = self.x;
        let u_held = self.u_held;
        for _ in 0..self.substeps {
            self.rk4_substep(&mut x, &u_held, h);
        }
        self.x = x;
        self.k += 1;
        if self.x.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(TruthError::NonFinite { t: self.time() })
        }
    }

    fn reset(&mut self) {
        self.x = [0.0; NX];
        self.u_held = [0.0; N_CHANNELS];
        self.delay_line
            .iter_mut()
            .for_each(|v| *v = [0.0; N_CHANNELS]);
        self.delay_pos = 0;
        self.k = 0;
        self.sensors.reset();
    }
}
