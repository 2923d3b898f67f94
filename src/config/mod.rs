//! The validation vocabulary of scenario files: [`ConfigError`] (a key path and the problem)
//! and the checks every section uses (`positive`, `non_negative`, `finite`).
//!
//! A leaf: it imports nothing from the crate, so every section config (`model`, `truth`,
//! `signal`, `nn`, `design`, ...) can validate itself without depending on the scenario that
//! composes them.

/// A scenario value that failed validation: names the key path and the problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{field}`: {problem}")]
pub struct ConfigError {
    /// Dotted key path, e.g. `rig.m3` or `truth.actuator.gain`.
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}

impl ConfigError {
    /// A new error for `field`.
    pub fn new(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            problem: problem.into(),
        }
    }

    /// Prefixes the field path with a section name (`section.field`).
    pub fn within(mut self, section: &str) -> Self {
        self.field = format!("{section}.{}", self.field);
        self
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn positive(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() {
        return Err(ConfigError::new(
            field,
            format!("must be finite, got {}", human(value)),
        ));
    }
    if value <= 0.0 {
        return Err(ConfigError::new(
            field,
            format!("must be > 0, got {}", human(value)),
        ));
    }
    Ok(())
}

/// Checks that `value` is finite and >= 0.
pub fn non_negative(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() {
        return Err(ConfigError::new(
            field,
            format!("must be finite, got {}", human(value)),
        ));
    }
    if value < 0.0 {
        return Err(ConfigError::new(
            field,
            format!("must be >= 0, got {}", human(value)),
        ));
    }
    Ok(())
}

/// Checks that `value` is finite.
pub fn finite(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() {
        return Err(ConfigError::new(
            field,
            format!("must be finite, got {}", human(value)),
        ));
    }
    Ok(())
}

pub(crate) mod human;
pub(crate) mod slot;
pub(crate) mod tagged;

pub use human::{DIGITS, Human, human};
pub use slot::{Slot, SlotResult};

/// Serde helpers for per-channel arrays (`[front, rear]`): a TOML array with more or fewer
/// values than the rig has channels is refused with "invalid length", never truncated.
///
/// `toml` hands an array to a fixed-size Rust array without checking that it ends; serde's
/// `[f64; N]` reads `N` values and stops, so `k3 = [a, b, c]` would silently drop `c`.
/// Use with `#[serde(deserialize_with = "crate::config::channels::exact")]` (or
/// `channels::optional` for an `Option<[f64; N]>` field).
pub(crate) mod channels {
    use std::fmt;
    use std::marker::PhantomData;

    use serde::de::{self, Deserializer, IgnoredAny, SeqAccess, Visitor};

    struct Exact<const N: usize>(PhantomData<[f64; N]>);

    impl<'de, const N: usize> Visitor<'de> for Exact<N> {
        type Value = [f64; N];

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            if N == 2 {
                write!(f, "2 values, one per channel (front, rear)")
            } else {
                write!(f, "{N} values, one per channel")
            }
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
            let mut out = [0.0; N];
            for (i, slot) in out.iter_mut().enumerate() {
                *slot = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(i, &self))?;
            }
            let mut n = N;
            while seq.next_element::<IgnoredAny>()?.is_some() {
                n += 1;
            }
            if n != N {
                return Err(de::Error::invalid_length(n, &self));
            }
            Ok(out)
        }
    }

    /// An array of exactly `N` numbers.
    ///
    /// # Errors
    /// "invalid length" for more or fewer values, the format's error for a wrong type.
    pub fn exact<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
        d.deserialize_seq(Exact::<N>(PhantomData))
    }

    struct Optional<const N: usize>;

    impl<'de, const N: usize> Visitor<'de> for Optional<N> {
        type Value = Option<[f64; N]>;

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "an array of {N} values, one per channel")
        }

        fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }

        fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
            exact(d).map(Some)
        }
    }

    /// An optional array of exactly `N` numbers (absent = `None`).
    ///
    /// # Errors
    /// As [`exact`].
    pub fn optional<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<Option<[f64; N]>, D::Error> {
        d.deserialize_option(Optional::<N>)
    }
}
