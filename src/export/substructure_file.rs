//! `substructure/substructure.json` and its CSVs: the [`Substructure`] of a component plant
//! written ([`substructure_files`]) and read back without a design step
//! ([`substructure_from_export`]); module docs of [`crate::export`].

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::read::{invalid, read_matrix_in};
use super::substructure::Substructure;
use super::write::{Folder, json};
use super::{BlockFile, ExportError, FORMAT_VERSION, MatrixFile};
use crate::lti::{DiscreteBlock, Rk4Block, StateSpace, TimeBase};
use crate::model::InterfaceKinematics;
use crate::scenario::NumericalIntegration;
use crate::sim::NumericalBlock;

/// The folder of the exported substructure.
pub const SUBSTRUCTURE_DIR: &str = "substructure";
/// Its JSON file.
pub const SUBSTRUCTURE_FILE: &str = "substructure.json";
/// The `format` of `substructure.json`.
pub const SUBSTRUCTURE_FORMAT: &str = "dss-nn-substructure";

/// The interface kinematics: rows of the continuous model (no `D`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KinematicsFile {
    /// `C_i` (`n_interface x n`): displacements.
    pub disp: MatrixFile,
    /// `C_i A` (`n_interface x n`): velocities.
    pub vel: MatrixFile,
    /// `C_i A²` (`n_interface x n`): accelerations from the state.
    pub acc_state: MatrixFile,
    /// `C_i A B` (`n_interface x (nd + n_interface)`): accelerations from the inputs.
    pub acc_input: MatrixFile,
}

/// `substructure.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubstructureFile {
    /// [`SUBSTRUCTURE_FORMAT`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// Sample period, s.
    pub sample_time_s: f64,
    /// `"rk4"`: the blocks are continuous (`ẋ = A x + B v`), one RK4 step of `ts` per sample
    /// with the excitation at the stage times; `"zoh"`: the blocks are discrete.
    pub integration: NumericalIntegration,
    /// `nd`.
    pub n_excitations: usize,
    /// Interface DOFs (forces in, displacements out).
    pub n_interface: usize,
    /// Samples between a load-cell reading and its use.
    pub force_delay_samples: usize,
    /// The numerical substructure: inputs `[d; f]`, outputs the interface displacements
    /// first.
    pub numerical: BlockFile,
    /// The reference structure: inputs `d` (`null`: none).
    pub reference: Option<BlockFile>,
    /// The interface kinematics (`null`: the interface outputs are not displacements).
    pub kinematics: Option<KinematicsFile>,
}

/// `(A, B, C, D)` of a block as the integration steps them.
fn matrices(
    b: &NumericalBlock,
) -> (
    &nalgebra::DMatrix<f64>,
    &nalgebra::DMatrix<f64>,
    &nalgebra::DMatrix<f64>,
    &nalgebra::DMatrix<f64>,
) {
    match b {
        NumericalBlock::Zoh(z) => (z.a(), z.b(), z.c(), z.d()),
        NumericalBlock::Rk4(r) => (r.a(), r.b(), r.c(), r.d()),
    }
}

/// The files of the `substructure` folder, `(file name, content)`, the JSON first.
///
/// # Errors
/// [`ExportError::Design`] when a matrix entry is not finite.
pub fn substructure_files(s: &Substructure) -> Result<Vec<(String, String)>, ExportError> {
    const ID: &str = SUBSTRUCTURE_DIR;
    let mut f = Folder::default();
    let block = |f: &mut Folder, prefix: &str, b: &NumericalBlock| {
        let (a, bm, c, d) = matrices(b);
        Ok::<_, ExportError>(BlockFile {
            A: f.matrix(ID, &format!("{prefix}_A"), a)?,
            B: f.matrix(ID, &format!("{prefix}_B"), bm)?,
            C: f.matrix(ID, &format!("{prefix}_C"), c)?,
            D: Some(f.matrix(ID, &format!("{prefix}_D"), d)?),
        })
    };
    let numerical = block(&mut f, "numerical", &s.numerical)?;
    let reference = match &s.reference {
        Some(r) => Some(block(&mut f, "reference", r)?),
        None => None,
    };
    let kinematics = match &s.kinematics {
        Some(k) => Some(KinematicsFile {
            disp: f.matrix(ID, "kinematics_disp", &k.disp)?,
            vel: f.matrix(ID, "kinematics_vel", &k.vel)?,
            acc_state: f.matrix(ID, "kinematics_acc_state", &k.acc_state)?,
            acc_input: f.matrix(ID, "kinematics_acc_input", &k.acc_input)?,
        }),
        None => None,
    };
    let file = SubstructureFile {
        format: SUBSTRUCTURE_FORMAT.into(),
        version: FORMAT_VERSION,
        sample_time_s: s.ts,
        integration: if s.numerical.uses_stage_inputs() {
            NumericalIntegration::Rk4
        } else {
            NumericalIntegration::Zoh
        },
        n_excitations: s.nd,
        n_interface: s.ni,
        force_delay_samples: s.force_delay,
        numerical,
        reference,
        kinematics,
    };
    let mut files = vec![(SUBSTRUCTURE_FILE.to_string(), json(&file))];
    files.append(&mut f.files);
    Ok(files)
}

/// The largest force delay a reader accepts (samples): the delay line holds that many
/// readings.
pub const MAX_FORCE_DELAY: usize = 1 << 16;

/// The substructure of the export in `dir` (`dir/substructure/substructure.json` and its
/// CSVs), checking the format, version and every shape: no design step, and bit-identical
/// steps to the substructure the simulation steps.
///
/// # Errors
/// [`ExportError::Io`] / [`ExportError::Json`] for a missing or malformed file (an export of
/// a plant without a numerical substructure of components has no such folder),
/// [`ExportError::Invalid`] for a wrong format or version, a shape, count or number that
/// does not fit (file, line and column named).
pub fn substructure_from_export(dir: &Path) -> Result<Substructure, ExportError> {
    let folder = dir.join(SUBSTRUCTURE_DIR);
    let json_path = folder.join(SUBSTRUCTURE_FILE);
    let text = std::fs::read_to_string(&json_path).map_err(|source| ExportError::Io {
        path: json_path.clone(),
        source,
    })?;
    let file: SubstructureFile =
        serde_json::from_str(&text).map_err(|source| ExportError::Json {
            path: json_path.clone(),
            source,
        })?;
    if file.format != SUBSTRUCTURE_FORMAT || file.version != FORMAT_VERSION {
        return Err(invalid(
            &json_path,
            format!(
                "format `{}` version {}, expected `{SUBSTRUCTURE_FORMAT}` version {FORMAT_VERSION}",
                file.format, file.version
            ),
        ));
    }
    let ts = file.sample_time_s;
    if !(ts.is_finite() && ts > 0.0) {
        return Err(invalid(
            &json_path,
            format!("sample_time_s: must be > 0, got {ts}"),
        ));
    }
    let (nd, ni) = (file.n_excitations, file.n_interface);
    if nd == 0 || ni == 0 || nd > super::MAX_DIMENSION || ni > super::MAX_DIMENSION {
        return Err(invalid(
            &json_path,
            format!(
                "n_excitations = {nd}, n_interface = {ni}: each must be in 1..={}",
                super::MAX_DIMENSION
            ),
        ));
    }
    if file.force_delay_samples > MAX_FORCE_DELAY {
        return Err(invalid(
            &json_path,
            format!(
                "force_delay_samples = {} exceeds the cap of {MAX_FORCE_DELAY}",
                file.force_delay_samples
            ),
        ));
    }
    let rd = |what: &str, m: &MatrixFile, r: Option<usize>, c: Option<usize>| {
        read_matrix_in(&folder, SUBSTRUCTURE_FILE, what, m, (r, c))
    };
    let block = |what: &str, b: &BlockFile, inputs: usize, min_outputs: usize| {
        let n = b.A.rows;
        let a = rd(&format!("{what}.A"), &b.A, Some(n), Some(n))?;
        let bm = rd(&format!("{what}.B"), &b.B, Some(n), Some(inputs))?;
        let c = rd(&format!("{what}.C"), &b.C, None, Some(n))?;
        if c.nrows() < min_outputs {
            return Err(invalid(
                &json_path,
                format!(
                    "{what}.C: {} rows, expected at least {min_outputs}",
                    c.nrows()
                ),
            ));
        }
        let Some(dm) = &b.D else {
            return Err(invalid(&json_path, format!("{what}: D is missing")));
        };
        let d = rd(&format!("{what}.D"), dm, Some(c.nrows()), Some(inputs))?;
        Ok(match file.integration {
            NumericalIntegration::Zoh => {
                NumericalBlock::Zoh(DiscreteBlock::from_matrices(a, bm, c, d))
            }
            NumericalIntegration::Rk4 => {
                let sys = StateSpace::new(a, bm, c, d, TimeBase::Continuous)
                    .map_err(|e| invalid(&json_path, format!("{what}: {e}")))?;
                NumericalBlock::Rk4(
                    Rk4Block::new(&sys, ts)
                        .map_err(|e| invalid(&json_path, format!("{what}: {e}")))?,
                )
            }
        })
    };
    let numerical = block("numerical", &file.numerical, nd + ni, ni)?;
    let n = numerical.state().len();
    let reference = match &file.reference {
        Some(r) => Some(block("reference", r, nd, 0)?),
        None => None,
    };
    let kinematics = match &file.kinematics {
        Some(k) => Some(InterfaceKinematics {
            disp: rd("kinematics.disp", &k.disp, Some(ni), Some(n))?,
            vel: rd("kinematics.vel", &k.vel, Some(ni), Some(n))?,
            acc_state: rd("kinematics.acc_state", &k.acc_state, Some(ni), Some(n))?,
            acc_input: rd(
                "kinematics.acc_input",
                &k.acc_input,
                Some(ni),
                Some(nd + ni),
            )?,
        }),
        None => None,
    };
    Ok(Substructure::from_blocks(
        numerical,
        reference,
        kinematics,
        file.force_delay_samples,
        nd,
        ni,
        ts,
    ))
}
