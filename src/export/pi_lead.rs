//! The exported `pi-lead` controller (the vRTHS benchmark's PI + lead baseline,
//! [`PiLead`]): its Tustin difference equations and converters in `pi-lead/controller.json`,
//! read back without a design step (module docs of [`crate::export`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{CONTROLLER_FILE, CONTROLLER_FORMAT, ExportError, FORMAT_VERSION};
use crate::controller::{ConverterConfig, PiLead, PiLeadCoefficients, PiLeadConfig};

/// The controller id of the exported PI + lead controller (its folder's name).
pub const PI_LEAD_ID: &str = "pi-lead";

/// The Tustin coefficients of one channel (the same on every channel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TustinFile {
    /// Lead: `v[k] = b0 w[k] + b1 w[k-1] - a1 v[k-1]`.
    pub b0: f64,
    /// Lead `b1`.
    pub b1: f64,
    /// Lead `a1`.
    pub a1: f64,
    /// PI: `u[k] = kp e[k] + I[k]`.
    pub kp: f64,
    /// PI: `I[k] = I[k-1] + ki_half_ts (e[k] + e[k-1])` (`ki ts / 2`).
    pub ki_half_ts: f64,
}

/// `pi-lead/controller.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PiLeadFile {
    /// [`CONTROLLER_FORMAT`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// [`PI_LEAD_ID`].
    pub controller: String,
    /// Sample period, s.
    pub sample_time_s: f64,
    /// Channels: each has its own lead and PI with the same coefficients.
    pub n_channels: usize,
    /// The continuous design the coefficients were computed from (`[pi_lead]`), for the
    /// record: the reader steps [`tustin`](Self::tustin).
    pub design: PiLeadConfig,
    /// The difference equations that run.
    pub tustin: TustinFile,
    /// The converters at the four points (`null`: none).
    pub converters: Option<ConverterConfig>,
}

/// The `controller.json` of the `pi-lead` controller `cfg` on `n_channels` channels at `ts`.
///
/// # Errors
/// [`ExportError::Design`] when `cfg` is invalid.
pub fn pi_lead_json(cfg: &PiLeadConfig, n_channels: usize, ts: f64) -> Result<String, ExportError> {
    let design = |e: crate::controller::ControllerError| ExportError::Design {
        id: PI_LEAD_ID,
        message: e.to_string(),
    };
    let ctrl = PiLead::new(cfg, n_channels, ts).map_err(design)?;
    let c = ctrl.coefficients();
    let file = PiLeadFile {
        format: CONTROLLER_FORMAT.into(),
        version: FORMAT_VERSION,
        controller: PI_LEAD_ID.into(),
        sample_time_s: ts,
        n_channels,
        design: *cfg,
        tustin: TustinFile {
            b0: c.b0,
            b1: c.b1,
            a1: c.a1,
            kp: c.kp,
            ki_half_ts: c.ki_half_ts,
        },
        converters: ctrl.converter().copied(),
    };
    Ok(super::write::json(&file))
}

/// The `pi-lead` controller of the export in `dir` (`dir/pi-lead/controller.json`), built
/// from its Tustin coefficients ([`PiLead::from_coefficients`]): no design step, and
/// bit-identical steps to the controller that was exported.
///
/// # Errors
/// [`ExportError::Io`] / [`ExportError::Json`] for a missing or malformed file,
/// [`ExportError::Invalid`] for a wrong format, version or id, a channel count out of range,
/// [`ExportError::Controller`] for a non-finite coefficient or an invalid converter.
pub fn pi_lead_from_export(dir: &Path) -> Result<PiLead, ExportError> {
    let path = dir.join(PI_LEAD_ID).join(CONTROLLER_FILE);
    let text = std::fs::read_to_string(&path).map_err(|source| ExportError::Io {
        path: path.clone(),
        source,
    })?;
    let file: PiLeadFile = serde_json::from_str(&text).map_err(|source| ExportError::Json {
        path: path.clone(),
        source,
    })?;
    let invalid = |problem: String| ExportError::Invalid {
        path: path.clone(),
        problem,
    };
    if file.format != CONTROLLER_FORMAT || file.version != FORMAT_VERSION {
        return Err(invalid(format!(
            "format `{}` version {}, expected `{CONTROLLER_FORMAT}` version {FORMAT_VERSION}",
            file.format, file.version
        )));
    }
    if file.controller != PI_LEAD_ID {
        return Err(invalid(format!(
            "controller `{}` in the folder of `{PI_LEAD_ID}`",
            file.controller
        )));
    }
    if file.n_channels == 0 || file.n_channels > super::MAX_DIMENSION {
        return Err(invalid(format!(
            "n_channels: must be in 1..={}, got {}",
            super::MAX_DIMENSION,
            file.n_channels
        )));
    }
    let t = file.tustin;
    let coef = PiLeadCoefficients {
        b0: t.b0,
        b1: t.b1,
        a1: t.a1,
        kp: t.kp,
        ki_half_ts: t.ki_half_ts,
    };
    PiLead::from_coefficients(coef, file.converters, file.n_channels, file.sample_time_s)
        .map_err(|source| ExportError::Controller { path, source })
}
