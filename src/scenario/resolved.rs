//! The resolved scenario (`scenario.resolved.toml` of every output folder): every key with
//! the value the run used, as a scenario file that `dss-nn run` accepts and that reproduces
//! the run's numbers.
//!
//! What is resolved beyond the file as written: defaults are written out; a name derived
//! from the file stem is written; `input_scale = "auto"` is the number it became; the
//! paper's default channel delays are written as `delays`; the truth's actuator gain and pole
//! are the rig's when not given; a road CSV's or a ground-motion record's path is made absolute (the resolved file lives
//! in the output folder, not next to the road file); keys whose absence means "none" (a
//! velocity or stroke limit, `output.dir`, a road file's own duration) stay absent, as
//! said in the header. The QM rig's `[rig]` section is written for `plant = "qm"` only.

use super::Scenario;

/// The text of the resolved scenario; relative record paths are made absolute against
/// [`Scenario::base_dir`].
///
/// # Errors
/// A serialization failure (not expected for a validated scenario), as text.
pub fn resolved_toml(sc: &Scenario) -> Result<String, String> {
    let base_dir = sc.base_dir().to_path_buf();
    let mut sc = sc.clone();
    // the kind's own resolution: default delays written out, a file path made absolute
    sc.signal.spec_mut().resolve(&base_dir);
    let rig = sc.rig.clone();
    sc.truth.spec_mut().resolve(&rig);
    let mut table = toml::Table::try_from(&sc).map_err(|e| e.to_string())?;
    // only the sections the plant uses: `[rig]` is the QM rig's
    if sc.plant != crate::model::PlantKind::Qm {
        table.remove("rig");
    }
    // keys left out of the serialized form at their defaults (scenario hashes), written here
    let put = |t: &mut toml::Table, section: &str, key: &str, v: toml::Value| {
        if let Some(toml::Value::Table(s)) = t.get_mut(section)
            && !s.contains_key(key)
        {
            s.insert(key.into(), v);
        }
    };
    for &(key, v) in sc.signal.spec().unserialized_defaults() {
        put(&mut table, "signal", key, toml::Value::Float(v));
    }
    put(
        &mut table,
        "design",
        "method",
        toml::Value::String("continuous".into()),
    );
    put(
        &mut table,
        "design",
        "delay_samples",
        toml::Value::Integer(0),
    );
    if !table.contains_key("limits") {
        let limits = toml::Table::try_from(&sc.limits).map_err(|e| e.to_string())?;
        table.insert("limits".into(), toml::Value::Table(limits));
    }
    let body = toml::to_string(&table).map_err(|e| e.to_string())?;
    Ok(format!(
        "# The resolved scenario of this run, written by dss-nn {}: every key with the value the\n\
         # run used. `dss-nn run` on this file reproduces the run's numbers. Absent keys mean\n\
         # \"none\": no actuator velocity or stroke limit, the default output folder, a road\n\
         # file's own duration, no sweep.\n\n{body}",
        env!("CARGO_PKG_VERSION")
    ))
}
