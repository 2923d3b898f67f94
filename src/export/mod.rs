//! An exported controller: the discrete controller that runs, its NN compensator and state
//! source, written as JSON plus one CSV per matrix, and read back bit-exactly without any
//! design step ([`write_export`], [`from_export`]).
//!
//! A real-time target (a C loop through the `dss-nn-ffi` library, or MATLAB / Python
//! without dss-nn) needs exactly what [`Setup::controller`](crate::sim::Setup::controller)
//! builds: the ZOH-discretized controller (39) (`x̂[k+1] = A x̂[k] + B_d d[k] + B_y y[k]`,
//! `u_lin[k] = C x̂[k]`, `C = -K`), for the NN kinds the compensator (16) with law (18), (32)
//! or the composite law, and for law (32) the state source (the ZOH-discretized observer of
//! (12) or the design model (36)). These are the [`ControllerParts`](crate::controller::ControllerParts); the export writes them
//! and [`from_export`] rebuilds them with [`ControllerParts::build`](crate::controller::ControllerParts::build), which solves no
//! Riccati equation, runs no balanced truncation and discretizes nothing, so the rebuilt
//! controller steps bit-identically to `Setup::controller(kind)`.
//!
//! # Layout
//! ```text
//! DIR/export.json                 manifest
//! DIR/<controller id>/controller.json
//! DIR/<controller id>/<matrix>.csv    one per matrix named in controller.json
//! DIR/substructure/substructure.json  a component plant's numerical substructure
//! DIR/substructure/<matrix>.csv
//! ```
//! One folder per exported controller id of the scenario's `controllers` (`lqr`,
//! `lqr-nn-emod`, `lqr-nn-param-error`, `lqr-nn-composite`, `lqr-nn-inverse`, `pi-lead`);
//! the simulation-only rows (`ideal`, `ats`, [`not_exportable`]) have none:
//! [`write_export_rows`] (what `dss-nn design --export` calls) leaves them out and names
//! them, [`write_export`] refuses them. [`load_controller`] reads either kind of controller
//! back, [`substructure_from_export`] the substructure ([`Substructure`]).
//!
//! # `export.json`
//! - `format`: `"dss-nn-export"`; `version`: `2` (readers refuse other values; version 1
//!   called the `model-state` source `true-state` and had no `matrix_filter` or `T`);
//! - `dss_nn_version`: the crate version that wrote it; `scenario`: the scenario's `name`;
//! - `sample_time_s`: the sample period `ts` (s);
//! - `controllers`: the controller ids, one folder each;
//! - `substructure`: `"substructure"`, the folder of the numerical substructure (absent for
//!   a plant without component parts; an addition within version 2).
//!
//! # `pi-lead/controller.json`
//! The vRTHS benchmark's PI + lead baseline ([`PiLead`](crate::controller::PiLead)), no
//! matrices: `format` `"dss-nn-controller"`, `version` `2`, `controller` `"pi-lead"`,
//! `sample_time_s`, `n_channels` (each channel its own lead and PI, the same
//! coefficients), `design` (the continuous `[pi_lead]` keys it was computed from, for the
//! record), `tustin` (what runs: `b0`, `b1`, `a1` of the lead
//! `v[k] = b0 w[k] + b1 w[k-1] - a1 v[k-1]`, `kp` and `ki_half_ts = ki ts / 2` of the PI
//! `I[k] = I[k-1] + ki_half_ts (e[k] + e[k-1])`, `u[k] = kp e[k] + I[k]`), `converters`
//! (`span`, `quantum` of the four A/D-D/A points, `null`: none). The files of the DSS
//! controllers are unchanged by it (hence still version 2).
//!
//! # `substructure/substructure.json`
//! The numerical substructure of a component plant as the RTHS target integrates it
//! ([`Substructure`]: the inputs, outputs and order of one sample are stated there):
//! `format` `"dss-nn-substructure"`, `version` `2`, `sample_time_s`, `integration` (`"rk4"`:
//! the blocks below are the continuous `ẋ = A x + B v`, `y = C x + D v`, one classical RK4
//! step of `ts` per sample with the excitation at `t_k`, `t_k + ts/2`, `t_k + ts` and the
//! force held; `"zoh"`: they are the discrete `x[k+1] = A x[k] + B v[k]`), `n_excitations`
//! (`nd`), `n_interface` (interface DOFs), `force_delay_samples` (a load-cell reading enters
//! that many samples late), `numerical` (`A`, `B`, `C`, `D`; inputs `[d; f]` in m/s² (or the
//! excitation's unit) and N, outputs in m, the interface displacements first), `reference`
//! (the reference structure, inputs `d`, or `null`), `kinematics` (`disp` = `C_i`, `vel` =
//! `C_i A`, `acc_state` = `C_i A²`, `acc_input` = `C_i A B` of the continuous model: the
//! interface's displacement, velocity and acceleration, or `null` when the interface outputs
//! are not displacements).
//!
//! # `controller.json`
//! - `format`: `"dss-nn-controller"`; `version`: `2`; `controller`: the id (= folder name);
//! - `sample_time_s`: `ts` (s); `n_excitations` (`nd`, channels of `d`, m), `n_outputs`
//!   (`ny`, channels of the DSS error `y = z1 - z2`, m), `n_inputs` (`nu`, channels of the
//!   control `u`), `n_states` (states of (39));
//! - `linear`: the matrices `A`, `B_d`, `B_y`, `C` of (39) above (discrete, `C = -K`);
//! - `weight_bound`: the largest accepted `‖W‖_F` (`null`: no bound);
//! - `compensator`: `null` for `lqr`, else an object with `kind`:
//!   - `"paper"` (laws (18), (32)): `basis` (the `[nn.basis]` keys: `a`, `b`, `c`,
//!     `input_scale`, `taps`, `tap_spacing`, `bias`; `S(v) = a/(1+e^{-b v}) - c`), `law`
//!     (`law = "e-mod"` with `gamma`, `sigma`; or `"param-error"` with `gamma`, `sigma`, `k`
//!     (s), `l` (1/s), `integrator`, `matrix_filter`), `F` (`nu x ny`), `A_cl` and `B_u_cl`
//!     (`A`, `B_u` of the closed loop (12) as the continuous rate model the laws are written
//!     for, `ClosedLoop::rate_model`; law (32) only, else `null`), `T` (law (32) in other
//!     coordinates, `nn.realization`: the map from (12)'s state to those of `A_cl`, `B_u_cl`;
//!     `null` in (12)'s own), `W0` (initial weights, `N x nu`);
//!   - `"composite"`: `law` (the `[nn.composite]` keys), `filter` (`A`, `B`, `C` of the
//!     discrete regressor filter `G_yu` in real Schur coordinates: `z[k+1] = A z[k] + B v[k]`,
//!     output `C z[k]`), `velocity_model` (`A`, `B`, `C`, `D` of the discrete strut-velocity
//!     model, or `null` without velocity channels), `W0` (`N x nu`);
//!   - `"inverse"` (the adaptive inverse compensator on the target state): `law` (the
//!     `[nn.inverse]` keys), `filter` (as the composite law's), `W0` (`N x nu`); the
//!     controller then reads the target state `[x_t; ẋ_t]` (`2 ny` values) every sample
//!     (`dss_nn_controller_step_target` in the C API);
//! - `guard` (absent for an unguarded controller): `config` (the `[nn.guard]` keys),
//!   `uf_max` (the bound on `|u_f|`, `null`: none), `l1_gains`, `noise_sigma` (m), `filter`
//!   (`A`, `B`, `C` of the discrete `G_yu` its predictions run); an addition within version
//!   2 (a file without it reads as before);
//! - `state_source`: `null` except for law (32): `estimate` (`"observer"`: inputs
//!   `[d; -u_f; y]`, state `x̃` of (12); `"model-state"`: the design model (36), inputs
//!   `[u; d]`), and its discrete `A`, `B`, `C`, `D`. The simulation-only `true-state`
//!   source cannot be exported.
//!
//! # Sizes
//! Reading allocates nothing for a declared size before it is checked: every `rows` and
//! `cols` at most [`MAX_DIMENSION`], `rows x cols` (checked multiplication) no more numbers
//! than the CSV's bytes can hold, and the law's `taps`, `tap_spacing`, `rate_lag`, ... (which
//! no file backs) within [`nn::MAX_TAP_SPAN`](crate::nn::MAX_TAP_SPAN) samples of delay line
//! and [`nn::MAX_STATE_VALUES`](crate::nn::MAX_STATE_VALUES) values of compensator state. A
//! damaged export is an [`ExportError::Invalid`], never an aborted process.
//!
//! A matrix is `{"file": "A.csv", "rows": r, "cols": c}`: the CSV in the same folder has `r`
//! lines of `c` comma-separated numbers, no header (an empty file when `r` or `c` is 0).
//! Every number, in the JSON and the CSVs, is the shortest decimal that parses back to the
//! same `f64` ([`crate::io::float`]), so any correctly rounding reader (Rust, `numpy.loadtxt`,
//! MATLAB `readmatrix`/`jsondecode`) gets the exact bits.

mod pi_lead;
mod read;
mod substructure;
mod substructure_file;
mod write;

pub use pi_lead::{PI_LEAD_ID, PiLeadFile, TustinFile, pi_lead_from_export};
pub use read::{ExportedController, from_export, load_controller, read_parts};
pub use substructure::{Substructure, SubstructureError};
pub use substructure_file::{
    KinematicsFile, MAX_FORCE_DELAY, SUBSTRUCTURE_DIR, SUBSTRUCTURE_FILE, SUBSTRUCTURE_FORMAT,
    SubstructureFile, substructure_files, substructure_from_export,
};
pub use write::{ExportReport, export_files, not_exportable, write_export, write_export_rows};

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::controller::ControllerError;
use crate::nn::{BasisConfig, CompositeLaw, GuardConfig, InverseLaw, LawConfig};

/// The `format` of `export.json`.
pub const MANIFEST_FORMAT: &str = "dss-nn-export";
/// The `format` of `controller.json`.
pub const CONTROLLER_FORMAT: &str = "dss-nn-controller";
/// The format version written and accepted.
pub const FORMAT_VERSION: u32 = 2;
/// The manifest's file name.
pub const MANIFEST_FILE: &str = "export.json";
/// A controller folder's JSON file name.
pub const CONTROLLER_FILE: &str = "controller.json";
/// The largest `rows` or `cols` a reader accepts for one matrix. Larger declared sizes,
/// sizes that the CSV's bytes cannot hold, and law parameters beyond
/// [`nn::MAX_TAP_SPAN`](crate::nn::MAX_TAP_SPAN) / [`nn::MAX_STATE_VALUES`](crate::nn::MAX_STATE_VALUES)
/// are refused before anything is allocated for them.
pub const MAX_DIMENSION: usize = 1 << 12;

/// Why an export could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The failure.
        #[source]
        source: std::io::Error,
    },
    /// A JSON file is malformed or does not follow the schema.
    #[error("{}: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parse error (line and column).
        #[source]
        source: serde_json::Error,
    },
    /// A file's content is invalid (wrong format or version, a bad number, a shape that does
    /// not match, an unknown controller id).
    #[error("{}: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line and column for a CSV.
        problem: String,
    },
    /// The parts were read but do not make a controller.
    #[error("{}: {source}", path.display())]
    Controller {
        /// The controller's JSON file.
        path: PathBuf,
        /// The failure.
        #[source]
        source: ControllerError,
    },
    /// The scenario's design could not produce the controller to export.
    #[error("controller `{id}`: {message}")]
    Design {
        /// The controller id.
        id: &'static str,
        /// The design failure.
        message: String,
    },
    /// The controller kind has no export ([`not_exportable`]).
    #[error("controller `{id}` is not exported: {reason}")]
    NotExportable {
        /// The controller id.
        id: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// None of the rows asked for can be exported ([`write_export_rows`]): nothing written.
    #[error("no controller to export: {rows}")]
    NothingExportable {
        /// Each row's reason, `; `-separated.
        rows: String,
    },
}

/// `export.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// Version of dss-nn that wrote the export.
    pub dss_nn_version: String,
    /// The scenario's name.
    pub scenario: String,
    /// Sample period, s.
    pub sample_time_s: f64,
    /// Controller ids, one folder each.
    pub controllers: Vec<String>,
    /// The folder of the numerical substructure (`"substructure"`; absent for a plant
    /// without component parts, and in exports written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substructure: Option<String>,
}

/// A matrix stored in a CSV file of the controller's folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixFile {
    /// File name, relative to the controller's folder.
    pub file: String,
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
}

/// The controller (39): `x̂[k+1] = A x̂ + B_d d + B_y y`, `u_lin = C x̂`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct LinearFile {
    /// `A` (`n_states` square).
    pub A: MatrixFile,
    /// `B_d` (`n_states x nd`).
    pub B_d: MatrixFile,
    /// `B_y` (`n_states x ny`).
    pub B_y: MatrixFile,
    /// `C = -K` (`nu x n_states`).
    pub C: MatrixFile,
}

/// A discrete block `x[k+1] = A x + B v`, `w = C x + D v`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct BlockFile {
    /// `A`.
    pub A: MatrixFile,
    /// `B`.
    pub B: MatrixFile,
    /// `C`.
    pub C: MatrixFile,
    /// `D` (absent for the regressor filter, which has none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub D: Option<MatrixFile>,
}

/// The compensator of an NN controller.
// built once when a controller is made or loaded, never per sample: the size is immaterial
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
#[allow(non_snake_case)]
pub enum CompensatorFile {
    /// Law (18) or (32).
    Paper {
        /// The basis (16).
        basis: BasisConfig,
        /// The law and its gains.
        law: LawConfig,
        /// `F` (`nu x ny`).
        F: MatrixFile,
        /// `A` of (12), law (32) only.
        A_cl: Option<MatrixFile>,
        /// `B_u` of (12), law (32) only.
        B_u_cl: Option<MatrixFile>,
        /// Law (32) in other coordinates: the map `T` from (12)'s state to those of `A_cl`,
        /// `B_u_cl` (`null`: (12)'s own).
        #[serde(default)]
        T: Option<MatrixFile>,
        /// Initial weights (`N x nu`).
        W0: MatrixFile,
    },
    /// The composite law.
    Composite {
        /// Basis and gains.
        law: CompositeLaw,
        /// The discrete regressor filter `G_yu` (no `D`).
        filter: BlockFile,
        /// The discrete strut-velocity model.
        velocity_model: Option<BlockFile>,
        /// Initial weights (`N x nu`).
        W0: MatrixFile,
    },
    /// The adaptive inverse compensator on the target state.
    Inverse {
        /// Basis and gains.
        law: InverseLaw,
        /// The discrete regressor filter `G_yu` (no `D`).
        filter: BlockFile,
        /// Initial weights (`N x nu`).
        W0: MatrixFile,
    },
}

/// The guard of an adaptive controller (`[nn.guard]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuardFile {
    /// The settings.
    pub config: GuardConfig,
    /// The bound on `|u_f|` (`null`: none).
    pub uf_max: Option<f64>,
    /// The l1 gains of the nominal `u_f -> x` and `u_f -> ẋ`.
    pub l1_gains: [f64; 2],
    /// Standard deviation of the sensor noise on `y`, m.
    pub noise_sigma: f64,
    /// The discrete `G_yu` of the predictions (no `D`).
    pub filter: BlockFile,
}

/// The state source of law (32).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct SourceFile {
    /// `observer` or `model-state` (`true-state` is never written and refused on reading).
    pub estimate: crate::controller::StateEstimate,
    /// `A` (discrete).
    pub A: MatrixFile,
    /// `B` (discrete).
    pub B: MatrixFile,
    /// `C`.
    pub C: MatrixFile,
    /// `D`.
    pub D: MatrixFile,
}

/// `controller.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// [`CONTROLLER_FORMAT`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// The controller id.
    pub controller: String,
    /// Sample period, s.
    pub sample_time_s: f64,
    /// `nd`.
    pub n_excitations: usize,
    /// `ny`.
    pub n_outputs: usize,
    /// `nu`.
    pub n_inputs: usize,
    /// States of (39).
    pub n_states: usize,
    /// The controller (39).
    pub linear: LinearFile,
    /// Largest accepted `‖W‖_F` (`None`: no bound).
    pub weight_bound: Option<f64>,
    /// The compensator (`None` for `lqr`).
    pub compensator: Option<CompensatorFile>,
    /// The state source (law (32) only).
    pub state_source: Option<SourceFile>,
    /// The guard (absent: unguarded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guard: Option<GuardFile>,
}
