//! MIMO state-space systems `x' = A x + B u, y = C x + D u` (continuous) or
//! `x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]` (discrete, period `ts` in seconds).

use nalgebra::DMatrix;

use super::LtiError;
use super::error::{check_finite, check_shape, check_square};

/// The time base of a system: continuous, or discrete with a sample period in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeBase {
    /// Continuous time (Laplace variable `s`).
    Continuous,
    /// Discrete time with sample period `ts` > 0 seconds (shift variable `z`).
    Discrete {
        /// Sample period in seconds.
        ts: f64,
    },
}

impl std::fmt::Display for TimeBase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TimeBase::Continuous => write!(f, "continuous"),
            TimeBase::Discrete { ts } => write!(f, "discrete (ts = {ts} s)"),
        }
    }
}

/// A linear time-invariant system in state-space form.
///
/// Invariants (checked by [`StateSpace::new`]): `A` is n x n, `B` n x m, `C` p x n, `D` p x m,
/// all entries finite, and a discrete time base has a finite positive period.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    time: TimeBase,
}

impl StateSpace {
    /// Builds a system after checking shapes, finiteness and the time base.
    ///
    /// # Errors
    /// [`LtiError::NotSquare`], [`LtiError::Dimension`], [`LtiError::NonFinite`] or
    /// [`LtiError::BadSamplePeriod`], naming the offending matrix.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        time: TimeBase,
    ) -> Result<Self, LtiError> {
        check_square("A", &a)?;
        let n = a.nrows();
        if b.nrows() != n {
            return Err(LtiError::Dimension {
                what: "B rows",
                expected: format!("{n}"),
                got: format!("{}", b.nrows()),
            });
        }
        if c.ncols() != n {
            return Err(LtiError::Dimension {
                what: "C columns",
                expected: format!("{n}"),
                got: format!("{}", c.ncols()),
            });
        }
        check_shape("D", &d, c.nrows(), b.ncols())?;
        check_finite("A", &a)?;
        check_finite("B", &b)?;
        check_finite("C", &c)?;
        check_finite("D", &d)?;
        if let TimeBase::Discrete { ts } = time
            && !(ts.is_finite() && ts > 0.0)
        {
            return Err(LtiError::BadSamplePeriod(ts));
        }
        Ok(Self { a, b, c, d, time })
    }

    /// A static gain `y = D u` (no states).
    pub fn gain(d: DMatrix<f64>, time: TimeBase) -> Result<Self, LtiError> {
        let (p, m) = d.shape();
        Self::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, m),
            DMatrix::zeros(p, 0),
            d,
            time,
        )
    }

    /// State matrix `A`.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Input matrix `B`.
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Output matrix `C`.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Feedthrough matrix `D`.
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// Time base.
    pub fn time(&self) -> TimeBase {
        self.time
    }
    /// Number of states n.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs m.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs p.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
    /// The four matrices, consuming the system.
    pub fn into_parts(self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (self.a, self.b, self.c, self.d)
    }
}
