//! Typed errors of the LTI numerics.

/// Failure of an LTI routine. Messages name the quantity and the problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LtiError {
    /// Matrix or vector sizes do not fit together.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// The quantity whose size is wrong.
        what: &'static str,
        /// The size it must have.
        expected: String,
        /// The size it has.
        got: String,
    },
    /// A matrix that must be square is not.
    #[error("{what} must be square, got {rows}x{cols}")]
    NotSquare {
        /// The quantity.
        what: &'static str,
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// An input contains NaN or infinity.
    #[error("{what} has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// The quantity.
        what: &'static str,
        /// Row of the first offending entry.
        row: usize,
        /// Column of the first offending entry.
        col: usize,
    },
    /// A polynomial's leading coefficient is zero (or the polynomial is empty).
    #[error("{what}: leading coefficient is zero or the polynomial is empty")]
    ZeroLeading {
        /// The polynomial.
        what: &'static str,
    },
    /// A transfer function whose numerator degree exceeds its denominator degree.
    #[error("transfer function is improper: numerator degree {num} > denominator degree {den}")]
    Improper {
        /// Numerator degree.
        num: usize,
        /// Denominator degree.
        den: usize,
    },
    /// The sample period is not finite and positive.
    #[error("sample period must be finite and > 0, got {0}")]
    BadSamplePeriod(f64),
    /// Two systems with different time bases were combined.
    #[error("time bases differ: {0} and {1}")]
    TimeBaseMismatch(String, String),
    /// An operation defined for one time base only.
    #[error("{what} needs a {needed} system")]
    WrongTimeBase {
        /// The operation.
        what: &'static str,
        /// "continuous" or "discrete".
        needed: &'static str,
    },
    /// A matrix that must be invertible is (numerically) singular.
    #[error("{what} is singular (reciprocal condition {rcond:e})")]
    Singular {
        /// The matrix.
        what: &'static str,
        /// An estimate of its reciprocal condition number.
        rcond: f64,
    },
    /// A weight that must be symmetric positive (semi)definite is not.
    #[error("{what} must be symmetric positive {kind}definite")]
    NotDefinite {
        /// The weight.
        what: &'static str,
        /// "" or "semi-".
        kind: &'static str,
    },
    /// `(A, B)` has an unstable (or imaginary-axis) mode that `B` cannot reach.
    #[error("(A, B) is not stabilizable: uncontrollable mode at {mode} (real part >= 0)")]
    NotStabilizable {
        /// The offending eigenvalue, formatted.
        mode: String,
    },
    /// `(C, A)` has an unstable (or imaginary-axis) mode that `C` cannot see.
    #[error("(C, A) is not detectable: unobservable mode at {mode} (real part >= 0)")]
    NotDetectable {
        /// The offending eigenvalue, formatted.
        mode: String,
    },
    /// The Hamiltonian has eigenvalues on (or numerically near) the imaginary axis.
    #[error("Hamiltonian has eigenvalues on the imaginary axis: no stabilizing Riccati solution")]
    ImaginaryAxisEigenvalues,
    /// The matrix sign iteration of the Hamiltonian broke down or returned an inconsistent
    /// inertia although no eigenvalue is near the imaginary axis: a numerical failure (e.g.
    /// a badly scaled problem), not a property of the equation.
    #[error(
        "matrix sign function of the Hamiltonian {what}, although its eigenvalues are off the imaginary axis (smallest |real part| {min_abs_real:e}, ||H||_F = {h_norm:e}): the problem is too badly scaled for the solver"
    )]
    SignFunctionFailed {
        /// What went wrong (`broke down`, `gave an inconsistent inertia`).
        what: &'static str,
        /// Smallest `|Re λ|` over the Hamiltonian's eigenvalues.
        min_abs_real: f64,
        /// Frobenius norm of the Hamiltonian.
        h_norm: f64,
    },
    /// The symplectic pencil of a discrete Riccati equation has eigenvalues on (or
    /// numerically near) the unit circle: no stabilizing solution.
    #[error(
        "symplectic pencil of the discrete Riccati equation has an eigenvalue on the unit circle (modulus {modulus}): no stabilizing solution"
    )]
    UnitCircleEigenvalues {
        /// Modulus of the pencil eigenvalue closest to the unit circle.
        modulus: f64,
    },
    /// A discrete-time matrix that should be Schur stable (all `|λ| < 1`) is not.
    #[error("{what} is not Schur stable: eigenvalue of modulus {modulus:e} (must be < 1)")]
    NotSchurStable {
        /// The matrix.
        what: &'static str,
        /// Largest eigenvalue modulus found.
        modulus: f64,
    },
    /// An iteration (Schur, matrix sign, Newton) did not converge.
    #[error("{what} did not converge in {iterations} iterations")]
    NoConvergence {
        /// The iteration.
        what: &'static str,
        /// Iterations spent.
        iterations: usize,
    },
    /// A solution was computed but its residual check failed.
    #[error("{what}: relative residual {residual:e} exceeds tolerance {tol:e}")]
    Residual {
        /// The equation.
        what: &'static str,
        /// Relative residual found.
        residual: f64,
        /// Tolerance.
        tol: f64,
    },
    /// A result that should be stable is not (e.g. LQR closed loop).
    #[error("{what} is not stable: eigenvalue with real part {real_part:e}")]
    Unstable {
        /// The matrix.
        what: &'static str,
        /// Largest real part found.
        real_part: f64,
    },
    /// A Sylvester/Lyapunov equation whose operator is singular (eigenvalues of A and -B meet).
    #[error("{what} has no unique solution: eigenvalues of the two coefficients sum to ~0")]
    NoUniqueSolution {
        /// The equation.
        what: &'static str,
    },
    /// An index (input/output selection) is out of range.
    #[error("{what}: index {index} out of range (size {size})")]
    IndexOutOfRange {
        /// The selection.
        what: &'static str,
        /// The index given.
        index: usize,
        /// The size indexed.
        size: usize,
    },
    /// A rank-decision tolerance that is negative or not finite.
    #[error("{what}: tolerance must be finite and >= 0, got {tol}")]
    BadTolerance {
        /// The routine.
        what: &'static str,
        /// The tolerance given.
        tol: f64,
    },
    /// A matrix that must be symmetric (a weight or covariance) is not.
    #[error("{what} must be symmetric: relative asymmetry ||M - M^T||_F / ||M||_F = {asymmetry:e}")]
    NotSymmetric {
        /// The matrix.
        what: &'static str,
        /// `‖M - Mᵀ‖_F / ‖M‖_F`.
        asymmetry: f64,
    },
    /// A quantity too large for the computation to be meaningful (it would overflow).
    #[error("{what} is {value:e}, above the limit {limit:e}")]
    TooLarge {
        /// The quantity.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
    },
}

use nalgebra::DMatrix;

/// Checks that every entry of `m` is finite.
pub(crate) fn check_finite(what: &'static str, m: &DMatrix<f64>) -> Result<(), LtiError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(LtiError::NonFinite {
                    what,
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// Checks that `m` is square.
pub(crate) fn check_square(what: &'static str, m: &DMatrix<f64>) -> Result<(), LtiError> {
    if m.nrows() != m.ncols() {
        return Err(LtiError::NotSquare {
            what,
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    Ok(())
}

/// Checks that `m` has the given shape.
pub(crate) fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LtiError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LtiError::Dimension {
            what,
            expected: format!("{rows}x{cols}"),
            got: format!("{}x{}", m.nrows(), m.ncols()),
        });
    }
    Ok(())
}
