//! The time-series columns of a component plant, from outside: `f_m1` (the interface force
//! the numerical substructure receives) and `u_da1` (the command after the D/A converter) of
//! a `run` of `configs/vrths-case1.toml` on the first 10 s of its record, checked against
//! quantities reconstructed independently from the other columns; and their absence from a
//! QM run.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");
const TS: f64 = 1.0 / 4096.0;
/// The specimen of `vrths-case1.toml`: `m_e`, `k_e`, `zeta_e`.
const M_E: f64 = 29.13;
const K_E: f64 = 1.19e6;
const ZETA_E: f64 = 0.0097;
/// The D/A converter of `vrths-case1.toml`'s `[truth]`.
const COMMAND_SPAN: f64 = 3.8;
const COMMAND_QUANTUM: f64 = 3.814697265625e-6;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-columns-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `vrths-case1.toml` on the first 10 s of its record (El Centro's strong motion is inside),
/// written into `dir`.
fn short_vrths(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let record = std::fs::read_to_string(root.join("data/vrths/el-centro-1940-ns.csv")).unwrap();
    let head: Vec<&str> = record.lines().take(502).collect();
    std::fs::write(dir.join("record.csv"), head.join("\n") + "\n").unwrap();
    let text = std::fs::read_to_string(root.join("configs/vrths-case1.toml")).unwrap();
    let text = text.replace(
        "path = \"../data/vrths/el-centro-1940-ns.csv\"",
        "path = \"record.csv\"",
    );
    assert!(text.contains("path = \"record.csv\""));
    let p = dir.join("short.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn run(scenario: &Path, out: &Path, extra: &[&str]) {
    let o = Command::new(BIN)
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--controllers", "lqr,ideal"])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The columns of a CSV of numbers by name (and the header in file order).
fn columns(path: &Path) -> (Vec<String>, HashMap<String, Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for line in lines {
        for (c, v) in cols.iter_mut().zip(line.split(',')) {
            c.push(v.parse().unwrap());
        }
    }
    let map = header.iter().cloned().zip(cols).collect();
    (header, map)
}

/// The specimen force `m_e ẍ + c_e ẋ + k_e x` of the displacement `x`, by central
/// differences at every inner sample (`None` at the ends).
fn specimen_force(x: &[f64]) -> Vec<Option<f64>> {
    let c_e = 2.0 * ZETA_E * (K_E * M_E).sqrt();
    (0..x.len())
        .map(|j| {
            (j >= 1 && j + 1 < x.len()).then(|| {
                let a = (x[j + 1] - 2.0 * x[j] + x[j - 1]) / (TS * TS);
                let v = (x[j + 1] - x[j - 1]) / (2.0 * TS);
                M_E * a + c_e * v + K_E * x[j]
            })
        })
        .collect()
}

/// `f_m[k] - F[k - lag]` wherever `F[k - lag]` is known.
fn residuals(f_m: &[f64], force: &[Option<f64>], lag: usize) -> Vec<f64> {
    (lag..f_m.len())
        .filter_map(|k| force[k - lag].map(|f| f_m[k] - f))
        .collect()
}

fn mean_std(r: &[f64]) -> (f64, f64) {
    let n = r.len() as f64;
    let m = r.iter().sum::<f64>() / n;
    (
        m,
        (r.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt(),
    )
}

#[test]
fn a_component_run_writes_the_fed_back_force_and_the_d_a_command() {
    let dir = tmp("vrths");
    let sc = short_vrths(&dir);

    // noise-free sensors: the load cell reads the specimen's force, which the specimen
    // displacement z2 gives independently; force_delay_samples = 1 feeds the reading of the
    // sample before
    let clean = dir.join("clean");
    run(
        &sc,
        &clean,
        &[
            "--set",
            "sensors.lvdt_noise_power=0",
            "--set",
            "sensors.load_cell_noise_power=0",
            "--set",
            "sensors.lvdt_quantum=0",
        ],
    );
    let (header, ts) = columns(&clean.join("timeseries-lqr.csv"));
    // as many columns as the output estimate counts (`limits_cli`: 4.12e8 rows x 16 columns)
    assert_eq!(header.len(), 16, "{header:?}");
    assert!(
        header.ends_with(&["xr_3".into(), "f_m1".into(), "u_da1".into()]),
        "{header:?}"
    );
    let f_m = &ts["f_m1"];
    assert_eq!(f_m.len(), 40_961);
    assert_eq!(f_m[0], 0.0, "nothing was read before the first sample");
    let force = specimen_force(&ts["z2_1"]);
    let peak = force.iter().flatten().fold(0.0_f64, |m, f| m.max(f.abs()));
    assert!(peak > 1000.0, "peak specimen force {peak} N");
    let worst = |lag| {
        residuals(f_m, &force, lag)
            .iter()
            .fold(0.0_f64, |m, r| m.max(r.abs()))
    };
    // measured 0.006 N at lag 1 (the finite differences' error), 26 N at lags 0 and 2
    assert!(worst(1) < 1e-4 * peak, "lag 1: {} N of {peak} N", worst(1));
    assert!(worst(0) > 100.0 * worst(1) && worst(2) > 100.0 * worst(1));

    // the D/A converter: saturation at ±3.8 (not reached), then the 2^-18 quantizer, exactly
    let (u, u_da) = (&ts["u1"], &ts["u_da1"]);
    assert!(u.iter().all(|v| v.abs() < COMMAND_SPAN));
    assert!(u.iter().any(|&v| v != 0.0));
    for (k, (&u, &da)) in u.iter().zip(u_da).enumerate() {
        let expected =
            COMMAND_QUANTUM * (u.clamp(-COMMAND_SPAN, COMMAND_SPAN) / COMMAND_QUANTUM).round();
        assert_eq!(da.to_bits(), expected.to_bits(), "row {k}: u = {u}");
        assert!((da - u).abs() <= 0.5 * COMMAND_QUANTUM);
    }

    // with the benchmark's noise: the ideal row's specimen follows y_n1 = z1 exactly, so the
    // fed-back force is that motion's force of the sample before plus load-cell noise of
    // sigma = sqrt(1.16e-3 N² s / ts) = 2.18 N (measured: std 2.196 N, mean 0.016 N)
    let noisy = dir.join("noisy");
    run(&sc, &noisy, &[]);
    let (_, ideal) = columns(&noisy.join("timeseries-ideal.csv"));
    let force = specimen_force(&ideal["z1_1"]);
    let (m, s) = mean_std(&residuals(&ideal["f_m1"], &force, 1));
    let sigma = (1.16e-3_f64 / TS).sqrt();
    assert!((s / sigma - 1.0).abs() < 0.05, "std {s} N, sigma {sigma} N");
    assert!(m.abs() < 0.1, "mean {m} N");
    // the ideal transfer system has no converter: its command passes unchanged
    assert_eq!(ideal["u_da1"], ideal["u1"]);

    // the tracking and floor figures: per controller the whole record, then the strong
    // motion (|a_g| >= 20 % of its peak: 5.93 s to the record's end here), in two columns
    for stem in ["tracking", "floor-1", "floor-3"] {
        let svg = std::fs::read_to_string(noisy.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("width=\"2100\"") && svg.contains("height=\"660\""),
            "{stem}"
        );
        for text in [
            "(a) LQR alone: whole record",
            "(b) LQR alone: strong motion 5.93 - 9.98 s (|a",
            "(d) ideal transfer system (reference row): strong motion",
            "≥ 20 % of its peak)",
        ] {
            assert!(svg.contains(text), "{stem}: {text}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_qm_run_has_no_component_columns() {
    let dir = tmp("qm");
    let sc = dir.join("short.toml");
    std::fs::write(
        &sc,
        "name = \"short\"\ncontrollers = [\"lqr\"]\n[signal]\nkind = \"chirp\"\nduration = 0.5\nramp_time = 0.5\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = Command::new(BIN)
        .args(["run", sc.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .arg("--no-plots")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, _) = columns(&out.join("timeseries-lqr.csv"));
    assert_eq!(
        header.join(","),
        "t,d1,d2,z1_1,z1_2,z2_1,z2_2,y1,y2,u1,u2,uf1,uf2,uf_active,ise_y1,ise_y2"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
