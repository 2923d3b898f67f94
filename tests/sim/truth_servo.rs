//! The servo-hydraulic truth (`truth::servo_hydraulic`, the vRTHS benchmark's transfer system)
//! against the exact zero-order-hold discretization of `model::servo_hydraulic::state_space`;
//! its limits, clip mode, D/A converter, reset and input checks; `build_truth` for the
//! servo-hydraulic plant.
//!
//! Where the expected values come from: the exact ZOH of the model's realization (balanced,
//! `exp` of the augmented matrix) computed here; RK4's order (global error `O(h⁴)`: halving the
//! step divides it by 2⁴ = 16); reference runs without the limit or converter under test.

use dss_nn::lti::zoh_matrices;
use dss_nn::model::servo_hydraulic::{ServoHydraulicParams, SpecimenParams, state_space};
use dss_nn::truth::{
    OnLimit, PhysicalSubstructure, SensorConfig, ServoHydraulicTruth, ServoHydraulicTruthConfig,
    TruthConfig, TruthError, TruthPlant, build_truth,
};
use nalgebra::DVector;

/// The benchmark's sample period (s).
const TS: f64 = 1.0 / 4096.0;

/// Limits far beyond what the test inputs reach.
fn unlimited(substeps: usize) -> ServoHydraulicTruthConfig {
    ServoHydraulicTruthConfig {
        substeps,
        force_limit: 1e12,
        stroke_limit: 1e3,
        velocity_limit: 1e6,
        ..Default::default()
    }
}

fn truth(cfg: &ServoHydraulicTruthConfig, sensors: &SensorConfig) -> ServoHydraulicTruth {
    let (p, s) = (ServoHydraulicParams::default(), SpecimenParams::default());
    ServoHydraulicTruth::new(cfg, sensors, &p, &s, TS).unwrap()
}

/// A 2 mm, 3 Hz sine with a 0.5 mm, 41 Hz one on top (peak velocity ~0.17 m/s, force ~3 kN).
fn command(k: usize) -> f64 {
    let t = k as f64 * TS;
    use std::f64::consts::TAU;
    2e-3 * (TAU * 3.0 * t).sin() + 0.5e-3 * (TAU * 41.0 * t).sin()
}

fn outputs(t: &dyn PhysicalSubstructure) -> [f64; 2] {
    let (mut z, mut f) = ([0.0], [0.0]);
    t.exact_outputs(&mut z, &mut f);
    [z[0], f[0]]
}

/// `[x, F]` at `t_0 .. t_n` under `u(k)`.
fn run(t: &mut dyn PhysicalSubstructure, n: usize, u: impl Fn(usize) -> f64) -> Vec<[f64; 2]> {
    let mut out = vec![outputs(t)];
    for k in 0..n {
        t.advance(&[u(k)]).unwrap();
        out.push(outputs(t));
    }
    out
}

/// The exact sampled-data response `z_{k+1} = Φ z_k + Γ u_k`, `[x, F] = C z_k`.
fn exact_zoh(n: usize, u: impl Fn(usize) -> f64) -> Vec<[f64; 2]> {
    let (p, s) = (ServoHydraulicParams::default(), SpecimenParams::default());
    let ss = state_space(&p, &s).unwrap().balance();
    let (phi, gamma) = zoh_matrices(ss.a(), ss.b(), TS).unwrap();
    let mut z = DVector::zeros(5);
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let y = ss.c() * &z;
        out.push([y[0], y[1]]);
        if k < n {
            z = &phi * &z + &gamma * u(k);
        }
    }
    out
}

/// Largest error of each output over the run, relative to that output's peak.
fn rel_errors(a: &[[f64; 2]], b: &[[f64; 2]]) -> [f64; 2] {
    std::array::from_fn(|i| {
        let peak = b.iter().map(|y| y[i].abs()).fold(0.0, f64::max);
        let err = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x[i] - y[i]).abs())
            .fold(0.0, f64::max);
        err / peak
    })
}

#[test]
fn servo_truth_rk4_converges_to_the_exact_zoh_at_fourth_order() {
    let n = 4096; // 1 s
    let exact = exact_zoh(n, command);
    let peak_x = exact.iter().map(|y| y[0].abs()).fold(0.0, f64::max);
    assert!(peak_x > 2e-3 && peak_x < 3e-3, "peak x = {peak_x}");
    let errs: Vec<[f64; 2]> = [1, 2, 4, 8]
        .iter()
        .map(|&m| {
            rel_errors(
                &run(
                    &mut truth(&unlimited(m), &SensorConfig::default()),
                    n,
                    command,
                ),
                &exact,
            )
        })
        .collect();
    // One RK4 step per sample (the benchmark's integration): the local error per step is about
    // (h |λ|)^5 / 120 = 1e-7 for the fastest poles (|λ| = 430 rad/s, h |λ| = 0.105); over the
    // second the largest errors are 3.2e-7 (x) and 1.0e-6 (F) of the peaks.
    for (i, what) in ["x", "F"].iter().enumerate() {
        assert!(errs[0][i] < 2e-6, "{what}, 1 substep: {:e}", errs[0][i]);
        // O(h^4): each halving of the step divides the error by ~16.
        for m in 0..2 {
            let ratio = errs[m][i] / errs[m + 1][i];
            assert!(
                (14.0..18.0).contains(&ratio),
                "{what}: error ratio {ratio} between {} and {} substeps",
                1 << m,
                2 << m
            );
        }
        assert!(
            errs[3][i] < errs[0][i] / 2000.0,
            "{what}: 8 substeps {:e} vs 1 substep {:e}",
            errs[3][i],
            errs[0][i]
        );
    }
}

#[test]
fn servo_truth_outputs_are_states_without_feedthrough() {
    // At t_0 nothing has moved; after one sample the force and displacement are the state's
    // entries, whatever is commanded next.
    let mut t = truth(&unlimited(1), &SensorConfig::default());
    assert_eq!(t.n_channels(), 1);
    assert_eq!(outputs(&t), [0.0, 0.0]);
    t.advance(&[1e-3]).unwrap();
    let s = t.state();
    assert_eq!(outputs(&t), [s[3], s[2]]);
    assert_eq!(
        (t.displacement(), t.force(), t.velocity()),
        (s[3], s[2], s[4])
    );
    assert!((t.time() - TS).abs() < 1e-18);
    let (mut z, mut f) = ([0.0], [0.0]);
    t.measure(&mut z, &mut f); // ideal sensors
    assert_eq!([z[0], f[0]], [s[3], s[2]]);
}

/// Runs a step command `u` until `advance` fails; returns the error and the step's index.
fn run_until_error(t: &mut ServoHydraulicTruth, u: f64, n: usize) -> Option<(usize, TruthError)> {
    (0..n).find_map(|k| t.advance(&[u]).err().map(|e| (k, e)))
}

#[test]
fn servo_truth_reports_the_first_exceeded_limit_with_quantity_and_time() {
    // A 2 mm step: the force rises to ~2.4 kN. With a 1000 N limit the first sample whose
    // force (from a run without limits) exceeds 1000 N must be reported.
    let n = 2048;
    let reference = run(
        &mut truth(&unlimited(1), &SensorConfig::default()),
        n,
        |_| 2e-3,
    );
    let cases = [
        ("actuator force", "N", 1, 1000.0),
        ("stroke", "m", 0, 1.5e-3),
    ];
    for (quantity, unit, col, limit) in cases {
        let k_first = reference.iter().position(|y| y[col].abs() > limit).unwrap();
        let mut cfg = unlimited(1);
        match quantity {
            "actuator force" => cfg.force_limit = limit,
            _ => cfg.stroke_limit = limit,
        }
        let mut t = truth(&cfg, &SensorConfig::default());
        let (k, e) = run_until_error(&mut t, 2e-3, n).expect("limit reached");
        assert_eq!(k + 1, k_first, "{quantity}: failing step");
        match &e {
            TruthError::LimitExceeded {
                quantity: q,
                unit: un,
                value,
                limit: l,
                t: time,
            } => {
                assert_eq!((*q, *un, *l), (quantity, unit, limit));
                assert_eq!(*value, reference[k_first][col]);
                assert!((time - k_first as f64 * TS).abs() < 1e-12, "t = {time}");
            }
            other => panic!("{quantity}: {other:?}"),
        }
        let msg = e.to_string();
        assert!(
            msg.starts_with(&format!(
                "{quantity} {} {unit} exceeds the {limit} {unit} limit at t = ",
                reference[k_first][col]
            )),
            "{msg}"
        );
    }
    // velocity: 2 mm step, the velocity peaks at ~0.1 m/s; 0.02 m/s is reached early
    let mut cfg = unlimited(1);
    cfg.velocity_limit = 0.02;
    let mut t = truth(&cfg, &SensorConfig::default());
    let (_, e) = run_until_error(&mut t, 2e-3, n).expect("velocity limit reached");
    assert!(
        matches!(e, TruthError::LimitExceeded { quantity: "velocity", unit: "m/s", value, .. } if value.abs() > 0.02),
        "{e:?}"
    );
    // The benchmark's defaults: 8900 N, 7 mm, 0.3 m/s; a 10 mm step exceeds the force first
    // (k_e x = 8330 N at 7 mm, plus the overshoot of the lightly damped loop).
    let mut t = truth(
        &ServoHydraulicTruthConfig::default(),
        &SensorConfig::default(),
    );
    let (_, e) = run_until_error(&mut t, 10e-3, n).expect("a default limit reached");
    assert!(matches!(e, TruthError::LimitExceeded { .. }), "{e:?}");
}

#[test]
fn servo_truth_clip_mode_saturates_the_force_and_keeps_stroke_an_error() {
    let n = 2048;
    let mut cfg = unlimited(2);
    cfg.force_limit = 1000.0;
    cfg.on_limit = OnLimit::Clip;
    let out = run(&mut truth(&cfg, &SensorConfig::default()), n, |_| 2e-3);
    let peak = out.iter().map(|y| y[1].abs()).fold(0.0, f64::max);
    assert_eq!(peak, 1000.0, "the force saturates exactly at the limit");
    let free = run(
        &mut truth(&unlimited(2), &SensorConfig::default()),
        n,
        |_| 2e-3,
    );
    let free_peak = free.iter().map(|y| y[1].abs()).fold(0.0, f64::max);
    assert!(free_peak > 2000.0, "{free_peak}");
    // Held at 1000 N the specimen oscillates about F/k_e = 0.840 mm, never beyond 2 F/k_e.
    let k_e = SpecimenParams::default().k_e;
    let peak_x = out.iter().map(|y| y[0].abs()).fold(0.0, f64::max);
    assert!(peak_x < 2.0 * 1000.0 / k_e * 1.001, "peak x = {peak_x}");
    // Stroke remains an error in clip mode.
    cfg.stroke_limit = 0.5e-3;
    let mut t = truth(&cfg, &SensorConfig::default());
    let (_, e) = run_until_error(&mut t, 2e-3, n).expect("stroke limit reached");
    assert!(
        matches!(
            e,
            TruthError::LimitExceeded {
                quantity: "stroke",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn servo_truth_dac_saturates_and_quantizes_the_command() {
    let q = 2f64.powi(-18); // 3.814697265625e-6
    assert_eq!(q, 3.814697265625e-6);
    let mut cfg = unlimited(1);
    cfg.command_span = 3.8;
    cfg.command_quantum = q;
    let mut t = truth(&cfg, &SensorConfig::default());
    for (u, held) in [
        (1.234567e-3, 324.0 * q), // 1.234567e-3 / q = 323.63..
        (-1.234567e-3, -324.0 * q),
        (0.4 * q, 0.0),
        // saturated at 3.8 m, then rounded (3.8 is no multiple of 2^-18)
        (5.0, 3.799999237060547),
        (-5.0, -3.799999237060547),
    ] {
        t.reset();
        t.advance(&[u]).ok(); // a 3.8 m command exceeds limits; the held value is what counts
        assert_eq!(t.held_command(), held, "u = {u}");
    }
    // The quantized truth follows an ideal-D/A truth fed the quantized commands, bit for bit.
    let n = 1000;
    let mut dac = truth(&cfg, &SensorConfig::default());
    let mut ideal = truth(&unlimited(1), &SensorConfig::default());
    let a = run(&mut dac, n, command);
    let b = run(&mut ideal, n, |k| q * (command(k) / q).round());
    assert_eq!(a, b);
    let c = run(
        &mut truth(&unlimited(1), &SensorConfig::default()),
        n,
        command,
    );
    assert_ne!(a, c, "the quantizer changes the response");
}

#[test]
fn servo_truth_reset_repeats_the_run_exactly() {
    let sensors = SensorConfig {
        seed: 11,
        lvdt_noise_power: 6.25e-14,
        load_cell_noise_power: 1.16e-3,
        lvdt_span: 3.8,
        lvdt_quantum: 2f64.powi(-18),
        ..Default::default()
    };
    let mut cfg = unlimited(3);
    cfg.command_quantum = 1e-7;
    let mut t = truth(&cfg, &sensors);
    let measured = |t: &mut ServoHydraulicTruth| -> Vec<[f64; 2]> {
        (0..500)
            .map(|k| {
                let (mut z, mut f) = ([0.0], [0.0]);
                t.measure(&mut z, &mut f);
                t.advance(&[command(k)]).unwrap();
                [z[0], f[0]]
            })
            .collect()
    };
    let first = measured(&mut t);
    t.reset();
    assert_eq!(t.time(), 0.0);
    assert_eq!(t.state(), [0.0; 5]);
    assert_eq!(t.held_command(), 0.0);
    let second = measured(&mut t);
    assert_eq!(first, second);
    // The noise is there: the measured displacement is not the exact one.
    let exact = run(&mut truth(&cfg, &SensorConfig::default()), 499, command);
    assert!(first.iter().zip(&exact).any(|(m, e)| m[0] != e[0]));
    assert!((t.sensors().lvdt_std() - 1.6e-5).abs() < 1e-20);
}

#[test]
fn servo_truth_refuses_non_finite_and_misdimensioned_input() {
    let mut t = truth(&unlimited(1), &SensorConfig::default());
    t.advance(&[1e-3]).unwrap();
    let before = (t.state(), t.time(), t.held_command());
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        match t.advance(&[bad]) {
            Err(TruthError::NonFiniteInput {
                channel: 0,
                t: time,
                value,
            }) => {
                assert!((time - TS).abs() < 1e-18);
                assert!(value.is_nan() == bad.is_nan());
            }
            other => panic!("{bad}: {other:?}"),
        }
        assert_eq!(
            (t.state(), t.time(), t.held_command()),
            before,
            "state unchanged"
        );
    }
    assert!(matches!(
        t.advance(&[1e-3, 0.0]),
        Err(TruthError::Dimension {
            expected: 1,
            got: 2,
            ..
        })
    ));
    assert_eq!((t.state(), t.time(), t.held_command()), before);
}

type SpoilConfig = fn(&mut ServoHydraulicTruthConfig);

#[test]
fn servo_truth_config_from_toml_and_its_errors() {
    let cfg: TruthConfig = toml::from_str(
        "model = \"servo-hydraulic\"\nsubsteps = 4\ncommand_span = 3.8\non_limit = \"clip\"",
    )
    .unwrap();
    let TruthConfig::ServoHydraulic(c) = &cfg else {
        panic!("{cfg:?}")
    };
    assert_eq!(
        (c.substeps, c.command_span, c.on_limit),
        (4, 3.8, OnLimit::Clip)
    );
    assert_eq!(
        (c.force_limit, c.stroke_limit, c.velocity_limit),
        (8900.0, 7e-3, 0.3)
    );
    assert_eq!(
        (
            c.command_quantum,
            ServoHydraulicTruthConfig::default().substeps
        ),
        (0.0, 1)
    );
    assert_eq!(cfg.model_name(), "servo-hydraulic");
    let back: TruthConfig = toml::from_str(&toml::to_string(&cfg).unwrap()).unwrap();
    assert_eq!(back, cfg);
    for (text, word) in [
        (
            "model = \"servo-hydraulic\"\nforce_limt = 1.0",
            "force_limt",
        ),
        (
            "model = \"servo-hydraulic\"\non_limit = \"ignore\"",
            "ignore",
        ),
    ] {
        let e = toml::from_str::<TruthConfig>(text).unwrap_err();
        assert!(e.to_string().contains(word), "{e}");
    }
    let cases: [(&str, SpoilConfig); 6] = [
        ("substeps", |c| c.substeps = 0),
        ("command_span", |c| c.command_span = -1.0),
        ("command_quantum", |c| c.command_quantum = f64::NAN),
        ("force_limit", |c| c.force_limit = 0.0),
        ("stroke_limit", |c| c.stroke_limit = -7e-3),
        ("velocity_limit", |c| c.velocity_limit = f64::INFINITY),
    ];
    for (key, spoil) in cases {
        let mut c = ServoHydraulicTruthConfig::default();
        spoil(&mut c);
        assert_eq!(c.validate().unwrap_err().field, key);
    }
}

#[test]
fn servo_build_truth_checks_plant_and_keys() {
    let p = ServoHydraulicParams::default();
    let s = SpecimenParams::default();
    let plant = TruthPlant::ServoHydraulic {
        params: &p,
        specimen: &s,
    };
    let servo = TruthConfig::ServoHydraulic(ServoHydraulicTruthConfig::default());
    let sensors = SensorConfig::default();
    let t = build_truth(&servo, &sensors, plant, TS).unwrap();
    assert_eq!((t.n_channels(), t.sample_time()), (1, TS));

    let plant_error = |r: Result<Box<dyn PhysicalSubstructure>, TruthError>| match r {
        Err(TruthError::Plant(m)) => m,
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted"),
    };
    let m = plant_error(build_truth(&TruthConfig::default(), &sensors, plant, TS));
    assert!(
        m.contains("servo-hydraulic") && m.contains("rigid-body"),
        "{m}"
    );
    let qm = dss_nn::model::QmParams::default();
    let m = plant_error(build_truth(&servo, &sensors, TruthPlant::Qm(&qm), TS));
    assert!(m.contains("servo-hydraulic") && m.contains("QM"), "{m}");
    let g2 = state_space(&p, &s).unwrap().select_outputs(&[0]).unwrap();
    let m = plant_error(build_truth(&servo, &sensors, TruthPlant::Dss(&g2), TS));
    assert!(m.contains("dss-linear"), "{m}");

    let field = |cfg: &TruthConfig,
                 sensors: &SensorConfig,
                 p: &ServoHydraulicParams,
                 s: &SpecimenParams,
                 ts: f64| {
        let plant = TruthPlant::ServoHydraulic {
            params: p,
            specimen: s,
        };
        match build_truth(cfg, sensors, plant, ts) {
            Err(TruthError::Config(e)) => e.field,
            Err(e) => panic!("{e}"),
            Ok(_) => panic!("accepted"),
        }
    };
    let bad_p = ServoHydraulicParams {
        a3: 0.0,
        ..p.clone()
    };
    assert_eq!(
        field(&servo, &sensors, &bad_p, &s, TS),
        "components.transfer.a3"
    );
    let bad_s = SpecimenParams {
        c_e: Some(100.0),
        ..s.clone()
    };
    assert_eq!(
        field(&servo, &sensors, &p, &bad_s, TS),
        "components.specimen.c_e"
    );
    let bad_cfg = TruthConfig::ServoHydraulic(ServoHydraulicTruthConfig {
        substeps: 0,
        ..Default::default()
    });
    assert_eq!(field(&bad_cfg, &sensors, &p, &s, TS), "truth.substeps");
    let both = SensorConfig {
        lvdt_noise_std: 1e-5,
        lvdt_noise_power: 6.25e-14,
        ..Default::default()
    };
    assert_eq!(field(&servo, &both, &p, &s, TS), "sensors.lvdt_noise_power");
    assert_eq!(field(&servo, &sensors, &p, &s, 0.0), "ts");
}
