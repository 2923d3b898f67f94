//! Transfer-matrix evaluation of a [`StateSpace`]: `G(s) = C (sI - A)^-1 B + D` at a complex
//! point ([`StateSpace::eval`]), on the imaginary axis or unit circle at angular frequencies
//! `omega` (rad/s, `s = j omega` or `z = exp(j omega ts)`, [`StateSpace::freq_response`]), and
//! at `s = 0` / `z = 1` ([`StateSpace::dc_gain`]).
//!
//! `A` is reduced once to upper Hessenberg form; each point then costs one O(n^2) elimination
//! per input. A point is refused when a pivot of `sI - H` is below `n * eps * (‖H‖_1 + |s|)`.

use nalgebra::{Complex, DMatrix, Hessenberg};

use super::LtiError;
use super::dense::{inverse_checked, norm1};
use super::statespace::{StateSpace, TimeBase};

impl StateSpace {
    /// Steady-state (DC) gain: `D - C A^-1 B` (continuous) or `D + C (I - A)^-1 B` (discrete).
    ///
    /// # Errors
    /// [`LtiError::Singular`] if there is a pole at `s = 0` / `z = 1` (reciprocal condition of
    /// `A` / `I - A` below `n * eps`).
    pub fn dc_gain(&self) -> Result<DMatrix<f64>, LtiError> {
        let n = self.n_states();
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
}

/// Frequency-response workspace: Hessenberg form of `A` with transformed `B` and `C`
/// (also used point by point by the margin search in `lti/margins.rs`).
pub(super) struct HessenbergEvaluator {
    h: DMatrix<f64>,
    qb: DMatrix<Complex<f64>>,
    cq: DMatrix<Complex<f64>>,
    d: DMatrix<Complex<f64>>,
    h1norm: f64,
    work: DMatrix<Complex<f64>>,
    rhs: DMatrix<Complex<f64>>,
}

impl HessenbergEvaluator {
    pub(super) fn new(sys: &StateSpace) -> Self {
        let n = sys.n_states();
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
            rhs: DMatrix::zeros(n, sys.n_inputs()),
            h,
            qb,
            cq,
            d: to_c(&sys.d),
            h1norm,
        }
    }

    pub(super) fn eval(&mut self, s: Complex<f64>) -> Result<DMatrix<Complex<f64>>, LtiError> {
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
