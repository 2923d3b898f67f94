//! The ground-motion signal (`kind = "ground-motion"`): interpolation at and between the
//! record's samples, zero outside, scale and channels, the El Centro record of
//! `data/vrths/` (PGA 3.135 m/s²), and malformed records refused with `signal.path`, the
//! file and the line.

use std::path::{Path, PathBuf};

use dss_nn::signal::{
    Excitation, GroundMotion, GroundMotionConfig, SignalConfig, SignalError, build_signal,
};

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join("vrths")
}

fn cfg(path: &str) -> GroundMotionConfig {
    GroundMotionConfig {
        path: PathBuf::from(path),
        scale: 1.0,
        channels: 1,
    }
}

fn parse(text: &str, c: &GroundMotionConfig) -> Result<GroundMotion, SignalError> {
    GroundMotion::from_csv_text(text, Path::new("rec.csv"), c)
}

#[test]
fn vrths_ground_motion_interpolates_scales_and_is_zero_outside() {
    let text = "t,ag\n0.5,1.0\n1.0,-2.0\n1.5,0.25\n";
    let c = GroundMotionConfig {
        scale: 0.4,
        channels: 3,
        ..cfg("rec.csv")
    };
    let g = parse(text, &c).unwrap();
    assert_eq!(g.times(), [0.5, 1.0, 1.5]);
    assert_eq!(g.record(), [1.0, -2.0, 0.25]);
    assert_eq!(g.n_channels(), 3);
    assert_eq!(g.duration(), 1.5);
    assert_eq!(g.pga(), 0.4 * 2.0);
    // (t, unscaled value): before the first time, at the samples (exact), between them
    // (linear), at and after the end
    let cases = [
        (-1.0, 0.0),
        (0.0, 0.0),
        (0.499, 0.0),
        (0.5, 1.0),
        (0.625, 1.0 - 0.25 * 3.0),
        (0.75, -0.5),
        (1.0, -2.0),
        (1.1, -2.0 + 0.2 * 2.25),
        (1.5, 0.25),
        (1.500_001, 0.0),
        (10.0, 0.0),
    ];
    let mut out = [9.0; 3];
    for (t, want) in cases {
        g.eval(t, &mut out);
        for v in out {
            assert!(
                (v - 0.4 * want).abs() <= 1e-15,
                "t = {t}: {v} vs {}",
                0.4 * want
            );
        }
    }
    // at the samples the value is the record's times the scale, bit for bit
    g.eval(1.0, &mut out);
    assert_eq!(out, [0.4 * -2.0; 3]);
    // a negative scale reverses the polarity
    let neg = parse(
        text,
        &GroundMotionConfig {
            scale: -1.0,
            ..cfg("rec.csv")
        },
    )
    .unwrap();
    assert_eq!(neg.accel(0.75), 0.5);
    assert_eq!(neg.pga(), 2.0);
}

#[test]
fn vrths_ground_motion_el_centro_record() {
    let toml = "kind = \"ground-motion\"\npath = \"el-centro-1940-ns.csv\"\nscale = 0.4\n";
    let sc: SignalConfig = toml::from_str(toml).unwrap();
    sc.validate().unwrap();
    let SignalConfig::GroundMotion(c) = &sc else {
        panic!("{sc:?}")
    };
    assert_eq!((c.scale, c.channels), (0.4, 1));
    let s = build_signal(&sc, &data_dir()).unwrap();
    assert_eq!(s.n_channels(), 1);
    assert_eq!(s.duration(), 41.18);
    let g = GroundMotion::from_file(&data_dir().join("el-centro-1940-ns.csv"), &cfg("x")).unwrap();
    assert_eq!(g.times().len(), 2060);
    // 0.02 s steps from 0
    for (i, t) in g.times().iter().enumerate() {
        assert!((t - 0.02 * i as f64).abs() < 1e-9, "t[{i}] = {t}");
    }
    // PGA 3.135 m/s² (the published value, 4 digits), at 7.02 s
    assert!((g.pga() - 3.135).abs() < 5e-4, "PGA {}", g.pga());
    assert_eq!(g.accel(g.times()[351]).abs(), g.pga());
    assert!((g.times()[351] - 7.02).abs() < 1e-9);
    // at 40 %: the scaled peak, and the signal through build_signal the same
    let scaled = GroundMotion::from_file(
        &data_dir().join("el-centro-1940-ns.csv"),
        &GroundMotionConfig {
            scale: 0.4,
            ..cfg("x")
        },
    )
    .unwrap();
    assert_eq!(scaled.pga(), 0.4 * g.pga());
    let mut out = [0.0];
    for t in [0.0, 5.01, 7.02, 7.0301, 20.0, 36.18, 41.18, 41.2] {
        s.eval(t, &mut out);
        assert_eq!(out[0], scaled.accel(t), "t = {t}");
    }
    // the motion is zero before 5 s and after 36.18 s (its first and last non-zero samples)
    let t = g.times();
    let first = g.record().iter().position(|a| *a != 0.0).unwrap();
    let last = g.record().iter().rposition(|a| *a != 0.0).unwrap();
    assert!((t[first] - 5.0).abs() < 1e-9 && (t[last] - 36.18).abs() < 1e-9);
}

/// The error of a record that must be refused: its line, checked message.
fn refused(text: &str) -> (Option<u64>, String) {
    match parse(text, &cfg("rec.csv")) {
        Err(e @ SignalError::Record { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with("`signal.path`: ground-motion record rec.csv"),
                "{msg}"
            );
            let SignalError::Record { key, line, .. } = e else {
                unreachable!()
            };
            assert_eq!(key, "signal.path");
            (line, msg)
        }
        Err(e) => panic!("unexpected {e}"),
        Ok(_) => panic!("accepted {text:?}"),
    }
}

#[test]
fn vrths_ground_motion_malformed_records_name_the_line() {
    let cases: [(&str, u64, &str); 10] = [
        ("t,a\n0,0\n1,0\n", 1, "header must be `t,ag`, got `t,a`"),
        ("ag,t\n0,0\n1,0\n", 1, "header must be `t,ag`"),
        ("t,ag,x\n0,0,0\n1,0,0\n", 1, "header"),
        (
            "t,ag\n0,0\n0.02,abc\n",
            3,
            "column 2 (`ag`): `abc` is not a number",
        ),
        (
            "t,ag\n0,0\n0.02,nan\n",
            3,
            "column 2 (`ag`): value NaN is not finite",
        ),
        (
            "t,ag\n0,0\ninf,1\n",
            3,
            "column 1 (`t`): value inf is not finite",
        ),
        (
            "t,ag\n0,0\n0.02,1\n0.02,2\n",
            4,
            "time 0.02 is not greater than the previous row's 0.02",
        ),
        (
            "t,ag\n-0.1,0\n0.02,1\n",
            2,
            "the first time -0.1 is negative",
        ),
        ("t,ag\n0,0\n", 2, "needs at least 2 data rows, found 1"),
        ("t,ag\n0,0\n0.02\n", 3, "line 3"),
    ];
    for (text, line, what) in cases {
        let (got, msg) = refused(text);
        assert_eq!(got, Some(line), "{text:?}: {msg}");
        assert!(msg.contains(&format!("line {line}")), "{msg}");
        assert!(msg.contains(what), "{text:?}: {msg}");
    }
    let (line, msg) = refused("t,ag\n");
    assert_eq!(line, Some(1));
    assert!(msg.contains("found 0"), "{msg}");
    // decreasing times further down
    let (line, _) = refused("t,ag\n0,0\n0.02,0\n0.04,0\n0.03,0\n");
    assert_eq!(line, Some(5));
    // a first time > 0 is fine (zero before it)
    assert_eq!(
        parse("t,ag\n1.0,2\n2.0,2\n", &cfg("rec.csv"))
            .unwrap()
            .accel(0.5),
        0.0
    );
    // a missing file names the key and the file, no line
    let missing = SignalConfig::GroundMotion(cfg("no-such-record.csv"));
    match build_signal(&missing, &data_dir()) {
        Err(e @ SignalError::Record { line: None, .. }) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with("`signal.path`: ground-motion record ")
                    && msg.contains("no-such-record.csv")
                    && msg.contains("cannot read"),
                "{msg}"
            );
        }
        other => panic!("{:?}", other.err()),
    }
}

#[test]
fn vrths_ground_motion_config_keys() {
    let field = |text: &str| -> String {
        let sc: SignalConfig = toml::from_str(text).unwrap();
        let e = build_signal(&sc, &data_dir()).err().unwrap();
        match e {
            SignalError::Config(c) => c.field,
            other => panic!("{other}"),
        }
    };
    let base = "kind = \"ground-motion\"\npath = \"el-centro-1940-ns.csv\"\n";
    assert_eq!(field(&format!("{base}scale = 0.0")), "signal.scale");
    assert_eq!(field(&format!("{base}scale = nan")), "signal.scale");
    assert_eq!(field(&format!("{base}channels = 0")), "signal.channels");
    assert_eq!(
        field("kind = \"ground-motion\"\npath = \"\""),
        "signal.path"
    );
    assert!(
        toml::from_str::<SignalConfig>("kind = \"ground-motion\"").is_err(),
        "path required"
    );
    let e = toml::from_str::<SignalConfig>(&format!("{base}intensity = 0.4")).unwrap_err();
    assert!(e.to_string().contains("intensity"), "{e}");
    // defaults: scale 1, one channel
    let sc: SignalConfig = toml::from_str(base).unwrap();
    assert_eq!(
        sc,
        SignalConfig::GroundMotion(GroundMotionConfig {
            path: "el-centro-1940-ns.csv".into(),
            scale: 1.0,
            channels: 1
        })
    );
    let s = build_signal(&sc, &data_dir()).unwrap();
    assert_eq!(s.n_channels(), 1);
}

#[test]
fn vrths_ground_motion_scale_is_a_sweep_path() {
    use dss_nn::scenario::{ParamKind, known_paths, param_kind, set_value};
    let mut sc = crate::common::scenario("nominal.toml");
    sc.signal = SignalConfig::GroundMotion(GroundMotionConfig {
        scale: 0.4,
        ..cfg("el-centro-1940-ns.csv")
    });
    assert!(known_paths(&sc).contains(&"signal.scale"));
    assert_eq!(param_kind(&sc, "signal.scale"), Ok(ParamKind::Real));
    assert!(param_kind(&sc, "signal.channels").is_err());
    set_value(&mut sc, &"signal.scale".parse().unwrap(), true, 0.5).unwrap();
    let SignalConfig::GroundMotion(c) = &sc.signal else {
        unreachable!()
    };
    assert_eq!(c.scale, 0.2);
}
