//! Atomic output files: a file with the final name is either the complete new content or
//! absent / the previous content, never half written.
//!
//! Protocol (POSIX `rename(2)` replaces the target atomically within one file system):
//! 1. create a temporary file in the target's directory, named
//!    `.<file name>.tmp-<pid>-<counter>` (`create_new`, so it never clobbers anything);
//! 2. write, flush and `fsync` it;
//! 3. rename it over the target, then (Unix) `fsync` the directory so the rename is durable.
//!
//! On any error, and when an [`AtomicWriter`] is dropped without [`AtomicWriter::commit`]
//! (e.g. an interrupted run unwinding), the temporary file is removed.
//!
//! CSV numbers ([`write_csv_atomic`], [`format_f64`]) are written as the shortest decimal
//! string that parses back to the identical `f64` (Rust's `Display`/`LowerExp`), so a CSV
//! round trip is exact. Non-finite values are refused with an error naming the column and
//! row, before the final file exists.

use std::fmt::Write as _;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Failure while writing an output file. Messages name the file and the problem.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// An I/O operation on `path` failed.
    #[error("writing {}: {source}", path.display())]
    Io {
        /// The final (target) path.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// A value to be written is NaN or infinite.
    #[error("{}: non-finite value {value} in column '{column}' at data row {row}", path.display())]
    NonFinite {
        /// The final (target) path; the file was not created.
        path: PathBuf,
        /// Header name of the column.
        column: String,
        /// Zero-based data row (the header is not counted).
        row: usize,
        /// The offending value.
        value: f64,
    },
    /// A row does not have one value per header column.
    #[error("{}: data row {row} has {got} values, header has {expected} columns", path.display())]
    RowLength {
        /// The final (target) path; the file was not created.
        path: PathBuf,
        /// Zero-based data row.
        row: usize,
        /// Number of header columns.
        expected: usize,
        /// Number of values in the row.
        got: usize,
    },
}

/// Streaming writer to a temporary file that becomes `path` only on [`commit`](Self::commit).
///
/// Dropping it uncommitted removes the temporary file, leaving any previous `path`
/// untouched. Writes are buffered.
#[derive(Debug)]
pub struct AtomicWriter {
    inner: Option<BufWriter<File>>,
    tmp: PathBuf,
    target: PathBuf,
    committed: bool,
}

fn split_target(path: &Path) -> io::Result<(PathBuf, String)> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} has no file name", path.display()),
        )
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, name.to_string_lossy().into_owned()))
}

impl AtomicWriter {
    /// Creates the temporary file `.<name>.tmp-<pid>-<counter>` next to `path`.
    ///
    /// # Errors
    /// `path` without a file name, or the directory is missing / not writable.
    pub fn create(path: &Path) -> io::Result<Self> {
        let (dir, name) = split_target(path)?;
        let pid = std::process::id();
        loop {
            let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
            let tmp = dir.join(format!(".{name}.tmp-{pid}-{n}"));
            match OpenOptions::new().write(true).create_new(true).open(&tmp) {
                Ok(file) => {
                    return Ok(Self {
                        inner: Some(BufWriter::new(file)),
                        tmp,
                        target: path.to_path_buf(),
                        committed: false,
                    });
                }
                // a stale temp file of an earlier process with the same pid: next counter
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
    }

    /// The final path this writer commits to.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The temporary file currently being written.
    pub fn temp_path(&self) -> &Path {
        &self.tmp
    }

    /// Flushes, `fsync`s and renames the temporary file over the target.
    ///
    /// # Errors
    /// Any failing step; the temporary file is then removed and the target untouched
    /// (except for a failing directory `fsync` after the rename, when the new file is in
    /// place but its durability is not guaranteed).
    pub fn commit(mut self) -> io::Result<()> {
        let buf = self
            .inner
            .take()
            .ok_or_else(|| io::Error::other("atomic writer already finished"))?;
        let file = buf.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&self.tmp, &self.target)?;
        self.committed = true;
        #[cfg(unix)]
        {
            let (dir, _) = split_target(&self.target)?;
            File::open(dir)?.sync_all()?;
        }
        Ok(())
    }

    fn buf(&mut self) -> io::Result<&mut BufWriter<File>> {
        self.inner
            .as_mut()
            .ok_or_else(|| io::Error::other("atomic writer already finished"))
    }
}

impl Write for AtomicWriter {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        self.buf()?.write(data)
    }

    fn write_all(&mut self, data: &[u8]) -> io::Result<()> {
        self.buf()?.write_all(data)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.buf()?.flush()
    }
}

impl Drop for AtomicWriter {
    fn drop(&mut self) {
        if !self.committed {
            // close before removing (needed on Windows); errors cannot be reported here
            drop(self.inner.take());
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` atomically (temporary file, `fsync`, rename).
///
/// # Errors
/// As [`AtomicWriter::create`] and [`AtomicWriter::commit`]; on error no temporary file
/// is left behind and a previous `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut w = AtomicWriter::create(path)?;
    w.write_all(bytes)?;
    w.commit()
}

/// Appends the shortest decimal form of `x` that parses back to exactly `x`.
///
/// Plain notation (`Display`) for `x = 0` and `1e-5 <= |x| < 1e16`, scientific (`LowerExp`,
/// e.g. `1.5e-300`) otherwise, which keeps very small and very large numbers short. Both
/// forms are shortest round-trip and are read by Rust, numpy, pandas and spreadsheets.
/// Non-finite values are written as `NaN`/`inf`; [`write_csv_atomic`] refuses them first.
pub fn format_f64(x: f64, out: &mut String) {
    let a = x.abs();
    // writing into a String cannot fail
    let _ = if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

/// Writes a CSV file atomically: one header line, then one line per row of `f64` values.
///
/// Rows are streamed (nothing is collected in memory) through the `csv` crate into an
/// [`AtomicWriter`]; numbers are formatted by [`format_f64`] (exact round trip).
///
/// # Errors
/// [`OutputError::NonFinite`] naming the column and data row of a NaN/infinite value,
/// [`OutputError::RowLength`] for a row with the wrong number of values,
/// [`OutputError::Io`] for file-system failures. In every error case the target is not
/// created (or keeps its previous content) and no temporary file remains.
pub fn write_csv_atomic<I, R>(path: &Path, header: &[&str], rows: I) -> Result<(), OutputError>
where
    I: IntoIterator<Item = R>,
    R: AsRef<[f64]>,
{
    let io_err = |source: io::Error| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let csv_err = |e: csv::Error| io_err(io::Error::other(e));
    let writer = AtomicWriter::create(path).map_err(io_err)?;
    let mut csv = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(writer);
    csv.write_record(header).map_err(csv_err)?;
    let mut field = String::with_capacity(32);
    for (row, values) in rows.into_iter().enumerate() {
        let values = values.as_ref();
        if values.len() != header.len() {
            return Err(OutputError::RowLength {
                path: path.to_path_buf(),
                row,
                expected: header.len(),
                got: values.len(),
            });
        }
        for (col, &v) in values.iter().enumerate() {
            if !v.is_finite() {
                return Err(OutputError::NonFinite {
                    path: path.to_path_buf(),
                    column: header[col].to_string(),
                    row,
                    value: v,
                });
            }
            field.clear();
            format_f64(v, &mut field);
            csv.write_field(field.as_bytes()).map_err(csv_err)?;
        }
        csv.write_record(None::<&[u8]>).map_err(csv_err)?;
    }
    let writer = csv
        .into_inner()
        .map_err(|e| io_err(io::Error::other(e.to_string())))?;
    writer.commit().map_err(io_err)
}
