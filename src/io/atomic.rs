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
//! The bytes may go through a wrapper of the temporary file ([`SinkFactory`],
//! [`AtomicWriter::create_with`]): the hook by which tests inject a failing device, e.g.
//! [`full_disk_after`], a disk that fills up after `n` bytes (`ENOSPC`).

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Makes the writer an [`AtomicWriter`] writes its bytes through from its temporary file
/// (a test hook: a failing device). The wrapper must write to that file; the writer syncs
/// the file itself on [`AtomicWriter::commit`].
pub type SinkFactory = Arc<dyn Fn(File) -> Box<dyn Write + Send> + Send + Sync>;

/// A disk that is full after `n` bytes of each file: the write that would pass `n` writes
/// what fits and the next one fails with `ENOSPC` (`No space left on device`), as a real
/// full file system does.
pub fn full_disk_after(n: u64) -> SinkFactory {
    Arc::new(move |file| Box::new(FullDisk { file, left: n }))
}

struct FullDisk {
    file: File,
    left: u64,
}

impl Write for FullDisk {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        if self.left == 0 && !data.is_empty() {
            return Err(io::Error::from_raw_os_error(28)); // ENOSPC
        }
        let fits = data
            .len()
            .min(usize::try_from(self.left).unwrap_or(usize::MAX));
        let n = self.file.write(&data[..fits])?;
        self.left -= n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

/// What the buffer writes to: the temporary file, or a wrapper of it.
enum Sink {
    File(File),
    Wrapped(Box<dyn Write + Send>),
}

impl Write for Sink {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        match self {
            Sink::File(f) => f.write(data),
            Sink::Wrapped(w) => w.write(data),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::File(f) => f.flush(),
            Sink::Wrapped(w) => w.flush(),
        }
    }
}

/// Streaming writer to a temporary file that becomes `path` only on [`commit`](Self::commit).
///
/// Dropping it uncommitted removes the temporary file, leaving any previous `path`
/// untouched. Writes are buffered.
pub struct AtomicWriter {
    inner: Option<BufWriter<Sink>>,
    /// The temporary file, to sync, when the bytes go through a wrapper.
    wrapped_file: Option<File>,
    tmp: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl std::fmt::Debug for AtomicWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AtomicWriter")
            .field("tmp", &self.tmp)
            .field("target", &self.target)
            .field("wrapped", &self.wrapped_file.is_some())
            .field("committed", &self.committed)
            .finish()
    }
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
        Self::create_with(path, None)
    }

    /// As [`create`](Self::create), the bytes written through `sink`'s wrapper of the
    /// temporary file when given.
    ///
    /// # Errors
    /// As [`create`](Self::create); the temporary file's handle cannot be duplicated.
    pub fn create_with(path: &Path, sink: Option<&SinkFactory>) -> io::Result<Self> {
        let (dir, name) = split_target(path)?;
        let pid = std::process::id();
        loop {
            let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
            let tmp = dir.join(format!(".{name}.tmp-{pid}-{n}"));
            match OpenOptions::new().write(true).create_new(true).open(&tmp) {
                Ok(file) => {
                    let (sink, wrapped_file) = match sink {
                        None => (Sink::File(file), None),
                        Some(make) => match file.try_clone() {
                            Ok(sync) => (Sink::Wrapped(make(file)), Some(sync)),
                            Err(e) => {
                                let _ = fs::remove_file(&tmp);
                                return Err(e);
                            }
                        },
                    };
                    return Ok(Self {
                        inner: Some(BufWriter::new(sink)),
                        wrapped_file,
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
        match buf.into_inner().map_err(|e| e.into_error())? {
            Sink::File(file) => file.sync_all()?,
            Sink::Wrapped(mut w) => {
                w.flush()?;
                drop(w);
                if let Some(file) = self.wrapped_file.take() {
                    file.sync_all()?;
                }
            }
        }
        fs::rename(&self.tmp, &self.target)?;
        self.committed = true;
        #[cfg(unix)]
        {
            let (dir, _) = split_target(&self.target)?;
            File::open(dir)?.sync_all()?;
        }
        Ok(())
    }

    /// Writes the buffered bytes, `fsync`s the temporary file and hands it over without
    /// renaming it: the returned path is the complete file under its temporary name, which
    /// the caller now owns (it renames or removes it; dropping the writer no longer does).
    /// This is how a folder's files are staged for one journalled commit
    /// ([`super::manifest::OutputFiles`]).
    ///
    /// # Errors
    /// A failing write (e.g. a full disk) or sync; the temporary file is then removed.
    pub fn into_temp(mut self) -> io::Result<PathBuf> {
        self.sync()?;
        drop(self.inner.take());
        drop(self.wrapped_file.take());
        self.committed = true;
        Ok(std::mem::take(&mut self.tmp))
    }

    /// Writes the buffered bytes and `fsync`s the temporary file, not yet renamed: after
    /// it, [`commit`](Self::commit) needs no more room on the disk.
    ///
    /// # Errors
    /// A failing write (e.g. a full disk) or sync; the target is untouched.
    pub fn sync(&mut self) -> io::Result<()> {
        let buf = self.buf()?;
        buf.flush()?;
        match buf.get_ref() {
            Sink::File(f) => f.sync_all(),
            Sink::Wrapped(_) => match &self.wrapped_file {
                Some(f) => f.sync_all(),
                None => Ok(()),
            },
        }
    }

    fn buf(&mut self) -> io::Result<&mut BufWriter<Sink>> {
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
            drop(self.wrapped_file.take());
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
