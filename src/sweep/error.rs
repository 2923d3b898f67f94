//! The error of a sweep, a merge or a sweep directory.

use std::path::PathBuf;

use crate::config::ConfigError;
use crate::io::OutputError;

/// Why a sweep (or a merge) could not produce its files. Failures of single samples are
/// not errors: they are recorded in the rows.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scenario has no `[sweep]` section or an invalid one.
    #[error("sweep configuration: {0}")]
    Config(#[from] ConfigError),
    /// A file could not be read or written (the cause is the error's source).
    #[error("{}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// A `sweep.csv` could not be parsed.
    #[error("{}, line {line}: {problem}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: u64,
        /// What is wrong.
        problem: String,
    },
    /// A table could not be written (e.g. a NaN or infinite value).
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Shard directories that do not form one complete sweep.
    #[error("merge: {0}")]
    Merge(String),
}
