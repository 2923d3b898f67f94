//! Where a key of a rewritten scenario came from. A scenario with `include`s or `--set`
//! overrides is parsed from a re-serialized document whose line numbers are nobody's; its
//! messages name instead:
//! 1. the last `--set` that gave the key, or a table holding it (`--set design.lqr_r=-1`);
//! 2. else the file that holds the deepest part of the key path, the including file before
//!    the file it includes on a tie (its keys win the merge), with the line there;
//! 3. else the top-level file, without a line.
//!
//! A `--set` of a tag (`signal.kind`, `truth.model`) keeps the other keys of the file's
//! section, which belong to the old kind: an error inside that section gets a hint.

use std::path::PathBuf;

use super::ScenarioError;
use super::include::read_text;
use super::overrides::Override;
use super::parse::locate_key;

/// The tags whose `--set` changes what the rest of the section means.
const TAGS: [&str; 2] = ["signal.kind", "truth.model"];

/// The files a scenario was merged from (top-level first) and its overrides.
pub(super) struct SourceMap {
    files: Vec<(String, String)>,
    overrides: Vec<Override>,
}

/// Whether the key path `field` is `key`, under it, or holds it.
fn overlaps(key: &str, field: &str) -> bool {
    let under = |a: &str, b: &str| {
        a.strip_prefix(b)
            .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
    };
    key == field || under(field, key) || (field.contains('.') && under(key, field))
}

impl SourceMap {
    /// Reads the texts of `files` (the top-level file first).
    ///
    /// # Errors
    /// [`ScenarioError::Io`] for a file that vanished since it was merged.
    pub(super) fn new(files: &[PathBuf], overrides: &[Override]) -> Result<Self, ScenarioError> {
        let files = files
            .iter()
            .map(|p| Ok((p.display().to_string(), read_text(p)?)))
            .collect::<Result<_, ScenarioError>>()?;
        Ok(Self {
            files,
            overrides: overrides.to_vec(),
        })
    }

    /// Where the key path `field` (as a [`crate::config::ConfigError`] names it) was given:
    /// `--set key=value`, or a file and the key's line there (module docs).
    pub(super) fn locate(&self, field: &str) -> (String, Option<usize>) {
        let path = field.split_whitespace().next().unwrap_or(field);
        if let Some(o) = self
            .overrides
            .iter()
            .rev()
            .find(|o| !path.is_empty() && overlaps(&o.key, path))
        {
            return (format!("--set {}={}", o.key, o.value), None);
        }
        let mut best: Option<(&str, usize, usize)> = None;
        for (name, text) in &self.files {
            if let Some((line, depth)) = locate_key(text, field)
                && best.is_none_or(|(_, _, d)| depth > d)
            {
                best = Some((name, line, depth));
            }
        }
        match best {
            Some((name, line, _)) => (name.to_string(), Some(line)),
            None => (self.files[0].0.clone(), None),
        }
    }

    /// A hint for an error at `field` inside a section whose tag a `--set` changed.
    pub(super) fn hint(&self, field: &str) -> Option<String> {
        let o = self
            .overrides
            .iter()
            .rev()
            .find(|o| TAGS.contains(&o.key.as_str()))?;
        let (section, tag) = o.key.split_once('.')?;
        if !field.starts_with(&format!("{section}.")) || field == o.key {
            return None;
        }
        let key = field.strip_prefix(&format!("{section}.")).unwrap_or(field);
        Some(format!(
            "\nhint: `--set {}={}` changes the {tag} of [{section}], but the file's keys of \
             the old {tag} stay (`{key}` here) and no --set removes them: write a scenario \
             with `include` of this one and a whole [{section}] section (a section that names \
             another {tag} replaces the included one)",
            o.key, o.value
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::overlaps;

    #[test]
    fn a_key_overlaps_itself_its_children_and_its_parents() {
        assert!(overlaps("design.lqr_r", "design.lqr_r"));
        assert!(overlaps("truth.actuator.gain", "truth.actuator.gain[1]"));
        assert!(overlaps("signal", "signal.path"));
        assert!(overlaps("signal.delays[0]", "signal.delays"));
        assert!(!overlaps("signal.kind", "signal.path"));
        assert!(!overlaps("design.lqr", "design.lqr_r"));
        // a whole section's error is not pinned on one --set inside it
        assert!(!overlaps("signal.kind", "signal"));
    }
}
