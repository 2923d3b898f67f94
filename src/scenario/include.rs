//! `include = "base.toml"` at the top of a scenario: the scenario is the included file with
//! this file's keys on top, so that variations (sweeps, hold-outs) need not repeat a base.
//!
//! Rules: the include path is relative to the including file's directory; an included file
//! may include another (a cycle is refused, naming the chain); tables merge key by key,
//! deepest first, and any other value (numbers, strings, arrays, `controllers`) of the
//! including file replaces the included one; a table that names another variant than the
//! included one (`[signal] kind = "road-iso8608"` over a chirp, `[truth] model = ...`; both
//! give the tag) replaces it whole, since the other variant's keys would not be its keys; `name` is never inherited (a scenario without
//! `name` is named after its own file). Relative paths inside the scenario (a road or
//! ground-motion record) are resolved against the top-level scenario's directory, as for any
//! scenario, whichever file they come from.

use std::path::{Path, PathBuf};

use toml::{Table, Value};

use super::ScenarioError;

/// Most nested includes.
pub const MAX_INCLUDE_DEPTH: usize = 16;

/// The text of a scenario file.
///
/// # Errors
/// [`ScenarioError::Io`] (missing, unreadable) or [`ScenarioError::Parse`] (not UTF-8).
pub(super) fn read_text(path: &Path) -> Result<String, ScenarioError> {
    let bytes = std::fs::read(path).map_err(|source| ScenarioError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    String::from_utf8(bytes).map_err(|_| ScenarioError::Parse {
        path: path.display().to_string(),
        message: "not a UTF-8 text file".into(),
    })
}

fn read_table(path: &Path) -> Result<Table, ScenarioError> {
    read_text(path)?
        .parse()
        .map_err(|e: toml::de::Error| ScenarioError::Parse {
            path: path.display().to_string(),
            message: e.to_string().trim_end().to_string(),
        })
}

/// The keys that name the variant of a tagged table (`[signal] kind`, `[truth] model`).
const TAGS: [&str; 2] = ["kind", "model"];

/// Whether `top` names another variant than `base` (both give the tag, with different values).
fn other_variant(base: &Table, top: &Table) -> bool {
    TAGS.iter()
        .any(|tag| matches!((base.get(*tag), top.get(*tag)), (Some(a), Some(b)) if a != b))
}

/// `top` merged onto `base` (module docs).
fn merge(base: &mut Table, top: Table) {
    for (k, v) in top {
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(t)) if !other_variant(b, &t) => merge(b, t),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The document of `path` (whose text is `text`) with its includes resolved, and the files
/// it was merged from (`path` first, then each included file in turn, as named), or `None`
/// when it has no `include` (the file is then parsed as it is, keeping its line numbers in
/// messages).
///
/// # Errors
/// [`ScenarioError`] naming the file: a missing or unreadable include, `include` not a
/// string, a cycle or more than [`MAX_INCLUDE_DEPTH`] levels.
pub fn resolve(path: &Path, text: &str) -> Result<Option<(Table, Vec<PathBuf>)>, ScenarioError> {
    // most scenarios have no include: they are parsed once, by the loader
    if !text.contains("include") {
        return Ok(None);
    }
    // a document that is not TOML is the loader's to report (with its key path and line)
    let Ok(table) = text.parse::<Table>() else {
        return Ok(None);
    };
    if !table.contains_key("include") {
        return Ok(None);
    }
    let mut chain = Vec::new();
    let mut files = Vec::new();
    let table = resolve_in(path, table, &mut chain, &mut files)?;
    Ok(Some((table, files)))
}

fn resolve_in(
    path: &Path,
    mut table: Table,
    chain: &mut Vec<PathBuf>,
    files: &mut Vec<PathBuf>,
) -> Result<Table, ScenarioError> {
    let err = |message: String| ScenarioError::Parse {
        path: path.display().to_string(),
        message,
    };
    let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    if chain.contains(&canonical) {
        let names: Vec<String> = chain
            .iter()
            .chain(std::iter::once(&canonical))
            .map(|p| p.display().to_string())
            .collect();
        return Err(err(format!("`include`: cycle {}", names.join(" -> "))));
    }
    if chain.len() >= MAX_INCLUDE_DEPTH {
        return Err(err(format!(
            "`include`: more than {MAX_INCLUDE_DEPTH} nested includes"
        )));
    }
    chain.push(canonical);
    files.push(path.to_path_buf());
    let Some(inc) = table.remove("include") else {
        return Ok(table);
    };
    let Value::String(rel) = inc else {
        return Err(err(
            "`include`: must be a file name (a string), e.g. include = \"paper.toml\"".into(),
        ));
    };
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&rel);
    let base = read_table(&base_path).map_err(|e| match e {
        ScenarioError::Io { path: p, source } => ScenarioError::Parse {
            path: path.display().to_string(),
            message: format!("`include`: cannot read {}: {source}", p.display()),
        },
        other => other,
    })?;
    let mut base = resolve_in(&base_path, base, chain, files)?;
    // `name` is never inherited
    base.remove("name");
    merge(&mut base, table);
    Ok(base)
}
