//! Writing an export: the [`ControllerParts`] of each controller of a setup as
//! `controller.json` plus one CSV per matrix (module docs of [`crate::export`]).

use std::path::Path;

use nalgebra::DMatrix;

use super::pi_lead::pi_lead_json;
use super::substructure::Substructure;
use super::substructure_file::{SUBSTRUCTURE_DIR, substructure_files};
use super::{
    BlockFile, CONTROLLER_FILE, CONTROLLER_FORMAT, CompensatorFile, ControllerFile, ExportError,
    FORMAT_VERSION, GuardFile, LinearFile, MANIFEST_FILE, MANIFEST_FORMAT, Manifest, MatrixFile,
    SourceFile,
};
use crate::controller::{CompensatorParts, ControllerKind, ControllerParts, LoopKind, SourceParts};
use crate::io::atomic::write_atomic;
use crate::io::float::format_f64;
use crate::lti::DiscreteBlock;
use crate::sim::Setup;

/// The files of one controller folder being assembled: `(name, content)`.
#[derive(Default)]
pub(super) struct Folder {
    pub(super) files: Vec<(String, String)>,
}

impl Folder {
    /// Adds `name.csv` with the rows of `m`; refuses a non-finite entry.
    pub(super) fn matrix(
        &mut self,
        id: &'static str,
        name: &str,
        m: &DMatrix<f64>,
    ) -> Result<MatrixFile, ExportError> {
        let mut text = String::with_capacity(m.len() * 24);
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                let v = m[(i, j)];
                if !v.is_finite() {
                    return Err(ExportError::Design {
                        id,
                        message: format!("{name}[{i}][{j}] is not finite ({v})"),
                    });
                }
                if j > 0 {
                    text.push(',');
                }
                format_f64(v, &mut text);
            }
            text.push('\n');
        }
        let file = format!("{name}.csv");
        self.files.push((file.clone(), text));
        Ok(MatrixFile {
            file,
            rows: m.nrows(),
            cols: m.ncols(),
        })
    }

    fn block(
        &mut self,
        id: &'static str,
        prefix: &str,
        b: &DiscreteBlock,
        with_d: bool,
    ) -> Result<BlockFile, ExportError> {
        Ok(BlockFile {
            A: self.matrix(id, &format!("{prefix}_A"), b.a())?,
            B: self.matrix(id, &format!("{prefix}_B"), b.b())?,
            C: self.matrix(id, &format!("{prefix}_C"), b.c())?,
            D: if with_d {
                Some(self.matrix(id, &format!("{prefix}_D"), b.d())?)
            } else {
                None
            },
        })
    }
}

pub(super) fn json<T: serde::Serialize>(v: &T) -> String {
    // the schema types hold only strings, integers, finite floats and options
    serde_json::to_string_pretty(v).expect("export schema serializes") + "\n"
}

/// The files of the folder of one controller, `(file name, content)`, `controller.json` first.
///
/// # Errors
/// [`ExportError::Design`] when a matrix entry is not finite.
pub fn export_files(parts: &ControllerParts) -> Result<Vec<(String, String)>, ExportError> {
    let id = parts.kind.id();
    let mut f = Folder::default();
    let lin = &parts.linear;
    let linear = LinearFile {
        A: f.matrix(id, "A", &lin.a)?,
        B_d: f.matrix(id, "B_d", &lin.b_d)?,
        B_y: f.matrix(id, "B_y", &lin.b_y)?,
        C: f.matrix(id, "C", &lin.c)?,
    };
    let compensator = match &parts.compensator {
        None => None,
        Some(CompensatorParts::Paper {
            basis,
            law,
            f: fm,
            a_cl,
            b_u_cl,
            x_map,
            w0,
        }) => {
            let law32 = matches!(law, crate::nn::LawConfig::ParamError(_));
            Some(CompensatorFile::Paper {
                basis: basis.clone(),
                law: law.clone(),
                F: f.matrix(id, "F", fm)?,
                A_cl: if law32 {
                    Some(f.matrix(id, "A_cl", a_cl)?)
                } else {
                    None
                },
                B_u_cl: if law32 {
                    Some(f.matrix(id, "B_u_cl", b_u_cl)?)
                } else {
                    None
                },
                T: match x_map {
                    Some(t) if law32 => Some(f.matrix(id, "T", t)?),
                    _ => None,
                },
                W0: f.matrix(id, "W0", w0)?,
            })
        }
        Some(CompensatorParts::Composite {
            law,
            filter,
            velocity,
            w0,
        }) => Some(CompensatorFile::Composite {
            law: law.clone(),
            filter: BlockFile {
                A: f.matrix(id, "filter_A", &filter.0)?,
                B: f.matrix(id, "filter_B", &filter.1)?,
                C: f.matrix(id, "filter_C", &filter.2)?,
                D: None,
            },
            velocity_model: match velocity {
                Some(v) => Some(f.block(id, "velocity", v, true)?),
                None => None,
            },
            W0: f.matrix(id, "W0", w0)?,
        }),
        Some(CompensatorParts::Inverse { law, filter, w0 }) => Some(CompensatorFile::Inverse {
            law: law.clone(),
            filter: BlockFile {
                A: f.matrix(id, "filter_A", &filter.0)?,
                B: f.matrix(id, "filter_B", &filter.1)?,
                C: f.matrix(id, "filter_C", &filter.2)?,
                D: None,
            },
            W0: f.matrix(id, "W0", w0)?,
        }),
    };
    let guard = match &parts.guard {
        None => None,
        Some(g) => Some(GuardFile {
            config: g.config.clone(),
            uf_max: g.uf_max.is_finite().then_some(g.uf_max),
            l1_gains: [g.l1_gains.0, g.l1_gains.1],
            noise_sigma: g.noise_sigma,
            filter: BlockFile {
                A: f.matrix(id, "guard_A", &g.filter.0)?,
                B: f.matrix(id, "guard_B", &g.filter.1)?,
                C: f.matrix(id, "guard_C", &g.filter.2)?,
                D: None,
            },
        }),
    };
    let state_source = match &parts.source {
        None => None,
        Some(SourceParts::TrueState { .. }) => {
            return Err(ExportError::Design {
                id,
                message: "`nn.state_estimate = \"true-state\"` reads the simulated rig's state \
                          and cannot run on a target; export `observer` or `model-state`"
                    .into(),
            });
        }
        Some(src @ (SourceParts::Observer(block) | SourceParts::ModelState(block))) => {
            let b = f.block(id, "source", block, true)?;
            Some(SourceFile {
                estimate: src.estimate(),
                A: b.A,
                B: b.B,
                C: b.C,
                D: b.D.expect("with D"),
            })
        }
    };
    let file = ControllerFile {
        format: CONTROLLER_FORMAT.into(),
        version: FORMAT_VERSION,
        controller: id.into(),
        sample_time_s: lin.ts,
        n_excitations: lin.b_d.ncols(),
        n_outputs: lin.b_y.ncols(),
        n_inputs: lin.c.nrows(),
        n_states: lin.a.nrows(),
        linear,
        weight_bound: parts.weight_bound.is_finite().then_some(parts.weight_bound),
        compensator,
        state_source,
        guard,
    };
    let mut files = vec![(CONTROLLER_FILE.to_string(), json(&file))];
    files.append(&mut f.files);
    Ok(files)
}

/// Why a controller kind cannot be exported (`None`: it can, given a design that makes it:
/// the DSS kinds and `pi-lead`).
pub fn not_exportable(kind: ControllerKind) -> Option<&'static str> {
    match kind.spec().loop_kind() {
        LoopKind::Dss | LoopKind::PiLead => None,
        LoopKind::Ideal => Some(
            "simulation only: the ideal transfer system's reference row has no controller to \
             run on a target",
        ),
        LoopKind::Ats => Some(
            "simulation only: the adaptive time series compensator is not in the export format",
        ),
    }
}

/// The files of the folder of `kind` (`(file name, content)`, the JSON first).
fn folder_files(setup: &Setup, kind: ControllerKind) -> Result<Vec<(String, String)>, ExportError> {
    if let Some(reason) = not_exportable(kind) {
        return Err(ExportError::NotExportable {
            id: kind.id(),
            reason,
        });
    }
    if kind.spec().loop_kind() == LoopKind::PiLead {
        let (_, ny, _) = setup.closed_loop.channels();
        let text = pi_lead_json(&setup.scenario.pi_lead, ny, setup.scenario.sample_time)?;
        return Ok(vec![(CONTROLLER_FILE.to_string(), text)]);
    }
    let parts = setup
        .controller_parts(kind)
        .map_err(|e| ExportError::Design {
            id: kind.id(),
            message: e.to_string(),
        })?;
    export_files(&parts)
}

/// What [`write_export_rows`] wrote and left out.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportReport {
    /// The controllers exported, one folder each.
    pub exported: Vec<ControllerKind>,
    /// The controllers left out, with why.
    pub skipped: Vec<(ControllerKind, String)>,
    /// Whether the numerical substructure was exported (a component plant).
    pub substructure: bool,
}

/// Writes the export of `kinds` of `setup` into `dir` (created if missing): `export.json`,
/// one folder per controller id and, for a component plant, the `substructure` folder. Every
/// file is assembled first, then written atomically ([`write_atomic`]); a controller that
/// cannot be exported writes nothing.
///
/// # Errors
/// [`ExportError::NotExportable`] for a simulation-only kind (`ideal`, `ats`),
/// [`ExportError::Design`] when a controller cannot be built from the setup or has a
/// non-finite matrix entry, [`ExportError::Io`] naming the file that could not be written.
pub fn write_export(
    setup: &Setup,
    kinds: &[ControllerKind],
    dir: &Path,
) -> Result<(), ExportError> {
    let mut folders = Vec::with_capacity(kinds.len());
    for &kind in kinds {
        folders.push((kind, folder_files(setup, kind)?));
    }
    write_folders(setup, &folders, dir).map(|_| ())
}

/// As [`write_export`] for the rows of a scenario: the controllers that cannot be exported
/// (simulation-only kinds, a design the target cannot run such as the `true-state` source)
/// are left out and named in the report with why, the others written.
///
/// # Errors
/// [`ExportError::NothingExportable`] when no controller of `kinds` can be exported (nothing
/// is written), [`ExportError::Io`] naming the file that could not be written.
pub fn write_export_rows(
    setup: &Setup,
    kinds: &[ControllerKind],
    dir: &Path,
) -> Result<ExportReport, ExportError> {
    let (mut folders, mut skipped) = (Vec::new(), Vec::new());
    for &kind in kinds {
        match folder_files(setup, kind) {
            Ok(files) => folders.push((kind, files)),
            Err(ExportError::NotExportable { reason, .. }) => {
                skipped.push((kind, reason.to_string()));
            }
            Err(ExportError::Design { message, .. }) => skipped.push((kind, message)),
            Err(e) => return Err(e),
        }
    }
    if folders.is_empty() {
        let rows: Vec<String> = skipped
            .iter()
            .map(|(k, why)| format!("`{}`: {why}", k.id()))
            .collect();
        return Err(ExportError::NothingExportable {
            rows: rows.join("; "),
        });
    }
    let substructure = write_folders(setup, &folders, dir)?;
    Ok(ExportReport {
        exported: folders.iter().map(|(k, _)| *k).collect(),
        skipped,
        substructure,
    })
}

/// Writes the assembled controller folders, the substructure of a component plant and the
/// manifest; returns whether the substructure was written.
fn write_folders(
    setup: &Setup,
    folders: &[(ControllerKind, Vec<(String, String)>)],
    dir: &Path,
) -> Result<bool, ExportError> {
    let substructure = match setup.components() {
        Some(rig) => Some(substructure_files(&Substructure::from_rig(
            rig,
            setup.scenario.sample_time,
        ))?),
        None => None,
    };
    let manifest = Manifest {
        format: MANIFEST_FORMAT.into(),
        version: FORMAT_VERSION,
        dss_nn_version: env!("CARGO_PKG_VERSION").into(),
        scenario: setup.scenario.name.clone(),
        sample_time_s: setup.scenario.sample_time,
        controllers: folders.iter().map(|(k, _)| k.id().to_string()).collect(),
        substructure: substructure.as_ref().map(|_| SUBSTRUCTURE_DIR.to_string()),
    };
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ExportError::Io { path, source }
    };
    let all = folders
        .iter()
        .map(|(k, files)| (k.id(), files))
        .chain(substructure.as_ref().map(|f| (SUBSTRUCTURE_DIR, f)));
    for (name, files) in all {
        let sub = dir.join(name);
        std::fs::create_dir_all(&sub).map_err(io(&sub))?;
        for (file, text) in files {
            let path = sub.join(file);
            write_atomic(&path, text.as_bytes()).map_err(io(&path))?;
        }
    }
    let path = dir.join(MANIFEST_FILE);
    write_atomic(&path, json(&manifest).as_bytes()).map_err(io(&path))?;
    Ok(substructure.is_some())
}
