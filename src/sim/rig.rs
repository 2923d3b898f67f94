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

use nalgebra::DVector;

use crate::lti::DiscreteBlock;
use crate::realtime::RigIo;
use crate::signal::Excitation;
use crate::truth::{PhysicalSubstructure, TruthError};

use super::setup::Setup;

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
    /// The truth model failed (non-finite input or state).
    #[error("truth model: {0}")]
    Truth(#[from] TruthError),
    /// The numerical substructure's state became non-finite.
    #[error("non-finite numerical-substructure state")]
    NonFiniteNumerical,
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
    truth: &'a mut dyn PhysicalSubstructure,
    signal: &'a dyn Excitation,
    numerical: DiscreteBlock,
    coupling: Coupling,
    ts: f64,
    nd: usize,
    ny: usize,
    nu: usize,
    d: DVector<f64>,
    f: Vec<f64>,
    num_in: DVector<f64>,
    y_rec: Vec<Vec<f64>>,
    u_rec: Vec<Vec<f64>>,
    capacity: usize,
    /// States of `x0`, `x1`, `x2` in (36).
    block_sizes: [usize; 3],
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
        let cl = &setup.closed_loop;
        let (nu, nd, ny) = (cl.b_u.ncols(), cl.b_d.ncols(), cl.c.nrows());
        truth.reset();
        let mut numerical = setup.numerical.clone();
        numerical.reset();
        let num_in = DVector::zeros(numerical.n_inputs());
        let cols = |n: usize| (0..n).map(|_| Vec::with_capacity(capacity)).collect();
        Self {
            truth,
            signal,
            numerical,
            coupling: setup.coupling(),
            ts: setup.scenario.sample_time,
            nd,
            ny,
            nu,
            d: DVector::zeros(nd),
            f: vec![0.0; ny],
            num_in,
            y_rec: cols(ny),
            u_rec: cols(nu),
            capacity,
            block_sizes: setup.plant.augmented().block_sizes,
        }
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
        let x2 = self
            .truth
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
        self.truth.n_channels()
    }
    /// Number of channels of the signal (excitation `d`).
    pub fn signal_channels(&self) -> usize {
        self.signal.n_channels()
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
        self.truth.measure(z2, &mut self.f);
        self.numerical.output(self.num_in.as_slice(), z1);
        if self.y_rec.first().is_some_and(|c| c.len() < self.capacity) {
            for (i, col) in self.y_rec.iter_mut().enumerate() {
                col.push(z1[i] - z2[i]);
            }
        }
        Ok(())
    }

    /// Advances the numerical substructure, then the truth; a truth failure is reported
    /// before a non-finite numerical state.
    fn write(&mut self, _k: u64, u: &[f64]) -> Result<(), RigError> {
        let (nd, nu) = (self.nd, self.nu);
        self.num_in.rows_mut(0, nd).copy_from(&self.d);
        match self.coupling {
            Coupling::Force => {
                for (i, f) in self.f.iter().enumerate() {
                    self.num_in[nd + i] = *f;
                }
            }
            Coupling::Control => {
                self.num_in.rows_mut(nd, nu).copy_from_slice(u);
            }
        }
        self.numerical.advance(self.num_in.as_slice());
        if self.u_rec.first().is_some_and(|c| c.len() < self.capacity) {
            for (i, col) in self.u_rec.iter_mut().enumerate() {
                col.push(u[i]);
            }
        }
        self.truth.advance(u)?;
        if !self.numerical.is_finite() {
            return Err(RigError::NonFiniteNumerical);
        }
        Ok(())
    }
}
