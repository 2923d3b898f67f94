//! `dss-nn merge`: the output folders of a sweep's shards into the files of the whole
//! sweep (identical to an unsharded run), through the one write path ([`super::write`]).
//! Each shard folder is settled before it is read ([`dss_nn::sweep::merge_dirs`]).

use std::path::{Path, PathBuf};

use anyhow::Result;

use dss_nn::sweep::merge_dirs;

use super::sweep::{print_summary, stage_sweep_dir};
use super::write::Outputs;

/// Merges the shard folders `dirs` into `out`.
pub fn cmd_merge(dirs: &[PathBuf], out: &Path, quiet: bool) -> Result<()> {
    let (table, manifest) = merge_dirs(dirs)?;
    let mut files = Outputs::open(out)?;
    stage_sweep_dir(&mut files, &table, &manifest, None, "merge")?;
    files.commit()?;
    if !quiet {
        println!(
            "merged {} shards of scenario {}",
            dirs.len(),
            manifest.scenario
        );
        print_summary(out, &table);
    }
    Ok(())
}
