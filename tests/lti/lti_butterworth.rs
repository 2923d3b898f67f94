//! The digital Butterworth low-pass (`lti::butterworth`) against scipy's `butter(..., output =
//! "sos")`, `sosfilt` and `sosfreqz` (`tools/golden/butterworth_golden.py`): the same poles
//! section by section, the same overall gain, the same filtered signal and frequency response;
//! the gain at the cutoff is `1/√2` and at DC 1; bad arguments are refused.

use dss_nn::lti::LtiError;
use dss_nn::lti::Sos;
use serde_json::Value;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The golden script's input formula.
fn signal(k: usize, ts: f64) -> f64 {
    use std::f64::consts::PI;
    let t = k as f64 * ts;
    let step = if k >= 10 { 1.0 } else { 0.0 };
    step + 0.3 * (2.0 * PI * 7.0 * t).sin()
        + 0.2 * (2.0 * PI * 61.0 * t).sin()
        + 0.1 * (2.0 * PI * 0.37 / ts * t).sin()
}

#[test]
fn butterworth_matches_scipy_golden_values() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/butterworth.json");
    let g: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = g["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let order = c["order"].as_u64().unwrap() as usize;
        let (fc, ts) = (c["cutoff_hz"].as_f64().unwrap(), c["ts"].as_f64().unwrap());
        let sos = Sos::butterworth_lowpass(order, fc, ts).unwrap();
        let rows: Vec<Vec<f64>> = c["sos"].as_array().unwrap().iter().map(floats).collect();
        assert_eq!(sos.sections().len(), rows.len(), "{name}");
        // denominators: the same pole pairs in the same order (increasing radius), to 1e-12
        for (s, r) in sos.sections().iter().zip(&rows) {
            assert_eq!(r[3], 1.0);
            for (a, b) in s.a.iter().zip(&r[4..6]) {
                assert!((a - b).abs() <= 1e-12, "{name}: a {a} vs {b}");
            }
        }
        // the numerators: all zeros at z = -1 (scipy pairs them with the sections
        // differently for an odd order), the same product of the leading coefficients
        let gain: f64 = sos.sections().iter().map(|s| s.b[0]).product();
        let gain_ref: f64 = rows.iter().map(|r| r[0]).product();
        assert!(
            ((gain - gain_ref) / gain_ref).abs() <= 1e-9,
            "{name}: gain {gain:e} vs {gain_ref:e}"
        );
        // the filtered signal: relative to its peak, 1e-9 (different gain placement rounds
        // differently; the poles near z = 1 amplify rounding a little)
        let y_ref = floats(&c["y"]);
        let mut st = sos.state();
        let peak = y_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, want) in y_ref.iter().enumerate() {
            let y = sos.step(&mut st, signal(k, ts));
            assert!(
                (y - want).abs() <= 1e-9 * peak,
                "{name}: k = {k}: {y} vs {want}"
            );
        }
        // the frequency response, to 1e-9 relative
        for (f, want) in floats(&c["freqs_hz"]).iter().zip(floats(&c["gain"])) {
            let got = sos.gain_at(*f, ts);
            assert!(
                ((got - want) / want).abs() <= 1e-9,
                "{name}: |H({f} Hz)| {got:e} vs {want:e}"
            );
        }
        // the closed forms: 1/√2 at the cutoff (prewarped), 1 at DC
        assert!((sos.gain_at(fc, ts) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        assert!((sos.gain_at(0.0, ts) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn butterworth_state_reset_and_refusals() {
    let sos = Sos::butterworth_lowpass(6, 20.0, 1.0 / 4096.0).unwrap();
    let mut st = sos.state();
    // a step settles at 1 (DC gain 1)
    let mut y = 0.0;
    for _ in 0..8192 {
        y = sos.step(&mut st, 1.0);
    }
    assert!((y - 1.0).abs() < 1e-12 && st.is_finite(), "{y}");
    st.reset();
    assert_eq!(sos.step(&mut st, 0.0), 0.0);
    assert!(matches!(
        Sos::butterworth_lowpass(0, 20.0, 1e-3),
        Err(LtiError::Dimension { .. })
    ));
    assert!(matches!(
        Sos::butterworth_lowpass(6, 500.0, 1e-3),
        Err(LtiError::Dimension { .. })
    ));
    assert!(matches!(
        Sos::butterworth_lowpass(6, 20.0, -1e-3),
        Err(LtiError::BadSamplePeriod(_))
    ));
    let e = Sos::butterworth_lowpass(6, 600.0, 1e-3)
        .unwrap_err()
        .to_string();
    assert!(e.contains("Nyquist") && e.contains("600"), "{e}");
}
