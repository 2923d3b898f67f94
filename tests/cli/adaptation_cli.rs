//! `adaptation-<controller>.csv` and its figure from outside: written for every adaptive
//! row and for none other, listed in the manifest and the report, the figure left out by
//! `--no-plots` (the CSV kept); the first row is the initial parameters and the last row the
//! parameters of the same controller stepped through the library to the same sample, to the
//! bit.

use std::path::{Path, PathBuf};
use std::process::Command;

use dss_nn::controller::{Ats, ControllerKind, DssController, TargetState};
use dss_nn::realtime::RigIo;
use dss_nn::scenario::Scenario;
use dss_nn::sim::{Setup, SimRig};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-adapt-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "dss-nn {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The header and the rows of a CSV, numbers parsed (the files write shortest round-trip
/// numbers, so parsing gives the bits back).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

/// `configs/paper.toml` (its rig and its four rows, unguarded) with a 2 s chirp.
fn short_paper(dir: &Path) -> PathBuf {
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml");
    let p = dir.join("short.toml");
    std::fs::write(
        &p,
        format!(
            "include = {:?}\nname = \"short\"\n[signal]\nduration = 2.0\nramp_time = 2.0\n",
            paper.to_str().unwrap()
        ),
    )
    .unwrap();
    p
}

/// vRTHS case 1 (a component plant, every adaptive row guarded) on a 3 s record of a 2 Hz
/// sine with a linear fade-in, so that `ats` and `lqr-nn-inverse` adapt within a short run.
fn short_vrths(dir: &Path) -> PathBuf {
    let mut rec = String::from("t,ag\n");
    for i in 0..=300 {
        let t = i as f64 * 0.01;
        let ag = 2.0 * t.min(1.0) * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        rec.push_str(&format!("{t},{ag}\n"));
    }
    std::fs::write(dir.join("sine.csv"), rec).unwrap();
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/vrths-case1.toml");
    let text = std::fs::read_to_string(case)
        .unwrap()
        .replace("../data/vrths/el-centro-1940-ns.csv", "sine.csv");
    assert!(text.contains("path = \"sine.csv\""));
    let p = dir.join("short-vrths.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// `kind` stepped through the library, as `run` steps it, for samples `0..n`: the
/// controller's parameters before the step of sample `n` (the row of `t_n`).
fn dss_parameters_at(setup: &Setup, kind: ControllerKind, n: usize) -> DssController {
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let mut rig = SimRig::with_parts(setup, setup.components(), truth.as_mut(), signal.as_ref());
    let mut ctrl = setup.controller(kind).unwrap();
    let (nd, ny, nu) = (ctrl.n_excitation(), ctrl.n_error(), ctrl.n_control());
    let (mut d, mut z1, mut z2, mut y) =
        (vec![0.0; nd], vec![0.0; ny], vec![0.0; ny], vec![0.0; ny]);
    let (mut u, mut uf) = (vec![0.0; nu], vec![0.0; nu]);
    let mut target = vec![0.0; ctrl.n_target()];
    assert_eq!(ctrl.n_plant_state(), 0);
    for k in 0..n {
        rig.read(k as u64, &mut d, &mut z1, &mut z2).unwrap();
        for i in 0..ny {
            y[i] = z1[i] - z2[i];
        }
        if !target.is_empty() {
            assert!(rig.target_vector(&mut target));
        }
        let st = ctrl.step_with_inputs(&d, &y, &[], &target, &mut u, &mut uf);
        assert!(st.is_ok(), "{kind:?} at {k}: {st}");
        rig.write(k as u64, &u).unwrap();
    }
    ctrl
}

/// The ATS row stepped through the library for samples `0..n` (the loop of `run`).
fn ats_coefficients_at(setup: &Setup, n: usize) -> Vec<f64> {
    let sc = setup.scenario();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let mut rig = SimRig::with_parts(setup, setup.components(), truth.as_mut(), signal.as_ref());
    let mut ats = Ats::new(&sc.ats, 1, sc.sample_time).unwrap();
    let (mut d, mut z1, mut z2, mut u) = ([0.0], [0.0], [0.0], [0.0]);
    let (mut x, mut v, mut a) = ([0.0], [0.0], [0.0]);
    for k in 0..n {
        rig.read(k as u64, &mut d, &mut z1, &mut z2).unwrap();
        rig.target_state(k as u64, &mut x, &mut v, &mut a).unwrap();
        let st = ats.step(
            TargetState {
                x: &x,
                v: &v,
                a: &a,
            },
            &z2,
            &mut u,
        );
        assert!(st.is_ok(), "ats at {k}: {st}");
        rig.write(k as u64, &u).unwrap();
    }
    ats.coefficients(0).to_vec()
}

/// The sample index of a row's time.
fn sample_of(t: f64, ts: f64) -> usize {
    let k = (t / ts).round() as usize;
    assert_eq!(k as f64 * ts, t, "t = {t} is a sample time");
    k
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn every_adaptive_row_has_its_files_and_lqr_none() {
    let dir = temp_dir("files");
    let sc = short_paper(&dir);
    let out = dir.join("out");
    run(&[
        "run",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let manifest = std::fs::read_to_string(out.join("manifest.txt")).unwrap();
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for id in ["lqr-nn-emod", "lqr-nn-param-error", "lqr-nn-composite"] {
        for ext in ["csv", "png", "svg"] {
            let f = format!("adaptation-{id}.{ext}");
            assert!(out.join(&f).is_file(), "{f} missing");
            assert!(manifest.lines().any(|l| l == f), "{f} not in the manifest");
            if ext != "svg" {
                assert!(report.contains(&format!("({f})")), "{f} not in report.md");
            }
        }
    }
    let lqr: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|f| f.starts_with("adaptation-lqr.") || f.starts_with("adaptation-lqr-"))
        .filter(|f| !f.starts_with("adaptation-lqr-nn-"))
        .collect();
    assert!(lqr.is_empty(), "{lqr:?}");
    // --no-plots: the CSVs stay, the figures go
    let bare = dir.join("bare");
    run(&[
        "run",
        sc.to_str().unwrap(),
        "--out",
        bare.to_str().unwrap(),
        "--quiet",
        "--no-plots",
    ]);
    for id in ["lqr-nn-emod", "lqr-nn-param-error", "lqr-nn-composite"] {
        assert!(bare.join(format!("adaptation-{id}.csv")).is_file());
        assert!(!bare.join(format!("adaptation-{id}.png")).exists());
        assert!(!bare.join(format!("adaptation-{id}.svg")).exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn nn_rows_start_at_zero_and_end_at_the_library_controllers_weights() {
    let dir = temp_dir("nn");
    let path = short_paper(&dir);
    let out = dir.join("out");
    run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-plots",
    ]);
    let sc = Scenario::load(&path).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let ts = sc.sample_time;
    for kind in [
        ControllerKind::LqrNnEmod,
        ControllerKind::LqrNnParamError,
        ControllerKind::LqrNnComposite,
    ] {
        let (h, rows) = read_csv(&out.join(format!("adaptation-{}.csv", kind.id())));
        assert_eq!(h[..3], ["t", "weight_norm", "uf_active"]);
        assert!(h[3].starts_with("w1_1"), "{h:?}");
        // 2001 samples: every second one, k = 0, 2, ..., 2000
        assert_eq!(rows.len(), 1001, "{}", kind.id());
        assert!(rows.len() <= dss_nn::sim::ADAPTATION_ROWS + 1);
        let first = &rows[0];
        assert_eq!(first[0], 0.0);
        assert!(
            first[1..]
                .iter()
                .enumerate()
                .all(|(i, &v)| v == if i == 1 { 1.0 } else { 0.0 })
        );
        let last = rows.last().unwrap();
        let n = sample_of(last[0], ts);
        assert_eq!(n, 2000);
        let ctrl = dss_parameters_at(&setup, kind, n);
        let p = ctrl.parameters();
        assert_eq!(p.len(), h.len() - 3);
        assert!(
            p.iter().any(|&w| w != 0.0),
            "{}: nothing learned",
            kind.id()
        );
        assert_eq!(bits(&last[3..]), bits(p), "{}: weights", kind.id());
        // the norm column: ||vec W||_2, the compensator's own norm up to rounding
        let norm = p.iter().map(|w| w * w).sum::<f64>().sqrt();
        assert!(
            (last[1] - norm).abs() <= 1e-14 * norm,
            "{} vs {norm}",
            last[1]
        );
        let own = ctrl.nn().unwrap().weight_norm();
        assert!((last[1] - own).abs() <= 1e-14 * own, "{} vs {own}", last[1]);
        assert_eq!(last[2], 1.0, "unguarded");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ats_and_the_guarded_inverse_row_end_at_the_library_rows_parameters() {
    let dir = temp_dir("ats");
    let path = short_vrths(&dir);
    let out = dir.join("out");
    run(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-plots",
        "--controllers",
        "lqr,lqr-nn-inverse,ats",
    ]);
    assert!(!out.join("adaptation-lqr.csv").exists());
    let sc = Scenario::load(&path).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let ts = sc.sample_time;
    // ATS: the published initial coefficients, then the library's after the same samples
    let (h, rows) = read_csv(&out.join("adaptation-ats.csv"));
    assert_eq!(h, ["t", "a0_1", "a1_1", "a2_1"]);
    assert_eq!(rows[0], [0.0, 1.0, 5e-3, 1.25e-5]);
    // 3 s at 4096 Hz: 12289 samples, every 7th, and the last one (off the grid)
    let stride = dss_nn::sim::adaptation_stride(12288);
    assert_eq!(stride, 7);
    assert_eq!(rows.len(), 12288 / 7 + 2);
    let last = rows.last().unwrap();
    let n = sample_of(last[0], ts);
    assert_eq!(n, 12288);
    let coef = ats_coefficients_at(&setup, n);
    assert_ne!(coef, [1.0, 5e-3, 1.25e-5], "ATS did not adapt");
    assert_eq!(bits(&last[1..]), bits(&coef));
    // the guarded inverse row
    let (h, rows) = read_csv(&out.join("adaptation-lqr-nn-inverse.csv"));
    assert_eq!(h.len(), 3 + 6, "{h:?}");
    assert!(
        rows[0][1..]
            .iter()
            .enumerate()
            .all(|(i, &v)| v == if i == 1 { 1.0 } else { 0.0 })
    );
    let last = rows.last().unwrap();
    let n = sample_of(last[0], ts);
    let ctrl = dss_parameters_at(&setup, ControllerKind::LqrNnInverse, n);
    assert!(
        ctrl.parameters().iter().any(|&w| w != 0.0),
        "nothing learned"
    );
    assert_eq!(bits(&last[3..]), bits(ctrl.parameters()));
    let _ = std::fs::remove_dir_all(&dir);
}
