//! Tests of the excitation signals: the paper's chirp (closed-form frequency, envelope and
//! delay), sine, step and road-profile CSV files (parsing, interpolation, error messages).

use std::path::{Path, PathBuf};

use dss_nn::signal::{
    Chirp, ChirpConfig, Excitation, PAPER_DELAYS, RoadCsv, RoadCsvConfig, SignalConfig,
    SignalError, build_signal,
};

fn paper_chirp() -> Chirp {
    Chirp::new(&ChirpConfig::default()).unwrap()
}

fn d(sig: &dyn Excitation, t: f64) -> Vec<f64> {
    let mut out = vec![0.0; sig.n_channels()];
    sig.eval(t, &mut out);
    out
}

/// Zero-crossing times of channel 0 in `[a, b]`, located by sampling at `dt` and linear
/// interpolation.
fn crossings(sig: &dyn Excitation, a: f64, b: f64, dt: f64) -> Vec<f64> {
    let n = ((b - a) / dt).round() as usize;
    let mut out = Vec::new();
    let mut prev = (a, d(sig, a)[0]);
    for i in 1..=n {
        let t = a + i as f64 * dt;
        let v = d(sig, t)[0];
        if prev.1 != 0.0 && (prev.1 < 0.0) != (v < 0.0) {
            out.push(prev.0 + (t - prev.0) * prev.1 / (prev.1 - v));
        }
        prev = (t, v);
    }
    out
}

#[test]
fn truth_signal_chirp_defaults_are_the_paper_test() {
    let c = ChirpConfig::default();
    assert_eq!(
        (c.f0_hz, c.f1_hz, c.duration, c.amplitude, c.ramp_time),
        (10.0, 2.0, 20.0, 2.5e-3, 20.0)
    );
    let s = build_signal(&SignalConfig::default(), Path::new(".")).unwrap();
    assert_eq!(s.n_channels(), 2);
    assert_eq!(s.duration(), 20.0);
    assert_eq!(paper_chirp().delays(), PAPER_DELAYS);
    // delays from wheelbase and speed
    let derived = Chirp::new(&ChirpConfig {
        wheelbase: Some(1.7),
        speed: Some(2.0),
        ..Default::default()
    })
    .unwrap();
    assert_eq!(derived.delays(), [0.0, 1.7 / 2.0]);
}

#[test]
fn truth_signal_chirp_frequency_from_zero_crossings() {
    let c = paper_chirp();
    // f(t) = 10 - 8 t / 20 Hz; 2 f(t) zero crossings per second
    for (a, b) in [(0.5, 1.5), (18.5, 19.5)] {
        let z = crossings(&c, a, b, 1e-5);
        // the count equals the number of multiples of pi the phase passes
        let want = ((c.phase(b) / std::f64::consts::PI).floor()
            - (c.phase(a) / std::f64::consts::PI).floor()) as usize;
        assert_eq!(z.len(), want);
        let mid = 0.5 * (a + b);
        let rate = z.len() as f64 / (b - a);
        assert!(
            (rate - 2.0 * c.frequency_hz(mid)).abs() <= 1.0,
            "[{a}, {b}]: {rate} crossings/s vs 2 f = {}",
            2.0 * c.frequency_hz(mid)
        );
        // local frequency from each half period: 1 / (2 dt) = f(midpoint), exact for a
        // linear sweep; the crossing location error is ~1e-12 s
        for w in z.windows(2) {
            let f_local = 1.0 / (2.0 * (w[1] - w[0]));
            let f_mid = c.frequency_hz(0.5 * (w[0] + w[1]));
            assert!(
                (f_local - f_mid).abs() < 1e-6 * f_mid,
                "t = {}: {f_local} Hz vs {f_mid} Hz",
                w[0]
            );
        }
    }
    assert_eq!(c.frequency_hz(0.0), 10.0);
    assert_eq!(c.frequency_hz(20.0), 2.0);
}

#[test]
fn truth_signal_chirp_envelope_ramps_linearly() {
    let c = paper_chirp();
    // |d| <= A(t) = 2.5e-3 t / 20 everywhere, with equality at the crests phi = pi/2 + n pi
    for i in 0..20_000 {
        let t = i as f64 * 1e-3;
        assert!(d(&c, t)[0].abs() <= 2.5e-3 * t / 20.0 * (1.0 + 1e-14));
    }
    // crests: solve 2 pi (f0 t + (f1 - f0) t^2 / (2 T)) = pi/2 + n pi for t
    let (f0, k) = (10.0, (2.0 - 10.0) / 20.0);
    let mut n_crests = 0;
    for n in 0..200 {
        let target = (0.5 + n as f64) / 2.0; // cycles
        // k/2 t^2 + f0 t - target = 0, smaller root
        let disc = f0 * f0 + 2.0 * k * target;
        if disc < 0.0 {
            break;
        }
        let t = (-f0 + disc.sqrt()) / k;
        if !(0.0..=20.0).contains(&t) {
            continue;
        }
        let v = d(&c, t)[0].abs();
        let a = 2.5e-3 * t / 20.0;
        assert!((v - a).abs() < 1e-12 * 2.5e-3, "crest t = {t}: {v} vs {a}");
        n_crests += 1;
    }
    assert!(n_crests > 100);
    // ramp_time shorter than the test: held after the ramp
    let short = Chirp::new(&ChirpConfig {
        ramp_time: 5.0,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(short.envelope(2.5), 1.25e-3);
    assert_eq!(short.envelope(12.0), 2.5e-3);
    // zero ramp: full amplitude at once
    let none = Chirp::new(&ChirpConfig {
        ramp_time: 0.0,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(none.envelope(0.0), 2.5e-3);
}

#[test]
fn truth_signal_rear_channel_is_front_delayed_exactly() {
    let c = paper_chirp();
    for i in 0..2000 {
        let t = i as f64 * 0.01;
        let v = d(&c, t);
        if t < 0.85 {
            assert_eq!(v[1], 0.0, "t = {t}");
        } else {
            assert_eq!(v[1], c.base(t - 0.85), "t = {t}");
        }
        assert_eq!(v[0], c.base(t));
    }
    assert_eq!(d(&c, -1.0), [0.0, 0.0]);
}

#[test]
fn truth_signal_sine_and_step_from_toml() {
    let sine: SignalConfig = toml::from_str(
        "kind = \"sine\"\namplitude = 1e-3\nfrequency_hz = 4.0\nphase = 0.5\ndelays = [0.0, 0.25, 1.0]",
    )
    .unwrap();
    let s = build_signal(&sine, Path::new(".")).unwrap();
    assert_eq!(s.n_channels(), 3);
    let w = 2.0 * std::f64::consts::PI * 4.0;
    for t in [0.0, 0.1, 0.3, 1.7] {
        let v = d(s.as_ref(), t);
        for (j, tau) in [0.0, 0.25, 1.0].into_iter().enumerate() {
            let want = if t < tau {
                0.0
            } else {
                1e-3 * (w * (t - tau) + 0.5).sin()
            };
            assert!((v[j] - want).abs() < 1e-15, "t = {t} ch {j}");
        }
    }
    let step: SignalConfig = toml::from_str(
        "kind = \"step\"\namplitude = 2e-3\ntime = 0.5\nwheelbase = 1.0\nspeed = 4.0",
    )
    .unwrap();
    let s = build_signal(&step, Path::new(".")).unwrap();
    assert_eq!(d(s.as_ref(), 0.49), [0.0, 0.0]);
    assert_eq!(d(s.as_ref(), 0.5), [2e-3, 0.0]);
    assert_eq!(d(s.as_ref(), 0.74), [2e-3, 0.0]);
    assert_eq!(d(s.as_ref(), 0.75), [2e-3, 2e-3]);
}

#[test]
fn truth_signal_config_errors_name_the_key() {
    let field = |text: &str| {
        let cfg: SignalConfig = toml::from_str(text).unwrap();
        match build_signal(&cfg, Path::new(".")) {
            Err(SignalError::Config(e)) => e.field,
            Err(e) => panic!("unexpected {e}"),
            Ok(_) => panic!("accepted {text}"),
        }
    };
    assert_eq!(field("kind = \"chirp\"\nf0_hz = 0.0"), "signal.f0_hz");
    assert_eq!(field("kind = \"chirp\"\nduration = nan"), "signal.duration");
    assert_eq!(
        field("kind = \"chirp\"\nramp_time = -1.0"),
        "signal.ramp_time"
    );
    assert_eq!(
        field("kind = \"chirp\"\ndelays = [0.0, -0.1]"),
        "signal.delays[1]"
    );
    assert_eq!(
        field("kind = \"chirp\"\ndelays = [0.0, 0.1]\nspeed = 2.0"),
        "signal.delays"
    );
    assert_eq!(field("kind = \"chirp\"\nwheelbase = 1.7"), "signal.speed");
    assert_eq!(
        field("kind = \"sine\"\nwheelbase = 1.7\nspeed = 0.0"),
        "signal.speed"
    );
    assert_eq!(field("kind = \"step\"\ntime = -1.0"), "signal.time");
    assert_eq!(
        field("kind = \"road-csv\"\npath = \"a.csv\"\nspeed = -2.0"),
        "signal.speed"
    );
    assert!(toml::from_str::<SignalConfig>("kind = \"chirp\"\nf0 = 3.0").is_err());
    assert!(toml::from_str::<SignalConfig>("kind = \"noise\"").is_err());
    assert!(
        toml::from_str::<SignalConfig>("kind = \"road-csv\"").is_err(),
        "path required"
    );
}

// ---------------------------------------------------------------- road CSV

fn tmp_file(name: &str, text: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("truth_signal");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn road_cfg(path: &str) -> RoadCsvConfig {
    RoadCsvConfig {
        path: PathBuf::from(path),
        wheelbase: 1.7,
        speed: 2.0,
        duration: None,
    }
}

#[test]
fn truth_signal_road_csv_time_profile_interpolates_and_delays() {
    let p = tmp_file("road_t.csv", "t,d\n0.5,0.0\n1.0,1e-3\n2.0,-1e-3\n");
    let dir = p.parent().unwrap();
    let cfg = SignalConfig::RoadCsv(road_cfg("road_t.csv"));
    let s = build_signal(&cfg, dir).unwrap();
    assert_eq!(s.n_channels(), 2);
    assert_eq!(s.duration(), 2.0);
    let cases = [
        (0.0, 0.0), // before the start
        (0.49, 0.0),
        (0.75, 0.5e-3), // interpolation
        (1.0, 1e-3),
        (1.25, 0.5e-3),
        (1.5, 0.0),
        (2.0, -1e-3),
        (5.0, -1e-3), // held after the end
    ];
    for (t, want) in cases {
        let v = d(s.as_ref(), t);
        assert!(
            (v[0] - want).abs() < 1e-18,
            "front t = {t}: {} vs {want}",
            v[0]
        );
        let v = d(s.as_ref(), t + 0.85);
        assert!(
            (v[1] - want).abs() < 1e-15,
            "rear t = {t}: {} vs {want}",
            v[1]
        );
    }
}

#[test]
fn truth_signal_road_csv_distance_profile_uses_speed() {
    let text = "x , d\n0.0, 0.0\n1.0, 2e-3\n4.0, 2e-3\n";
    let r = RoadCsv::from_csv_text(
        text,
        Path::new("road_x.csv"),
        &RoadCsvConfig {
            speed: 4.0,
            wheelbase: 2.0,
            duration: Some(3.0),
            ..road_cfg("road_x.csv")
        },
    )
    .unwrap();
    assert_eq!(r.times(), [0.0, 0.25, 1.0]);
    assert_eq!(r.delays(), [0.0, 0.5]);
    assert_eq!(r.duration(), 3.0);
    assert!((r.front(0.125) - 1e-3).abs() < 1e-18);
    let mut out = [0.0; 2];
    r.eval(0.625, &mut out);
    assert!((out[0] - 2e-3).abs() < 1e-18 && (out[1] - 1e-3).abs() < 1e-18);
}

fn csv_err(text: &str) -> (u64, Option<(usize, String)>, String) {
    match RoadCsv::from_csv_text(text, Path::new("bad.csv"), &road_cfg("bad.csv")) {
        Err(e @ SignalError::Csv { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("bad.csv"), "{msg}");
            let SignalError::Csv { line, column, .. } = e else {
                unreachable!()
            };
            (line, column, msg)
        }
        Err(e) => panic!("unexpected {e}"),
        Ok(_) => panic!("accepted {text:?}"),
    }
}

#[test]
fn truth_signal_road_csv_errors_name_file_line_and_column() {
    let (line, col, msg) = csv_err("t,d\n0.0,0.0\n0.1,nan\n");
    assert_eq!((line, col), (3, Some((2, "d".to_string()))));
    assert!(
        msg.contains("line 3") && msg.contains("column 2") && msg.contains("not finite"),
        "{msg}"
    );
    let (line, col, _) = csv_err("t,d\n0.0,0.0\ninf,1.0\n");
    assert_eq!((line, col), (3, Some((1, "t".to_string()))));
    let (line, col, msg) = csv_err("t,d\n0.0,0.0\n0.2,1.0\n0.2,2.0\n");
    assert_eq!((line, col), (4, Some((1, "t".to_string()))));
    assert!(msg.contains("not greater"), "{msg}");
    let (line, col, msg) = csv_err("x,d\n1.0,0.0\n0.5,1.0\n");
    assert_eq!((line, col), (3, Some((1, "x".to_string()))));
    assert!(msg.contains("distance"), "{msg}");
    let (line, _, msg) = csv_err("t,d\n0.0,0.0\n");
    assert_eq!(line, 2);
    assert!(msg.contains("at least 2"), "{msg}");
    let (line, _, msg) = csv_err("t,d\n");
    assert_eq!(line, 1);
    assert!(msg.contains("found 0"), "{msg}");
    let (line, _, msg) = csv_err("time,d\n0.0,0.0\n1.0,0.0\n");
    assert_eq!(line, 1);
    assert!(msg.contains("header"), "{msg}");
    let (line, col, msg) = csv_err("t,d\n0.0,0.0\n1.0,abc\n");
    assert_eq!((line, col), (3, Some((2, "d".to_string()))));
    assert!(msg.contains("`abc` is not a number"), "{msg}");
    let (line, _, _) = csv_err("t,d\n0.0,0.0\n1.0\n");
    assert_eq!(line, 3);
    // missing file
    match build_signal(
        &SignalConfig::RoadCsv(road_cfg("does_not_exist.csv")),
        Path::new("/nonexistent_dir"),
    ) {
        Err(e @ SignalError::Io { .. }) => {
            assert!(e.to_string().contains("does_not_exist.csv"), "{e}")
        }
        other => panic!("{:?}", other.err()),
    }
}
