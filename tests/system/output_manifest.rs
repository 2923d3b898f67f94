//! The manifest protocol of an output folder (`io::manifest`): the union of the old and the
//! new files is recorded before anything is written, the stale files are removed only at
//! the end, and nothing but a plain name a manifest lists is ever removed.

use std::path::{Path, PathBuf};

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

#[test]
fn stale_files_go_only_after_the_new_ones_and_an_interruption_keeps_them_listed() {
    let d = tmp("protocol");
    // first run: a, b, c
    let run = OutputFiles::begin(&d, strings(&["a.csv", "b.csv", "c.png"])).unwrap();
    write(&d, &["a.csv", "b.csv", "c.png"]);
    assert_eq!(run.finish().unwrap(), Vec::<String>::new());
    assert_eq!(read_manifest(&d), strings(&["a.csv", "b.csv", "c.png"]));
    // second run, interrupted after one file: nothing removed, both runs' files listed
    let run = OutputFiles::begin(&d, strings(&["a.csv", "d.csv"])).unwrap();
    assert_eq!(
        read_manifest(&d),
        strings(&["a.csv", "b.csv", "c.png", "d.csv"])
    );
    write(&d, &["d.csv"]);
    drop(run);
    for n in ["a.csv", "b.csv", "c.png", "d.csv"] {
        assert!(d.join(n).is_file(), "{n} removed by an interrupted run");
    }
    // third run completes: the files of both earlier runs it does not write are removed
    let run = OutputFiles::begin(&d, strings(&["a.csv"])).unwrap();
    write(&d, &["a.csv"]);
    let mut removed = run.finish().unwrap();
    removed.sort();
    assert_eq!(removed, strings(&["b.csv", "c.png", "d.csv"]));
    assert_eq!(read_manifest(&d), strings(&["a.csv"]));
    let left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut left = left;
    left.sort();
    assert_eq!(left, strings(&["a.csv", MANIFEST]));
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
    let run = OutputFiles::begin(&d, strings(&["new.csv"])).unwrap();
    write(&d, &["new.csv"]);
    assert_eq!(run.finish().unwrap(), Vec::<String>::new()); // old.csv was already gone
    assert!(outside.join("precious.txt").is_file());
    assert!(d.join("sub/x.csv").is_file() && d.join("adir").is_dir());
    assert!(d.join("mine.txt").is_file() && d.join(".hidden").is_file());
    // a new name that is not plain is refused before anything is written
    let e = OutputFiles::begin(&d, strings(&["../x.csv"])).unwrap_err();
    assert!(e.to_string().contains("not a plain file name"), "{e}");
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
fn names_added_later_are_listed_before_they_are_written_and_abandon_restores_the_folder() {
    // a new folder: abandon removes the manifest and the folder it made
    let d = tmp("abandon-new");
    let run = OutputFiles::begin(&d, strings(&["t.csv"])).unwrap();
    assert!(d.join(MANIFEST).is_file());
    run.abandon();
    assert!(!d.exists());
    // a folder of an earlier run: abandon puts its manifest back, its files untouched
    let d = tmp("abandon-old");
    let run = OutputFiles::begin(&d, strings(&["a.csv", "b.csv"])).unwrap();
    write(&d, &["a.csv", "b.csv"]);
    run.finish().unwrap();
    let mut run = OutputFiles::begin(&d, strings(&["t.csv"])).unwrap();
    run.add(strings(&["fig.svg"])).unwrap();
    assert_eq!(
        read_manifest(&d),
        strings(&["a.csv", "b.csv", "fig.svg", "t.csv"])
    );
    assert!(run.add(strings(&["../x", "ok.csv"])).is_err());
    // a refused batch adds nothing
    assert_eq!(
        read_manifest(&d),
        strings(&["a.csv", "b.csv", "fig.svg", "t.csv"])
    );
    run.abandon();
    assert_eq!(read_manifest(&d), strings(&["a.csv", "b.csv"]));
    assert!(d.join("a.csv").is_file() && d.join("b.csv").is_file());
}

#[test]
fn temporaries_of_a_killed_command_are_removed_and_no_other_file() {
    let d = tmp("orphans");
    let run = OutputFiles::begin(&d, strings(&["t.csv"])).unwrap();
    run.finish().unwrap();
    // pid 0x7fff_fff0 does not run (above Linux's pid_max); ours does
    let dead = ".t.csv.tmp-2147483632-0";
    let ours = format!(".t.csv.tmp-{}-9", std::process::id());
    let other = ".other.csv.tmp-2147483632-0"; // not a listed name
    let manifest = ".manifest.txt.tmp-2147483632-1"; // killed while it wrote the manifest
    write(&d, &[dead, &ours, other, manifest, "t.csv"]);
    let run = OutputFiles::begin(&d, strings(&["t.csv"])).unwrap();
    assert!(
        !d.join(dead).exists() && !d.join(manifest).exists(),
        "the dead command's temporary files stay"
    );
    assert!(d.join(&ours).is_file() && d.join(other).is_file() && d.join("t.csv").is_file());
    run.finish().unwrap();
}

#[test]
fn one_command_at_a_time_writes_a_folder_and_the_lock_file_is_never_an_output() {
    use dss_nn::io::OutputError;
    use dss_nn::io::lock::{FolderLock, LOCK_FILE};
    let d = tmp("lock");
    let run = OutputFiles::begin(&d, strings(&["a.csv"])).unwrap();
    assert!(d.join(LOCK_FILE).is_file());
    // a second writer, through the manifest or the lock, is refused naming the folder
    let e = OutputFiles::begin(&d, strings(&["b.csv"])).unwrap_err();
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
    // the refused writer changed nothing
    assert_eq!(read_manifest(&d), strings(&["a.csv"]));
    write(&d, &["a.csv"]);
    run.finish().unwrap();
    // released, and removed by the command that made it
    assert!(!d.join(LOCK_FILE).exists());
    // a lock file left by a killed command: reused, never listed nor removed
    std::fs::write(d.join(LOCK_FILE), "").unwrap();
    let run = OutputFiles::begin(&d, strings(&["b.csv"])).unwrap();
    write(&d, &["b.csv"]);
    assert_eq!(run.finish().unwrap(), strings(&["a.csv"]));
    assert_eq!(read_manifest(&d), strings(&["b.csv"]));
    assert!(d.join(LOCK_FILE).is_file());
    // a command that made the folder and gives up leaves no folder, lock file included
    let d = tmp("lock-abandon");
    let run = OutputFiles::begin(&d, strings(&["t.csv"])).unwrap();
    run.abandon();
    assert!(!d.exists());
    // a lock held by the caller (a sweep) covers its manifest; released, the folder is free
    let d = tmp("lock-held");
    let lock = FolderLock::acquire(&d).unwrap();
    let run = OutputFiles::begin_locked(&lock, strings(&["s.csv"])).unwrap();
    assert!(matches!(
        OutputFiles::begin(&d, strings(&["x.csv"])),
        Err(OutputError::Busy { .. })
    ));
    write(&d, &["s.csv"]);
    run.finish().unwrap();
    drop(lock);
    let mut left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, strings(&[MANIFEST, "s.csv"]));
    OutputFiles::begin(&d, strings(&["s.csv"]))
        .unwrap()
        .finish()
        .unwrap();
}
