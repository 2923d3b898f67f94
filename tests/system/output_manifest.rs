//! The write protocol of an output folder (`io::manifest::OutputFiles`, `io::journal`):
//! files are staged under temporary names and committed together (the manifest with them,
//! the stale files removed at the end), a run given up changes nothing, a commit cut short
//! is rolled forward by the next command, and nothing but a plain name a manifest lists is
//! ever removed.

use std::path::{Path, PathBuf};

use dss_nn::io::journal::{JOURNAL, settle};
use dss_nn::io::lock::{FolderLock, LOCK_FILE};
use dss_nn::io::manifest::{MANIFEST, OutputFiles, is_plain_name, read_manifest};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-manifest-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn write(dir: &Path, names: &[&str]) {
    for n in names {
        std::fs::write(dir.join(n), n.as_bytes()).unwrap();
    }
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The folder's entries, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A run that stages `names` (each with its name plus `tag` as content) and commits.
fn commit(dir: &Path, names: &[&str], tag: &str) -> Vec<String> {
    let mut run = OutputFiles::begin(dir).unwrap();
    for n in names {
        run.put(n, format!("{n}{tag}").as_bytes()).unwrap();
    }
    let mut removed = run.commit().unwrap();
    removed.sort();
    removed
}

#[test]
fn files_change_only_at_the_commit_and_a_run_given_up_changes_nothing() {
    let d = tmp("protocol");
    assert!(commit(&d, &["a.csv", "b.csv", "c.png"], "1").is_empty());
    assert_eq!(read_manifest(&d), strings(&["a.csv", "b.csv", "c.png"]));
    assert_eq!(entries(&d), strings(&["a.csv", "b.csv", "c.png", MANIFEST]));
    // a second run stages files and gives up: nothing of the folder changed
    let mut run = OutputFiles::begin(&d).unwrap();
    run.put("a.csv", b"new").unwrap();
    run.put("d.csv", b"new").unwrap();
    assert!(d.join(JOURNAL).is_file(), "the staging journal");
    assert_eq!(std::fs::read(d.join("a.csv")).unwrap(), b"a.csv1");
    assert!(!d.join("d.csv").exists());
    assert_eq!(read_manifest(&d), strings(&["a.csv", "b.csv", "c.png"]));
    drop(run);
    assert_eq!(entries(&d), strings(&["a.csv", "b.csv", "c.png", MANIFEST]));
    // a run that completes: its files, its manifest, the earlier run's others removed
    assert_eq!(
        commit(&d, &["a.csv", "d.csv"], "2"),
        strings(&["b.csv", "c.png"])
    );
    assert_eq!(read_manifest(&d), strings(&["a.csv", "d.csv"]));
    assert_eq!(entries(&d), strings(&["a.csv", "d.csv", MANIFEST]));
    assert_eq!(std::fs::read(d.join("a.csv")).unwrap(), b"a.csv2");
    // a new folder given up: no folder
    let d = tmp("abandon-new");
    let mut run = OutputFiles::begin(&d).unwrap();
    run.put("t.csv", b"x").unwrap();
    run.abandon();
    assert!(!d.exists());
    // a name staged twice keeps the later file, and one temporary only
    let d = tmp("twice");
    let mut run = OutputFiles::begin(&d).unwrap();
    run.put("t.csv", b"first").unwrap();
    run.put("t.csv", b"second").unwrap();
    assert_eq!(run.names().collect::<Vec<_>>(), ["t.csv"]);
    run.commit().unwrap();
    assert_eq!(std::fs::read(d.join("t.csv")).unwrap(), b"second");
    assert_eq!(entries(&d), strings(&[MANIFEST, "t.csv"]));
}

#[test]
fn nothing_but_a_listed_plain_file_is_ever_removed() {
    let d = tmp("safety");
    let outside = tmp("safety-outside");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::write(outside.join("precious.txt"), "keep").unwrap();
    std::fs::create_dir(d.join("sub")).unwrap();
    std::fs::write(d.join("sub/x.csv"), "keep").unwrap();
    std::fs::create_dir(d.join("adir")).unwrap();
    write(&d, &["mine.txt", ".hidden"]);
    // a hand-edited manifest naming paths outside the folder, a directory, hidden files
    let rel = format!(
        "../{}/precious.txt",
        outside.file_name().unwrap().to_string_lossy()
    );
    std::fs::write(
        d.join(MANIFEST),
        format!("# edited\n{rel}\n/etc/passwd\nsub/x.csv\nadir\n.hidden\n..\n\nold.csv\n"),
    )
    .unwrap();
    assert_eq!(read_manifest(&d), strings(&["adir", "old.csv"]));
    assert!(commit(&d, &["new.csv"], "").is_empty()); // old.csv was already gone
    assert!(outside.join("precious.txt").is_file());
    assert!(d.join("sub/x.csv").is_file() && d.join("adir").is_dir());
    assert!(d.join("mine.txt").is_file() && d.join(".hidden").is_file());
    // a new name that is not plain is refused before anything is written
    let mut run = OutputFiles::begin(&d).unwrap();
    let e = run.put("../x.csv", b"x").unwrap_err();
    assert!(
        format!("{:?}", e).contains("not a plain file name"),
        "{e:?}"
    );
    assert!(run.put(MANIFEST, b"x").is_err());
    drop(run);
    assert!(!outside.join("x.csv").exists());
    for (name, ok) in [
        ("summary.csv", true),
        ("a/b", false),
        ("a\\b", false),
        ("..", false),
        (".x", false),
        ("", false),
        (MANIFEST, false),
    ] {
        assert_eq!(is_plain_name(name), ok, "{name:?}");
    }
}

#[test]
fn a_commit_cut_short_is_rolled_forward_by_the_next_command() {
    let d = tmp("roll-forward");
    commit(&d, &["a.csv", "b.csv", "c.csv"], "1");
    // the new run dies after its first rename (a panic stands for the kill: nothing of the
    // commit's own clean-up runs)
    let cut = std::panic::catch_unwind(|| {
        let mut run = OutputFiles::begin(&d).unwrap();
        for n in ["a.csv", "b.csv", "e.csv"] {
            run.put(n, format!("{n}2").as_bytes()).unwrap();
        }
        let mut renamed = 0;
        let _ = run.commit_with(|_| {
            renamed += 1;
            if renamed == 1 {
                panic!("killed");
            }
        });
    });
    assert!(cut.is_err());
    assert!(d.join(JOURNAL).is_file(), "the commit journal stays");
    let torn = [b"a.csv2".as_slice(), b"b.csv1"];
    assert_eq!(std::fs::read(d.join("a.csv")).unwrap(), torn[0]);
    assert_eq!(std::fs::read(d.join("b.csv")).unwrap(), torn[1]);
    // a reader settles the folder: the new run, whole
    settle(&d).unwrap();
    assert_eq!(entries(&d), strings(&["a.csv", "b.csv", "e.csv", MANIFEST]));
    for n in ["a.csv", "b.csv", "e.csv"] {
        assert_eq!(
            std::fs::read(d.join(n)).unwrap(),
            format!("{n}2").as_bytes()
        );
    }
    assert_eq!(read_manifest(&d), strings(&["a.csv", "b.csv", "e.csv"]));
    // a run that dies while it stages: the next command drops its journal and temporaries
    let lock = FolderLock::acquire(&d).unwrap();
    let mut run = OutputFiles::begin_locked(&lock).unwrap();
    run.put("a.csv", b"3").unwrap();
    std::mem::forget(run); // no clean-up, as a kill
    drop(lock);
    assert!(d.join(JOURNAL).is_file());
    assert!(entries(&d).iter().any(|n| n.starts_with(".a.csv.tmp-")));
    drop(FolderLock::acquire(&d).unwrap());
    assert_eq!(entries(&d), strings(&["a.csv", "b.csv", "e.csv", MANIFEST]));
    assert_eq!(std::fs::read(d.join("a.csv")).unwrap(), b"a.csv2");
}

#[test]
fn temporaries_of_a_killed_command_are_removed_and_no_other_file() {
    let d = tmp("orphans");
    commit(&d, &["t.csv"], "");
    // pid 0x7fff_fff0 does not run (above Linux's pid_max); ours does
    let dead = ".t.csv.tmp-2147483632-0";
    let ours = format!(".t.csv.tmp-{}-9", std::process::id());
    let other = ".other.csv.tmp-2147483632-0"; // not a listed name, no journal of that pid
    let manifest = ".manifest.txt.tmp-2147483632-1"; // killed while it wrote the manifest
    write(&d, &[dead, &ours, other, manifest]);
    let run = OutputFiles::begin(&d).unwrap();
    assert!(
        !d.join(dead).exists() && !d.join(manifest).exists(),
        "the dead command's temporary files stay"
    );
    assert!(d.join(&ours).is_file() && d.join(other).is_file() && d.join("t.csv").is_file());
    drop(run);
}

#[test]
fn one_command_at_a_time_writes_a_folder_and_the_lock_file_is_never_an_output() {
    use dss_nn::io::OutputError;
    let d = tmp("lock");
    let mut run = OutputFiles::begin(&d).unwrap();
    assert!(d.join(LOCK_FILE).is_file());
    // a second writer, through the manifest or the lock, is refused naming the folder
    let e = OutputFiles::begin(&d).unwrap_err();
    assert!(matches!(&e, OutputError::Busy { dir } if dir == &d), "{e}");
    assert!(
        e.to_string().starts_with(&format!(
            "{}: another dss-nn command is writing this folder",
            d.display()
        )),
        "{e}"
    );
    assert!(matches!(
        FolderLock::acquire(&d),
        Err(OutputError::Busy { .. })
    ));
    // a reader does not wait for a writer that is staging
    settle(&d).unwrap();
    run.put("a.csv", b"a").unwrap();
    run.commit().unwrap();
    // released, and removed by the command that made it
    assert!(!d.join(LOCK_FILE).exists());
    // a lock file left by a killed command: reused, never listed nor removed
    std::fs::write(d.join(LOCK_FILE), "").unwrap();
    assert_eq!(commit(&d, &["b.csv"], ""), strings(&["a.csv"]));
    assert_eq!(read_manifest(&d), strings(&["b.csv"]));
    assert!(d.join(LOCK_FILE).is_file());
    // a command that made the folder and gives up leaves no folder, lock file included
    let d = tmp("lock-abandon");
    OutputFiles::begin(&d).unwrap().abandon();
    assert!(!d.exists());
    // a lock held by the caller (a sweep) covers its commit; released, the folder is free
    let d = tmp("lock-held");
    let lock = FolderLock::acquire(&d).unwrap();
    let mut run = OutputFiles::begin_locked(&lock).unwrap();
    assert!(matches!(
        OutputFiles::begin(&d),
        Err(OutputError::Busy { .. })
    ));
    run.put("s.csv", b"s").unwrap();
    run.commit().unwrap();
    drop(lock);
    assert_eq!(entries(&d), strings(&[MANIFEST, "s.csv"]));
    commit(&d, &["s.csv"], "");
}
