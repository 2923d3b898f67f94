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
            format!("must be finite, got {value}"),
        ));
    }
    if value <= 0.0 {
        return Err(ConfigError::new(field, format!("must be > 0, got {value}")));
    }
    Ok(())
}

/// Checks that `value` is finite and >= 0.
pub fn non_negative(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() {
        return Err(ConfigError::new(
            field,
            format!("must be finite, got {value}"),
        ));
    }
    if value < 0.0 {
        return Err(ConfigError::new(
            field,
            format!("must be >= 0, got {value}"),
        ));
    }
    Ok(())
}

/// Checks that `value` is finite.
pub fn finite(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() {
        return Err(ConfigError::new(
            field,
            format!("must be finite, got {value}"),
        ));
    }
    Ok(())
}
