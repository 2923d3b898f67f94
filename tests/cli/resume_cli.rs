//! `dss-nn sweep --resume` from outside: after a kill (SIGKILL, so nothing of the sweep's
//! own clean-up runs), the resumed sweep runs only the samples without a complete result and
//! its files equal the uninterrupted sweep's byte for byte; a damaged sample file is run
//! again, partial results of another sweep are refused.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-resume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn dss(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = dss(args);
    assert!(
        o.status.success(),
        "dss-nn {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A sweep of 16 samples over 3 parameters, 2 controllers on a 2 s chirp.
fn scenario(dir: &Path, seed: u64) -> PathBuf {
    let p = dir.join("sweep.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"resume\"\ncontrollers = [\"lqr\", \"lqr-nn-emod\"]\n\
             [signal]\nduration = 2.0\nramp_time = 2.0\ndelays = [0.0, 0.3]\n\
             [sweep]\nsamples = 16\nseed = {seed}\n\
             [[sweep.params]]\npath = \"truth.body.mass_scale\"\nuniform = {{ lo = 0.9, hi = 1.3 }}\n\
             [[sweep.params]]\npath = \"truth.actuator.delay_samples\"\nchoice = [0, 1, 2]\n\
             [[sweep.params]]\npath = \"sensors.seed\"\nuniform = {{ lo = 1, hi = 1000 }}\n"
        ),
    )
    .unwrap();
    p
}

/// The sweep's own files (not `run.json`, which holds the command line).
fn sweep_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    [
        "sweep.csv",
        "sweep-summary.csv",
        "sweep-ise-cdf.svg",
        "sweep-ise-cdf.png",
        "sweep-manifest.json",
        "scenario.resolved.toml",
    ]
    .iter()
    .map(|f| (f.to_string(), std::fs::read(dir.join(f)).unwrap()))
    .collect()
}

fn sample_files(dir: &Path) -> Vec<String> {
    match std::fs::read_dir(dir.join("sweep-partial")) {
        Ok(e) => e
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("sample-"))
            .collect(),
        Err(_) => Vec::new(),
    }
}

#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_files_byte_for_byte() {
    let d = tmp("kill");
    let sc = scenario(&d, 11);
    let (full, cut) = (d.join("full"), d.join("cut"));
    ok(&[
        "sweep",
        s(&sc),
        "--out",
        s(&full),
        "--threads",
        "1",
        "--quiet",
    ]);
    assert!(!full.join("sweep-partial").exists(), "partial folder left");
    // kill it once some samples are complete, before the last
    let mut child = Command::new(BIN)
        .args([
            "sweep",
            s(&sc),
            "--out",
            s(&cut),
            "--threads",
            "1",
            "--quiet",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while sample_files(&cut).len() < 3 && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = sample_files(&cut).len();
    assert!(
        (3..16).contains(&kept) && !cut.join("sweep.csv").exists(),
        "the kill came too late to test a resume: {kept} samples, sweep.csv {}",
        cut.join("sweep.csv").exists()
    );
    let err = ok(&[
        "sweep",
        s(&sc),
        "--out",
        s(&cut),
        "--threads",
        "2",
        "--resume",
    ]);
    assert!(
        err.contains(&format!("resuming: {kept} of 16 samples complete")),
        "{err}"
    );
    assert_eq!(sweep_files(&cut), sweep_files(&full));
    assert!(!cut.join("sweep-partial").exists(), "partial folder left");
    // resuming a finished sweep runs nothing and writes the same files
    let err = ok(&["sweep", s(&sc), "--out", s(&cut), "--resume"]);
    assert!(err.contains("resuming: 16 of 16 samples complete"), "{err}");
    assert_eq!(sweep_files(&cut), sweep_files(&full));
}

#[test]
fn damaged_samples_run_again_and_other_sweeps_are_not_resumed() {
    let d = tmp("damaged");
    let sc = scenario(&d, 5);
    let full = d.join("full");
    ok(&["sweep", s(&sc), "--out", s(&full), "--quiet"]);
    // an interrupted sweep: killed once 4 samples are complete
    let part = d.join("part");
    let partial = part.join("sweep-partial");
    let mut child = Command::new(BIN)
        .args([
            "sweep",
            s(&sc),
            "--out",
            s(&part),
            "--quiet",
            "--threads",
            "1",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while sample_files(&part).len() < 4 && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let files = sample_files(&part);
    assert!(
        files.len() >= 4 && !part.join("sweep.csv").exists(),
        "{files:?}"
    );
    // damage one sample (a truncated row) and leave a stray temporary file
    let victim = partial.join(&files[0]);
    let text = std::fs::read_to_string(&victim).unwrap();
    std::fs::write(&victim, &text[..text.len() / 2]).unwrap();
    std::fs::write(partial.join(".sample-99.csv.tmp-1-1"), "junk").unwrap();
    let err = ok(&["sweep", s(&sc), "--out", s(&part), "--resume"]);
    let done = files.len() - 1;
    assert!(
        err.contains(&format!("resuming: {done} of 16 samples complete")),
        "{err}"
    );
    assert_eq!(sweep_files(&part), sweep_files(&full));
    assert!(!partial.exists(), "partial folder left");

    // partial results of another sweep (another seed) are refused, and kept
    let other = d.join("other");
    let mut child = Command::new(BIN)
        .args([
            "sweep",
            s(&sc),
            "--out",
            s(&other),
            "--quiet",
            "--threads",
            "1",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while sample_files(&other).is_empty() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = sample_files(&other);
    let x = d.join("x");
    std::fs::create_dir_all(&x).unwrap();
    let sc2 = scenario(&x, 6);
    let o = dss(&["sweep", s(&sc2), "--out", s(&other), "--resume"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot resume") && err.contains("without --resume"),
        "{err}"
    );
    assert_eq!(sample_files(&other), before);
    // without --resume it starts over
    ok(&["sweep", s(&sc), "--out", s(&other), "--quiet"]);
    assert_eq!(sweep_files(&other), sweep_files(&full));
}
