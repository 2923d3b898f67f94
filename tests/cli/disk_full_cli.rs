//! The disk filling up while the time series stream (`ENOSPC`), injected through the
//! binary's test hook `DSS_NN_FAULT_DISK_FULL_AFTER` (`io::atomic::full_disk_after`): a clean
//! error naming the file, the temporary files removed and the folder as it was (no folder,
//! or the earlier run's files and manifest byte for byte), also when the disk fills up on
//! the last bytes of a file, after the other files were complete.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-full-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `run configs/paper.toml` with lqr and lqr-nn-emod into `out`, the disk full after
/// `full_after` bytes of each file when given.
fn run(out: &Path, full_after: Option<u64>) -> Output {
    let mut cmd = Command::new(BIN);
    cmd.arg("run")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml"))
        .args([
            "--quiet",
            "--no-plots",
            "--controllers",
            "lqr,lqr-nn-emod",
            "--out",
        ])
        .arg(out);
    if let Some(n) = full_after {
        cmd.env("DSS_NN_FAULT_DISK_FULL_AFTER", n.to_string());
    }
    cmd.output().unwrap()
}

/// Every entry of the folder (hidden ones too) with its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

fn refused(o: &Output, file: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("{file}: No space left on device (os error 28)")),
        "{err}"
    );
}

#[test]
fn a_full_disk_while_the_time_series_stream_leaves_the_folder_as_it_was() {
    // a new folder: none afterwards
    let fresh = tmp("fresh");
    let o = run(&fresh, Some(100_000));
    refused(
        &o,
        &format!("{}", fresh.join("timeseries-lqr.csv").display()),
    );
    assert!(!fresh.exists(), "a failed run left {:?}", contents(&fresh));

    // the folder of an earlier run: its files and manifest, byte for byte, nothing else
    let old = tmp("old");
    let o = run(&old, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let before = contents(&old);
    let size = |name: &str| before[name].len() as u64;
    let (lqr, emod) = (
        size("timeseries-lqr.csv"),
        size("timeseries-lqr-nn-emod.csv"),
    );
    assert!(
        lqr + 70_000 < emod,
        "sizes {lqr} {emod}: the case below needs lqr's shorter"
    );
    for full_after in [
        // while streaming the first chunks of both files
        100_000,
        // lqr's file complete, lqr-nn-emod's last chunk (written after the runs) does not fit
        emod - 10,
    ] {
        let o = run(&old, Some(full_after));
        let failing = if full_after > lqr {
            "timeseries-lqr-nn-emod.csv"
        } else {
            "timeseries-lqr.csv"
        };
        refused(&o, &format!("{}", old.join(failing).display()));
        assert_eq!(contents(&old), before, "disk full after {full_after} bytes");
    }
}
