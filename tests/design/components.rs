//! Component substructures (`model::structure`, `plant = "components"`) on the vRTHS
//! benchmark's case 1: the numerical substructure, the reference structure and the DSS blocks
//! `G0, G1, G2` formed from `M, C, K` against python-control golden values made from the same
//! matrices (`tools/golden/vrths_components_golden.py`), the partition identity (numerical
//! substructure + specimen = reference) and the refusal of bad structures.

use nalgebra::Complex;
use serde_json::Value;

use dss_nn::model::servo_hydraulic::{ServoHydraulicParams, SpecimenParams, state_space};
use dss_nn::model::{SpecimenShare, StructureConfig};

fn golden() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/vrths_components.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).expect("golden file")).expect("json")
}

fn case(name: &str) -> StructureConfig {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/vrths/structures.toml");
    let all: toml::Table = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let t = all[name].as_table().unwrap();
    let mat = |k: &str| -> Vec<Vec<f64>> {
        t[k].as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_float().unwrap())
                    .collect()
            })
            .collect()
    };
    StructureConfig {
        m: mat("m"),
        c: mat("c"),
        k: mat("k"),
        influence: None,
        interface_dofs: vec![1],
        subtract_specimen: true,
    }
}

fn specimen() -> SpecimenShare {
    let s = SpecimenParams::default();
    SpecimenShare {
        m: s.m_e,
        c: s.c_e(),
        k: s.k_e,
    }
}

fn at(v: &Value, path: &[usize]) -> Complex<f64> {
    let mut re = &v["re"];
    let mut im = &v["im"];
    for &i in path {
        re = &re[i];
        im = &im[i];
    }
    Complex::new(re.as_f64().unwrap(), im.as_f64().unwrap())
}

fn close(what: &str, got: Complex<f64>, want: Complex<f64>, rel: f64) {
    let err = (got - want).norm();
    assert!(
        err <= rel * want.norm().max(1e-300),
        "{what}: got {got}, want {want}, relative error {:.3e} > {rel:e}",
        err / want.norm()
    );
}

/// 1e-9 relative: both sides evaluate the same rational functions in double precision; the
/// structural matrices have condition ~1e3, the transfer system's coefficients span 1e13.
const REL: f64 = 1e-9;

#[test]
fn numerical_reference_and_dss_blocks_match_python_control() {
    let g = golden();
    let p = case("case1").partition(specimen(), "specimen").unwrap();
    let num = p.numerical().unwrap();
    let rf = p.reference().unwrap();
    let phys = state_space(&ServoHydraulicParams::default(), &SpecimenParams::default()).unwrap();
    let (g0, g1, g2) = p.dss_blocks(&phys).unwrap();
    assert_eq!((num.n_states(), num.n_inputs(), num.n_outputs()), (6, 2, 3));
    assert_eq!((g0.n_states(), g1.n_states(), g2.n_states()), (11, 6, 5));
    for (i, f) in g["freq_hz"].as_array().unwrap().iter().enumerate() {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f.as_f64().unwrap());
        let n = num.eval(s).unwrap();
        let r = rf.eval(s).unwrap();
        for floor in 0..3 {
            for input in 0..2 {
                close(
                    &format!("numerical[{floor}][{input}] at {f} Hz"),
                    n[(floor, input)],
                    at(&g["numerical"], &[i, floor, input]),
                    REL,
                );
            }
            close(
                &format!("reference[{floor}] at {f} Hz"),
                r[(floor, 0)],
                at(&g["reference"], &[i, floor, 0]),
                REL,
            );
            // the partition identity: closing the numerical substructure with the specimen
            // gives the reference structure (python-control's side of it)
            close(
                &format!("numerical closed by the specimen[{floor}] at {f} Hz"),
                at(&g["numerical_closed_by_specimen"], &[i, floor]),
                r[(floor, 0)],
                1e-8,
            );
        }
        close(
            &format!("G0 at {f} Hz"),
            g0.eval(s).unwrap()[(0, 0)],
            at(&g["g0"], &[i]),
            REL,
        );
        close(
            &format!("G1 at {f} Hz"),
            g1.eval(s).unwrap()[(0, 0)],
            at(&g["g1"], &[i]),
            REL,
        );
        close(
            &format!("G2 at {f} Hz"),
            g2.eval(s).unwrap()[(0, 0)],
            at(&g["g2"], &[i]),
            REL,
        );
    }
    // G0's and G2's static gains (u in m): 1/g of the command gain through the servo loop
    let dc = |sys: &dss_nn::lti::StateSpace| sys.eval(Complex::new(0.0, 0.0)).unwrap()[(0, 0)].re;
    assert!((dc(&g0) - g["g0_dc"].as_f64().unwrap()).abs() <= 1e-9 * dc(&g0).abs());
    assert!((dc(&g2) - g["g2_dc"].as_f64().unwrap()).abs() <= 1e-9 * dc(&g2).abs());
}

#[test]
fn partition_identity_holds_without_python() {
    // numerical + specimen = reference, evaluated here: x = N_a a + N_f f, f = S x_1
    let sp = specimen();
    for name in ["case1", "case2", "case3", "case4"] {
        let p = case(name).partition(sp, "specimen").unwrap();
        let (num, rf) = (p.numerical().unwrap(), p.reference().unwrap());
        for w in [0.3, 7.0, 60.0, 300.0] {
            let s = Complex::new(0.0, w);
            let n = num.eval(s).unwrap();
            let r = rf.eval(s).unwrap();
            let spec = s * s * sp.m + s * sp.c + sp.k;
            let x1 = n[(0, 0)] / (Complex::new(1.0, 0.0) - n[(0, 1)] * spec);
            for floor in 0..3 {
                let x = n[(floor, 0)] + n[(floor, 1)] * spec * x1;
                close(
                    &format!("{name} floor {floor} at {w} rad/s"),
                    x,
                    r[(floor, 0)],
                    1e-9,
                );
            }
        }
    }
}

#[test]
fn bad_structures_are_refused_with_the_key() {
    let sp = specimen();
    let refuse = |cfg: StructureConfig, key: &str, words: &str| {
        let e = cfg.partition(sp, "components.specimen").unwrap_err();
        assert_eq!(e.field, key, "{e}");
        assert!(e.problem.contains(words), "{e}");
    };
    let mut c = case("case1");
    c.m[0][1] = 5.0;
    refuse(c, "m[0][1]", "symmetric");
    let mut c = case("case1");
    c.k[2][2] = -1e7;
    refuse(c, "k", "positive definite");
    let mut c = case("case1");
    c.c = vec![
        vec![-1.0, 0.0, 0.0],
        vec![0.0, 1.0, 0.0],
        vec![0.0, 0.0, 1.0],
    ];
    refuse(c, "c", "semidefinite");
    let mut c = case("case1");
    c.k.pop();
    refuse(c, "k", "3 rows");
    let mut c = case("case1");
    c.m[1].push(0.0);
    refuse(c, "m[1]", "3 entries");
    let mut c = case("case1");
    c.interface_dofs = vec![4];
    refuse(c, "interface_dofs[0]", "out of range");
    let mut c = case("case1");
    c.interface_dofs = vec![0];
    refuse(c, "interface_dofs[0]", "out of range");
    let mut c = case("case1");
    c.interface_dofs = vec![1, 1];
    refuse(c, "interface_dofs[1]", "twice");
    let mut c = case("case1");
    c.m[0][0] = 20.0; // smaller than the 29.13 kg specimen
    refuse(c, "components.specimen", "non-positive mass");
    let mut c = case("case1");
    c.m[0][0] = f64::NAN;
    refuse(c, "m[0][0]", "finite");
}
