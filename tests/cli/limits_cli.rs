//! Bounded resources from outside: a mistyped size is refused before anything is allocated
//! or run, with the key that drives the estimate and the limit to raise; nothing is
//! written, and the refusal is immediate (a run of such a scenario would take days or abort
//! on a failed allocation).

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-limits-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `dss-nn <command> <scenario> --out <dir> [extra]` on `text`: (success, stderr, output
/// folder created, wall time).
fn run(name: &str, command: &str, text: &str, extra: &[&str]) -> (bool, String, bool, Duration) {
    let dir = tmp(name);
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let t0 = Instant::now();
    let o = Command::new(BIN)
        .arg(command)
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out.exists(),
        t0.elapsed(),
    )
}

/// Refused at once, naming `key` and the limit, nothing written, exit code 1 (an abort on a
/// failed allocation would be 134, a panic 101).
fn refused(name: &str, command: &str, text: &str, extra: &[&str], key: &str, limit: &str) {
    let dir = tmp(name);
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let t0 = Instant::now();
    let o = Command::new(BIN)
        .arg(command)
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{name}: {err}");
    assert!(
        err.contains(&format!("`{key}`")),
        "{name}: key `{key}` not named: {err}"
    );
    assert!(
        err.contains(limit),
        "{name}: limit {limit} not named: {err}"
    );
    assert!(err.contains("estimated"), "{name}: no estimate: {err}");
    assert!(!out.exists(), "{name}: output folder created");
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "{name}: took {:?} to refuse",
        t0.elapsed()
    );
}

#[test]
fn absurd_sizes_are_refused_before_anything_is_allocated_or_run() {
    let mem = "limits.memory_mb";
    let work = "limits.work";
    // 2e13 samples per run: the allocation of the trace used to abort the process; now the
    // trace is bounded and the time series streams to disk, so it is the work of the run
    refused(
        "ts",
        "run",
        "sample_time = 1e-12\n",
        &[],
        "sample_time",
        work,
    );
    refused(
        "duration",
        "run",
        "[signal]\nduration = 1e12\n",
        &[],
        "signal.duration",
        work,
    );
    // RK4 substeps: the run would take centuries
    refused(
        "substeps",
        "run",
        "[truth]\nsubsteps = 1000000000\n",
        &[],
        "truth.substeps",
        work,
    );
    // the actuator's transport delay line
    refused(
        "delay",
        "run",
        "[truth.actuator]\ndelay_samples = 1000000000000000\n",
        &[],
        "truth.actuator.delay_samples",
        mem,
    );
    // the composite law's weights (L is p x p, p = 2 (2 taps + 2 velocity taps) + 2 ...)
    refused(
        "taps",
        "run",
        "controllers = [\"lqr-nn-composite\"]\n[nn.composite]\ntaps = 1000000\n",
        &[],
        "nn.composite.taps",
        mem,
    );
    refused(
        "spacing",
        "run",
        "controllers = [\"lqr-nn-composite\"]\n[nn.composite]\ntap_spacing = 100000000000\n",
        &[],
        "nn.composite.tap_spacing",
        mem,
    );
    refused(
        "rate-lag",
        "run",
        "controllers = [\"lqr-nn-composite\"]\n[nn.composite]\nrate_lag = 100000000000000\n",
        &[],
        "nn.composite.rate_lag",
        mem,
    );
    // law (32)'s basis: N^3 work per step
    refused(
        "basis",
        "run",
        "controllers = [\"lqr-nn-param-error\"]\n[nn.basis]\ntaps = 100000\n",
        &[],
        "nn.basis.taps",
        mem,
    );
    refused(
        "basis-spacing",
        "run",
        "controllers = [\"lqr-nn-emod\"]\n[nn.basis]\ntap_spacing = 100000000000000\n",
        &[],
        "nn.basis.tap_spacing",
        mem,
    );
    refused(
        "components",
        "run",
        "[signal]\nkind = \"road-iso8608\"\ncomponents = 100000000000\n",
        &[],
        "signal.components",
        mem,
    );
    // the design refuses the same scenario (it would build the same setup)
    refused(
        "design",
        "design",
        "sample_time = 1e-12\n",
        &[],
        "sample_time",
        work,
    );
}

const SWEEP: &str = "controllers = [\"lqr\"]\n[signal]\nduration = 1.0\nramp_time = 1.0\n\
                     [sweep]\nsamples = 4\n[[sweep.params]]\npath = \"truth.body.mass_scale\"\n\
                     uniform = { lo = 0.9, hi = 1.1 }\n";

#[test]
fn sweep_sizes_are_refused_with_the_key_and_raising_the_limit_accepts_them() {
    // a sample count in the file, and one given with --samples (the rows alone need 20 TB)
    refused(
        "sweep-file",
        "sweep",
        &SWEEP.replace("samples = 4", "samples = 100000000000"),
        &[],
        "sweep.samples",
        "limits.memory_mb",
    );
    refused(
        "sweep-flag",
        "sweep",
        SWEEP,
        &["--samples", "100000000000"],
        "sweep.samples",
        "limits.memory_mb",
    );
    // small limits: a 1 s run of one controller is about 1.2e7 flop (1001 samples x 8
    // RK4 substeps x 600 flop + the controller steps)
    let small = format!("{SWEEP}[limits]\nwork = 1e8\n");
    let (ok, err, _, _) = run("sweep-small-ok", "sweep", &small, &["--threads", "1"]);
    assert!(ok, "{err}");
    refused(
        "sweep-small",
        "sweep",
        &small,
        &["--samples", "40"],
        "sweep.samples",
        "limits.work",
    );
    refused(
        "run-small",
        "run",
        "controllers = [\"lqr\"]\n[signal]\nduration = 1.0\n[limits]\nwork = 1e6\n",
        &[],
        "truth.substeps",
        "limits.work",
    );
    let (ok, err, _, _) = run(
        "run-raised",
        "run",
        "controllers = [\"lqr\"]\n[signal]\nduration = 1.0\n[limits]\nwork = 1e8\nmemory_mb = 100\n",
        &["--no-plots"],
    );
    assert!(ok, "{err}");
    refused(
        "run-small-memory",
        "run",
        "controllers = [\"lqr\"]\n[signal]\nduration = 100.0\n[limits]\nmemory_mb = 40\n",
        &[],
        "signal.duration",
        "limits.memory_mb",
    );
    // the limits themselves are validated
    let (ok, err, out, _) = run("bad-limit", "run", "[limits]\nwork = -1\n", &[]);
    assert!(!ok && !out);
    assert!(
        err.contains("`limits.work`") && err.contains("> 0"),
        "{err}"
    );
}

#[test]
fn a_road_file_that_sets_a_huge_duration_is_refused_before_the_run() {
    let dir = tmp("road");
    std::fs::write(dir.join("road.csv"), "t,d\n0,0\n1e9,0.001\n").unwrap();
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "controllers = [\"lqr\"]\n[signal]\nkind = \"road-csv\"\npath = \"road.csv\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = Command::new(BIN)
        .args(["run", file.to_str().unwrap(), "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        // the file sets the duration: its key is named
        err.contains("`signal.path`") && err.contains("limits.work"),
        "{err}"
    );
    assert!(!out.exists());
}

fn config(name: &str) -> String {
    format!("{}/configs/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `dss-nn <args> --out <tmp>/out --quiet`: (exit code, stderr, output folder created).
fn invoke(name: &str, args: &[&str]) -> (Option<i32>, String, bool, PathBuf) {
    let out = tmp(name).join("out");
    let o = Command::new(BIN)
        .args(args)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out.exists(),
        out,
    )
}

#[test]
fn an_output_beyond_the_disk_limit_is_refused_with_the_key_that_sets_its_rows() {
    // review case (a): a component scenario at 1e-7 s used to write gigabytes of temporaries;
    // 4.12e8 rows x 16 columns x 24 bytes per controller (as many as the file has: the
    // paper run below checks the count against a written header)
    let (code, err, out, _) = invoke(
        "disk-ts",
        &[
            "run",
            &config("vrths-case1.toml"),
            "--set",
            "sample_time=1e-7",
        ],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("`sample_time`: estimated output")
            && err.contains("4.12e8 rows x 16 columns x 24 bytes")
            && err.contains("exceeds the limit of 2000 MB")
            && err.contains("raise `limits.disk_mb`"),
        "{err}"
    );
    assert!(!out, "output folder created");
    // review case (b): a record with its time column in ms, a 20 000 s test at 4096 Hz
    let dir = tmp("disk-ms");
    let mut csv = String::from("t,ag\n");
    for i in 0..2000 {
        csv.push_str(&format!(
            "{},{}\n",
            i as f64 * 10.0,
            0.1 * f64::from(i % 7 - 3)
        ));
    }
    std::fs::write(dir.join("ms.csv"), csv).unwrap();
    let text = std::fs::read_to_string(config("vrths-case1.toml"))
        .unwrap()
        .replace("../data/vrths/el-centro-1940-ns.csv", "ms.csv");
    assert!(text.contains("path = \"ms.csv\""));
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let (code, err, out, _) = invoke("disk-ms-run", &["run", file.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    // 19990 s x 4096 Hz + 1 = 8.19e7 samples
    assert!(
        err.contains("`signal.path`: estimated output")
            && err.contains("8.19e7 rows")
            && err.contains("raise `limits.disk_mb`"),
        "{err}"
    );
    assert!(!out, "output folder created");
    // raising the limit moves the refusal to the next bound: a wall-time limit
    let (code, err, out, _) = invoke(
        "disk-ms-raised",
        &[
            "run",
            file.to_str().unwrap(),
            "--set",
            "limits.disk_mb=1e9",
            "--set",
            "limits.wall_s=60",
        ],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("`signal.path`: estimated wall time") && err.contains("`limits.wall_s`"),
        "{err}"
    );
    assert!(!out);
}

/// The vRTHS sweep's rows before `lqr-nn-inverse` (the numbers below were measured with them).
const FIVE_ROWS: &str =
    "controllers=[\"pi-lead\", \"lqr\", \"lqr-nn-emod\", \"lqr-nn-composite\", \"ideal\"]";

#[test]
fn a_sweep_beyond_the_wall_limit_is_refused_and_a_long_one_is_announced() {
    // review case (c): 1e5 samples of the vRTHS sweep (its record sets the duration, which
    // the sweep's estimate used to leave out): 9.55e13 flop, about 38 h at 7e8 flop/s
    let sweep = config("vrths-case1-sweep.toml");
    let (code, err, out, _) = invoke(
        "wall-sweep",
        &[
            "sweep",
            &sweep,
            "--samples",
            "100000",
            "--set",
            "limits.wall_s=36000",
            "--set",
            FIVE_ROWS,
        ],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("`sweep.samples`: estimated wall time 38 h (9.55e13 flop at 7.00e8 flop/s)")
            && err.contains("exceeds the limit of 36000 s")
            && err.contains("raise `limits.wall_s`"),
        "{err}"
    );
    assert!(!out, "output folder created");
    // its sweep.csv: 2 x (1e5 x 5 rows) x 26 columns x 24 bytes + 50 MB of other files =
    // 674 MB, refused below that
    let (code, err, out, _) = invoke(
        "disk-sweep",
        &[
            "sweep",
            &sweep,
            "--samples",
            "100000",
            "--set",
            "limits.disk_mb=500",
            "--set",
            FIVE_ROWS,
        ],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("`sweep.samples`: estimated output 674 MB")
            && err.contains("`limits.disk_mb`"),
        "{err}"
    );
    assert!(!out);
    // a short wall limit refuses a run too, with the key of its largest item
    let (code, err, out, _) = invoke(
        "wall-run",
        &["run", &config("paper.toml"), "--set", "limits.wall_s=0.1"],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("`nn.composite.taps`: estimated wall time 2 s (1.12e9 flop")
            && err.contains("exceeds the limit of 0.1 s"),
        "{err}"
    );
    assert!(!out);
}

#[test]
fn the_paper_run_is_within_the_limits_and_prints_no_wall_time() {
    let (code, err, out, dir) = invoke("paper", &["run", &config("paper.toml"), "--no-plots"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out);
    assert!(!err.contains("estimated wall time"), "{err}");
    // the estimate bounds what was written: 20002 rows x 16 columns x 24 bytes per series
    for c in [
        "lqr",
        "lqr-nn-emod",
        "lqr-nn-param-error",
        "lqr-nn-composite",
    ] {
        let len = std::fs::metadata(dir.join(format!("timeseries-{c}.csv")))
            .unwrap()
            .len() as f64;
        assert!(len > 3e6 && len < 20002.0 * 16.0 * 24.0, "{c}: {len} bytes");
        let text = std::fs::read_to_string(dir.join(format!("timeseries-{c}.csv"))).unwrap();
        assert_eq!(text.lines().next().unwrap().split(',').count(), 16, "{c}");
    }
    // a run of more than a minute is announced on one line of stderr (here refused right
    // after by --strict, for an amplitude beyond the stroke): 1e6 samples, 5.6e10 flop
    let (code, err, out, _) = invoke(
        "long",
        &[
            "run",
            &config("paper.toml"),
            "--set",
            "signal.duration=1000",
            "--set",
            "signal.ramp_time=1000",
            "--set",
            "signal.amplitude=1",
            "--strict",
        ],
    );
    assert_eq!(code, Some(1), "{err}");
    let notes: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("estimated wall time"))
        .collect();
    assert_eq!(notes.len(), 1, "{err}");
    assert!(
        notes[0].contains("note: ")
            && notes[0].contains("about 80 s (5.60e10 flop at 7.00e8 flop/s"),
        "{err}"
    );
    assert!(!out);
}
