//! Resuming an interrupted sweep: every finished sample is kept on disk as it completes, so
//! that `dss-nn sweep ... --resume` runs only the samples without a complete result and
//! writes exactly the files of the uninterrupted sweep.
//!
//! While a sweep runs, `<out>/sweep-partial/` holds:
//! - `partial.json`: the [`Manifest`] of the sweep being run (scenario hash, samples, seed,
//!   shard, controllers, parameter columns; `rows = 0`), written first;
//! - `sample-<k>.csv`: the rows of sample `k` (one per controller) in the layout of
//!   `sweep.csv` ([`SweepTable::to_csv`]), each written atomically when the sample is done,
//!   so a file there is always a complete sample.
//!
//! Rows read back from these files are the exact values (shortest round-trip numbers, the
//! detail text as `sweep.csv` writes it), so the table of a resumed sweep, sorted like every
//! table, is the uninterrupted one row for row and its files are the same bytes.
//!
//! With `--resume` the samples found complete (a `sample-<k>.csv` of the same sweep that
//! holds every controller of sample `k`; or the `sweep.csv` of a finished sweep of the same
//! manifest in `<out>`) are not run again; a partial folder of another sweep is refused.
//! Without `--resume` the folder's files of an earlier sweep are removed first. After the
//! sweep's files are written, the partial folder is removed (only the files named above).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::dir::read_manifest;
use super::error::SweepError;
use super::shards::{MANIFEST_JSON, Manifest, Shard, input_mismatch};
use super::table::{SWEEP_CSV, SweepRow, SweepTable};
use crate::io::FileError;
use crate::io::atomic::write_atomic;

/// The folder of the completed samples, inside the sweep's output folder.
pub const PARTIAL_DIR: &str = "sweep-partial";
const PARTIAL_JSON: &str = "partial.json";

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| {
        SweepError::File(FileError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

fn sample_file(k: usize) -> String {
    format!("sample-{k}.csv")
}

/// `k` of a file name `sample-<k>.csv`.
fn sample_of(name: &str) -> Option<usize> {
    name.strip_prefix("sample-")?
        .strip_suffix(".csv")?
        .parse()
        .ok()
}

/// Whether two manifests describe the same sweep (and shard), rows aside.
fn same_sweep(a: &Manifest, b: &Manifest) -> bool {
    a.format == b.format
        && a.scenario_hash == b.scenario_hash
        && a.samples == b.samples
        && a.seed == b.seed
        && a.shard == b.shard
        && a.controllers == b.controllers
        && a.columns == b.columns
        && a.input_files == b.input_files
}

/// The completed samples of a sweep being run into one output folder.
#[derive(Debug)]
pub struct Partial {
    dir: PathBuf,
    /// The layout of the sweep's table (no rows).
    layout: SweepTable,
}

impl Partial {
    /// Opens `<out>/sweep-partial/` for the sweep `manifest` (its `rows` is ignored) with the
    /// table layout `layout` (its rows are ignored). With `resume`, returns the rows of the
    /// samples of `shard` that are complete there (or in a finished sweep of the same
    /// manifest in `out`), sorted; without, clears what an earlier sweep left there.
    ///
    /// # Errors
    /// [`SweepError::Merge`] when `resume` finds the partial results of another sweep;
    /// [`SweepError::File`] for a folder that cannot be created or read.
    pub fn open(
        out: &Path,
        manifest: &Manifest,
        layout: &SweepTable,
        shard: Shard,
        resume: bool,
    ) -> Result<(Self, Vec<SweepRow>), SweepError> {
        let dir = out.join(PARTIAL_DIR);
        let layout = SweepTable {
            rows: Vec::new(),
            ..layout.clone()
        };
        let mine = Manifest {
            rows: 0,
            ..manifest.clone()
        };
        let partial = Self { dir, layout };
        let mut done: BTreeMap<usize, Vec<SweepRow>> = BTreeMap::new();
        if resume {
            if let Some(found) = partial.read_manifest()? {
                let same_but_files = Manifest {
                    input_files: mine.input_files.clone(),
                    ..found.clone()
                };
                if let Some(why) = input_mismatch(&found, &mine)
                    && same_sweep(&same_but_files, &mine)
                {
                    return Err(SweepError::Merge(format!(
                        "cannot resume in {}: the file {why} since its samples were run; \
                         rerun without --resume to start over",
                        partial.dir.display()
                    )));
                }
                if !same_sweep(&found, &mine) {
                    return Err(SweepError::Merge(format!(
                        "cannot resume in {}: its partial results are of another sweep \
                         (scenario {} {}, {} samples, seed {}, shard {}; now scenario {} {}, \
                         {} samples, seed {}, shard {}); rerun without --resume to start over",
                        partial.dir.display(),
                        found.scenario,
                        found.scenario_hash,
                        found.samples,
                        found.seed,
                        found.shard,
                        mine.scenario,
                        mine.scenario_hash,
                        mine.samples,
                        mine.seed,
                        mine.shard
                    )));
                }
                done = partial.read_samples(&shard.samples(mine.samples))?;
            } else if let Ok(finished) = read_manifest(out)
                && same_sweep(&finished, &mine)
            {
                // a finished sweep of the same manifest: every sample is complete
                let path = out.join(SWEEP_CSV);
                let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
                let t = SweepTable::from_csv(&text, &mine.controllers, &path)?;
                for r in t.rows {
                    done.entry(r.sample).or_default().push(r);
                }
            }
        } else {
            partial.clear()?;
        }
        std::fs::create_dir_all(&partial.dir).map_err(io_err(&partial.dir))?;
        let path = partial.dir.join(PARTIAL_JSON);
        let mut json = serde_json::to_string_pretty(&mine)
            .map_err(|e| SweepError::Merge(format!("partial manifest: {e}")))?;
        json.push('\n');
        write_atomic(&path, json.as_bytes()).map_err(io_err(&path))?;
        let rows = done.into_values().flatten().collect();
        Ok((partial, rows))
    }

    fn read_manifest(&self) -> Result<Option<Manifest>, SweepError> {
        let path = self.dir.join(PARTIAL_JSON);
        match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text).map(Some).map_err(|e| {
                SweepError::Merge(format!(
                    "{}: invalid partial manifest: {e}; rerun without --resume",
                    path.display()
                ))
            }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(io_err(&path)(e)),
        }
    }

    /// The complete samples among `wanted`: a file whose rows are exactly one per
    /// controller of that sample; anything else is run again.
    fn read_samples(&self, wanted: &[usize]) -> Result<BTreeMap<usize, Vec<SweepRow>>, SweepError> {
        let mut done = BTreeMap::new();
        let entries = match std::fs::read_dir(&self.dir) {
            Ok(e) => e,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(done),
            Err(e) => return Err(io_err(&self.dir)(e)),
        };
        for entry in entries {
            let entry = entry.map_err(io_err(&self.dir))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let Some(k) = sample_of(&name) else { continue };
            if wanted.binary_search(&k).is_err() {
                continue;
            }
            let path = entry.path();
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            let Ok(t) = SweepTable::from_csv(&text, &self.layout.controllers, &path) else {
                continue;
            };
            let complete = t.columns == self.layout.columns
                && t.n_outputs == self.layout.n_outputs
                && t.rows.len() == self.layout.controllers.len()
                && t.rows
                    .iter()
                    .zip(&self.layout.controllers)
                    .all(|(r, c)| r.sample == k && &r.controller == c);
            if complete {
                done.insert(k, t.rows);
            }
        }
        Ok(done)
    }

    /// Keeps the rows of the finished sample `k` (written atomically).
    ///
    /// # Errors
    /// [`SweepError::File`] naming the file; a non-finite value.
    pub fn save(&self, k: usize, rows: &[SweepRow]) -> Result<(), SweepError> {
        let t = SweepTable {
            rows: rows.to_vec(),
            ..self.layout.clone()
        };
        let path = self.dir.join(sample_file(k));
        write_atomic(&path, t.to_csv()?.as_bytes()).map_err(io_err(&path))
    }

    /// The folder of the completed samples.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Removes the files of this module in the folder (and the folder when it is then
    /// empty); nothing else is touched.
    fn clear(&self) -> Result<(), SweepError> {
        let entries = match std::fs::read_dir(&self.dir) {
            Ok(e) => e,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(io_err(&self.dir)(e)),
        };
        for entry in entries {
            let entry = entry.map_err(io_err(&self.dir))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let ours = name == PARTIAL_JSON
                || sample_of(&name).is_some()
                // temporary files of an interrupted atomic write of ours
                || (name.starts_with(".sample-") || name.starts_with(".partial.json"))
                    && name.contains(".tmp-");
            if ours && entry.file_type().is_ok_and(|t| t.is_file()) {
                let p = entry.path();
                std::fs::remove_file(&p).map_err(io_err(&p))?;
            }
        }
        match std::fs::remove_dir(&self.dir) {
            Ok(()) => Ok(()),
            // not empty: someone else's files stay, and so does the folder
            Err(_) => Ok(()),
        }
    }

    /// Done: the sweep's files are in place, the completed samples are no longer needed.
    ///
    /// # Errors
    /// [`SweepError::File`] for a file that cannot be removed.
    pub fn finish(self) -> Result<(), SweepError> {
        self.clear()
    }
}

/// The names of the files a sweep folder holds ([`super::write_dir`]), the manifest last.
pub fn sweep_files() -> [&'static str; 5] {
    [
        SWEEP_CSV,
        super::table::SUMMARY_CSV,
        super::cdf::CDF_SVG,
        super::cdf::CDF_PNG,
        MANIFEST_JSON,
    ]
}
