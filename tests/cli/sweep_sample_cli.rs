//! `dss-nn sweep <scenario> --sample K`: draw K of a sweep run as a run (time series,
//! `summary.csv`, figures, `report.md`) on the sample's rig under the nominal design. Its
//! summary rows equal the sample's rows of `sweep.csv` to the bit; `dss-nn run` on the sampled
//! scenario differs where the design depends on the drawn parameters (the LQG) and agrees where
//! it does not (`pi-lead`, `ideal`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dss_nn::scenario::Scenario;
use dss_nn::sweep::SweepTable;

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-sample-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dss(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = dss(args);
    assert!(
        o.status.success(),
        "dss-nn {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The vRTHS case-1 sweep with a 2 s ground motion (a decaying 2.5 Hz sine) and the rows
/// `pi-lead`, `lqr`, `ats`, `ideal`, written to `dir`.
fn scenario_file(dir: &Path) -> PathBuf {
    let mut csv = String::from("t,ag\n");
    for i in 0..=200 {
        let t = f64::from(i) * 0.01;
        let ag = 3.0 * (-t).exp() * (2.0 * std::f64::consts::PI * 2.5 * t).sin();
        csv.push_str(&format!("{t},{ag}\n"));
    }
    std::fs::write(dir.join("gm.csv"), csv).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let case: String = std::fs::read_to_string(root.join("configs/vrths-case1.toml"))
        .unwrap()
        .replace("../data/vrths/el-centro-1940-ns.csv", "gm.csv")
        .lines()
        .map(|l| {
            if l.starts_with("controllers = ") {
                "controllers = [\"pi-lead\", \"lqr\", \"ats\", \"ideal\"]\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    assert!(case.contains("path = \"gm.csv\"") && case.contains("\"ats\""));
    std::fs::write(dir.join("vrths-case1.toml"), case).unwrap();
    let sweep = std::fs::read_to_string(root.join("configs/vrths-case1-sweep.toml")).unwrap();
    let p = dir.join("sweep.toml");
    std::fs::write(&p, sweep).unwrap();
    p
}

/// `summary.csv`'s rows: (controller, metrics parsed).
fn summary_rows(dir: &Path) -> Vec<(String, Vec<Option<f64>>)> {
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f[1], "\"ok\"", "{line}");
            (
                f[0].to_string(),
                f[3..].iter().map(|v| v.parse::<f64>().ok()).collect(),
            )
        })
        .collect()
}

#[test]
fn a_sweep_sample_run_equals_its_rows_of_the_sweep() {
    let d = tmp("equal");
    let sc_path = scenario_file(&d);
    let base = Scenario::load(&sc_path).unwrap();
    let ids: Vec<String> = base
        .controllers
        .iter()
        .map(|c| c.id().to_string())
        .collect();
    let sweep = d.join("sweep");
    ok(&[
        "sweep",
        s(&sc_path),
        "--out",
        s(&sweep),
        "--samples",
        "3",
        "--quiet",
    ]);
    let table = SweepTable::from_csv(
        &std::fs::read_to_string(sweep.join("sweep.csv")).unwrap(),
        &ids,
        &sweep,
    )
    .unwrap();
    let k = 2;
    let one = d.join("sample");
    let stdout = ok(&["sweep", s(&sc_path), "--sample", "2", "--out", s(&one)]);
    assert!(
        stdout.contains("Sample 2 of the sweep (seed 2021)"),
        "{stdout}"
    );
    let rows = summary_rows(&one);
    assert_eq!(rows.len(), ids.len());
    for (ci, (id, metrics)) in rows.iter().enumerate() {
        let row = &table.rows[ids.len() * k + ci];
        assert_eq!((row.sample, &row.controller), (k, id));
        assert_eq!(metrics.len(), row.metrics.len());
        // every metric (ISE, RMS, J1-J9, ...) equal to the bit
        assert_eq!(metrics, &row.metrics, "{id}");
    }
    // the run's files: a time series per row, the figures, the report with the draw
    for id in &ids {
        assert!(one.join(format!("timeseries-{id}.csv")).is_file(), "{id}");
    }
    assert!(one.join("tracking.png").is_file() && one.join("tracking.svg").is_file());
    let report = std::fs::read_to_string(one.join("report.md")).unwrap();
    assert!(
        report.contains("components.transfer.beta1 = ")
            && report.contains("components.specimen.k_e = ")
            && report.contains("designed on the nominal scenario"),
        "{report}"
    );
    let run_json = std::fs::read_to_string(one.join("run.json")).unwrap();
    assert!(
        run_json.contains("\"command\": \"sweep --sample\""),
        "{run_json}"
    );

    // `dss-nn run` on the sampled scenario redesigns the LQG on the drawn transfer system:
    // a different `lqr` row; the rows without a design are the same
    let mut cfg = base.sweep.clone().unwrap();
    cfg.samples = 3;
    let sk = cfg.sample(&base, k).1.unwrap();
    let file = d.join("sampled.toml");
    std::fs::write(&file, toml::to_string(&sk).unwrap()).unwrap();
    let redesigned = d.join("redesigned");
    ok(&[
        "run",
        s(&file),
        "--out",
        s(&redesigned),
        "--quiet",
        "--no-plots",
    ]);
    for ((id, from_sample), (_, from_run)) in rows.iter().zip(summary_rows(&redesigned)) {
        if id == "lqr" {
            assert_ne!(from_sample, &from_run, "{id}");
        } else {
            assert_eq!(from_sample, &from_run, "{id}");
        }
    }
}

#[test]
fn a_sweep_sample_outside_the_sweep_or_with_shards_is_refused() {
    let d = tmp("refused");
    let sc_path = scenario_file(&d);
    let o = dss(&[
        "sweep",
        s(&sc_path),
        "--sample",
        "20",
        "--out",
        s(&d.join("x")),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--sample 20: the sweep has 20 samples (0 .. 19)"),
        "{err}"
    );
    assert!(!d.join("x").exists());
    let o = dss(&["sweep", s(&sc_path), "--sample", "1", "--shard", "1/2"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--shard") && err.contains("cannot be used with"),
        "{err}"
    );
}
