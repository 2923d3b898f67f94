//! A sweep directory: writing its files, and reading shard directories back for a merge.
//!
//! Files: `sweep.csv` and `sweep-summary.csv` ([`super::table`]), `sweep-ise-cdf.png` /
//! `.svg` (the empirical CDF of the ISE totals per controller, [`super::cdf`], rendered by the
//! caller with [`crate::plot::sweep`] and handed over as [`PlotFiles`]) and
//! `sweep-manifest.json` ([`super::shards`]). The files are staged into the folder's commit
//! ([`OutputFiles`]), which replaces them all in one step: a directory with a manifest
//! holds a finished run. A shard directory is settled ([`settle`]: a commit that a killed
//! command left there rolled forward) before it is read.

use std::path::{Path, PathBuf};

use super::cdf::{CDF_PNG, CDF_SVG};
use super::error::SweepError;
use super::shards::{MANIFEST_JSON, Manifest, ShardSet};
use super::table::{SUMMARY_CSV, SWEEP_CSV, SweepTable, summary_csv};
use crate::io::FileError;
use crate::io::journal::settle;
use crate::io::manifest::OutputFiles;

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| {
        SweepError::File(FileError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// Reads the manifest of the sweep directory `dir`.
///
/// # Errors
/// [`SweepError::Merge`] when it is missing (not a sweep directory, or an unfinished run)
/// or invalid.
pub fn read_manifest(dir: &Path) -> Result<Manifest, SweepError> {
    let path = dir.join(MANIFEST_JSON);
    let text = std::fs::read_to_string(&path).map_err(|e| SweepError::Merge(format!(
        "{}: cannot read {MANIFEST_JSON} ({e}): not a sweep output directory, or its run did not finish",
        dir.display()
    )))?;
    serde_json::from_str(&text)
        .map_err(|e| SweepError::Merge(format!("{}: invalid manifest: {e}", path.display())))
}

/// The rendered ISE distribution plot of a sweep ([`CDF_PNG`], [`CDF_SVG`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotFiles {
    /// The PNG file's bytes.
    pub png: Vec<u8>,
    /// The SVG text.
    pub svg: String,
}

/// Stages the files of a sweep directory into the folder's commit `files` (each complete
/// under a temporary name; they replace the folder's files together at
/// [`OutputFiles::commit`]).
///
/// # Errors
/// I/O failures with the path, non-finite values.
pub fn write_dir(
    files: &mut OutputFiles,
    table: &SweepTable,
    manifest: &Manifest,
    plots: &PlotFiles,
) -> Result<(), SweepError> {
    let csv = table.to_csv()?;
    let summary = summary_csv(&table.summary())?;
    let mut json = serde_json::to_string_pretty(manifest)
        .map_err(|e| SweepError::Merge(format!("manifest: {e}")))?;
    json.push('\n');
    files.put(SWEEP_CSV, csv.as_bytes())?;
    files.put(SUMMARY_CSV, summary.as_bytes())?;
    files.put(CDF_SVG, plots.svg.as_bytes())?;
    files.put(CDF_PNG, &plots.png)?;
    files.put(MANIFEST_JSON, json.as_bytes())?;
    Ok(())
}

/// Reads shard directories and combines them into the table and manifest of the whole
/// sweep: exactly what one unsharded run produces.
///
/// # Errors
/// [`SweepError::Merge`] when a directory has no manifest, the shards come from different
/// scenarios, sample counts, seeds, controllers or parameters, a shard is given twice or
/// missing, or a `sweep.csv` does not hold the rows its manifest promises.
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<(SweepTable, Manifest), SweepError> {
    let Some(first_dir) = dirs.first() else {
        return Err(SweepError::Merge("no shard directories given".into()));
    };
    for dir in dirs {
        // a folder without a journal (or a missing one, refused below) is not touched
        if dir.is_dir() {
            settle(dir)?;
        }
    }
    let mut set = ShardSet::new(read_manifest(first_dir)?, first_dir)?;
    for dir in dirs {
        let m = read_manifest(dir)?;
        let shard = set.admit(&m, dir)?;
        let path = dir.join(SWEEP_CSV);
        let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
        let t = SweepTable::from_csv(&text, &m.controllers, &path)?;
        set.add(&m, shard, t, &path)?;
    }
    set.merge()
}
