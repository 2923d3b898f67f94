//! The excitation options added for everyday use: the linear fade-in of the sine and the
//! step (closed forms), a road CSV with separate front and rear columns (no wheelbase
//! delay), the `kind` default and the tag anywhere in the section, and the sampled signal
//! statistics the warnings use.

use std::f64::consts::PI;
use std::path::Path;

use dss_nn::scenario::lint::SignalStats;
use dss_nn::signal::{
    Excitation, RoadCsv, RoadCsvConfig, SignalConfig, Sine, SineConfig, Step, StepConfig,
};

fn d(sig: &dyn Excitation, t: f64) -> Vec<f64> {
    let mut out = vec![0.0; sig.n_channels()];
    sig.eval(t, &mut out);
    out
}

#[test]
fn sine_fade_in_is_a_linear_envelope_then_the_plain_sine() {
    let cfg = SineConfig {
        amplitude: 2e-3,
        frequency_hz: 3.0,
        phase: 0.4,
        duration: 4.0,
        fade_in: 0.5,
        delays: Some(vec![0.0, 0.25]),
        ..SineConfig::default()
    };
    let faded = Sine::new(&cfg).unwrap();
    let plain = Sine::new(&SineConfig {
        fade_in: 0.0,
        ..cfg.clone()
    })
    .unwrap();
    for k in 0..=4000 {
        let t = k as f64 * 1e-3;
        let (a, b) = (d(&faded, t), d(&plain, t));
        for (j, tau) in [0.0, 0.25].into_iter().enumerate() {
            let tl = t - tau;
            let expect = if tl < 0.0 {
                0.0
            } else {
                (tl / 0.5).min(1.0) * 2e-3 * (2.0 * PI * 3.0 * tl + 0.4).sin()
            };
            assert!((a[j] - expect).abs() <= 1e-18, "t = {t}, j = {j}");
            if tl >= 0.5 {
                // after the fade-in the sine itself, bit for bit
                assert_eq!(a[j], b[j], "t = {t}");
            }
        }
    }
    // without fade-in the signal is the former one exactly: 1 * A * sin(...)
    let t = 0.123;
    assert_eq!(d(&plain, t)[0], 2e-3 * (2.0 * PI * 3.0 * t + 0.4).sin());
}

#[test]
fn step_fade_in_is_a_ramp_of_rate_amplitude_over_fade_in() {
    let cfg = StepConfig {
        amplitude: -3e-3,
        time: 0.2,
        duration: 1.0,
        fade_in: 0.1,
        delays: Some(vec![0.0, 0.05]),
        ..StepConfig::default()
    };
    let s = Step::new(&cfg).unwrap();
    for (t, expect) in [
        (0.0, [0.0, 0.0]),
        (0.2, [0.0, 0.0]),
        (0.225, [-0.75e-3, 0.0]),
        (0.25, [-1.5e-3, 0.0]),
        (0.3, [-3e-3, -1.5e-3]),
        (0.35, [-3e-3, -3e-3]),
        (0.9, [-3e-3, -3e-3]),
    ] {
        let v = d(&s, t);
        for j in 0..2 {
            assert!(
                (v[j] - expect[j]).abs() < 1e-15,
                "t = {t}: {v:?} vs {expect:?}"
            );
        }
    }
    // the sampled rate is A / T_f, from rest
    let stats = SignalStats::of(&s, 1e-3);
    for r in &stats.max_rate {
        assert!((r - 3e-2).abs() < 1e-12, "{r}");
    }
    assert_eq!(stats.max_abs, vec![3e-3, 3e-3]);
    // an ideal step jumps by A in one sample
    let ideal = Step::new(&StepConfig {
        fade_in: 0.0,
        ..cfg
    })
    .unwrap();
    let stats = SignalStats::of(&ideal, 1e-3);
    assert!((stats.max_rate[0] - 3.0).abs() < 1e-12);
    // a negative fade-in is refused with its key
    let e = Step::new(&StepConfig {
        fade_in: -1.0,
        ..StepConfig::default()
    })
    .unwrap_err();
    assert_eq!(e.field, "fade_in");
}

#[test]
fn road_csv_front_and_rear_columns_each_drive_their_wheel() {
    let cfg = RoadCsvConfig {
        path: "r.csv".into(),
        wheelbase: 1.7,
        speed: 2.0,
        duration: None,
    };
    let two = "t,d1,d2\n0,0,0\n1,0.002,-0.001\n2,0.002,0.001\n";
    let r = RoadCsv::from_csv_text(two, Path::new("r.csv"), &cfg).unwrap();
    assert_eq!(r.delays(), [0.0, 0.0]);
    for (t, front, rear) in [
        (0.5, 1e-3, -0.5e-3),
        (1.5, 2e-3, 0.0),
        (-0.1, 0.0, 0.0),
        (3.0, 2e-3, 1e-3),
    ] {
        let v = d(&r, t);
        assert!(
            (v[0] - front).abs() < 1e-15 && (v[1] - rear).abs() < 1e-15,
            "{t}: {v:?}"
        );
        assert_eq!(r.front(t), v[0]);
        assert_eq!(r.rear(t), Some(v[1]));
    }
    assert_eq!(r.duration(), 2.0);
    // by distance: t = x / speed, still no delay
    let by_x = "x,d1,d2\n0,0,0\n4,0.004,0.002\n";
    let r = RoadCsv::from_csv_text(by_x, Path::new("r.csv"), &cfg).unwrap();
    let v = d(&r, 1.0);
    assert!(
        (v[0] - 2e-3).abs() < 1e-15 && (v[1] - 1e-3).abs() < 1e-15,
        "{v:?}"
    );
    // one column: the rear is the front delayed by wheelbase / speed, as before
    let one = RoadCsv::from_csv_text("t,d\n0,0\n1,0.002\n", Path::new("r.csv"), &cfg).unwrap();
    assert_eq!(one.delays(), [0.0, 0.85]);
    assert_eq!(one.rear(0.5), None);
    // a bad header lists the accepted ones; a bad rear value names its column
    let e = RoadCsv::from_csv_text("t,front,rear\n0,0,0\n", Path::new("r.csv"), &cfg).unwrap_err();
    assert!(e.to_string().contains("`t,d1,d2`"), "{e}");
    let e =
        RoadCsv::from_csv_text("t,d1,d2\n0,0,0\n1,0,x\n", Path::new("r.csv"), &cfg).unwrap_err();
    assert!(e.to_string().contains("line 3, column 3 (`d2`)"), "{e}");
}

#[test]
fn signal_sections_take_chirp_by_default_and_the_tag_anywhere() {
    // parsed on their own (no scenario loader): the tag first, last, or absent
    let first: SignalConfig = toml::from_str("kind = \"sine\"\nfrequency_hz = 4.0\n").unwrap();
    let last: SignalConfig = toml::from_str("frequency_hz = 4.0\nkind = \"sine\"\n").unwrap();
    assert_eq!(first, last);
    assert!(matches!(first, SignalConfig::Sine(ref c) if c.frequency_hz == 4.0));
    let none: SignalConfig = toml::from_str("amplitude = 1e-3\n").unwrap();
    assert!(matches!(none, SignalConfig::Chirp(ref c) if c.amplitude == 1e-3));
    let empty: SignalConfig = toml::from_str("").unwrap();
    assert_eq!(empty, SignalConfig::default());
    // the same through serde_json (a buffering path that is not toml)
    let j: SignalConfig = serde_json::from_str(r#"{"frequency_hz": 4.0, "kind": "sine"}"#).unwrap();
    assert_eq!(j, first);
    // errors: unknown kind, a key of another kind, a non-string tag
    let e = toml::from_str::<SignalConfig>("kind = \"noise\"\n").unwrap_err();
    assert!(e.to_string().contains("unknown variant `noise`"), "{e}");
    let e = toml::from_str::<SignalConfig>("kind = \"sine\"\nf0_hz = 1.0\n").unwrap_err();
    assert!(e.to_string().contains("unknown field `f0_hz`"), "{e}");
    let e = toml::from_str::<SignalConfig>("f0_hz = 1.0\nkind = 3\n").unwrap_err();
    assert!(e.to_string().contains("`kind` must be a string"), "{e}");
    // a serialized signal reads back equal (fade_in written only when set)
    for cfg in [
        first,
        SignalConfig::Step(StepConfig {
            fade_in: 0.2,
            ..StepConfig::default()
        }),
    ] {
        let text = toml::to_string(&cfg).unwrap();
        assert_eq!(
            toml::from_str::<SignalConfig>(&text).unwrap(),
            cfg,
            "{text}"
        );
    }
    let text = toml::to_string(&SignalConfig::Sine(SineConfig::default())).unwrap();
    assert!(!text.contains("fade_in"), "{text}");
}
