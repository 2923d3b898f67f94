//! A controller that stops early reports no metrics of the test anywhere: `summary.csv` has
//! its `diverged_at_s` and empty metric fields (the same columns as a completed run),
//! `report.md` dashes, `compare` no values and no ratios. A partial run's ISE (over a few
//! milliseconds) would otherwise rank it best.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-diverged-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dss(args: &[&str]) {
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "dss-nn {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A `summary.csv` row: controller, status, the fields after the status.
type Row = (String, String, Vec<String>);

/// `summary.csv` as (header, rows); the status field is quoted and may hold commas, so it
/// is split off first.
fn summary(dir: &Path) -> (Vec<String>, Vec<Row>) {
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            let (controller, rest) = l.split_once(",\"").unwrap();
            let (status, rest) = rest.split_once("\",").unwrap();
            let fields = rest.split(',').map(String::from).collect();
            (controller.to_string(), status.to_string(), fields)
        })
        .collect();
    (header, rows)
}

#[test]
fn diverged_rows_have_empty_metrics_in_summary_report_and_compare() {
    let d = tmp("run");
    let scenario = d.join("short.toml");
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml");
    std::fs::write(
        &scenario,
        format!(
            "include = {:?}\nname = \"short\"\n[signal]\nduration = 1.0\nramp_time = 1.0\n",
            s(&paper)
        ),
    )
    .unwrap();
    let (ok, div, cmp) = (d.join("ok"), d.join("div"), d.join("cmp"));
    dss(&[
        "run",
        s(&scenario),
        "--out",
        s(&ok),
        "--quiet",
        "--no-plots",
    ]);
    // a weight bound the first updates exceed: every NN row stops within 0.1 s
    dss(&[
        "run",
        s(&scenario),
        "--out",
        s(&div),
        "--quiet",
        "--no-plots",
        "--set",
        "nn.weight_bound=1e-6",
    ]);
    let (h_ok, rows_ok) = summary(&ok);
    let (h_div, rows_div) = summary(&div);
    // the columns follow the scenario, not the outcome
    assert_eq!(h_ok, h_div);
    assert_eq!(
        &h_ok[..4],
        ["controller", "status", "diverged_at_s", "ise_y1"]
    );
    assert_eq!(rows_div.len(), 4);
    for ((c, status, f), (c_ok, status_ok, f_ok)) in rows_div.iter().zip(&rows_ok) {
        assert_eq!(c, c_ok);
        assert_eq!(status_ok, "ok");
        assert_eq!(f_ok[0], "", "{c}: a completed run has no diverged_at_s");
        assert!(
            f_ok[1..4].iter().all(|v| v.parse::<f64>().is_ok()),
            "{c}: {f_ok:?}"
        );
        assert_eq!(f.len(), f_ok.len());
        if c == "lqr" {
            assert_eq!(f, f_ok, "lqr has no compensator and is unchanged");
            continue;
        }
        assert!(status.starts_with("diverged at t = "), "{c}: {status}");
        let t: f64 = f[0].parse().unwrap();
        assert!(t > 0.0 && t < 0.1, "{c}: diverged_at_s = {t}");
        assert!(f[1..].iter().all(String::is_empty), "{c}: {f:?}");
    }
    let report = std::fs::read_to_string(div.join("report.md")).unwrap();
    let line = report
        .lines()
        .find(|l| l.starts_with("| lqr-nn-emod |"))
        .unwrap();
    let cells: Vec<&str> = line.split(" | ").collect();
    assert!(
        cells[1..cells.len() - 1].iter().all(|c| *c == "-"),
        "{line}"
    );
    assert!(line.contains("diverged at t = "), "{line}");

    dss(&[
        "compare",
        s(&ok),
        s(&div),
        "--out",
        s(&cmp),
        "--quiet",
        "--no-plots",
    ]);
    let compare = std::fs::read_to_string(cmp.join("compare.csv")).unwrap();
    let row = |c: &str, m: &str| -> Vec<String> {
        let prefix = format!("{c},{m},");
        let l = compare.lines().find(|l| l.starts_with(&prefix)).unwrap();
        l[prefix.len()..].split(',').map(String::from).collect()
    };
    // ok value, no value, no ratio
    let ise = row("lqr-nn-emod", "ise_total");
    assert!(
        ise[0].parse::<f64>().is_ok() && ise[1].is_empty() && ise[2].is_empty(),
        "{ise:?}"
    );
    let lqr = row("lqr", "ise_total");
    assert_eq!(lqr[2].parse::<f64>().unwrap(), 1.0, "{lqr:?}");
}

#[test]
fn criteria_columns_stay_when_every_row_diverges() {
    // vRTHS case 1 with only NN rows and a weight bound they exceed at once: the J1-J9
    // columns of a scenario with a reference structure are there, empty
    let d = tmp("vrths");
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/vrths-case1.toml");
    let out = d.join("out");
    // every row stopped: exit code 3, the files written
    let (code, err) = run_code(
        &case,
        &out,
        &[
            "--controllers",
            "lqr-nn-emod,lqr-nn-composite",
            "--set",
            "nn.weight_bound=1e-12",
        ],
    );
    assert_eq!(code, Some(3), "{err}");
    let (h, rows) = summary(&out);
    assert!(
        h.ends_with(&["j1_ms", "j2", "j3", "j4", "j5", "j6", "j7", "j8", "j9"].map(String::from)),
        "{h:?}"
    );
    assert_eq!(rows.len(), 2);
    for (c, status, f) in rows {
        assert!(status.starts_with("diverged"), "{c}: {status}");
        assert_eq!(f.len(), h.len() - 2);
        assert!(f[1..].iter().all(String::is_empty), "{c}: {f:?}");
    }
}

/// `dss-nn run ... --quiet --no-plots [extra]`: (exit code, stderr).
fn run_code(scenario: &Path, out: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(BIN)
        .args(["run", s(scenario), "--out", s(out), "--quiet", "--no-plots"])
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_run_whose_rows_all_stopped_exits_with_3_and_fail_on_row_failure_makes_any_do() {
    let d = tmp("codes");
    let scenario = d.join("short.toml");
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml");
    std::fs::write(
        &scenario,
        format!(
            "include = {:?}\nname = \"short\"\n[signal]\nduration = 0.5\nramp_time = 0.5\n",
            s(&paper)
        ),
    )
    .unwrap();
    // the NN rows exceed this weight bound with their first updates; lqr completes
    let bound = ["--set", "nn.weight_bound=1e-12"];
    let only_nn = ["--controllers", "lqr-nn-emod,lqr-nn-param-error"];
    let every = [&bound[..], &only_nn[..]].concat();
    let (code, err) = run_code(&scenario, &d.join("all"), &every);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("2 of 2 rows stopped early or failed"), "{err}");
    // the files are written all the same
    let (_, rows) = summary(&d.join("all"));
    assert_eq!(rows.len(), 2);
    assert!(
        rows.iter().all(|(_, st, _)| st.starts_with("diverged")),
        "{rows:?}"
    );
    // one row of three stopped: a success, unless asked otherwise
    let mixed = [&bound[..], &["--controllers", "lqr,lqr-nn-emod"][..]].concat();
    let (code, err) = run_code(&scenario, &d.join("mixed"), &mixed);
    assert_eq!(code, Some(0), "{err}");
    let strict = [&mixed[..], &["--fail-on-row-failure"][..]].concat();
    let (code, err) = run_code(&scenario, &d.join("mixed-strict"), &strict);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("1 of 2 rows stopped early or failed"), "{err}");
    assert!(d.join("mixed-strict").join("summary.csv").is_file());
    // nothing stopped: --fail-on-row-failure changes nothing
    let (code, err) = run_code(
        &scenario,
        &d.join("fine"),
        &["--controllers", "lqr", "--fail-on-row-failure"],
    );
    assert_eq!(code, Some(0), "{err}");
}
