//! A continuous LTI block `ẋ = A x + B v(t)`, `y = C x + D v` stepped by one classical
//! fourth-order Runge-Kutta step per sample: the integration of the vRTHS benchmark's
//! numerical substructure (Silva et al. 2020), with the input evaluated at the stage times.
//!
//! One step of length `h` from `t_k` with the inputs `v0 = v(t_k)`, `vm = v(t_k + h/2)`,
//! `v1 = v(t_k + h)`:
//! `k1 = A x + B v0`, `k2 = A (x + h/2 k1) + B vm`, `k3 = A (x + h/2 k2) + B vm`,
//! `k4 = A (x + h k3) + B v1`, `x <- x + h/6 (k1 + 2 k2 + 2 k3 + k4)`.
//! A held input is `v0 = vm = v1`; a linearly interpolated one has `vm = (v0 + v1)/2`. The
//! local error is `O(h⁵)` (`O(h⁴)` over a run): at the benchmark's 4096 Hz and structural
//! modes below 30 Hz, `(ω h)⁵/120 ≈ 1e-12` per step. Stepping allocates nothing.

use nalgebra::{DMatrix, DVector};

use super::{LtiError, StateSpace, TimeBase};

/// An RK4-stepped continuous block with its state and scratch (module docs).
#[derive(Debug, Clone)]
pub struct Rk4Block {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    h: f64,
    x: DVector<f64>,
    k: [DVector<f64>; 4],
    tmp: DVector<f64>,
}

impl Rk4Block {
    /// The block of a continuous system stepped with `h` (s).
    ///
    /// # Errors
    /// [`LtiError::Dimension`] for a discrete system or a non-positive step.
    pub fn new(sys: &StateSpace, h: f64) -> Result<Self, LtiError> {
        if sys.time() != TimeBase::Continuous || !(h > 0.0 && h.is_finite()) {
            return Err(LtiError::Dimension {
                what: "RK4 block",
                expected: "a continuous system and a finite step > 0".into(),
                got: format!("{:?}, h = {h}", sys.time()),
            });
        }
        let n = sys.n_states();
        let z = || DVector::zeros(n);
        Ok(Self {
            a: sys.a().clone(),
            b: sys.b().clone(),
            c: sys.c().clone(),
            d: sys.d().clone(),
            h,
            x: z(),
            k: [z(), z(), z(), z()],
            tmp: z(),
        })
    }

    /// The continuous state matrix `A`.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// The continuous input matrix `B`.
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// The output matrix `C`.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// The feedthrough `D`.
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// The step `h` (s).
    pub fn step_length(&self) -> f64 {
        self.h
    }
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }
    /// The state `x(t_k)`.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }
    /// Sets the state to zero.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
    }
    /// True when every state entry is finite.
    pub fn is_finite(&self) -> bool {
        self.x.iter().all(|v| v.is_finite())
    }

    /// `y = C x + D v` at the current state.
    pub fn output(&self, v: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate() {
            let mut s = 0.0;
            for j in 0..self.x.len() {
                s += self.c[(i, j)] * self.x[j];
            }
            for (j, vj) in v.iter().enumerate() {
                s += self.d[(i, j)] * vj;
            }
            *yi = s;
        }
    }

    /// `out = A (x + w kk) + B v` (`kk = None`: `A x + B v`).
    fn slope(&mut self, stage: usize, prev: Option<(usize, f64)>, v: &[f64]) {
        self.tmp.copy_from(&self.x);
        if let Some((p, w)) = prev {
            self.tmp.axpy(w, &self.k[p], 1.0);
        }
        let out = &mut self.k[stage];
        out.gemv(1.0, &self.a, &self.tmp, 0.0);
        for (j, vj) in v.iter().enumerate() {
            if *vj != 0.0 {
                out.axpy(*vj, &self.b.column(j), 1.0);
            }
        }
    }

    /// One RK4 step over `[t_k, t_k + h]` with the inputs at the start, the midpoint and the
    /// end (module docs).
    ///
    /// # Panics
    /// If an input slice does not have [`Self::n_inputs`] entries (a programmer error).
    pub fn advance(&mut self, v0: &[f64], vm: &[f64], v1: &[f64]) {
        let m = self.n_inputs();
        assert!(
            v0.len() == m && vm.len() == m && v1.len() == m,
            "Rk4Block: inputs must have {m} entries"
        );
        let h = self.h;
        self.slope(0, None, v0);
        self.slope(1, Some((0, h / 2.0)), vm);
        self.slope(2, Some((1, h / 2.0)), vm);
        self.slope(3, Some((2, h)), v1);
        let [k1, k2, k3, k4] = &self.k;
        for i in 0..self.x.len() {
            self.x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}
