//! The one write path of every subcommand (`run`, `design`, `sweep`, `merge`, `compare`):
//!
//! 1. [`check_room`]: the estimated output against `limits.disk_mb` and the free space of
//!    the folder's file system, before anything runs (`run`, `sweep`);
//! 2. [`Outputs::open`] (or [`Outputs::open_locked`] in a folder the command already
//!    locked): the folder's lock, which first completes or drops what a killed command left
//!    there ([`dss_nn::io::journal`]), and the staging journal;
//! 3. [`Outputs::put`] and [`Outputs::stage`] (a file streamed into the folder while the
//!    command runs, through [`Outputs::sink`]): every file complete and synced under a temporary name,
//!    nothing of the folder changed yet; Ctrl-C between two files, or an error, gives up
//!    and leaves the folder as it was;
//! 4. [`Outputs::commit`]: the folder's manifest, the commit journal, the renames, the
//!    removal of the earlier run's files that this one did not write
//!    ([`dss_nn::io::manifest::OutputFiles`]).
//!
//! So a folder is always one command's complete output, the earlier or the new one, even
//! when the command is killed (`kill -9`) at any point.
//!
//! Two test hooks read the environment: `DSS_NN_FAULT_DISK_FULL_AFTER=<bytes>` (the
//! streamed files go to a disk that fills up after that many bytes of each,
//! [`dss_nn::io::atomic::full_disk_after`], `ENOSPC`) and `DSS_NN_FAULT_COMMIT_PAUSE_MS=<ms>`
//! (a pause after each rename of the commit, so that a test's `kill -9` lands in the middle
//! of the renames).

use std::path::Path;

use anyhow::{Context, Result, bail};

use dss_nn::io::atomic::{AtomicWriter, SinkFactory};
use dss_nn::io::lock::FolderLock;
use dss_nn::io::manifest::OutputFiles;
use dss_nn::scenario::Scenario;
use dss_nn::scenario::limits::Estimate;

/// The files a command is writing into its output folder (see the module documentation).
/// Dropped before [`commit`](Self::commit), it leaves the folder as it was.
pub struct Outputs {
    files: OutputFiles,
    sink: Option<SinkFactory>,
}

impl Outputs {
    /// Takes the lock of `dir` (made if needed) and starts its commit.
    ///
    /// # Errors
    /// Another command writing the folder; a folder that cannot be made or written.
    pub fn open(dir: &Path) -> Result<Self> {
        Self::with(OutputFiles::begin(dir)?)
    }

    /// Starts the commit of the folder whose lock the command holds (a sweep, which keeps
    /// its finished samples there first).
    ///
    /// # Errors
    /// A folder that cannot be written.
    pub fn open_locked(lock: &FolderLock) -> Result<Self> {
        Self::with(OutputFiles::begin_locked(lock)?)
    }

    fn with(files: OutputFiles) -> Result<Self> {
        Ok(Self {
            files,
            sink: fault_sink()?,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        self.files.dir()
    }

    /// The commit, for the library's writers of several files (a sweep directory).
    pub fn files(&mut self) -> &mut OutputFiles {
        &mut self.files
    }

    /// The sink of a streamed file (the disk-full test hook, when set).
    pub fn sink(&self) -> Option<&SinkFactory> {
        self.sink.as_ref()
    }

    /// Gives up on Ctrl-C, saying that the folder was not touched.
    fn check_interrupt(&self) -> Result<()> {
        if super::interrupt::requested() {
            bail!(
                "interrupted: nothing was written to {} (the folder is as it was)",
                self.dir().display()
            );
        }
        Ok(())
    }

    /// Stages the file `name` with `bytes`.
    ///
    /// # Errors
    /// Ctrl-C; the file cannot be written (named, with the cause).
    pub fn put(&mut self, name: &str, bytes: impl AsRef<[u8]>) -> Result<()> {
        self.check_interrupt()?;
        self.files.put(name, bytes.as_ref())?;
        Ok(())
    }

    /// Stages the complete file of `writer` (flushed and synced; a full disk fails here).
    ///
    /// # Errors
    /// Ctrl-C; a failing write or sync.
    pub fn stage(&mut self, writer: AtomicWriter) -> Result<()> {
        self.check_interrupt()?;
        self.files.stage(writer)?;
        Ok(())
    }

    /// Commits the staged files as the folder's new state (see the module documentation).
    ///
    /// # Errors
    /// Ctrl-C before the commit began (nothing changed); a rename or removal that fails
    /// (the next command into the folder completes the commit).
    pub fn commit(self) -> Result<()> {
        self.check_interrupt()?;
        let pause = commit_pause()?;
        self.files.commit_with(|_| {
            if let Some(p) = pause {
                std::thread::sleep(p);
            }
        })?;
        Ok(())
    }
}

/// A test hook's value from the environment: `None` when unset.
fn hook(var: &str) -> Result<Option<u64>> {
    let Some(v) = std::env::var_os(var) else {
        return Ok(None);
    };
    let n = v
        .to_str()
        .and_then(|v| v.trim().parse().ok())
        .with_context(|| format!("{var}={v:?}: expected a whole number"))?;
    Ok(Some(n))
}

/// `DSS_NN_FAULT_DISK_FULL_AFTER=<bytes>`: a disk that fills up after that many bytes of
/// each streamed file.
fn fault_sink() -> Result<Option<SinkFactory>> {
    Ok(hook("DSS_NN_FAULT_DISK_FULL_AFTER")?.map(dss_nn::io::atomic::full_disk_after))
}

/// `DSS_NN_FAULT_COMMIT_PAUSE_MS=<ms>`: a pause after each rename of a commit.
fn commit_pause() -> Result<Option<std::time::Duration>> {
    Ok(hook("DSS_NN_FAULT_COMMIT_PAUSE_MS")?.map(std::time::Duration::from_millis))
}

/// Refuses an output beyond `limits.disk_mb` or the free space of `dir`'s file system (its
/// nearest existing ancestor when it does not exist yet), and prints the estimated wall
/// time of a command predicted to take more than a minute (stderr, one line).
///
/// # Errors
/// The estimate beyond a limit, naming the scenario file `path`.
pub fn check_room(estimate: &Estimate, sc: &Scenario, path: &Path, dir: &Path) -> Result<()> {
    let free = available_bytes(dir);
    estimate
        .check_disk(&sc.limits, free.map(|b| (b, dir)))
        .with_context(|| format!("{}", path.display()))?;
    if let Some(note) = estimate.wall_note() {
        eprintln!("note: {}: {note}", path.display());
    }
    Ok(())
}

/// Bytes available to an unprivileged user on the file system of `dir`, or of its nearest
/// existing ancestor when it does not exist yet (`statvfs`); `None` where that cannot be
/// told (not Unix, no ancestor, a failed call).
fn available_bytes(dir: &Path) -> Option<f64> {
    let abs = std::path::absolute(dir).ok()?;
    let existing = abs.ancestors().find(|p| p.exists())?;
    statvfs_available(existing)
}

#[cfg(unix)]
fn statvfs_available(path: &Path) -> Option<f64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes()).ok()?;
    let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `c` is a NUL-terminated path, `st` a buffer of the struct statvfs fills.
    let rc = unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) };
    if rc != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it initialized `st`.
    let st = unsafe { st.assume_init() };
    Some(st.f_bavail as f64 * st.f_frsize as f64)
}

#[cfg(not(unix))]
fn statvfs_available(_: &Path) -> Option<f64> {
    None
}
