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

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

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
