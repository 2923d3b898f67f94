//! Hankel singular values and square-root balanced truncation (Moore 1981; Laub, Heath,
//! Paige and Ward 1987; Tombs and Postlethwaite 1987; MATLAB `balred`/`hsvd`,
//! python-control `balred`/`hsvd`).
//!
//! # Gramians and Hankel singular values
//!
//! For an asymptotically stable `G = (A, B, C, D)` the controllability and observability
//! Gramians `W_c`, `W_o` solve
//!
//! | time base | `W_c` | `W_o` |
//! |---|---|---|
//! | continuous | `A W_c + W_c Aᵀ + B Bᵀ = 0` | `Aᵀ W_o + W_o A + Cᵀ C = 0` |
//! | discrete | `A W_c Aᵀ - W_c + B Bᵀ = 0` | `Aᵀ W_o A - W_o + Cᵀ C = 0` |
//!
//! (solved by [`lyap`] / [`dlyap`]). The Hankel singular values (HSVs) are
//! `σ_i = sqrt(λ_i(W_c W_o))`, sorted descending `σ_1 ≥ … ≥ σ_n ≥ 0`. They are invariant
//! under state transformations; a state that is uncontrollable or unobservable gives
//! `σ_i = 0` (numerically: a value at the `eps σ_1` level, see step 1 below). `D` does not
//! enter them.
//!
//! # Square-root algorithm
//!
//! 1. Factor `W_c = L_c L_cᵀ`, `W_o = L_o L_oᵀ` by symmetric eigendecompositions
//!    `W = Q Λ Qᵀ`, `L = Q Λ₊^{1/2}`, where eigenvalues at the rounding level of the Gramian
//!    (`λ ≤ n eps λ_max`, including the slightly negative ones) are set to zero, so that
//!    semidefinite Gramians of non-minimal systems are handled and an uncontrollable or
//!    unobservable direction gives an HSV at the `eps` level, not at `sqrt(eps)`.
//! 2. SVD `L_oᵀ L_c = U Σ Vᵀ`; `Σ = diag(σ_1, …, σ_n)` are the HSVs.
//! 3. For the kept order `r`: `T = L_c V_r Σ_r^{-1/2}` (n x r),
//!    `T_i = Σ_r^{-1/2} U_rᵀ L_oᵀ` (r x n), so `T_i T = I_r`, and
//!    `A_r = T_i A T`, `B_r = T_i B`, `C_r = C T`, `D_r = D`.
//!
//! For `r = n` the result is a balanced realization (both Gramians `diag(σ_1, …, σ_n)`).
//! In continuous time the truncation of a balanced realization is again balanced (Gramians
//! `diag(σ_1, …, σ_r)`); in discrete time it is in general *not* (the `(1,1)` block of the
//! Stein equation keeps a term `A_12 Σ_2 A_12ᵀ`). In both time bases the reduced system is
//! asymptotically stable when `σ_r > σ_{r+1}` (Pernebo and Silverman 1982).
//!
//! The method never forms `W_c W_o` or inverts a Gramian, so it works for non-minimal systems as long as the *kept* HSVs are nonzero; [`balred`] refuses an order
//! whose last kept HSV is at or below [`HSV_ZERO_TOL`]` · σ_1` (where `Σ_r^{-1/2}` would
//! amplify rounding noise into the reduced model).
//!
//! # Error bound
//!
//! For the order-`r` balanced truncation `G_r` (continuous time, and discrete time as well,
//! Enns 1984; Al-Saggaf and Franklin 1987):
//!
//! `σ_{r+1} ≤ ‖G - G_r‖_∞ ≤ 2 (σ_{r+1} + … + σ_n)`,
//!
//! the lower bound holding for *every* order-`r` approximation. [`Balanced::error_bound`]
//! is the upper bound. `‖·‖_∞` is the peak over `s = jω` (continuous) or `z = e^{jω ts}`
//! (discrete, `ω` in rad/s, `ts` in s) of the largest singular value. In continuous time,
//! discarding a single (simple) `σ_n` gives exactly `‖G - G_{n-1}‖_∞ = 2 σ_n` (Glover 1984).
//! Because `D` is kept, `G - G_r` is strictly proper (continuous time).
//!
//! Accuracy: the Gramians carry absolute errors near `eps ‖W‖`, which perturb `σ_i²` by about
//! `eps σ_1²`, i.e. `σ_i` by about `eps σ_1² / σ_i` (the same holds for any Gramian-based
//! reference such as scipy). HSVs near `σ_1` are accurate to a few hundred `eps` relative;
//! an HSV below about `sqrt(eps) σ_1 ≈ 1.5e-8 σ_1` has no correct digits guaranteed.
//!
//! # Example
//! ```
//! use nalgebra::DMatrix;
//! use dss_nn::lti::{StateSpace, TimeBase};
//! use dss_nn::lti::{balred, hsvd};
//! // G(s) = 1/(s+1) + 0.001/(s+10): two decoupled modes.
//! let sys = StateSpace::new(
//!     DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -10.0]),
//!     DMatrix::from_row_slice(2, 1, &[1.0, 1.0]),
//!     DMatrix::from_row_slice(1, 2, &[1.0, 0.001]),
//!     DMatrix::from_row_slice(1, 1, &[0.5]),
//!     TimeBase::Continuous,
//! )
//! .unwrap();
//! let hsv = hsvd(&sys).unwrap();
//! assert!((hsv[0] - 0.5).abs() < 1e-3); // ~ |b c| / (2 a) of the slow mode
//! let red = balred(&sys, 1).unwrap();
//! assert_eq!(red.sys.n_states(), 1);
//! assert_eq!(red.sys.d()[(0, 0)], 0.5); // D is kept
//! assert!((red.error_bound - 2.0 * hsv[1]).abs() < 1e-15);
//! ```

use nalgebra::{DMatrix, DVector, SVD, SymmetricEigen};

use super::LtiError;
use super::lyapunov::{dlyap, lyap};
use super::statespace::{StateSpace, TimeBase};

/// A kept Hankel singular value at or below `HSV_ZERO_TOL · σ_1` counts as numerically zero:
/// [`balred`] refuses to keep it (`Σ_r^{-1/2}` would amplify rounding noise by more than
/// `1e6`). Uncontrollable or unobservable states give HSVs at or below `1e-20 σ_1` in the
/// tests, far below this threshold.
pub const HSV_ZERO_TOL: f64 = 1e-12;

/// Cap on the iterations of the symmetric eigensolver and the SVD, per state.
const ITER_PER_STATE: usize = 200;

/// Result of a balanced truncation ([`balred`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Balanced {
    /// The reduced, balanced system (`r` states, Gramians `diag(σ_1, …, σ_r)`, `D` of the
    /// original system, same time base).
    pub sys: StateSpace,
    /// All `n` Hankel singular values of the original system, descending.
    pub hsv: DVector<f64>,
    /// The a-priori bound `2 (σ_{r+1} + … + σ_n)` on `‖G - G_r‖_∞`.
    pub error_bound: f64,
    /// The projection `T_i` (`r x n`, `T_i T = I_r`): the reduced state is `z = T_i x`.
    pub t_i: DMatrix<f64>,
    /// The injection `T` (`n x r`): `A_r = T_i A T`, `C_r = C T`.
    pub t: DMatrix<f64>,
}

/// Square-root factors and SVD shared by [`hsvd`] and [`balred`].
struct SquareRoot {
    lc: DMatrix<f64>,
    lo: DMatrix<f64>,
    u: DMatrix<f64>,
    v: DMatrix<f64>,
    hsv: DVector<f64>,
}

/// Checks asymptotic stability from the poles: `Re s < 0`, or `|z| < 1`.
fn check_stable(sys: &StateSpace) -> Result<(), LtiError> {
    let poles = sys.poles()?;
    match sys.time() {
        TimeBase::Continuous => {
            let worst = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
            if worst >= 0.0 || worst.is_nan() {
                return Err(LtiError::Unstable {
                    what: "balred/hsvd: A (balanced truncation needs an asymptotically stable \
                           system, Re s < 0)",
                    real_part: worst,
                });
            }
        }
        TimeBase::Discrete { ts } => {
            let worst = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
            if worst >= 1.0 || worst.is_nan() {
                return Err(LtiError::Unstable {
                    what: "balred/hsvd: A of the discrete system (balanced truncation needs \
                           |z| < 1; shown: Re(ln z)/ts = ln|z|/ts in 1/s of the worst pole)",
                    real_part: worst.ln() / ts,
                });
            }
        }
    }
    Ok(())
}

/// `L` with `W = L Lᵀ` from the symmetric eigendecomposition, negative eigenvalues clipped.
fn psd_factor(what: &'static str, w: &DMatrix<f64>) -> Result<DMatrix<f64>, LtiError> {
    let n = w.nrows();
    let max_iter = ITER_PER_STATE * n.max(2);
    let eig = SymmetricEigen::try_new(w.clone(), f64::EPSILON, max_iter).ok_or(
        LtiError::NoConvergence {
            what,
            iterations: max_iter,
        },
    )?;
    let mut l = eig.eigenvectors;
    let lam_max = eig.eigenvalues.iter().fold(0.0, |acc: f64, &x| acc.max(x));
    let floor = (n as f64) * f64::EPSILON * lam_max;
    for (j, lam) in eig.eigenvalues.iter().enumerate() {
        // Eigenvalues at the rounding level of the Gramian (|λ| <= n eps λ_max, including
        // the negative ones) are zero: keeping their square roots (~sqrt(eps)) would turn
        // an uncontrollable/unobservable direction into a spurious HSV ~ sqrt(eps) σ_1.
        let s = if *lam > floor { lam.sqrt() } else { 0.0 };
        l.column_mut(j).scale_mut(s);
    }
    if l.iter().any(|x| !x.is_finite()) {
        return Err(LtiError::NoConvergence {
            what,
            iterations: max_iter,
        });
    }
    Ok(l)
}

fn square_root(sys: &StateSpace) -> Result<SquareRoot, LtiError> {
    check_stable(sys)?;
    let (a, b, c) = (sys.a(), sys.b(), sys.c());
    let bbt = b * b.transpose();
    let ctc = c.transpose() * c;
    let at = a.transpose();
    let (wc, wo) = match sys.time() {
        TimeBase::Continuous => (lyap(a, &bbt)?, lyap(&at, &ctc)?),
        TimeBase::Discrete { .. } => (dlyap(a, &bbt)?, dlyap(&at, &ctc)?),
    };
    let lc = psd_factor(
        "balred/hsvd: eigendecomposition of the controllability Gramian",
        &wc,
    )?;
    let lo = psd_factor(
        "balred/hsvd: eigendecomposition of the observability Gramian",
        &wo,
    )?;
    let n = sys.n_states();
    let max_iter = ITER_PER_STATE * n.max(2);
    let m = lo.transpose() * &lc;
    if m.iter().any(|x| !x.is_finite()) {
        return Err(LtiError::NonFinite {
            what: "balred/hsvd: product of the Gramian factors L_o^T L_c",
            row: 0,
            col: 0,
        });
    }
    let no_conv = LtiError::NoConvergence {
        what: "balred/hsvd: SVD of L_o^T L_c",
        iterations: max_iter,
    };
    let svd = SVD::try_new(m, true, true, f64::EPSILON, max_iter).ok_or(no_conv.clone())?;
    let u = svd.u.ok_or(no_conv.clone())?;
    let v = svd.v_t.ok_or(no_conv)?.transpose();
    Ok(SquareRoot {
        lc,
        lo,
        u,
        v,
        hsv: svd.singular_values,
    })
}

/// Hankel singular values `σ_1 ≥ … ≥ σ_n ≥ 0` of an asymptotically stable system
/// (continuous or discrete; module docs for the Gramians). A system without states gives an
/// empty vector.
///
/// # Errors
/// [`LtiError::Unstable`] if a pole has `Re s ≥ 0` (continuous) or `|z| ≥ 1` (discrete);
/// errors of [`StateSpace::poles`], [`lyap`] / [`dlyap`] (e.g. [`LtiError::Residual`]);
/// [`LtiError::NoConvergence`] if the eigensolver or the SVD does not converge.
pub fn hsvd(sys: &StateSpace) -> Result<DVector<f64>, LtiError> {
    if sys.n_states() == 0 {
        return Ok(DVector::zeros(0));
    }
    Ok(square_root(sys)?.hsv)
}

/// Balanced truncation of an asymptotically stable system to `order` states
/// (`0 < order ≤ n`) by the square-root method (module docs). `D` and the time base are kept;
/// `order == n` gives a balanced realization of the full system.
///
/// # Errors
/// [`LtiError::Dimension`] if `order` is 0 or exceeds `n` (what: "balred: order"), or if the
/// last kept HSV `σ_order` is numerically zero (`≤` [`HSV_ZERO_TOL`]` · σ_1`; the message
/// names the order, the HSV and the largest admissible order); otherwise as [`hsvd`].
pub fn balred(sys: &StateSpace, order: usize) -> Result<Balanced, LtiError> {
    let n = sys.n_states();
    if order == 0 || order > n {
        return Err(LtiError::Dimension {
            what: "balred: order (number of kept states)",
            expected: format!("1..={n} (the system has {n} states)"),
            got: format!("{order}"),
        });
    }
    let sr = square_root(sys)?;
    let hsv = &sr.hsv;
    let zero = HSV_ZERO_TOL * hsv[0];
    if hsv[order - 1] <= zero || hsv[order - 1].is_nan() {
        let max_ok = hsv.iter().take_while(|&&s| s > zero).count();
        return Err(LtiError::Dimension {
            what: "balred: order (kept Hankel singular values must be numerically nonzero)",
            expected: format!(
                "at most {max_ok} (HSVs <= {HSV_ZERO_TOL:e} * hsv[0] = {zero:e} are numerically zero)"
            ),
            got: format!(
                "{order}, whose last kept HSV hsv[{}] = {:e}",
                order - 1,
                hsv[order - 1]
            ),
        });
    }
    let r = order;
    let s_isqrt = DVector::from_iterator(r, hsv.iter().take(r).map(|s| 1.0 / s.sqrt()));
    // T = L_c V_r S^{-1/2}; T_i = S^{-1/2} U_r^T L_o^T.
    let mut t = &sr.lc * sr.v.columns(0, r);
    for (j, f) in s_isqrt.iter().enumerate() {
        t.column_mut(j).scale_mut(*f);
    }
    let mut ti = sr.u.columns(0, r).transpose() * sr.lo.transpose();
    for (i, f) in s_isqrt.iter().enumerate() {
        ti.row_mut(i).scale_mut(*f);
    }
    let ar = &ti * sys.a() * &t;
    let br = &ti * sys.b();
    let cr = sys.c() * &t;
    let reduced = StateSpace::new(ar, br, cr, sys.d().clone(), sys.time())?;
    let error_bound = 2.0 * hsv.iter().skip(r).rev().sum::<f64>();
    Ok(Balanced {
        sys: reduced,
        hsv: sr.hsv,
        error_bound,
        t_i: ti,
        t,
    })
}

/// Smallest order `r ≥ 1` whose truncation bound meets a relative tolerance:
/// `2 (σ_{r+1} + … + σ_n) ≤ rel_tol · σ_1` (the bound [`Balanced::error_bound`]; note
/// `σ_1 ≤ ‖G - D‖_∞`, so this bounds the relative H∞ error of the strictly proper part).
///
/// `hsv` must be descending (as from [`hsvd`]). Returns 0 for an empty `hsv`, `n` if no
/// smaller order qualifies (including `rel_tol` negative or NaN), and 1 if `σ_1 = 0`. The
/// returned order can still be refused by [`balred`] if `rel_tol` is so small that
/// numerically zero HSVs would be kept.
pub fn order_for_tolerance(hsv: &DVector<f64>, rel_tol: f64) -> usize {
    let n = hsv.len();
    if n == 0 {
        return 0;
    }
    let limit = rel_tol * hsv[0];
    // tail = 2 * sum_{i >= r} hsv[i] (0-based), accumulated from the smallest.
    let mut tail = 0.0;
    let mut best = n;
    for r in (1..n).rev() {
        tail += 2.0 * hsv[r];
        if tail <= limit {
            best = r;
        } else {
            break;
        }
    }
    best
}
