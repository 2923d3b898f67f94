//! Self-describing, repeatable runs from outside: the resolved scenario reproduces the run's
//! numbers byte for byte, `run.json` records the version and the command line, an unnamed
//! scenario is named after its file, the report's headings come from the actual signal and
//! rig, a rerun leaves no stale file and never deletes one dss-nn did not write; and
//! `dss-nn compare` on two runs.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-prov-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dss(args: &[&str]) -> Output {
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "dss-nn {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// The paper scenario (every controller, the rigid-body rig with its mismatch) shortened
/// to a 1.5 s chirp, written to `dir/<file>`.
fn short_paper(dir: &Path, file: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml"))
            .unwrap()
            .replace("duration = 20.0 ", "duration = 1.5 ")
            .replace("ramp_time = 20.0 ", "ramp_time = 1.5 ");
    assert!(text.contains("duration = 1.5 "));
    let p = dir.join(file);
    std::fs::write(&p, edit(text)).unwrap();
    p
}

#[test]
fn the_resolved_scenario_reproduces_the_run_byte_for_byte() {
    let d = tmp("resolved");
    // a scenario that relies on defaults, a derived name, "auto" and a road file
    std::fs::create_dir_all(d.join("roads")).unwrap();
    let road: String = (0..=150)
        .map(|k| format!("{},{}\n", k as f64 * 0.01, 1e-3 * (k as f64 * 0.3).sin()))
        .collect();
    std::fs::write(d.join("roads/r.csv"), format!("t,d\n{road}")).unwrap();
    let sc = d.join("road-check.toml");
    std::fs::write(
        &sc,
        "controllers = [\"lqr\", \"lqr-nn-emod\", \"lqr-nn-composite\"]\n\
         [signal]\nkind = \"road-csv\"\npath = \"roads/r.csv\"\nwheelbase = 0.5\n\
         [truth.actuator]\nlag = [0.002, 0.002]\ndelay_samples = 1\n\
         [nn.composite]\ninput_scale = \"auto\"\n",
    )
    .unwrap();
    let (a, b) = (d.join("a"), d.join("b"));
    dss(&["run", s(&sc), "--out", s(&a), "--quiet", "--no-plots"]);
    // run the resolved file from another working directory into another folder
    let resolved = a.join("scenario.resolved.toml");
    let o = Command::new(BIN)
        .current_dir(std::env::temp_dir())
        .args(["run", s(&resolved), "--out", s(&b), "--quiet", "--no-plots"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let data: Vec<String> = names(&a)
        .into_iter()
        .filter(|n| n.ends_with(".csv"))
        .collect();
    // three time series, summary.csv and two adaptation histories
    assert_eq!(data.len(), 6, "{data:?}");
    for f in &data {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs when run from the resolved scenario"
        );
    }
    // resolving the resolved scenario changes nothing but the header comment
    let body = |p: &Path| {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip_while(|l| l.starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(body(&resolved), body(&b.join("scenario.resolved.toml")));
    let text = std::fs::read_to_string(&resolved).unwrap();
    assert!(text.contains("name = \"road-check\""), "{text}");
    assert!(!text.contains("\"auto\""));
    assert!(text.contains("[limits]") && text.contains("substeps = 8"));
    let road_abs = std::fs::canonicalize(d.join("roads/r.csv")).unwrap();
    assert!(text.contains(&road_abs.display().to_string()), "{text}");
}

#[test]
fn run_json_records_the_version_command_line_and_test() {
    let d = tmp("json");
    let sc = short_paper(&d, "p.toml", |t| t);
    let out = d.join("out");
    dss(&["run", s(&sc), "--out", s(&out), "--quiet", "--no-plots"]);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(v["dss_nn_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["command"], "run");
    let argv: Vec<&str> = v["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert_eq!(
        &argv[1..],
        ["run", s(&sc), "--out", s(&out), "--quiet", "--no-plots"]
    );
    assert_eq!(v["scenario"], "paper");
    assert_eq!(v["scenario_file"], s(&sc));
    assert!(
        v["excitation"]
            .as_str()
            .unwrap()
            .starts_with("chirp 10 → 2 Hz, 2.5 mm, 1.5 s")
    );
    assert!(v["rig"].as_str().unwrap().contains("delay 1 sample"));
}

#[test]
fn an_unnamed_scenario_is_named_after_its_file_and_the_report_after_its_test() {
    let d = tmp("unnamed");
    let sc = d.join("my road.toml");
    std::fs::write(
        &sc,
        "controllers = [\"lqr\"]\n[signal]\nkind = \"road-iso8608\"\nclass = \"C\"\nspeed = 5.0\n\
         duration = 1.0\n",
    )
    .unwrap();
    let o = Command::new(BIN)
        .current_dir(&d)
        .args(["run", "my road.toml", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = d.join("out/my-road");
    assert!(
        out.join("summary.csv").is_file(),
        "{:?}",
        names(&d.join("out"))
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.starts_with("# DSS test `my-road`"), "{report}");
    assert!(
        report.contains("## Test: ISO 8608 class C random road at 5 m/s, 1 s (seed 1)"),
        "{report}"
    );
    assert!(
        report.contains("rigid-body truth: 8 RK4 substeps"),
        "{report}"
    );
    assert!(!report.contains("10 → 2 Hz"), "{report}");
}

#[test]
fn a_rerun_removes_the_stale_files_of_dss_nn_and_nothing_else() {
    let d = tmp("rerun");
    let all = short_paper(&d, "all.toml", |t| t);
    let two = short_paper(&d, "two.toml", |t| {
        t.replace(
            "controllers = [\"lqr\", \"lqr-nn-emod\", \"lqr-nn-param-error\", \"lqr-nn-composite\"]",
            "controllers = [\"lqr\", \"lqr-nn-emod\"]",
        )
    });
    let out = d.join("out");
    dss(&["run", s(&all), "--out", s(&out), "--quiet"]);
    let first = names(&out);
    assert!(first.contains("timeseries-lqr-nn-composite.csv"));
    assert!(first.contains("compensation-lqr-nn-param-error.png"));
    // files of the user's next to the run's
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("timeseries-extra.csv"), "mine too").unwrap();
    std::fs::create_dir(out.join("figures")).unwrap();
    dss(&["run", s(&two), "--out", s(&out), "--quiet"]);
    let second = names(&out);
    for gone in [
        "timeseries-lqr-nn-composite.csv",
        "timeseries-lqr-nn-param-error.csv",
        "compensation-lqr-nn-composite.png",
        "compensation-lqr-nn-composite.svg",
        "compensation-lqr-nn-param-error.png",
    ] {
        assert!(!second.contains(gone), "{gone} left behind");
    }
    for kept in ["notes.txt", "timeseries-extra.csv", "figures"] {
        assert!(second.contains(kept), "{kept} of the user was removed");
    }
    let manifest = std::fs::read_to_string(out.join("manifest.txt")).unwrap();
    let listed: BTreeSet<String> = manifest
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect();
    let ours: BTreeSet<String> = second
        .iter()
        .filter(|n| {
            ![
                "notes.txt",
                "timeseries-extra.csv",
                "figures",
                "manifest.txt",
            ]
            .contains(&n.as_str())
        })
        .cloned()
        .collect();
    assert_eq!(listed, ours);
    // and with --no-plots, the plots of the earlier run go too
    dss(&["run", s(&two), "--out", s(&out), "--quiet", "--no-plots"]);
    assert!(
        names(&out)
            .iter()
            .all(|n| !n.ends_with(".png") && !n.ends_with(".svg"))
    );
    assert!(out.join("notes.txt").is_file());
}

/// The `summary.csv` value of `controller`, `column` in `dir`.
fn summary_value(dir: &Path, controller: &str, column: &str) -> f64 {
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let mut lines = text.lines();
    let h: Vec<&str> = lines.next().unwrap().split(',').collect();
    let j = h.iter().position(|c| *c == column).unwrap();
    let row = lines
        .find(|l| l.starts_with(&format!("{controller},")))
        .unwrap();
    // the status field is quoted and has no comma for an `ok` run
    row.split(',').nth(j).unwrap().parse().unwrap()
}

#[test]
fn compare_puts_two_runs_side_by_side_with_ratios_and_overlays() {
    let d = tmp("compare");
    let a = short_paper(&d, "stiff.toml", |t| {
        t.replace("name = \"paper\"\n", "name = \"stiff\"\n")
    });
    let b = short_paper(&d, "soft.toml", |t| {
        t.replace("name = \"paper\"\n", "name = \"soft\"\n")
            .replace(
                "stiffness_scale = [1.0, 1.0]",
                "stiffness_scale = [0.8, 0.8]",
            )
    });
    let (ra, rb, cmp) = (d.join("ra"), d.join("rb"), d.join("cmp"));
    dss(&["run", s(&a), "--out", s(&ra), "--quiet", "--no-plots"]);
    dss(&["run", s(&b), "--out", s(&rb), "--quiet", "--no-plots"]);
    let o = dss(&["compare", s(&ra), s(&rb), "--out", s(&cmp)]);
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("ratios to `stiff`"), "{stdout}");
    assert!(stdout.contains("soft / stiff"), "{stdout}");
    for f in [
        "compare.csv",
        "compare.md",
        "compare-dss-error-y1.png",
        "compare-dss-error-y2.svg",
        "compare-ise.png",
        "compare-ise.svg",
        "run.json",
        "manifest.txt",
    ] {
        assert!(cmp.join(f).is_file(), "{f} missing");
    }
    // the ratio column is the quotient of the two summaries, as f64
    let csv = std::fs::read_to_string(cmp.join("compare.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "controller,metric,stiff,soft,soft/stiff"
    );
    let mut checked = 0;
    for c in [
        "lqr",
        "lqr-nn-emod",
        "lqr-nn-param-error",
        "lqr-nn-composite",
    ] {
        for m in ["ise_total", "ise_y1", "rms_y2", "max_abs_uf"] {
            let row: Vec<&str> = csv
                .lines()
                .find(|l| l.starts_with(&format!("{c},{m},")))
                .unwrap()
                .split(',')
                .collect();
            let (va, vb) = (summary_value(&ra, c, m), summary_value(&rb, c, m));
            assert_eq!(row[2].parse::<f64>().unwrap(), va);
            assert_eq!(row[3].parse::<f64>().unwrap(), vb);
            if va != 0.0 {
                assert_eq!(row[4].parse::<f64>().unwrap(), vb / va, "{c} {m}");
                checked += 1;
            } else {
                assert_eq!(row[4], "", "{c} {m}: ratio to 0");
            }
        }
    }
    assert!(checked >= 13, "{checked}");
    // the softer struts change the result
    assert_ne!(
        summary_value(&ra, "lqr", "ise_total"),
        summary_value(&rb, "lqr", "ise_total")
    );
    let md = std::fs::read_to_string(cmp.join("compare.md")).unwrap();
    assert!(md.contains("![DSS error y₁ per controller: stiff vs soft](compare-dss-error-y1.png)"));
    // one curve per run on every controller's panel, the legend names both runs
    let svg = std::fs::read_to_string(cmp.join("compare-ise.svg")).unwrap();
    assert!(svg.contains("\nstiff\n</text>") && svg.contains("\nsoft\n</text>"));
    assert!(svg.contains("stroke=\"#1F77B4\"") && svg.contains("stroke=\"#FF7F0E\""));
    assert!(svg.contains("(d) lqr-nn-composite"));
    // one run is not a comparison; a folder without summary.csv is named
    let o = Command::new(BIN)
        .args(["compare", s(&ra), s(&d), "--out", s(&cmp)])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("summary.csv"), "{err}");
    let o = Command::new(BIN)
        .args(["compare", s(&ra)])
        .output()
        .unwrap();
    assert!(!o.status.success());
}
