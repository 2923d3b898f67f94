//! Reading an export back: `controller.json` and its CSVs to [`ControllerParts`], then a
//! [`DssController`] with no design step (module docs of [`crate::export`]).

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;

use super::{
    BlockFile, CONTROLLER_FILE, CONTROLLER_FORMAT, CompensatorFile, ControllerFile, ExportError,
    FORMAT_VERSION, MatrixFile,
};
use crate::controller::{
    CompensatorParts, ControllerKind, ControllerParts, DssController, SourceParts, StateEstimate,
};
use crate::design::DiscreteController;
use crate::lti::DiscreteBlock;

pub(super) fn invalid(path: &Path, problem: impl Into<String>) -> ExportError {
    ExportError::Invalid {
        path: path.to_path_buf(),
        problem: problem.into(),
    }
}

/// Reads the CSV of `m` in `folder`, checks its shape against `m` and `expected`
/// (`(rows, cols)`, `None` for a free dimension) and that every entry is a finite number.
fn read_matrix(
    folder: &Path,
    what: &str,
    m: &MatrixFile,
    expected: (Option<usize>, Option<usize>),
) -> Result<DMatrix<f64>, ExportError> {
    read_matrix_in(folder, super::CONTROLLER_FILE, what, m, expected)
}

/// As [`read_matrix`] for a matrix declared in the folder's JSON file `json_name`.
pub(super) fn read_matrix_in(
    folder: &Path,
    json_name: &str,
    what: &str,
    m: &MatrixFile,
    expected: (Option<usize>, Option<usize>),
) -> Result<DMatrix<f64>, ExportError> {
    let json = folder.join(json_name);
    if m.file.contains(['/', '\\']) || m.file.starts_with('.') {
        return Err(invalid(
            &json,
            format!(
                "{what}: file `{}` must be a plain file name in the controller folder",
                m.file
            ),
        ));
    }
    for (dim, want, got) in [("rows", expected.0, m.rows), ("cols", expected.1, m.cols)] {
        if let Some(want) = want
            && want != got
        {
            return Err(invalid(
                &json,
                format!("{what}: {dim} = {got}, expected {want}"),
            ));
        }
    }
    let path = folder.join(&m.file);
    for (dim, got) in [("rows", m.rows), ("cols", m.cols)] {
        if got > super::MAX_DIMENSION {
            return Err(invalid(
                &json,
                format!(
                    "{what}: {dim} = {got} exceeds the cap of {}",
                    super::MAX_DIMENSION
                ),
            ));
        }
    }
    let text = std::fs::read_to_string(&path).map_err(|source| ExportError::Io {
        path: path.clone(),
        source,
    })?;
    // Nothing is allocated from a declared size before the file is seen to hold that many
    // numbers: each takes at least one character and one separator.
    let entries = m.rows.checked_mul(m.cols).ok_or_else(|| {
        invalid(
            &json,
            format!("{what}: {} x {} entries overflow", m.rows, m.cols),
        )
    })?;
    if entries > text.len().div_ceil(2) {
        return Err(invalid(
            &path,
            format!(
                "{} bytes cannot hold the {} x {} numbers declared for {what} in {json_name}",
                text.len(),
                m.rows,
                m.cols,
            ),
        ));
    }
    let mut out = DMatrix::zeros(m.rows, m.cols);
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let expect_rows = if m.cols == 0 { 0 } else { m.rows };
    for i in 0..expect_rows {
        let line = lines
            .next()
            .ok_or_else(|| invalid(&path, format!("{i} rows, expected {} ({what})", m.rows)))?;
        let mut fields = line.split(',');
        for j in 0..m.cols {
            let field = fields.next().ok_or_else(|| {
                invalid(
                    &path,
                    format!("line {}: {j} columns, expected {}", i + 1, m.cols),
                )
            })?;
            let v: f64 = field.trim().parse().map_err(|_| {
                invalid(
                    &path,
                    format!(
                        "line {}, column {}: not a number: `{}`",
                        i + 1,
                        j + 1,
                        field.trim()
                    ),
                )
            })?;
            if !v.is_finite() {
                return Err(invalid(
                    &path,
                    format!(
                        "line {}, column {}: not finite: `{}`",
                        i + 1,
                        j + 1,
                        field.trim()
                    ),
                ));
            }
            out[(i, j)] = v;
        }
        if fields.next().is_some() {
            return Err(invalid(
                &path,
                format!("line {}: more than {} columns", i + 1, m.cols),
            ));
        }
    }
    if lines.next().is_some() {
        return Err(invalid(
            &path,
            format!("more than {} rows ({what})", expect_rows),
        ));
    }
    Ok(out)
}

fn read_block(
    folder: &Path,
    what: &str,
    b: &BlockFile,
    inputs: Option<usize>,
    outputs: Option<usize>,
) -> Result<DiscreteBlock, ExportError> {
    let n = b.A.rows;
    let a = read_matrix(folder, &format!("{what}.A"), &b.A, (Some(n), Some(n)))?;
    let bm = read_matrix(folder, &format!("{what}.B"), &b.B, (Some(n), inputs))?;
    let c = read_matrix(folder, &format!("{what}.C"), &b.C, (outputs, Some(n)))?;
    let d = match &b.D {
        Some(d) => read_matrix(
            folder,
            &format!("{what}.D"),
            d,
            (Some(c.nrows()), Some(bm.ncols())),
        )?,
        None => DMatrix::zeros(c.nrows(), bm.ncols()),
    };
    Ok(DiscreteBlock::from_matrices(a, bm, c, d))
}

/// Reads the parts of the controller `id` from the export directory `dir`
/// (`dir/<id>/controller.json` and its CSVs), checking the format, version, id and every
/// shape. Computes nothing.
///
/// # Errors
/// [`ExportError::Invalid`] for an unknown id, a wrong format or version, a shape or number
/// that does not fit (file, line and column named), [`ExportError::Io`] /
/// [`ExportError::Json`] for a missing or malformed file.
pub fn read_parts(dir: &Path, id: &str) -> Result<ControllerParts, ExportError> {
    let folder: PathBuf = dir.join(id);
    let json_path = folder.join(CONTROLLER_FILE);
    let kind = ControllerKind::dss_from_id(id).map_err(|problem| invalid(dir, problem))?;
    let text = std::fs::read_to_string(&json_path).map_err(|source| ExportError::Io {
        path: json_path.clone(),
        source,
    })?;
    let file: ControllerFile = serde_json::from_str(&text).map_err(|source| ExportError::Json {
        path: json_path.clone(),
        source,
    })?;
    if file.format != CONTROLLER_FORMAT || file.version != FORMAT_VERSION {
        return Err(invalid(
            &json_path,
            format!(
                "format `{}` version {}, expected `{CONTROLLER_FORMAT}` version {FORMAT_VERSION}",
                file.format, file.version
            ),
        ));
    }
    if file.controller != id {
        return Err(invalid(
            &json_path,
            format!("controller `{}` in the folder of `{id}`", file.controller),
        ));
    }
    let ts = file.sample_time_s;
    if !(ts.is_finite() && ts > 0.0) {
        return Err(invalid(
            &json_path,
            format!("sample_time_s: must be > 0, got {ts}"),
        ));
    }
    let (nd, ny, nu, nc) = (
        file.n_excitations,
        file.n_outputs,
        file.n_inputs,
        file.n_states,
    );
    if nd == 0 || ny == 0 || nu == 0 {
        return Err(invalid(
            &json_path,
            "n_excitations, n_outputs, n_inputs must be >= 1",
        ));
    }
    let rd = |what: &str, m: &MatrixFile, r, c| read_matrix(&folder, what, m, (r, c));
    let l = &file.linear;
    let linear = DiscreteController {
        a: rd("linear.A", &l.A, Some(nc), Some(nc))?,
        b_d: rd("linear.B_d", &l.B_d, Some(nc), Some(nd))?,
        b_y: rd("linear.B_y", &l.B_y, Some(nc), Some(ny))?,
        c: rd("linear.C", &l.C, Some(nu), Some(nc))?,
        ts,
    };
    let weight_bound = match file.weight_bound {
        None => f64::INFINITY,
        Some(b) if b > 0.0 => b,
        Some(b) => {
            return Err(invalid(
                &json_path,
                format!("weight_bound: must be > 0, got {b}"),
            ));
        }
    };
    let caps = |sizes: Result<crate::nn::LawSizes, crate::config::ConfigError>, section: &str| {
        sizes
            .and_then(|s| s.check_caps())
            .map_err(|e| invalid(&json_path, e.within(section).to_string()))
    };
    let compensator = match &file.compensator {
        None => None,
        Some(CompensatorFile::Paper {
            basis,
            law,
            F,
            A_cl,
            B_u_cl,
            T,
            W0,
        }) => {
            let nx = A_cl.as_ref().map_or(0, |a| a.rows);
            caps(
                crate::nn::paper_sizes(basis, nd, nu, nx.min(super::MAX_DIMENSION)),
                "compensator.basis",
            )?;
            let f = rd("compensator.F", F, Some(nu), Some(ny))?;
            let (a_cl, b_u_cl) = match (A_cl, B_u_cl) {
                (Some(a), Some(b)) => {
                    let a = rd("compensator.A_cl", a, Some(a.rows), Some(a.rows))?;
                    let b = rd("compensator.B_u_cl", b, Some(a.nrows()), Some(nu))?;
                    (a, b)
                }
                (None, None) => (DMatrix::zeros(0, 0), DMatrix::zeros(0, nu)),
                _ => {
                    return Err(invalid(
                        &json_path,
                        "compensator: A_cl and B_u_cl go together",
                    ));
                }
            };
            let x_map = match T {
                Some(t) if a_cl.nrows() > 0 => {
                    Some(rd("compensator.T", t, Some(a_cl.nrows()), None)?)
                }
                Some(_) => {
                    return Err(invalid(
                        &json_path,
                        "compensator: T needs A_cl and B_u_cl (law (32))",
                    ));
                }
                None => None,
            };
            Some(CompensatorParts::Paper {
                basis: basis.clone(),
                law: law.clone(),
                f,
                a_cl,
                b_u_cl,
                x_map,
                w0: rd("compensator.W0", W0, None, Some(nu))?,
            })
        }
        Some(CompensatorFile::Composite {
            law,
            filter,
            velocity_model,
            W0,
        }) => {
            let nx = filter.A.rows;
            caps(
                crate::nn::composite_sizes(law, nd, ny, nu, nx.min(super::MAX_DIMENSION)),
                "compensator.law",
            )?;
            if filter.D.is_some() {
                return Err(invalid(&json_path, "compensator.filter: has no D"));
            }
            let filter = (
                rd("compensator.filter.A", &filter.A, Some(nx), Some(nx))?,
                rd("compensator.filter.B", &filter.B, Some(nx), Some(nu))?,
                rd("compensator.filter.C", &filter.C, Some(ny), Some(nx))?,
            );
            let velocity = match velocity_model {
                Some(b) => Some(read_block(
                    &folder,
                    "compensator.velocity_model",
                    b,
                    Some(nd),
                    Some(nd),
                )?),
                None => None,
            };
            Some(CompensatorParts::Composite {
                law: law.clone(),
                filter,
                velocity,
                w0: rd("compensator.W0", W0, None, Some(nu))?,
            })
        }
        Some(CompensatorFile::Inverse { law, filter, W0 }) => {
            let nx = filter.A.rows;
            caps(
                crate::nn::composite_sizes(
                    &law.composite(),
                    2 * ny,
                    ny,
                    nu,
                    nx.min(super::MAX_DIMENSION),
                ),
                "compensator.law",
            )?;
            if filter.D.is_some() {
                return Err(invalid(&json_path, "compensator.filter: has no D"));
            }
            let filter = (
                rd("compensator.filter.A", &filter.A, Some(nx), Some(nx))?,
                rd("compensator.filter.B", &filter.B, Some(nx), Some(nu))?,
                rd("compensator.filter.C", &filter.C, Some(ny), Some(nx))?,
            );
            Some(CompensatorParts::Inverse {
                law: law.clone(),
                filter,
                w0: rd("compensator.W0", W0, None, Some(nu))?,
            })
        }
    };
    let guard = match &file.guard {
        None => None,
        Some(g) => {
            let nx = g.filter.A.rows;
            if g.filter.D.is_some() {
                return Err(invalid(&json_path, "guard.filter: has no D"));
            }
            Some(crate::nn::GuardParts {
                config: g.config.clone(),
                uf_max: g.uf_max.unwrap_or(f64::INFINITY),
                l1_gains: (g.l1_gains[0], g.l1_gains[1]),
                noise_sigma: g.noise_sigma,
                filter: (
                    rd("guard.filter.A", &g.filter.A, Some(nx), Some(nx))?,
                    rd("guard.filter.B", &g.filter.B, Some(nx), Some(nu))?,
                    rd("guard.filter.C", &g.filter.C, Some(ny), Some(nx))?,
                ),
            })
        }
    };
    let source = match &file.state_source {
        None => None,
        Some(s) => {
            let block = BlockFile {
                A: s.A.clone(),
                B: s.B.clone(),
                C: s.C.clone(),
                D: Some(s.D.clone()),
            };
            let block = read_block(&folder, "state_source", &block, None, None)?;
            Some(match s.estimate {
                StateEstimate::Observer => SourceParts::Observer(block),
                StateEstimate::ModelState => SourceParts::ModelState(block),
                StateEstimate::TrueState => {
                    return Err(invalid(
                        &json_path,
                        "state_source.estimate: `true-state` is simulation only and cannot be loaded",
                    ));
                }
            })
        }
    };
    Ok(ControllerParts {
        kind,
        linear,
        compensator,
        weight_bound,
        source,
        guard,
    })
}

/// The controller `id` of the export in `dir`, rebuilt from its parts with
/// [`ControllerParts::build`]: no design step, and bit-identical steps to the controller
/// that was exported.
///
/// # Errors
/// As [`read_parts`]; [`ExportError::Controller`] when the parts do not make a controller
/// (e.g. a state source whose inputs do not fit, parameters out of range).
pub fn from_export(dir: &Path, id: &str) -> Result<DssController, ExportError> {
    let parts = read_parts(dir, id)?;
    parts.build().map_err(|source| ExportError::Controller {
        path: dir.join(id).join(CONTROLLER_FILE),
        source,
    })
}

/// A controller of an export: a DSS controller (LQR/Kalman 2-DOF, with or without a
/// compensator) or the vRTHS benchmark's PI + lead baseline.
// built once when a controller is loaded, never per sample: the size is immaterial
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum ExportedController {
    /// A DSS controller: inputs `d` and `y = z1 - z2`.
    Dss(DssController),
    /// `pi-lead`: inputs the target `z1` and the measured `z2`.
    PiLead(crate::controller::PiLead),
}

/// The controller `id` of the export in `dir`, whichever kind it is ([`from_export`] for a
/// DSS controller, [`pi_lead_from_export`](super::pi_lead_from_export) for `pi-lead`).
///
/// # Errors
/// [`ExportError::Invalid`] naming `dir` for an id that is no exportable controller; as the
/// two readers otherwise.
pub fn load_controller(dir: &Path, id: &str) -> Result<ExportedController, ExportError> {
    match ControllerKind::from_id(id) {
        Some(ControllerKind::PiLead) => {
            super::pi_lead_from_export(dir).map(ExportedController::PiLead)
        }
        Some(k) if k.is_dss() => from_export(dir, id).map(ExportedController::Dss),
        _ => {
            let ids: Vec<&str> = ControllerKind::ALL
                .iter()
                .filter(|k| super::not_exportable(**k).is_none())
                .map(|k| k.id())
                .collect();
            Err(invalid(
                dir,
                format!(
                    "unknown or not exported controller id `{id}`, expected one of {}",
                    ids.join(", ")
                ),
            ))
        }
    }
}
