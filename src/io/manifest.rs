//! The manifest of an output folder (`manifest.txt`): the names of the files dss-nn wrote
//! there, so that a rerun into the same folder leaves no file of an earlier run behind and
//! never deletes a file that dss-nn did not write.
//!
//! Protocol of a command that writes the files `new` into `dir`:
//! 1. [`OutputFiles::begin`] reads the folder's manifest (`old`; none, or an unreadable one,
//!    is the empty list) and writes, before any output file, the manifest `old ∪ new`: if
//!    the command is interrupted, the manifest still names every file either run wrote;
//! 2. the command writes its files (each atomically, [`super::atomic`]);
//! 3. [`OutputFiles::finish`] writes the manifest `new` and only then removes the files of
//!    `old` that are not in `new` (stale files of the earlier run).
//!
//! A temporary file of a listed name left by a process that no longer runs (a command
//! killed while it wrote) is removed at [`OutputFiles::begin`].
//!
//! So an interrupted command leaves complete files only, the stale ones of the earlier run
//! are removed only once the new ones are in place, and nothing but a name listed in a
//! manifest is ever removed. A listed name is removed only when it is a plain file name
//! (no directory part, not `.`/`..`, not hidden) and a regular file or a symbolic link.
//!
//! The folder is locked ([`super::lock`]) from [`OutputFiles::begin`] to the end, so a
//! second command into the same folder is refused instead of interleaving its files.
//!
//! Format: UTF-8 text, `#` comment lines, then one file name per line.

use std::collections::BTreeSet;
use std::io;
use std::path::{Path, PathBuf};

use super::OutputError;
use super::atomic::write_atomic;
use super::lock::FolderLock;

/// The manifest's file name.
pub const MANIFEST: &str = "manifest.txt";

/// A file name that may be listed in, and removed through, a manifest.
pub fn is_plain_name(name: &str) -> bool {
    !name.is_empty()
        && name != MANIFEST
        && !name.starts_with('.')
        && !name.contains(['/', '\\', '\0', '\n', '\r'])
}

/// The names listed in `dir`'s manifest (empty when there is none or it cannot be read).
pub fn read_manifest(dir: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) else {
        return Vec::new();
    };
    text.lines()
        .map(str::trim)
        .filter(|l| !l.starts_with('#') && is_plain_name(l))
        .map(str::to_string)
        .collect()
}

/// Removes the temporary files `.<name>.tmp-<pid>-<n>` ([`super::atomic`]) of the listed
/// names (and of the manifest itself) that a process no longer running left behind (killed while it wrote, e.g. the
/// streamed time series of a long run): on Linux, `/proc/<pid>` tells whether it runs;
/// elsewhere nothing is removed. Best effort: errors are ignored.
fn remove_orphan_temporaries(dir: &Path, names: &BTreeSet<String>) {
    let proc = Path::new("/proc/self");
    if !proc.exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(file) = file.to_str() else { continue };
        let Some((name, pid)) = orphan_of(file) else {
            continue;
        };
        if (names.contains(name) || name == MANIFEST)
            && pid != std::process::id()
            && !Path::new(&format!("/proc/{pid}")).exists()
            && e.file_type().is_ok_and(|t| t.is_file())
        {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// `(name, pid)` of a temporary file name `.<name>.tmp-<pid>-<n>`.
fn orphan_of(file: &str) -> Option<(&str, u32)> {
    let rest = file.strip_prefix('.')?;
    let at = rest.rfind(".tmp-")?;
    let (name, tail) = (&rest[..at], &rest[at + 5..]);
    let (pid, n) = tail.split_once('-')?;
    n.parse::<u64>().ok()?;
    Some((name, pid.parse().ok()?))
}

fn manifest_text(names: &BTreeSet<String>, note: &str) -> String {
    let mut s = format!(
        "# The files dss-nn {} wrote into this folder ({note}). A rerun removes the listed\n\
         # files it no longer writes; files not listed here are never touched.\n",
        env!("CARGO_PKG_VERSION")
    );
    for n in names {
        s.push_str(n);
        s.push('\n');
    }
    s
}

/// Refuses a name that is not a plain file name ([`is_plain_name`]).
fn check_plain(dir: &Path, names: &BTreeSet<String>) -> Result<(), OutputError> {
    match names.iter().find(|n| !is_plain_name(n)) {
        Some(bad) => Err(OutputError::Io {
            path: dir.join(bad),
            source: io::Error::new(io::ErrorKind::InvalidInput, "not a plain file name"),
        }),
        None => Ok(()),
    }
}

/// The files a command is writing into a folder (see the module documentation).
#[derive(Debug)]
pub struct OutputFiles {
    dir: PathBuf,
    old: Vec<String>,
    new: BTreeSet<String>,
    /// `dir` did not exist before [`OutputFiles::begin`].
    created_dir: bool,
    /// `dir` had a manifest before.
    had_manifest: bool,
    /// The folder's lock, when [`OutputFiles::begin`] took it (released last).
    lock: Option<FolderLock>,
}

impl OutputFiles {
    /// Creates `dir` if needed, takes its lock ([`FolderLock`], held until
    /// [`finish`](Self::finish) or [`abandon`](Self::abandon)) and writes the manifest of the
    /// earlier files and of `new`.
    ///
    /// # Errors
    /// [`OutputError::Busy`] when another command is writing the folder;
    /// [`OutputError::Io`] naming the folder or the manifest; a name of `new` that is not a
    /// plain file name is an [`io::ErrorKind::InvalidInput`].
    pub fn begin(dir: &Path, new: impl IntoIterator<Item = String>) -> Result<Self, OutputError> {
        let lock = FolderLock::acquire(dir)?;
        let created_dir = lock.created_dir();
        Self::start(dir, new, created_dir, Some(lock))
    }

    /// As [`begin`](Self::begin) in a folder whose lock the caller holds (a command that
    /// writes other files there first, e.g. a sweep's finished samples).
    ///
    /// # Errors
    /// As [`begin`](Self::begin), the lock aside.
    pub fn begin_locked(
        lock: &FolderLock,
        new: impl IntoIterator<Item = String>,
    ) -> Result<Self, OutputError> {
        Self::start(lock.dir(), new, lock.created_dir(), None)
    }

    fn start(
        dir: &Path,
        new: impl IntoIterator<Item = String>,
        created_dir: bool,
        lock: Option<FolderLock>,
    ) -> Result<Self, OutputError> {
        let had_manifest = dir.join(MANIFEST).is_file();
        let new: BTreeSet<String> = new.into_iter().collect();
        check_plain(dir, &new)?;
        let files = Self {
            dir: dir.to_path_buf(),
            old: read_manifest(dir),
            new,
            created_dir,
            had_manifest,
            lock,
        };
        remove_orphan_temporaries(dir, &files.union());
        files.write_in_progress()?;
        Ok(files)
    }

    /// Adds `names` to the files of this run (known only once it ran, e.g. its figures)
    /// and rewrites the in-progress manifest, before any of them is written.
    ///
    /// # Errors
    /// As [`begin`](Self::begin); a refused name is not added.
    pub fn add(&mut self, names: impl IntoIterator<Item = String>) -> Result<(), OutputError> {
        let names: BTreeSet<String> = names
            .into_iter()
            .filter(|n| !self.new.contains(n))
            .collect();
        if names.is_empty() {
            return Ok(());
        }
        check_plain(&self.dir, &names)?;
        self.new.extend(names);
        self.write_in_progress()
    }

    /// The earlier run's files and this run's.
    fn union(&self) -> BTreeSet<String> {
        self.old.iter().chain(&self.new).cloned().collect()
    }

    /// The manifest of a run in progress: [`union`](Self::union).
    fn write_in_progress(&self) -> Result<(), OutputError> {
        let path = self.dir.join(MANIFEST);
        let text = manifest_text(
            &self.union(),
            "a run in progress: the earlier run's and this run's files",
        );
        write_atomic(&path, text.as_bytes()).map_err(|source| OutputError::Io { path, source })
    }

    /// Gives up before any new file was written (a run that failed or was interrupted):
    /// the folder is left as it was, its earlier manifest back in place, or no manifest and
    /// no folder when [`begin`](Self::begin) made them. Best effort: errors are ignored.
    pub fn abandon(self) {
        let path = self.dir.join(MANIFEST);
        if self.had_manifest {
            let old: BTreeSet<String> = self.old.iter().cloned().collect();
            let _ = write_atomic(
                &path,
                manifest_text(&old, "the last complete run").as_bytes(),
            );
        } else {
            let _ = std::fs::remove_file(&path);
            // the lock file goes with the lock (when this command made it)
            drop(self.lock);
            if self.created_dir {
                // only when empty: remove_dir refuses a folder with anything in it
                let _ = std::fs::remove_dir(&self.dir);
            }
        }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes the manifest of the new files, then removes the earlier run's files that this
    /// run did not write. Returns the names removed.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the manifest or a file that could not be removed.
    pub fn finish(self) -> Result<Vec<String>, OutputError> {
        let path = self.dir.join(MANIFEST);
        write_atomic(
            &path,
            manifest_text(&self.new, "the last complete run").as_bytes(),
        )
        .map_err(|source| OutputError::Io { path, source })?;
        let mut removed = Vec::new();
        for name in self.old.iter().filter(|n| !self.new.contains(*n)) {
            let p = self.dir.join(name);
            let Ok(meta) = std::fs::symlink_metadata(&p) else {
                continue; // already gone
            };
            if !(meta.is_file() || meta.file_type().is_symlink()) {
                continue; // a directory of that name is not ours
            }
            std::fs::remove_file(&p).map_err(|source| OutputError::Io {
                path: p.clone(),
                source,
            })?;
            removed.push(name.clone());
        }
        Ok(removed)
    }
}
