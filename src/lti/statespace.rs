//! MIMO state-space systems `x' = A x + B u, y = C x + D u` (continuous) or
//! `x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]` (discrete, period `ts` in seconds).
//!
//! Transfer matrix `G(s) = C (sI - A)^-1 B + D` (`z` in place of `s` for discrete systems);
//! frequencies are angular, rad/s: `s = j omega` or `z = exp(j omega ts)`.
//!
//! - Interconnections (all checked for dimensions and equal time bases):
//!   [`StateSpace::series`] (`next * self`), [`StateSpace::parallel`] (sum),
//!   [`StateSpace::feedback`] (`u = r -/+ K y`, closed loop `(I +/- G K)^-1 G`),
//!   [`StateSpace::append`] (block diagonal), [`StateSpace::stack_outputs`],
//!   [`StateSpace::concat_inputs`], input/output selection and [`StateSpace::negate`].
//!   State order of a combined system: the first operand's states, then the second's.
//! - Coordinates: [`StateSpace::similarity`] (`x = T z`) and [`StateSpace::balance`]
//!   (power-of-two diagonal scaling of `[A B; C 0]`, LAPACK `gebal`/MATLAB `ssbal` style).
//! - Analysis: [`StateSpace::poles`] (real Schur form of the balanced `A`, iteration-capped),
//!   [`StateSpace::is_stable`], [`StateSpace::dc_gain`], [`StateSpace::eval`],
//!   [`StateSpace::freq_response`] (one Hessenberg reduction, then an O(n^2) solve per point).
//!   The transfer-matrix evaluation (`eval`, `freq_response`, `dc_gain`) is implemented in
//!   `lti/freq.rs`, the dense-matrix routines it and this module use in `lti/dense.rs`.
//!
//! Singularity tests: explicit inverses (feedback loop matrix, similarity `T`, DC gain) are
//! refused when the 1-norm reciprocal condition `1 / (‖M‖_1 ‖M^-1‖_1)` is below `n * eps`;
//! evaluation points are refused when a pivot of `sI - H` is below
//! `n * eps * (‖H‖_1 + |s|)` (`H` the Hessenberg form of `A`).

use nalgebra::{Complex, DMatrix};

use super::LtiError;
use super::dense::{
    apply_diag_scaling, balance_scaling, block_diag, eigenvalues, inverse_checked, stack_cols,
    stack_rows,
};
use super::error::{check_finite, check_shape, check_square};

/// The time base of a system: continuous, or discrete with a sample period in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeBase {
    /// Continuous time (Laplace variable `s`).
    Continuous,
    /// Discrete time with sample period `ts` > 0 seconds (shift variable `z`).
    Discrete {
        /// Sample period in seconds.
        ts: f64,
    },
}

impl std::fmt::Display for TimeBase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TimeBase::Continuous => write!(f, "continuous"),
            TimeBase::Discrete { ts } => write!(f, "discrete (ts = {ts} s)"),
        }
    }
}

/// A linear time-invariant system in state-space form.
///
/// Invariants (checked by [`StateSpace::new`]): `A` is n x n, `B` n x m, `C` p x n, `D` p x m,
/// all entries finite, and a discrete time base has a finite positive period.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    // Visible to the lti module: `freq.rs` implements the transfer-matrix evaluation on them.
    pub(super) a: DMatrix<f64>,
    pub(super) b: DMatrix<f64>,
    pub(super) c: DMatrix<f64>,
    pub(super) d: DMatrix<f64>,
    pub(super) time: TimeBase,
}

impl StateSpace {
    /// Builds a system after checking shapes, finiteness and the time base.
    ///
    /// # Errors
    /// [`LtiError::NotSquare`], [`LtiError::Dimension`], [`LtiError::NonFinite`] or
    /// [`LtiError::BadSamplePeriod`], naming the offending matrix.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        time: TimeBase,
    ) -> Result<Self, LtiError> {
        check_square("A", &a)?;
        let n = a.nrows();
        if b.nrows() != n {
            return Err(LtiError::Dimension {
                what: "B rows",
                expected: format!("{n}"),
                got: format!("{}", b.nrows()),
            });
        }
        if c.ncols() != n {
            return Err(LtiError::Dimension {
                what: "C columns",
                expected: format!("{n}"),
                got: format!("{}", c.ncols()),
            });
        }
        check_shape("D", &d, c.nrows(), b.ncols())?;
        check_finite("A", &a)?;
        check_finite("B", &b)?;
        check_finite("C", &c)?;
        check_finite("D", &d)?;
        if let TimeBase::Discrete { ts } = time
            && !(ts.is_finite() && ts > 0.0)
        {
            return Err(LtiError::BadSamplePeriod(ts));
        }
        Ok(Self { a, b, c, d, time })
    }

    /// A static gain `y = D u` (no states).
    pub fn gain(d: DMatrix<f64>, time: TimeBase) -> Result<Self, LtiError> {
        let (p, m) = d.shape();
        Self::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, m),
            DMatrix::zeros(p, 0),
            d,
            time,
        )
    }

    /// State matrix `A`.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Input matrix `B`.
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Output matrix `C`.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Feedthrough matrix `D`.
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// Time base.
    pub fn time(&self) -> TimeBase {
        self.time
    }
    /// Number of states n.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }
    /// The four matrices, consuming the system.
    pub fn into_parts(self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (self.a, self.b, self.c, self.d)
    }
}

// ---------------------------------------------------------------------------------------------
// Interconnections, similarity, poles, balancing.
// ---------------------------------------------------------------------------------------------

/// Sign of the feedback path in [`StateSpace::feedback`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackSign {
    /// `u = r - K y` (closed loop `(I + G K)^-1 G`).
    Negative,
    /// `u = r + K y` (closed loop `(I - G K)^-1 G`).
    Positive,
}

impl StateSpace {
    fn check_time(&self, other: &StateSpace) -> Result<(), LtiError> {
        if self.time != other.time {
            return Err(LtiError::TimeBaseMismatch(
                self.time.to_string(),
                other.time.to_string(),
            ));
        }
        Ok(())
    }

    /// Series connection `y = next(self(u))`, i.e. the product `next * self`.
    ///
    /// With `x = [x_self; x_next]`:
    /// `A = [[A1, 0], [B2 C1, A2]]`, `B = [B1; B2 D1]`, `C = [D2 C1, C2]`, `D = D2 D1`.
    ///
    /// # Errors
    /// [`LtiError::Dimension`] if `next` does not take `self`'s outputs as inputs,
    /// [`LtiError::TimeBaseMismatch`] if the time bases differ.
    pub fn series(&self, next: &StateSpace) -> Result<StateSpace, LtiError> {
        self.check_time(next)?;
        if next.n_inputs() != self.n_outputs() {
            return Err(LtiError::Dimension {
                what: "series: inputs of the second system",
                expected: format!("{} (outputs of the first)", self.n_outputs()),
                got: format!("{}", next.n_inputs()),
            });
        }
        let (n1, n2) = (self.n_states(), next.n_states());
        let n = n1 + n2;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, 0), (n2, n1))
            .copy_from(&(&next.b * &self.c));
        a.view_mut((n1, n1), (n2, n2)).copy_from(&next.a);
        let b = stack_rows(&self.b, &(&next.b * &self.d));
        let c = stack_cols(&(&next.d * &self.c), &next.c);
        let d = &next.d * &self.d;
        StateSpace::new(a, b, c, d, self.time)
    }

    /// Parallel connection `y = self u + other u` (same inputs, outputs summed).
    ///
    /// # Errors
    /// [`LtiError::Dimension`] if the input or output counts differ,
    /// [`LtiError::TimeBaseMismatch`] if the time bases differ.
    pub fn parallel(&self, other: &StateSpace) -> Result<StateSpace, LtiError> {
        self.check_time(other)?;
        check_io("parallel", self, other, true, true)?;
        let a = block_diag(&self.a, &other.a);
        let b = stack_rows(&self.b, &other.b);
        let c = stack_cols(&self.c, &other.c);
        let d = &self.d + &other.d;
        StateSpace::new(a, b, c, d, self.time)
    }

    /// Feedback loop from `r` to `y` around `self` (= G) with `k` (= K) in the return path:
    /// `u = r - K y` ([`FeedbackSign::Negative`], closed loop `(I + G K)^-1 G`) or
    /// `u = r + K y` ([`FeedbackSign::Positive`], `(I - G K)^-1 G`).
    ///
    /// With `σ = -1` (negative) or `+1` (positive), `E = (I - σ D_g D_k)^-1` and
    /// `x = [x_g; x_k]`:
    /// `y = E (C_g x_g + σ D_g C_k x_k + D_g r)`, `u = r + σ (C_k x_k + D_k y)`.
    ///
    /// # Errors
    /// [`LtiError::Dimension`] if `K` does not map G's outputs to G's inputs,
    /// [`LtiError::TimeBaseMismatch`], or [`LtiError::Singular`] if `I - σ D_g D_k` is
    /// singular (the loop is algebraically ill-posed).
    pub fn feedback(&self, k: &StateSpace, sign: FeedbackSign) -> Result<StateSpace, LtiError> {
        self.check_time(k)?;
        let (m, p) = (self.n_inputs(), self.n_outputs());
        if k.n_inputs() != p || k.n_outputs() != m {
            return Err(LtiError::Dimension {
                what: "feedback: K (outputs x inputs)",
                expected: format!("{m}x{p}"),
                got: format!("{}x{}", k.n_outputs(), k.n_inputs()),
            });
        }
        let s = match sign {
            FeedbackSign::Negative => -1.0,
            FeedbackSign::Positive => 1.0,
        };
        let (ag, bg, cg, dg) = (&self.a, &self.b, &self.c, &self.d);
        let (ak, bk, ck, dk) = (&k.a, &k.b, &k.c, &k.d);
        let lhs = DMatrix::identity(p, p) - (dg * dk) * s;
        let e = inverse_checked("feedback: I -/+ D_g D_k", &lhs)?;
        let ecg = &e * cg; // p x ng
        let edg = &e * dg; // p x m
        let edgck = &edg * ck; // p x nk
        let (ng, nk) = (self.n_states(), k.n_states());
        let n = ng + nk;
        // u = s Dk E Cg xg + (s Ck + Dk E Dg Ck) xk + (I + s Dk E Dg) r
        let u_x = (dk * &ecg) * s;
        let u_xk = ck * s + dk * &edgck;
        let u_r = DMatrix::identity(m, m) + (dk * &edg) * s;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (ng, ng)).copy_from(&(ag + bg * &u_x));
        a.view_mut((0, ng), (ng, nk)).copy_from(&(bg * &u_xk));
        a.view_mut((ng, 0), (nk, ng)).copy_from(&(bk * &ecg));
        a.view_mut((ng, ng), (nk, nk))
            .copy_from(&(ak + (bk * &edgck) * s));
        let b = stack_rows(&(bg * &u_r), &(bk * &edg));
        let c = stack_cols(&ecg, &(&edgck * s));
        StateSpace::new(a, b, c, edg, self.time)
    }

    /// Block-diagonal connection: inputs and outputs concatenated,
    /// `[y1; y2] = diag(self, other) [u1; u2]`.
    ///
    /// # Errors
    /// [`LtiError::TimeBaseMismatch`] if the time bases differ.
    pub fn append(&self, other: &StateSpace) -> Result<StateSpace, LtiError> {
        self.check_time(other)?;
        StateSpace::new(
            block_diag(&self.a, &other.a),
            block_diag(&self.b, &other.b),
            block_diag(&self.c, &other.c),
            block_diag(&self.d, &other.d),
            self.time,
        )
    }

    /// Keeps the inputs listed in `idx` (in that order; repetitions allowed).
    ///
    /// # Errors
    /// [`LtiError::IndexOutOfRange`] for an index `>= n_inputs()`.
    pub fn select_inputs(&self, idx: &[usize]) -> Result<StateSpace, LtiError> {
        let m = self.n_inputs();
        if let Some(&bad) = idx.iter().find(|&&i| i >= m) {
            return Err(LtiError::IndexOutOfRange {
                what: "select_inputs",
                index: bad,
                size: m,
            });
        }
        let b = self.b.select_columns(idx.iter());
        let d = self.d.select_columns(idx.iter());
        StateSpace::new(self.a.clone(), b, self.c.clone(), d, self.time)
    }

    /// Keeps the outputs listed in `idx` (in that order; repetitions allowed).
    ///
    /// # Errors
    /// [`LtiError::IndexOutOfRange`] for an index `>= n_outputs()`.
    pub fn select_outputs(&self, idx: &[usize]) -> Result<StateSpace, LtiError> {
        let p = self.n_outputs();
        if let Some(&bad) = idx.iter().find(|&&i| i >= p) {
            return Err(LtiError::IndexOutOfRange {
                what: "select_outputs",
                index: bad,
                size: p,
            });
        }
        let c = self.c.select_rows(idx.iter());
        let d = self.d.select_rows(idx.iter());
        StateSpace::new(self.a.clone(), self.b.clone(), c, d, self.time)
    }

    /// Same input, stacked outputs: `y = [self u; other u]`.
    ///
    /// # Errors
    /// [`LtiError::Dimension`] if the input counts differ, [`LtiError::TimeBaseMismatch`].
    pub fn stack_outputs(&self, other: &StateSpace) -> Result<StateSpace, LtiError> {
        self.check_time(other)?;
        check_io("stack_outputs", self, other, true, false)?;
        StateSpace::new(
            block_diag(&self.a, &other.a),
            stack_rows(&self.b, &other.b),
            block_diag(&self.c, &other.c),
            stack_rows(&self.d, &other.d),
            self.time,
        )
    }

    /// Concatenated inputs, summed outputs: `y = self u1 + other u2` with `u = [u1; u2]`.
    ///
    /// # Errors
    /// [`LtiError::Dimension`] if the output counts differ, [`LtiError::TimeBaseMismatch`].
    pub fn concat_inputs(&self, other: &StateSpace) -> Result<StateSpace, LtiError> {
        self.check_time(other)?;
        check_io("concat_inputs", self, other, false, true)?;
        StateSpace::new(
            block_diag(&self.a, &other.a),
            block_diag(&self.b, &other.b),
            stack_cols(&self.c, &other.c),
            stack_cols(&self.d, &other.d),
            self.time,
        )
    }

    /// The system with its output negated (`C -> -C`, `D -> -D`).
    pub fn negate(&self) -> StateSpace {
        StateSpace {
            a: self.a.clone(),
            b: self.b.clone(),
            c: -&self.c,
            d: -&self.d,
            time: self.time,
        }
    }

    /// State transformation `x = T z`: `A' = T^-1 A T`, `B' = T^-1 B`, `C' = C T`, `D' = D`.
    ///
    /// # Errors
    /// [`LtiError::Dimension`] if `T` is not n x n, [`LtiError::NonFinite`], or
    /// [`LtiError::Singular`] if `T` is (numerically) singular.
    pub fn similarity(&self, t: &DMatrix<f64>) -> Result<StateSpace, LtiError> {
        let n = self.n_states();
        check_shape("similarity transform T", t, n, n)?;
        check_finite("similarity transform T", t)?;
        let tinv = inverse_checked("similarity transform T", t)?;
        StateSpace::new(
            &tinv * &self.a * t,
            &tinv * &self.b,
            &self.c * t,
            self.d.clone(),
            self.time,
        )
    }

    /// Poles: eigenvalues of `A` (s-plane or z-plane by the time base), computed by the real
    /// Schur form of the balanced `A` with an iteration cap. Complex pairs are returned as
    /// conjugates, in the order the Schur form yields them (not sorted).
    ///
    /// # Errors
    /// [`LtiError::NoConvergence`] if the QR iteration does not converge.
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, LtiError> {
        eigenvalues("poles: Schur iteration on A", &self.a)
    }

    /// Whether every pole is strictly stable: `Re s < 0` (continuous) or `|z| < 1` (discrete).
    ///
    /// # Errors
    /// As [`StateSpace::poles`].
    pub fn is_stable(&self) -> Result<bool, LtiError> {
        let poles = self.poles()?;
        Ok(match self.time {
            TimeBase::Continuous => poles.iter().all(|p| p.re < 0.0),
            TimeBase::Discrete { .. } => poles.iter().all(|p| p.norm() < 1.0),
        })
    }

    /// Diagonal similarity scaling by powers of two (Parlett-Reinsch, as LAPACK `gebal` with
    /// job `'S'` and MATLAB `ssbal`, without permutations) that makes the 2-norms of the rows
    /// and columns of `[A B; C 0]` belonging to each state approximately equal. The scaling is
    /// exact in floating point, so the transfer function is unchanged up to rounding in the
    /// downstream computations; only the state coordinates change (`x = T z`, `T` diagonal).
    pub fn balance(&self) -> StateSpace {
        let t = balance_scaling(&self.a, &self.b, &self.c);
        let mut a = self.a.clone();
        let mut b = self.b.clone();
        let mut c = self.c.clone();
        apply_diag_scaling(&mut a, &mut b, &mut c, &t);
        StateSpace {
            a,
            b,
            c,
            d: self.d.clone(),
            time: self.time,
        }
    }
}

/// Checks equal input and/or output counts of two systems.
fn check_io(
    what: &'static str,
    a: &StateSpace,
    b: &StateSpace,
    inputs: bool,
    outputs: bool,
) -> Result<(), LtiError> {
    if inputs && a.n_inputs() != b.n_inputs() {
        return Err(LtiError::Dimension {
            what,
            expected: format!("{} inputs (as the first system)", a.n_inputs()),
            got: format!("{}", b.n_inputs()),
        });
    }
    if outputs && a.n_outputs() != b.n_outputs() {
        return Err(LtiError::Dimension {
            what,
            expected: format!("{} outputs (as the first system)", a.n_outputs()),
            got: format!("{}", b.n_outputs()),
        });
    }
    Ok(())
}
