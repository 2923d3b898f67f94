//! `dss-nn design --export DIR` and `dss_nn::export::from_export`: the exported controller of
//! every kind steps bit-identically to `Setup::controller(kind)` (no design step at load),
//! the parts read back bit-exactly, and bad exports are refused with the file named.

use std::path::{Path, PathBuf};
use std::process::Command;

use dss_nn::controller::{CompensatorParts, ControllerKind, DssController, StateEstimate};
use dss_nn::export::{from_export, read_parts, write_export};
use dss_nn::nalgebra::DMatrix;
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

/// The DSS controllers of `configs/paper.toml` (the QM rig: `lqr-nn-inverse` reads a
/// component plant's target state).
const PAPER_KINDS: [ControllerKind; 4] = [
    ControllerKind::Lqr,
    ControllerKind::LqrNnEmod,
    ControllerKind::LqrNnParamError,
    ControllerKind::LqrNnComposite,
];

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-export-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A deterministic excitation and DSS error of the paper's size (2.5 mm, ~0.3 mm), with a
/// seeded pseudo-random part so that every basis channel and filter is exercised.
fn inputs(k: usize) -> ([f64; 2], [f64; 2]) {
    let t = k as f64 * 1e-3;
    let mut s = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    s ^= s >> 31;
    s = s.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    let r = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    let d = [
        2.5e-3 * (2.0 * std::f64::consts::PI * 3.0 * t).sin(),
        2.5e-3 * (2.0 * std::f64::consts::PI * 3.0 * (t - 0.2)).sin() + 1e-4 * r,
    ];
    let y = [
        3e-4 * (2.0 * std::f64::consts::PI * 3.0 * t + 0.4).sin() + 2e-5 * r,
        2e-4 * (2.0 * std::f64::consts::PI * 5.0 * t).cos() - 1e-5 * r,
    ];
    (d, y)
}

/// Steps `a` and `b` on the same `n` samples; every `u`, `u_f` and status must agree bit for
/// bit. Returns the largest `|u_f|` seen (to check the compensator did act).
fn assert_same_steps(a: &mut DssController, b: &mut DssController, n: usize, what: &str) -> f64 {
    let (mut ua, mut ufa, mut ub, mut ufb) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    let mut max_uf: f64 = 0.0;
    for k in 0..n {
        let (d, y) = inputs(k);
        let sa = a.step(&d, &y, &mut ua, &mut ufa);
        let sb = b.step(&d, &y, &mut ub, &mut ufb);
        assert_eq!(sa, sb, "{what}: status at sample {k}");
        for i in 0..2 {
            assert_eq!(
                ua[i].to_bits(),
                ub[i].to_bits(),
                "{what}: u[{i}] at sample {k}"
            );
            assert_eq!(
                ufa[i].to_bits(),
                ufb[i].to_bits(),
                "{what}: uf[{i}] at sample {k}"
            );
            max_uf = max_uf.max(ufa[i].abs());
        }
    }
    max_uf
}

fn bits(m: &DMatrix<f64>) -> (usize, usize, Vec<u64>) {
    (
        m.nrows(),
        m.ncols(),
        m.iter().map(|v| v.to_bits()).collect(),
    )
}

#[test]
fn cli_export_steps_bit_identically_to_the_designed_controller_for_every_kind() {
    let dir = tmp("cli");
    let exp = dir.join("export");
    let o = Command::new(env!("CARGO_BIN_EXE_dss-nn"))
        .args(["design", repo("configs/paper.toml").to_str().unwrap()])
        .args(["--out", dir.join("design").to_str().unwrap()])
        .args(["--export", exp.to_str().unwrap(), "--quiet", "--no-plots"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(exp.join("export.json")).unwrap()).unwrap();
    assert_eq!(manifest["format"], "dss-nn-export");
    assert_eq!(manifest["sample_time_s"], 1e-3);
    let sc = Scenario::load(&repo("configs/paper.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    assert_eq!(sc.controllers, PAPER_KINDS.to_vec());
    for kind in PAPER_KINDS {
        let mut designed = setup.controller(kind).unwrap();
        let mut loaded = from_export(&exp, kind.id()).unwrap();
        assert_eq!(loaded.kind(), kind);
        assert_eq!(loaded.ts().to_bits(), designed.ts().to_bits());
        let max_uf = assert_same_steps(&mut designed, &mut loaded, 3000, kind.id());
        if kind == ControllerKind::Lqr {
            assert_eq!(max_uf, 0.0);
        } else {
            assert!(
                max_uf > 1e-7,
                "{}: the compensator did not act ({max_uf})",
                kind.id()
            );
        }
        // after reset both start over identically
        designed.reset();
        loaded.reset();
        assert_same_steps(&mut designed, &mut loaded, 200, kind.id());
    }
}

#[test]
fn parts_read_back_bit_exactly_and_model_state_source_round_trips() {
    let mut sc = Scenario::load(&repo("configs/paper.toml")).unwrap();
    sc.nn.state_estimate = StateEstimate::ModelState;
    let setup = Setup::new(&sc).unwrap();
    let exp = tmp("model-state");
    write_export(&setup, &PAPER_KINDS, &exp).unwrap();
    for kind in PAPER_KINDS {
        let written = setup.controller_parts(kind).unwrap();
        let read = read_parts(&exp, kind.id()).unwrap();
        let (lw, lr) = (&written.linear, &read.linear);
        for (w, r) in [
            (&lw.a, &lr.a),
            (&lw.b_d, &lr.b_d),
            (&lw.b_y, &lr.b_y),
            (&lw.c, &lr.c),
        ] {
            assert_eq!(bits(w), bits(r), "{}: linear", kind.id());
        }
        assert_eq!(lw.ts.to_bits(), lr.ts.to_bits());
        assert_eq!(written.weight_bound.to_bits(), read.weight_bound.to_bits());
        match (&written.source, &read.source) {
            (None, None) => {}
            (Some(sw), Some(sr)) => {
                assert_eq!(sw.estimate(), sr.estimate());
                assert_eq!(sr.estimate(), StateEstimate::ModelState);
                let (bw, br) = (sw.block().unwrap(), sr.block().unwrap());
                for (w, r) in [
                    (bw.a(), br.a()),
                    (bw.b(), br.b()),
                    (bw.c(), br.c()),
                    (bw.d(), br.d()),
                ] {
                    assert_eq!(bits(w), bits(r), "{}: source", kind.id());
                }
            }
            _ => panic!("{}: state source written and read differ", kind.id()),
        }
        match (&written.compensator, &read.compensator) {
            (None, None) => {}
            (
                Some(CompensatorParts::Paper {
                    basis: b1,
                    law: l1,
                    f: f1,
                    w0: w1,
                    ..
                }),
                Some(CompensatorParts::Paper {
                    basis: b2,
                    law: l2,
                    f: f2,
                    w0: w2,
                    ..
                }),
            ) => {
                assert_eq!((b1, l1), (b2, l2));
                assert_eq!(bits(f1), bits(f2));
                assert_eq!(bits(w1), bits(w2));
            }
            (
                Some(CompensatorParts::Composite {
                    law: l1,
                    filter: f1,
                    velocity: v1,
                    ..
                }),
                Some(CompensatorParts::Composite {
                    law: l2,
                    filter: f2,
                    velocity: v2,
                    ..
                }),
            ) => {
                assert_eq!(l1, l2);
                assert_eq!(bits(&f1.0), bits(&f2.0));
                assert_eq!(bits(&f1.1), bits(&f2.1));
                assert_eq!(bits(&f1.2), bits(&f2.2));
                let (v1, v2) = (v1.as_ref().unwrap(), v2.as_ref().unwrap());
                assert_eq!(bits(v1.a()), bits(v2.a()));
                assert_eq!(bits(v1.d()), bits(v2.d()));
            }
            _ => panic!("{}: compensator written and read differ", kind.id()),
        }
        let mut designed = setup.controller(kind).unwrap();
        let mut loaded = from_export(&exp, kind.id()).unwrap();
        assert_same_steps(&mut designed, &mut loaded, 1000, kind.id());
    }
}

#[test]
fn nonzero_initial_weights_are_loaded() {
    let setup = Setup::new(&Scenario::load(&repo("configs/paper.toml")).unwrap()).unwrap();
    let exp = tmp("w0");
    let kind = ControllerKind::LqrNnEmod;
    write_export(&setup, &[kind], &exp).unwrap();
    // W0 = 1e-4 everywhere (N = 8, nu = 2)
    let w0 = "0.0001,0.0001\n".repeat(8);
    std::fs::write(exp.join("lqr-nn-emod/W0.csv"), w0).unwrap();
    let mut loaded = from_export(&exp, kind.id()).unwrap();
    assert_eq!(
        loaded.weights().unwrap(),
        &DMatrix::from_element(8, 2, 1e-4)
    );
    // u_f[0] = W0ᵀ Φ(d[0]) with every basis value S(s d) = 2/(1+e^(-0.01 d)) - 0.1
    let (mut u, mut uf) = ([0.0; 2], [0.0; 2]);
    let d = [0.0, 0.0];
    assert!(loaded.step(&d, &[0.0, 0.0], &mut u, &mut uf).is_ok());
    let s0 = 2.0 / (1.0 + 1.0) - 0.1;
    for v in uf {
        assert!((v - 8.0 * 1e-4 * s0).abs() < 1e-15, "u_f = {v}");
    }
    // beyond the bound (1e3): refused, naming the bound
    std::fs::write(exp.join("lqr-nn-emod/W0.csv"), "1e4,0\n".repeat(8)).unwrap();
    let e = from_export(&exp, kind.id()).unwrap_err().to_string();
    assert!(
        e.contains("weight_bound") && e.contains("controller.json"),
        "{e}"
    );
}

#[test]
fn bad_exports_are_refused_naming_the_file() {
    let setup = Setup::new(&Scenario::load(&repo("configs/paper.toml")).unwrap()).unwrap();
    let exp = tmp("bad");
    write_export(&setup, &[ControllerKind::LqrNnParamError], &exp).unwrap();
    let id = "lqr-nn-param-error";
    let folder = exp.join(id);
    let json = std::fs::read_to_string(folder.join("controller.json")).unwrap();
    let a = std::fs::read_to_string(folder.join("A.csv")).unwrap();
    let err = |exp: &Path, id: &str| from_export(exp, id).unwrap_err().to_string();

    assert!(
        err(&exp, "lqr").contains("lqr/controller.json"),
        "missing folder"
    );
    assert!(err(&exp, "pid").contains("unknown controller id `pid`"));
    assert!(err(&tmp("empty"), id).contains("controller.json"));

    let edits: [(&str, String, &str, &str); 7] = [
        (
            "controller.json",
            "{ not json".into(),
            "controller.json",
            "key must be a string",
        ),
        (
            "controller.json",
            json.replace("\"version\": 2", "\"version\": 3"),
            "controller.json",
            "version 3",
        ),
        (
            "controller.json",
            json.replace("\"n_states\"", "\"n_statez\""),
            "controller.json",
            "unknown field `n_statez`",
        ),
        (
            "controller.json",
            json.replace("\"sample_time_s\": 0.001", "\"sample_time_s\": -1.0"),
            "controller.json",
            "sample_time_s",
        ),
        (
            "A.csv",
            a.replacen(',', ",x", 1),
            "A.csv",
            "line 1, column 2: not a number: `x",
        ),
        (
            "A.csv",
            a.lines().skip(1).collect::<Vec<_>>().join("\n"),
            "A.csv",
            "15 rows, expected 16",
        ),
        ("A.csv", a.replacen(',', ",NaN,", 1), "A.csv", "line 1"),
    ];
    for (file, text, named, message) in edits {
        std::fs::write(folder.join(file), &text).unwrap();
        let e = err(&exp, id);
        assert!(e.contains(named) && e.contains(message), "{file}: {e}");
        std::fs::write(folder.join("controller.json"), &json).unwrap();
        std::fs::write(folder.join("A.csv"), &a).unwrap();
    }
    // the restored export loads again
    assert!(from_export(&exp, id).is_ok());

    // --export into a path that is a file: exit 1, the path named
    let file = exp.join("export.json");
    let o = Command::new(env!("CARGO_BIN_EXE_dss-nn"))
        .args(["design", repo("configs/paper.toml").to_str().unwrap()])
        .args(["--out", exp.join("design").to_str().unwrap()])
        .args(["--export", file.to_str().unwrap(), "--quiet", "--no-plots"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("exporting the controllers") && stderr.contains("export.json"),
        "{stderr}"
    );
}

#[test]
fn discrete_delay_aware_design_exports_bit_identically() {
    // configs/paper-discrete.toml: the discrete closed loop (12) with input delay; laws (18),
    // (32) take its rate model, the composite law its discrete G_yu
    let mut sc = Scenario::load(&repo("configs/paper-discrete.toml")).unwrap();
    sc.controllers = PAPER_KINDS.to_vec();
    let setup = Setup::new(&sc).unwrap();
    let exp = tmp("discrete");
    write_export(&setup, &PAPER_KINDS, &exp).unwrap();
    for kind in PAPER_KINDS {
        let mut designed = setup.controller(kind).unwrap();
        let mut loaded = from_export(&exp, kind.id()).unwrap();
        let max_uf = assert_same_steps(&mut designed, &mut loaded, 2000, kind.id());
        assert_eq!(
            max_uf > 0.0,
            kind != ControllerKind::Lqr,
            "{}: {max_uf}",
            kind.id()
        );
    }
}

#[test]
fn law32_in_balanced_coordinates_exports_its_map_and_steps_bit_identically() {
    let mut sc = Scenario::load(&repo("configs/paper.toml")).unwrap();
    sc.nn.realization = dss_nn::design::Realization::Balanced;
    for estimate in [StateEstimate::Observer, StateEstimate::ModelState] {
        sc.nn.state_estimate = estimate;
        let setup = Setup::new(&sc).unwrap();
        let exp = tmp(&format!("balanced-{estimate:?}"));
        let kind = ControllerKind::LqrNnParamError;
        write_export(&setup, &[kind], &exp).unwrap();
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(exp.join(kind.id()).join("controller.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(json["version"], 2);
        assert_eq!(json["compensator"]["law"]["matrix_filter"], "exact");
        // the map z = T x of the balanced minimal part: r x 32
        let t = &json["compensator"]["T"];
        assert_eq!(t["cols"], 32);
        assert_eq!(json["compensator"]["A_cl"]["rows"], t["rows"]);
        let read = read_parts(&exp, kind.id()).unwrap();
        let written = setup.controller_parts(kind).unwrap();
        match (&written.compensator, &read.compensator) {
            (
                Some(CompensatorParts::Paper { x_map: Some(a), .. }),
                Some(CompensatorParts::Paper { x_map: Some(b), .. }),
            ) => assert_eq!(bits(a), bits(b)),
            _ => panic!("law (32) in balanced coordinates carries T"),
        }
        let mut designed = setup.controller(kind).unwrap();
        let mut loaded = from_export(&exp, kind.id()).unwrap();
        let max_uf = assert_same_steps(&mut designed, &mut loaded, 3000, "balanced");
        assert!(max_uf > 1e-7, "{estimate:?}: {max_uf}");
        // and it is another law than in (12)'s own coordinates
        let mut physical = {
            let mut sc = sc.clone();
            sc.nn.realization = dss_nn::design::Realization::Physical;
            Setup::new(&sc).unwrap().controller(kind).unwrap()
        };
        designed.reset();
        let (mut u1, mut f1, mut u2, mut f2) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
        let mut gap: f64 = 0.0;
        for k in 0..3000 {
            let (d, y) = inputs(k);
            assert!(designed.step(&d, &y, &mut u1, &mut f1).is_ok());
            assert!(physical.step(&d, &y, &mut u2, &mut f2).is_ok());
            gap = gap.max((f1[0] - f2[0]).abs());
        }
        assert!(
            gap > 1e-3 * max_uf,
            "{estimate:?}: realizations agree ({gap:e})"
        );
    }
}

#[test]
fn version_1_exports_and_true_state_sources_are_refused() {
    let sc = Scenario::load(&repo("configs/paper.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let exp = tmp("v1");
    let kind = ControllerKind::LqrNnParamError;
    write_export(&setup, &[kind], &exp).unwrap();
    let path = exp.join(kind.id()).join("controller.json");
    let text = std::fs::read_to_string(&path).unwrap();
    // a version-1 file (where "true-state" meant the design model)
    assert!(text.contains("\"version\": 2"));
    std::fs::write(&path, text.replace("\"version\": 2", "\"version\": 1")).unwrap();
    let err = read_parts(&exp, kind.id()).unwrap_err().to_string();
    assert!(
        err.contains("version 1") && err.contains("version 2"),
        "{err}"
    );
    // a hand-made true-state source
    let edited = text.replace("\"estimate\": \"observer\"", "\"estimate\": \"true-state\"");
    assert_ne!(edited, text);
    std::fs::write(&path, edited).unwrap();
    let err = read_parts(&exp, kind.id()).unwrap_err().to_string();
    assert!(
        err.contains("true-state") && err.contains("simulation only"),
        "{err}"
    );
}
