//! The servo-hydraulic transfer system of the vRTHS benchmark (`model::servo_hydraulic`): the
//! 5-state realization against the transfer functions formed from the parameters (eq. (4)
//! of the module), the benchmark's printed coefficients, the closed-form DC gains, and
//! python-control golden values (`tools/golden/vrths_servo_golden.py` ->
//! `tests/golden/vrths_servo.json`); the parameter sections' validation.

use dss_nn::lti::LtiError;
use dss_nn::model::servo_hydraulic::{
    ServoHydraulicParams, SpecimenParams, characteristic_polynomial, command_to_displacement_tf,
    command_to_force_tf, state_space,
};
use nalgebra::{Complex, DMatrix};
use serde_json::Value;

fn golden() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/vrths_servo.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("golden file")).expect("json")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().expect("rows");
    let nc = rows[0].as_array().expect("row").len();
    DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().expect("number"))
}

fn clist(v: &Value) -> Vec<Complex<f64>> {
    floats(&v["re"])
        .into_iter()
        .zip(floats(&v["im"]))
        .map(|(re, im)| Complex::new(re, im))
        .collect()
}

fn nominal() -> (ServoHydraulicParams, SpecimenParams) {
    (ServoHydraulicParams::default(), SpecimenParams::default())
}

/// 200 log-spaced frequencies from 1e-2 to 3e4 rad/s: the poles sit at 48-430 rad/s, the
/// Nyquist frequency of the benchmark's 4096 Hz at 12868 rad/s. (Beyond about 5e4 rad/s,
/// where |X/U| < 1e-12, the rounding of the state-space evaluation grows to ~3e-10.)
fn frequencies() -> Vec<f64> {
    let (lo, hi) = (-2.0, 3e4f64.log10());
    (0..200)
        .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / 199.0))
        .collect()
}

fn rel(a: Complex<f64>, b: Complex<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn servo_state_space_matches_formed_transfer_functions_to_1e9() {
    let (p, s) = nominal();
    let phys = state_space(&p, &s).unwrap();
    assert_eq!(
        (phys.n_states(), phys.n_inputs(), phys.n_outputs()),
        (5, 1, 2)
    );
    let ss = phys.balance();
    let tf_x = command_to_displacement_tf(&p, &s).unwrap();
    let tf_f = command_to_force_tf(&p, &s).unwrap();
    let omega = frequencies();
    let resp = ss.freq_response(&omega).unwrap();
    let (mut worst_x, mut worst_f) = (0.0f64, 0.0f64);
    for (w, g) in omega.iter().zip(&resp) {
        let jw = Complex::new(0.0, *w);
        worst_x = worst_x.max(rel(g[(0, 0)], tf_x.eval(jw)));
        worst_f = worst_f.max(rel(g[(1, 0)], tf_f.eval(jw)));
    }
    assert!(
        worst_x < 1e-9,
        "u -> x: worst relative difference {worst_x:e}"
    );
    assert!(
        worst_f < 1e-9,
        "u -> F: worst relative difference {worst_f:e}"
    );
}

#[test]
fn servo_force_over_displacement_is_the_specimen_impedance() {
    // F = (m_e s^2 + c_e s + k_e) X, eq. (3): the two channels of the realization, divided.
    let (p, s) = nominal();
    let ss = state_space(&p, &s).unwrap().balance();
    let omega = frequencies();
    let mut worst = 0.0f64;
    for (w, g) in omega.iter().zip(ss.freq_response(&omega).unwrap()) {
        let jw = Complex::new(0.0, *w);
        let impedance = jw * jw * s.m_e + jw * s.c_e() + s.k_e;
        worst = worst.max(rel(g[(1, 0)] / g[(0, 0)], impedance));
    }
    assert!(worst < 1e-9, "F/X vs m s^2 + c s + k: {worst:e}");
}

#[test]
fn servo_formed_tf_matches_the_benchmarks_printed_coefficients() {
    // README: 2.18385e13 / (29.13 s^5 + 12590.6 s^4 + 8.42178e6 s^3 + 2.32849e9 s^2
    // + 5.43547e11 s + 2.16756e13), six digits each; the leading coefficient is m_e = 29.13.
    let (p, s) = nominal();
    let tf = command_to_displacement_tf(&p, &s).unwrap();
    let scale = 29.13 / tf.den().coeffs()[0];
    let printed_den = [29.13, 12590.6, 8.42178e6, 2.32849e9, 5.43547e11, 2.16756e13];
    assert_eq!(tf.den().coeffs().len(), 6);
    for (i, (&c, &want)) in tf.den().coeffs().iter().zip(&printed_den).enumerate() {
        let r = (c * scale - want).abs() / want;
        assert!(
            r < 5e-6,
            "den[{i}] = {} vs printed {want}: {r:e}",
            c * scale
        );
    }
    assert_eq!(tf.num().coeffs().len(), 1);
    let num = tf.num().coeffs()[0] * scale;
    assert!((num - 2.18385e13).abs() / 2.18385e13 < 5e-6, "num = {num}");
}

#[test]
fn servo_damping_from_zeta_and_dc_gains_in_closed_form() {
    let (p, s) = nominal();
    // c_e = 2 zeta_e sqrt(k_e m_e) = 114.22 N s/m (README, printed to 0.01).
    assert!((s.c_e() - 114.22).abs() < 0.005, "c_e = {}", s.c_e());
    let ss = state_space(&p, &s).unwrap().balance();
    let dc = ss.dc_gain().unwrap();
    let gx = p.a1b0 * p.gain / (p.a1b0 + p.beta2 * p.a3 * s.k_e);
    assert!(
        (dc[(0, 0)] - gx).abs() < 1e-12 * gx,
        "x: {} vs {gx}",
        dc[(0, 0)]
    );
    assert!(
        (dc[(1, 0)] - s.k_e * gx).abs() < 1e-12 * s.k_e * gx,
        "F: {} vs {}",
        dc[(1, 0)],
        s.k_e * gx
    );
    // The nominal gain g makes up most of the steady-state loss: 1.00751 (python-control).
    assert!((gx - 1.007_514_463_5).abs() < 1e-9, "{gx}");
    // A given c_e is used as is.
    let given = SpecimenParams {
        zeta_e: None,
        c_e: Some(250.0),
        ..SpecimenParams::default()
    };
    assert_eq!(given.c_e(), 250.0);
    let a = state_space(&p, &given).unwrap();
    assert_eq!(a.a()[(4, 4)], -250.0 / given.m_e);
}

#[test]
fn servo_nominal_model_is_stable_with_the_golden_poles() {
    let (p, s) = nominal();
    let ss = state_space(&p, &s).unwrap();
    assert!(ss.is_stable().unwrap());
    let g = golden();
    let want = clist(&g["poles"]);
    let got = ss.poles().unwrap();
    assert_eq!(got.len(), 5);
    let mut used = [false; 5];
    for z in &got {
        let (k, d) = want
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, w)| (k, (z - w).norm() / w.norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[k] = true;
        assert!(d < 1e-9, "pole {z} vs {}: {d:e}", want[k]);
    }
    // the transfer function's poles are the same (no cancellation in (4))
    let tf = command_to_displacement_tf(&p, &s).unwrap();
    for z in tf.poles().unwrap() {
        let d = want
            .iter()
            .map(|w| (z - w).norm() / w.norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-8, "tf pole {z}: {d:e}");
    }
}

#[test]
fn servo_realization_and_transfer_functions_match_python_control_golden() {
    let (p, s) = nominal();
    let g = golden();
    let ss = state_space(&p, &s).unwrap();
    for (what, got, key) in [("A", ss.a(), "a"), ("B", ss.b(), "b"), ("C", ss.c(), "c")] {
        let want = mat(&g[key]);
        let err = (got - &want).amax() / want.amax();
        assert!(err < 1e-15, "{what}: {err:e}");
    }
    assert!((s.c_e() - g["c_e"].as_f64().unwrap()).abs() < 1e-12 * s.c_e());
    // den formed by numpy.polymul from the parameters
    let den = characteristic_polynomial(&p, &s);
    for (i, (c, w)) in den.iter().zip(floats(&g["den_formed"])).enumerate() {
        assert!((c - w).abs() <= 1e-12 * w.abs(), "den[{i}] {c} vs {w}");
    }
    // control.ss2tf of the realization: monic denominator
    for (tf, key) in [
        (command_to_displacement_tf(&p, &s).unwrap(), "tf_x"),
        (command_to_force_tf(&p, &s).unwrap(), "tf_force"),
    ] {
        let lead = tf.den().coeffs()[0];
        let (num_w, den_w) = (floats(&g[key]["num"]), floats(&g[key]["den"]));
        assert_eq!(
            tf.num().coeffs().len(),
            num_w.len(),
            "{key} numerator degree"
        );
        for (i, (c, w)) in tf.den().coeffs().iter().zip(&den_w).enumerate() {
            assert!((c / lead - w).abs() <= 1e-9 * w.abs(), "{key} den[{i}]");
        }
        for (i, (c, w)) in tf.num().coeffs().iter().zip(&num_w).enumerate() {
            assert!((c / lead - w).abs() <= 1e-9 * w.abs(), "{key} num[{i}]");
        }
    }
    let omega = floats(&g["omega"]);
    let balanced = ss.balance();
    let resp = balanced.freq_response(&omega).unwrap();
    for (row, key) in [(0, "freq_x"), (1, "freq_force")] {
        for (k, w) in clist(&g[key]).iter().enumerate() {
            let r = rel(resp[k][(row, 0)], *w);
            assert!(r < 1e-9, "{key} at {} rad/s: {r:e}", omega[k]);
        }
    }
    let dc = balanced.dc_gain().unwrap();
    for (row, w) in floats(&g["dc_gain"]).into_iter().enumerate() {
        assert!((dc[(row, 0)] - w).abs() < 1e-12 * w.abs(), "dc[{row}]");
    }
}

/// A key and how to spoil it.
type Case<T> = (&'static str, fn(&mut T));

#[test]
fn servo_parameters_refuse_bad_values_naming_the_key() {
    let base = ServoHydraulicParams::default();
    assert_eq!(base.validate(), Ok(()));
    let cases: [Case<ServoHydraulicParams>; 6] = [
        ("a1b0", |p| p.a1b0 = 0.0),
        ("beta1", |p| p.beta1 = -425.0),
        ("beta2", |p| p.beta2 = f64::NAN),
        ("a2", |p| p.a2 = 0.0),
        ("a3", |p| p.a3 = -0.1),
        ("gain", |p| p.gain = f64::INFINITY),
    ];
    for (key, spoil) in cases {
        let mut p = base.clone();
        spoil(&mut p);
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, key, "{e}");
    }
    let spec = SpecimenParams::default();
    assert_eq!(spec.validate(), Ok(()));
    let cases: [Case<SpecimenParams>; 6] = [
        ("m_e", |s| s.m_e = 0.0),
        ("k_e", |s| s.k_e = -1.0),
        ("zeta_e", |s| s.zeta_e = Some(0.0)),
        ("c_e", |s| s.c_e = Some(1.0)), // both given
        ("c_e", |s| {
            s.zeta_e = None;
            s.c_e = Some(-3.0)
        }),
        ("zeta_e", |s| s.zeta_e = None), // neither given
    ];
    for (key, spoil) in cases {
        let mut s = spec.clone();
        spoil(&mut s);
        let e = s.validate().unwrap_err();
        assert_eq!(e.field, key, "{e}");
    }
    // Without a damping the model cannot be formed: a typed error, not a panic.
    let none = SpecimenParams {
        zeta_e: None,
        ..SpecimenParams::default()
    };
    assert!(matches!(
        state_space(&base, &none),
        Err(LtiError::NonFinite { .. })
    ));
    assert!(command_to_displacement_tf(&base, &none).is_err());
}

#[test]
fn servo_parameter_sections_from_toml() {
    let p: ServoHydraulicParams = toml::from_str("").unwrap();
    assert_eq!(p, ServoHydraulicParams::default());
    let p: ServoHydraulicParams = toml::from_str("beta2 = 1.1e5").unwrap();
    assert_eq!(p.beta2, 1.1e5);
    assert_eq!(p.a3, 3.3);
    let e = toml::from_str::<ServoHydraulicParams>("beta3 = 1.0").unwrap_err();
    assert!(e.to_string().contains("beta3"), "{e}");

    // no damping key: the nominal zeta_e
    let s: SpecimenParams = toml::from_str("k_e = 1.2e6").unwrap();
    assert_eq!(s.zeta_e, Some(0.0097));
    assert_eq!(s.c_e, None);
    assert_eq!(s.k_e, 1.2e6);
    assert_eq!(s.m_e, 29.13);
    // c_e alone: no zeta_e
    let s: SpecimenParams = toml::from_str("c_e = 120.0").unwrap();
    assert_eq!((s.zeta_e, s.c_e), (None, Some(120.0)));
    assert_eq!(s.validate(), Ok(()));
    // both: parsed, refused by validate naming c_e
    let s: SpecimenParams = toml::from_str("c_e = 120.0\nzeta_e = 0.01").unwrap();
    assert_eq!(s.validate().unwrap_err().field, "c_e");
    let e = toml::from_str::<SpecimenParams>("mass = 3.0").unwrap_err();
    assert!(e.to_string().contains("mass"), "{e}");
    // round trip
    for s in [
        SpecimenParams::default(),
        toml::from_str("c_e = 120.0").unwrap(),
    ] {
        let back: SpecimenParams = toml::from_str(&toml::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
    }
}
