//! Digital Butterworth low-pass filters as cascades of second-order sections (what
//! `scipy.signal.butter(n, fc, fs = 1/ts, output = "sos")` designs), stepped without allocation.
//!
//! Design (bilinear transform with prewarping, as scipy):
//! - the analog prototype of order `n` has its poles on the circle of radius
//!   `ω_a = (2/ts) tan(π fc ts)` (the cutoff `fc` in Hz prewarped, so that the digital filter's
//!   gain at `fc` is exactly `1/√2`): `s_k = ω_a e^{jθ_k}`, `θ_k = π/2 + π (2k + 1)/(2n)`,
//!   `k = 0..n-1`, and no finite zeros;
//! - each pole maps to `z_k = (2/ts + s_k) / (2/ts - s_k)`, every zero to `z = -1`;
//! - a conjugate pair gives the section `g (1 + 2 z⁻¹ + z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)` with
//!   `a1 = -2 Re z_k`, `a2 = |z_k|²`, and a real pole (odd `n`) the first-order section
//!   `g (1 + z⁻¹) / (1 + a1 z⁻¹)` with `a1 = -z_k`; each `g` makes its section's DC gain 1,
//!   so the cascade's DC gain is 1 (the Butterworth normalization).
//!
//! Sections are ordered by increasing pole radius (the most resonant last, as scipy's
//! `zpk2sos`); scipy puts the whole gain into the first section, so the sections' numerators
//! differ from scipy's by factors whose product is 1, and the cascade is the same filter.
//! Each section runs in transposed direct form II: `y = b0 x + s1`,
//! `s1 ← b1 x - a1 y + s2`, `s2 ← b2 x - a2 y`. State is kept apart from the coefficients
//! ([`SosState`]), so one design serves several signals.

use super::LtiError;

/// One second-order section `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Numerator `[b0, b1, b2]`.
    pub b: [f64; 3],
    /// Denominator `[a1, a2]` (`a0 = 1`).
    pub a: [f64; 2],
}

/// A cascade of second-order sections (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Sos {
    sections: Vec<Section>,
}

/// The state of one signal through an [`Sos`]: two values per section, zero at the start.
#[derive(Debug, Clone, PartialEq)]
pub struct SosState {
    s: Vec<[f64; 2]>,
}

impl Sos {
    /// The Butterworth low-pass of order `order` (1..=20) with the cutoff `cutoff_hz` at the
    /// sample period `ts` (s); `0 < cutoff_hz < 1/(2 ts)`.
    ///
    /// # Errors
    /// [`LtiError::Dimension`] for an order outside 1..=20 or a cutoff outside
    /// `(0, Nyquist)`, [`LtiError::BadSamplePeriod`] for a non-finite or non-positive `ts`.
    pub fn butterworth_lowpass(order: usize, cutoff_hz: f64, ts: f64) -> Result<Self, LtiError> {
        if !(1..=20).contains(&order) {
            return Err(LtiError::Dimension {
                what: "Butterworth order",
                expected: "1..=20".into(),
                got: order.to_string(),
            });
        }
        if !(ts.is_finite() && ts > 0.0) {
            return Err(LtiError::BadSamplePeriod(ts));
        }
        let nyquist = 0.5 / ts;
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < nyquist) {
            return Err(LtiError::Dimension {
                what: "Butterworth cutoff (Hz)",
                expected: format!("a value in (0, {nyquist}) (the Nyquist frequency)"),
                got: cutoff_hz.to_string(),
            });
        }
        let c = 2.0 / ts;
        let wa = c * (std::f64::consts::PI * cutoff_hz * ts).tan();
        let n = order as f64;
        // (radius², section) pairs: one per conjugate pair (upper half plane), one real pole
        let mut sections: Vec<(f64, Section)> = Vec::with_capacity(order.div_ceil(2));
        for k in 0..order / 2 {
            let th =
                std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * (2 * k + 1) as f64 / (2.0 * n);
            let (sr, si) = (wa * th.cos(), wa * th.sin());
            // z = (c + s) / (c - s)
            let (nr, ni, dr, di) = (c + sr, si, c - sr, -si);
            let den = dr * dr + di * di;
            let zr = (nr * dr + ni * di) / den;
            let zi = (ni * dr - nr * di) / den;
            let a1 = -2.0 * zr;
            let a2 = zr * zr + zi * zi;
            let g = (1.0 + a1 + a2) / 4.0;
            sections.push((
                a2,
                Section {
                    b: [g, 2.0 * g, g],
                    a: [a1, a2],
                },
            ));
        }
        if order % 2 == 1 {
            // the real pole s = -ω_a
            let z = (c - wa) / (c + wa);
            let g = (1.0 - z) / 2.0;
            sections.push((
                z * z,
                Section {
                    b: [g, g, 0.0],
                    a: [-z, 0.0],
                },
            ));
        }
        sections.sort_by(|x, y| x.0.total_cmp(&y.0));
        Ok(Self {
            sections: sections.into_iter().map(|(_, s)| s).collect(),
        })
    }

    /// The sections, in the order they are applied.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// A zero state for this cascade.
    pub fn state(&self) -> SosState {
        SosState {
            s: vec![[0.0; 2]; self.sections.len()],
        }
    }

    /// One sample: `x` through every section, `state` advanced; allocation-free. A state of
    /// another cascade's length panics (a programmer error).
    #[inline]
    pub fn step(&self, state: &mut SosState, x: f64) -> f64 {
        assert_eq!(
            state.s.len(),
            self.sections.len(),
            "SosState of another Sos"
        );
        let mut v = x;
        for (sec, s) in self.sections.iter().zip(state.s.iter_mut()) {
            let y = sec.b[0] * v + s[0];
            s[0] = sec.b[1] * v - sec.a[0] * y + s[1];
            s[1] = sec.b[2] * v - sec.a[1] * y;
            v = y;
        }
        v
    }

    /// The gain `|H(e^{jω ts})|` at `f_hz` (Hz) for the sample period `ts`.
    pub fn gain_at(&self, f_hz: f64, ts: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f_hz * ts;
        let (c1, s1, c2, s2) = (w.cos(), -w.sin(), (2.0 * w).cos(), -(2.0 * w).sin());
        self.sections.iter().fold(1.0, |g, sec| {
            let nr = sec.b[0] + sec.b[1] * c1 + sec.b[2] * c2;
            let ni = sec.b[1] * s1 + sec.b[2] * s2;
            let dr = 1.0 + sec.a[0] * c1 + sec.a[1] * c2;
            let di = sec.a[0] * s1 + sec.a[1] * s2;
            g * ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt()
        })
    }
}

impl SosState {
    /// Back to zero.
    pub fn reset(&mut self) {
        self.s.fill([0.0; 2]);
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.s.iter().flatten().all(|v| v.is_finite())
    }
}
