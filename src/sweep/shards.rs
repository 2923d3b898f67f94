//! Shards of a sweep and their manifests: which samples a shard runs, what a finished shard
//! directory promises, and the checks that shards form one whole sweep before a merge.
//!
//! Shard `i/n` (1-based) runs the samples `k` with `k mod n = i - 1`; since a draw depends
//! only on `(seed, k, p)` ([`super::draws`]), the union of the `n` shards is the unsharded
//! sweep row for row. The manifest (`sweep-manifest.json`) holds the scenario name and hash,
//! sample count, seed, shard `i/n`, controllers, parameter columns and row count; the
//! scenario hash is FNV-1a 64 of the scenario's JSON with the effective `[sweep]` section.
//! The files the scenario reads at every sample (a road profile, a ground-motion record:
//! [`crate::signal::SignalSpec::input_file`]) are another part of the sweep's identity, the
//! FNV-1a 64 of their bytes in `input_files` (absent when the scenario reads none, so the
//! manifests of those sweeps are those of earlier versions, byte for byte): shards, or a
//! resumed sweep, run on a file that changed in between are refused, naming the file.

use std::collections::BTreeSet;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::error::SweepError;
use super::table::SweepTable;
use crate::io::FileError;
use crate::scenario::Scenario;
use crate::scenario::SweepConfig;

/// The manifest of a sweep directory.
pub const MANIFEST_JSON: &str = "sweep-manifest.json";

/// Version of the manifest layout.
pub const MANIFEST_FORMAT: u32 = 1;

/// A deterministic slice of the samples: shard `index` of `count` (1-based) runs the samples
/// `k` with `k mod count == index - 1`. Written and parsed as `i/n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// 1-based shard index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep (`1/1`).
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// The sample indices of this shard among `0..samples`, ascending.
    pub fn samples(&self, samples: usize) -> Vec<usize> {
        (self.index - 1..samples).step_by(self.count).collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;
    /// Parses `i/n` with `1 <= i <= n`.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("invalid shard `{s}`: expected `i/n` with integers 1 <= i <= n (e.g. `2/8`)")
        };
        let (i, n) = s.trim().split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 {
            return Err(format!(
                "invalid shard `{s}`: the shard count n must be >= 1"
            ));
        }
        if index == 0 {
            return Err(format!(
                "invalid shard `{s}`: shards are numbered from 1 (1/{count} .. {count}/{count})"
            ));
        }
        if index > count {
            return Err(format!(
                "invalid shard `{s}`: index {index} exceeds the shard count {count}"
            ));
        }
        Ok(Self { index, count })
    }
}

/// The manifest of a sweep directory (`sweep-manifest.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Layout version ([`MANIFEST_FORMAT`]).
    pub format: u32,
    /// Scenario name.
    pub scenario: String,
    /// FNV-1a 64 hash of the scenario (with the effective sample count) as JSON, `fnv1a64:<hex>`.
    pub scenario_hash: String,
    /// Samples of the whole sweep.
    pub samples: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// The shard, `i/n` (`1/1` for a whole sweep or a merge).
    pub shard: String,
    /// Controller ids in order.
    pub controllers: Vec<String>,
    /// Parameter columns.
    pub columns: Vec<String>,
    /// Rows in `sweep.csv`.
    pub rows: usize,
    /// The files the scenario reads, with the hash of their bytes (empty when it reads
    /// none, and in the manifests of earlier versions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub input_files: Vec<InputFile>,
}

/// A file a sweep's scenario reads, as its manifest records it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputFile {
    /// The scenario key naming it (`signal.path`).
    pub key: String,
    /// The file as the scenario names it (relative to the scenario's directory).
    pub path: String,
    /// FNV-1a 64 of its bytes, `fnv1a64:<hex>`.
    pub hash: String,
}

/// The files `sc` reads (resolved against [`Scenario::base_dir`]) with their hashes.
///
/// # Errors
/// [`SweepError::File`] naming a file that cannot be read.
pub fn input_files(sc: &Scenario) -> Result<Vec<InputFile>, SweepError> {
    let mut files = Vec::new();
    if let Some((key, path)) = sc.signal.spec().input_file() {
        let full = sc.base_dir().join(path);
        let bytes = std::fs::read(&full).map_err(|source| FileError::Io {
            path: full.clone(),
            source,
        })?;
        files.push(InputFile {
            key: key.to_string(),
            path: path.display().to_string(),
            hash: format!("fnv1a64:{:016x}", crate::io::fnv1a64(&bytes)),
        });
    }
    Ok(files)
}

/// How the files of two manifests differ, naming the first file that does (`None`: same
/// files, same bytes).
pub fn input_mismatch(a: &Manifest, b: &Manifest) -> Option<String> {
    let keys: BTreeSet<&str> = a
        .input_files
        .iter()
        .chain(&b.input_files)
        .map(|f| f.key.as_str())
        .collect();
    let find = |m: &'_ Manifest, k: &str| m.input_files.iter().find(|f| f.key == k).cloned();
    keys.into_iter()
        .find_map(|k| match (find(a, k), find(b, k)) {
            (Some(x), Some(y)) if x.hash == y.hash => None,
            (Some(x), Some(y)) => Some(format!(
                "{} (`{k}`) changed: {} vs {}{}",
                y.path,
                x.hash,
                y.hash,
                if x.path == y.path {
                    String::new()
                } else {
                    format!(" (named {} before)", x.path)
                }
            )),
            (Some(f), None) | (None, Some(f)) => Some(format!(
                "{} (`{k}`) has its hash recorded on one side only (a sweep of an earlier \
             dss-nn version records none)",
                f.path
            )),
            (None, None) => None,
        })
}

/// The scenario hash of the manifest: FNV-1a 64 of the scenario's JSON with `[sweep]`
/// replaced by `cfg` (so a `--samples` override counts).
pub fn scenario_hash(sc: &Scenario, cfg: &SweepConfig) -> String {
    let mut s = sc.clone();
    s.sweep = Some(cfg.clone());
    // Serializing plain data to a string cannot fail.
    let json = serde_json::to_string(&s).unwrap_or_default();
    format!("fnv1a64:{:016x}", crate::io::fnv1a64(json.as_bytes()))
}

impl Manifest {
    /// The manifest of `table`, the result of `shard` of the sweep `cfg` of `sc`, with the
    /// hashes of the files `sc` reads ([`input_files`]).
    ///
    /// # Errors
    /// [`SweepError::File`] naming a file of the scenario that cannot be read.
    pub fn new(
        sc: &Scenario,
        cfg: &SweepConfig,
        shard: Shard,
        table: &SweepTable,
    ) -> Result<Self, SweepError> {
        Ok(Self {
            format: MANIFEST_FORMAT,
            scenario: sc.name.clone(),
            scenario_hash: scenario_hash(sc, cfg),
            samples: cfg.samples,
            seed: cfg.seed,
            shard: shard.to_string(),
            controllers: table.controllers.clone(),
            columns: table.columns.clone(),
            rows: table.rows.len(),
            input_files: input_files(sc)?,
        })
    }
}

/// Shard directories being merged: each manifest is checked against the first one, each
/// table against its manifest, in the order they are given.
#[derive(Debug)]
pub struct ShardSet<'a> {
    first: Manifest,
    first_dir: &'a Path,
    count: usize,
    by_index: Vec<Option<&'a Path>>,
    tables: Vec<SweepTable>,
}

impl<'a> ShardSet<'a> {
    /// A merge whose shards must match `first`, the manifest of `first_dir`.
    ///
    /// # Errors
    /// [`SweepError::Merge`] when the manifest's shard is not `i/n`.
    pub fn new(first: Manifest, first_dir: &'a Path) -> Result<Self, SweepError> {
        let first_shard: Shard = first
            .shard
            .parse()
            .map_err(|e| SweepError::Merge(format!("{}: manifest: {e}", first_dir.display())))?;
        let count = first_shard.count;
        Ok(Self {
            first,
            first_dir,
            count,
            by_index: vec![None; count],
            tables: Vec::new(),
        })
    }

    /// Checks the manifest `m` of `dir` against the first one and records its shard.
    ///
    /// # Errors
    /// [`SweepError::Merge`] when the shards come from different scenarios, sample counts,
    /// seeds, controllers, parameters or shard counts, or the shard was given before.
    pub fn admit(&mut self, m: &Manifest, dir: &'a Path) -> Result<Shard, SweepError> {
        let first = &self.first;
        let n = self.count;
        let mismatch = |what: &str, a: &dyn std::fmt::Debug, b: &dyn std::fmt::Debug| {
            SweepError::Merge(format!(
                "{} and {} are not shards of the same sweep: {what} {a:?} vs {b:?}",
                self.first_dir.display(),
                dir.display()
            ))
        };
        if m.format != first.format {
            return Err(mismatch("manifest format", &first.format, &m.format));
        }
        if m.scenario_hash != first.scenario_hash {
            return Err(mismatch(
                "scenario hash (scenario files differ)",
                &first.scenario_hash,
                &m.scenario_hash,
            ));
        }
        if let Some(why) = input_mismatch(first, m) {
            return Err(SweepError::Merge(format!(
                "{} and {} are not shards of the same sweep: the file {why}",
                self.first_dir.display(),
                dir.display()
            )));
        }
        if m.samples != first.samples {
            return Err(mismatch("sample count", &first.samples, &m.samples));
        }
        if m.seed != first.seed {
            return Err(mismatch("seed", &first.seed, &m.seed));
        }
        if m.controllers != first.controllers {
            return Err(mismatch("controllers", &first.controllers, &m.controllers));
        }
        if m.columns != first.columns {
            return Err(mismatch("parameters", &first.columns, &m.columns));
        }
        let shard: Shard = m
            .shard
            .parse()
            .map_err(|e| SweepError::Merge(format!("{}: manifest: {e}", dir.display())))?;
        if shard.count != n {
            return Err(mismatch("shard count", &first.shard, &m.shard));
        }
        if let Some(other) = self.by_index[shard.index - 1] {
            return Err(SweepError::Merge(format!(
                "shard {shard} given twice: {} and {}",
                other.display(),
                dir.display()
            )));
        }
        self.by_index[shard.index - 1] = Some(dir);
        Ok(shard)
    }

    /// Checks the table read from `path` (the `sweep.csv` of the shard `shard` with manifest
    /// `m`) and keeps it.
    ///
    /// # Errors
    /// [`SweepError::Merge`] when the table does not hold the rows its manifest promises.
    pub fn add(
        &mut self,
        m: &Manifest,
        shard: Shard,
        t: SweepTable,
        path: &Path,
    ) -> Result<(), SweepError> {
        let n = self.count;
        if t.columns != m.columns {
            return Err(SweepError::Merge(format!(
                "{}: parameter columns differ from its manifest",
                path.display()
            )));
        }
        let expected: BTreeSet<(usize, &str)> = shard
            .samples(m.samples)
            .into_iter()
            .flat_map(|k| m.controllers.iter().map(move |c| (k, c.as_str())))
            .collect();
        let got: BTreeSet<(usize, &str)> = t
            .rows
            .iter()
            .map(|r| (r.sample, r.controller.as_str()))
            .collect();
        if t.rows.len() != m.rows || got != expected || got.len() != t.rows.len() {
            return Err(SweepError::Merge(format!(
                "{}: holds {} rows, shard {shard} of {} samples x {} controllers needs {} \
                 (one per sample {{k : k mod {n} = {}}} and controller)",
                path.display(),
                t.rows.len(),
                m.samples,
                m.controllers.len(),
                expected.len(),
                shard.index - 1
            )));
        }
        if let Some(t0) = self.tables.first().map(|t: &SweepTable| t.n_outputs)
            && t0 != t.n_outputs
        {
            return Err(SweepError::Merge(format!(
                "{}: {} outputs, other shards {t0}",
                path.display(),
                t.n_outputs
            )));
        }
        self.tables.push(t);
        Ok(())
    }

    /// The table and manifest of the whole sweep: exactly what one unsharded run produces.
    ///
    /// # Errors
    /// [`SweepError::Merge`] when a shard is missing.
    pub fn merge(self) -> Result<(SweepTable, Manifest), SweepError> {
        let n = self.count;
        let first = self.first;
        let tables = self.tables;
        let missing: Vec<String> = self
            .by_index
            .iter()
            .enumerate()
            .filter(|(_, d)| d.is_none())
            .map(|(i, _)| format!("{}/{n}", i + 1))
            .collect();
        if !missing.is_empty() {
            return Err(SweepError::Merge(format!(
                "incomplete set of shards: missing {} of {n}",
                missing.join(", ")
            )));
        }
        let mut merged = SweepTable {
            columns: first.columns.clone(),
            n_outputs: tables[0].n_outputs,
            criteria: tables[0].criteria,
            controllers: first.controllers.clone(),
            rows: tables.into_iter().flat_map(|t| t.rows).collect(),
        };
        merged.sort();
        let manifest = Manifest {
            shard: Shard::ALL.to_string(),
            rows: merged.rows.len(),
            ..first
        };
        Ok((merged, manifest))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_slices_partition_the_samples() {
        let mut all: Vec<usize> = (1..=3)
            .flat_map(|i| Shard { index: i, count: 3 }.samples(10))
            .collect();
        all.sort();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert_eq!(Shard { index: 2, count: 3 }.samples(10), vec![1, 4, 7]);
    }

    #[test]
    fn fnv_reference() {
        // FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c (reference test vector).
        assert_eq!(crate::io::fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(crate::io::fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    }
}
