//! Algebraic Riccati equations (continuous and discrete), linear-quadratic regulators and
//! steady-state Kalman filters.
//!
//! # Equations and conventions (python-control / scipy)
//!
//! - [`care`]`(a, b, q, r)`: the stabilizing solution `X = Xᵀ` of
//!   `Aᵀ X + X A - X B R⁻¹ Bᵀ X + Q = 0`, i.e. `A - B R⁻¹ Bᵀ X` Hurwitz
//!   (scipy `solve_continuous_are(a, b, q, r)`).
//! - [`lqr`]`(a, b, q, r)`: the state feedback `u = -K x` minimizing
//!   `J = ∫₀^∞ (xᵀ Q x + uᵀ R u) dt` for `x' = A x + B u`: `K = R⁻¹ Bᵀ S` with `S` from
//!   [`care`], closed-loop poles `eig(A - B K)` (python-control `lqr`). Used for the paper's
//!   LQR design of the augmented system, eqs. (36)-(38), whose pair `(A, B)` is stabilizable
//!   but not controllable (16 states, the 6 states of `x1` are not reachable from `u`).
//! - [`lqe`]`(a, g, c, qn, rn)`: the steady-state Kalman-Bucy gain for
//!   `x' = A x + B u + G w`, `y = C x + v`, `E[w wᵀ] = Qn`, `E[v vᵀ] = Rn`:
//!   `A P + P Aᵀ - P Cᵀ Rn⁻¹ C P + G Qn Gᵀ = 0`, `L = P Cᵀ Rn⁻¹`, observer poles
//!   `eig(A - L C)` (python-control `lqe`; the paper's eq. (39) observer with `Qn = I`,
//!   `Rn = 0.25 I`). It is the dual problem `care(Aᵀ, Cᵀ, G Qn Gᵀ, Rn)`.
//! - [`dare`]`(a, b, q, r)`: the stabilizing solution `X = Xᵀ` of
//!   `Aᵀ X A - X - Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q = 0`, i.e.
//!   `A - B (R + Bᵀ X B)⁻¹ Bᵀ X A` Schur stable (scipy `solve_discrete_are(a, b, q, r)`).
//! - [`dlqr`]`(a, b, q, r)`: `u[k] = -K x[k]` minimizing `Σ (xᵀ Q x + uᵀ R u)` for
//!   `x[k+1] = A x[k] + B u[k]`: `K = (R + Bᵀ S B)⁻¹ Bᵀ S A`, poles `eig(A - B K)`
//!   (python-control / MATLAB `dlqr`).
//! - [`dlqe`]`(a, g, c, qn, rn)`: the steady-state Kalman filter of
//!   `x[k+1] = A x[k] + B u[k] + G w[k]`, `y[k] = C x[k] + v[k]`: the a-priori covariance
//!   `P = dare(Aᵀ, Cᵀ, G Qn Gᵀ, Rn)`, the predictor gain `L = A P Cᵀ (C P Cᵀ + Rn)⁻¹`
//!   (python-control's `dlqe` returns this one) and the filter gain
//!   `M = P Cᵀ (C P Cᵀ + Rn)⁻¹`, `L = A M` (MATLAB's `dlqe` returns this one).
//!
//! Units are whatever the model's are (SI, seconds): `K` maps state to input units, `L`
//! output to state-derivative units (continuous) or state units per sample (discrete);
//! continuous poles are in rad/s, discrete poles are `z`-plane values (dimensionless).
//!
//! # Method of [`care`]
//!
//! 1. Checks: shapes, finite entries, `Q` symmetric, `R` symmetric positive definite
//!    (Cholesky), `(A, B)` stabilizable (PBH test: `rank [A - λI, B] = n` for every
//!    eigenvalue with `Re λ ≥ 0`, by complex SVD) and no unobservable mode of `(Q, A)` on the
//!    imaginary axis (such a mode is also an imaginary-axis eigenvalue of the Hamiltonian).
//!    The solve runs in balanced coordinates `x = D x̃` (`D` from Parlett-Reinsch balancing of
//!    `A`, powers of 2, so exact): `Ã = D⁻¹ A D`, `B̃ = D⁻¹ B`, `Q̃ = D Q D`,
//!    `X = D⁻¹ X̃ D⁻¹`. This keeps controller-canonical realizations (entries ~1e12) solvable.
//! 2. Matrix sign function of the Hamiltonian `H = [[A, -G], [-Q, -Aᵀ]]`, `G = B R⁻¹ Bᵀ`,
//!    by the Newton iteration `Z ← (Z/c + c Z⁻¹)/2` with determinant scaling
//!    `c = |det Z|^(1/2n)` (Roberts 1971/1980; Byers 1987), `det` taken from the LU factors
//!    in log form. Scaling is dropped once the iteration is in its quadratic phase.
//! 3. The stable invariant subspace `null(W + I)`, `W = sign(H)`, is spanned by `[I; X]`:
//!    `X` is the least-squares solution of `[W₁₂; W₂₂ + I] X = -[W₁₁ + I; W₂₁]` (QR).
//! 4. Newton-Kleinman refinement (Kleinman 1968): with `A_k = A - G X`, the Newton step
//!    `A_kᵀ X⁺ + X⁺ A_k = -(Q + X G X)` is solved in defect-correction form
//!    `A_kᵀ E + E A_k = -(Aᵀ X + X A - X G X + Q)`, `X⁺ = X + E`, by
//!    [`lyap`](super::lyapunov::lyap) (Bartels-Stewart); `X⁺` is accepted while the residual
//!    decreases (at most 10 steps).
//!    After mapping back, the same refinement runs once more in the original coordinates.
//! 5. Final checks: relative residual
//!    `‖Aᵀ X + X A - X G X + Q‖_F / (‖Q‖_F + 2 ‖A‖_F ‖X‖_F + ‖X G X‖_F)` at most
//!    [`RESIDUAL_TOL`], and `A - G X` Hurwitz.
//!
//! `X G X` is always formed as `(X B̃)(X B̃)ᵀ` with `B̃ = B L⁻ᵀ`, `R = L Lᵀ`: forming `G`
//! explicitly limits the attainable residual to about `ε ‖G‖ ‖X‖²`.
//!
//! # Method of [`dare`]
//!
//! The stabilizing solution spans the stable deflating subspace `[I; X]` of the symplectic
//! pencil `L - λ M`, `L = [[A, 0], [-Q, I]]`, `M = [[I, G], [0, Aᵀ]]`, `G = B R⁻¹ Bᵀ`
//! (`L [I; X] = M [I; X] A_c` is the DARE with `A_c = (I + G X)⁻¹ A` the closed loop).
//! nalgebra has no QZ, so instead (Gardiner and Laub 1986, "A generalization of the
//! matrix-sign-function solution for algebraic Riccati equations", Int. J. Control 44):
//!
//! 1. Checks as for [`care`], with the unit circle in place of the imaginary axis: PBH test
//!    of `(A, B)` for every eigenvalue with `|λ| ≥ 1`, and of `(Q, A)` for `|λ| = 1`; the
//!    solve runs in the same balanced coordinates. `R` is factored, `R = L_R L_Rᵀ`,
//!    `B̃ = B L_R⁻ᵀ`, which turns the equation into one with `R = I`.
//! 2. Cayley transform `T = (L - M)⁻¹ (L + M)` (eigenvalues `μ = (λ + 1)/(λ - 1)`) or
//!    `T = (L + M)⁻¹ (L - M)` (`μ = (λ - 1)/(λ + 1)`), whichever needs the better
//!    conditioned LU solve: both map `|λ| < 1` to `Re μ < 0` and the unit circle to the
//!    imaginary axis, and neither needs `A⁻¹`, so a singular `A` (e.g. pure delays,
//!    nilpotent blocks) is fine. The limit: `λ = 1` and `λ = -1` both (near-)eigenvalues.
//! 3. The matrix sign function of `T` and the graph `[I; X]` of `null(sign(T) + I)` exactly
//!    as for the Hamiltonian.
//! 4. Newton-Hewer refinement (Hewer 1971, "An iterative technique for the computation of
//!    the steady state gains for the discrete optimal regulator", IEEE TAC 16) in
//!    defect-correction form: with `K = (R + Bᵀ X B)⁻¹ Bᵀ X A`, `A_c = A - B K`, solve
//!    `A_cᵀ E A_c - E + Res(X) = 0` ([`dlyap`](super::lyapunov::dlyap)), `X⁺ = X + E`, while
//!    the residual decreases; in balanced, then original coordinates.
//! 5. Final checks: relative residual ([`dare_residual`]) at most [`RESIDUAL_TOL`] and
//!    `A - B K` Schur stable.
//!
//! Observed (tests): relative residuals `1e-16…1e-14` for well-conditioned random systems,
//! up to `~4e-12` for random `n ≤ 50` systems with `‖X‖ ~ 1e8`, and agreement with scipy's
//! `solve_continuous_are` to `≤ 6e-11` relative on the committed golden cases.

mod care;
mod common;
mod dare;
mod gains;
mod sign;

pub use care::{RESIDUAL_TOL, care, care_residual};
pub use dare::{dare, dare_residual};
pub use gains::{Dlqe, Dlqr, Lqe, Lqr, dlqe, dlqr, lqe, lqr};
