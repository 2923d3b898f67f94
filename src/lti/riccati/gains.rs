//! Gains from the Riccati solutions: [`lqr`], [`lqe`] (continuous) and [`dlqr`], [`dlqe`]
//! (discrete), with the conventions of python-control and MATLAB stated on each.

use nalgebra::{Complex, DMatrix};

use super::super::LtiError;
use super::super::error::{check_finite, check_shape, check_square};
use super::super::lyapunov::eigenvalues;
use super::common::{check_symmetric, sorted_poles, symmetrized};
use super::{care, dare};

/// Result of [`lqr`]: gain, Riccati solution and closed-loop poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    /// State-feedback gain `K = R⁻¹ Bᵀ S` (m x n); the control law is `u = -K x`.
    pub k: DMatrix<f64>,
    /// Stabilizing solution `S` of `Aᵀ S + S A - S B R⁻¹ Bᵀ S + Q = 0` (n x n, symmetric).
    pub s: DMatrix<f64>,
    /// Closed-loop poles `eig(A - B K)` in rad/s, sorted by real part, then imaginary part.
    pub poles: Vec<Complex<f64>>,
}

/// Result of [`lqe`]: Kalman gain, error covariance and observer poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqe {
    /// Kalman gain `L = P Cᵀ Rn⁻¹` (n x p); the observer is `x̂' = A x̂ + B u + L (y - C x̂)`.
    pub l: DMatrix<f64>,
    /// Steady-state estimation error covariance `P` (n x n, symmetric), the stabilizing
    /// solution of `A P + P Aᵀ - P Cᵀ Rn⁻¹ C P + G Qn Gᵀ = 0`.
    pub p: DMatrix<f64>,
    /// Observer poles `eig(A - L C)` in rad/s, sorted by real part, then imaginary part.
    pub poles: Vec<Complex<f64>>,
}

/// Linear-quadratic regulator (python-control `lqr(A, B, Q, R)` convention).
///
/// Minimizes `J = ∫₀^∞ (xᵀ Q x + uᵀ R u) dt` subject to `x' = A x + B u` with the state
/// feedback **`u = -K x`**, `K = R⁻¹ Bᵀ S`, where `S` is the stabilizing solution of
/// `Aᵀ S + S A - S B R⁻¹ Bᵀ S + Q = 0` ([`care`]). Poles are `eig(A - B K)`.
///
/// `Q` must be symmetric (normally `≥ 0`), `R` symmetric positive definite; `(A, B)` only
/// needs to be stabilizable.
///
/// # Errors
/// Those of [`care`].
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use dss_nn::lti::riccati::lqr;
/// let one = |v: f64| DMatrix::from_element(1, 1, v);
/// let d = lqr(&one(0.0), &one(1.0), &one(4.0), &one(1.0)).unwrap();
/// assert!((d.k[(0, 0)] - 2.0).abs() < 1e-13); // K = sqrt(Q/R)
/// assert!((d.poles[0].re + 2.0).abs() < 1e-13);
/// ```
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Lqr, LtiError> {
    let s = care(a, b, q, r)?;
    let k = if b.ncols() == 0 {
        DMatrix::zeros(0, a.nrows())
    } else {
        let chol = symmetrized(r).cholesky().ok_or(LtiError::NotDefinite {
            what: "care: R",
            kind: "",
        })?;
        chol.solve(&(b.transpose() * &s))
    };
    let poles = sorted_poles(eigenvalues(&(a - b * &k))?);
    Ok(Lqr { k, s, poles })
}

/// Steady-state Kalman-Bucy filter (python-control `lqe(A, G, C, QN, RN)` convention).
///
/// For `x' = A x + B u + G w`, `y = C x + v` with white noises `E[w wᵀ] = Qn`,
/// `E[v vᵀ] = Rn`, returns `P` solving
/// **`A P + P Aᵀ - P Cᵀ Rn⁻¹ C P + G Qn Gᵀ = 0`** (stabilizing), the gain
/// **`L = P Cᵀ Rn⁻¹`** and the observer poles `eig(A - L C)`. Computed as the dual
/// `care(Aᵀ, Cᵀ, G Qn Gᵀ, Rn)`.
///
/// `A` n x n, `G` n x w, `C` p x n, `Qn` w x w symmetric, `Rn` p x p symmetric positive
/// definite. `(C, A)` must be detectable.
///
/// # Errors
/// As [`care`], with the duality applied: an undetectable `(C, A)` gives
/// [`LtiError::NotDetectable`], an imaginary-axis mode of `A` not excited by `G Qn Gᵀ`
/// gives [`LtiError::NotStabilizable`].
pub fn lqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
) -> Result<Lqe, LtiError> {
    check_square("lqe: A", a)?;
    let n = a.nrows();
    check_shape("lqe: G", g, n, g.ncols())?;
    check_shape("lqe: C", c, c.nrows(), n)?;
    check_shape("lqe: Qn", qn, g.ncols(), g.ncols())?;
    check_shape("lqe: Rn", rn, c.nrows(), c.nrows())?;
    check_finite("lqe: A", a)?;
    check_finite("lqe: G", g)?;
    check_finite("lqe: C", c)?;
    check_finite("lqe: Qn", qn)?;
    check_finite("lqe: Rn", rn)?;
    check_symmetric("lqe: Qn", qn)?;
    check_symmetric("lqe: Rn", rn)?;
    if c.nrows() > 0 && symmetrized(rn).cholesky().is_none() {
        return Err(LtiError::NotDefinite {
            what: "lqe: Rn",
            kind: "",
        });
    }
    let w = symmetrized(&(g * symmetrized(qn) * g.transpose()));
    let p = care(&a.transpose(), &c.transpose(), &w, rn).map_err(|e| match e {
        LtiError::NotStabilizable { mode } => LtiError::NotDetectable { mode },
        LtiError::NotDetectable { mode } => LtiError::NotStabilizable { mode },
        other => other,
    })?;
    let l = if c.nrows() == 0 {
        DMatrix::zeros(n, 0)
    } else {
        let chol = symmetrized(rn).cholesky().ok_or(LtiError::NotDefinite {
            what: "lqe: Rn",
            kind: "",
        })?;
        // L = P Cᵀ Rn⁻¹  <=>  Lᵀ = Rn⁻¹ C P.
        chol.solve(&(c * &p)).transpose()
    };
    let poles = sorted_poles(eigenvalues(&(a - &l * c))?);
    Ok(Lqe { l, p, poles })
}

/// Result of [`dlqr`]: gain, Riccati solution and closed-loop poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Dlqr {
    /// State-feedback gain `K = (R + Bᵀ S B)⁻¹ Bᵀ S A` (m x n); the control law is
    /// `u[k] = -K x[k]`.
    pub k: DMatrix<f64>,
    /// Stabilizing solution `S` of `Aᵀ S A - S - Aᵀ S B (R + Bᵀ S B)⁻¹ Bᵀ S A + Q = 0`
    /// (n x n, symmetric).
    pub s: DMatrix<f64>,
    /// Closed-loop poles `eig(A - B K)` (inside the unit circle), sorted by real part, then
    /// imaginary part.
    pub poles: Vec<Complex<f64>>,
}

/// Result of [`dlqe`]: predictor and filter gains, a-priori error covariance and observer
/// poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Dlqe {
    /// Predictor gain `L = A P Cᵀ (C P Cᵀ + Rn)⁻¹ = A M` (n x p):
    /// `x̂[k+1|k] = A x̂[k|k-1] + B u[k] + L (y[k] - C x̂[k|k-1])`. This is the gain
    /// python-control 0.10 `dlqe` returns.
    pub l: DMatrix<f64>,
    /// Filter (current-estimator) gain `M = P Cᵀ (C P Cᵀ + Rn)⁻¹` (n x p):
    /// `x̂[k|k] = x̂[k|k-1] + M (y[k] - C x̂[k|k-1])`. This is the gain MATLAB `dlqe` returns.
    pub m: DMatrix<f64>,
    /// A-priori (one-step predictor) error covariance `P = E[(x - x̂[k|k-1])(·)ᵀ]` (n x n,
    /// symmetric), the stabilizing solution of
    /// `A P Aᵀ - P - A P Cᵀ (C P Cᵀ + Rn)⁻¹ C P Aᵀ + G Qn Gᵀ = 0`.
    pub p: DMatrix<f64>,
    /// Observer poles `eig(A - L C)` (inside the unit circle), sorted by real part, then
    /// imaginary part.
    pub poles: Vec<Complex<f64>>,
}

/// Solves `(R + Bᵀ S B) K = N` for symmetric `R + Bᵀ S B` (Cholesky, LU if indefinite).
fn solve_sym(
    s: &DMatrix<f64>,
    n: &DMatrix<f64>,
    what: &'static str,
) -> Result<DMatrix<f64>, LtiError> {
    let s = symmetrized(s);
    if let Some(ch) = s.clone().cholesky() {
        return Ok(ch.solve(n));
    }
    s.lu()
        .solve(n)
        .ok_or(LtiError::Singular { what, rcond: 0.0 })
}

/// Largest modulus of a pole set, checked `< 1`.
fn check_schur(what: &'static str, poles: &[Complex<f64>]) -> Result<(), LtiError> {
    let rho = poles.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if rho.is_nan() || rho >= 1.0 {
        return Err(LtiError::NotSchurStable { what, modulus: rho });
    }
    Ok(())
}

/// Discrete-time linear-quadratic regulator (python-control / MATLAB `dlqr(A, B, Q, R)`
/// convention).
///
/// Minimizes `J = Σₖ (x[k]ᵀ Q x[k] + u[k]ᵀ R u[k])` subject to `x[k+1] = A x[k] + B u[k]`
/// with the state feedback **`u[k] = -K x[k]`**, `K = (R + Bᵀ S B)⁻¹ Bᵀ S A`, where `S` is the
/// stabilizing solution of `Aᵀ S A - S - Aᵀ S B (R + Bᵀ S B)⁻¹ Bᵀ S A + Q = 0` ([`dare`]).
/// Poles are `eig(A - B K)`, checked inside the unit circle. `R` as for [`dare`]: positive
/// definite, or singular / indefinite with `R + Bᵀ S B` positive definite.
///
/// # Errors
/// Those of [`dare`], and [`LtiError::NotSchurStable`] if the poles are not inside the unit
/// circle.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use dss_nn::lti::riccati::dlqr;
/// // Scalar a = 1, b = 1, q = 1, r = 1: s² - s - 1 = 0, s = golden ratio φ, k = φ/(1 + φ).
/// let one = |v: f64| DMatrix::from_element(1, 1, v);
/// let d = dlqr(&one(1.0), &one(1.0), &one(1.0), &one(1.0)).unwrap();
/// let phi = (1.0 + 5f64.sqrt()) / 2.0;
/// assert!((d.s[(0, 0)] - phi).abs() < 1e-13);
/// assert!((d.k[(0, 0)] - phi / (1.0 + phi)).abs() < 1e-13);
/// assert!((d.poles[0].re - 1.0 / (1.0 + phi)).abs() < 1e-13);
/// ```
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Dlqr, LtiError> {
    let s = dare(a, b, q, r)?;
    let k = if b.ncols() == 0 {
        DMatrix::zeros(0, a.nrows())
    } else {
        let bs = b.transpose() * &s;
        solve_sym(&(r + &bs * b), &(&bs * a), "dlqr: R + B^T S B")?
    };
    let poles = sorted_poles(eigenvalues(&(a - b * &k))?);
    check_schur("dlqr closed loop A - B K", &poles)?;
    Ok(Dlqr { k, s, poles })
}

/// Steady-state discrete-time Kalman filter.
///
/// For `x[k+1] = A x[k] + B u[k] + G w[k]`, `y[k] = C x[k] + v[k]` with white noises
/// `E[w wᵀ] = Qn`, `E[v vᵀ] = Rn`, returns the a-priori error covariance `P`, the
/// stabilizing solution of the dual DARE
/// **`A P Aᵀ - P - A P Cᵀ (C P Cᵀ + Rn)⁻¹ C P Aᵀ + G Qn Gᵀ = 0`**
/// (`dare(Aᵀ, Cᵀ, G Qn Gᵀ, Rn)`), and both forms of the gain:
///
/// - the predictor gain **`L = A P Cᵀ (C P Cᵀ + Rn)⁻¹`**,
///   `x̂[k+1|k] = A x̂[k|k-1] + B u[k] + L (y[k] - C x̂[k|k-1])` (python-control 0.10
///   `dlqe(A, G, C, QN, RN)` returns this `L` and this `P`);
/// - the filter (current-estimator) gain **`M = P Cᵀ (C P Cᵀ + Rn)⁻¹`**,
///   `x̂[k|k] = x̂[k|k-1] + M (y[k] - C x̂[k|k-1])`, so `L = A M` (MATLAB `dlqe` returns this
///   `M`, with the same `P`).
///
/// Observer poles are `eig(A - L C)`, checked inside the unit circle. `A` n x n, `G` n x w,
/// `C` p x n, `Qn` w x w symmetric, `Rn` p x p symmetric positive definite; `(C, A)` must be
/// detectable.
///
/// # Errors
/// As [`dare`], with the duality applied: an undetectable `(C, A)` gives
/// [`LtiError::NotDetectable`], a unit-circle mode of `A` not excited by `G Qn Gᵀ` gives
/// [`LtiError::NotStabilizable`]; [`LtiError::NotSchurStable`] if the observer poles are not
/// inside the unit circle.
pub fn dlqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
) -> Result<Dlqe, LtiError> {
    check_square("dlqe: A", a)?;
    let n = a.nrows();
    check_shape("dlqe: G", g, n, g.ncols())?;
    check_shape("dlqe: C", c, c.nrows(), n)?;
    check_shape("dlqe: Qn", qn, g.ncols(), g.ncols())?;
    check_shape("dlqe: Rn", rn, c.nrows(), c.nrows())?;
    check_finite("dlqe: A", a)?;
    check_finite("dlqe: G", g)?;
    check_finite("dlqe: C", c)?;
    check_finite("dlqe: Qn", qn)?;
    check_finite("dlqe: Rn", rn)?;
    check_symmetric("dlqe: Qn", qn)?;
    check_symmetric("dlqe: Rn", rn)?;
    if c.nrows() > 0 && symmetrized(rn).cholesky().is_none() {
        return Err(LtiError::NotDefinite {
            what: "dlqe: Rn",
            kind: "",
        });
    }
    let w = symmetrized(&(g * symmetrized(qn) * g.transpose()));
    let p = dare(&a.transpose(), &c.transpose(), &w, rn).map_err(|e| match e {
        LtiError::NotStabilizable { mode } => LtiError::NotDetectable { mode },
        LtiError::NotDetectable { mode } => LtiError::NotStabilizable { mode },
        other => other,
    })?;
    let m = if c.nrows() == 0 {
        DMatrix::zeros(n, 0)
    } else {
        // M = P Cᵀ (C P Cᵀ + Rn)⁻¹  <=>  Mᵀ = (C P Cᵀ + Rn)⁻¹ C P.
        let cp = c * &p;
        solve_sym(&(rn + &cp * c.transpose()), &cp, "dlqe: C P C^T + Rn")?.transpose()
    };
    let l = a * &m;
    let poles = sorted_poles(eigenvalues(&(a - &l * c))?);
    check_schur("dlqe observer A - L C", &poles)?;
    Ok(Dlqe { l, m, p, poles })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    #[test]
    fn scalar_integrator_lqr() {
        for &(qv, rv) in &[(1.0, 1.0), (4.0, 0.25), (1e-3, 10.0)] {
            let d = lqr(
                &m(1, 1, &[0.0]),
                &m(1, 1, &[1.0]),
                &m(1, 1, &[qv]),
                &m(1, 1, &[rv]),
            )
            .unwrap();
            let s = (qv * rv).sqrt();
            let k = (qv / rv).sqrt();
            assert!((d.s[(0, 0)] - s).abs() <= 1e-13 * s);
            assert!((d.k[(0, 0)] - k).abs() <= 1e-13 * k);
            assert!((d.poles[0].re + k).abs() <= 1e-13 * k && d.poles[0].im == 0.0);
        }
    }
}
