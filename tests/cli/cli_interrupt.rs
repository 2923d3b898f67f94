//! Ctrl-C (SIGINT) and SIGTERM during `run` or `sweep` stop them cleanly: exit code 130, a
//! message, and no output (the files are only written after all runs, each atomically).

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
    assert!(
        !dir.exists(),
        "an interrupted {command} must not leave output"
    );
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
fn sigint_stops_sweep_without_output() {
    interrupted("sweep", "configs/paper-sweep.toml", "INT");
}
