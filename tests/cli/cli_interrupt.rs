//! Ctrl-C (SIGINT) and SIGTERM during `run` or `sweep` stop them cleanly: exit code 130, a
//! message, and no output (the files are only written after all runs, each atomically); an
//! interrupted sweep leaves only the complete results of its finished samples in
//! `sweep-partial/`, for `--resume`.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn interrupted(command: &str, config: &str, signal: &str) {
    let dir = std::env::temp_dir().join(format!(
        "dss-nn-int-{}-{command}-{signal}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join(config);
    let child = Command::new(env!("CARGO_BIN_EXE_dss-nn"))
        .arg(command)
        .arg(&cfg)
        .arg("--quiet")
        .arg("--out")
        .arg(&dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let t0 = Instant::now();
    // The shell's builtin `kill` (no procps needed).
    let ok = Command::new("sh")
        .arg("-c")
        .arg(format!("kill -{signal} {}", child.id()))
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "did not stop promptly"
    );
    if command == "sweep" {
        assert!(err.contains("--resume"), "{err}");
        if dir.exists() {
            let top: Vec<String> = std::fs::read_dir(&dir)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            assert_eq!(top, ["sweep-partial"], "an interrupted sweep wrote {top:?}");
            for e in std::fs::read_dir(dir.join("sweep-partial")).unwrap() {
                let name = e.unwrap().file_name().to_string_lossy().into_owned();
                assert!(
                    name == "partial.json"
                        || (name.starts_with("sample-") && name.ends_with(".csv")),
                    "unexpected file {name} in sweep-partial"
                );
            }
        }
    } else {
        assert!(
            !dir.exists(),
            "an interrupted {command} must not leave output"
        );
    }
}

#[test]
fn sigint_stops_run_without_output() {
    interrupted("run", "configs/paper-60s.toml", "INT");
}

#[test]
fn sigterm_stops_run_without_output() {
    interrupted("run", "configs/paper-60s.toml", "TERM");
}

#[test]
fn sigint_stops_sweep_keeping_only_finished_samples() {
    interrupted("sweep", "configs/paper-sweep.toml", "INT");
}
