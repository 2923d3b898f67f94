//! Overrides of a scenario's keys without copying its file (`dss-nn run|design|sweep
//! --set key.path=value`, `--controllers a,b`).
//!
//! An override is applied to the TOML document before it is parsed, so it goes through the
//! same parser and checks as the file: an unknown key or a bad value is refused with the key
//! named, and the resolved scenario written with the outputs shows the value applied. A path
//! is dotted (`design.lqr_r`, `signal.amplitude`, `components.specimen.k_e`); a segment may
//! index an array (`truth.actuator.gain[1]`, `signal.delays[0]`). The value is a TOML value
//! (`1e-5`, `true`, `[0.0, 0.85]`, `"sine"`); a bare word that is not one (`sine`) is taken as
//! a string. Missing tables on the path are created.

use toml::{Table, Value};

use super::ScenarioError;

/// One `--set` override: the key path and the value text.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted key path, segments optionally indexed (`a.b[1]`).
    pub key: String,
    /// The value as written after `=`.
    pub value: String,
}

impl Override {
    /// Parses `key.path=value`.
    ///
    /// # Errors
    /// A message when there is no `=` or the key is empty.
    pub fn parse(s: &str) -> Result<Self, String> {
        let (key, value) = s
            .split_once('=')
            .ok_or_else(|| format!("`--set {s}`: expected key.path=value"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(format!("`--set {s}`: the key is empty"));
        }
        Ok(Self {
            key: key.to_string(),
            value: value.trim().to_string(),
        })
    }

    /// `--controllers a,b`: the `controllers` key.
    pub fn controllers(ids: &[String]) -> Self {
        let list: Vec<String> = ids.iter().map(|c| format!("{:?}", c.trim())).collect();
        Self {
            key: "controllers".into(),
            value: format!("[{}]", list.join(", ")),
        }
    }
}

fn value_of(text: &str) -> Value {
    match format!("v = {text}").parse::<Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}

/// A key segment `name` or `name[j]`.
fn segment(seg: &str, key: &str) -> Result<(String, Option<usize>), String> {
    match seg.split_once('[') {
        None => Ok((seg.to_string(), None)),
        Some((name, rest)) => {
            let j = rest
                .strip_suffix(']')
                .and_then(|i| i.parse::<usize>().ok())
                .ok_or_else(|| {
                    format!("`{key}`: malformed index in `{seg}` (expected `name[j]`)")
                })?;
            Ok((name.to_string(), Some(j)))
        }
    }
}

fn set(table: &mut Table, key: &str, value: Value) -> Result<(), String> {
    let segs: Vec<&str> = key.split('.').collect();
    if segs.iter().any(|s| s.is_empty()) {
        return Err(format!("`{key}`: empty segment in the key path"));
    }
    let mut cur = table;
    for (i, seg) in segs.iter().enumerate() {
        let (name, index) = segment(seg, key)?;
        let last = i + 1 == segs.len();
        match (last, index) {
            (true, None) => {
                cur.insert(name, value);
                return Ok(());
            }
            (true, Some(j)) => {
                let Some(Value::Array(arr)) = cur.get_mut(&name) else {
                    return Err(format!(
                        "`{key}`: `{name}` is not an array in the scenario (set the whole array, e.g. `{name}=[...]`)"
                    ));
                };
                let n = arr.len();
                let slot = arr.get_mut(j).ok_or_else(|| {
                    format!("`{key}`: index {j} out of range (the array has {n} values)")
                })?;
                *slot = value;
                return Ok(());
            }
            (false, Some(_)) => {
                return Err(format!("`{key}`: only the last segment may be indexed"));
            }
            (false, None) => {
                let entry = cur
                    .entry(name.clone())
                    .or_insert_with(|| Value::Table(Table::new()));
                let Value::Table(next) = entry else {
                    return Err(format!("`{key}`: `{name}` is a value, not a section"));
                };
                cur = next;
            }
        }
    }
    Ok(())
}

/// The scenario text `text` with `overrides` applied in order (later ones win).
///
/// # Errors
/// [`ScenarioError::Parse`] naming `origin` for a document that is not TOML or an override
/// whose path does not fit the document (a value where a section is needed, an index out of
/// range); the keys and values themselves are checked when the result is parsed.
pub fn apply(text: &str, overrides: &[Override], origin: &str) -> Result<String, ScenarioError> {
    if overrides.is_empty() {
        return Ok(text.to_string());
    }
    let parse_err = |message: String| ScenarioError::Parse {
        path: origin.to_string(),
        message,
    };
    let mut table: Table = text
        .parse()
        .map_err(|e: toml::de::Error| parse_err(e.to_string().trim_end().to_string()))?;
    for o in overrides {
        set(&mut table, &o.key, value_of(&o.value)).map_err(|m| parse_err(format!("--set {m}")))?;
    }
    // a scenario without `name` is named after its file, which the re-serialized text is not
    if !table.contains_key("name") {
        let name = super::parse::name_from_origin(origin);
        table.insert("name".into(), Value::String(name));
    }
    toml::to_string(&table).map_err(|e| parse_err(format!("--set: {e}")))
}
