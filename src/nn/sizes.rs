//! The sizes a law's integer parameters imply (basis size `N`, delay-line length, the number
//! of `f64` values of the compensator's state), computed with checked arithmetic before
//! anything is allocated.
//!
//! A scenario bounds these through its `[limits]` (memory and work estimates). An exported
//! controller ([`crate::export`]) has no scenario: its sizes are checked against the fixed
//! caps [`MAX_TAP_SPAN`] and [`MAX_STATE_VALUES`] instead, so that a damaged or hostile
//! `controller.json` is refused with an error rather than aborting the host process on an
//! allocation it cannot satisfy.

use crate::config::ConfigError;

use super::{BasisConfig, CompositeLaw};

/// The longest delay line (samples) of an exported law: `(taps - 1) tap_spacing + 1`,
/// `rate_lag + 1`. 2^20 samples is 17 minutes at 1 kHz.
pub const MAX_TAP_SPAN: usize = 1 << 20;

/// The most `f64` values an exported compensator's state may hold (delay lines, weights,
/// the filtered regressor and the matrices `L`, `Q`, the Newton factors): 2^25 values,
/// 256 MiB.
pub const MAX_STATE_VALUES: usize = 1 << 25;

/// Sizes implied by a law for given channel counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LawSizes {
    /// Number of basis functions `N` (bias included).
    pub n_basis: usize,
    /// Longest delay line, samples.
    pub span: usize,
    /// The key that sets the longest delay line (`tap_spacing`, `rate_lag`, ...).
    pub span_key: &'static str,
    /// Upper bound on the `f64` values of the compensator's state.
    pub state_values: usize,
}

impl LawSizes {
    /// Checks the sizes against [`MAX_TAP_SPAN`] and [`MAX_STATE_VALUES`].
    ///
    /// # Errors
    /// A [`ConfigError`] on [`span_key`](Self::span_key) or on `taps` naming the size and
    /// the cap.
    pub fn check_caps(&self) -> Result<(), ConfigError> {
        if self.span > MAX_TAP_SPAN {
            return Err(ConfigError::new(
                self.span_key,
                format!(
                    "a delay line of {} samples exceeds the cap of {MAX_TAP_SPAN}",
                    self.span
                ),
            ));
        }
        if self.state_values > MAX_STATE_VALUES {
            return Err(ConfigError::new(
                "taps",
                format!(
                    "the compensator's state would hold {} values (N = {}), more than the cap of {MAX_STATE_VALUES}",
                    self.state_values, self.n_basis
                ),
            ));
        }
        Ok(())
    }
}

fn overflow(field: &str) -> ConfigError {
    ConfigError::new(field, "the sizes it implies overflow an integer")
}

/// `(taps - 1) spacing + 1`, checked.
pub(crate) fn tap_span(taps: usize, spacing: usize, field: &str) -> Result<usize, ConfigError> {
    taps.saturating_sub(1)
        .checked_mul(spacing)
        .and_then(|s| s.checked_add(1))
        .ok_or_else(|| overflow(field))
}

/// Checked sum of products, `Σ a_i b_i`.
fn dot(terms: &[(usize, usize)], field: &str) -> Result<usize, ConfigError> {
    terms.iter().try_fold(0usize, |acc, &(a, b)| {
        a.checked_mul(b)
            .and_then(|p| acc.checked_add(p))
            .ok_or_else(|| overflow(field))
    })
}

/// Sizes of law (18) or (32) on the basis `basis` with `nd` excitation channels, `nu`
/// control channels and a rate model of `nx` states (0 for law (18)).
///
/// # Errors
/// A [`ConfigError`] on `taps` or `tap_spacing` when a size overflows.
pub fn paper_sizes(
    basis: &BasisConfig,
    nd: usize,
    nu: usize,
    nx: usize,
) -> Result<LawSizes, ConfigError> {
    let n_basis = dot(&[(nd, basis.taps), (usize::from(basis.bias), 1)], "taps")?;
    let span = tap_span(basis.taps, basis.tap_spacing, "tap_spacing")?;
    // delay line, W and its update, L (N x N), Q and the filtered state (law (32))
    let state_values = dot(
        &[
            (nd, span),
            (2 * nu.max(1), n_basis),
            (n_basis, n_basis),
            (nx, n_basis.checked_add(8).ok_or_else(|| overflow("taps"))?),
        ],
        "taps",
    )?;
    Ok(LawSizes {
        n_basis,
        span,
        span_key: "tap_spacing",
        state_values,
    })
}

/// Sizes of the composite law with `nd` excitation, `ny` output and `nu` control channels
/// and a regressor filter of `nx` states (mirrors the layout of
/// [`CompositeCompensator`](super::CompositeCompensator): displacement, rate, `|rate|` and
/// velocity channel groups, each a tap-0 ring buffer).
///
/// # Errors
/// A [`ConfigError`] on the key whose size overflows.
pub fn composite_sizes(
    law: &CompositeLaw,
    nd: usize,
    ny: usize,
    nu: usize,
    nx: usize,
) -> Result<LawSizes, ConfigError> {
    let or = |s: usize, fallback: usize| if s == 0 { fallback } else { s };
    let rate_groups = if law.rate_taps > 0 {
        1 + usize::from(law.rate_abs)
    } else {
        0
    };
    let velocity_groups = usize::from(law.velocity_taps > 0);
    let mut span = (
        tap_span(law.taps, law.tap_spacing, "tap_spacing")?,
        "tap_spacing",
    );
    if law.rate_taps > 0 {
        let key = "rate_tap_spacing";
        let s = tap_span(
            law.rate_taps,
            or(law.rate_tap_spacing, law.tap_spacing),
            key,
        )?;
        span = span.max((s, key));
    }
    if law.velocity_taps > 0 {
        let key = "velocity_tap_spacing";
        let s = tap_span(
            law.velocity_taps,
            or(law.velocity_tap_spacing, law.tap_spacing),
            key,
        )?;
        span = span.max((s, key));
    }
    let lag = (
        law.rate_lag
            .checked_add(1)
            .ok_or_else(|| overflow("rate_lag"))?,
        "rate_lag",
    );
    let span = span.max(lag);
    let n_basis = dot(
        &[
            (nd, law.taps),
            (
                nd.checked_mul(rate_groups)
                    .ok_or_else(|| overflow("rate_taps"))?,
                law.rate_taps,
            ),
            (nd * velocity_groups, law.velocity_taps),
            (usize::from(law.bias), 1),
        ],
        "taps",
    )?;
    let groups = dot(&[(nd, 1 + rate_groups + velocity_groups)], "taps")?;
    let p = dot(&[(n_basis, nu.max(1))], "taps")?;
    let psi_cols = dot(&[(groups, nu.max(1))], "taps")?;
    let nz = dot(&[(psi_cols, 1), (nu, 1), (1, 1)], "taps")?;
    let psi_hist = dot(&[(ny.max(1), psi_cols)], "taps")?;
    // ring buffers, filter states, the regressor history, L / Q and the Newton factors
    let state_values = dot(
        &[
            (nd, lag.0),
            (groups, span.0),
            (psi_hist, span.0),
            (2 * nx.max(1), nz),
            (4 * p, p),
            (8 * ny.max(1), p),
        ],
        "taps",
    )?;
    Ok(LawSizes {
        n_basis,
        span: span.0,
        span_key: span.1,
        state_values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_defaults_are_small() {
        let s = paper_sizes(&BasisConfig::default(), 2, 2, 32).unwrap();
        assert_eq!((s.n_basis, s.span), (8, 4));
        assert!(s.state_values < 1000, "{s:?}");
        s.check_caps().unwrap();
    }

    #[test]
    fn composite_defaults_match_the_layout() {
        let law = CompositeLaw::default();
        let s = composite_sizes(&law, 2, 2, 2, 10).unwrap();
        // 2 x 6 displacement taps, 2 x 2 velocity taps, bias
        assert_eq!(s.n_basis, 17);
        // velocity taps 2 spaced 20: 21 slots; displacement 6 spaced 10: 51
        assert_eq!(s.span, 51);
        s.check_caps().unwrap();
    }

    #[test]
    fn overflow_and_caps_are_errors() {
        let huge = BasisConfig {
            taps: usize::MAX / 2,
            tap_spacing: 3,
            ..BasisConfig::default()
        };
        let e = paper_sizes(&huge, 2, 2, 0).unwrap_err();
        assert!(e.to_string().contains("overflow"), "{e}");
        let long = BasisConfig {
            taps: 2,
            tap_spacing: MAX_TAP_SPAN,
            ..BasisConfig::default()
        };
        let e = paper_sizes(&long, 2, 2, 0)
            .unwrap()
            .check_caps()
            .unwrap_err();
        assert!(e.to_string().starts_with("`tap_spacing`"), "{e}");
        let wide = BasisConfig {
            taps: 10_000,
            ..BasisConfig::default()
        };
        let e = paper_sizes(&wide, 2, 2, 0)
            .unwrap()
            .check_caps()
            .unwrap_err();
        assert!(e.to_string().contains("values"), "{e}");
    }
}
