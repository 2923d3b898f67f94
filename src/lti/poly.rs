//! Real polynomials and SISO transfer functions `G(s) = num(s) / den(s)` (or `G(z)` for a
//! discrete time base).
//!
//! Coefficients are stored highest power first, as in MATLAB and python-control:
//! `[1, 2, 3]` is `s^2 + 2 s + 3`.
//!
//! Realization ([`TransferFunction::to_ss`]): with the denominator made monic,
//! `den = s^n + a1 s^(n-1) + ... + an` and the numerator padded to `b0 s^n + ... + bn`, the
//! controller canonical form is
//! `A = [[-a1, ..., -an], [I_(n-1), 0]]`, `B = e1`, `C = [b1 - b0 a1, ..., bn - b0 an]`,
//! `D = b0`. Common factors of numerator and denominator are then removed by
//! [`StateSpace::minreal`] and the result is balanced by [`StateSpace::balance`] (the raw
//! canonical form of mechanical transfer functions has entries like `k/m ~ 1e4`; balancing
//! brings them to `sqrt(k/m)` size).

use nalgebra::{Complex, DMatrix};

use super::LtiError;
use super::dense::eigenvalues;
use super::statespace::{StateSpace, TimeBase};

/// A real polynomial, coefficients highest power first, with a nonzero leading coefficient
/// (except the zero polynomial, which is `[0]` and has degree 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Poly {
    coeffs: Vec<f64>,
}

impl Poly {
    /// Builds a polynomial from coefficients (highest power first), stripping leading zeros.
    ///
    /// # Errors
    /// [`LtiError::ZeroLeading`] if `coeffs` is empty or all zero (use [`Poly::zero`] for the
    /// zero polynomial), [`LtiError::NonFinite`] for a NaN or infinite coefficient (`row` is
    /// its index).
    pub fn new(coeffs: &[f64]) -> Result<Poly, LtiError> {
        Self::new_named("polynomial", coeffs)
    }

    fn new_named(what: &'static str, coeffs: &[f64]) -> Result<Poly, LtiError> {
        if let Some(i) = coeffs.iter().position(|c| !c.is_finite()) {
            return Err(LtiError::NonFinite {
                what,
                row: i,
                col: 0,
            });
        }
        match coeffs.iter().position(|&c| c != 0.0) {
            Some(first) => Ok(Poly {
                coeffs: coeffs[first..].to_vec(),
            }),
            None => Err(LtiError::ZeroLeading { what }),
        }
    }

    /// Strips leading zeros without checking finiteness (results of arithmetic).
    fn from_vec_stripped(mut v: Vec<f64>) -> Poly {
        match v.iter().position(|&c| c != 0.0) {
            Some(first) => {
                v.drain(..first);
                Poly { coeffs: v }
            }
            None => Poly::zero(),
        }
    }

    /// The zero polynomial (coefficients `[0]`, degree 0).
    pub fn zero() -> Poly {
        Poly { coeffs: vec![0.0] }
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.coeffs.iter().all(|&c| c == 0.0)
    }

    /// Degree (0 for constants, including the zero polynomial).
    pub fn degree(&self) -> usize {
        self.coeffs.len() - 1
    }

    /// Coefficients, highest power first.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Value at a complex point (Horner's scheme).
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.coeffs
            .iter()
            .fold(Complex::new(0.0, 0.0), |acc, &c| acc * s + c)
    }

    /// Roots: eigenvalues of the companion matrix, balanced before the Schur iteration
    /// (as `numpy.roots` / MATLAB `roots`). Zero roots (trailing zero coefficients) are
    /// included. A constant (including zero) has no roots.
    ///
    /// # Errors
    /// [`LtiError::NonFinite`] if a coefficient is not finite (after an overflowing
    /// product), [`LtiError::NoConvergence`] if the Schur iteration does not converge.
    pub fn roots(&self) -> Result<Vec<Complex<f64>>, LtiError> {
        if let Some(i) = self.coeffs.iter().position(|c| !c.is_finite()) {
            return Err(LtiError::NonFinite {
                what: "polynomial",
                row: i,
                col: 0,
            });
        }
        let n = self.degree();
        if n == 0 {
            return Ok(Vec::new());
        }
        // Exact zero roots are split off first (numpy.roots does the same).
        let trailing = self.coeffs.iter().rev().take_while(|&&c| c == 0.0).count();
        let core = &self.coeffs[..self.coeffs.len() - trailing];
        let k = core.len() - 1;
        let mut roots = vec![Complex::new(0.0, 0.0); trailing];
        if k > 0 {
            let mut comp = DMatrix::zeros(k, k);
            for j in 0..k {
                comp[(0, j)] = -core[j + 1] / core[0];
            }
            for i in 1..k {
                comp[(i, i - 1)] = 1.0;
            }
            roots.extend(eigenvalues(
                "roots: Schur iteration on the companion matrix",
                &comp,
            )?);
        }
        Ok(roots)
    }

    /// Product `self * other`. Overflow gives non-finite coefficients, which
    /// [`TransferFunction::to_ss`] and [`StateSpace::new`] reject.
    pub fn mul(&self, other: &Poly) -> Poly {
        if self.is_zero() || other.is_zero() {
            return Poly::zero();
        }
        let mut out = vec![0.0; self.coeffs.len() + other.coeffs.len() - 1];
        for (i, &x) in self.coeffs.iter().enumerate() {
            for (j, &y) in other.coeffs.iter().enumerate() {
                out[i + j] += x * y;
            }
        }
        Poly::from_vec_stripped(out)
    }

    /// Sum `self + other` (leading zeros of the result stripped; exact cancellation gives
    /// the zero polynomial).
    pub fn add(&self, other: &Poly) -> Poly {
        let len = self.coeffs.len().max(other.coeffs.len());
        let mut out = vec![0.0; len];
        for (k, &c) in self.coeffs.iter().rev().enumerate() {
            out[len - 1 - k] += c;
        }
        for (k, &c) in other.coeffs.iter().rev().enumerate() {
            out[len - 1 - k] += c;
        }
        Poly::from_vec_stripped(out)
    }
}

/// A proper SISO transfer function `num / den` on a [`TimeBase`].
///
/// Numerator and denominator are kept as given (no normalization, no cancellation).
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    num: Poly,
    den: Poly,
    time: TimeBase,
}

impl TransferFunction {
    /// Builds `num / den` (coefficients highest power first).
    ///
    /// The numerator's leading zeros are stripped (an all-zero numerator is the zero
    /// transfer function).
    ///
    /// # Errors
    /// [`LtiError::ZeroLeading`] for an empty numerator, an empty denominator or a
    /// denominator whose leading coefficient is zero; [`LtiError::Improper`] if
    /// `deg num > deg den`; [`LtiError::NonFinite`] for a non-finite coefficient;
    /// [`LtiError::BadSamplePeriod`] for a discrete time base with `ts <= 0` or non-finite.
    pub fn new(num: &[f64], den: &[f64], time: TimeBase) -> Result<Self, LtiError> {
        if num.is_empty() {
            return Err(LtiError::ZeroLeading { what: "numerator" });
        }
        if den.is_empty() || den[0] == 0.0 {
            if let Some(i) = den.iter().position(|c| !c.is_finite()) {
                return Err(LtiError::NonFinite {
                    what: "denominator",
                    row: i,
                    col: 0,
                });
            }
            return Err(LtiError::ZeroLeading {
                what: "denominator",
            });
        }
        let den = Poly::new_named("denominator", den)?;
        let num = match Poly::new_named("numerator", num) {
            Ok(p) => p,
            Err(LtiError::ZeroLeading { .. }) => Poly::zero(),
            Err(e) => return Err(e),
        };
        if let TimeBase::Discrete { ts } = time
            && !(ts.is_finite() && ts > 0.0)
        {
            return Err(LtiError::BadSamplePeriod(ts));
        }
        if num.degree() > den.degree() {
            return Err(LtiError::Improper {
                num: num.degree(),
                den: den.degree(),
            });
        }
        Ok(Self { num, den, time })
    }

    /// Numerator.
    pub fn num(&self) -> &Poly {
        &self.num
    }

    /// Denominator.
    pub fn den(&self) -> &Poly {
        &self.den
    }

    /// Time base.
    pub fn time(&self) -> TimeBase {
        self.time
    }

    /// Value `num(s) / den(s)` at a complex point (`z` for discrete systems). At a root of
    /// the denominator the result is infinite or NaN (IEEE division).
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.num.eval(s) / self.den.eval(s)
    }

    /// Poles: roots of the denominator (no cancellation against the numerator).
    ///
    /// # Errors
    /// As [`Poly::roots`].
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, LtiError> {
        self.den.roots()
    }

    /// Zeros: roots of the numerator (none for a constant or zero numerator).
    ///
    /// # Errors
    /// As [`Poly::roots`].
    pub fn zeros(&self) -> Result<Vec<Complex<f64>>, LtiError> {
        self.num.roots()
    }

    fn check_time(&self, other: &Self) -> Result<(), LtiError> {
        if self.time != other.time {
            return Err(LtiError::TimeBaseMismatch(
                self.time.to_string(),
                other.time.to_string(),
            ));
        }
        Ok(())
    }

    /// Series connection (product) `self * other`, without cancellation.
    ///
    /// # Errors
    /// [`LtiError::TimeBaseMismatch`] if the time bases differ.
    pub fn series(&self, other: &Self) -> Result<Self, LtiError> {
        self.check_time(other)?;
        Ok(Self {
            num: self.num.mul(&other.num),
            den: self.den.mul(&other.den),
            time: self.time,
        })
    }

    /// Parallel connection (sum) `self + other` over the common denominator `den1 den2`,
    /// without cancellation.
    ///
    /// # Errors
    /// [`LtiError::TimeBaseMismatch`] if the time bases differ.
    pub fn parallel(&self, other: &Self) -> Result<Self, LtiError> {
        self.check_time(other)?;
        Ok(Self {
            num: self.num.mul(&other.den).add(&other.num.mul(&self.den)),
            den: self.den.mul(&other.den),
            time: self.time,
        })
    }

    /// The raw controller canonical form (see the module docs), unbalanced and possibly
    /// non-minimal if numerator and denominator share roots.
    ///
    /// # Errors
    /// None in practice (the matrices are finite by construction); the `Result` carries
    /// [`StateSpace::new`]'s checks.
    pub fn to_ss_canonical(&self) -> Result<StateSpace, LtiError> {
        let den = self.den.coeffs();
        let n = self.den.degree();
        let lead = den[0];
        let a_coef: Vec<f64> = den.iter().map(|&c| c / lead).collect();
        let mut b_coef = vec![0.0; n + 1];
        let num = self.num.coeffs();
        for (k, &c) in num.iter().rev().enumerate() {
            b_coef[n - k] = c / lead;
        }
        let d0 = b_coef[0];
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, 1);
        let mut c = DMatrix::zeros(1, n);
        for j in 0..n {
            a[(0, j)] = -a_coef[j + 1];
            c[(0, j)] = b_coef[j + 1] - d0 * a_coef[j + 1];
        }
        for i in 1..n {
            a[(i, i - 1)] = 1.0;
        }
        if n > 0 {
            b[(0, 0)] = 1.0;
        }
        StateSpace::new(a, b, c, DMatrix::from_element(1, 1, d0), self.time)
    }

    /// A minimal, well-scaled realization: controller canonical form, [`StateSpace::balance`],
    /// common factors removed by [`StateSpace::minreal`] (default tolerance), balanced again.
    ///
    /// # Errors
    /// As [`StateSpace::minreal`] (non-convergence of an SVD).
    pub fn to_ss(&self) -> Result<StateSpace, LtiError> {
        // Balanced before the rank decisions of minreal too, so that they see sane norms.
        Ok(self.to_ss_canonical()?.balance().minreal(None)?.balance())
    }
}

impl StateSpace {
    /// Realizes a p x m matrix of SISO transfer functions (`entries[i][j]` maps input `j` to
    /// output `i`): each entry by [`TransferFunction::to_ss`], rows joined with
    /// [`StateSpace::concat_inputs`], rows stacked with [`StateSpace::stack_outputs`], then
    /// [`StateSpace::minreal`] (default tolerance) and [`StateSpace::balance`].
    ///
    /// # Errors
    /// [`LtiError::Dimension`] for an empty or ragged matrix, [`LtiError::TimeBaseMismatch`]
    /// if the entries' time bases differ, and the errors of the realization steps.
    pub fn from_tf_matrix(entries: &[Vec<TransferFunction>]) -> Result<StateSpace, LtiError> {
        let p = entries.len();
        let m = entries.first().map_or(0, Vec::len);
        if p == 0 || m == 0 {
            return Err(LtiError::Dimension {
                what: "from_tf_matrix: transfer-function matrix",
                expected: "at least 1x1".into(),
                got: format!("{p}x{m}"),
            });
        }
        if let Some(row) = entries.iter().find(|r| r.len() != m) {
            return Err(LtiError::Dimension {
                what: "from_tf_matrix: row length",
                expected: format!("{m}"),
                got: format!("{}", row.len()),
            });
        }
        let time = entries[0][0].time;
        if let Some(tf) = entries.iter().flatten().find(|tf| tf.time != time) {
            return Err(LtiError::TimeBaseMismatch(
                time.to_string(),
                tf.time.to_string(),
            ));
        }
        let mut rows = Vec::with_capacity(p);
        for row in entries {
            let mut acc = row[0].to_ss()?;
            for tf in &row[1..] {
                acc = acc.concat_inputs(&tf.to_ss()?)?;
            }
            rows.push(acc);
        }
        let mut sys = rows[0].clone();
        for r in &rows[1..] {
            sys = sys.stack_outputs(r)?;
        }
        Ok(sys.minreal(None)?.balance())
    }
}
