//! Scenario files (TOML): the rig, the sample time, design weights, signal, truth model,
//! controllers and outputs. Every section has paper defaults (Table II, Sec. IV).

mod checks;
mod components;
#[doc(hidden)]
pub mod describe;
mod include;
mod key_path;
pub mod limits;
#[doc(hidden)]
pub mod lint;
#[doc(hidden)]
pub mod overrides;
mod parse;
#[doc(hidden)]
pub mod resolved;
mod source_map;
mod sweep;

pub use components::{
    ComponentModels, ComponentsPlant, MAX_FORCE_DELAY_SAMPLES, NumericalConfig,
    NumericalIntegration, StateSpaceConfig,
};
pub use key_path::{ParamKind, ParamPath, is_integer_path, known_paths, param_kind, set_value};
pub use sweep::{NormalDist, ParamSpec, SweepConfig, UniformDist};

pub use parse::name_from_origin;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite, positive};
use crate::controller::{ControllerKind, NnSection, StateEstimate};
use crate::model::PlantKind;

use crate::config::human;
use crate::design::{DesignWeights, FChoice};
use crate::model::QmParams;
use crate::signal::SignalConfig;
use crate::truth::{SensorConfig, TruthConfig};

/// Why a scenario could not be loaded. Messages name the file, the key and the problem.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, a wrong type (the parser's message has line and column).
    #[error("{path}: {message}")]
    Parse {
        /// The file (or `<string>`).
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A value that parsed but is not acceptable.
    #[error("{path}{}: {error}", line.map_or(String::new(), |l| format!(", line {l}")))]
    Invalid {
        /// The file (or `<string>`).
        path: String,
        /// The line of the key in the file, when it is there.
        line: Option<usize>,
        /// The offending key path and problem.
        error: ConfigError,
    },
}

/// One SISO transfer function, coefficients highest power of `s` first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TfEntry {
    /// Numerator coefficients.
    pub num: Vec<f64>,
    /// Denominator coefficients (leading coefficient non-zero).
    pub den: Vec<f64>,
}

/// A general DSS (Fig. 1) as transfer-function matrices (rows = outputs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TfPlant {
    /// `G0` (ny x nu).
    pub g0: Vec<Vec<TfEntry>>,
    /// `G1` (ny x nd).
    pub g1: Vec<Vec<TfEntry>>,
    /// `G2` (ny x nu): the transfer system of the physical substructure.
    pub g2: Vec<Vec<TfEntry>>,
}

/// Output settings.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Output directory; default `out/<name>`. The `--out` option overrides it.
    pub dir: Option<PathBuf>,
}

fn default_name() -> String {
    "paper".into()
}
fn default_sample_time() -> f64 {
    1e-3
}
fn default_controllers() -> Vec<ControllerKind> {
    vec![
        ControllerKind::Lqr,
        ControllerKind::LqrNnEmod,
        ControllerKind::LqrNnParamError,
    ]
}

/// A whole scenario. Every section defaults to the paper's values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name, used for the default output directory `out/<name>`.
    #[serde(default = "default_name")]
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Sample period of the controller and the numerical substructure (s). The paper does
    /// not state it; 1 ms is typical of such rigs.
    #[serde(default = "default_sample_time")]
    pub sample_time: f64,
    /// Which plant: `qm` (uses `[rig]`) or `tf` (uses `[tf]`).
    #[serde(default)]
    pub plant: PlantKind,
    /// QM rig parameters (Table II).
    #[serde(default)]
    pub rig: QmParams,
    /// General DSS blocks, required when `plant = "tf"`.
    #[serde(default)]
    pub tf: Option<TfPlant>,
    /// Component substructures, required when `plant = "components"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<components::ComponentsPlant>,
    /// Design weights (Sec. IV-A).
    #[serde(default)]
    pub design: DesignWeights,
    /// Excitation.
    #[serde(default)]
    pub signal: SignalConfig,
    /// Truth model of the physical substructure.
    #[serde(default)]
    pub truth: TruthConfig,
    /// Sensor models (LVDTs and load cells).
    #[serde(default)]
    pub sensors: SensorConfig,
    /// NN compensator settings.
    #[serde(default)]
    pub nn: NnSection,
    /// The PI-lead baseline's gains (`pi-lead`; the vRTHS benchmark's values by default).
    #[serde(default)]
    pub pi_lead: crate::controller::PiLeadConfig,
    /// The adaptive time series compensator's settings (`ats`; the published values by
    /// default; left out of the serialized form at its defaults).
    #[serde(
        default,
        skip_serializing_if = "crate::controller::AtsConfig::is_default"
    )]
    pub ats: crate::controller::AtsConfig,
    /// Controllers to run, each on the same truth and signal.
    #[serde(default = "default_controllers")]
    pub controllers: Vec<ControllerKind>,
    /// Outputs.
    #[serde(default)]
    pub output: OutputConfig,
    /// Robustness sweep over uncertain truth/sensor/signal parameters (`dss-nn sweep`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<SweepConfig>,
    /// Resource limits checked before anything is allocated or run ([`limits`]).
    #[serde(default, skip_serializing_if = "limits::Limits::is_default")]
    pub limits: limits::Limits,
    /// The directory relative paths of the scenario (a road CSV, a ground-motion record) are
    /// relative to: the scenario file's directory ([`Scenario::base_dir`]); not a key.
    #[serde(skip)]
    base_dir: PathBuf,
}

/// The directory of the scenario file `path`, which its relative paths are relative to
/// (`.` for a bare file name).
pub fn dir_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

impl Default for Scenario {
    fn default() -> Self {
        toml::from_str("").expect("an empty scenario is the paper's defaults")
    }
}

impl Scenario {
    /// Parses and validates a scenario from TOML text; `origin` names it in messages.
    ///
    /// Its relative paths (a road CSV, a ground-motion record) are relative to the current
    /// directory; give them another with [`Scenario::with_base_dir`].
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] (syntax, unknown key, wrong type; with line and column) or
    /// [`ScenarioError::Invalid`] (key path and problem).
    ///
    /// An error inside a section names its line (and, for a parse error, the key path); a
    /// scenario without `name` is named after `origin`'s file stem ([`name_from_origin`]).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        parse::from_toml(text, origin)
    }

    /// Reads, parses and validates a scenario file; its relative paths (a road CSV, a
    /// ground-motion record, an include) are relative to the file's directory
    /// ([`Scenario::base_dir`]), whatever the current directory.
    ///
    /// # Examples
    /// ```
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// use std::path::Path;
    /// use dss_nn::scenario::Scenario;
    ///
    /// let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/road.toml");
    /// let sc = Scenario::load(&file)?; // includes paper.toml, next to it
    /// assert_eq!(sc.name, "road");
    /// assert_eq!(sc.base_dir(), file.parent().unwrap());
    /// # Ok(())
    /// # }
    /// ```
    ///
    /// # Errors
    /// As [`Scenario::from_toml_str`], plus [`ScenarioError::Io`] (missing file, not UTF-8).
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::load_with(path, &[])
    }

    /// As [`Scenario::load`] with key overrides applied to the file's text before it is
    /// parsed ([`overrides`]: the same parser and checks; errors name the key).
    ///
    /// # Errors
    /// As [`Scenario::load`], and an override that does not fit the document.
    pub fn load_with(path: &Path, set: &[overrides::Override]) -> Result<Self, ScenarioError> {
        Ok(Self::parse_file(path, set)?.with_base_dir(dir_of(path)))
    }

    fn parse_file(path: &Path, set: &[overrides::Override]) -> Result<Self, ScenarioError> {
        let text = include::read_text(path)?;
        if text.trim().is_empty() {
            return Err(ScenarioError::Parse {
                path: path.display().to_string(),
                message: "the file is empty (write at least `name = \"...\"`; every other key has a default)".into(),
            });
        }
        let origin = path.display().to_string();
        // `include = "..."`: the document with its includes merged, re-serialized
        let (text, files) = match include::resolve(path, &text)? {
            None => (text, vec![path.to_path_buf()]),
            Some((table, files)) => {
                let mut table = table;
                if !table.contains_key("name") {
                    let name = parse::name_from_origin(&origin);
                    table.insert("name".into(), toml::Value::String(name));
                }
                let text = toml::to_string(&table).map_err(|e| ScenarioError::Parse {
                    path: origin.clone(),
                    message: format!("`include`: {e}"),
                })?;
                (text, files)
            }
        };
        if set.is_empty() && files.len() == 1 {
            return Self::from_toml_str(&text, &origin);
        }
        let text = overrides::apply(&text, set, &origin)?;
        // a merged or overridden document is re-serialized: its line numbers are not the
        // file's, so messages name the key's own file and line, or its `--set`
        let map = source_map::SourceMap::new(&files, set)?;
        parse::from_toml_mapped(&text, &origin, Some(&map))
    }

    /// The directory the scenario's relative paths are relative to: the scenario file's
    /// directory for [`Scenario::load`], the current directory (`.`) for a scenario parsed
    /// from a string or built in code, unless [`Scenario::with_base_dir`] set another.
    /// [`crate::sim::Setup::signal`] and [`resolved::resolved_toml`] resolve against it.
    pub fn base_dir(&self) -> &Path {
        if self.base_dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            &self.base_dir
        }
    }

    /// The scenario with its relative paths relative to `dir` (e.g. the directory of the
    /// file its text came from).
    ///
    /// # Examples
    /// ```
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// use std::path::Path;
    /// use dss_nn::scenario::Scenario;
    ///
    /// let text = "[signal]\nkind = \"road-csv\"\npath = \"road.csv\"\n";
    /// let sc = Scenario::from_toml_str(text, "my-road.toml")?;
    /// assert_eq!(sc.base_dir(), Path::new(".")); // the current directory
    /// let sc = sc.with_base_dir("/data/tests");
    /// assert_eq!(sc.base_dir(), Path::new("/data/tests")); // road.csv is /data/tests/road.csv
    /// # Ok(())
    /// # }
    /// ```
    #[must_use]
    pub fn with_base_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.base_dir = dir.into();
        self
    }

    /// Checks every value; the error names the key path.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.')
            || self.name.starts_with('.')
        {
            return Err(ConfigError::new(
                "name",
                format!(
                    "must be a non-empty file-name-safe word (letters, digits, - _ .), got {:?}",
                    self.name
                ),
            ));
        }
        positive("sample_time", self.sample_time)?;
        if self.sample_time > 0.1 {
            return Err(ConfigError::new(
                "sample_time",
                format!(
                    "{} s is too coarse for a real-time DSS test (max 0.1 s)",
                    human(self.sample_time)
                ),
            ));
        }
        self.rig.validate().map_err(|e| e.within("rig"))?;
        match (self.plant, &self.tf) {
            (PlantKind::Tf, None) => {
                return Err(ConfigError::new("tf", "required when plant = \"tf\""));
            }
            (PlantKind::Tf, Some(tf)) => validate_tf(tf).map_err(|e| e.within("tf"))?,
            (PlantKind::Qm | PlantKind::Components, _) => {}
        }
        match (self.plant, &self.components) {
            (PlantKind::Components, None) => {
                return Err(ConfigError::new(
                    "components",
                    "required when plant = \"components\"",
                ));
            }
            (PlantKind::Components, Some(c)) => c.validate().map_err(|e| {
                if e.field.starts_with("components.") {
                    e
                } else {
                    e.within("components")
                }
            })?,
            (_, Some(_)) => {
                return Err(ConfigError::new(
                    "components",
                    "is only used with plant = \"components\"",
                ));
            }
            (_, None) => {}
        }
        self.design.validate().map_err(|e| e.within("design"))?;
        self.signal.validate().map_err(|e| e.within("signal"))?;
        self.truth.validate().map_err(|e| e.within("truth"))?;
        self.sensors.validate().map_err(|e| e.within("sensors"))?;
        self.nn.basis.validate().map_err(|e| e.within("nn.basis"))?;
        self.nn.emod.validate().map_err(|e| e.within("nn.emod"))?;
        self.nn
            .param_error
            .validate()
            .map_err(|e| e.within("nn.param_error"))?;
        self.nn
            .composite
            .validate()
            .map_err(|e| e.within("nn.composite"))?;
        self.nn
            .inverse
            .validate()
            .map_err(|e| e.within("nn.inverse"))?;
        self.nn.guard.validate().map_err(|e| e.within("nn.guard"))?;
        // each kind's fit to the plant and the [nn] section (controller/kinds/)
        for c in &self.controllers {
            c.spec().check(self.plant, &self.nn)?;
        }
        self.check_state_estimate()?;
        positive("nn.weight_bound", self.nn.weight_bound)?;
        self.pi_lead.validate()?;
        self.ats.validate()?;
        if self.controllers.contains(&ControllerKind::Ats) {
            self.ats.decimation(self.sample_time)?;
            if self.ats.filter_cutoff >= 0.5 / self.sample_time {
                return Err(ConfigError::new(
                    "ats.filter_cutoff",
                    format!(
                        "must be below the Nyquist frequency {} Hz, got {}",
                        0.5 / self.sample_time,
                        self.ats.filter_cutoff
                    ),
                ));
            }
        }
        if let FChoice::Identity { gain } = self.nn.f {
            finite("nn.f.gain", gain)?;
        }
        if let FChoice::Explicit { rows } = &self.nn.f {
            for (i, r) in rows.iter().enumerate() {
                for (j, v) in r.iter().enumerate() {
                    finite(&format!("nn.f.rows[{i}][{j}]"), *v)?;
                }
            }
        }
        if self.controllers.is_empty() {
            return Err(ConfigError::new(
                "controllers",
                "list at least one controller",
            ));
        }
        for (i, c) in self.controllers.iter().enumerate() {
            if self.controllers[..i].contains(c) {
                return Err(ConfigError::new(
                    "controllers",
                    format!("`{}` is listed twice", c.id()),
                ));
            }
        }
        if let Some(sweep) = &self.sweep {
            sweep.validate(self).map_err(|e| e.within("sweep"))?;
        }
        checks::truth_fits(self)?;
        checks::channels(self)?;
        self.limits.validate().map_err(|e| e.within("limits"))?;
        limits::check_run(self)?;
        if let Some(sweep) = &self.sweep {
            limits::check_sweep(self, sweep, limits::default_threads())?;
        }
        Ok(())
    }

    /// Refuses `nn.state_estimate = "true-state"` where the simulated rig's state does not
    /// determine the state of (36) (see [`StateEstimate::TrueState`]): it exists for a
    /// `plant = "tf"` DSS with the `dss-linear` truth and no modelled design delay.
    ///
    /// # Errors
    /// A [`ConfigError`] on `nn.state_estimate` saying why and what to use instead.
    pub fn check_state_estimate(&self) -> Result<(), ConfigError> {
        if self.nn.state_estimate != StateEstimate::TrueState {
            return Ok(());
        }
        if self.plant != PlantKind::Tf || !matches!(self.truth, TruthConfig::DssLinear(_)) {
            return Err(ConfigError::new(
                "nn.state_estimate",
                "\"true-state\" exists only where the simulated rig's state determines the state \
                 of (36): plant = \"tf\" with truth.model = \"dss-linear\" (numerical substructure \
                 = the states of G1 and G0, truth = the states of G2). On the QM rig the wheels \
                 have one state where (36) holds two (G1's and G0's), and the truth's states \
                 are not the design model's; use \"model-state\" (the design model run on \
                 [u; d]) or \"observer\"",
            ));
        }
        if self.design.delay_samples > 0 {
            return Err(ConfigError::new(
                "nn.state_estimate",
                format!(
                    "\"true-state\": design.delay_samples = {} models a delay the dss-linear truth \
                     does not have, so (36)'s delay states have no counterpart in the rig",
                    self.design.delay_samples
                ),
            ));
        }
        Ok(())
    }

    /// The output directory: `output.dir`, else `out/<name>`.
    pub fn output_dir(&self) -> PathBuf {
        self.output
            .dir
            .clone()
            .unwrap_or_else(|| PathBuf::from("out").join(&self.name))
    }
}

fn validate_tf(tf: &TfPlant) -> Result<(), ConfigError> {
    let shape = |name: &str, m: &Vec<Vec<TfEntry>>| -> Result<(usize, usize), ConfigError> {
        if m.is_empty() || m[0].is_empty() {
            return Err(ConfigError::new(
                name,
                "must be a non-empty matrix of {num, den} entries",
            ));
        }
        let cols = m[0].len();
        for (i, row) in m.iter().enumerate() {
            if row.len() != cols {
                return Err(ConfigError::new(
                    format!("{name}[{i}]"),
                    format!("has {} entries, row 0 has {cols}", row.len()),
                ));
            }
            for (j, e) in row.iter().enumerate() {
                let at = format!("{name}[{i}][{j}]");
                if e.den.is_empty() || e.den[0] == 0.0 {
                    return Err(ConfigError::new(
                        format!("{at}.den"),
                        "must be non-empty with a non-zero leading coefficient",
                    ));
                }
                for (k, v) in e.num.iter().chain(e.den.iter()).enumerate() {
                    finite(&format!("{at} coefficient {k}"), *v)?;
                }
                let num_deg = e
                    .num
                    .iter()
                    .position(|v| *v != 0.0)
                    .map(|p| e.num.len() - 1 - p);
                if let Some(nd) = num_deg
                    && nd >= e.den.len() - 1
                {
                    return Err(ConfigError::new(
                        at,
                        format!(
                            "must be strictly proper (numerator degree {nd} >= denominator degree {})",
                            e.den.len() - 1
                        ),
                    ));
                }
            }
        }
        Ok((m.len(), cols))
    };
    let (r0, c0) = shape("g0", &tf.g0)?;
    let (r1, _) = shape("g1", &tf.g1)?;
    let (r2, c2) = shape("g2", &tf.g2)?;
    if r0 != r1 || r2 != r1 {
        return Err(ConfigError::new(
            "g0",
            format!("G0, G1, G2 must have the same number of rows (outputs): {r0}, {r1}, {r2}"),
        ));
    }
    if c0 != c2 {
        return Err(ConfigError::new(
            "g2",
            format!("G0 and G2 must have the same number of columns (inputs u): {c0} vs {c2}"),
        ));
    }
    Ok(())
}
