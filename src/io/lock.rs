//! One writer per output folder: an advisory lock on `<dir>/.dss-nn.lock` held by the
//! command that writes the folder, so that two commands writing into the same folder at
//! once never interleave their files or manifests; the second is refused at once with
//! [`OutputError::Busy`] naming the folder.
//!
//! Protocol of [`FolderLock::acquire`]:
//! 1. create `dir` if needed (remembering whether this command made it);
//! 2. open (creating if needed) `dir/.dss-nn.lock` and take its exclusive lock without
//!    waiting (`flock(2)`, [`std::fs::File::try_lock`]); a lock held elsewhere is
//!    [`OutputError::Busy`];
//! 3. check that the path still names the file that was locked (same device and inode):
//!    a holder removes the lock file before it releases the lock, so a command that opened
//!    the file just before its removal locks a file no one else can see, and starts over;
//! 4. finish what a command killed while it wrote the folder left there
//!    ([`super::journal`]: its commit rolled forward or dropped, its temporaries removed),
//!    so the folder is a complete state before this command reads or writes it.
//!
//! The lock is released when the [`FolderLock`] is dropped (or the process ends, even by
//! `kill -9`: the kernel drops `flock` locks with the file). Before that, the lock file is
//! removed when this command created it, and the folder when this command created it and
//! it is then empty: a command that gave up leaves the folder as it was.
//!
//! A lock file left by a killed command (`kill -9` runs no clean-up) stays: it is an
//! unlocked, empty hidden file that the next command opens and locks again (it is not
//! removed by that command either, since that command did not make it). Its presence means
//! nothing; only a held `flock` does. A hidden name is never listed in, nor removed
//! through, a manifest ([`super::manifest`]).

use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

use super::OutputError;

/// The lock file's name inside an output folder.
pub const LOCK_FILE: &str = ".dss-nn.lock";

/// Attempts before giving up on a lock file that keeps being replaced under us.
const ATTEMPTS: usize = 64;

/// The exclusive right to write an output folder (see the module documentation).
#[derive(Debug)]
pub struct FolderLock {
    dir: PathBuf,
    /// The locked file; the lock goes with it.
    file: Option<File>,
    /// This command created the lock file.
    created_file: bool,
    /// This command created the folder.
    created_dir: bool,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Whether `path` still names the open `file` (Unix: same device and inode).
#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, path: &Path) -> bool {
    path.is_file()
}

impl FolderLock {
    /// Creates `dir` if needed, takes its lock and completes or drops what a killed command
    /// left there ([`super::journal`]).
    ///
    /// # Errors
    /// [`OutputError::Busy`] when another command holds the lock; [`OutputError::Io`]
    /// naming the folder, the lock file or a file of the roll-forward.
    pub fn acquire(dir: &Path) -> Result<Self, OutputError> {
        let created_dir = !dir.exists();
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        let path = dir.join(LOCK_FILE);
        for _ in 0..ATTEMPTS {
            let created_file = !path.exists();
            let file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io_err(&path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    return Err(OutputError::Busy {
                        dir: dir.to_path_buf(),
                    });
                }
                Err(TryLockError::Error(e)) => return Err(io_err(&path)(e)),
            }
            if same_file(&file, &path) {
                let lock = Self {
                    dir: dir.to_path_buf(),
                    file: Some(file),
                    created_file,
                    created_dir,
                };
                // what a command killed while it wrote here left: its commit completed or
                // dropped, its temporaries removed, before this one reads anything
                super::journal::recover(dir)?;
                return Ok(lock);
            }
            // the holder removed it between our open and our lock: start over
        }
        Err(OutputError::Busy {
            dir: dir.to_path_buf(),
        })
    }

    /// The locked folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The folder did not exist before [`acquire`](Self::acquire).
    pub fn created_dir(&self) -> bool {
        self.created_dir
    }

    /// Removes the lock file if this command created it, still holding the lock (for a
    /// command about to end without unwinding, e.g. `std::process::exit`). Best effort.
    pub fn remove_file(&self) {
        if self.created_file && self.file.is_some() {
            let _ = std::fs::remove_file(self.dir.join(LOCK_FILE));
        }
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // remove before unlocking: see step 3 of the protocol
        self.remove_file();
        drop(self.file.take());
        if self.created_dir {
            // only when empty: remove_dir refuses a folder with anything in it
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}
