//! Two commands writing into the same output folder at once: the folder's lock
//! (`io::lock`) refuses the second at once, naming the folder, and the first completes with
//! its manifest intact; the lock file and the journal are gone after it, so the folder
//! holds only its files.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn config(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(name)
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_second_command_into_a_folder_being_written_is_refused_and_the_first_completes() {
    let dir = std::env::temp_dir().join(format!("dss-nn-lock-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let first = Command::new(BIN)
        .arg("run")
        .arg(config("paper-60s.toml"))
        .args(["--quiet", "--no-plots", "--out"])
        .arg(&dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the lock is taken, and the staging journal written, before the time series stream
    let t0 = Instant::now();
    while !(dir.join(".dss-nn.lock").is_file() && dir.join(".dss-nn.journal").is_file()) {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let started = Instant::now();
    for args in [
        vec!["design", config("paper.toml").to_str().unwrap(), "--quiet"],
        vec!["run", config("paper.toml").to_str().unwrap(), "--quiet"],
        vec![
            "sweep",
            config("paper-sweep.toml").to_str().unwrap(),
            "--quiet",
            "--samples",
            "1",
        ],
    ] {
        let o = Command::new(BIN)
            .args(&args)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(&format!(
                "{}: another dss-nn command is writing this folder",
                dir.display()
            )),
            "{args:?}: {err}"
        );
    }
    let out = first.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        started.elapsed() > Duration::from_millis(500),
        "the first run ended before the others were refused: nothing was tested"
    );
    // the first run's files and manifest, nothing of the refused commands, no lock file
    let series = [
        "timeseries-lqr-nn-composite.csv",
        "timeseries-lqr-nn-emod.csv",
        "timeseries-lqr-nn-param-error.csv",
        "timeseries-lqr.csv",
    ];
    let mut expected: Vec<String> = series
        .iter()
        .chain(&[
            "adaptation-lqr-nn-composite.csv",
            "adaptation-lqr-nn-emod.csv",
            "adaptation-lqr-nn-param-error.csv",
            "report.md",
            "run.json",
            "scenario.resolved.toml",
            "summary.csv",
        ])
        .map(|s| s.to_string())
        .collect();
    expected.sort();
    assert_eq!(dss_nn::io::manifest::read_manifest(&dir), expected);
    expected.push("manifest.txt".into());
    expected.sort();
    assert_eq!(names(&dir), expected);
    let run_json = std::fs::read_to_string(dir.join("run.json")).unwrap();
    assert!(run_json.contains("paper-60s.toml"), "{run_json}");
    let rows = std::fs::read_to_string(dir.join("timeseries-lqr.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(
        rows,
        60_001 + 1,
        "a 60 s run at 1 kHz: header and 60001 rows"
    );
    // free again: a command into it now runs
    let o = Command::new(BIN)
        .arg("design")
        .arg(config("paper.toml"))
        .args(["--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!dir.join(".dss-nn.lock").exists());
}
