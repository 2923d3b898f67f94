//! The adaptive time series compensator `Ats` (`controller::ats`): the least squares of a
//! window recovers an exact linear relation; on synthetic plants (a first-order lag, a pure
//! delay) the identified `a0..a2` are the plant's inverse-model coefficients; each update
//! moves a coefficient by at most its `max_change` and keeps it in its range; adaptation starts
//! at the sample where the filtered displacement first exceeds 0.25 mm; converters, bad inputs,
//! reset and the configuration keys.

use dss_nn::controller::{
    Ats, AtsConfig, ControllerError, ConverterConfig, StepStatus, TargetState, solve_window,
};
use dss_nn::lti::Sos;
use dss_nn::scenario::Scenario;

const TS: f64 = 1.0 / 4096.0;

fn no_converters() -> AtsConfig {
    AtsConfig {
        converters: None,
        ..AtsConfig::default()
    }
}

/// A band-limited target (1.1, 2.9 and 6.3 Hz) of amplitude `amp` (m) and its exact
/// velocity and acceleration at `t`.
fn target(t: f64, amp: f64) -> (f64, f64, f64) {
    use std::f64::consts::PI;
    let mut out = (0.0, 0.0, 0.0);
    for (f, a) in [(1.1, 0.6), (2.9, 0.3), (6.3, 0.1)] {
        let w = 2.0 * PI * f;
        out.0 += amp * a * (w * t).sin();
        out.1 += amp * a * w * (w * t).cos();
        out.2 -= amp * a * w * w * (w * t).sin();
    }
    out
}

/// One step of a one-channel compensator.
fn step1(c: &mut Ats, (x, v, a): (f64, f64, f64), xm: f64) -> f64 {
    let mut u = [f64::NAN];
    let st = c.step(
        TargetState {
            x: &[x],
            v: &[v],
            a: &[a],
        },
        &[xm],
        &mut u,
    );
    assert_eq!(st, StepStatus::Ok);
    u[0]
}

/// Runs `c` for `seconds` on a plant `x_m[k+1] = plant(u[k])` (the measurement of sample
/// `k + 1` from the command of sample `k`), returning the coefficients after every step.
fn run(c: &mut Ats, seconds: f64, amp: f64, mut plant: impl FnMut(f64) -> f64) -> Vec<[f64; 3]> {
    let mut xm = 0.0;
    let n = (seconds / TS) as usize;
    let mut coefs = Vec::with_capacity(n);
    for k in 0..n {
        let u = step1(c, target(k as f64 * TS, amp), xm);
        xm = plant(u);
        coefs.push(c.coefficients(0));
    }
    coefs
}

#[test]
fn ats_defaults_are_the_published_values() {
    let c = AtsConfig::default();
    assert_eq!((c.window, c.window_points), (1.0, 64));
    assert_eq!((c.filter_order, c.filter_cutoff), (6, 20.0));
    assert_eq!(c.start_threshold, 2.5e-4);
    assert_eq!(c.initial, [1.0, 5e-3, 0.5 * 5e-3 * 5e-3]);
    assert_eq!(c.max_change, [0.2, 5e-3, 1e-4]);
    assert_eq!((c.lower, c.upper), ([0.7, 0.0, 0.0], [1.3, 0.08, 3.2e-3]));
    assert_eq!(c.converters, Some(ConverterConfig::default()));
    let ats = Ats::new(&c, 1, TS).unwrap();
    // 1 s over 64 points at 4096 Hz: a point every 64 samples
    assert_eq!(ats.decimation(), 64);
    assert_eq!(ats.filter().sections().len(), 3);
    assert_eq!(ats.coefficients(0), c.initial);
}

#[test]
fn ats_window_least_squares_recovers_an_exact_relation() {
    // u = 1.05 x + 0.012 ẋ + 1.0e-4 ẍ on 64 points of three independent regressors with the
    // scales of a test (mm, cm/s, dm/s²): recovered to 1e-9 relative
    let want = [1.05, 0.012, 1.0e-4];
    let pts: Vec<[f64; 4]> = (0..64)
        .map(|i| {
            let t = i as f64 / 64.0;
            let (x, v, a) = target(t, 2e-3);
            let a = a + 0.05 * (37.0 * t).cos();
            [x, v, a, want[0] * x + want[1] * v + want[2] * a]
        })
        .collect();
    let got = solve_window(&pts).unwrap();
    for i in 0..3 {
        assert!(
            ((got[i] - want[i]) / want[i]).abs() < 1e-9,
            "a{i}: {} vs {}",
            got[i],
            want[i]
        );
    }
    // collinear regressors (ẍ = -ω² x of one sine) or no motion: no estimate
    let sine: Vec<[f64; 4]> = (0..64)
        .map(|i| {
            let t = i as f64 / 64.0;
            let w = 2.0 * std::f64::consts::PI * 2.0;
            let x = 1e-3 * (w * t).sin();
            [x, 0.0, -w * w * x, x]
        })
        .collect();
    assert_eq!(solve_window(&sine), None);
    assert_eq!(solve_window(&[[0.0; 4]; 64]), None);
}

#[test]
fn ats_identifies_the_inverse_of_a_first_order_lag() {
    // x = g / (1 + T s) [u] behind a zero-order hold: u = (x + T ẋ) / g, and the hold adds half
    // a sample, so the sampled data satisfy u ≈ (x + (T + ts/2) ẋ + (T ts/2) ẍ) / g
    let (g, tau) = (0.9, 8e-3);
    let e = (-TS / tau).exp();
    let mut x = 0.0;
    let mut c = Ats::new(&no_converters(), 1, TS).unwrap();
    let coefs = run(&mut c, 4.0, 2e-3, |u| {
        x = e * x + (1.0 - e) * g * u;
        x
    });
    let a = *coefs.last().unwrap();
    let want = [1.0 / g, (tau + TS / 2.0) / g, tau * TS / 2.0 / g];
    assert!(c.adapting(0));
    let (updates, skipped) = c.updates(0);
    assert!(updates > 150 && skipped == 0, "{updates} {skipped}");
    assert!(
        (a[0] - want[0]).abs() < 2e-3 * want[0],
        "a0 {} vs {}",
        a[0],
        want[0]
    );
    assert!(
        (a[1] - want[1]).abs() < 1e-2 * want[1],
        "a1 {} vs {}",
        a[1],
        want[1]
    );
    assert!(a[2].abs() < 2e-5, "a2 {}", a[2]);
}

#[test]
fn ats_identifies_the_inverse_of_a_pure_delay() {
    // the measurement of sample k + 1 is u[k - n], so u[j] = x_m[j + n + 1]
    // = x + τ ẋ + τ²/2 ẍ + τ³/6 x⃛ + ..., τ = (n + 1) ts = 12.45 ms; the least squares over
    // three terms absorb the next ones (x⃛ ≈ -ω² ẋ for the target's sines lowers a1 by
    // about τ³ ω²/6 ≈ 1 %)
    let n = 50;
    let mut line = std::collections::VecDeque::from(vec![0.0; n]);
    let mut c = Ats::new(&no_converters(), 1, TS).unwrap();
    let coefs = run(&mut c, 4.0, 2e-3, |u| {
        line.push_back(u);
        line.pop_front().unwrap()
    });
    let tau = (n + 1) as f64 * TS;
    let a = *coefs.last().unwrap();
    assert!((a[0] - 1.0).abs() < 2e-3, "a0 {}", a[0]);
    assert!((a[1] - tau).abs() < 2e-2 * tau, "a1 {} vs {tau}", a[1]);
    // the Taylor series' third term, to 10 % (the truncation of the higher terms)
    let a2 = tau * tau / 2.0;
    assert!((a[2] - a2).abs() < 0.1 * a2, "a2 {} vs {a2}", a[2]);
}

#[test]
fn ats_updates_respect_the_rate_and_range_limits() {
    // a plant of gain 0.5 and 30 ms of lag: the inverse wants a0 = 2 (above the range) and
    // a1 = 60 ms (eleven maximal steps from 5 ms)
    let cfg = no_converters();
    let (g, tau) = (0.5, 30e-3);
    let e = (-TS / tau).exp();
    let mut x = 0.0;
    let mut c = Ats::new(&cfg, 1, TS).unwrap();
    let coefs = run(&mut c, 6.0, 2e-3, |u| {
        x = e * x + (1.0 - e) * g * u;
        x
    });
    let mut prev = cfg.initial;
    let mut changes = Vec::new();
    for a in &coefs {
        for i in 0..3 {
            assert!(
                (a[i] - prev[i]).abs() <= cfg.max_change[i] * (1.0 + 1e-12),
                "a{i}: {} -> {}",
                prev[i],
                a[i]
            );
            assert!(
                cfg.lower[i] <= a[i] && a[i] <= cfg.upper[i],
                "a{i} = {}",
                a[i]
            );
        }
        if *a != prev {
            changes.push(*a);
        }
        prev = *a;
    }
    // the first update: a0 one full step up, a1 one full step up
    assert_eq!(changes[0][0], 1.2);
    assert_eq!(changes[0][1], 10e-3);
    // a0 then sits at its upper bound; a1 climbs in steps of 5 ms
    assert_eq!(changes[1][0], 1.3);
    assert_eq!(prev[0], 1.3);
    assert!((changes[2][1] - 20e-3).abs() < 1e-15, "{}", changes[2][1]);
}

#[test]
fn ats_adaptation_starts_where_the_filtered_displacement_exceeds_the_threshold() {
    // a target whose amplitude grows linearly from 0 to 1 mm over 4 s on a plant that tracks
    // it one sample late: the first sample with |H[x_m]| > 0.25 mm (the same filter, run here)
    // is where adaptation starts; before it the initial coefficients act
    let cfg = no_converters();
    let mut c = Ats::new(&cfg, 1, TS).unwrap();
    let sos = Sos::butterworth_lowpass(6, 20.0, TS).unwrap();
    let mut st = sos.state();
    let mut xm = 0.0;
    let mut start = None;
    let mut expected = None;
    for k in 0..(4.0 / TS) as usize {
        let t = k as f64 * TS;
        let (x, v, a) = target(t, 1e-3 * t / 4.0);
        let u = step1(&mut c, (x, v, a), xm);
        if expected.is_none() && sos.step(&mut st, xm).abs() > 2.5e-4 {
            expected = Some(k);
        }
        if start.is_none() && c.adapting(0) {
            start = Some(k);
        }
        if start.is_none() {
            assert_eq!(c.coefficients(0), cfg.initial, "k = {k}");
            assert_eq!(c.updates(0), (0, 0));
        }
        xm = 0.8 * u;
    }
    let (start, expected) = (start.unwrap(), expected.unwrap());
    assert_eq!(start, expected);
    // about 1.3 s in (|x_f| ≈ 0.25 mm when the amplitude is ~0.3 mm)
    assert!((4000..8000).contains(&start), "{start}");
    assert!(c.updates(0).0 > 0);
}

#[test]
fn ats_converters_bad_inputs_and_reset() {
    let mut c = Ats::new(&AtsConfig::default(), 2, TS).unwrap();
    let q = 2f64.powi(-18);
    let mut u = [f64::NAN; 2];
    let st = c.step(
        TargetState {
            x: &[1.234e-3, -2e-3],
            v: &[0.01, 0.0],
            a: &[0.1, 0.0],
        },
        &[0.0, 0.0],
        &mut u,
    );
    assert_eq!(st, StepStatus::Ok);
    let want = 1.234e-3 + 5e-3 * 0.01 + 1.25e-5 * 0.1;
    for (uk, w) in u.iter().zip([want, -2e-3]) {
        assert_eq!((uk / q).fract(), 0.0);
        assert!((uk - w).abs() <= q / 2.0, "{uk} vs {w}");
    }
    let good = u;
    let st = c.step(
        TargetState {
            x: &[0.0, 0.0],
            v: &[0.0, f64::NAN],
            a: &[0.0, 0.0],
        },
        &[0.0, 0.0],
        &mut u,
    );
    assert_eq!(
        st,
        StepStatus::NonFiniteInput {
            signal: "target velocity",
            index: 1
        }
    );
    assert_eq!(u, good);
    assert_eq!(c.steps(), 1);
    let st = c.step(
        TargetState {
            x: &[0.0],
            v: &[0.0, 0.0],
            a: &[0.0, 0.0],
        },
        &[0.0, 0.0],
        &mut u,
    );
    assert!(matches!(
        st,
        StepStatus::LengthMismatch {
            what: "target",
            expected: 2,
            got: 1
        }
    ));
    c.reset();
    assert_eq!(c.steps(), 0);
    assert_eq!(c.coefficients(1), AtsConfig::default().initial);
}

#[test]
fn ats_configuration_is_validated_with_key_paths() {
    let bad = |text: &str| {
        Scenario::from_toml_str(text, "<string>")
            .unwrap_err()
            .to_string()
    };
    let vrths = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/vrths-case1.toml"
    ))
    .unwrap();
    // the config's own [ats] section (its defaults) is its last: replaced by the one tested
    let head = &vrths[..vrths.find("\n[ats]").unwrap()];
    let with = |extra: &str| {
        format!(
            "{}\n[ats]\n{extra}\n",
            head.lines()
                .map(|l| if l.starts_with("controllers = ") {
                    "controllers = [\"pi-lead\", \"lqr\", \"ats\"]"
                } else {
                    l
                })
                .collect::<Vec<_>>()
                .join("\n")
        )
    };
    // as written, the section is the defaults
    let sc = Scenario::from_toml_str(&vrths, "<s>").unwrap();
    assert!(sc.ats.is_default(), "{:?}", sc.ats);
    for (extra, key, what) in [
        ("window = 0.0", "ats.window", "> 0"),
        ("window_points = 2", "ats.window_points", ">= 3"),
        ("filter_order = 0", "ats.filter_order", "1..=20"),
        ("filter_cutoff = 3000.0", "ats.filter_cutoff", "Nyquist"),
        ("start_threshold = -1.0", "ats.start_threshold", ""),
        ("max_change = [0.2, -1e-3, 1e-4]", "ats.max_change[1]", ""),
        ("lower = [1.4, 0.0, 0.0]", "ats.lower[0]", "upper[0]"),
        ("initial = [1.0, 0.1, 0.0]", "ats.initial[1]", "[0, 0.08]"),
        (
            "window_points = 20000",
            "ats.window_points",
            "half a sample",
        ),
        (
            "converters = { span = 1.0, quantum = 2.0 }",
            "ats.converters.quantum",
            "",
        ),
    ] {
        let e = bad(&with(extra));
        assert!(e.contains(key) && e.contains(what), "{extra}: {e}");
    }
    let e = bad(&with("gain = 1.0"));
    assert!(e.contains("unknown field `gain`"), "{e}");
    // `ats` needs a component plant
    let e = bad("controllers = [\"lqr\", \"ats\"]");
    assert!(
        e.contains("`ats`") && e.contains("plant = \"components\""),
        "{e}"
    );
    // the defaults read back, and a valid section is taken as written
    let sc =
        Scenario::from_toml_str(&with("window_points = 32\nconverters = false"), "<s>").unwrap();
    assert_eq!(sc.ats.window_points, 32);
    assert_eq!(sc.ats.converters, None);
    assert!(matches!(
        Ats::new(&AtsConfig::default(), 0, TS),
        Err(ControllerError::Parts { kind: "ats", .. })
    ));
}
