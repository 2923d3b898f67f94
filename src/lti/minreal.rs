//! Minimal realization: removal of uncontrollable and unobservable parts by orthogonal
//! staircase reductions (Varga 1981; SLICOT `TB01PD`/`TB01UD`, MATLAB `minreal`).
//!
//! Controllable staircase: with `B_0 = B`, at step `j` the block `B_j` (the part of `A` or `B`
//! coupling the not-yet-reached coordinates to the last reached block) is decomposed by an SVD
//! `B_j = U Σ V^T`; its numerical rank `ρ_j` is the number of singular values above the rank
//! threshold, and the similarity `U^T (.) U` on the remaining coordinates moves the reached
//! directions to the top. The iteration ends when `ρ_j = 0` (or all states are reached); the
//! reached coordinates span the controllable subspace, `A = [[A_c, *], [0, A_u]]`,
//! `B = [B_c; 0]`. The observable part is the controllable part of the dual `(A^T, C^T)`.
//! All transformations are orthogonal, so the kept subsystem is as well conditioned as the
//! original.
//!
//! Tolerance (`tol`, relative): a singular value `σ` counts as nonzero if
//! `σ > tol * max(‖A‖_F, ‖B‖_F)` (controllability) or `σ > tol * max(‖A‖_F, ‖C‖_F)`
//! (observability). The default is `tol = n^2 * eps` (`eps = 2.2e-16`), SLICOT's default.

use nalgebra::{DMatrix, SVD};

use super::LtiError;
use super::statespace::StateSpace;

/// Cap on the SVD sweeps per block row.
const SVD_ITER_PER_ROW: usize = 200;

/// Result of a controllability staircase: transformed `(A, B, C)` and the controllable order.
struct Staircase {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    k: usize,
}

fn frob(m: &DMatrix<f64>) -> f64 {
    m.norm()
}

fn resolve_tol(tol: Option<f64>, n: usize) -> Result<f64, LtiError> {
    match tol {
        None => Ok((n * n) as f64 * f64::EPSILON),
        Some(t) if t.is_finite() && t >= 0.0 => Ok(t),
        Some(t) => Err(LtiError::BadTolerance {
            what: "minreal",
            tol: t,
        }),
    }
}

/// Orthogonal controllability staircase of `(A, B)` (carrying `C` along).
fn staircase(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    rel_tol: f64,
) -> Result<Staircase, LtiError> {
    let n = a.nrows();
    let thresh = rel_tol * frob(a).max(frob(b));
    let mut a = a.clone();
    let mut b = b.clone();
    let mut c = c.clone();
    let mut k = 0;
    let mut blk = b.clone();
    while k < n && blk.ncols() > 0 {
        let r = n - k;
        let q = blk.ncols();
        // Pad with zero columns so that the SVD returns a full r x r left factor.
        let padded = if q < r {
            let mut p = DMatrix::zeros(r, r);
            p.view_mut((0, 0), (r, q)).copy_from(&blk);
            p
        } else {
            blk
        };
        let max_iter = SVD_ITER_PER_ROW * r.max(2);
        let svd = SVD::try_new(padded, true, false, f64::EPSILON, max_iter).ok_or(
            LtiError::NoConvergence {
                what: "minreal: SVD of a staircase block",
                iterations: max_iter,
            },
        )?;
        let rho = svd.singular_values.iter().filter(|&&s| s > thresh).count();
        if rho == 0 {
            break;
        }
        let u = svd.u.ok_or(LtiError::NoConvergence {
            what: "minreal: SVD left factor",
            iterations: max_iter,
        })?;
        let ut = u.transpose();
        let rows = &ut * a.rows(k, r);
        a.rows_mut(k, r).copy_from(&rows);
        let cols = a.columns(k, r) * &u;
        a.columns_mut(k, r).copy_from(&cols);
        let brows = &ut * b.rows(k, r);
        b.rows_mut(k, r).copy_from(&brows);
        let ccols = c.columns(k, r) * &u;
        c.columns_mut(k, r).copy_from(&ccols);
        let next = k + rho;
        blk = a.view((next, k), (n - next, rho)).clone_owned();
        k = next;
    }
    Ok(Staircase { a, b, c, k })
}

impl StateSpace {
    /// Dimension of the controllable subspace of `(A, B)` by the orthogonal staircase (see
    /// the module docs for the relative tolerance `tol`, default `n^2 eps`).
    ///
    /// # Errors
    /// [`LtiError::BadTolerance`] for a negative or non-finite `tol`,
    /// [`LtiError::NoConvergence`] if an SVD does not converge.
    pub fn controllable_dim(&self, tol: Option<f64>) -> Result<usize, LtiError> {
        let t = resolve_tol(tol, self.n_states())?;
        Ok(staircase(self.a(), self.b(), self.c(), t)?.k)
    }

    /// Dimension of the observable subspace of `(C, A)` (controllable subspace of the dual);
    /// tolerance as [`StateSpace::controllable_dim`].
    ///
    /// # Errors
    /// As [`StateSpace::controllable_dim`].
    pub fn observable_dim(&self, tol: Option<f64>) -> Result<usize, LtiError> {
        let t = resolve_tol(tol, self.n_states())?;
        Ok(staircase(
            &self.a().transpose(),
            &self.c().transpose(),
            &self.b().transpose(),
            t,
        )?
        .k)
    }

    /// A minimal realization: the uncontrollable part is removed first, then the unobservable
    /// part of the rest, both by orthogonal staircase reductions (module docs). If the system
    /// is already minimal it is returned unchanged (same coordinates). The transfer matrix is
    /// preserved up to rounding; the kept states are orthogonal combinations of the old ones.
    ///
    /// `tol` is the relative rank tolerance; `None` means `n^2 * eps` (module docs).
    ///
    /// # Errors
    /// [`LtiError::BadTolerance`] for a negative or non-finite `tol`,
    /// [`LtiError::NoConvergence`] if an SVD does not converge.
    pub fn minreal(&self, tol: Option<f64>) -> Result<StateSpace, LtiError> {
        let n = self.n_states();
        let t = resolve_tol(tol, n)?;
        if n == 0 {
            return Ok(self.clone());
        }
        // Controllable part.
        let sc = staircase(self.a(), self.b(), self.c(), t)?;
        let ctrl = if sc.k == n {
            self.clone()
        } else {
            let k = sc.k;
            StateSpace::new(
                sc.a.view((0, 0), (k, k)).clone_owned(),
                sc.b.rows(0, k).clone_owned(),
                sc.c.columns(0, k).clone_owned(),
                self.d().clone(),
                self.time(),
            )?
        };
        let nc = ctrl.n_states();
        if nc == 0 {
            return Ok(ctrl);
        }
        // Observable part of the controllable part (dual staircase).
        let so = staircase(
            &ctrl.a().transpose(),
            &ctrl.c().transpose(),
            &ctrl.b().transpose(),
            t,
        )?;
        if so.k == nc {
            return Ok(ctrl);
        }
        let k = so.k;
        StateSpace::new(
            so.a.view((0, 0), (k, k)).transpose(),
            so.c.columns(0, k).transpose(),
            so.b.rows(0, k).transpose(),
            self.d().clone(),
            self.time(),
        )
    }
}
