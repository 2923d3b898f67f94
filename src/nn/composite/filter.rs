//! The regressor filter `G_yu` and the low-pass of the learning signals ([module
//! docs](super), "Filtered regressor" and "Learning law").
//!
//! `G_yu = -C (sI - A)^{-1} B_u` is the known nominal channel from `u_f` to `y` of the closed
//! loop (12), which is fed `-u_f`. It is reduced to a minimal realization, then by balanced
//! truncation ([`balred`]) to the smallest order whose H-infinity error bound
//! `2 sum(discarded Hankel singular values)` is at most `filter_tol` times the largest one,
//! ZOH-discretized at `ts` (`B_d = -∫_0^ts e^{A t} dt B_u`) and brought to real Schur form
//! by an orthogonal transformation, so that `A_d z` is a quasi-triangular product.

use nalgebra::DMatrix;

use crate::config::ConfigError;
use crate::lti::Discretization;
use crate::lti::real_schur;
use crate::lti::{StateSpace, TimeBase};
use crate::lti::{balred, hsvd, order_for_tolerance};
use crate::nn::NnError;
use crate::nn::status::{check_finite, dim_err};

/// The discrete filter `G_yu` used for the regressor, in real Schur coordinates: `A_d` is
/// upper quasi-triangular (zero below the first subdiagonal), so `A_d z` costs about half a
/// dense product.
#[derive(Debug, Clone)]
pub(in crate::nn) struct Channel {
    pub(in crate::nn) ad: DMatrix<f64>,
    pub(in crate::nn) bd: DMatrix<f64>,
    pub(in crate::nn) c: DMatrix<f64>,
}

impl Channel {
    /// `G_yu` of the closed loop (12) `(A, B_u, C)` (fed `-u_f`) at `ts`, truncated to
    /// `filter_tol` (0: the minimal realization); a continuous loop is ZOH-discretized after
    /// the reduction, a discrete one (sampled at `ts`) is used as it is.
    ///
    /// # Errors
    /// [`NnError::Dimension`] for inconsistent sizes, [`NnError::NonFinite`] for NaN/inf
    /// entries, a [`NnError::Config`] on `law.filter_tol` if the balanced truncation fails,
    /// and on `ts` if the minimal realization, the ZOH discretization or the Schur form
    /// fails.
    pub(in crate::nn) fn from_closed_loop(
        a_cl: &DMatrix<f64>,
        b_u_cl: &DMatrix<f64>,
        c_cl: &DMatrix<f64>,
        time_base: TimeBase,
        ts: f64,
        filter_tol: f64,
    ) -> Result<Self, NnError> {
        if let TimeBase::Discrete { ts: t } = time_base
            && t != ts
        {
            return Err(ConfigError::new(
                "ts",
                format!("the discrete closed loop is sampled at {t} s, the law at {ts} s"),
            )
            .into());
        }
        let nx = a_cl.nrows();
        if nx == 0 || a_cl.ncols() != nx {
            return Err(dim_err("A", "square nx x nx, nx >= 1".into(), a_cl));
        }
        let nu = b_u_cl.ncols();
        if b_u_cl.nrows() != nx || nu == 0 {
            return Err(dim_err("B_u", format!("{nx} x nu, nu >= 1"), b_u_cl));
        }
        let ny = c_cl.nrows();
        if c_cl.ncols() != nx || ny == 0 {
            return Err(dim_err("C", format!("ny x {nx}, ny >= 1"), c_cl));
        }
        check_finite("A", a_cl)?;
        check_finite("B_u", b_u_cl)?;
        check_finite("C", c_cl)?;
        // G_yu = -C (sI - A)^-1 B_u: the input matrix is -B_u.
        let sys = StateSpace::new(
            a_cl.clone(),
            -b_u_cl,
            c_cl.clone(),
            DMatrix::zeros(ny, nu),
            time_base,
        )
        .and_then(|s| s.minreal(None))
        .map_err(|e| ConfigError::new("ts", format!("minimal realization of G_yu: {e}")))?;
        // balanced truncation: the smallest order whose H-infinity error bound
        // 2 sum(discarded HSVs) is at most filter_tol times the largest HSV
        let sys = if filter_tol > 0.0 {
            let hsv = hsvd(&sys).map_err(|e| {
                ConfigError::new(
                    "law.filter_tol",
                    format!("Hankel singular values of G_yu: {e}"),
                )
            })?;
            let order = order_for_tolerance(&hsv, filter_tol);
            balred(&sys, order)
                .map_err(|e| {
                    ConfigError::new(
                        "law.filter_tol",
                        format!("balanced truncation of G_yu: {e}"),
                    )
                })?
                .sys
        } else {
            sys
        };
        let sys = match time_base {
            TimeBase::Continuous => sys
                .c2d(ts, Discretization::Zoh)
                .map_err(|e| ConfigError::new("ts", format!("ZOH discretization of G_yu: {e}")))?,
            TimeBase::Discrete { .. } => sys,
        };
        let (ad, bd, c, _) = sys.into_parts();
        let (u, t) = real_schur(&ad)
            .map_err(|e| ConfigError::new("ts", format!("Schur form of G_yu: {e}")))?;
        Ok(Self {
            ad: t,
            bd: u.tr_mul(&bd),
            c: c * &u,
        })
    }

    /// From discrete matrices already in quasi-triangular form (an exported filter).
    ///
    /// # Errors
    /// [`NnError::Dimension`] for inconsistent sizes or a nonzero entry below the first
    /// subdiagonal of `A_d` (the product in [`advance`](Self::advance) skips those),
    /// [`NnError::NonFinite`] for NaN/inf entries.
    pub(in crate::nn) fn from_matrices(
        ad: &DMatrix<f64>,
        bd: &DMatrix<f64>,
        c: &DMatrix<f64>,
    ) -> Result<Self, NnError> {
        let nx = ad.nrows();
        if nx == 0 || ad.ncols() != nx {
            return Err(dim_err(
                "regressor filter A",
                "square nx x nx, nx >= 1".into(),
                ad,
            ));
        }
        if (0..nx).any(|j| (j + 2..nx).any(|i| ad[(i, j)] != 0.0)) {
            return Err(dim_err(
                "regressor filter A",
                "upper quasi-triangular (zero below the first subdiagonal)".into(),
                ad,
            ));
        }
        if bd.nrows() != nx || bd.ncols() == 0 {
            return Err(dim_err(
                "regressor filter B",
                format!("{nx} x nu, nu >= 1"),
                bd,
            ));
        }
        if c.ncols() != nx || c.nrows() == 0 {
            return Err(dim_err(
                "regressor filter C",
                format!("ny x {nx}, ny >= 1"),
                c,
            ));
        }
        check_finite("regressor filter A", ad)?;
        check_finite("regressor filter B", bd)?;
        check_finite("regressor filter C", c)?;
        Ok(Self {
            ad: ad.clone(),
            bd: bd.clone(),
            c: c.clone(),
        })
    }

    /// `out = A_d z` column by column, using the quasi-triangular structure.
    #[inline(always)]
    pub(super) fn advance(&self, z: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        let nx = self.ad.nrows();
        let a = self.ad.as_slice();
        for (zc, oc) in z
            .as_slice()
            .chunks_exact(nx)
            .zip(out.as_mut_slice().chunks_exact_mut(nx))
        {
            oc.fill(0.0);
            for (j, &zj) in zc.iter().enumerate() {
                let rows = (j + 2).min(nx);
                for (o, aij) in oc[..rows].iter_mut().zip(&a[j * nx..j * nx + rows]) {
                    *o += aij * zj;
                }
            }
        }
    }
}

/// States of the low-pass of the learning signals (`error_cutoff_hz`): two exact first-order
/// sections `s+ = p s + (1 - p) x` in cascade, `p = e^{-2 pi f_c ts}`, on every entry of
/// `Psi`, `y0` and `y`.
#[derive(Debug, Clone)]
pub(super) struct ErrorLowPass {
    /// States: `[section 1 | section 2]` of `Psi` (`ny x 2p`), `y0` and `y` (`ny x 2`).
    pub(super) psi: DMatrix<f64>,
    pub(super) y0: DMatrix<f64>,
    pub(super) y: DMatrix<f64>,
}

impl ErrorLowPass {
    /// Zero states for `ny` outputs and `p` weights.
    pub(super) fn zeros(ny: usize, p: usize) -> Self {
        Self {
            psi: DMatrix::zeros(ny, 2 * p),
            y0: DMatrix::zeros(ny, 2),
            y: DMatrix::zeros(ny, 2),
        }
    }

    /// Filters `x` (`ny x cols`, column-major) into `out`, from the states `s` into `s_new`.
    #[inline(always)]
    pub(super) fn apply(
        pole: f64,
        s: &DMatrix<f64>,
        s_new: &mut DMatrix<f64>,
        x: &[f64],
        out: &mut [f64],
    ) {
        let cols = s.ncols() / 2;
        let ny = s.nrows();
        for c in 0..cols {
            for r in 0..ny {
                let v = x[c * ny + r];
                let s1 = pole * s[(r, c)] + (1.0 - pole) * v;
                let s2 = pole * s[(r, cols + c)] + (1.0 - pole) * s1;
                s_new[(r, c)] = s1;
                s_new[(r, cols + c)] = s2;
                out[c * ny + r] = s2;
            }
        }
    }
}
