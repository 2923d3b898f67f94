//! A road file that changes between the shards, or before `--resume`, of one sweep: every
//! sample reads it again, so its bytes are part of the sweep's identity (`input_files` of
//! `sweep-manifest.json` / `partial.json`); `merge` and `--resume` refuse a mismatch naming
//! the file, and a scenario that reads no file keeps the manifest of earlier versions.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-inputs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dss(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn ok(args: &[&str]) {
    let o = dss(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn refused(args: &[&str]) -> String {
    let o = dss(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    err
}

/// A 2 s road profile of amplitude `a` (m).
fn road(dir: &Path, a: f64) {
    let mut text = String::from("t,d\n");
    for k in 0..=200 {
        let t = k as f64 * 0.01;
        text.push_str(&format!("{t},{}\n", a * (3.0 * t).sin()));
    }
    std::fs::write(dir.join("road.csv"), text).unwrap();
}

/// A sweep of 4 samples of the QM rig on `road.csv`.
fn scenario(dir: &Path) -> PathBuf {
    let p = dir.join("sweep.toml");
    std::fs::write(
        &p,
        "name = \"inputs\"\ncontrollers = [\"lqr\"]\n\
         [signal]\nkind = \"road-csv\"\npath = \"road.csv\"\nspeed = 2.0\nwheelbase = 1.0\n\
         [sweep]\nsamples = 4\nseed = 3\n\
         [[sweep.params]]\npath = \"truth.body.mass_scale\"\nuniform = { lo = 0.9, hi = 1.1 }\n",
    )
    .unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_road_file_changed_between_shards_or_before_resume_is_refused_naming_it() {
    let d = tmp("road");
    road(&d, 0.01);
    let sc = scenario(&d);
    let (a, b, m) = (d.join("a"), d.join("b"), d.join("m"));
    ok(&["sweep", s(&sc), "--shard", "1/2", "--out", s(&a), "--quiet"]);
    let manifest = std::fs::read_to_string(a.join("sweep-manifest.json")).unwrap();
    assert!(
        manifest.contains("\"key\": \"signal.path\"")
            && manifest.contains("\"path\": \"road.csv\""),
        "{manifest}"
    );
    // the file edited before the second shard: merge refuses, naming it
    road(&d, 0.02);
    ok(&["sweep", s(&sc), "--shard", "2/2", "--out", s(&b), "--quiet"]);
    let err = refused(&["merge", "--out", s(&m), s(&a), s(&b), "--quiet"]);
    assert!(
        err.contains(
            "are not shards of the same sweep: the file road.csv (`signal.path`) changed: fnv1a64:"
        ),
        "{err}"
    );
    assert!(!m.exists(), "a refused merge wrote {}", m.display());
    // the same bytes again: the shards merge
    road(&d, 0.01);
    ok(&["sweep", s(&sc), "--shard", "2/2", "--out", s(&b), "--quiet"]);
    ok(&["merge", "--out", s(&m), s(&a), s(&b), "--quiet"]);
    let merged = std::fs::read_to_string(m.join("sweep-manifest.json")).unwrap();
    assert!(merged.contains("\"path\": \"road.csv\""), "{merged}");

    // a sweep interrupted after its partial manifest: what a killed sweep leaves
    let full = d.join("full");
    ok(&["sweep", s(&sc), "--out", s(&full), "--quiet"]);
    let cut = d.join("cut");
    std::fs::create_dir_all(cut.join("sweep-partial")).unwrap();
    let partial = std::fs::read_to_string(full.join("sweep-manifest.json"))
        .unwrap()
        .replace("\"rows\": 4", "\"rows\": 0");
    assert!(partial.contains("\"rows\": 0"), "{partial}");
    std::fs::write(cut.join("sweep-partial/partial.json"), &partial).unwrap();
    road(&d, 0.03);
    let err = refused(&["sweep", s(&sc), "--out", s(&cut), "--resume", "--quiet"]);
    assert!(
        err.contains("cannot resume in")
            && err.contains("the file road.csv (`signal.path`) changed: fnv1a64:")
            && err.contains("rerun without --resume"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(cut.join("sweep-partial/partial.json")).unwrap(),
        partial,
        "a refused resume touched the partial results"
    );
    // back to the bytes of the interrupted sweep: it resumes
    road(&d, 0.01);
    ok(&["sweep", s(&sc), "--out", s(&cut), "--resume", "--quiet"]);
    assert_eq!(
        std::fs::read(cut.join("sweep.csv")).unwrap(),
        std::fs::read(full.join("sweep.csv")).unwrap()
    );
}

#[test]
fn a_sweep_that_reads_no_file_records_none_and_its_shards_merge() {
    let d = tmp("none");
    let sc = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-sweep.toml");
    let (a, b, m) = (d.join("a"), d.join("b"), d.join("m"));
    for (shard, out) in [("1/2", &a), ("2/2", &b)] {
        ok(&[
            "sweep",
            s(&sc),
            "--samples",
            "2",
            "--shard",
            shard,
            "--out",
            s(out),
            "--quiet",
        ]);
    }
    let manifest = std::fs::read_to_string(a.join("sweep-manifest.json")).unwrap();
    assert!(!manifest.contains("input_files"), "{manifest}");
    // the manifest of earlier versions, byte for byte (`input_files` absent): it merges
    ok(&["merge", "--out", s(&m), s(&a), s(&b), "--quiet"]);
}

#[test]
fn a_road_file_changed_while_the_sweep_runs_writes_no_sweep_file() {
    let d = tmp("during");
    road(&d, 0.01);
    let sc = scenario(&d);
    std::fs::write(
        &sc,
        std::fs::read_to_string(&sc)
            .unwrap()
            .replace("samples = 4", "samples = 400"),
    )
    .unwrap();
    let out = d.join("out");
    let child = Command::new(BIN)
        .args([
            "sweep",
            s(&sc),
            "--threads",
            "1",
            "--quiet",
            "--out",
            s(&out),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !out.join("sweep-partial/sample-0.csv").exists() {
        assert!(t0.elapsed().as_secs() < 60, "no sample finished");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    road(&d, 0.02);
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the file road.csv (`signal.path`) changed: fnv1a64:")
            && err.contains("while the sweep ran"),
        "{err}"
    );
    assert!(!out.join("sweep.csv").exists() && !out.join("sweep-manifest.json").exists());
    // its samples were run on two different files: none is kept for a resume
    assert!(!out.join("sweep-partial").exists());
}
