//! The state coordinates of (12) that law (32) works in, and how far (12) is from the two
//! structural assumptions of Theorem 2 in them.
//!
//! # Why coordinates matter
//! Law (32)'s parameter-error term `-σ Mᵀ B_u`, `M = B_u Wᵀ L - Q` (30), depends on the
//! realization of (12): under `z = T x` (`A → T A T⁻¹`, `B_u → T B_u`, `x → T x`) the filters
//! map as `x_f → T x_f`, `Q → T Q`, `M → T M`, so `Mᵀ B_u → Mᵀ Tᵀ T B_u`. It is invariant
//! when `T` is orthogonal, not under a general similarity; even `T = c I` (another length
//! unit for the states) scales the term by `c²`, i.e. acts as `σ → c² σ`. Law (18) does not
//! use `A`, `B_u` or `x` and is realization-invariant.
//!
//! [`Realization`] (`nn.realization`) selects the coordinates:
//! - `physical`: (12) as [`ClosedLoop`] builds it (the stacked physical realizations of
//!   `G0`, `G1`, `G2` in (36), then the controller's state `x̂`);
//! - `balanced`: a balanced realization of the minimal part of (12) with inputs
//!   `[d, -u_f]` and output `y` (square-root balanced truncation, [`balred`], keeping the
//!   Hankel singular values above [`MINIMAL_HSV_TOL`]` · σ_1`): `z = T_i x`,
//!   `A_z = T_i A T`, `B_z = T_i B_u`, both Gramians `diag(σ)`. On the subspace a zero
//!   initial state reaches, `T_i A = A_z T_i` holds up to the truncated HSVs, so (12) holds
//!   in `z` and (27b) keeps its form.
//!
//! A discrete loop enters through its rate model ([`ClosedLoop::rate_model`]).
//!
//! # Theorem 2's assumptions, measured
//! - Matched disturbance: (14)-(15) and (27b) need `B_d d` (plus the modelling error `Δω`)
//!   in the range of `B_u`. [`disturbance_residual`] is
//!   `‖B_d - B_u B_u⁺ B_d‖_F / ‖B_d‖_F` (0: matched, 1: orthogonal). In the physical
//!   realization it is exactly 1 for every DSS: `B_d = [Bbar_d; Bbar_d]` acts on `x1` (the
//!   states of `G1`) and on `x̂` (the controller's observer sees `d`), `B_u = [-Bbar_u; 0]`
//!   on `x0`, `x2`, so `B_uᵀ B_d = 0`. Whether `B_d ∈ range(B_u)` is realization-invariant;
//!   the size of the residual is not.
//! - The matching condition `P B_u = Cᵀ Fᵀ` with `Aᵀ P + P A = -I`:
//!   [`ClosedLoop::matching_f`]'s relative residual `‖P B_u - Cᵀ Fᵀ‖_F / ‖P B_u‖_F`,
//!   computed here in the law's coordinates ([`LawCoordinates::matching`]).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::{ClosedLoop, DesignError, FChoice, MatchingF};
use crate::lti::balred;
use crate::lti::lyap;
use crate::lti::{StateSpace, TimeBase};

/// Hankel singular values at or below this fraction of `σ_1` are dropped by the `balanced`
/// realization: the minimal part of (12).
pub const MINIMAL_HSV_TOL: f64 = 1e-10;

/// The coordinates of (12) law (32) works in (`nn.realization`, module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Realization {
    /// (12) as built: the physical realizations of the blocks, then `x̂`.
    #[default]
    Physical,
    /// A balanced realization of the minimal part of (12) (inputs `[d, -u_f]`, output `y`).
    Balanced,
}

impl Realization {
    /// `true` for [`Realization::Physical`].
    pub fn is_physical(&self) -> bool {
        *self == Self::Physical
    }
}

/// (12) in the law's coordinates, as the continuous rate model law (32) is written for.
#[derive(Debug, Clone)]
pub struct LawCoordinates {
    /// Which coordinates.
    pub realization: Realization,
    /// `A` (`r x r`).
    pub a: DMatrix<f64>,
    /// `B_u` (`r x nu`).
    pub b_u: DMatrix<f64>,
    /// `B_d` (`r x nd`).
    pub b_d: DMatrix<f64>,
    /// `C` (`ny x r`).
    pub c: DMatrix<f64>,
    /// The map `z = T x` from (12)'s state (`None`: the identity).
    pub t: Option<DMatrix<f64>>,
    /// The Hankel singular values of (12) with inputs `[d, -u_f]` (`balanced` only).
    pub hsv: Option<DVector<f64>>,
}

/// `‖B_d - B_u B_u⁺ B_d‖_F / ‖B_d‖_F`: how far the disturbance input is from the range of
/// `B_u` (module docs), by an SVD of `B_u` (directions with singular values below
/// `1e-12 σ_max` count as outside the range). 0 for `B_d = 0`.
pub fn disturbance_residual(b_d: &DMatrix<f64>, b_u: &DMatrix<f64>) -> f64 {
    let norm = b_d.norm();
    if norm == 0.0 {
        return 0.0;
    }
    let svd = b_u.clone().svd(true, false);
    let u = svd.u.expect("U requested");
    let smax = svd.singular_values.max();
    let mut proj = DMatrix::zeros(b_d.nrows(), b_d.ncols());
    for (j, &s) in svd.singular_values.iter().enumerate() {
        if s > 1e-12 * smax {
            let uj = u.column(j);
            proj += uj * (uj.transpose() * b_d);
        }
    }
    (b_d - proj).norm() / norm
}

impl ClosedLoop {
    /// (12) in the coordinates `realization` (module docs).
    ///
    /// # Errors
    /// [`DesignError::Lti`] when the balanced truncation fails.
    pub fn law_coordinates(&self, realization: Realization) -> Result<LawCoordinates, DesignError> {
        let (a, b_u) = self.rate_model();
        let b_d = match self.time_base {
            TimeBase::Continuous => self.b_d.clone(),
            TimeBase::Discrete { ts } => &self.b_d / ts,
        };
        match realization {
            Realization::Physical => Ok(LawCoordinates {
                realization,
                a,
                b_u,
                b_d,
                c: self.c.clone(),
                t: None,
                hsv: None,
            }),
            Realization::Balanced => {
                let (nd, nu, ny) = (b_d.ncols(), b_u.ncols(), self.c.nrows());
                let mut b = DMatrix::zeros(a.nrows(), nd + nu);
                b.columns_mut(0, nd).copy_from(&b_d);
                b.columns_mut(nd, nu).copy_from(&b_u);
                let lti = DesignError::lti("balanced realization of (12)");
                let sys = StateSpace::new(
                    a,
                    b,
                    self.c.clone(),
                    DMatrix::zeros(ny, nd + nu),
                    TimeBase::Continuous,
                )
                .map_err(lti)?;
                let hsv = crate::lti::hsvd(&sys)
                    .map_err(DesignError::lti("Hankel singular values of (12)"))?;
                let order = hsv
                    .iter()
                    .take_while(|&&s| s > MINIMAL_HSV_TOL * hsv[0])
                    .count()
                    .max(1);
                let bal = balred(&sys, order)
                    .map_err(DesignError::lti("balanced realization of (12)"))?;
                let (ar, br, cr, _) = bal.sys.into_parts();
                Ok(LawCoordinates {
                    realization,
                    a: ar,
                    b_u: br.columns(nd, nu).into_owned(),
                    b_d: br.columns(0, nd).into_owned(),
                    c: cr,
                    t: Some(bal.t_i),
                    hsv: Some(bal.hsv),
                })
            }
        }
    }
}

impl LawCoordinates {
    /// States in these coordinates.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// [`disturbance_residual`] of these coordinates.
    pub fn disturbance_residual(&self) -> f64 {
        disturbance_residual(&self.b_d, &self.b_u)
    }

    /// `P` of `Aᵀ P + P A = -I` in these coordinates and `F` by `choice` with the residual of
    /// `P B_u = Cᵀ Fᵀ` (as [`ClosedLoop::matching_f`] for a continuous loop).
    ///
    /// # Errors
    /// As [`ClosedLoop::matching_f`].
    pub fn matching(&self, choice: &FChoice) -> Result<(DMatrix<f64>, MatchingF), DesignError> {
        let n = self.n_states();
        let p = lyap(&self.a.transpose(), &DMatrix::identity(n, n))
            .map_err(DesignError::lti("Lyapunov P in the law's coordinates"))?;
        let cl = ClosedLoop::from_parts(
            self.a.clone(),
            self.b_u.clone(),
            self.b_d.clone(),
            self.c.clone(),
            0,
            TimeBase::Continuous,
        )?;
        let f = cl.matching_f(&p, choice)?;
        Ok((p, f))
    }
}
