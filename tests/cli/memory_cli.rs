//! Long runs in bounded memory, from outside: the peak resident memory of `dss-nn run`
//! (`run.json`'s `peak_rss_mb`, `VmHWM`) does not grow with the length of the test once the
//! figures' trace is bounded, while the time series on disk keep every sample; a run whose
//! figures are decimated still draws them and says why the chirp figure is missing.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-mem-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn paper() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("configs/paper.toml")
        .display()
        .to_string()
}

/// Runs the paper scenario for `duration` s (chirp ramp as long) with extra arguments and
/// returns the output folder and its `run.json`.
fn run(d: &Path, name: &str, duration: f64, extra: &[&str]) -> (PathBuf, serde_json::Value) {
    let out = d.join(name);
    let dur = format!("signal.duration={duration}");
    let ramp = format!("signal.ramp_time={duration}");
    let mut args = vec![
        "run".to_string(),
        paper(),
        "--out".into(),
        out.display().to_string(),
        "--quiet".into(),
        "--set".into(),
        dur,
        "--set".into(),
        ramp,
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = Command::new(BIN).args(&args).output().unwrap();
    assert!(
        o.status.success(),
        "dss-nn {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    (out, v)
}

fn lines(p: &Path) -> usize {
    let text = std::fs::read_to_string(p).unwrap();
    text.lines().count()
}

#[test]
fn the_peak_memory_of_a_run_does_not_grow_with_its_length() {
    let d = tmp("peak");
    let bounded = ["--no-plots", "--set", "limits.trace_rows=4096"];
    let (short_dir, short) = run(&d, "short", 10.0, &bounded);
    let (long_dir, long) = run(&d, "long", 100.0, &bounded);
    let peak = |v: &serde_json::Value| v["peak_rss_mb"].as_f64().expect("Linux: VmHWM");
    let (a, b) = (peak(&short), peak(&long));
    // every sample on disk: 10001 and 100001 rows plus the header, for each controller
    for c in [
        "lqr",
        "lqr-nn-emod",
        "lqr-nn-param-error",
        "lqr-nn-composite",
    ] {
        let f = format!("timeseries-{c}.csv");
        assert_eq!(lines(&short_dir.join(&f)), 10_002, "{f}");
        assert_eq!(lines(&long_dir.join(&f)), 100_002, "{f}");
    }
    // 90000 more samples x 4 controllers held in memory would be 43 MB at the 120 bytes of
    // a trace row alone (173 MB at the 480 bytes a sample cost before the time series
    // streamed); bounded, the two peaks are within 8 MB
    assert!(
        b - a < 8.0,
        "peak RSS {a:.1} MB for 10 s, {b:.1} MB for 100 s: memory grows with the run"
    );
    assert!(b < 200.0, "peak RSS {b:.1} MB");
}

#[test]
fn a_run_longer_than_its_trace_still_draws_its_figures() {
    let d = tmp("figures");
    let (out, _) = run(&d, "fig", 4.0, &["--set", "limits.trace_rows=400"]);
    for f in ["dss-error-y1.svg", "dss-error-y2.svg", "ise.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(!out.join("error-vs-frequency.svg").exists());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("No error-vs-frequency plot") && report.contains("limits.trace_rows = 400"),
        "{report}"
    );
    assert_eq!(lines(&out.join("timeseries-lqr.csv")), 4002);
    let manifest = std::fs::read_to_string(out.join("manifest.txt")).unwrap();
    assert!(manifest.contains("ise.svg") && manifest.contains("timeseries-lqr.csv"));
}
