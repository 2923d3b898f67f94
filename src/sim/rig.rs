//! The simulated rig: the rig side of one sample (excitation -> physical substructure ->
//! numerical substructure), the one implementation used by the simulation loop
//! ([`super::executor`]), loopback runs through [`FixedRateRunner`](crate::realtime::FixedRateRunner)
//! and the examples.
//!
//! Sample `k` (`t_k = k ts`):
//! - [`RigIo::read`]: `d[k]` from the signal at `t_k`; the truth's measured `z2[k]` and
//!   interface force `f[k]` (computed with the held input `u[k-1]`, see [`crate::truth`]);
//!   `z1[k] = C_n x_n[k] + D_n v[k-1]` of the numerical substructure.
//! - [`RigIo::write`] of `u[k]`: the numerical substructure advances with `v[k] = [d[k]; f[k]]`
//!   (QM: the measured interface force, [`Coupling::Force`]) or `v[k] = [d[k]; u[k]]` (`tf`
//!   plants, `z1 = G1 d - G0 u`, [`Coupling::Control`]), then the truth with `u[k]` held over
//!   `[t_k, t_{k+1}]` (zero-order hold).
//!
//! A component plant ([`ComponentRig`], `plant = "components"`) adds, in the order of the vRTHS
//! benchmark's sample (Silva et al. 2020): the load-cell reading `f[k]` reaches the numerical
//! substructure after `force_delay` samples (`v[k] = [d; f[k - delay]]`, zero before); the
//! numerical substructure may be stepped by RK4 with the excitation at the stage times; the
//! reference structure is stepped with the excitation alongside; and the transfer system may
//! be ideal ([`SimRig::ideal`]): the specimen follows the numerical substructure's interface
//! displacement exactly, `z2 = z1` plus sensor noise, and the load cell reads
//! `f = m_e ẍ + c_e ẋ + k_e x` of that motion (plus noise).

use nalgebra::DVector;

use crate::realtime::RigIo;
use crate::signal::Excitation;
use crate::truth::{PhysicalSubstructure, SensorModel, TruthError};

use super::components::{ComponentRig, IdealSpec, NumericalBlock};
use super::setup::Setup;
use crate::model::InterfaceKinematics;

/// What the numerical substructure receives besides the excitation `d`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coupling {
    /// The measured interface force `f` of the physical substructure (QM: load cells).
    Force,
    /// The control `u` itself (a general DSS given as `G0`, `G1`, `G2`).
    Control,
}

/// Why the simulated rig could not advance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigError {
    /// The truth model failed (non-finite input or state, a limit exceeded).
    #[error("truth model: {0}")]
    Truth(#[from] TruthError),
    /// The numerical substructure's state became non-finite.
    #[error("non-finite numerical-substructure state")]
    NonFiniteNumerical,
    /// The target state was asked of a rig that has none (or with the wrong length).
    #[error(
        "no target state: the numerical substructure's interface outputs are not displacements, or not a component plant"
    )]
    NoTarget,
}

/// The physical side of the rig: a truth model, or the ideal transfer system.
enum Physical<'a> {
    Truth(&'a mut dyn PhysicalSubstructure),
    Ideal(Box<(IdealSpec, SensorModel)>),
}

/// The rig's state does not determine the state of the design model (36)
/// ([`SimRig::plant_state`]): why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("no plant state of (36) in this rig: {0}")]
pub struct NoPlantState(pub &'static str);

/// The simulated rig (module docs): the truth and the signal are borrowed, so one pair can
/// serve several controllers (the rig resets the truth when it is made). Optionally records
/// `y = z1 - z2` and `u` into buffers preallocated by [`SimRig::with_record`].
pub struct SimRig<'a> {
    physical: Physical<'a>,
    signal: &'a dyn Excitation,
    numerical: NumericalBlock,
    reference: Option<NumericalBlock>,
    coupling: Coupling,
    ts: f64,
    nd: usize,
    ny: usize,
    nu: usize,
    d: DVector<f64>,
    d_mid: Vec<f64>,
    d_end: Vec<f64>,
    f: Vec<f64>,
    /// Ring of the last `force_delay + 1` force readings, `ny` each.
    f_ring: Vec<f64>,
    force_delay: usize,
    num_in: DVector<f64>,
    num_mid: Vec<f64>,
    num_end: Vec<f64>,
    outputs: Vec<f64>,
    ref_out: Vec<f64>,
    y_rec: Vec<Vec<f64>>,
    u_rec: Vec<Vec<f64>>,
    capacity: usize,
    /// States of `x0`, `x1`, `x2` in (36).
    block_sizes: [usize; 3],
    /// The interface kinematics of a component plant's numerical substructure (the target's
    /// state, [`SimRig::target_state`]), and the inputs it is evaluated with.
    kinematics: Option<InterfaceKinematics>,
    target_in: Vec<f64>,
    /// A component plant's rig (its samples carry `f_m` and `u_da`).
    component: bool,
}

impl<'a> SimRig<'a> {
    /// A rig for `setup` with the given truth and signal; the truth and the numerical
    /// substructure start from their zero states.
    pub fn new(
        setup: &Setup,
        truth: &'a mut dyn PhysicalSubstructure,
        signal: &'a dyn Excitation,
    ) -> Self {
        Self::with_record(setup, truth, signal, 0)
    }

    /// As [`SimRig::new`], recording up to `capacity` samples of `y` and `u` (recording stops
    /// silently beyond that: the record never reallocates).
    pub fn with_record(
        setup: &Setup,
        truth: &'a mut dyn PhysicalSubstructure,
        signal: &'a dyn Excitation,
        capacity: usize,
    ) -> Self {
        truth.reset();
        Self::build(
            setup,
            setup.components.as_ref(),
            Physical::Truth(truth),
            signal,
            capacity,
        )
    }

    /// As [`SimRig::new`] with the rig-side parts `parts` of a component plant instead of
    /// the setup's (a sweep sample's, from [`Setup::component_rig_of`]; `None` for the other
    /// plants).
    pub fn with_parts(
        setup: &Setup,
        parts: Option<&ComponentRig>,
        truth: &'a mut dyn PhysicalSubstructure,
        signal: &'a dyn Excitation,
    ) -> Self {
        truth.reset();
        Self::build(setup, parts, Physical::Truth(truth), signal, 0)
    }

    /// A rig of a component plant with the ideal transfer system (module docs) and the
    /// sensors `sensors`.
    ///
    /// # Errors
    /// A message when the plant has no ideal transfer system (not a component plant, or a
    /// numerical substructure whose interface outputs are not displacements).
    pub fn ideal(
        setup: &Setup,
        parts: &ComponentRig,
        sensors: SensorModel,
        signal: &'a dyn Excitation,
    ) -> Result<Self, String> {
        let spec = parts.ideal.clone().ok_or_else(|| {
            "the ideal transfer system needs a numerical substructure whose interface outputs are displacements (C B = 0)".to_string()
        })?;
        let mut sensors = sensors;
        sensors.reset();
        Ok(Self::build(
            setup,
            Some(parts),
            Physical::Ideal(Box::new((spec, sensors))),
            signal,
            0,
        ))
    }

    fn build(
        setup: &Setup,
        parts: Option<&ComponentRig>,
        physical: Physical<'a>,
        signal: &'a dyn Excitation,
        capacity: usize,
    ) -> Self {
        let cl = &setup.closed_loop;
        let (nd, ny, nu) = cl.channels();
        let (mut numerical, mut reference, force_delay) = match parts {
            Some(p) => (p.numerical.clone(), p.reference.clone(), p.force_delay),
            None => (NumericalBlock::Zoh(setup.numerical.clone()), None, 0),
        };
        let kinematics = parts.and_then(|p| p.kinematics.clone());
        numerical.reset();
        if let Some(r) = reference.as_mut() {
            r.reset();
        }
        let n_in = numerical.n_inputs();
        let n_out = numerical.n_outputs();
        let n_ref = reference.as_ref().map_or(0, |r| r.n_outputs());
        let cols = |n: usize| (0..n).map(|_| Vec::with_capacity(capacity)).collect();
        Self {
            physical,
            signal,
            numerical,
            reference,
            coupling: setup.coupling(),
            ts: setup.scenario.sample_time,
            nd,
            ny,
            nu,
            d: DVector::zeros(nd),
            d_mid: vec![0.0; nd],
            d_end: vec![0.0; nd],
            f: vec![0.0; ny],
            f_ring: vec![0.0; (force_delay + 1) * ny],
            force_delay,
            num_in: DVector::zeros(n_in),
            num_mid: vec![0.0; n_in],
            num_end: vec![0.0; n_in],
            outputs: vec![0.0; n_out],
            ref_out: vec![0.0; n_ref],
            y_rec: cols(ny),
            u_rec: cols(nu),
            capacity,
            block_sizes: setup.plant.augmented().block_sizes,
            kinematics,
            target_in: vec![0.0; n_in],
            component: parts.is_some(),
        }
    }

    /// `true` for a component plant's rig (`plant = "components"`): its samples report the
    /// force the numerical substructure receives ([`SimRig::fed_force`]) and the command
    /// the transfer system applies ([`SimRig::applied_command`]).
    pub fn is_component(&self) -> bool {
        self.component
    }

    /// The interface force `f_m` the numerical substructure receives with
    /// [`RigIo::write`] of sample `k` (after [`RigIo::read`] of `k`): the load-cell
    /// reading of `force_delay` samples before, sensor noise and converter included (zero
    /// before the first reading); `ny` entries. Allocation-free.
    ///
    /// # Panics
    /// If `out` does not have `ny` entries.
    pub fn fed_force(&self, k: u64, out: &mut [f64]) {
        match self.ring_slot(k, self.force_delay) {
            Some(slot) => out.copy_from_slice(&self.f_ring[slot..slot + self.ny]),
            None => out.fill(0.0),
        }
    }

    /// The command `u_da` the physical side applies for the command `u`: after the truth's
    /// D/A converter ([`PhysicalSubstructure::applied_command`]: saturation at
    /// `±command_span`, then the quantizer); `u` itself for the ideal transfer system,
    /// which has no converter. Allocation-free.
    ///
    /// # Panics
    /// If `u` and `out` differ in length.
    pub fn applied_command(&self, u: &[f64], out: &mut [f64]) {
        match &self.physical {
            Physical::Truth(t) => t.applied_command(u, out),
            Physical::Ideal(..) => out.copy_from_slice(u),
        }
    }

    /// The target's state at `t_k` (after [`RigIo::read`] of sample `k`, before its
    /// [`RigIo::write`]): the interface displacements `x` (`= z1[k]`), velocities `v` and
    /// accelerations `a` of a component plant's numerical substructure, from its state and
    /// the inputs acting at `t_k` (`d[k]` and the force reading the delay line releases now),
    /// as the RTHS integrator has them: `C_i x`, `C_i A x`, `C_i A² x + C_i A B v`.
    ///
    /// # Errors
    /// [`NoPlantState`] when the rig has no interface kinematics (not a component plant, or
    /// interface outputs that are not displacements) or a slice has the wrong length.
    /// Allocation-free.
    pub fn target_state(
        &mut self,
        k: u64,
        x: &mut [f64],
        v: &mut [f64],
        a: &mut [f64],
    ) -> Result<(), NoPlantState> {
        let (nd, ny) = (self.nd, self.ny);
        if self.kinematics.is_none() {
            return Err(NoPlantState(
                "the target's velocity and acceleration need a component plant whose interface outputs are displacements",
            ));
        }
        if x.len() != ny || v.len() != ny || a.len() != ny {
            return Err(NoPlantState("target state: channel counts differ"));
        }
        self.target_in[..nd].copy_from_slice(self.d.as_slice());
        match self.ring_slot(k, self.force_delay) {
            Some(slot) => {
                self.target_in[nd..nd + ny].copy_from_slice(&self.f_ring[slot..slot + ny])
            }
            None => self.target_in[nd..nd + ny].fill(0.0),
        }
        let Some(kin) = self.kinematics.as_ref() else {
            return Err(NoPlantState("no interface kinematics"));
        };
        let state = self.numerical.state();
        for i in 0..ny {
            (x[i], v[i], a[i]) = kin.at(i, state, &self.target_in);
        }
        Ok(())
    }

    /// The target state `r[k] = [x_t; ẋ_t]` at `t_k` (after [`RigIo::read`] of sample `k`):
    /// the numerical substructure's interface displacements `C_i x_n[k]`, then velocities
    /// `C_i A x_n[k]`, exact (no sensor), `2 ny` entries. `false` (and `target` untouched)
    /// when the rig has no such state (not a component plant, interface outputs that are not
    /// displacements) or `target` has the wrong length. Allocation-free.
    pub fn target_vector(&self, target: &mut [f64]) -> bool {
        let Some(k) = &self.kinematics else {
            return false;
        };
        let ni = k.disp.nrows();
        if target.len() != 2 * ni {
            return false;
        }
        let x = self.numerical.state().as_slice();
        for i in 0..ni {
            (target[i], target[ni + i]) = k.displacement_velocity(i, x);
        }
        true
    }

    /// The state `x_p[k] = [x0; x1; x2]` of the design model (36) that the simulated rig is
    /// in at `t_k` (after [`RigIo::read`] of sample `k`, before its [`RigIo::write`]), where
    /// the rig's state determines it: a `tf` plant ([`Coupling::Control`]), whose numerical
    /// substructure is the realization of `[G1, -G0]` with state `[x1; x0]` (`-G0` negates
    /// the output, not the state) driven by `[d; u]`, and whose `dss-linear` truth is the
    /// realization of `G2` (state `x2`, [`PhysicalSubstructure::g2_state`]): the same
    /// realizations (36) stacks. On the QM rig there is no such map (the wheels carry the
    /// sum of what (36) holds as `x1` and `G0`'s wheel states).
    ///
    /// # Errors
    /// [`NoPlantState`] for a QM rig or a truth without `G2`'s state, or a
    /// wrong length of `x_p`. Allocation-free.
    pub fn plant_state(&self, x_p: &mut [f64]) -> Result<(), NoPlantState> {
        let [n0, n1, n2] = self.block_sizes;
        if self.coupling != Coupling::Control {
            return Err(NoPlantState(
                "the numerical substructure is driven by the measured force (QM rig)",
            ));
        }
        let Physical::Truth(truth) = &self.physical else {
            return Err(NoPlantState("the ideal transfer system has no state of G2"));
        };
        let x2 = truth
            .g2_state()
            .ok_or(NoPlantState("the truth model is not the realization of G2"))?;
        let num = self.numerical.state().as_slice();
        if x_p.len() != n0 + n1 + n2 || x2.len() != n2 || num.len() != n1 + n0 {
            return Err(NoPlantState("state counts of the rig and of (36) differ"));
        }
        x_p[..n0].copy_from_slice(&num[n1..]);
        x_p[n0..n0 + n1].copy_from_slice(&num[..n1]);
        x_p[n0 + n1..].copy_from_slice(x2);
        Ok(())
    }

    /// Recorded DSS error `y[k]`, one vector per channel.
    pub fn y(&self) -> &[Vec<f64>] {
        &self.y_rec
    }
    /// Recorded control `u[k]`, one vector per channel.
    pub fn u(&self) -> &[Vec<f64>] {
        &self.u_rec
    }
    /// Sample period (s).
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// Number of samples the signal lasts, `round(duration / ts) + 1`.
    pub fn signal_samples(&self) -> usize {
        (self.signal.duration() / self.ts).round() as usize + 1
    }
    /// Number of channels of the truth model (outputs `z2`).
    pub fn truth_channels(&self) -> usize {
        match &self.physical {
            Physical::Truth(t) => t.n_channels(),
            Physical::Ideal(..) => self.ny,
        }
    }
    /// Number of channels of the signal (excitation `d`).
    pub fn signal_channels(&self) -> usize {
        self.signal.n_channels()
    }
    /// All outputs of the numerical substructure at the last [`RigIo::read`] (the interface
    /// outputs `z1` first; more for a component plant's structure).
    pub fn outputs(&self) -> &[f64] {
        &self.outputs
    }
    /// The reference structure's outputs at the last [`RigIo::read`] (empty without one).
    pub fn reference(&self) -> &[f64] {
        &self.ref_out
    }

    /// The force reading of `lag` samples ago in the ring (zero before the first reading).
    fn ring_slot(&self, k: u64, lag: usize) -> Option<usize> {
        let k = k as usize;
        (k >= lag).then(|| ((k - lag) % (self.force_delay + 1)) * self.ny)
    }

    /// The force entries of the numerical substructure's input: the reading of
    /// `force_delay` samples before `k` (zero before the first).
    fn load_delayed_force(&mut self, k: u64) {
        let (nd, ny) = (self.nd, self.ny);
        match self.ring_slot(k, self.force_delay) {
            Some(slot) => {
                for i in 0..ny {
                    self.num_in[nd + i] = self.f_ring[slot + i];
                }
            }
            None => self.num_in.rows_mut(nd, ny).fill(0.0),
        }
    }
}

impl RigIo for SimRig<'_> {
    type Error = RigError;

    fn n_excitation(&self) -> usize {
        self.nd
    }
    fn n_error(&self) -> usize {
        self.ny
    }
    fn n_control(&self) -> usize {
        self.nu
    }
    fn n_target(&self) -> usize {
        self.kinematics.as_ref().map_or(0, |k| 2 * k.disp.nrows())
    }
    fn read_target(&mut self, _k: u64, target: &mut [f64]) -> Result<(), RigError> {
        if self.target_vector(target) {
            Ok(())
        } else {
            Err(RigError::NoTarget)
        }
    }

    fn read(
        &mut self,
        k: u64,
        d: &mut [f64],
        z1: &mut [f64],
        z2: &mut [f64],
    ) -> Result<(), RigError> {
        let t = k as f64 * self.ts;
        self.signal.eval(t, self.d.as_mut_slice());
        d.copy_from_slice(self.d.as_slice());
        match &mut self.physical {
            Physical::Truth(truth) => truth.measure(z2, &mut self.f),
            Physical::Ideal(..) => {}
        }
        self.numerical
            .output(self.num_in.as_slice(), &mut self.outputs);
        z1.copy_from_slice(&self.outputs[..self.ny]);
        if matches!(self.physical, Physical::Ideal(_)) {
            // the inputs acting at t_k: d[k] and the force the delay line releases now (without
            // a delay that force is the one being computed: `IdealSpec::forces` solves for it)
            self.num_in.rows_mut(0, self.nd).copy_from(&self.d);
            self.load_delayed_force(k);
        }
        let nd = self.nd;
        if let Physical::Ideal(ideal) = &mut self.physical {
            let (spec, sensors) = &mut **ideal;
            spec.forces(
                self.numerical.state(),
                self.num_in.as_mut_slice(),
                nd,
                z2,
                &mut self.f,
            );
            sensors.apply(z2, &mut self.f);
        }
        if let Some(r) = self.reference.as_ref() {
            r.output(self.d.as_slice(), &mut self.ref_out);
        }
        if let Some(slot) = self.ring_slot(k, 0) {
            self.f_ring[slot..slot + self.ny].copy_from_slice(&self.f);
        }
        if self.y_rec.first().is_some_and(|c| c.len() < self.capacity) {
            for (i, col) in self.y_rec.iter_mut().enumerate() {
                col.push(z1[i] - z2[i]);
            }
        }
        Ok(())
    }

    /// Advances the numerical substructure (and the reference structure), then the truth; a
    /// truth failure is reported before a non-finite numerical state.
    fn write(&mut self, k: u64, u: &[f64]) -> Result<(), RigError> {
        let (nd, nu) = (self.nd, self.nu);
        self.num_in.rows_mut(0, nd).copy_from(&self.d);
        match self.coupling {
            Coupling::Force => self.load_delayed_force(k),
            Coupling::Control => {
                self.num_in.rows_mut(nd, nu).copy_from_slice(u);
            }
        }
        let staged = self.numerical.uses_stage_inputs();
        if staged {
            let t = k as f64 * self.ts;
            self.signal.eval(t + 0.5 * self.ts, &mut self.d_mid);
            self.signal.eval(t + self.ts, &mut self.d_end);
            let n = self.num_in.len();
            self.num_mid[..nd].copy_from_slice(&self.d_mid);
            self.num_end[..nd].copy_from_slice(&self.d_end);
            self.num_mid[nd..n].copy_from_slice(&self.num_in.as_slice()[nd..n]);
            self.num_end[nd..n].copy_from_slice(&self.num_in.as_slice()[nd..n]);
        }
        self.numerical
            .advance(self.num_in.as_slice(), &self.num_mid, &self.num_end);
        if let Some(r) = self.reference.as_mut() {
            if staged {
                r.advance(self.d.as_slice(), &self.d_mid, &self.d_end);
            } else {
                r.advance(self.d.as_slice(), self.d.as_slice(), self.d.as_slice());
            }
        }
        if self.u_rec.first().is_some_and(|c| c.len() < self.capacity) {
            for (i, col) in self.u_rec.iter_mut().enumerate() {
                col.push(u[i]);
            }
        }
        if let Physical::Truth(truth) = &mut self.physical {
            truth.advance(u)?;
        }
        if !self.numerical.is_finite() {
            return Err(RigError::NonFiniteNumerical);
        }
        Ok(())
    }
}
