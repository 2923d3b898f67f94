//! Metrics against closed forms (trapezoid error formula, whole-period sines, known delays).

use std::f64::consts::PI;

use dss_nn::sim::metrics::{
    DEFAULT_SYNC_MAX_LAG_S, MetricsError, ise, normalised_peak_percent, nrms_percent, rms,
    running_ise, sync_delay, sync_metrics,
};

fn sampled(n: usize, ts: f64, f: impl Fn(f64) -> f64) -> Vec<f64> {
    (0..n).map(|k| f(k as f64 * ts)).collect()
}

/// Trapezoid rule on y^2 for a sine over whole periods (more than two samples per period)
/// is exact: the sampled cos(2 w t) sums to zero. Only rounding remains (~n eps).
#[test]
fn ise_of_sine_over_whole_periods_is_a2_t_over_2() {
    let (a, f, ts): (f64, f64, f64) = (2.5, 4.0, 1e-3);
    let periods: f64 = 7.0;
    let t_end = periods / f;
    let n = (t_end / ts).round() as usize + 1;
    let y = sampled(n, ts, |t| a * (2.0 * PI * f * t).sin());
    let exact = a * a * t_end / 2.0;
    let got = ise(&y, ts);
    assert!((got - exact).abs() <= 1e-12 * exact, "{got} vs {exact}");
    // a phase-shifted sine too (end points no longer zero)
    let y = sampled(n, ts, |t| a * (2.0 * PI * f * t + 0.7).sin());
    let got = ise(&y, ts);
    assert!((got - exact).abs() <= 1e-12 * exact, "{got} vs {exact}");
}

/// y = p + q t on [0, T]: y^2 has constant second derivative 2 q^2, so the trapezoid error
/// is exactly -(T h^2 / 12) 2 q^2, i.e. trapezoid = exact + T h^2 q^2 / 6.
#[test]
fn ise_of_ramp_matches_trapezoid_error_formula() {
    let (p, q, ts) = (-0.3, 1.7, 0.01);
    let n = 251;
    let t_end = (n - 1) as f64 * ts;
    let y = sampled(n, ts, |t| p + q * t);
    let exact = ((p + q * t_end).powi(3) - p.powi(3)) / (3.0 * q);
    let trapezoid_bias = t_end * ts * ts * q * q / 6.0;
    let got = ise(&y, ts);
    assert!(
        (got - (exact + trapezoid_bias)).abs() <= 1e-12 * exact,
        "{got}"
    );
    // the bias is real: without it the comparison fails at this tolerance
    assert!((got - exact).abs() > 1e-6 * exact);

    let mut out = vec![f64::NAN; n];
    running_ise(&y, ts, &mut out).unwrap();
    assert_eq!(out[0], 0.0);
    for (k, &o) in out.iter().enumerate() {
        let tk = k as f64 * ts;
        let ex = ((p + q * tk).powi(3) - p.powi(3)) / (3.0 * q) + tk * ts * ts * q * q / 6.0;
        assert!((o - ex).abs() <= 1e-12 * exact, "k = {k}: {o} vs {ex}");
    }
    assert!(out.windows(2).all(|w| w[1] >= w[0]));
    assert!((out[n - 1] - got).abs() <= 1e-13 * got);
}

#[test]
fn ise_edge_cases_and_running_length_check() {
    assert_eq!(ise(&[], 1e-3), 0.0);
    assert_eq!(ise(&[3.0], 1e-3), 0.0);
    assert_eq!(ise(&[1.0, 3.0], 0.5), 0.5 * 0.5 * (1.0 + 9.0));
    let mut out = [0.0; 2];
    assert_eq!(
        running_ise(&[1.0, 2.0, 3.0], 1e-3, &mut out),
        Err(MetricsError::LengthMismatch {
            what: "running_ise: y and out",
            a: 3,
            b: 2
        })
    );
}

#[test]
fn rms_closed_forms() {
    assert_eq!(rms(&[]), 0.0);
    assert_eq!(rms(&[-3.0; 10]), 3.0);
    // whole periods, discrete mean: A / sqrt(2) exactly up to rounding
    let (a, n) = (1.3, 400);
    let y: Vec<f64> = (0..n)
        .map(|k| a * (2.0 * PI * 5.0 * k as f64 / n as f64 + 0.2).sin())
        .collect();
    assert!((rms(&y) - a / 2f64.sqrt()).abs() < 1e-14);
    // no overflow / underflow through the squares
    assert_eq!(rms(&[1e200, -1e200]), 1e200);
    assert!((rms(&[3e-200, 4e-200]) - 5e-200 / 2f64.sqrt()).abs() < 1e-214);
    assert!(rms(&[1.0, f64::NAN]).is_nan());
}

#[test]
fn normalised_errors_closed_forms_and_errors() {
    let reference: Vec<f64> = (0..1000).map(|k| (k as f64 * 0.013).sin() * 2.0).collect();
    let err: Vec<f64> = reference.iter().map(|r| -0.1 * r).collect();
    assert!((nrms_percent(&err, &reference).unwrap() - 10.0).abs() < 1e-12);
    assert!((normalised_peak_percent(&err, &reference).unwrap() - 10.0).abs() < 1e-12);

    let zeros = vec![0.0; 1000];
    assert_eq!(
        nrms_percent(&err, &zeros),
        Err(MetricsError::ZeroReference { what: "RMS" })
    );
    assert_eq!(
        normalised_peak_percent(&err, &zeros),
        Err(MetricsError::ZeroReference { what: "peak" })
    );
    assert!(matches!(
        nrms_percent(&err[..10], &reference),
        Err(MetricsError::LengthMismatch { a: 10, b: 1000, .. })
    ));
    assert_eq!(
        nrms_percent(&[], &[]),
        Err(MetricsError::Empty { what: "reference" })
    );
    let mut bad = err.clone();
    bad[3] = f64::INFINITY;
    assert_eq!(
        normalised_peak_percent(&bad, &reference),
        Err(MetricsError::NonFinite {
            what: "error series"
        })
    );
}

#[test]
fn sync_delay_of_sine_delayed_by_fractional_samples() {
    let ts = 1e-3;
    let n = 4000;
    let w = 2.0 * PI * 2.0;
    let d = 3.4 * ts;
    let z1 = sampled(n, ts, |t| (w * t).sin());
    let z2 = sampled(n, ts, |t| (w * (t - d)).sin());
    // window below half the period (0.25 s), so the nearest peak is the right one
    let got = sync_delay(&z1, &z2, ts, 0.05).unwrap();
    eprintln!("measured delay error {:e} samples", got / ts - d / ts);
    assert!(((got - d) / ts).abs() < 0.05, "delay {} samples", got / ts);
    // sign convention: z1 lags z2 by the same amount
    let back = sync_delay(&z2, &z1, ts, 0.05).unwrap();
    assert!(
        ((back + d) / ts).abs() < 0.05,
        "delay {} samples",
        back / ts
    );
    // amplitude does not matter (normalised correlation)
    let z2s: Vec<f64> = z2.iter().map(|v| 0.3 * v).collect();
    let got_s = sync_delay(&z1, &z2s, ts, 0.05).unwrap();
    assert!((got_s - got).abs() < 1e-12);
}

#[test]
fn sync_delay_of_chirp() {
    // linear chirp 0.5 -> 10 Hz over 5 s with a linear amplitude ramp, delayed 12.7 samples
    let ts = 1e-3;
    let n = 5001;
    let (f0, f1, t_end) = (0.5, 10.0, 5.0);
    let chirp = |t: f64| {
        let phase = 2.0 * PI * (f0 * t + 0.5 * (f1 - f0) / t_end * t * t);
        (0.2 + t / t_end) * phase.sin()
    };
    let d = 12.7 * ts;
    let z1 = sampled(n, ts, chirp);
    let z2 = sampled(n, ts, |t| chirp(t - d));
    let got = sync_delay(&z1, &z2, ts, 0.04).unwrap();
    eprintln!("measured delay error {:e} samples", got / ts - d / ts);
    assert!(((got - d) / ts).abs() < 0.05, "delay {} samples", got / ts);
    let back = sync_delay(&z2, &z1, ts, 0.04).unwrap();
    assert!(
        ((back + d) / ts).abs() < 0.05,
        "delay {} samples",
        back / ts
    );
    // integer delay, zero delay
    let z3 = sampled(n, ts, |t| chirp(t - 7.0 * ts));
    let got = sync_delay(&z1, &z3, ts, 0.04).unwrap();
    assert!((got / ts - 7.0).abs() < 0.02, "delay {} samples", got / ts);
    let got = sync_delay(&z1, &z1, ts, 0.04).unwrap();
    assert!(got.abs() < 1e-12);
}

#[test]
fn sync_delay_none_cases() {
    let ts = 1e-3;
    let pulse = |c: f64| move |t: f64| (-((t - c) / 0.01).powi(2)).exp();
    let z1 = sampled(1000, ts, pulse(0.3));
    // delay of 60 ms outside a 20 ms window: the maximum is on the window edge
    let z2 = sampled(1000, ts, pulse(0.36));
    assert_eq!(sync_delay(&z1, &z2, ts, 0.02), None);
    assert!(sync_delay(&z1, &z2, ts, 0.1).is_some());
    assert_eq!(sync_delay(&z1, &[0.0; 1000], ts, 0.05), None);
    assert_eq!(sync_delay(&z1, &z2[..999], ts, 0.05), None);
    assert_eq!(sync_delay(&z1, &z2, 0.0, 0.05), None);
    assert_eq!(sync_delay(&z1, &z2, ts, f64::NAN), None);
    assert_eq!(sync_delay(&z1, &z2, ts, 0.5 * ts), None);
}

/// z2(t) = z1(t - D) with z1 = A sin(w t): y = 2 A sin(w D / 2) cos(w (t - D/2)).
#[test]
fn sync_metrics_of_delayed_sine() {
    let (a, f, ts): (f64, f64, f64) = (0.002, 2.0, 1e-3);
    let w = 2.0 * PI * f;
    let d = 0.02;
    let t_end = 3.0 / f;
    let n = (t_end / ts).round() as usize + 1;
    let z1 = sampled(n, ts, |t| a * (w * t).sin());
    let z2 = sampled(n, ts, |t| a * (w * (t - d)).sin());
    let m = sync_metrics(&z1, &z2, ts).unwrap();
    let b = 2.0 * a * (w * d / 2.0).sin();
    assert!((m.ise - b * b * t_end / 2.0).abs() <= 1e-12 * b * b * t_end);
    // discrete mean over N + 1 samples of whole periods: N/(N+1) of the period mean plus
    // the duplicated end sample
    let y0 = b * (w * d / 2.0).cos();
    let ms = (b * b / 2.0 * (n - 1) as f64 + y0 * y0) / n as f64;
    assert!((m.rms - ms.sqrt()).abs() <= 1e-12 * b);
    let nrms = m.nrms_percent.unwrap();
    let nrms_ref = 100.0 * ms.sqrt() / rms(&z1);
    assert!((nrms - nrms_ref).abs() < 1e-10, "{nrms} vs {nrms_ref}");
    // peaks sampled within ts/2 of the true extremum: relative error <= 1 - cos(w ts / 2)
    let peak = m.peak_percent.unwrap();
    let tol = 100.0 * 2.0 * (1.0 - (w * ts / 2.0).cos()) + 1e-9;
    assert!(
        (peak - 200.0 * (w * d / 2.0).sin()).abs() <= 2.0 * tol,
        "{peak}"
    );
    let delay = m.delay_s.unwrap();
    assert!((delay - d).abs() < 0.05 * ts, "{delay}");
    assert!(DEFAULT_SYNC_MAX_LAG_S > d);
}

#[test]
fn sync_metrics_errors_and_zero_reference() {
    assert_eq!(
        sync_metrics(&[1.0], &[1.0], -1.0),
        Err(MetricsError::BadSamplePeriod(-1.0))
    );
    assert_eq!(
        sync_metrics(&[], &[], 1e-3),
        Err(MetricsError::Empty { what: "z1" })
    );
    assert!(matches!(
        sync_metrics(&[1.0, 2.0], &[1.0], 1e-3),
        Err(MetricsError::LengthMismatch { a: 2, b: 1, .. })
    ));
    assert_eq!(
        sync_metrics(&[1.0, f64::NAN], &[1.0, 2.0], 1e-3),
        Err(MetricsError::NonFinite { what: "z1" })
    );
    let m = sync_metrics(&[0.0; 50], &[1.0; 50], 1e-3).unwrap();
    assert_eq!(m.nrms_percent, None);
    assert_eq!(m.peak_percent, None);
    assert_eq!(m.delay_s, None);
    assert_eq!(m.rms, 1.0);
    assert!((m.ise - 49e-3).abs() < 1e-15);
}

#[test]
fn learning_time_of_a_step_down_in_the_error() {
    use dss_nn::sim::metrics::learning_time;
    // reference RMS 1; the run's error 1 until t = 2 s, 0.05 after. With a 1 s window the
    // windowed mean square at the window's end t in [2, 3] s is (3 - t) + 0.0025 (t - 2),
    // which falls below 0.1^2 at t = 2.985 / 0.9975 = 2.99248 s.
    let ts = 1e-3;
    let n = 5001;
    let r = vec![vec![1.0; n]];
    let e = vec![
        (0..n)
            .map(|k| if k < 2000 { 1.0 } else { 0.05 })
            .collect::<Vec<_>>(),
    ];
    let t = learning_time(&e, &r, ts, Some(1.0), 0.1).unwrap().unwrap();
    assert!((t - 2.985 / 0.9975).abs() < 1.5e-3, "t = {t}");
    // two channels split the same energy: the same answer
    let half = |c: &Vec<f64>| c.iter().map(|v| v / 2f64.sqrt()).collect::<Vec<_>>();
    let e2 = vec![half(&e[0]), half(&e[0])];
    let r2 = vec![half(&r[0]), half(&r[0])];
    let t2 = learning_time(&e2, &r2, ts, Some(1.0), 0.1)
        .unwrap()
        .unwrap();
    assert!((t2 - t).abs() < 1.5e-3);
    // a relapse at the end: never learned for good
    let mut late = e[0].clone();
    late[n - 1] = 10.0;
    assert_eq!(
        learning_time(&[late], &r, ts, Some(1.0), 0.1).unwrap(),
        None
    );
    // a run that never gets below the fraction
    assert_eq!(learning_time(&r, &r, ts, Some(1.0), 0.1).unwrap(), None);
    // errors
    assert!(learning_time(&e, &r, ts, Some(10.0), 0.1).is_err()); // shorter than a window
    assert!(learning_time(&e, &[vec![1.0; 3]], ts, Some(1.0), 0.1).is_err());
    assert!(learning_time(&e, &r, 0.0, Some(1.0), 0.1).is_err());
    // running from t = 0: the mean square up to t > 2 s is (2 + 0.0025 (t - 2)) / t, below
    // 0.01 from t = 1.995 / 0.0075 = 266 s; with a reference whose error is 1 and a run
    // whose error is 1 for 0.1 s and 0 after, it is 0.1 / t: below 0.01 from t = 10 s
    let long = 20001;
    let r = vec![vec![1.0; long]];
    let e = vec![
        (0..long)
            .map(|k| if k < 100 { 1.0 } else { 0.0 })
            .collect::<Vec<_>>(),
    ];
    let t = learning_time(&e, &r, ts, None, 0.1).unwrap().unwrap();
    // samples: 100 / (k + 1) < 0.01 from k = 9_999 (t = 9.999 s)
    assert!((t - 9.999).abs() < 1e-9, "t = {t}");
}
