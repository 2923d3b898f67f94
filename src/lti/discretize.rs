//! Discretization of continuous-time systems with sample period `ts` (seconds).
//!
//! - Zero-order hold ([`Discretization::Zoh`]): exact for piecewise-constant inputs,
//!   `exp([[A, B], [0, 0]] ts) = [[Ad, Bd], [0, I]]`, i.e. `Ad = e^(A ts)`,
//!   `Bd = ∫_0^ts e^(A t) dt B`; `Cd = C`, `Dd = D`. The matrix exponential is nalgebra's
//!   Padé scaling-and-squaring (a port of scipy's `expm`), so the results match
//!   `scipy.signal.cont2discrete(..., method='zoh')`.
//! - Tustin / bilinear ([`Discretization::Tustin`]): `s = (2/ts) (z - 1)/(z + 1)`, **without
//!   frequency prewarping**, in the convention of `scipy.signal.cont2discrete(..., 'bilinear')`
//!   (generalized bilinear with `alpha = 1/2`) and python-control `sample_system(..,
//!   'bilinear')`: with `M = I - (ts/2) A`,
//!   `Ad = M^-1 (I + (ts/2) A)`, `Bd = M^-1 B ts`, `Cd = C M^-1`, `Dd = D + (ts/2) C M^-1 B`.
//!   The transfer function is exactly `G((2/ts)(z-1)/(z+1))`; the state coordinates (and so
//!   `Bd`, `Cd`) follow scipy's split, which is one of many equivalent choices.

use nalgebra::DMatrix;

use super::LtiError;
use super::dense::{inverse_checked, norm1};
use super::error::{check_finite, check_square};
use super::statespace::{StateSpace, TimeBase};

/// Largest accepted 1-norm of `[A B] ts` for the ZOH exponential (its 10th power must stay
/// below the overflow threshold).
pub const ZOH_NORM_LIMIT: f64 = 1e25;

/// Discretization method for [`StateSpace::c2d`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretization {
    /// Zero-order hold on the input (exact for piecewise-constant inputs).
    Zoh,
    /// Bilinear (Tustin) transform without prewarping.
    Tustin,
}

fn check_period(ts: f64) -> Result<(), LtiError> {
    if ts.is_finite() && ts > 0.0 {
        Ok(())
    } else {
        Err(LtiError::BadSamplePeriod(ts))
    }
}

/// Zero-order-hold matrices `(Ad, Bd) = (e^(A ts), ∫_0^ts e^(A t) dt B)` through the
/// augmented matrix exponential `exp([[A, B], [0, 0]] ts)`.
///
/// # Errors
/// [`LtiError::BadSamplePeriod`] unless `ts` is finite and > 0; [`LtiError::NotSquare`],
/// [`LtiError::Dimension`] or [`LtiError::NonFinite`] for bad `A`, `B`;
/// [`LtiError::TooLarge`] if `‖[A B] ts‖_1 > ZOH_NORM_LIMIT`;
/// [`LtiError::NonFinite`] (what = "ZOH matrix exponential") if the exponential overflows.
pub fn zoh_matrices(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    ts: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LtiError> {
    check_period(ts)?;
    check_square("A", a)?;
    let n = a.nrows();
    if b.nrows() != n {
        return Err(LtiError::Dimension {
            what: "B rows",
            expected: format!("{n}"),
            got: format!("{}", b.nrows()),
        });
    }
    check_finite("A", a)?;
    check_finite("B", b)?;
    let m = b.ncols();
    if n == 0 {
        return Ok((DMatrix::zeros(0, 0), DMatrix::zeros(0, m)));
    }
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * ts));
    // nalgebra's expm derives its squaring count from norms of powers of the matrix; an
    // overflowing power would make that count unbounded, so such inputs are refused.
    let norm = norm1(&aug);
    if norm.is_nan() || norm > ZOH_NORM_LIMIT {
        return Err(LtiError::TooLarge {
            what: "ZOH: 1-norm of [A B] ts",
            value: norm,
            limit: ZOH_NORM_LIMIT,
        });
    }
    let e = aug.exp();
    check_finite("ZOH matrix exponential", &e)?;
    Ok((
        e.view((0, 0), (n, n)).clone_owned(),
        e.view((0, n), (n, m)).clone_owned(),
    ))
}

impl StateSpace {
    /// Discretizes a continuous-time system with period `ts` seconds (module docs for the
    /// formulas of each method).
    ///
    /// # Errors
    /// [`LtiError::WrongTimeBase`] for a discrete system, [`LtiError::BadSamplePeriod`] unless
    /// `ts` is finite and > 0, [`LtiError::Singular`] for Tustin if `I - (ts/2) A` is singular
    /// (a pole at `s = 2/ts`), [`LtiError::NonFinite`] if the result overflows.
    ///
    /// # Examples
    /// ZOH of the lag `x' = -2 x + u`, `y = x` at `ts = 0.1` s: `Ad = e^(-0.2)`,
    /// `Bd = (1 - e^(-0.2)) / 2`.
    /// ```
    /// use nalgebra::DMatrix;
    /// use dss_nn::lti::Discretization;
    /// use dss_nn::lti::{StateSpace, TimeBase};
    ///
    /// let m = |v: f64| DMatrix::from_element(1, 1, v);
    /// let sys = StateSpace::new(m(-2.0), m(1.0), m(1.0), m(0.0), TimeBase::Continuous).unwrap();
    /// let d = sys.c2d(0.1, Discretization::Zoh).unwrap();
    /// assert!((d.a()[(0, 0)] - (-0.2f64).exp()).abs() < 1e-15);
    /// assert!((d.b()[(0, 0)] - (1.0 - (-0.2f64).exp()) / 2.0).abs() < 1e-15);
    /// ```
    pub fn c2d(&self, ts: f64, method: Discretization) -> Result<StateSpace, LtiError> {
        if self.time() != TimeBase::Continuous {
            return Err(LtiError::WrongTimeBase {
                what: "c2d",
                needed: "continuous",
            });
        }
        check_period(ts)?;
        let time = TimeBase::Discrete { ts };
        match method {
            Discretization::Zoh => {
                let (ad, bd) = zoh_matrices(self.a(), self.b(), ts)?;
                StateSpace::new(ad, bd, self.c().clone(), self.d().clone(), time)
            }
            Discretization::Tustin => {
                let n = self.n_states();
                let half = 0.5 * ts;
                let ident = DMatrix::<f64>::identity(n, n);
                let minv = inverse_checked(
                    "Tustin: I - (ts/2) A (pole at s = 2/ts)",
                    &(&ident - self.a() * half),
                )?;
                let ad = &minv * (&ident + self.a() * half);
                let bd = &minv * self.b() * ts;
                let cd = self.c() * &minv;
                let dd = self.d() + (&cd * self.b()) * half;
                StateSpace::new(ad, bd, cd, dd, time)
            }
        }
    }
}
