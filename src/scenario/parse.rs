//! Reading a scenario's text: the parser's positions kept down to every key.
//!
//! 1. The text is parsed into a table that remembers where every key and value is
//!    (`toml::de::DeTable`).
//! 2. In `[signal]` and `[truth]` the tag (`kind`, `model`) is moved to the front, or its
//!    default inserted there when absent, so the section is read without buffering
//!    ([`crate::config::tagged`]): an error inside the section points at its own line, not at
//!    the section header.
//! 3. The table is deserialized into [`Scenario`]; a parse error names the dotted key path
//!    of the position it points at (e.g. `rig.k3`).
//! 4. A scenario without `name` is named after its file (the stem of `origin`).
//! 5. [`Scenario::validate`]; a validation error's key path is looked up in the table, so
//!    the message gives its line when the key is in the file.
//! 6. `nn.composite.input_scale = "auto"` becomes `1 / max|d|` of the excitation sampled as
//!    the run samples it (a road file read relative to `origin`'s directory).

use std::borrow::Cow;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::lint::SignalStats;
use super::source_map::SourceMap;
use super::{Scenario, ScenarioError};
use crate::config::ConfigError;
use crate::config::tagged::Tagged;
use crate::signal::SignalConfig;
use crate::truth::TruthConfig;

/// Parses and validates `text`; `origin` names it in messages (and, when it is a `*.toml`
/// path, gives the name of an unnamed scenario).
pub(super) fn from_toml(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
    from_toml_mapped(text, origin, None)
}

/// As [`from_toml`] for a rewritten document (includes merged, `--set` applied): `map` says
/// where each key came from, so that a message names the user's file and line, or the
/// `--set` that gave the key, never the rewritten text.
pub(super) fn from_toml_mapped(
    text: &str,
    origin: &str,
    map: Option<&SourceMap>,
) -> Result<Scenario, ScenarioError> {
    let parse_error = |message: String| ScenarioError::Parse {
        path: origin.to_string(),
        message,
    };
    let mut doc = DeTable::parse(text).map_err(|e| parse_error(e.to_string()))?;
    tag_first::<SignalConfig>(doc.get_mut(), "signal");
    tag_first::<TruthConfig>(doc.get_mut(), "truth");
    let auto_scale = take_auto_input_scale(doc.get_mut());
    let named = doc.get_ref().contains_key("name");
    let mut sc = Scenario::deserialize(toml::Deserializer::from(doc)).map_err(|mut e| {
        let key = e.span().and_then(|s| key_at(text, &s));
        if let Some(map) = map {
            // the rewritten text's lines are nobody's: the key's own file and line
            let key = key.unwrap_or_default();
            let (path, line) = map.locate(&key);
            let mut message = format!("{} (in `{key}`)", e.message().trim_end());
            if let Some(hint) = map.hint(&key) {
                message.push_str(&hint);
            }
            return ScenarioError::Parse {
                path: line.map_or(path.clone(), |l| format!("{path}, line {l}")),
                message,
            };
        }
        e.set_input(Some(text));
        let mut message = e.to_string().trim_end().to_string();
        if let Some(key) = key {
            message.push_str(&format!("\n(in `{key}`)"));
        }
        parse_error(message)
    })?;
    if !named {
        sc.name = name_from_origin(origin);
    }
    let invalid = |mut error: ConfigError| match map {
        None => ScenarioError::Invalid {
            path: origin.to_string(),
            line: line_of_key(text, &error.field),
            error,
        },
        Some(map) => {
            let (path, line) = map.locate(&error.field);
            if let Some(hint) = map.hint(&error.field) {
                error.problem.push_str(&hint);
            }
            ScenarioError::Invalid { path, line, error }
        }
    };
    sc.validate().map_err(invalid)?;
    if auto_scale {
        let base = Path::new(origin)
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        sc.nn.composite.input_scale = auto_input_scale(&sc, base).map_err(invalid)?;
        sc.validate().map_err(invalid)?;
    }
    Ok(sc)
}

/// Removes `nn.composite.input_scale = "auto"` from the table; true when it was there.
fn take_auto_input_scale(root: &mut DeTable<'_>) -> bool {
    let Some(DeValue::Table(nn)) = root.get_mut("nn").map(|v| v.get_mut()) else {
        return false;
    };
    let Some(DeValue::Table(c)) = nn.get_mut("composite").map(|v| v.get_mut()) else {
        return false;
    };
    let auto = matches!(
        c.get("input_scale").map(|v| v.get_ref()),
        Some(DeValue::String(s)) if s == "auto"
    );
    if auto {
        c.remove("input_scale");
    }
    auto
}

/// `1 / max|d|` of the scenario's excitation as the run samples it (`input_scale = "auto"`);
/// a road file is read relative to `base`.
fn auto_input_scale(sc: &Scenario, base: &Path) -> Result<f64, ConfigError> {
    let key = "nn.composite.input_scale";
    let signal = crate::signal::build_signal(&sc.signal, base)
        .map_err(|e| ConfigError::new(key, format!("\"auto\" needs the signal: {e}")))?;
    super::limits::check_run_duration(sc, signal.duration())?;
    let peak = SignalStats::of(signal.as_ref(), sc.sample_time).peak();
    if !(peak > 0.0 && peak.is_finite()) {
        return Err(ConfigError::new(
            key,
            format!("\"auto\" sets 1 / max|d|, but max|d| = {peak}: give a number"),
        ));
    }
    Ok(1.0 / peak)
}

/// The name of an unnamed scenario: the file stem of `origin` (`configs/road-b.toml` ->
/// `road-b`), characters that are not file-name safe replaced by `-`; `scenario` when
/// `origin` is not a `*.toml` path.
pub fn name_from_origin(origin: &str) -> String {
    let p = Path::new(origin);
    let is_toml = p
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let stem = match p.file_stem() {
        Some(s) if is_toml => s.to_string_lossy().into_owned(),
        _ => return "scenario".into(),
    };
    let clean: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' {
                c
            } else {
                '-'
            }
        })
        .collect();
    let clean = clean.trim_start_matches('.').to_string();
    if clean.is_empty() {
        "scenario".into()
    } else {
        clean
    }
}

/// Moves the tag of `section` to its front, or inserts the default tag there.
fn tag_first<T: Tagged>(root: &mut DeTable<'_>, section: &str) {
    let Some(v) = root.get_mut(section) else {
        return;
    };
    let span = v.span();
    let DeValue::Table(table) = v.get_mut() else {
        return;
    };
    let tag = match table.remove_entry(T::TAG) {
        Some(kv) => kv,
        None => match T::DEFAULT {
            Some(d) => (
                Spanned::new(span.clone(), Cow::Borrowed(T::TAG)),
                Spanned::new(span, DeValue::String(Cow::Borrowed(d))),
            ),
            None => return,
        },
    };
    let rest = std::mem::take(table);
    table.insert(tag.0, tag.1);
    for (k, v) in rest {
        table.insert(k, v);
    }
}

/// The deepest dotted key path (`truth.actuator.gain[1]`) whose key or value holds the
/// position `span.start` of `text`.
fn key_at(text: &str, span: &Range<usize>) -> Option<String> {
    let doc = DeTable::parse(text).ok()?;
    let mut best: Option<(usize, String)> = None;
    search_table(doc.get_ref(), "", span.start, 0, &mut best);
    best.map(|(_, p)| p)
}

fn contains(r: &Range<usize>, pos: usize) -> bool {
    r.start <= pos && pos < r.end.max(r.start + 1)
}

fn consider(best: &mut Option<(usize, String)>, depth: usize, path: String) {
    if best.as_ref().is_none_or(|(d, _)| depth > *d) {
        *best = Some((depth, path));
    }
}

fn search_table(
    t: &DeTable<'_>,
    prefix: &str,
    pos: usize,
    depth: usize,
    best: &mut Option<(usize, String)>,
) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        if contains(&k.span(), pos) || contains(&v.span(), pos) {
            consider(best, depth + 1, path.clone());
        }
        search_value(v.get_ref(), &path, pos, depth + 1, best);
    }
}

fn search_value(
    v: &DeValue<'_>,
    path: &str,
    pos: usize,
    depth: usize,
    best: &mut Option<(usize, String)>,
) {
    match v {
        DeValue::Table(t) => search_table(t, path, pos, depth, best),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                if contains(&item.span(), pos) {
                    consider(best, depth + 1, p.clone());
                }
                search_value(item.get_ref(), &p, pos, depth + 1, best);
            }
        }
        _ => {}
    }
}

/// The 1-based line of the key path `field` (as [`crate::config::ConfigError`] names it,
/// e.g. `truth.actuator.gain[1]`, `tf.g1[0][0] coefficient 2`) in `text`: of the deepest part
/// of the path present in the file, `None` when not even its section is.
pub(super) fn line_of_key(text: &str, field: &str) -> Option<usize> {
    locate_key(text, field).map(|(line, _)| line)
}

/// As [`line_of_key`], with the number of parts of the path (names and indices) found.
pub(super) fn locate_key(text: &str, field: &str) -> Option<(usize, usize)> {
    let doc = DeTable::parse(text).ok()?;
    let mut depth = 0;
    let path = field.split_whitespace().next()?;
    let mut span: Option<Range<usize>> = None;
    let mut here: Option<&DeValue<'_>> = None;
    let root = doc.get_ref();
    for (n, part) in path.split('.').enumerate() {
        let (name, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        let table = match (n, here) {
            (0, _) => root,
            (_, Some(DeValue::Table(t))) => t,
            _ => break,
        };
        let Some((k, v)) = table.get_key_value(name) else {
            break;
        };
        span = Some(if table_header(v.get_ref()) {
            k.span()
        } else {
            v.span()
        });
        depth += 1;
        let mut cur = v;
        for idx in indices
            .split(['[', ']'])
            .filter(|s| !s.is_empty())
            .filter_map(|s| s.parse::<usize>().ok())
        {
            match cur.get_ref() {
                DeValue::Array(a) if idx < a.len() => {
                    cur = &a[idx];
                    span = Some(cur.span());
                    depth += 1;
                }
                _ => break,
            }
        }
        here = Some(cur.get_ref());
    }
    span.map(|s| {
        (
            1 + text[..s.start.min(text.len())].matches('\n').count(),
            depth,
        )
    })
}

/// A table whose span is not on one line (a `[section]`): its key's span is the header.
fn table_header(v: &DeValue<'_>) -> bool {
    matches!(v, DeValue::Table(_))
}
