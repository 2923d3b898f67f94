//! The binary from outside: exit codes, messages and what is (not) written.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dss-nn"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Runs `dss-nn run <file>` on `text` and returns (exit ok, stderr, output dir existed after).
fn run_text(name: &str, text: &[u8]) -> (bool, String, bool) {
    let dir = tmp(name);
    let file = dir.join("scenario.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = bin()
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out.exists(),
    )
}

fn rejected(name: &str, text: &str, must_contain: &[&str]) {
    let (ok, err, out) = run_text(name, text.as_bytes());
    assert!(!ok, "{name}: accepted");
    assert!(!out, "{name}: output directory was created");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("Error:")).count(),
        1,
        "{name}: {err}"
    );
    assert!(
        err.contains("scenario.toml"),
        "{name}: message does not name the file: {err}"
    );
    for m in must_contain {
        assert!(err.contains(m), "{name}: {err:?} does not contain {m:?}");
    }
}

#[test]
fn bad_scenarios_are_rejected_with_the_key_and_nothing_is_written() {
    rejected("syntax", "name = \"x\"\nsample_time = = 1\n", &["line 2"]);
    rejected("empty", "  \n", &["empty"]);
    rejected(
        "unknown-top",
        "name = \"x\"\ncolour = 3\n",
        &["unknown field `colour`"],
    );
    rejected(
        "unknown-rig",
        "[rig]\nmass = 3\n",
        &["unknown field `mass`"],
    );
    rejected(
        "unknown-nested",
        "[truth]\nmodel = \"rigid-body\"\n[truth.body]\nmass = 2\n",
        &["unknown field `mass`"],
    );
    rejected(
        "unknown-nn",
        "[nn.emod]\ngama = 3\n",
        &["unknown field `gama`"],
    );
    rejected("wrong-type", "[rig]\nm3 = \"heavy\"\n", &["m3", "line 2"]);
    rejected("negative", "[rig]\nm3 = -1.0\n", &["`rig.m3`", "> 0"]);
    rejected("nan", "sample_time = nan\n", &["`sample_time`", "finite"]);
    rejected("lengths", "[rig]\nl1 = 0.7\n", &["`rig.l`", "L1 + L2"]);
    rejected("controller", "controllers = [\"pid\"]\n", &["pid"]);
    rejected("no-controllers", "controllers = []\n", &["`controllers`"]);
    rejected("truth-name", "[truth]\nmodel = \"rubber\"\n", &["rubber"]);
    rejected("signal-name", "[signal]\nkind = \"noise\"\n", &["noise"]);
    rejected(
        "substeps",
        "[truth]\nmodel = \"rigid-body\"\nsubsteps = 0\n",
        &["`truth.substeps`"],
    );
    rejected(
        "gain",
        "[truth]\nmodel = \"rigid-body\"\n[truth.actuator]\ngain = [40.0, -1.0]\n",
        &["`truth.actuator.gain[1]`"],
    );
    rejected(
        "noise",
        "[sensors]\nlvdt_noise_std = -1e-6\n",
        &["`sensors.lvdt_noise_std`"],
    );
    rejected("taps", "[nn.basis]\ntaps = 0\n", &["`nn.basis.taps`"]);
    // the design model's state is not the QM rig's: the real true state does not exist here
    rejected(
        "true-state-qm",
        "[nn]\nstate_estimate = \"true-state\"\n",
        &["`nn.state_estimate`", "model-state"],
    );
    // an unknown source names the three that exist
    rejected(
        "state-estimate-name",
        "[nn]\nstate_estimate = \"truestate\"\n",
        &["model-state"],
    );
    rejected("tf-missing", "plant = \"tf\"\n", &["`tf`"]);
    rejected(
        "tf-dims",
        "plant = \"tf\"\n[truth]\nmodel = \"dss-linear\"\n[tf]\ng1 = [[{ num = [1.0], den = [1.0, 1.0] }]]\ng0 = [[{ num = [1.0], den = [1.0, 1.0] }, { num = [1.0], den = [1.0, 2.0] }]]\ng2 = [[{ num = [1.0], den = [1.0, 3.0] }]]\n",
        &["columns"],
    );
    rejected(
        "tf-improper",
        "plant = \"tf\"\n[truth]\nmodel = \"dss-linear\"\n[tf]\ng1 = [[{ num = [1.0, 0.0], den = [1.0, 1.0] }]]\ng0 = [[{ num = [1.0], den = [1.0, 1.0] }]]\ng2 = [[{ num = [1.0], den = [1.0, 3.0] }]]\n",
        &["`tf.g1[0][0]`", "strictly proper"],
    );
    rejected(
        "tf-truth",
        "plant = \"tf\"\n[tf]\ng1 = [[{ num = [1.0], den = [1.0, 1.0] }]]\ng0 = [[{ num = [1.0], den = [1.0, 1.0] }]]\ng2 = [[{ num = [1.0], den = [1.0, 3.0] }]]\n",
        &["dss-linear"],
    );
}

#[test]
fn binary_and_missing_files_are_rejected() {
    let (ok, err, out) = run_text("binary", &[0xff, 0xfe, 0x00, 0x81, 0x12]);
    assert!(!ok && !out);
    assert!(err.contains("UTF-8"), "{err}");
    let dir = tmp("missing");
    let o = bin()
        .args(["run", dir.join("nope.toml").to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("nope.toml") && err.contains("cannot read"),
        "{err}"
    );
    assert!(!dir.join("out").exists());
}

#[test]
fn bad_road_csv_is_rejected_with_file_and_line() {
    let dir = tmp("road");
    std::fs::write(dir.join("road.csv"), "t,d\n0,0\n0.5,NaN\n1.0,0.001\n").unwrap();
    let scenario = "[signal]\nkind = \"road-csv\"\npath = \"road.csv\"\n";
    std::fs::write(dir.join("scenario.toml"), scenario).unwrap();
    let o = bin()
        .arg("run")
        .arg(dir.join("scenario.toml"))
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("road.csv") && err.contains("line 3"), "{err}");
    assert!(!dir.join("out").exists());
}

#[test]
fn design_writes_bode_and_json_for_the_listed_frequencies() {
    let dir = tmp("design");
    let o = bin()
        .args([
            "design",
            repo("configs/paper.toml").to_str().unwrap(),
            "--out",
        ])
        .arg(&dir)
        .args(["--freq-hz", "0.1,1,10"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bode = std::fs::read_to_string(dir.join("bode.csv")).unwrap();
    let mut lines = bode.lines();
    assert_eq!(
        lines.next().unwrap(),
        "system,output,input,freq_hz,magnitude,phase_deg"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 4 systems x 2 x 2 entries x 3 frequencies.
    assert_eq!(rows.len(), 48);
    for r in &rows {
        let phase: f64 = r[5].parse().unwrap();
        assert!(phase > -180.0 && phase <= 180.0);
        assert!(r[4].parse::<f64>().unwrap() >= 0.0);
    }
    let systems: std::collections::BTreeSet<_> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(
        systems.into_iter().collect::<Vec<_>>(),
        ["G1", "Gu", "K_d", "K_y"]
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("design.json")).unwrap()).unwrap();
    assert_eq!(json["dimensions"]["augmented_states"], 16);
    assert_eq!(json["dimensions"]["closed_loop_states"], 32);
    assert_eq!(json["closed_loop_poles"].as_array().unwrap().len(), 32);
    assert!(json["matching_residual"].as_f64().unwrap() > 0.0);
    let bad = bin()
        .args([
            "design",
            repo("configs/paper.toml").to_str().unwrap(),
            "--out",
        ])
        .arg(dir.join("bad"))
        .args(["--freq-hz", "1,-2"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--freq-hz"));
    assert!(!dir.join("bad").exists());
}

#[test]
fn design_of_a_discrete_scenario_prints_and_writes_both_controllers_on_its_sampled_problem() {
    // the values against the library (`design::SampledLqProblem`, tests/design/lq_eval.rs)
    let dir = tmp("design-discrete");
    let o = bin()
        .args([
            "design",
            repo("configs/paper-discrete.toml").to_str().unwrap(),
            "--no-plots",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("own cost 4.210034e-2 per sample"),
        "{stdout}"
    );
    assert!(
        stdout.contains("own cost 4.269636e-2 per sample"),
        "{stdout}"
    );
    assert!(stdout.contains("first 2 samples"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("design.json")).unwrap()).unwrap();
    let c = &json["discrete_design"]["sampled_comparison"];
    assert_eq!(c["freq_hz"].as_array().unwrap().len(), 6);
    let ctrls = c["controllers"].as_array().unwrap();
    assert_eq!(ctrls.len(), 2);
    let sc = dss_nn::scenario::Scenario::load(&repo("configs/paper-discrete.toml")).unwrap();
    let setup = dss_nn::sim::Setup::new(&sc).unwrap();
    let dd = setup.discrete().unwrap();
    let pb = dd.lq_problem();
    let want = [dd.controller(), setup.design().discretize(1e-3).unwrap()];
    for (e, ctrl) in ctrls.iter().zip(&want) {
        assert_eq!(e["cost"].as_f64().unwrap(), pb.lq_cost(ctrl).unwrap().total);
        assert_eq!(
            e["d_pulse_cost"].as_f64().unwrap(),
            pb.d_pulse_cost(ctrl).unwrap().total
        );
        assert_eq!(
            e["h2_d_to_y"].as_f64().unwrap(),
            pb.h2_d_to_y(ctrl).unwrap()
        );
        assert_eq!(e["sigma_max_d_to_y"].as_array().unwrap().len(), 6);
    }
    // the continuous design has no such comparison
    let p = tmp("design-continuous");
    let o = bin()
        .args([
            "design",
            repo("configs/paper.toml").to_str().unwrap(),
            "--no-plots",
            "--out",
        ])
        .arg(&p)
        .output()
        .unwrap();
    assert!(o.status.success());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("design.json")).unwrap()).unwrap();
    assert!(json.get("discrete_design").is_none());
}

#[test]
fn msd_tf_scenario_designs_and_runs() {
    let dir = tmp("msd");
    let o = bin()
        .args([
            "run",
            repo("configs/msd.toml").to_str().unwrap(),
            "--quiet",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    assert!(
        summary.starts_with("controller,status,diverged_at_s,ise_y1,ise_total,"),
        "{summary}"
    );
    assert_eq!(summary.lines().count(), 3);
    let ts = std::fs::read_to_string(dir.join("timeseries-lqr.csv")).unwrap();
    assert!(
        ts.starts_with("t,d1,z1_1,z2_1,y1,u1,uf1,uf_active,ise_y1\n"),
        "{}",
        &ts[..80]
    );
    assert_eq!(ts.lines().count(), 10_002);
}

#[test]
fn same_scenario_and_seed_give_byte_identical_files() {
    let dir = tmp("determinism");
    let paper = std::fs::read_to_string(repo("configs/paper.toml")).unwrap();
    let short = paper
        .replace("duration = 20.0", "duration = 3.0")
        .replace("ramp_time = 20.0", "ramp_time = 3.0");
    std::fs::write(dir.join("s.toml"), short).unwrap();
    let mut outputs = Vec::new();
    for run in ["a", "b"] {
        let o = bin()
            .arg("run")
            .arg(dir.join("s.toml"))
            .arg("--quiet")
            .arg("--out")
            .arg(dir.join(run))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let mut files: Vec<_> = std::fs::read_dir(dir.join(run))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
            .collect();
        files.sort();
        outputs.push(
            files
                .iter()
                .map(|p| (p.file_name().unwrap().to_owned(), std::fs::read(p).unwrap()))
                .collect::<Vec<_>>(),
        );
    }
    // One time series per controller of configs/paper.toml, summary.csv and the adaptation
    // history of each of its three adaptive rows.
    assert_eq!(outputs[0].len(), 8);
    assert!(
        outputs[0] == outputs[1],
        "outputs differ between identical runs"
    );
}

#[test]
fn unstabilizable_user_dss_is_a_design_error() {
    // G1 = 1/(s - 1): the numerical substructure's states are unstable and not reachable
    // from u, so (Abar, Bbar_u) of (36) is not stabilizable.
    let text = "plant = \"tf\"\n[truth]\nmodel = \"dss-linear\"\n[tf]\ng1 = [[{ num = [1.0], den = [1.0, -1.0] }]]\ng0 = [[{ num = [1.0], den = [1.0, 1.0] }]]\ng2 = [[{ num = [1.0], den = [1.0, 3.0] }]]\n[signal]\nkind = \"chirp\"\ndelays = [0.0]\n";
    let (ok, err, out) = run_text("unstabilizable", text.as_bytes());
    assert!(!ok && !out, "{err}");
    assert!(
        err.contains("LQR") && err.contains("not stabilizable"),
        "{err}"
    );
}

#[test]
fn a_truth_model_that_blows_up_is_a_per_controller_status() {
    // Absurdly stiff struts with one RK4 substep: the explicit integrator is unstable.
    let text = "controllers = [\"lqr\"]\n[signal]\nkind = \"chirp\"\nduration = 1.0\nramp_time = 1.0\n[truth]\nmodel = \"rigid-body\"\nsubsteps = 1\n[truth.strut]\nstiffness_scale = [1e6, 1e6]\n";
    let dir = tmp("blowup");
    std::fs::write(dir.join("scenario.toml"), text).unwrap();
    let o = bin()
        .arg("run")
        .arg(dir.join("scenario.toml"))
        .arg("--quiet")
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    // its only row stopped: exit code 3, the files written
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary = std::fs::read_to_string(dir.join("out/summary.csv")).unwrap();
    assert!(summary.contains("lqr,\"diverged at t = "), "{summary}");
    assert!(
        !summary.to_lowercase().contains("nan") && !summary.contains("inf"),
        "{summary}"
    );
    let ts = std::fs::read_to_string(dir.join("out/timeseries-lqr.csv")).unwrap();
    assert!(!ts.to_lowercase().contains("nan") && !ts.contains("inf"));
}

#[test]
fn numbers_in_messages_are_rounded_for_people() {
    // 0.8 + 0.9 = 1.7000000000000002 in f64; the message shows six significant digits
    let (ok, err, _) = run_text("human", b"[rig]\nl = 1.6\nl1 = 0.8\nl2 = 0.9\n");
    assert!(!ok);
    assert!(
        err.contains("`rig.l`") && err.contains("L1 + L2 = 1.7 must equal L = 1.6"),
        "{err}"
    );
    assert!(!err.contains("1.7000000000000002"), "{err}");
}
