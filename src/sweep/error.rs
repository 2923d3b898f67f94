//! The error of a sweep, a merge or a sweep directory.

use crate::config::ConfigError;
use crate::io::FileError;
use crate::io::OutputError;

/// Why a sweep (or a merge) could not produce its files. Failures of single samples are
/// not errors: they are recorded in the rows.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scenario has no `[sweep]` section or an invalid one.
    #[error("sweep configuration: {0}")]
    Config(#[from] ConfigError),
    /// A file could not be read or written, or a `sweep.csv` could not be parsed.
    #[error(transparent)]
    File(#[from] FileError),
    /// A table could not be written (e.g. a NaN or infinite value).
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Shard directories that do not form one complete sweep.
    #[error("merge: {0}")]
    Merge(String),
}
