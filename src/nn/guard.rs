//! A guard around any adaptive compensator (`[nn.guard]`): adaptation that cannot drive the
//! actuator over its limits, does not learn noise or from a silent excitation, and is faded
//! out when it makes the loop worse than the fixed LQG loop would be.
//!
//! Conventions: SI units, sample period `ts`; `u_f` is *added* to the linear control (enters
//! (12) as `-u_f`); `G_yu` is the nominal closed-loop channel from `u_f` to `y` of (12),
//! discrete (minimal, balanced-truncated to `filter_tol`, ZOH, real Schur form: the composite
//! law's regressor filter).
//!
//! # Per sample `k`
//! 1. **Predictions.** Two copies of `G_yu` run: one on the applied compensation `u_a`, one on
//!    the part of the law's output that was *not* applied, `u_f - u_a`. From them
//!    `y0 = y - G_yu[u_a]` is the error the fixed loop would have (exact for the nominal
//!    model whatever the weights did), and `y_law = y + G_yu[u_f - u_a]` the error the loop
//!    would have with the law's output applied in full. The law learns from `y_law` (equal to
//!    `y` while nothing is withheld), so that clipping and fading do not bias it.
//! 2. **Low-pass.** `y_law` and `y0` pass the critically damped second-order low-pass
//!    `(p / (s + p))^2`, `p = 2 pi cutoff_hz` (two exact first-order sections). Its output's
//!    noise is `sigma_lp = sigma sqrt(sum h_k^2)` for white sensor noise `sigma` (the LVDT's,
//!    from `[sensors]`, or `noise_sigma`), `h` its impulse response: a fraction of `sigma`.
//! 3. **Dead zone.** Learning is frozen while the mean square of the low-passed `y_law` over
//!    `dead_zone_window_s` (exponential window) is below `(dead_zone sigma_lp)^2`: there is
//!    nothing left to learn but noise.
//! 4. **Excitation.** Learning is frozen while the mean square of the excitation `d` over
//!    `excitation_window_s` is zero or below `excitation_floor` times its largest value so
//!    far (a silent start, the coda of a record). Both tests are a few multiplications: no
//!    eigenvalue, no allocation.
//! 5. **Supervisor.** Mean squares over `window_s` of the low-passed `y_law` (`J_a`) and
//!    `y0` (`J_0`). Adaptation *hurts* when `J_a > hurt_ratio^2 J_0 + (dead_zone sigma_lp)^2`;
//!    it stops hurting when `J_a <= J_0`. While it hurts the fade factor `a` falls linearly
//!    to 0 in `fade_s`; otherwise it rises back to 1 in `recover_s` (no step either way).
//!    Every entry into the hurting state counts as one fallback.
//! 6. **Bound.** `u_a = a clamp(u_f, -u_max, u_max)` with
//!    `u_max = min(stroke_share x_max / |G_xu|_1, velocity_share v_max / |G_vu|_1)`, where
//!    `|G_xu|_1`, `|G_vu|_1` are the peak-to-peak (l1) gains `sum_k |h_k|` of the nominal
//!    closed-loop channels from `u_f` to the actuator's displacement and velocity and
//!    `x_max`, `v_max` the scenario's stroke and velocity limits: whatever the law does,
//!    its share of the actuator's motion stays within `stroke_share` of the stroke (for the
//!    nominal loop). A frequency-domain bound would not hold through a resonance; the l1
//!    gain does.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::composite::filter::Channel;
use super::status::NnError;
use crate::config::{ConfigError, non_negative, positive};

/// Scenario section `[nn.guard]` (module docs). Off by default (the paper's laws as the
/// paper ran them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuardConfig {
    /// Guard every adaptive row.
    pub enabled: bool,
    /// Share of the stroke limit the compensation alone may use (> 0).
    pub stroke_share: f64,
    /// Share of the velocity limit the compensation alone may use (> 0).
    pub velocity_share: f64,
    /// Cut-off of the learning-signal low-pass, Hz (> 0).
    pub cutoff_hz: f64,
    /// Dead zone, in standard deviations of the low-passed sensor noise (>= 0).
    pub dead_zone: f64,
    /// Window of the dead zone's mean square, s (> 0).
    pub dead_zone_window_s: f64,
    /// Window of the supervisor's mean squares, s (> 0).
    pub window_s: f64,
    /// RMS ratio of the adaptive to the fixed loop's error above which adaptation hurts
    /// (>= 1).
    pub hurt_ratio: f64,
    /// Time to fade the compensation from full to zero, s (> 0).
    pub fade_s: f64,
    /// Time to bring it back from zero to full, s (> 0).
    pub recover_s: f64,
    /// Excitation below this fraction of its largest windowed mean square freezes learning
    /// (>= 0).
    pub excitation_floor: f64,
    /// Window of the excitation's mean square, s (> 0).
    pub excitation_window_s: f64,
    /// Balanced truncation of the guard's `G_yu` (>= 0).
    pub filter_tol: f64,
    /// Standard deviation of the sensor noise on `y`, m (`None`: the LVDT's from
    /// `[sensors]`).
    pub noise_sigma: Option<f64>,
}

impl Default for GuardConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            stroke_share: 0.5,
            velocity_share: 0.5,
            cutoff_hz: 20.0,
            dead_zone: 1.0,
            dead_zone_window_s: 0.1,
            window_s: 1.0,
            hurt_ratio: 1.2,
            fade_s: 0.5,
            recover_s: 5.0,
            excitation_floor: 1e-3,
            excitation_window_s: 0.5,
            filter_tol: 1e-3,
            noise_sigma: None,
        }
    }
}

impl GuardConfig {
    /// Checks every field (bare key names).
    ///
    /// # Errors
    /// A [`ConfigError`] naming the field out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("stroke_share", self.stroke_share)?;
        positive("velocity_share", self.velocity_share)?;
        positive("cutoff_hz", self.cutoff_hz)?;
        non_negative("dead_zone", self.dead_zone)?;
        positive("dead_zone_window_s", self.dead_zone_window_s)?;
        positive("window_s", self.window_s)?;
        if !(self.hurt_ratio >= 1.0 && self.hurt_ratio.is_finite()) {
            return Err(ConfigError::new(
                "hurt_ratio",
                format!("must be >= 1 and finite, got {}", self.hurt_ratio),
            ));
        }
        positive("fade_s", self.fade_s)?;
        positive("recover_s", self.recover_s)?;
        non_negative("excitation_floor", self.excitation_floor)?;
        positive("excitation_window_s", self.excitation_window_s)?;
        non_negative("filter_tol", self.filter_tol)?;
        if let Some(s) = self.noise_sigma {
            non_negative("noise_sigma", s)?;
        }
        Ok(())
    }
}

/// What a guard is built from (what an export holds).
#[derive(Debug, Clone, PartialEq)]
pub struct GuardParts {
    /// The settings.
    pub config: GuardConfig,
    /// The bound `u_max` on every channel of `u_f` (`INFINITY`: no limit known).
    pub uf_max: f64,
    /// The l1 gains of the nominal channels `u_f -> x` and `u_f -> ẋ` (largest row sums).
    pub l1_gains: (f64, f64),
    /// Standard deviation of the sensor noise on `y`, m.
    pub noise_sigma: f64,
    /// The discrete `G_yu` `(A_d, B_d, C)` (real Schur form).
    pub filter: (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
}

impl GuardParts {
    /// The parts for the closed loop (12) `(A, B_u, C)` (fed `-u_f`; `time_base`), sampled at
    /// `ts`, with the l1 gains and limits already known.
    ///
    /// # Errors
    /// As the composite law's regressor filter (a [`NnError::Config`] on `filter_tol` or
    /// `ts`), and on an invalid configuration.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        config: &GuardConfig,
        a_cl: &DMatrix<f64>,
        b_u_cl: &DMatrix<f64>,
        c_cl: &DMatrix<f64>,
        time_base: crate::lti::TimeBase,
        ts: f64,
        l1_gains: (f64, f64),
        limits: (f64, f64),
        noise_sigma: f64,
    ) -> Result<Self, NnError> {
        config.validate().map_err(|e| e.within("nn.guard"))?;
        let ch = Channel::from_closed_loop(a_cl, b_u_cl, c_cl, time_base, ts, config.filter_tol)
            .map_err(|e| match e {
                NnError::Config(c) => NnError::Config(c.within("nn.guard")),
                e => e,
            })?;
        let bound = |share: f64, limit: f64, gain: f64| {
            if limit.is_finite() && gain > 0.0 {
                share * limit / gain
            } else {
                f64::INFINITY
            }
        };
        let uf_max = bound(config.stroke_share, limits.0, l1_gains.0).min(bound(
            config.velocity_share,
            limits.1,
            l1_gains.1,
        ));
        Ok(Self {
            config: config.clone(),
            uf_max,
            l1_gains,
            noise_sigma: config.noise_sigma.unwrap_or(noise_sigma),
            filter: (ch.ad, ch.bd, ch.c),
        })
    }
}

/// The peak-to-peak (l1) gain of the stable discrete system `(A, B, C, D)`: for each output
/// row `i`, `sum_j sum_k |h_k(i, j)|` (`h_0 = D`, `h_k = C A^{k-1} B`), summed until the
/// impulse response's state has decayed below `1e-14` of its largest norm or `max_samples`
/// samples; the largest row sum. Allocates (design time).
pub fn l1_gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    max_samples: usize,
) -> f64 {
    let (ny, nu) = d.shape();
    let mut rows = vec![0.0; ny];
    for i in 0..ny {
        rows[i] = (0..nu).map(|j| d[(i, j)].abs()).sum();
    }
    let mut x = b.clone();
    let mut next = x.clone();
    let mut peak = x.norm();
    for _ in 0..max_samples {
        let h = c * &x;
        for i in 0..ny {
            rows[i] += (0..nu).map(|j| h[(i, j)].abs()).sum::<f64>();
        }
        next.gemm(1.0, a, &x, 0.0);
        std::mem::swap(&mut x, &mut next);
        let n = x.norm();
        peak = peak.max(n);
        if n <= 1e-14 * peak {
            break;
        }
    }
    rows.into_iter().fold(0.0, f64::max)
}

/// The guard's running part (module docs): built from [`GuardParts`], stepped around the
/// law without allocation ([`before`](Self::before), [`after`](Self::after)).
#[derive(Debug, Clone)]
pub struct Guard {
    parts: GuardParts,
    // configuration derived once
    pole: f64,
    alpha_w: f64,
    alpha_dz: f64,
    alpha_ex: f64,
    dz2: f64,
    hurt2: f64,
    fade_step: f64,
    recover_step: f64,
    // state
    z_app: DVector<f64>,
    z_diff: DVector<f64>,
    lp_law: DMatrix<f64>,
    lp_fix: DMatrix<f64>,
    ms_law: f64,
    ms_fix: f64,
    ms_dz: f64,
    ex_ms: f64,
    ex_peak: f64,
    fade: f64,
    hurting: bool,
    fallbacks: u64,
    learning: bool,
    // scratch
    y_law: Vec<f64>,
    y0: Vec<f64>,
    z_next: DVector<f64>,
    withheld: DVector<f64>,
    applied: DVector<f64>,
}

impl Guard {
    /// The guard of `parts` at the sample period `ts`.
    ///
    /// # Errors
    /// [`NnError::Config`] for an invalid configuration or `ts`, [`NnError::Dimension`]
    /// for an inconsistent filter.
    pub fn new(parts: &GuardParts, ts: f64) -> Result<Self, NnError> {
        parts.config.validate().map_err(|e| e.within("nn.guard"))?;
        positive("ts", ts)?;
        let (ad, bd, c) = &parts.filter;
        let ch = Channel::from_matrices(ad, bd, c)?;
        let (nx, nu, ny) = (ch.ad.nrows(), ch.bd.ncols(), ch.c.nrows());
        let cfg = &parts.config;
        let pole = (-2.0 * std::f64::consts::PI * cfg.cutoff_hz * ts).exp();
        let window = |s: f64| (-ts / s).exp();
        // noise gain sum h_k^2 of the two-section low-pass, from its impulse response
        let (mut s1, mut s2, mut gain) = (1.0 - pole, 0.0, 0.0);
        for _ in 0..1_000_000 {
            s2 = pole * s2 + (1.0 - pole) * s1;
            s1 *= pole;
            gain += s2 * s2;
            if s1 < 1e-12 && s2 < 1e-12 {
                break;
            }
        }
        let sigma_lp = parts.noise_sigma * gain.sqrt();
        Ok(Self {
            parts: parts.clone(),
            pole,
            alpha_w: window(cfg.window_s),
            alpha_dz: window(cfg.dead_zone_window_s),
            alpha_ex: window(cfg.excitation_window_s),
            dz2: (cfg.dead_zone * sigma_lp).powi(2),
            hurt2: cfg.hurt_ratio * cfg.hurt_ratio,
            fade_step: ts / cfg.fade_s,
            recover_step: ts / cfg.recover_s,
            z_app: DVector::zeros(nx),
            z_diff: DVector::zeros(nx),
            lp_law: DMatrix::zeros(ny, 2),
            lp_fix: DMatrix::zeros(ny, 2),
            ms_law: 0.0,
            ms_fix: 0.0,
            ms_dz: 0.0,
            ex_ms: 0.0,
            ex_peak: 0.0,
            fade: 1.0,
            hurting: false,
            fallbacks: 0,
            learning: true,
            y_law: vec![0.0; ny],
            y0: vec![0.0; ny],
            z_next: DVector::zeros(nx),
            withheld: DVector::zeros(nu),
            applied: DVector::zeros(nu),
        })
    }

    /// Steps 1-5 of sample `k` (module docs) for the excitation `d` and the DSS error `y`
    /// (finite, `ny`): the learning signal [`y_law`](Self::y_law), the fade factor for this
    /// sample's output; returns whether the law may learn. Does not allocate.
    pub fn before(&mut self, d: &[f64], y: &[f64]) -> bool {
        let c = &self.parts.filter.2;
        let nx = self.z_app.len();
        let (za, zd) = (self.z_app.as_slice(), self.z_diff.as_slice());
        let (p, q) = (self.pole, 1.0 - self.pole);
        let (mut e_law, mut e_fix) = (0.0, 0.0);
        for (i, &yi) in y.iter().enumerate() {
            let (mut ga, mut gd) = (0.0, 0.0);
            for j in 0..nx {
                let cij = c[(i, j)];
                ga += cij * za[j];
                gd += cij * zd[j];
            }
            self.y0[i] = yi - ga;
            self.y_law[i] = yi + gd;
            let lp = |s: &mut DMatrix<f64>, v: f64| {
                s[(i, 0)] = p * s[(i, 0)] + q * v;
                s[(i, 1)] = p * s[(i, 1)] + q * s[(i, 0)];
                s[(i, 1)]
            };
            let a = lp(&mut self.lp_law, self.y_law[i]);
            let f = lp(&mut self.lp_fix, self.y0[i]);
            e_law += a * a;
            e_fix += f * f;
        }
        let mix = |m: &mut f64, alpha: f64, v: f64| *m = alpha * *m + (1.0 - alpha) * v;
        mix(&mut self.ms_law, self.alpha_w, e_law);
        mix(&mut self.ms_fix, self.alpha_w, e_fix);
        mix(&mut self.ms_dz, self.alpha_dz, e_law);
        let ex: f64 = d.iter().map(|v| v * v).sum();
        mix(&mut self.ex_ms, self.alpha_ex, ex);
        self.ex_peak = self.ex_peak.max(self.ex_ms);
        let excited =
            self.ex_ms > 0.0 && self.ex_ms >= self.parts.config.excitation_floor * self.ex_peak;
        self.learning = excited && self.ms_dz > self.dz2;
        if !self.hurting && self.ms_law > self.hurt2 * self.ms_fix + self.dz2 {
            self.hurting = true;
            self.fallbacks += 1;
        } else if self.hurting && self.ms_law <= self.ms_fix {
            self.hurting = false;
        }
        self.fade = if self.hurting {
            (self.fade - self.fade_step).max(0.0)
        } else {
            (self.fade + self.recover_step).min(1.0)
        };
        self.learning
    }

    /// Step 6 and the predictions' advance: `uf_out = a clamp(uf, ±u_max)` from the law's
    /// output `uf`; the two copies of `G_yu` advance with the applied and the withheld
    /// parts. Does not allocate.
    pub fn after(&mut self, uf: &[f64], uf_out: &mut [f64]) {
        let m = self.parts.uf_max;
        for (j, (&raw, out)) in uf.iter().zip(uf_out.iter_mut()).enumerate() {
            let a = self.fade * raw.clamp(-m, m);
            *out = a;
            self.applied[j] = a;
            self.withheld[j] = raw - a;
        }
        let (ad, bd, _) = &self.parts.filter;
        for (z, v) in [
            (&mut self.z_app, &self.applied),
            (&mut self.z_diff, &self.withheld),
        ] {
            self.z_next.gemv(1.0, ad, z, 0.0);
            self.z_next.gemv(1.0, bd, v, 1.0);
            std::mem::swap(z, &mut self.z_next);
        }
    }

    /// The error the law learns from this sample (after [`before`](Self::before)).
    pub fn y_law(&self) -> &[f64] {
        &self.y_law
    }
    /// The predicted error of the fixed loop this sample.
    pub fn y0(&self) -> &[f64] {
        &self.y0
    }
    /// The fade factor `a` (0..1) of this sample's output.
    pub fn fade(&self) -> f64 {
        self.fade
    }
    /// Entries into the hurting state so far.
    pub fn fallbacks(&self) -> u64 {
        self.fallbacks
    }
    /// Whether the law was allowed to learn this sample.
    pub fn learning(&self) -> bool {
        self.learning
    }
    /// The parts it was built from.
    pub fn parts(&self) -> &GuardParts {
        &self.parts
    }
    /// Back to the state after construction.
    pub fn reset(&mut self) {
        self.z_app.fill(0.0);
        self.z_diff.fill(0.0);
        self.lp_law.fill(0.0);
        self.lp_fix.fill(0.0);
        self.ms_law = 0.0;
        self.ms_fix = 0.0;
        self.ms_dz = 0.0;
        self.ex_ms = 0.0;
        self.ex_peak = 0.0;
        self.fade = 1.0;
        self.hurting = false;
        self.fallbacks = 0;
        self.learning = true;
    }
}
