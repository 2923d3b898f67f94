//! Output files: atomic writes, the number format and the CSV table writer shared by every
//! file the crate writes (`timeseries-*.csv`, `summary.csv`, `bode.csv`, `sweep.csv`,
//! `sweep-summary.csv`).
//!
//! - [`atomic`]: a file appears complete under its final name or not at all (temporary file
//!   in the same directory, `fsync`, rename).
//! - [`float`]: shortest round-trip formatting of `f64`, so a CSV round trip is exact.
//! - [`journal`]: a folder's files replaced in one step, even under `kill -9` (a journal of
//!   the renames, rolled forward by the next command).
//! - [`lock`]: one command at a time writes an output folder (an advisory lock).
//! - [`manifest`]: the files dss-nn wrote into a folder, and [`manifest::OutputFiles`], the
//!   one way a command writes them (staged, then committed through the journal).
//! - [`table`]: a CSV table built row by row that refuses a NaN or infinite value with an
//!   [`OutputError`] naming the file, the column and the row, before any file exists.
//!
//! This module is a leaf of the crate: it knows files and numbers, not DSS.

#[doc(hidden)]
pub mod atomic;
#[doc(hidden)]
pub mod float;
#[doc(hidden)]
pub mod journal;
#[doc(hidden)]
pub mod lock;
#[doc(hidden)]
pub mod manifest;
#[doc(hidden)]
pub mod table;

use std::io;
use std::path::PathBuf;

#[doc(hidden)]
/// FNV-1a 64-bit hash of `bytes`: the fingerprint of a sweep's inputs and of a run's
/// resolved scenario (not a cryptographic hash).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A file a command reads back or prepares (a sweep's `sweep.csv`, a run folder's
/// `summary.csv`, a sweep's partial folder) that failed: the path named, with the line for
/// bad content. The sweep and compare errors hold it ([`crate::sweep::SweepError::File`],
/// `CompareError::File`).
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// An I/O operation on `path` failed (the cause is the error's source).
    #[error("{}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: io::Error,
    },
    /// The file's content is not what it should be.
    #[error("{}, line {line}: {problem}", path.display())]
    Content {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: u64,
        /// What is wrong.
        problem: String,
    },
}

/// Failure while producing an output file. Messages name the file and the problem.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// An I/O operation on `path` failed (the cause is the error's source).
    #[error("writing {}", path.display())]
    Io {
        /// The final (target) path.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// Another command holds the folder's lock ([`lock`]): it is writing there now.
    #[error(
        "{}: another dss-nn command is writing this folder (it holds {}); wait for it to \
         finish or choose another output folder",
        dir.display(),
        dir.join(lock::LOCK_FILE).display()
    )]
    Busy {
        /// The output folder.
        dir: PathBuf,
    },
    /// A value to be written is NaN or infinite.
    #[error("{}: non-finite value {value} in column '{column}' at data row {row}", path.display())]
    NonFinite {
        /// The file (its final path, or its name for a table built in memory); it was not
        /// created.
        path: PathBuf,
        /// Header name of the column.
        column: String,
        /// Zero-based data row (the header is not counted).
        row: usize,
        /// The offending value.
        value: f64,
    },
    /// A time series was asked of a bounded trace of a longer run (its rows are four per
    /// bucket of samples, not the time series; stream the file while the run runs).
    #[error("{}: the trace keeps 4 rows per {decimation} samples (limits.trace_rows), not every sample", path.display())]
    Decimated {
        /// The file; it was not created.
        path: PathBuf,
        /// Samples per bucket.
        decimation: usize,
    },
    /// A row does not have one value per header column.
    #[error("{}: data row {row} has {got} values, header has {expected} columns", path.display())]
    RowLength {
        /// The file; it was not created.
        path: PathBuf,
        /// Zero-based data row.
        row: usize,
        /// Number of header columns.
        expected: usize,
        /// Number of values in the row.
        got: usize,
    },
}
