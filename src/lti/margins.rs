//! Classic and disk stability margins of a SISO loop, as MATLAB `margin`/`allmargin`/
//! `diskmargin` and python-control `stability_margins` define them.
//!
//! Convention: negative feedback around the loop transfer `L` (the loop broken at one point),
//! i.e. the margins of `1 + L = 0`; sensitivity `S = 1/(1 + L)`, complementary sensitivity
//! `T = L/(1 + L)`, `S + T = 1`. The frequency response is evaluated at `s = jω`
//! (continuous) or `z = exp(jω ts)` with `0 ≤ ω ≤ π/ts` (discrete, up to Nyquist);
//! frequencies in rad/s, delays in seconds, phases in degrees.
//!
//! - **Phase crossovers** `ω_pc`: `L(jω_pc)` real and `≤ 0` (including `ω = 0`, and the
//!   Nyquist frequency of a discrete loop, when `L` is negative there). Gain margin
//!   `GM = 1/|L(jω_pc)|`: the factor on the loop gain that puts the Nyquist curve through `-1`.
//!   [`Margins::gain_margin`] is the one with the smallest `|20 log10 GM|` (python-control's
//!   choice): `GM < 1` (negative dB) means a gain *reduction* destabilizes the loop.
//!   Infinite when there is no phase crossover.
//! - **Gain crossovers** `ω_gc`: `|L(jω_gc)| = 1`. Phase margin
//!   `PM = (∠L(jω_gc) mod 360°) - 180°` in `[-180°, 180°)`; [`Margins::phase_margin_deg`] is
//!   the one with the smallest `|PM|`. Infinite when there is no gain crossover.
//! - **Delay margin**: a delay `τ` multiplies `L` by `exp(-jωτ)`; at a gain crossover the
//!   first destabilizing delay is `τ = (PM mod 2π) / ω_gc` (PM in rad); [`Margins::delay_margin`]
//!   is the smallest over the crossovers (MATLAB `allmargin`'s `DelayMargin`), and for a
//!   discrete loop also in samples, `τ / ts`. (A loop with `|L(j∞)| ≥ 1` loses stability under
//!   arbitrarily small delays; that case is not detected.)
//! - **Disk margin** (Seiler, Packard, Gahinet 2020, "An introduction to disk margins", IEEE
//!   Control Systems 40(5), 78-95): the largest `α` such that the loop `L f` stays stable for
//!   every complex multiplicative perturbation `f ∈ D(α, σ) = {(1 + (1-σ)/2 αδ) / (1 - (1+σ)/2 αδ)
//!   : |δ| ≤ 1}` with skew `σ`. From `1 + L f = (1 + L)(1 - αδ (S + (σ-1)/2))`:
//!   `α_max = 1 / ‖S + (σ-1)/2‖∞` (needs a stable closed loop). Balanced, `σ = 0`:
//!   `α_max = 1/‖S - 1/2‖∞ = 2/‖S - T‖∞`; `σ = 1` gives `1/‖S‖∞` (the distance of the Nyquist
//!   curve from `-1`, python-control's `sm`), `σ = -1` gives `1/‖T‖∞`. With `p = α(1-σ)/2`,
//!   `q = α(1+σ)/2` the disk contains the real gains `[(1-p)/(1+q), (1+p)/(1-q)]` (lower end
//!   clipped at 0, upper end infinite for `q ≥ 1`) and the phases
//!   `±arccos((2 - p² - q²) / (2 (1 + pq)))`; for `σ = 0` these are
//!   `[(1 - α/2)/(1 + α/2), (1 + α/2)/(1 - α/2)]` and `±2 arctan(α/2)` (MATLAB `dm2gm`).
//!   Skews are restricted to `[-1, 1]`, where these formulas hold.
//!
//! Search (accuracy): `L` is balanced, reduced once to Hessenberg form and evaluated point by
//! point (`lti/freq.rs`). The frequency grid is logarithmic with 50 points per decade from
//! `1e-4` times the smallest feature frequency (nonzero pole magnitudes of `L` and of the
//! closed loop, and `‖B‖_F ‖C‖_F`) up to `ω_hi = max(10 ‖A‖_F, 2 ‖B‖_F ‖C‖_F / δ)`
//! (continuous; above it `|L - D| ≤ δ` with `δ = min(1e-6, |1 - |D|| / 2)` (at least 1e-9), so
//! no gain crossover lies beyond and any phase crossover there has `GM ≥ 1/(|D| + δ)`), or up
//! to Nyquist (discrete). Around every pole `p` of `L` and of the closed loop (discrete poles
//! mapped by `s = ln z / ts`) the grid also holds `|Im p| + k |Re p|` for
//! `k ∈ {0, ±1/4, ±1/2, ±1, ±2, ±4}`, so lightly damped resonances are sampled across their
//! half-power width (poles within `1e-9 ‖A‖_F`, or `1e-9/ts`, of `s = 0` count as integrators;
//! a grid point on a pole of `L` on the axis is dropped). A crossover is a sign change of `ln|L|` (gain) or of `arg(-L)` without a
//! `±π` wrap (phase) between neighbouring grid points, refined by bisection in `ln ω` to a
//! relative bracket of `1e-14`; a tangency (touching without crossing) is not a crossover.
//! The H∞ peak is the largest of `|S + (σ-1)/2|` at `ω = 0`, `ω → ∞` (continuous: `S = 1/(1+D)`)
//! and the grid's local maxima (those above half the grid maximum), each refined by
//! golden-section search in `ln ω` over its two neighbouring intervals (peak location to
//! about `1e-7` relative, peak value to rounding).

use nalgebra::{Complex, DMatrix};

use super::freq::HessenbergEvaluator;
use super::statespace::FeedbackSign;
use super::{LtiError, StateSpace, TimeBase};

/// Failure of a margin computation. Messages name the quantity and the problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MarginError {
    /// The loop transfer is not single-input single-output.
    #[error("margins need a SISO loop transfer L, got {outputs} outputs x {inputs} inputs")]
    NotSiso {
        /// Inputs of `L`.
        inputs: usize,
        /// Outputs of `L`.
        outputs: usize,
    },
    /// The closed loop `1 + L = 0` is not stable, so the margins (which measure the distance
    /// to instability of a stable loop) are undefined.
    #[error(
        "{what} needs a stable closed loop 1 + L = 0, but it has the pole {pole} ({criterion})"
    )]
    UnstableClosedLoop {
        /// The margin asked for.
        what: &'static str,
        /// The least stable closed-loop pole, formatted.
        pole: String,
        /// The stability criterion violated (`Re s < 0` or `|z| < 1`).
        criterion: &'static str,
    },
    /// A disk-margin skew outside `[-1, 1]` or not finite.
    #[error("disk-margin skew σ must be finite and in [-1, 1], got {0}")]
    BadSkew(f64),
    /// An LTI step (closed loop, poles, frequency response) failed.
    #[error("{step}: {source}")]
    Lti {
        /// The step.
        step: &'static str,
        /// The numerical failure.
        #[source]
        source: LtiError,
    },
}

fn lti(step: &'static str) -> impl FnOnce(LtiError) -> MarginError {
    move |source| MarginError::Lti { step, source }
}

/// A frequency where `L` is real and `≤ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseCrossover {
    /// Frequency (rad/s).
    pub omega: f64,
    /// `1 / |L(jω)|` (absolute; infinite where `L = 0`).
    pub gain_margin: f64,
}

/// A frequency where `|L| = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainCrossover {
    /// Frequency (rad/s).
    pub omega: f64,
    /// `(∠L mod 360°) - 180°`, in `[-180, 180)` degrees.
    pub phase_margin_deg: f64,
    /// `(PM mod 2π) / ω` (s): the smallest delay that destabilizes the loop at this crossover.
    pub delay_margin: f64,
}

/// The disk margin for one skew.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskMargin {
    /// Skew `σ` in `[-1, 1]` (0: balanced).
    pub skew: f64,
    /// `α_max = 1 / ‖S + (σ-1)/2‖∞`.
    pub alpha: f64,
    /// Frequency of the peak (rad/s; infinite when the supremum is the limit `ω → ∞`).
    pub omega: f64,
    /// Real gains inside the disk, `[low, high]` (`high` infinite when unbounded).
    pub gain_range: [f64; 2],
    /// Phase variation inside the disk, `±` this many degrees.
    pub phase_deg: f64,
}

impl DiskMargin {
    /// The disk of size `alpha` and skew `skew` (see the module docs for the formulas).
    pub fn from_alpha(alpha: f64, skew: f64, omega: f64) -> Self {
        let p = alpha * (1.0 - skew) / 2.0;
        let q = alpha * (1.0 + skew) / 2.0;
        let low = ((1.0 - p) / (1.0 + q)).max(0.0);
        let high = if q < 1.0 {
            (1.0 + p) / (1.0 - q)
        } else {
            f64::INFINITY
        };
        let cos = ((2.0 - p * p - q * q) / (2.0 * (1.0 + p * q))).clamp(-1.0, 1.0);
        Self {
            skew,
            alpha,
            omega,
            gain_range: [low, high],
            phase_deg: cos.acos().to_degrees(),
        }
    }

    /// The gain range in dB (`-∞` for a lower gain of 0, `+∞` for an unbounded upper gain).
    pub fn gain_range_db(&self) -> [f64; 2] {
        self.gain_range.map(|g| 20.0 * g.log10())
    }
}

/// The margins of a SISO loop (see the module docs for the definitions).
#[derive(Debug, Clone, PartialEq)]
pub struct Margins {
    /// Time base of `L`.
    pub time: TimeBase,
    /// Every phase crossover found, by increasing frequency.
    pub phase_crossovers: Vec<PhaseCrossover>,
    /// Every gain crossover found, by increasing frequency.
    pub gain_crossovers: Vec<GainCrossover>,
    /// Gain margin (absolute) with the smallest `|dB|`; infinite without phase crossover.
    pub gain_margin: f64,
    /// Its frequency (rad/s).
    pub gain_margin_omega: Option<f64>,
    /// Phase margin (degrees) with the smallest magnitude; infinite without gain crossover.
    pub phase_margin_deg: f64,
    /// Its frequency (rad/s).
    pub phase_margin_omega: Option<f64>,
    /// Smallest delay margin over the gain crossovers (s); infinite without gain crossover.
    pub delay_margin: f64,
    /// Its frequency (rad/s).
    pub delay_margin_omega: Option<f64>,
    /// Balanced (`σ = 0`) disk margin.
    pub disk: DiskMargin,
}

impl Margins {
    /// Gain margin in dB, `20 log10 GM` (infinite without phase crossover).
    pub fn gain_margin_db(&self) -> f64 {
        20.0 * self.gain_margin.log10()
    }

    /// Delay margin in samples (`τ / ts`) for a discrete loop, `None` for a continuous one.
    pub fn delay_margin_samples(&self) -> Option<f64> {
        match self.time {
            TimeBase::Continuous => None,
            TimeBase::Discrete { ts } => Some(self.delay_margin / ts),
        }
    }
}

/// Gain, phase, delay and balanced disk margins of the loop transfer `l` (negative feedback).
///
/// # Errors
/// [`MarginError::NotSiso`]; [`MarginError::UnstableClosedLoop`] if `1 + L = 0` has a root
/// with `Re s ≥ 0` (`|z| ≥ 1`); [`MarginError::Lti`] if the closed loop is ill-posed
/// (`1 + D = 0`), its poles do not converge, or the grid meets a pole of `L` on the axis.
pub fn margins(l: &StateSpace) -> Result<Margins, MarginError> {
    let mut search = Search::new(l, "margins")?;
    let phase_crossovers = search.phase_crossovers()?;
    let gain_crossovers = search.gain_crossovers()?;
    let disk = search.disk(0.0)?;
    let gm = phase_crossovers
        .iter()
        .filter(|c| c.gain_margin.is_finite())
        .min_by(|a, b| {
            a.gain_margin
                .ln()
                .abs()
                .total_cmp(&b.gain_margin.ln().abs())
        });
    let pm = gain_crossovers.iter().min_by(|a, b| {
        a.phase_margin_deg
            .abs()
            .total_cmp(&b.phase_margin_deg.abs())
    });
    let dm = gain_crossovers
        .iter()
        .min_by(|a, b| a.delay_margin.total_cmp(&b.delay_margin));
    Ok(Margins {
        time: l.time(),
        gain_margin: gm.map_or(f64::INFINITY, |c| c.gain_margin),
        gain_margin_omega: gm.map(|c| c.omega),
        phase_margin_deg: pm.map_or(f64::INFINITY, |c| c.phase_margin_deg),
        phase_margin_omega: pm.map(|c| c.omega),
        delay_margin: dm.map_or(f64::INFINITY, |c| c.delay_margin),
        delay_margin_omega: dm.map(|c| c.omega),
        disk,
        phase_crossovers,
        gain_crossovers,
    })
}

/// The disk margin of the loop `l` with skew `skew` (0: balanced, 1: `1/‖S‖∞`, -1: `1/‖T‖∞`).
///
/// # Errors
/// [`MarginError::BadSkew`] for a skew outside `[-1, 1]`, otherwise as [`margins`].
pub fn disk_margin(l: &StateSpace, skew: f64) -> Result<DiskMargin, MarginError> {
    if !(skew.is_finite() && (-1.0..=1.0).contains(&skew)) {
        return Err(MarginError::BadSkew(skew));
    }
    Search::new(l, "disk margin")?.disk(skew)
}

/// The poles of the closed loop `1 + L = 0` (unit negative feedback around `l`).
///
/// # Errors
/// [`MarginError::NotSiso`], [`MarginError::Lti`] (ill-posed loop, eigenvalue failure).
pub fn closed_loop_poles(l: &StateSpace) -> Result<Vec<Complex<f64>>, MarginError> {
    check_siso(l)?;
    let one = StateSpace::gain(DMatrix::identity(1, 1), l.time()).map_err(lti("unit gain"))?;
    l.feedback(&one, FeedbackSign::Negative)
        .map_err(lti("closed loop 1 + L"))?
        .poles()
        .map_err(lti("closed-loop poles"))
}

fn check_siso(l: &StateSpace) -> Result<(), MarginError> {
    if l.n_inputs() != 1 || l.n_outputs() != 1 {
        return Err(MarginError::NotSiso {
            inputs: l.n_inputs(),
            outputs: l.n_outputs(),
        });
    }
    Ok(())
}

/// Points per decade of the logarithmic grid.
const PER_DECADE: f64 = 50.0;
/// Offsets around each pole, in half-power half-widths `|Re p|`.
const POLE_OFFSETS: [f64; 11] = [-4.0, -2.0, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 2.0, 4.0];
/// Bisection stops at this relative bracket.
const BRACKET: f64 = 1e-14;

/// The evaluated loop on its frequency grid.
struct Search {
    ev: HessenbergEvaluator,
    time: TimeBase,
    d: f64,
    /// Grid frequencies (rad/s), increasing; a discrete grid ends at Nyquist.
    omega: Vec<f64>,
    /// `L` on the grid.
    values: Vec<Complex<f64>>,
}

impl Search {
    fn new(l: &StateSpace, what: &'static str) -> Result<Self, MarginError> {
        let cl = closed_loop_poles(l)?;
        let (unstable, criterion) = match l.time() {
            TimeBase::Continuous => (cl.iter().find(|p| p.re >= 0.0), "Re s < 0"),
            TimeBase::Discrete { .. } => (cl.iter().find(|p| p.norm() >= 1.0), "|z| < 1"),
        };
        if let Some(p) = unstable.or_else(|| cl.iter().find(|p| !(p.re.is_finite()))) {
            return Err(MarginError::UnstableClosedLoop {
                what,
                pole: format!("{:.6e} {:+.6e}j", p.re, p.im),
                criterion,
            });
        }
        let lb = l.balance();
        let open = lb.poles().map_err(lti("poles of L"))?;
        let omega = grid(&lb, &open, &cl);
        let mut s = Self {
            ev: HessenbergEvaluator::new(&lb),
            time: l.time(),
            d: l.d()[(0, 0)],
            values: Vec::with_capacity(omega.len()),
            omega: Vec::with_capacity(omega.len()),
        };
        // A grid point on a pole of L on the axis (L infinite there) is dropped.
        for &w in &omega {
            match s.at(w) {
                Ok(v) => {
                    s.values.push(v);
                    s.omega.push(w);
                }
                Err(MarginError::Lti {
                    source: LtiError::Singular { .. },
                    ..
                }) => {}
                Err(e) => return Err(e),
            }
        }
        if s.omega.len() < 2 {
            return Err(MarginError::Lti {
                step: "frequency grid of L",
                source: LtiError::Singular {
                    what: "sI - A on the whole margin grid",
                    rcond: 0.0,
                },
            });
        }
        Ok(s)
    }

    fn point(&self, w: f64) -> Complex<f64> {
        match self.time {
            TimeBase::Continuous => Complex::new(0.0, w),
            TimeBase::Discrete { ts } => Complex::from_polar(1.0, w * ts),
        }
    }

    fn at(&mut self, w: f64) -> Result<Complex<f64>, MarginError> {
        let s = self.point(w);
        Ok(self
            .ev
            .eval(s)
            .map_err(lti("frequency response of L on the margin grid"))?[(0, 0)])
    }

    /// `L` at `ω = 0` (`s = 0` / `z = 1`), `None` if that is a pole.
    fn at_zero(&mut self) -> Option<Complex<f64>> {
        let s = match self.time {
            TimeBase::Continuous => Complex::new(0.0, 0.0),
            TimeBase::Discrete { .. } => Complex::new(1.0, 0.0),
        };
        self.ev.eval(s).ok().map(|g| g[(0, 0)])
    }

    fn nyquist(&self) -> Option<f64> {
        match self.time {
            TimeBase::Continuous => None,
            TimeBase::Discrete { ts } => Some(std::f64::consts::PI / ts),
        }
    }

    /// Bisection in `ln ω` on the sign of `f(L(jω))` between `a` and `b` (signs differ).
    fn bisect(
        &mut self,
        mut a: f64,
        mut b: f64,
        f: impl Fn(Complex<f64>) -> f64,
    ) -> Result<f64, MarginError> {
        let sa = f(self.at(a)?) >= 0.0;
        for _ in 0..200 {
            if b - a <= BRACKET * b {
                break;
            }
            let m = (a * b).sqrt();
            if (f(self.at(m)?) >= 0.0) == sa {
                a = m;
            } else {
                b = m;
            }
        }
        Ok((a * b).sqrt())
    }

    fn phase_crossovers(&mut self) -> Result<Vec<PhaseCrossover>, MarginError> {
        let arg = |g: Complex<f64>| (-g).arg();
        let mut out = Vec::new();
        if let Some(g0) = self.at_zero()
            && g0.re < 0.0
        {
            out.push(PhaseCrossover {
                omega: 0.0,
                gain_margin: 1.0 / g0.norm(),
            });
        }
        // Nyquist is handled on its own: L is real there and its argument rounding noise, so
        // the last interval is scanned up to just below it.
        let mut omega = self.omega.clone();
        let mut values = self.values.clone();
        let nyquist = self.nyquist();
        if let Some(wn) = nyquist {
            let w = wn * (1.0 - 1e-7);
            let g = self.at(w)?;
            if let (Some(o), Some(v)) = (omega.last_mut(), values.last_mut()) {
                *o = w;
                *v = g;
            }
        }
        let nyquist_negative = nyquist.is_some() && self.values[self.omega.len() - 1].re < 0.0;
        for k in 0..omega.len().saturating_sub(1) {
            let (ga, gb) = (values[k], values[k + 1]);
            if ga.norm() == 0.0 || gb.norm() == 0.0 {
                continue;
            }
            let (pa, pb) = (arg(ga), arg(gb));
            if (pa >= 0.0) != (pb >= 0.0) && (pa - pb).abs() < std::f64::consts::PI {
                let w = self.bisect(omega[k], omega[k + 1], arg)?;
                if nyquist_negative && w > omega[omega.len() - 1] * (1.0 - 1e-6) {
                    continue; // the Nyquist crossover itself, added below
                }
                let g = self.at(w)?;
                out.push(PhaseCrossover {
                    omega: w,
                    gain_margin: 1.0 / g.norm(),
                });
            }
        }
        if let (Some(wn), true) = (nyquist, nyquist_negative) {
            let g = self.values[self.omega.len() - 1];
            out.push(PhaseCrossover {
                omega: wn,
                gain_margin: 1.0 / g.norm(),
            });
        }
        Ok(out)
    }

    fn gain_crossovers(&mut self) -> Result<Vec<GainCrossover>, MarginError> {
        let lnmag = |g: Complex<f64>| g.norm().ln();
        let mut out = Vec::new();
        for k in 0..self.omega.len().saturating_sub(1) {
            let (fa, fb) = (lnmag(self.values[k]), lnmag(self.values[k + 1]));
            if (fa >= 0.0) != (fb >= 0.0) {
                let w = self.bisect(self.omega[k], self.omega[k + 1], lnmag)?;
                let g = self.at(w)?;
                let pm = g.arg().to_degrees().rem_euclid(360.0) - 180.0;
                let tau = pm.to_radians().rem_euclid(2.0 * std::f64::consts::PI) / w;
                out.push(GainCrossover {
                    omega: w,
                    phase_margin_deg: pm,
                    delay_margin: tau,
                });
            }
        }
        Ok(out)
    }

    /// The balanced-or-skewed disk margin from the H∞ peak of `S + (σ-1)/2`.
    fn disk(&mut self, skew: f64) -> Result<DiskMargin, MarginError> {
        let c = (skew - 1.0) / 2.0;
        let val = |g: Complex<f64>| (Complex::new(1.0, 0.0) / (g + 1.0) + c).norm();
        // ω = 0 (an integrator: L = ∞, S = 0) and, continuous, ω → ∞ (S = 1/(1 + D)).
        let mut best = (self.at_zero().map_or(c.abs(), val), 0.0);
        if self.time == TimeBase::Continuous {
            let v = (1.0 / (1.0 + self.d) + c).abs();
            if v > best.0 {
                best = (v, f64::INFINITY);
            }
        }
        let vals: Vec<f64> = self.values.iter().map(|g| val(*g)).collect();
        let top = vals.iter().copied().fold(0.0, f64::max);
        for (k, &v) in vals.iter().enumerate() {
            if v > best.0 {
                best = (v, self.omega[k]);
            }
        }
        for k in 1..vals.len().saturating_sub(1) {
            if vals[k] > vals[k - 1] && vals[k] >= vals[k + 1] && vals[k] >= 0.5 * top {
                let (w, v) = self.golden(self.omega[k - 1], self.omega[k + 1], &val)?;
                if v > best.0 {
                    best = (v, w);
                }
            }
        }
        let alpha = if best.0 > 0.0 {
            1.0 / best.0
        } else {
            f64::INFINITY
        };
        Ok(DiskMargin::from_alpha(alpha, skew, best.1))
    }

    /// Golden-section search for the maximum of `f(L(jω))` over `[a, b]` in `ln ω`.
    fn golden(
        &mut self,
        a: f64,
        b: f64,
        f: &impl Fn(Complex<f64>) -> f64,
    ) -> Result<(f64, f64), MarginError> {
        let r = (5f64.sqrt() - 1.0) / 2.0;
        let (mut lo, mut hi) = (a.ln(), b.ln());
        let mut x1 = hi - r * (hi - lo);
        let mut x2 = lo + r * (hi - lo);
        let mut f1 = f(self.at(x1.exp())?);
        let mut f2 = f(self.at(x2.exp())?);
        for _ in 0..80 {
            if hi - lo <= 1e-15 * hi.abs().max(1.0) {
                break;
            }
            if f1 >= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - r * (hi - lo);
                f1 = f(self.at(x1.exp())?);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + r * (hi - lo);
                f2 = f(self.at(x2.exp())?);
            }
        }
        Ok(if f1 >= f2 {
            (x1.exp(), f1)
        } else {
            (x2.exp(), f2)
        })
    }
}

/// A pole's centre frequency and half-power half-width (rad/s); discrete poles via `ln z / ts`.
/// Poles within `1e-9` of the scale (`‖A‖_F`, or `1/ts`) of the origin count as integrators.
fn pole_feature(time: TimeBase, scale: f64, p: Complex<f64>) -> Option<(f64, f64, f64)> {
    let (s, scale) = match time {
        TimeBase::Continuous => (p, scale),
        TimeBase::Discrete { ts } => {
            if p.norm() == 0.0 {
                return None;
            }
            (p.ln() / ts, 1.0 / ts)
        }
    };
    let mag = s.norm();
    (mag > 1e-9 * scale && mag.is_finite()).then_some((mag, s.im.abs(), s.re.abs()))
}

/// The search grid (see the module docs).
fn grid(l: &StateSpace, open: &[Complex<f64>], closed: &[Complex<f64>]) -> Vec<f64> {
    let time = l.time();
    let feats: Vec<(f64, f64, f64)> = open
        .iter()
        .chain(closed)
        .filter_map(|p| pole_feature(time, l.a().norm(), *p))
        .collect();
    let beta = l.b().norm() * l.c().norm();
    let mut scales: Vec<f64> = feats.iter().map(|f| f.0).collect();
    if beta > 0.0 && beta.is_finite() {
        scales.push(beta);
    }
    let smallest = scales.iter().copied().fold(f64::INFINITY, f64::min);
    let mut lo = if smallest.is_finite() {
        1e-4 * smallest
    } else {
        1e-4
    };
    let hi = match time {
        TimeBase::Continuous => {
            let d = l.d()[(0, 0)].abs();
            let delta = (0.5 * (1.0 - d).abs()).clamp(1e-9, 1e-6);
            (10.0 * l.a().norm()).max(2.0 * beta / delta).max(10.0 * lo)
        }
        TimeBase::Discrete { ts } => {
            let wn = std::f64::consts::PI / ts;
            lo = lo.min(1e-4 * wn);
            wn
        }
    };
    let decades = (hi / lo).log10();
    let n = (decades * PER_DECADE).ceil().max(2.0) as usize;
    let mut w: Vec<f64> = (0..=n)
        .map(|i| lo * (hi / lo).powf(i as f64 / n as f64))
        .collect();
    for &(mag, centre, half) in &feats {
        let c = if centre > 0.0 { centre } else { mag };
        for k in POLE_OFFSETS {
            let x = c + k * half;
            if x > lo && x < hi {
                w.push(x);
            }
        }
    }
    w.sort_by(f64::total_cmp);
    w.dedup_by(|b, a| (*b - *a) <= 1e-12 * *b);
    if let Some(last) = w.last_mut() {
        *last = hi;
    }
    w
}
