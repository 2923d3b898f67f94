//! A simulated rig behind [`RigIo`]: excitation, numerical substructure and truth model,
//! stepped exactly as [`crate::sim::run::run_controller`] steps them.
//!
//! [`RigIo::read`] at sample `k`: `d[k]` from the signal at `t_k = k ts`, the truth's
//! measured `z2[k]` and interface force `f[k]` (held input `u[k-1]`), and
//! `z1[k] = C_n x_n[k]` of the numerical substructure. [`RigIo::write`]: the numerical
//! substructure advances with `[d[k]; f[k]]` (QM) or `[d[k]; u[k]]` (`tf` plants), the truth
//! with `u[k]` held over `[t_k, t_{k+1}]`.

use nalgebra::DVector;

use super::runner::RigIo;
use crate::lti::DiscreteBlock;
use crate::scenario::PlantKind;
use crate::signal::Excitation;
use crate::sim::setup::Setup;
use crate::truth::{PhysicalSubstructure, TruthError};

/// The simulated rig: truth + numerical substructure + excitation, with a preallocated
/// record of `d`, `y = z1 - z2` and `u`.
pub struct SimulatedRig {
    truth: Box<dyn PhysicalSubstructure>,
    signal: Box<dyn Excitation>,
    numerical: DiscreteBlock,
    plant: PlantKind,
    ts: f64,
    nd: usize,
    ny: usize,
    nu: usize,
    d: DVector<f64>,
    f: Vec<f64>,
    z1: DVector<f64>,
    num_in: DVector<f64>,
    y_rec: Vec<Vec<f64>>,
    u_rec: Vec<Vec<f64>>,
    capacity: usize,
}

impl SimulatedRig {
    /// A rig for `setup` with the given truth and signal (both reset here), recording up
    /// to `capacity` samples of `y` and `u` (recording stops silently beyond that: the
    /// record never reallocates).
    pub fn new(
        setup: &Setup,
        mut truth: Box<dyn PhysicalSubstructure>,
        signal: Box<dyn Excitation>,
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
            plant: setup.scenario.plant,
            ts: setup.scenario.sample_time,
            nd,
            ny,
            nu,
            d: DVector::zeros(nd),
            f: vec![0.0; ny],
            z1: DVector::zeros(ny),
            num_in,
            y_rec: cols(ny),
            u_rec: cols(nu),
            capacity,
        }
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
}

impl RigIo for SimulatedRig {
    type Error = TruthError;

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
    ) -> Result<(), TruthError> {
        let t = k as f64 * self.ts;
        self.signal.eval(t, self.d.as_mut_slice());
        d.copy_from_slice(self.d.as_slice());
        self.truth.measure(z2, &mut self.f);
        self.numerical
            .output(self.num_in.as_slice(), self.z1.as_mut_slice());
        z1.copy_from_slice(self.z1.as_slice());
        if self.y_rec.first().is_some_and(|c| c.len() < self.capacity) {
            for (i, col) in self.y_rec.iter_mut().enumerate() {
                col.push(z1[i] - z2[i]);
            }
        }
        Ok(())
    }

    fn write(&mut self, _k: u64, u: &[f64]) -> Result<(), TruthError> {
        let (nd, nu) = (self.nd, self.nu);
        self.num_in.rows_mut(0, nd).copy_from(&self.d);
        match self.plant {
            PlantKind::Qm => {
                for (i, f) in self.f.iter().enumerate() {
                    self.num_in[nd + i] = *f;
                }
            }
            PlantKind::Tf => {
                self.num_in.rows_mut(nd, nu).copy_from_slice(u);
            }
        }
        self.numerical.advance(self.num_in.as_slice());
        if self.u_rec.first().is_some_and(|c| c.len() < self.capacity) {
            for (i, col) in self.u_rec.iter_mut().enumerate() {
                col.push(u[i]);
            }
        }
        self.truth.advance(u)
    }
}
