//! The journal of a folder's commit (`.dss-nn.journal`): how a command replaces the files of
//! an output folder in one step, so that the folder holds the earlier state or the new one,
//! never a mix, even when the command is killed (`kill -9`, a power cut) in the middle.
//!
//! Protocol ([`super::manifest::OutputFiles`]), the folder locked throughout
//! ([`super::lock`]):
//! 1. *staging*: the journal `{"state": "staging", "pid": <pid>}` is written (a temporary
//!    file, `fsync`, rename, `fsync` of the folder); then every new file is written under a
//!    temporary name `.<name>.tmp-<pid>-<n>` ([`super::atomic`]) and `fsync`ed, the new
//!    manifest last. No file under a final name has changed yet.
//! 2. *commit*: the journal is replaced, atomically, by `{"state": "commit", "pid": ...,
//!    "renames": [[temporary, name], ...], "remove": [name, ...]}`: every temporary and its
//!    final name (the manifest last), and the earlier state's files that the new one does
//!    not have. From this rename on, the new state is decided.
//! 3. the renames, an `fsync` of the folder, the removals, an `fsync`; the journal is
//!    removed last.
//!
//! The recovery runs in every command that takes the folder's lock
//! ([`super::lock::FolderLock::acquire`]) before it reads or writes anything there, and
//! finishes what a killed command left:
//! - a commit journal is rolled forward: the renames whose temporary is still there (the
//!   others were done), the removals, then the journal goes;
//! - a staging journal, or one that cannot be read, is dropped: the folder is the earlier
//!   state;
//! - then the killed command's temporaries are removed: every `.<name>.tmp-<pid>-<n>` of the
//!   journal's pid, and of any name the manifest lists (or the manifest's and the journal's
//!   own) when that pid no longer runs (Linux: no `/proc/<pid>`).
//!
//! A command that only reads a folder (`compare` its run folders, `merge` its shards) calls
//! [`settle`] first: a commit journal left there is rolled forward under the folder's lock.
//!
//! The journal's names are checked before anything is renamed or removed: a temporary is a
//! hidden name of the folder itself (no directory part) made from its final name, a final
//! name is a plain file name ([`super::manifest::is_plain_name`]) or the manifest, and a
//! removal only ever removes a regular file or a symbolic link.

use std::collections::BTreeSet;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::OutputError;
use super::atomic::write_atomic;
use super::lock::FolderLock;
use super::manifest::{MANIFEST, is_plain_name, read_manifest};

/// The journal's file name inside an output folder (hidden: never listed in a manifest).
pub const JOURNAL: &str = ".dss-nn.journal";

const FORMAT: &str = "dss-nn-journal";

/// Where a commit stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum State {
    /// Temporaries being written; the folder is the earlier state.
    Staging,
    /// Every temporary is complete; the folder is the new state once the renames are done.
    Commit,
}

#[derive(Debug, Serialize, Deserialize)]
struct Journal {
    format: String,
    version: u32,
    pid: u32,
    state: State,
    #[serde(default)]
    renames: Vec<(String, String)>,
    #[serde(default)]
    remove: Vec<String>,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn write_journal(dir: &Path, journal: &Journal) -> Result<(), OutputError> {
    let path = dir.join(JOURNAL);
    let mut text = serde_json::to_string_pretty(journal).map_err(|e| OutputError::Io {
        path: path.clone(),
        source: std::io::Error::other(e),
    })?;
    text.push('\n');
    write_atomic(&path, text.as_bytes()).map_err(io_err(&path))
}

/// Step 1: the staging journal of this process.
pub(crate) fn write_staging(dir: &Path) -> Result<(), OutputError> {
    write_journal(
        dir,
        &Journal {
            format: FORMAT.into(),
            version: 1,
            pid: std::process::id(),
            state: State::Staging,
            renames: Vec::new(),
            remove: Vec::new(),
        },
    )
}

/// Step 2: the commit journal (`renames`: temporary file name, final name).
pub(crate) fn write_commit(
    dir: &Path,
    renames: &[(String, String)],
    remove: &[String],
) -> Result<(), OutputError> {
    write_journal(
        dir,
        &Journal {
            format: FORMAT.into(),
            version: 1,
            pid: std::process::id(),
            state: State::Commit,
            renames: renames.to_vec(),
            remove: remove.to_vec(),
        },
    )
}

/// Removes the journal of a command that gave up (its temporaries already removed).
pub(crate) fn remove_journal(dir: &Path) {
    let _ = std::fs::remove_file(dir.join(JOURNAL));
}

#[cfg(unix)]
fn sync_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(io_err(dir))
}

#[cfg(not(unix))]
fn sync_dir(_dir: &Path) -> Result<(), OutputError> {
    Ok(())
}

/// `(name, pid)` of a temporary file name `.<name>.tmp-<pid>-<n>` ([`super::atomic`]).
pub(crate) fn temporary_of(file: &str) -> Option<(&str, u32)> {
    if file.contains(['/', '\\', '\0']) {
        return None;
    }
    let rest = file.strip_prefix('.')?;
    let at = rest.rfind(".tmp-")?;
    let (name, tail) = (&rest[..at], &rest[at + 5..]);
    let (pid, n) = tail.split_once('-')?;
    n.parse::<u64>().ok()?;
    Some((name, pid.parse().ok()?))
}

/// Whether a journal's rename is one this module makes (see the module documentation).
fn valid_rename(tmp: &str, name: &str) -> bool {
    (is_plain_name(name) || name == MANIFEST) && temporary_of(tmp).is_some_and(|(n, _)| n == name)
}

/// Steps 3: the renames (`after_rename` called after each, with the final name), the
/// removals, the journal's removal, each group made durable. Returns the names removed.
/// Idempotent: a rename whose temporary is gone was done, a removed file is skipped.
pub(crate) fn apply(
    dir: &Path,
    renames: &[(String, String)],
    remove: &[String],
    after_rename: &mut dyn FnMut(&str),
) -> Result<Vec<String>, OutputError> {
    for (tmp, name) in renames {
        if !valid_rename(tmp, name) {
            continue;
        }
        let (from, to) = (dir.join(tmp), dir.join(name));
        match std::fs::rename(&from, &to) {
            Ok(()) => {}
            // done before (a roll-forward after a kill during the renames)
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && !from.exists() => {}
            Err(e) => return Err(io_err(&to)(e)),
        }
        after_rename(name);
    }
    sync_dir(dir)?;
    let mut removed = Vec::new();
    for name in remove.iter().filter(|n| is_plain_name(n)) {
        let p = dir.join(name);
        let Ok(meta) = std::fs::symlink_metadata(&p) else {
            continue; // already gone
        };
        if !(meta.is_file() || meta.file_type().is_symlink()) {
            continue; // a directory of that name is not ours
        }
        std::fs::remove_file(&p).map_err(io_err(&p))?;
        removed.push(name.clone());
    }
    sync_dir(dir)?;
    let path = dir.join(JOURNAL);
    match std::fs::remove_file(&path) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(io_err(&path)(e)),
    }
    sync_dir(dir)?;
    Ok(removed)
}

/// The journal of `dir`: `Ok(None)` when there is none, `Err(())` when it cannot be read
/// or parsed (a damaged file).
fn read_journal(dir: &Path) -> Result<Option<Journal>, ()> {
    match std::fs::read_to_string(dir.join(JOURNAL)) {
        Ok(text) => match serde_json::from_str::<Journal>(&text) {
            Ok(j) if j.format == FORMAT => Ok(Some(j)),
            _ => Err(()),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(_) => Err(()),
    }
}

/// Finishes what a command killed while it wrote `dir` left there (see the module
/// documentation); the caller holds the folder's lock.
///
/// # Errors
/// [`OutputError::Io`] for a rename, removal or folder sync that fails.
pub(crate) fn recover(dir: &Path) -> Result<(), OutputError> {
    let journal_pid = match read_journal(dir) {
        Ok(None) => None,
        Ok(Some(j)) if j.state == State::Commit => {
            apply(dir, &j.renames, &j.remove, &mut |_| {})?;
            Some(j.pid)
        }
        Ok(Some(j)) => {
            remove_journal(dir);
            Some(j.pid)
        }
        Err(()) => {
            remove_journal(dir);
            None
        }
    };
    remove_temporaries(dir, journal_pid);
    Ok(())
}

/// Removes the temporary files `.<name>.tmp-<pid>-<n>` of a command that no longer writes
/// the folder: those of `journal_pid` (the journal's writer, whose lock this command now
/// holds: it writes no more, even when it is this process), and, when that pid no longer runs (Linux: `/proc/<pid>`; elsewhere none), those
/// of the names the manifest lists, of the manifest and of the journal. Best effort.
fn remove_temporaries(dir: &Path, journal_pid: Option<u32>) {
    let listed: BTreeSet<String> = read_manifest(dir).into_iter().collect();
    let proc = Path::new("/proc/self").exists();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(file) = file.to_str() else { continue };
        let Some((name, pid)) = temporary_of(file) else {
            continue;
        };
        if !e.file_type().is_ok_and(|t| t.is_file()) {
            continue;
        }
        let of_journal = journal_pid == Some(pid);
        let orphan = proc
            && pid != me
            && (listed.contains(name) || name == MANIFEST || name == JOURNAL)
            && !Path::new(&format!("/proc/{pid}")).exists();
        if of_journal || orphan {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// How long [`settle`] waits for a command that is renaming its files into a folder.
const SETTLE_WAIT: std::time::Duration = std::time::Duration::from_secs(5);

/// Makes `dir` safe to read: a commit journal left there by a killed command is rolled
/// forward under the folder's lock (taken and released); a journal of a command still
/// writing is waited for while that command renames its files (at most a few seconds),
/// and left alone while it is still staging (the folder is its earlier state meanwhile).
/// A folder without a journal is not touched.
///
/// # Errors
/// [`OutputError::Busy`] when a command keeps the folder in the middle of its renames;
/// [`OutputError::Io`] as [`FolderLock::acquire`].
pub fn settle(dir: &Path) -> Result<(), OutputError> {
    let start = std::time::Instant::now();
    loop {
        let state = match read_journal(dir) {
            Ok(None) => return Ok(()),
            Ok(Some(j)) => Some(j.state),
            Err(()) => None,
        };
        match FolderLock::acquire(dir) {
            // acquiring recovers
            Ok(_lock) => return Ok(()),
            Err(OutputError::Busy { .. }) if state == Some(State::Staging) => return Ok(()),
            Err(OutputError::Busy { .. }) if start.elapsed() < SETTLE_WAIT => {
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            Err(e) => return Err(e),
        }
    }
}
