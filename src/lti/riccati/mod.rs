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
//!    eigenvalue with `Re λ ≥ 0`, by complex SVD of the row- and column-equilibrated matrix,
//!    so the decision does not depend on the scaling of states and inputs) and no
//!    unobservable mode of `(Q, A)` on the imaginary axis (such a mode is also an
//!    imaginary-axis eigenvalue of the Hamiltonian).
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
//!    Bartels-Stewart ([`lyap`](super::lyapunov::lyap) without its separation and residual
//!    checks: with Hamiltonian eigenvalues near the axis the correction equation is nearly
//!    singular but still useful); `X⁺` is accepted while the residual decreases (at most 10
//!    steps).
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
//!    `B̃ = B L_R⁻ᵀ`, which turns the equation into one with `R = I`. If `R` has no Cholesky
//!    factor (singular or indefinite), steps 2-4 run on the compressed extended pencil
//!    instead (next section).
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
//! ## [`dare`] with a singular or indefinite `R`
//!
//! Without a factor of `R` there is no `G = B R⁻¹ Bᵀ`, but the DARE only needs
//! `S = R + Bᵀ X B` invertible (DAREX 3 has `R = 0`, DAREX 4 `R = [[9, 3], [3, 1]]`). The
//! input is then kept as a variable of the extended `(2n + m) x (2n + m)` pencil (Van Dooren
//! 1981, "A generalized eigenvalue approach for solving Riccati equations", SIAM J. Sci.
//! Stat. Comput. 2; the form SLICOT `SB02OD` and scipy's `solve_discrete_are` use)
//!
//! `M - λ N`, `M = [[A, 0, B], [-Q, I, 0], [0, 0, R]]`, `N = [[I, 0, 0], [0, Aᵀ, 0], [0, -Bᵀ, 0]]`,
//!
//! whose stable deflating subspace is spanned by `[I; X; -K]`: the block rows of
//! `M [I; X; -K] = N [I; X; -K] A_c` are `A_c = A - B K`, `X = Q + Aᵀ X A_c` and
//! `(R + Bᵀ X B) K = Bᵀ X A`, i.e. the closed loop, the DARE and the gain.
//!
//! 1. Compression: `[B; 0; R]` must have full column rank (else `S` is singular for every
//!    `X`: refused, [`LtiError::Singular`](super::LtiError::Singular)). With `Z` an
//!    orthonormal basis of the orthogonal complement of its range (the last `2n` columns of
//!    the square `Q` of a Householder QR of `[[B; 0; R], I]`), `F = Zᵀ M[:, :2n]` and
//!    `E = Zᵀ N[:, :2n]` (the last block column of `N` is zero) give the `2n x 2n` pencil
//!    `F - λ E` with `F [I; X] = E [I; X] A_c`. `E` may be singular: eigenvalues at infinity
//!    are the reciprocals of closed-loop eigenvalues at 0 (DAREX 3 and 4 have a nilpotent
//!    closed loop).
//! 2. Regularity and the Cayley transform. For a stabilizing `X`, the elimination
//!    `(M - λ N) [[I, 0, 0], [X, I, 0], [-K, 0, I]]` followed by the row operations
//!    `[[I, 0, 0], [-Aᵀ X, I, 0], [Bᵀ X, 0, I]]` gives
//!    `det(M - λ N) = det(S) det(A_c - λ I) det(I - λ A_cᵀ)`, and
//!    `det(M - λ N) = ± det(R₁) det(F - λ E)` (`R₁` the triangular factor of `[B; 0; R]`).
//!    Hence (a) if the pencil is singular there is no stabilizing `X` with `S` invertible:
//!    `dare` refuses ([`LtiError::Singular`](super::LtiError::Singular)) when
//!    `σ_min(F - λ E) ≤ 1e-13 ‖F - λ E‖_F` at two probe points, `λ = (√5 - 1)/2` and
//!    `λ = -√2` (an input that does not change the cost is the typical case);
//!    (b) otherwise `λ = ±1` are not eigenvalues (`A_c` is Schur stable), so `F - E` and
//!    `F + E` are invertible, and on `V = [I; X]`, `(F - E)⁻¹ (F + E) V = V (A_c - I)⁻¹ (A_c + I)`
//!    (eigenvalues `(λ + 1)/(λ - 1)`, real part `< 0` for `|λ| < 1`), while the other `n`
//!    eigenvalues, `λ = ∞` included (`μ = 1`), have real part `> 0`. Steps 2 and 3 above
//!    therefore apply to `(F, E)` in place of `(L, M)` unchanged.
//! 3. Newton-Hewer refinement as in step 4, with `S` formed explicitly (Cholesky, LU if
//!    indefinite) instead of the factored input.
//! 4. Final checks as in step 5, and `S = R + Bᵀ X B` positive definite, else
//!    [`LtiError::NotDefinite`](super::LtiError::NotDefinite) (`dare: R + B^T X B`): that is
//!    what makes the one-step minimization over `u` of `uᵀ R u + (A x + B u)ᵀ X (A x + B u)`
//!    convex when `R` itself is not positive definite. An indefinite `R` is accepted on this
//!    condition (the pencil is symplectic whatever the sign of `R`).
//!
//! Why not QZ: nalgebra has none, and a QZ with reordering (Hessenberg-triangular reduction,
//! implicit double-shift sweeps, swapping of generalized Schur blocks) is a large piece of
//! code to validate. The sign function of the Cayley transform reuses the path tested on
//! every `R > 0` problem; its initial accuracy is limited by `cond(F ∓ E)`, finite by (b)
//! for a well-posed problem, and the Newton-Hewer steps then bring the residual to rounding
//! level. The `R > 0` path is not touched by any of this (same arithmetic, same results).
//!
//! Observed (tests, [`care`]): CAREX 1-19 solved to scipy's accuracy except CAREX 11, refused
//! (its Hamiltonian has eigenvalues `±i`); ([`dare`]): every real DAREX case solved to
//! scipy's accuracy, including DAREX 3 and 4 (singular `R`; relative difference from scipy's
//! `X` `0` and `1.5e-15`, from the exact solutions `X = I` and `X = Q` `0` and `6e-16`),
//! random systems up to n = 50 to relative residuals `≤ n · 1e-14`, and seeded random
//! systems with `R = 0`, `R ≥ 0` of rank 1 or 2 and `R` indefinite within `1e-14` relative of
//! scipy (`≤ 1.5 κ ε`, `κ` the condition number of `X`).
//! Continuous: relative residuals `1e-16…1e-14` for well-conditioned random systems,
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
