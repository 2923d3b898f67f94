//! `dss-nn design <vRTHS scenario> --export DIR`: the rows a target runs (the DSS
//! controllers and `pi-lead`) and the numerical substructure are exported, the
//! simulation-only rows are named on stderr with the hint to `--controllers`, and what is
//! read back steps bit-identically to what the simulation steps; a list with no exportable
//! row is a clear error that writes nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dss_nn::controller::{ControllerKind, PiLead};
use dss_nn::export::{
    Manifest, Substructure, from_export, not_exportable, pi_lead_from_export,
    substructure_from_export,
};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-rths-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn design(dir: &Path, export: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dss-nn"))
        .args(["design", repo("configs/vrths-case1.toml").to_str().unwrap()])
        .args(["--out", dir.join("design").to_str().unwrap()])
        .args(["--export", export.to_str().unwrap(), "--no-plots"])
        .args(extra)
        .output()
        .unwrap()
}

/// A target `r`, a measurement lagging it with a seeded pseudo-random part, sample `k`.
fn tracking_inputs(k: usize, ts: f64) -> (f64, f64) {
    let t = k as f64 * ts;
    let mut s = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    s ^= s >> 29;
    let r = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    let w = 2.0 * std::f64::consts::PI * 2.0;
    (
        1e-3 * (w * t).sin(),
        0.9e-3 * (w * t - 0.1).sin() + 2e-5 * r,
    )
}

#[test]
fn design_exports_the_rows_a_target_runs_and_names_the_others() {
    let dir = tmp("case1");
    let export = dir.join("export");
    let o = design(&dir, &export, &[]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{stderr}");
    let sc = Scenario::load(&repo("configs/vrths-case1.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let (exported, skipped): (Vec<ControllerKind>, Vec<ControllerKind>) = sc
        .controllers
        .iter()
        .copied()
        .partition(|k| not_exportable(*k).is_none());
    assert!(exported.contains(&ControllerKind::PiLead) && exported.len() >= 4);
    assert_eq!(skipped, [ControllerKind::Ideal]);
    // one note per skipped row, naming it, why, and the way out
    let notes: Vec<&str> = stderr.lines().filter(|l| l.starts_with("note: ")).collect();
    assert_eq!(notes.len(), 1, "{stderr}");
    assert!(
        notes[0].contains("`ideal` not exported")
            && notes[0].contains("simulation only")
            && notes[0].contains("--controllers"),
        "{stderr}"
    );
    assert!(
        stdout.contains("and the numerical substructure"),
        "{stdout}"
    );
    let manifest: Manifest =
        serde_json::from_str(&std::fs::read_to_string(export.join("export.json")).unwrap())
            .unwrap();
    let ids: Vec<&str> = exported.iter().map(|k| k.id()).collect();
    assert_eq!(manifest.controllers, ids);
    assert_eq!(manifest.substructure.as_deref(), Some("substructure"));
    assert!(!export.join("ideal").exists());

    // every DSS row steps as designed
    for &kind in exported.iter().filter(|k| k.is_dss()) {
        let mut designed = setup.controller(kind).unwrap();
        let mut loaded = from_export(&export, kind.id()).unwrap();
        let (mut ua, mut ufa, mut ub, mut ufb) = ([0.0], [0.0], [0.0], [0.0]);
        let mut target = vec![0.0; designed.n_target()];
        for k in 0..2000 {
            let (r, xm) = tracking_inputs(k, sc.sample_time);
            let d = [3.0 * (k as f64 * 1e-3).sin()];
            target.iter_mut().for_each(|v| *v = r);
            let sa = designed.step_with_target(&d, &[r - xm], &target, &mut ua, &mut ufa);
            let sb = loaded.step_with_target(&d, &[r - xm], &target, &mut ub, &mut ufb);
            assert_eq!(sa, sb, "{}: status at {k}", kind.id());
            assert_eq!(
                (ua[0].to_bits(), ufa[0].to_bits()),
                (ub[0].to_bits(), ufb[0].to_bits()),
                "{}: sample {k}",
                kind.id()
            );
        }
    }

    // pi-lead: the Tustin export steps bit-identically to the simulation's controller
    let mut sim = PiLead::new(&sc.pi_lead, 1, sc.sample_time).unwrap();
    let mut loaded = pi_lead_from_export(&export).unwrap();
    assert_eq!(loaded.coefficients(), sim.coefficients());
    assert_eq!(loaded.converter(), sim.converter());
    let (mut ua, mut ub) = ([0.0], [0.0]);
    let mut peak: f64 = 0.0;
    for k in 0..8192 {
        let (r, xm) = tracking_inputs(k, sc.sample_time);
        assert!(sim.step(&[r], &[xm], &mut ua).is_ok());
        assert!(loaded.step(&[r], &[xm], &mut ub).is_ok());
        assert_eq!(ua[0].to_bits(), ub[0].to_bits(), "pi-lead: sample {k}");
        peak = peak.max(ua[0].abs());
    }
    assert!(peak > 1e-3, "pi-lead: peak command {peak}");

    // the substructure: read back, the same steps as the simulation's parts
    let rig = setup.components().unwrap();
    let mut a = Substructure::from_rig(rig, sc.sample_time);
    let mut b = substructure_from_export(&export).unwrap();
    assert!(b.uses_stage_inputs() && b.force_delay() == 1);
    let (no, nt, nr) = (b.n_outputs(), b.n_target(), b.n_reference());
    assert_eq!((no, nt, nr), (3, 3, 3));
    let (mut oa, mut ta, mut ra) = (vec![0.0; no], vec![0.0; nt], vec![0.0; nr]);
    let (mut ob, mut tb, mut rb) = (vec![0.0; no], vec![0.0; nt], vec![0.0; nr]);
    for k in 0..4096 {
        let ag = |t: f64| [2.0 * (2.0 * std::f64::consts::PI * 1.5 * t).sin()];
        let t = k as f64 * sc.sample_time;
        let (d0, dm, d1) = (ag(t), ag(t + 0.5 * sc.sample_time), ag(t + sc.sample_time));
        let f = [1e3 * (k as f64 * 1e-2).cos()];
        a.step(&d0, &dm, &d1, &f, &mut oa, &mut ta, &mut ra)
            .unwrap();
        b.step(&d0, &dm, &d1, &f, &mut ob, &mut tb, &mut rb)
            .unwrap();
        for (x, y) in oa
            .iter()
            .chain(&ta)
            .chain(&ra)
            .zip(ob.iter().chain(&tb).chain(&rb))
        {
            assert_eq!(x.to_bits(), y.to_bits(), "substructure: sample {k}");
        }
    }
    assert!(oa[0].abs() > 1e-6 && ra[0].abs() > 1e-6, "{oa:?} {ra:?}");
}

#[test]
fn design_with_no_exportable_row_is_an_error_that_writes_nothing() {
    let dir = tmp("none");
    let export = dir.join("export");
    let o = design(&dir, &export, &["--controllers", "ats,ideal", "--quiet"]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("no controller to export")
            && stderr.contains("`ats`: simulation only")
            && stderr.contains("`ideal`: simulation only"),
        "{stderr}"
    );
    assert!(!export.join("export.json").exists());

    // one exportable row is enough: the other is named
    let o = design(&dir, &export, &["--controllers", "ats,pi-lead", "--quiet"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("note: `ats` not exported"), "{stderr}");
    assert!(export.join("pi-lead/controller.json").exists());
    assert!(export.join("substructure/substructure.json").exists());
}
