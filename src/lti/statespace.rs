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
//!
//! Singularity tests: explicit inverses (feedback loop matrix, similarity `T`, DC gain) are
//! refused when the 1-norm reciprocal condition `1 / (‖M‖_1 ‖M^-1‖_1)` is below `n * eps`;
//! evaluation points are refused when a pivot of `sI - H` is below
//! `n * eps * (‖H‖_1 + |s|)` (`H` the Hessenberg form of `A`).

use nalgebra::{Complex, DMatrix, Hessenberg};

use super::LtiError;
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
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    time: TimeBase,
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
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
    /// The four matrices, consuming the system.
    pub fn into_parts(self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (self.a, self.b, self.c, self.d)
    }
}

// ---------------------------------------------------------------------------------------------
// Interconnections, similarity, poles, frequency response, balancing.
// ---------------------------------------------------------------------------------------------

/// Sign of the feedback path in [`StateSpace::feedback`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackSign {
    /// `u = r - K y` (closed loop `(I + G K)^-1 G`).
    Negative,
    /// `u = r + K y` (closed loop `(I - G K)^-1 G`).
    Positive,
}

/// Iteration cap of the Schur (QR) iteration, per state.
const SCHUR_ITER_PER_STATE: usize = 100;
/// Cap on the sweeps of the balancing iteration.
const BALANCE_MAX_SWEEPS: usize = 100;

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
        if next.ninputs() != self.noutputs() {
            return Err(LtiError::Dimension {
                what: "series: inputs of the second system",
                expected: format!("{} (outputs of the first)", self.noutputs()),
                got: format!("{}", next.ninputs()),
            });
        }
        let (n1, n2) = (self.nstates(), next.nstates());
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
        let (m, p) = (self.ninputs(), self.noutputs());
        if k.ninputs() != p || k.noutputs() != m {
            return Err(LtiError::Dimension {
                what: "feedback: K (outputs x inputs)",
                expected: format!("{m}x{p}"),
                got: format!("{}x{}", k.noutputs(), k.ninputs()),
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
        let (ng, nk) = (self.nstates(), k.nstates());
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
    /// [`LtiError::IndexOutOfRange`] for an index `>= ninputs()`.
    pub fn select_inputs(&self, idx: &[usize]) -> Result<StateSpace, LtiError> {
        let m = self.ninputs();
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
    /// [`LtiError::IndexOutOfRange`] for an index `>= noutputs()`.
    pub fn select_outputs(&self, idx: &[usize]) -> Result<StateSpace, LtiError> {
        let p = self.noutputs();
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
        let n = self.nstates();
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

    /// Steady-state (DC) gain: `D - C A^-1 B` (continuous) or `D + C (I - A)^-1 B` (discrete).
    ///
    /// # Errors
    /// [`LtiError::Singular`] if there is a pole at `s = 0` / `z = 1` (reciprocal condition of
    /// `A` / `I - A` below `n * eps`).
    pub fn dc_gain(&self) -> Result<DMatrix<f64>, LtiError> {
        let n = self.nstates();
        if n == 0 {
            return Ok(self.d.clone());
        }
        let (m, what) = match self.time {
            TimeBase::Continuous => (-&self.a, "dc_gain: A (pole at s = 0)"),
            TimeBase::Discrete { .. } => (
                DMatrix::identity(n, n) - &self.a,
                "dc_gain: I - A (pole at z = 1)",
            ),
        };
        let x = inverse_checked(what, &m)? * &self.b;
        Ok(&self.d + &self.c * x)
    }

    /// Transfer matrix `C (sI - A)^-1 B + D` at the complex point `s` (`z` for discrete systems).
    ///
    /// # Errors
    /// [`LtiError::Singular`] if `s` is (numerically) a pole; see [`StateSpace::freq_response`]
    /// for the test.
    pub fn eval(&self, s: Complex<f64>) -> Result<DMatrix<Complex<f64>>, LtiError> {
        if !(s.re.is_finite() && s.im.is_finite()) {
            return Err(LtiError::NonFinite {
                what: "eval point s",
                row: 0,
                col: 0,
            });
        }
        let mut ev = HessenbergEvaluator::new(self);
        ev.eval(s)
    }

    /// Frequency response at the angular frequencies `omega` (rad/s): the transfer matrix at
    /// `s = j omega` (continuous) or `z = exp(j omega ts)` (discrete).
    ///
    /// `A` is reduced once to upper Hessenberg form `H = Q^T A Q` (orthogonal `Q`); per
    /// frequency, `(sI - H) X = Q^T B` is solved by Gaussian elimination with partial pivoting
    /// between adjacent rows (O(n^2) per input), and `G = (C Q) X + D`. This is backward stable,
    /// so lightly damped modes are resolved to the accuracy their conditioning allows.
    ///
    /// # Errors
    /// [`LtiError::NonFinite`] for a non-finite frequency; [`LtiError::Singular`] if a pivot of
    /// `sI - H` is below `n * eps * (‖H‖_1 + |s|)` (the point is numerically a pole).
    pub fn freq_response(&self, omega: &[f64]) -> Result<Vec<DMatrix<Complex<f64>>>, LtiError> {
        let mut ev = HessenbergEvaluator::new(self);
        omega
            .iter()
            .enumerate()
            .map(|(i, &w)| {
                if !w.is_finite() {
                    return Err(LtiError::NonFinite {
                        what: "freq_response: omega",
                        row: i,
                        col: 0,
                    });
                }
                let s = match self.time {
                    TimeBase::Continuous => Complex::new(0.0, w),
                    TimeBase::Discrete { ts } => Complex::from_polar(1.0, w * ts),
                };
                ev.eval(s)
            })
            .collect()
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

/// Frequency-response workspace: Hessenberg form of `A` with transformed `B` and `C`.
struct HessenbergEvaluator {
    h: DMatrix<f64>,
    qb: DMatrix<Complex<f64>>,
    cq: DMatrix<Complex<f64>>,
    d: DMatrix<Complex<f64>>,
    h1norm: f64,
    work: DMatrix<Complex<f64>>,
    rhs: DMatrix<Complex<f64>>,
}

impl HessenbergEvaluator {
    fn new(sys: &StateSpace) -> Self {
        let n = sys.nstates();
        let to_c = |m: &DMatrix<f64>| m.map(|x| Complex::new(x, 0.0));
        let (h, qb, cq) = if n == 0 {
            (DMatrix::zeros(0, 0), to_c(&sys.b), to_c(&sys.c))
        } else {
            let hess = Hessenberg::new(sys.a.clone());
            let (q, mut h) = hess.unpack();
            // Clean the exact zeros below the subdiagonal.
            for j in 0..n {
                for i in (j + 2)..n {
                    h[(i, j)] = 0.0;
                }
            }
            let qb = q.transpose() * &sys.b;
            let cq = &sys.c * &q;
            (h, to_c(&qb), to_c(&cq))
        };
        let h1norm = norm1(&h);
        Self {
            work: DMatrix::zeros(n, n),
            rhs: DMatrix::zeros(n, sys.ninputs()),
            h,
            qb,
            cq,
            d: to_c(&sys.d),
            h1norm,
        }
    }

    fn eval(&mut self, s: Complex<f64>) -> Result<DMatrix<Complex<f64>>, LtiError> {
        let n = self.h.nrows();
        if n == 0 {
            return Ok(self.d.clone());
        }
        let m = self.qb.ncols();
        for j in 0..n {
            for i in 0..n {
                self.work[(i, j)] = Complex::new(-self.h[(i, j)], 0.0);
            }
            self.work[(j, j)] += s;
        }
        self.rhs.copy_from(&self.qb);
        let w = &mut self.work;
        let r = &mut self.rhs;
        let norm = self.h1norm + s.norm();
        let tiny = (n as f64) * f64::EPSILON * norm;
        // Forward elimination: only row k+1 has a nonzero below the diagonal in column k.
        for k in 0..n {
            if k + 1 < n && w[(k + 1, k)].norm() > w[(k, k)].norm() {
                w.swap_rows(k, k + 1);
                r.swap_rows(k, k + 1);
            }
            let piv = w[(k, k)];
            if piv.norm().is_nan() || piv.norm() <= tiny {
                return Err(LtiError::Singular {
                    what: "sI - A at the evaluation point (point is a pole)",
                    rcond: if norm > 0.0 { piv.norm() / norm } else { 0.0 },
                });
            }
            if k + 1 < n {
                let l = w[(k + 1, k)] / piv;
                if l != Complex::new(0.0, 0.0) {
                    for j in k..n {
                        let t = w[(k, j)];
                        w[(k + 1, j)] -= l * t;
                    }
                    for j in 0..m {
                        let t = r[(k, j)];
                        r[(k + 1, j)] -= l * t;
                    }
                }
            }
        }
        // Back substitution.
        for j in 0..m {
            for k in (0..n).rev() {
                let mut acc = r[(k, j)];
                for i in (k + 1)..n {
                    acc -= w[(k, i)] * r[(i, j)];
                }
                r[(k, j)] = acc / w[(k, k)];
            }
        }
        Ok(&self.cq * &self.rhs + &self.d)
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
    if inputs && a.ninputs() != b.ninputs() {
        return Err(LtiError::Dimension {
            what,
            expected: format!("{} inputs (as the first system)", a.ninputs()),
            got: format!("{}", b.ninputs()),
        });
    }
    if outputs && a.noutputs() != b.noutputs() {
        return Err(LtiError::Dimension {
            what,
            expected: format!("{} outputs (as the first system)", a.noutputs()),
            got: format!("{}", b.noutputs()),
        });
    }
    Ok(())
}

/// `[x; y]` (same column count).
pub(crate) fn stack_rows(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    debug_assert_eq!(x.ncols(), y.ncols());
    let mut out = DMatrix::zeros(x.nrows() + y.nrows(), x.ncols());
    out.view_mut((0, 0), x.shape()).copy_from(x);
    out.view_mut((x.nrows(), 0), y.shape()).copy_from(y);
    out
}

/// `[x, y]` (same row count).
pub(crate) fn stack_cols(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    debug_assert_eq!(x.nrows(), y.nrows());
    let mut out = DMatrix::zeros(x.nrows(), x.ncols() + y.ncols());
    out.view_mut((0, 0), x.shape()).copy_from(x);
    out.view_mut((0, x.ncols()), y.shape()).copy_from(y);
    out
}

/// `diag(x, y)`.
pub(crate) fn block_diag(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(x.nrows() + y.nrows(), x.ncols() + y.ncols());
    out.view_mut((0, 0), x.shape()).copy_from(x);
    out.view_mut(x.shape(), y.shape()).copy_from(y);
    out
}

/// Matrix 1-norm (largest absolute column sum).
pub(crate) fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Inverse of a square matrix with a reciprocal-condition check
/// (`rcond = 1 / (||M||_1 ||M^-1||_1)`; singular if below `n * eps` or not finite).
pub(crate) fn inverse_checked(
    what: &'static str,
    m: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    let n = m.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let inv = m
        .clone()
        .lu()
        .try_inverse()
        .ok_or(LtiError::Singular { what, rcond: 0.0 })?;
    let rcond = 1.0 / (norm1(m) * norm1(&inv));
    if !(rcond.is_finite() && rcond >= (n as f64) * f64::EPSILON)
        || inv.iter().any(|x| !x.is_finite())
    {
        return Err(LtiError::Singular {
            what,
            rcond: if rcond.is_finite() { rcond } else { 0.0 },
        });
    }
    Ok(inv)
}

/// Eigenvalues of a square matrix through the real Schur form of its balanced version.
pub(crate) fn eigenvalues(
    what: &'static str,
    a: &DMatrix<f64>,
) -> Result<Vec<Complex<f64>>, LtiError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut ab = a.clone();
    let t = balance_scaling(a, &DMatrix::zeros(n, 0), &DMatrix::zeros(0, n));
    apply_diag_scaling(
        &mut ab,
        &mut DMatrix::zeros(n, 0),
        &mut DMatrix::zeros(0, n),
        &t,
    );
    let max_iter = SCHUR_ITER_PER_STATE * n.max(1);
    let schur =
        super::lyapunov::schur_with_fallback(&ab, max_iter).ok_or(LtiError::NoConvergence {
            what,
            iterations: max_iter,
        })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// Powers-of-two state scaling `t` (x = diag(t) z) balancing `[A B; C 0]` state by state.
pub(crate) fn balance_scaling(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> Vec<f64> {
    const RADIX: f64 = 2.0;
    const FACTOR: f64 = 0.95;
    let n = a.nrows();
    let mut t = vec![1.0; n];
    let mut a = a.clone();
    let mut b = b.clone();
    let mut c = c.clone();
    let sfmin = f64::MIN_POSITIVE / f64::EPSILON;
    let sfmin2 = sfmin * RADIX;
    let sfmax2 = 1.0 / sfmin2;
    for _sweep in 0..BALANCE_MAX_SWEEPS {
        let mut converged = true;
        for i in 0..n {
            // Off-diagonal 2-norms of column i of [A; C] and row i of [A B].
            let mut csq = 0.0;
            let mut ca: f64 = 0.0;
            for k in 0..n {
                if k != i {
                    csq += a[(k, i)] * a[(k, i)];
                }
                ca = ca.max(a[(k, i)].abs());
            }
            for k in 0..c.nrows() {
                csq += c[(k, i)] * c[(k, i)];
                ca = ca.max(c[(k, i)].abs());
            }
            let mut rsq = 0.0;
            let mut ra: f64 = 0.0;
            for k in 0..n {
                if k != i {
                    rsq += a[(i, k)] * a[(i, k)];
                }
                ra = ra.max(a[(i, k)].abs());
            }
            for k in 0..b.ncols() {
                rsq += b[(i, k)] * b[(i, k)];
                ra = ra.max(b[(i, k)].abs());
            }
            let (mut cn, mut rn) = (csq.sqrt(), rsq.sqrt());
            if cn == 0.0 || rn == 0.0 || !cn.is_finite() || !rn.is_finite() {
                continue;
            }
            let s = cn + rn;
            let mut f: f64 = 1.0;
            let mut g = rn / RADIX;
            while cn < g && f.max(cn).max(ca) < sfmax2 && rn.min(g).min(ra) > sfmin2 {
                f *= RADIX;
                cn *= RADIX;
                ca *= RADIX;
                rn /= RADIX;
                g /= RADIX;
                ra /= RADIX;
            }
            g = cn / RADIX;
            while g >= rn && rn.max(ra) < sfmax2 && f.min(cn).min(g).min(ca) > sfmin2 {
                f /= RADIX;
                cn /= RADIX;
                g /= RADIX;
                ca /= RADIX;
                rn *= RADIX;
                ra *= RADIX;
            }
            if cn + rn >= FACTOR * s {
                continue;
            }
            t[i] *= f;
            converged = false;
            // Column i times f, row i divided by f.
            for k in 0..n {
                a[(k, i)] *= f;
            }
            for k in 0..c.nrows() {
                c[(k, i)] *= f;
            }
            for k in 0..n {
                a[(i, k)] /= f;
            }
            for k in 0..b.ncols() {
                b[(i, k)] /= f;
            }
        }
        if converged {
            break;
        }
    }
    t
}

/// Applies `x = diag(t) z`: `A <- T^-1 A T`, `B <- T^-1 B`, `C <- C T`.
pub(crate) fn apply_diag_scaling(
    a: &mut DMatrix<f64>,
    b: &mut DMatrix<f64>,
    c: &mut DMatrix<f64>,
    t: &[f64],
) {
    let n = a.nrows();
    for j in 0..n {
        for i in 0..n {
            a[(i, j)] *= t[j] / t[i];
        }
    }
    for i in 0..n {
        for k in 0..b.ncols() {
            b[(i, k)] /= t[i];
        }
        for k in 0..c.nrows() {
            c[(k, i)] *= t[i];
        }
    }
}
