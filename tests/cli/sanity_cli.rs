//! Input sanity from outside: arrays of the wrong length and delays that do not fit the
//! plant are refused with the key; errors inside `[signal]` and `[truth]` point at the
//! offending line; `[truth]` and `[signal]` without their tag take the defaults; warnings
//! for what is probably wrong, refused with `--strict`; `input_scale = "auto"`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-sanity-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `dss-nn run s.toml --out <dir>/out --quiet --no-plots [extra]` on `text`.
fn run(name: &str, text: &str, extra: &[&str]) -> (Output, PathBuf) {
    let dir = tmp(name);
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = Command::new(BIN)
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--no-plots"])
        .args(extra)
        .output()
        .unwrap();
    (o, out)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Refused, nothing written, the message contains every `must`.
fn refused(name: &str, text: &str, must: &[&str]) {
    let (o, out) = run(name, text, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{name}: {err}");
    assert!(!out.exists(), "{name}: output written");
    for m in must {
        assert!(err.contains(m), "{name}: {err:?} does not contain {m:?}");
    }
}

/// Accepted; returns stderr.
fn accepted(name: &str, text: &str) -> String {
    let (o, out) = run(name, text, &[]);
    let err = stderr(&o);
    assert!(o.status.success(), "{name}: {err}");
    assert!(out.join("summary.csv").is_file(), "{name}: no summary");
    err
}

const SHORT: &str = "controllers = [\"lqr\"]\n[signal]\nkind = \"chirp\"\nduration = 0.5\nramp_time = 0.5\n\
                     delays = [0.0, 0.1]\n";

#[test]
fn arrays_longer_or_shorter_than_the_channels_are_refused_with_the_key() {
    // the third value used to be dropped silently
    refused(
        "k3-long",
        "[rig]\nk3 = [34.8e3, 39.5e3, 1.0]\n",
        &["line 2", "invalid length 3", "front, rear", "(in `rig.k3`)"],
    );
    refused(
        "c3-short",
        "[rig]\nc3 = [717.0]\n",
        &["line 2", "invalid length 1", "(in `rig.c3`)"],
    );
    refused(
        "lag-long",
        "[truth.actuator]\nlag = [0.0, 0.0, 0.0]\n",
        &["line 2", "invalid length 3", "(in `truth.actuator.lag`)"],
    );
    refused(
        "gain-long",
        "[truth]\nmodel = \"rigid-body\"\n[truth.actuator]\ngain = [40.0, 40.0, 40.0]\n",
        &["line 4", "invalid length 3", "(in `truth.actuator.gain`)"],
    );
    refused(
        "friction-long",
        "[truth.strut]\ncoulomb_friction = [1.0, 2.0, 3.0]\n",
        &["line 2", "(in `truth.strut.coulomb_friction`)"],
    );
}

#[test]
fn delays_that_do_not_fit_the_plant_are_refused_at_load_with_the_key() {
    refused(
        "delays-3",
        "[signal]\nkind = \"sine\"\ndelays = [0.0, 0.5, 1.0]\n",
        &[
            "line 3",
            "`signal.delays`",
            "has 3 values",
            "2 excitation channels",
        ],
    );
    refused(
        "delays-1",
        "[signal]\nkind = \"chirp\"\ndelays = [0.0]\n",
        &["`signal.delays`", "has 1 value"],
    );
    // a SISO transfer-function plant with the (2-channel) default delays
    let tf = "plant = \"tf\"\n[truth]\nmodel = \"dss-linear\"\n[tf]\n\
              g1 = [[{ num = [1.0], den = [1.0, 1.0] }]]\n\
              g0 = [[{ num = [1.0], den = [1.0, 1.0] }]]\n\
              g2 = [[{ num = [1.0], den = [1.0, 3.0] }]]\n";
    refused(
        "tf-default-delays",
        tf,
        &["`signal.wheelbase`", "1 excitation channel"],
    );
    refused(
        "tf-road",
        &format!("{tf}[signal]\nkind = \"road-iso8608\"\n"),
        &["`signal.kind`", "2 wheels"],
    );
    // a ground-motion record's channel count, refused before any channel is formed
    let vrths = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/vrths-case1.toml"),
    )
    .unwrap()
    .replace(
        "scale = 0.4\n",
        "scale = 0.4\nchannels = 1000000000000000\n",
    );
    assert!(vrths.contains("channels = 1000000000000000"));
    refused(
        "ground-motion-channels",
        &vrths,
        &[
            "`signal.channels`",
            "1000000000000000 channels",
            "1 excitation channel",
        ],
    );
}

#[test]
fn errors_inside_signal_and_truth_point_at_the_offending_line() {
    // unknown key, wrong type, wrong tag, at their own line; the tag may come last
    refused(
        "signal-unknown",
        "name = \"x\"\n[signal]\nkind = \"sine\"\namplitude = 1e-3\nfrequenzy_hz = 3.0\n",
        &[
            "line 5",
            "unknown field `frequenzy_hz`",
            "(in `signal.frequenzy_hz`)",
        ],
    );
    refused(
        "signal-type",
        "[signal]\namplitude = 1e-3\nfrequency_hz = \"three\"\nkind = \"sine\"\n",
        &[
            "line 3",
            "invalid type: string \"three\"",
            "(in `signal.frequency_hz`)",
        ],
    );
    refused(
        "signal-kind",
        "[signal]\nduration = 2.0\nkind = \"noise\"\n",
        &["line 3", "unknown variant `noise`", "(in `signal.kind`)"],
    );
    refused(
        "truth-unknown",
        "[truth]\nmodel = \"rigid-body\"\nsubsteps = 8\n[truth.body]\nmass_scale = 1.1\nmas_scale = 1.0\n",
        &[
            "line 6",
            "unknown field `mas_scale`",
            "(in `truth.body.mas_scale`)",
        ],
    );
    refused(
        "truth-type",
        "[truth]\nsubsteps = \"eight\"\n",
        &["line 2", "(in `truth.substeps`)"],
    );
    refused(
        "truth-dss-key",
        "[truth]\nmodel = \"dss-linear\"\nsubsteps = 3\n",
        &["line 3", "unknown field `substeps`"],
    );
    // validation errors name the key's line too
    refused(
        "signal-value",
        "name = \"x\"\n\n[signal]\nkind = \"sine\"\nfrequency_hz = -1.0\n",
        &["s.toml, line 5: `signal.frequency_hz`: must be > 0"],
    );
    refused(
        "truth-value",
        "[truth]\nmodel = \"rigid-body\"\n[truth.actuator]\n\ngain = [40.0, -1.0]\n",
        &["line 5: `truth.actuator.gain[1]`"],
    );
}

#[test]
fn sections_without_their_tag_take_the_default_kind_and_model() {
    // `[truth]` without `model` is the rigid-body truth; `[signal]` without `kind` the chirp
    accepted(
        "no-model",
        "controllers = [\"lqr\"]\n[truth]\nsubsteps = 4\n[truth.actuator]\nlag = [0.001, 0.001]\n\
         [signal]\nduration = 0.5\nramp_time = 0.5\n",
    );
    // the truth model must still fit the plant, named at load
    refused(
        "qm-dss-linear",
        "[truth]\nmodel = \"dss-linear\"\n",
        &[
            "`truth.model`",
            "`dss-linear` needs another plant",
            "plant = \"tf\"",
        ],
    );
}

fn warnings_of(err: &str) -> Vec<&str> {
    err.lines().filter(|l| l.starts_with("warning:")).collect()
}

#[test]
fn probable_mistakes_warn_and_strict_refuses_them() {
    let cases: [(&str, &str, &str); 6] = [
        (
            "stroke",
            "[signal]\nkind = \"sine\"\namplitude = 0.06\nfrequency_hz = 0.2\nduration = 3.0\n\
             delays = [0.0, 0.1]\n[truth.actuator]\nstroke_limit = [0.05, 0.1]\n",
            "`signal.amplitude`: max |d1| = 60 mm exceeds the actuator stroke",
        ),
        (
            "velocity",
            "[signal]\nkind = \"step\"\nduration = 0.5\ndelays = [0.0, 0.1]\n\
             [truth.actuator]\nvelocity_limit = [0.3, 100.0]\n",
            "set `signal.fade_in`",
        ),
        (
            "nyquist",
            "[signal]\nkind = \"sine\"\nfrequency_hz = 600.0\nduration = 0.5\ndelays = [0.0, 0.1]\n",
            "`signal.frequency_hz`: 600 Hz is not below the Nyquist frequency 500 Hz",
        ),
        (
            "late-channel",
            "[signal]\nkind = \"sine\"\nduration = 0.5\ndelays = [0.0, 0.85]\n",
            "`signal.delays`: channel 2 is delayed by 0.85 s",
        ),
        (
            "late-truth",
            "[signal]\nduration = 0.5\nramp_time = 0.5\ndelays = [0.0, 0.1]\n\
             [truth.actuator]\ndelay_samples = 600\n",
            "`truth.actuator.delay_samples`: 600 samples",
        ),
        (
            "input-scale",
            "controllers = [\"lqr-nn-composite\"]\n[signal]\nduration = 0.5\nramp_time = 0.5\n\
             delays = [0.0, 0.1]\n[nn.composite]\ninput_scale = 40000.0\n",
            "`nn.composite.input_scale`: input_scale x max|d|",
        ),
    ];
    for (name, text, must) in cases {
        let text = if text.contains("controllers") {
            text.to_string()
        } else {
            format!("controllers = [\"lqr\"]\n{text}")
        };
        let err = accepted(name, &text);
        let w = warnings_of(&err);
        assert_eq!(w.len(), 1, "{name}: {err}");
        assert!(w[0].contains(must), "{name}: {:?} lacks {must:?}", w[0]);
        let (o, out) = run(&format!("{name}-strict"), &text, &["--strict"]);
        assert_eq!(o.status.code(), Some(1), "{name} --strict accepted");
        let err = stderr(&o);
        assert!(err.contains("refused with --strict"), "{name}: {err}");
        assert!(!out.exists(), "{name}: --strict wrote output");
    }
    // the fix the velocity warning suggests: a 20 ms fade-in needs 0.125 m/s
    let err = accepted(
        "velocity-faded",
        "controllers = [\"lqr\"]\n[signal]\nkind = \"step\"\nduration = 0.5\nfade_in = 0.02\n\
         delays = [0.0, 0.1]\n[truth.actuator]\nvelocity_limit = [0.3, 0.3]\n",
    );
    assert!(warnings_of(&err).is_empty(), "{err}");
    // the shipped scenarios warn about nothing
    for cfg in [
        "paper.toml",
        "road.toml",
        "msd.toml",
        "nominal.toml",
        "vrths-case1.toml",
        "components-template.toml",
    ] {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs")
            .join(cfg);
        let sc = dss_nn::scenario::Scenario::load(&p).unwrap();
        let setup = dss_nn::sim::Setup::new(&sc).unwrap();
        let signal = setup.signal().unwrap();
        let stats = dss_nn::scenario::lint::SignalStats::of(signal.as_ref(), sc.sample_time);
        let w = dss_nn::scenario::lint::warnings(&sc, &stats);
        assert!(w.is_empty(), "{cfg}: {w:?}");
    }
}

#[test]
fn auto_input_scale_is_one_over_the_peak_excitation_of_the_run() {
    let text = format!(
        "controllers = [\"lqr-nn-composite\"]\n{}\n[nn.composite]\ninput_scale = \"auto\"\n",
        SHORT.replace("controllers = [\"lqr\"]\n", "")
    );
    let (o, out) = run("auto", &text, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(warnings_of(&stderr(&o)).is_empty(), "{}", stderr(&o));
    let resolved = std::fs::read_to_string(out.join("scenario.resolved.toml")).unwrap();
    let sc = dss_nn::scenario::Scenario::from_toml_str(&resolved, "resolved.toml").unwrap();
    let scale = sc.nn.composite.input_scale;
    // max|d| from the recorded excitation (shortest round-trip numbers: exact)
    let ts = std::fs::read_to_string(out.join("timeseries-lqr-nn-composite.csv")).unwrap();
    let mut lines = ts.lines();
    let h: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (d1, d2) = (
        h.iter().position(|c| *c == "d1").unwrap(),
        h.iter().position(|c| *c == "d2").unwrap(),
    );
    let peak = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            v[d1].abs().max(v[d2].abs())
        })
        .fold(0.0, f64::max);
    assert!(peak > 1e-3 && peak <= 2.5e-3, "{peak}");
    assert_eq!(scale, 1.0 / peak, "input_scale {scale} vs 1 / {peak}");
    // a signal that does not move cannot set it
    refused(
        "auto-zero",
        &text.replace("duration = 0.5", "duration = 0.5\namplitude = 0.0"),
        &["`nn.composite.input_scale`", "max|d| = 0"],
    );
    refused(
        "auto-typo",
        &text.replace("\"auto\"", "\"automatic\""),
        &["(in `nn.composite.input_scale`)", "line"],
    );
}

#[test]
fn road_csv_with_front_and_rear_columns_drives_each_wheel_with_its_own_profile() {
    let dir = tmp("road2");
    std::fs::write(
        dir.join("road.csv"),
        "t,d1,d2\n0,0,0\n0.2,0.001,-0.002\n0.4,0,0\n",
    )
    .unwrap();
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "controllers = [\"lqr\"]\n[signal]\nkind = \"road-csv\"\npath = \"road.csv\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = Command::new(BIN)
        .args([
            "run",
            file.to_str().unwrap(),
            "--quiet",
            "--no-plots",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let ts = std::fs::read_to_string(out.join("timeseries-lqr.csv")).unwrap();
    // t = 0.1 s: halfway up both ramps, no wheelbase delay on the rear
    let row: Vec<f64> = ts
        .lines()
        .nth(101)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(row[0], 0.1);
    assert!((row[1] - 0.0005).abs() < 1e-15, "{}", row[1]);
    assert!((row[2] + 0.001).abs() < 1e-15, "{}", row[2]);
}

#[test]
fn a_component_plant_on_the_qm_rigs_design_weights_is_warned_about() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/vrths-case1.toml");
    let mut sc = dss_nn::scenario::Scenario::load(&p).unwrap();
    sc.design = dss_nn::design::DesignWeights::default();
    let setup = dss_nn::sim::Setup::new(&sc).unwrap();
    let signal = setup.signal().unwrap();
    let stats = dss_nn::scenario::lint::SignalStats::of(signal.as_ref(), sc.sample_time);
    let w = dss_nn::scenario::lint::warnings(&sc, &stats);
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].key, "design");
    for part in [
        "lqr_r = 0.01",
        "kalman_rn = 0.25",
        "`design.lqr_r`",
        "`design.kalman_rn`",
    ] {
        assert!(w[0].message.contains(part), "{}", w[0].message);
    }
    // the same weights on a row that is not a DSS controller: nothing to warn about
    sc.controllers = vec![dss_nn::controller::ControllerKind::PiLead];
    assert!(dss_nn::scenario::lint::warnings(&sc, &stats).is_empty());
}
