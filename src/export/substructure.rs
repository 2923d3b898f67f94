//! The numerical substructure of a component plant as the computational side of an RTHS test
//! runs it, sample by sample: [`Substructure`], read from an export
//! ([`substructure_from_export`](super::substructure_from_export)) or made from a setup's
//! [`ComponentRig`]. One [`step`](Substructure::step) is what the simulated rig
//! ([`crate::sim::SimRig`]) does with the numerical substructure in one sample, in the same
//! order and with the same arithmetic, so a loop of the truth, this and a controller
//! reproduces `dss-nn run` bit for bit.
//!
//! # One sample `k` (`t_k = k ts`), SI units
//! In: the excitation at `t_k`, `t_k + ts/2` and `t_k + ts` (`d0`, `dm`, `d1`, `nd` values
//! each, in the excitation's unit: m/s² for a ground acceleration; the ZOH integration reads
//! only `d0`, the RK4 integration all three) and the load-cell reading `f[k]` (N, one per
//! interface DOF) measured at `t_k`.
//!
//! Out, all at `t_k` (before the step):
//! - `outputs`: the numerical substructure's outputs `C x_n[k] + D v[k-1]` (m): the interface
//!   displacements first (`z1[k]`, the target the transfer system must impose; the DSS error
//!   is `y = z1 - z2`), then its other outputs (floors of a structure);
//! - `target` (only when the interface outputs are displacements, else empty): the
//!   interface displacements `C_i x_n` (m), velocities `C_i A x_n` (m/s) and accelerations
//!   `C_i A² x_n + C_i A B v[k]` (m/s²), `n_interface` values each in this order; the first
//!   `2 n_interface` are the target state an `lqr-nn-inverse` controller reads;
//! - `reference`: the reference structure's outputs `C_r x_r[k] + D_r d0` (m; empty without
//!   one), the response the test is judged against.
//!
//! Then the state advances to `t_{k+1}` with `v[k] = [d; f[k - force_delay]]` (the force
//! reading `force_delay` samples old, zero before the first), the reference structure with
//! `d` alone. Before the first step every state and the force delay line are zero.

use nalgebra::DVector;

use crate::model::InterfaceKinematics;
use crate::sim::{ComponentRig, NumericalBlock};

/// Why a [`Substructure::step`] did nothing or stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum SubstructureError {
    /// A slice has the wrong length: nothing was done.
    #[error("{what} has {got} values, the substructure has {expected}")]
    Length {
        /// Which slice (`d0`, `dm`, `d1`, `force`, `outputs`, `target`, `reference`).
        what: &'static str,
        /// The substructure's count.
        expected: usize,
        /// The slice's length.
        got: usize,
    },
    /// An input is NaN or infinite: nothing was done.
    #[error("{what}[{index}] is not finite")]
    NonFiniteInput {
        /// Which input (`d0`, `dm`, `d1`, `force`).
        what: &'static str,
        /// The entry.
        index: usize,
    },
    /// The outputs of `t_k` were written but the state of `t_{k+1}` is not finite (a
    /// diverging loop): reset before stepping again.
    #[error("the numerical substructure's state became non-finite at sample {k}")]
    NonFiniteState {
        /// The sample whose step diverged.
        k: u64,
    },
}

/// The numerical substructure, its force delay line and the reference structure, stepped
/// once per sample (module docs). Stepping allocates nothing.
#[derive(Debug, Clone)]
pub struct Substructure {
    pub(super) ts: f64,
    pub(super) nd: usize,
    pub(super) ni: usize,
    pub(super) numerical: NumericalBlock,
    pub(super) reference: Option<NumericalBlock>,
    pub(super) kinematics: Option<InterfaceKinematics>,
    pub(super) force_delay: usize,
    /// The last `force_delay + 1` force readings, `ni` each.
    ring: Vec<f64>,
    /// `v[k-1]` (what the outputs of `t_k` are evaluated with), then `v[k]`.
    num_in: DVector<f64>,
    num_mid: Vec<f64>,
    num_end: Vec<f64>,
    k: u64,
}

impl Substructure {
    /// The substructure of a setup's component plant parts at the sample period `ts` (s).
    pub fn from_rig(rig: &ComponentRig, ts: f64) -> Self {
        Self::from_blocks(
            rig.numerical.clone(),
            rig.reference.clone(),
            rig.kinematics.clone(),
            rig.force_delay,
            rig.n_excitations,
            rig.n_interface,
            ts,
        )
    }

    pub(super) fn from_blocks(
        numerical: NumericalBlock,
        reference: Option<NumericalBlock>,
        kinematics: Option<InterfaceKinematics>,
        force_delay: usize,
        nd: usize,
        ni: usize,
        ts: f64,
    ) -> Self {
        let n_in = numerical.n_inputs();
        let mut s = Self {
            ts,
            nd,
            ni,
            numerical,
            reference,
            kinematics,
            force_delay,
            ring: vec![0.0; (force_delay + 1) * ni],
            num_in: DVector::zeros(n_in),
            num_mid: vec![0.0; n_in],
            num_end: vec![0.0; n_in],
            k: 0,
        };
        s.reset();
        s
    }

    /// Back to the state before the first step: every state, the delay line and the held
    /// inputs zero. Allocation-free.
    pub fn reset(&mut self) {
        self.numerical.reset();
        if let Some(r) = self.reference.as_mut() {
            r.reset();
        }
        self.ring.fill(0.0);
        self.num_in.fill(0.0);
        self.num_mid.fill(0.0);
        self.num_end.fill(0.0);
        self.k = 0;
    }

    /// Sample period (s).
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// Excitation channels `nd` (length of `d0`, `dm`, `d1`).
    pub fn n_excitations(&self) -> usize {
        self.nd
    }
    /// Interface DOFs (length of `force`).
    pub fn n_interface(&self) -> usize {
        self.ni
    }
    /// Outputs of the numerical substructure, interface displacements first.
    pub fn n_outputs(&self) -> usize {
        self.numerical.n_outputs()
    }
    /// Length of `target`: `3 n_interface` when the interface outputs are displacements,
    /// else 0.
    pub fn n_target(&self) -> usize {
        if self.kinematics.is_some() {
            3 * self.ni
        } else {
            0
        }
    }
    /// Outputs of the reference structure (0 without one).
    pub fn n_reference(&self) -> usize {
        self.reference.as_ref().map_or(0, NumericalBlock::n_outputs)
    }
    /// Samples between a load-cell reading and its use.
    pub fn force_delay(&self) -> usize {
        self.force_delay
    }
    /// Whether the integration reads the midpoint and end excitations (RK4).
    pub fn uses_stage_inputs(&self) -> bool {
        self.numerical.uses_stage_inputs()
    }
    /// Samples stepped since construction or [`reset`](Self::reset).
    pub fn steps(&self) -> u64 {
        self.k
    }
    /// The numerical substructure's state `x_n[k]`.
    pub fn state(&self) -> &DVector<f64> {
        self.numerical.state()
    }

    /// One sample (module docs): writes the outputs of `t_k` and advances to `t_{k+1}`.
    ///
    /// # Errors
    /// [`SubstructureError::Length`] or [`SubstructureError::NonFiniteInput`]: nothing done;
    /// [`SubstructureError::NonFiniteState`]: the outputs were written, the state diverged.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        d0: &[f64],
        dm: &[f64],
        d1: &[f64],
        force: &[f64],
        outputs: &mut [f64],
        target: &mut [f64],
        reference: &mut [f64],
    ) -> Result<(), SubstructureError> {
        let (nd, ni) = (self.nd, self.ni);
        for (what, got, expected) in [
            ("d0", d0.len(), nd),
            ("dm", dm.len(), nd),
            ("d1", d1.len(), nd),
            ("force", force.len(), ni),
            ("outputs", outputs.len(), self.n_outputs()),
            ("target", target.len(), self.n_target()),
            ("reference", reference.len(), self.n_reference()),
        ] {
            if got != expected {
                return Err(SubstructureError::Length {
                    what,
                    expected,
                    got,
                });
            }
        }
        for (what, values) in [("d0", d0), ("dm", dm), ("d1", d1), ("force", force)] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                return Err(SubstructureError::NonFiniteInput { what, index });
            }
        }
        // the outputs of t_k with the inputs of the previous sample (as the rig reads them)
        self.numerical.output(self.num_in.as_slice(), outputs);
        if let Some(r) = self.reference.as_ref() {
            r.output(d0, reference);
        }
        let slots = self.force_delay + 1;
        let now = (self.k as usize % slots) * ni;
        self.ring[now..now + ni].copy_from_slice(force);
        // v[k] = [d0; the force reading released now]
        self.num_in.as_mut_slice()[..nd].copy_from_slice(d0);
        if self.k as usize >= self.force_delay {
            let old = ((self.k as usize - self.force_delay) % slots) * ni;
            self.num_in.as_mut_slice()[nd..nd + ni].copy_from_slice(&self.ring[old..old + ni]);
        } else {
            self.num_in.as_mut_slice()[nd..nd + ni].fill(0.0);
        }
        if let Some(kin) = self.kinematics.as_ref() {
            let state = self.numerical.state();
            for i in 0..ni {
                (target[i], target[ni + i], target[2 * ni + i]) =
                    kin.at(i, state, self.num_in.as_slice());
            }
        }
        let staged = self.numerical.uses_stage_inputs();
        if staged {
            let n = self.num_in.len();
            self.num_mid[..nd].copy_from_slice(dm);
            self.num_end[..nd].copy_from_slice(d1);
            self.num_mid[nd..n].copy_from_slice(&self.num_in.as_slice()[nd..n]);
            self.num_end[nd..n].copy_from_slice(&self.num_in.as_slice()[nd..n]);
        }
        self.numerical
            .advance(self.num_in.as_slice(), &self.num_mid, &self.num_end);
        if let Some(r) = self.reference.as_mut() {
            if staged {
                r.advance(d0, dm, d1);
            } else {
                r.advance(d0, d0, d0);
            }
        }
        let k = self.k;
        self.k += 1;
        let finite =
            self.numerical.is_finite() && self.reference.as_ref().is_none_or(|r| r.is_finite());
        if finite {
            Ok(())
        } else {
            Err(SubstructureError::NonFiniteState { k })
        }
    }
}
