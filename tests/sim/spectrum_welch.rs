//! The Welch PSD of the DSS error (`sim::spectrum`): golden values from
//! `scipy.signal.welch` (`tools/golden/welch_golden.py`), Parseval's identity for a sine on a
//! bin, the streaming accumulator against the slice function, and the spectrum a run carries.

use std::path::Path;

use serde_json::Value;

use dss_nn::scenario::Scenario;

use dss_nn::controller::ControllerKind;
use dss_nn::sim::Setup;
use dss_nn::sim::{Quiet, RunStatus, run_controller};
use dss_nn::sim::{WelchAccumulator, frequencies, nperseg_for, welch};

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn welch_matches_scipy_golden_values() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/welch.json");
    let g: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = g["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 5);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let ts = c["ts"].as_f64().unwrap();
        let n = c["nperseg"].as_u64().unwrap() as usize;
        let x = floats(&c["x"]);
        let (f_ref, p_ref) = (floats(&c["freq_hz"]), floats(&c["psd"]));
        assert_eq!(p_ref.len(), n / 2 + 1, "{name}");
        let f = frequencies(ts, n);
        for (a, b) in f.iter().zip(&f_ref) {
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{name}: f {a} vs {b}");
        }
        let p = welch(&x, ts, n).unwrap().unwrap();
        assert_eq!(p.len(), p_ref.len());
        for (m, (a, b)) in p.iter().zip(&p_ref).enumerate() {
            assert!(rel(*a, *b) <= 1e-10, "{name}: bin {m}: {a:e} vs {b:e}");
        }
        // the streaming accumulator on the same samples
        let mut acc = WelchAccumulator::with_nperseg(ts, 1, n).unwrap();
        for v in &x {
            acc.push(&[*v]);
        }
        let s = acc.spectrum().unwrap();
        assert_eq!(s.segments, (x.len() - n / 2) / (n / 2), "{name}");
        for (a, b) in s.psd[0].iter().zip(&p_ref) {
            assert!(rel(*a, *b) <= 1e-10, "{name}: streamed {a:e} vs {b:e}");
        }
    }
    // the run-length rule picks the golden "run_2s" length
    assert_eq!(nperseg_for(2001), Some(128));
}

#[test]
fn welch_of_a_sine_on_a_bin_integrates_to_its_mean_square() {
    // Parseval with the density scaling: sum P df = sum w² x² / sum w² = A²/2 for a sine
    // on bin m (2 <= m < n/2 - 1), whatever its phase.
    let (ts, n, a) = (1e-3, 256usize, 3e-3);
    for (m, phase) in [(5usize, 0.0), (40, 1.1), (100, -2.0)] {
        let x: Vec<f64> = (0..4000)
            .map(|k| a * (2.0 * std::f64::consts::PI * (m * k) as f64 / n as f64 + phase).sin())
            .collect();
        let p = welch(&x, ts, n).unwrap().unwrap();
        let df = 1.0 / (n as f64 * ts);
        let total: f64 = p.iter().sum::<f64>() * df;
        assert!(rel(total, a * a / 2.0) < 1e-12, "m {m}: {total:e}");
        // the Hann window puts the power on bins m-1, m, m+1 (1/6, 2/3, 1/6 of it)
        let peak = p[m] * df;
        assert!(
            rel(peak, a * a / 2.0 * 2.0 / 3.0) < 1e-9,
            "m {m}: peak {peak:e}"
        );
        assert!(rel(p[m - 1] * df, a * a / 2.0 / 6.0) < 1e-9);
        assert!(p[m + 3] * df < 1e-12 * a * a);
    }
}

#[test]
fn welch_streaming_equals_the_slice_function() {
    // two channels of a deterministic pseudo-random signal, lengths that end mid-segment
    let mut s = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for (len, n) in [(5000usize, 256usize), (1000, 16), (4096, 4096), (300, 128)] {
        let x: Vec<[f64; 2]> = (0..len).map(|_| [next(), 1e-3 * next() + 0.2]).collect();
        let mut acc = WelchAccumulator::with_nperseg(1e-3, 2, n).unwrap();
        for v in &x {
            acc.push(v);
        }
        let sp = acc.spectrum().unwrap();
        assert_eq!(sp.nperseg, n);
        assert_eq!(sp.freq_hz.len(), n / 2 + 1);
        assert!(rel(*sp.freq_hz.last().unwrap(), 500.0) < 1e-15);
        for ch in 0..2 {
            let col: Vec<f64> = x.iter().map(|v| v[ch]).collect();
            let p = welch(&col, 1e-3, n).unwrap().unwrap();
            for (a, b) in sp.psd[ch].iter().zip(&p) {
                assert!(
                    rel(*a, *b) <= 1e-12,
                    "len {len} n {n} ch {ch}: {a:e} vs {b:e}"
                );
            }
        }
    }
    // fewer samples than one segment: no spectrum
    let mut acc = WelchAccumulator::with_nperseg(1e-3, 1, 64).unwrap();
    for k in 0..63 {
        acc.push(&[k as f64]);
    }
    assert!(acc.spectrum().is_none() && acc.segments() == 0);
    acc.push(&[0.0]);
    assert_eq!(acc.segments(), 1);
}

#[test]
fn welch_spectrum_of_a_run_is_that_of_its_trace() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/nominal.toml");
    let sc = Scenario::load(&path).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let signal = dss_nn::signal::build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut truth = setup.truth().unwrap();
    let r = run_controller(
        &setup,
        ControllerKind::Lqr,
        truth.as_mut(),
        signal.as_ref(),
        &mut Quiet,
    )
    .unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    let n = r.trace.len();
    assert_eq!(n, 20001);
    let sp = r.spectrum.as_ref().unwrap();
    assert_eq!(sp.nperseg, 2048);
    assert_eq!(sp.segments, (n - 1024) / 1024);
    assert_eq!(sp.psd.len(), 2);
    assert!(rel(*sp.freq_hz.last().unwrap(), 0.5 / sc.sample_time) < 1e-15);
    for (i, y) in r.trace.y.iter().enumerate() {
        let p = welch(y, sc.sample_time, 2048).unwrap().unwrap();
        let peak = p.iter().copied().fold(0.0, f64::max);
        assert!(peak > 0.0);
        for (a, b) in sp.psd[i].iter().zip(&p) {
            assert!(rel(*a, *b) <= 1e-12, "y{}: {a:e} vs {b:e}", i + 1);
        }
    }
}
