//! The manifest of an output folder (`manifest.txt`) and the one way files are written
//! into a folder ([`OutputFiles`]): the names of the files dss-nn wrote there, so that a
//! rerun into the same folder leaves no file of an earlier run behind and never deletes a
//! file that dss-nn did not write, and a commit that replaces the folder's files in one
//! step.
//!
//! Protocol of a command that writes the files `new` into `dir` (the journal's steps,
//! [`super::journal`]):
//! 1. [`OutputFiles::begin`] takes the folder's lock ([`super::lock`]; it rolls a killed
//!    command's commit forward, [`super::journal`]), reads the folder's manifest (`old`;
//!    none, or an unreadable one, is the empty list) and writes the staging journal;
//! 2. the command stages its files, each complete and `fsync`ed under a temporary name
//!    ([`OutputFiles::put`], [`OutputFiles::create`] and [`OutputFiles::stage`] for a file
//!    streamed while the command runs); no file of the folder has changed yet;
//! 3. [`OutputFiles::commit`] stages the manifest `new`, writes the commit journal (every
//!    rename, and the files of `old` not in `new`), renames every file into place, removes
//!    the stale ones and then the journal.
//!
//! So the folder is the earlier run's or the new one's, whole: a command that fails, is
//! interrupted or is dropped before its commit leaves the folder as it was (its
//! temporaries removed); one killed during its commit is completed by the next command
//! into the folder. Nothing but a name listed in a manifest is ever removed, and a listed
//! name only when it is a plain file name (no directory part, not `.`/`..`, not hidden) and
//! a regular file or a symbolic link.
//!
//! Format: UTF-8 text, `#` comment lines, then one file name per line.

use std::collections::BTreeSet;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use super::OutputError;
use super::atomic::{AtomicWriter, SinkFactory};
use super::journal;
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
fn check_plain(dir: &Path, name: &str) -> Result<(), OutputError> {
    if is_plain_name(name) {
        return Ok(());
    }
    Err(OutputError::Io {
        path: dir.join(name),
        source: io::Error::new(io::ErrorKind::InvalidInput, "not a plain file name"),
    })
}

/// The files a command is writing into a folder (see the module documentation). Dropped
/// before [`commit`](Self::commit) (an error, an interruption), it removes its temporaries
/// and its journal: the folder is left as it was.
#[derive(Debug)]
pub struct OutputFiles {
    dir: PathBuf,
    old: Vec<String>,
    /// Final name and temporary file name of every staged file, in the order staged.
    staged: Vec<(String, String)>,
    /// The folder's lock, when [`OutputFiles::begin`] took it (released last).
    lock: Option<FolderLock>,
    /// The commit journal is written: the temporaries are the journal's now.
    committed: bool,
}

impl OutputFiles {
    /// Creates `dir` if needed, takes its lock ([`FolderLock`], held until this value is
    /// committed or dropped) and writes the staging journal.
    ///
    /// # Errors
    /// [`OutputError::Busy`] when another command is writing the folder;
    /// [`OutputError::Io`] naming the folder or the journal.
    pub fn begin(dir: &Path) -> Result<Self, OutputError> {
        let lock = FolderLock::acquire(dir)?;
        Self::start(dir, Some(lock))
    }

    /// As [`begin`](Self::begin) in a folder whose lock the caller holds (a command that
    /// writes other files there first, e.g. a sweep's finished samples).
    ///
    /// # Errors
    /// As [`begin`](Self::begin), the lock aside.
    pub fn begin_locked(lock: &FolderLock) -> Result<Self, OutputError> {
        Self::start(lock.dir(), None)
    }

    fn start(dir: &Path, lock: Option<FolderLock>) -> Result<Self, OutputError> {
        journal::write_staging(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            old: read_manifest(dir),
            staged: Vec::new(),
            lock,
            committed: false,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The names staged so far, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.staged.iter().map(|(n, _)| n.as_str())
    }

    /// A writer of the folder's file `name`, to be handed to [`stage`](Self::stage) once
    /// complete (a file streamed while the command runs); with `sink`, its bytes go
    /// through that wrapper ([`super::atomic::full_disk_after`] in tests).
    ///
    /// # Errors
    /// `name` not a plain file name ([`std::io::ErrorKind::InvalidInput`]); the temporary
    /// file cannot be created.
    pub fn create(
        &self,
        name: &str,
        sink: Option<&SinkFactory>,
    ) -> Result<AtomicWriter, OutputError> {
        let path = self.dir.join(name);
        check_plain(&self.dir, name)?;
        AtomicWriter::create_with(&path, sink).map_err(|source| OutputError::Io { path, source })
    }

    /// Stages the complete file of `writer` (its target a plain name in this folder):
    /// flushed and `fsync`ed under its temporary name, renamed at [`commit`](Self::commit).
    /// A name staged twice keeps the later file.
    ///
    /// # Errors
    /// A target outside the folder or not a plain name
    /// ([`std::io::ErrorKind::InvalidInput`]); a failing write or sync (e.g. a full disk).
    pub fn stage(&mut self, writer: AtomicWriter) -> Result<(), OutputError> {
        let target = writer.target().to_path_buf();
        let name = match (target.parent(), target.file_name().and_then(|n| n.to_str())) {
            (Some(parent), Some(name)) if parent == self.dir => name.to_string(),
            _ => {
                return Err(OutputError::Io {
                    path: target,
                    source: io::Error::new(
                        io::ErrorKind::InvalidInput,
                        "not a file of the folder being written",
                    ),
                });
            }
        };
        check_plain(&self.dir, &name)?;
        let tmp = writer.into_temp().map_err(|source| OutputError::Io {
            path: target.clone(),
            source,
        })?;
        let tmp = tmp
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some(at) = self.staged.iter().position(|(n, _)| *n == name) {
            let (_, earlier) = self.staged.remove(at);
            let _ = std::fs::remove_file(self.dir.join(earlier));
        }
        self.staged.push((name, tmp));
        Ok(())
    }

    /// Stages the file `name` with the content `bytes` (see [`stage`](Self::stage)).
    ///
    /// # Errors
    /// As [`create`](Self::create) and [`stage`](Self::stage).
    pub fn put(&mut self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let mut w = self.create(name, None)?;
        w.write_all(bytes).map_err(|source| OutputError::Io {
            path: self.dir.join(name),
            source,
        })?;
        self.stage(w)
    }

    /// Commits the staged files as the folder's new state: the manifest of the staged
    /// names, the commit journal, the renames, the removal of the earlier run's files that
    /// this run did not write, and of the journal. Returns the names removed.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the manifest, the journal or a file that could not be
    /// renamed or removed. Before the commit journal is written the folder is left as it
    /// was; after, the next command into the folder completes the commit.
    pub fn commit(self) -> Result<Vec<String>, OutputError> {
        self.commit_with(|_| {})
    }

    /// As [`commit`](Self::commit), calling `after_rename` with each final name once it is
    /// in place (the manifest last; a test hook that slows the renames down).
    ///
    /// # Errors
    /// As [`commit`](Self::commit).
    pub fn commit_with(
        mut self,
        mut after_rename: impl FnMut(&str),
    ) -> Result<Vec<String>, OutputError> {
        let new: BTreeSet<String> = self.names().map(str::to_string).collect();
        let path = self.dir.join(MANIFEST);
        let text = manifest_text(&new, "the last complete run");
        let mut w = AtomicWriter::create(&path).map_err(|source| OutputError::Io {
            path: path.clone(),
            source,
        })?;
        w.write_all(text.as_bytes())
            .map_err(|source| OutputError::Io {
                path: path.clone(),
                source,
            })?;
        let tmp = w
            .into_temp()
            .map_err(|source| OutputError::Io { path, source })?;
        let tmp = tmp
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        self.staged.push((MANIFEST.to_string(), tmp));
        let renames: Vec<(String, String)> = self
            .staged
            .iter()
            .map(|(name, tmp)| (tmp.clone(), name.clone()))
            .collect();
        let remove: Vec<String> = self
            .old
            .iter()
            .filter(|n| !new.contains(*n))
            .cloned()
            .collect();
        journal::write_commit(&self.dir, &renames, &remove)?;
        self.committed = true;
        journal::apply(&self.dir, &renames, &remove, &mut after_rename)
    }

    /// Gives up before the commit (a run that failed or was interrupted): the temporaries
    /// and the journal are removed, the folder is left as it was (no folder when
    /// [`begin`](Self::begin) made it). The same as dropping it. Best effort.
    pub fn abandon(self) {}
}

impl Drop for OutputFiles {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        for (_, tmp) in self.staged.drain(..) {
            let _ = std::fs::remove_file(self.dir.join(tmp));
        }
        journal::remove_journal(&self.dir);
        // then the lock (and the lock file and the folder, when this command made them)
        drop(self.lock.take());
    }
}
