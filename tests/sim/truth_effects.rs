//! Tests of the truth models' nonlinear effects (velocity and stroke limits, friction,
//! progressive springs and damping asymmetry, valve lag, transport delay), the sensor models
//! (seeded noise, quantisation) and the configuration errors. Shared helpers are in
//! `truth_models.rs`.

#![allow(clippy::needless_range_loop)] // channel-indexed formulas read better with j

use super::truth_models::{TS, max_rel_err, params, rel, rigid, run, wiggly};
use dss_nn::truth::{
    BodyState, LinearIntegrator, PaperLinearConfig, PhysicalSubstructure, RigidBodyConfig,
    SensorConfig, TruthConfig, TruthError, TruthPlant, build_truth,
};

// ---------------------------------------------------------------- nonlinear effects

#[test]
fn truth_rigid_velocity_limit_clips_actuator_rate() {
    let mut cfg = RigidBodyConfig::default();
    cfg.actuator.velocity_limit = Some([0.01, 0.02]);
    let mut t = rigid(&cfg, TS);
    let u = [0.05, -0.05]; // demands g u = 2.18 m/s initially
    let mut prev = t.actuator_displacements();
    for _ in 0..100 {
        t.advance(&u).unwrap();
        let y = t.actuator_displacements();
        let v = t.actuator_velocities();
        for j in 0..2 {
            let vmax = cfg.actuator.velocity_limit.unwrap()[j];
            let step = (y[j] - prev[j]) * u[j].signum();
            // demand stays above the limit for these 0.1 s: the rate is exactly the limit
            assert!(rel(step, vmax * TS) < 1e-9, "ch {j}: step {step}");
            assert!(v[j].abs() <= vmax);
        }
        prev = y;
    }
    // without the limit the actuator moves much faster
    let mut free = rigid(&RigidBodyConfig::default(), TS);
    free.advance(&u).unwrap();
    assert!(free.actuator_displacements()[0] > 50.0 * 0.01 * TS);
}

#[test]
fn truth_rigid_stroke_limit_holds() {
    let mut cfg = RigidBodyConfig::default();
    let s_max = [4e-3, 6e-3];
    cfg.actuator.stroke_limit = Some(s_max);
    let mut t = rigid(&cfg, TS);
    let u = [0.02, -0.02]; // static y3 = 0.0232 m beyond the stops
    let mut hit = [false; 2];
    for _ in 0..1000 {
        t.advance(&u).unwrap();
        let y = t.actuator_displacements();
        for j in 0..2 {
            assert!(y[j].abs() <= s_max[j], "ch {j}: y3 = {}", y[j]);
            hit[j] |= y[j].abs() == s_max[j];
        }
    }
    assert_eq!(hit, [true, true]);
    assert_eq!(t.actuator_displacements(), [s_max[0], -s_max[1]]);
    assert_eq!(
        t.actuator_velocities(),
        [0.0, 0.0],
        "velocity zeroed at the stop"
    );
    // reversing the command leaves the stop
    t.advance(&[-0.02, 0.02]).unwrap();
    let y = t.actuator_displacements();
    assert!(y[0] < s_max[0] && y[1] > -s_max[1]);
}

#[test]
fn truth_rigid_friction_opposes_relative_velocity() {
    let mut cfg = RigidBodyConfig::default();
    let fc = [30.0, 50.0];
    cfg.strut.coulomb_friction = fc;
    let mut with = rigid(&cfg, TS);
    let mut without = rigid(&RigidBodyConfig::default(), TS);
    // front end moving up at 0.08 m/s, rear end moving down at 0.08 m/s, bases at rest
    let b = BodyState {
        pitch_rate: 0.1,
        ..Default::default()
    };
    with.set_body_state(b);
    without.set_body_state(b);
    let (fw, fo) = (with.strut_forces(), without.strut_forces());
    let v_f = cfg.strut.friction_velocity;
    let want = [fc[0] * (-0.08 / v_f).tanh(), fc[1] * (0.08 / v_f).tanh()];
    for j in 0..2 {
        let diff = fw[j] - fo[j];
        assert!(
            (diff - want[j]).abs() < 1e-9 * fc[j],
            "ch {j}: {diff} vs {}",
            want[j]
        );
    }
    assert!(
        fw[0] - fo[0] < -0.99 * fc[0],
        "front: pushes the body end down"
    );
    assert!(fw[1] - fo[1] > 0.99 * fc[1], "rear: pushes the body end up");
}

#[test]
fn truth_rigid_cubic_spring_and_damping_asymmetry() {
    let mut cfg = RigidBodyConfig::default();
    cfg.strut.cubic_stiffness = [3e8, 0.0];
    cfg.strut.rebound_ratio = [0.5, 0.5];
    let p = params();
    let mut t = rigid(&cfg, TS);
    // spring: delta = y3 - y_b3 = 2 mm on both; hold u = p y3 / g so that y3' = 0
    t.advance(&[
        p.actuator_pole[0] * 2e-3 / p.actuator_gain[0],
        p.actuator_pole[1] * 2e-3 / p.actuator_gain[1],
    ])
    .unwrap();
    t.set_body_state(BodyState::default());
    t.set_actuator_displacements([2e-3, 2e-3]);
    assert!(t.actuator_velocities().iter().all(|v| v.abs() < 1e-15));
    let f = t.strut_forces();
    assert!(rel(f[0], p.k3[0] * 2e-3 + 3e8 * 8e-9) < 1e-12);
    assert!(rel(f[1], p.k3[1] * 2e-3) < 1e-12);
    // damping: rebound (body end moving up relative to base, v = -0.5 m/s << v_s) vs
    // compression (v = +0.5 m/s)
    let mut t = rigid(&cfg, TS);
    let v = 0.5;
    let sig = |x: f64| 0.5 * (1.0 + (x / cfg.strut.damping_switch_velocity).tanh());
    for sign in [1.0, -1.0] {
        t.set_body_state(BodyState {
            heave_rate: -sign * v,
            ..Default::default()
        });
        let f = t.strut_forces();
        for j in 0..2 {
            let vr = sign * v;
            let want = p.c3[j] * (0.5 + 0.5 * sig(vr)) * vr;
            assert!(
                rel(f[j], want) < 1e-12,
                "sign {sign} ch {j}: {} vs {want}",
                f[j]
            );
            let c_eff = f[j] / vr;
            let nominal = if sign > 0.0 { p.c3[j] } else { 0.5 * p.c3[j] };
            assert!(rel(c_eff, nominal) < 1e-12);
        }
    }
}

#[test]
fn truth_rigid_lag_matches_second_order_step_response() {
    let p = params();
    let tau = 0.01;
    let mut cfg = RigidBodyConfig::default();
    cfg.actuator.lag = [tau, tau];
    let mut t = rigid(&cfg, TS);
    let u = [1e-3, -2e-3];
    let (pl, a) = (p.actuator_pole[0], 1.0 / tau);
    for k in 1..=500 {
        t.advance(&u).unwrap();
        let time = k as f64 * TS;
        // y = g a u [1/(p a) + e^{-p t}/(p (p - a)) - e^{-a t}/(a (p - a))]
        let shape = a
            * (1.0 / (pl * a) + (-pl * time).exp() / (pl * (pl - a))
                - (-a * time).exp() / (a * (pl - a)));
        let y = t.actuator_displacements();
        for j in 0..2 {
            let want = p.actuator_gain[j] * u[j] * shape;
            assert!(
                (y[j] - want).abs() < 1e-10 * (p.actuator_gain[j] * u[j] / pl).abs(),
                "k = {k} ch {j}: {} vs {want}",
                y[j]
            );
        }
    }
}

#[test]
fn truth_rigid_transport_delay_shifts_by_whole_samples() {
    let n_delay = 7;
    let mut cfg = RigidBodyConfig::default();
    cfg.strut.cubic_stiffness = [1e8; 2];
    cfg.strut.coulomb_friction = [10.0; 2];
    let mut plain = rigid(&cfg, TS);
    cfg.actuator.delay_samples = n_delay;
    let mut delayed = rigid(&cfg, TS);
    let n = 1500;
    let y0 = run(&mut plain, n, |k| wiggly(k, TS));
    let y1 = run(&mut delayed, n, |k| wiggly(k, TS));
    assert!(y1[..=n_delay].iter().all(|y| *y == [0.0; 4]));
    for k in 0..=(n - n_delay) {
        assert_eq!(y1[k + n_delay], y0[k], "sample {k}");
    }
    // the delay line is cleared by reset
    delayed.reset();
    assert_eq!(run(&mut delayed, n, |k| wiggly(k, TS)), y1);
}

// ---------------------------------------------------------------- sensors

fn noisy_sensors(seed: u64) -> SensorConfig {
    SensorConfig {
        seed,
        lvdt_noise_std: 2e-6,
        load_cell_noise_std: 1.5,
        ..Default::default()
    }
}

fn measure_run(t: &mut dyn PhysicalSubstructure, n: usize) -> Vec<[f64; 4]> {
    let (mut z, mut f) = ([0.0; 2], [0.0; 2]);
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        t.measure(&mut z, &mut f);
        out.push([z[0], z[1], f[0], f[1]]);
        t.advance(&wiggly(k, TS)).unwrap();
    }
    out
}

#[test]
fn truth_sensor_noise_is_seeded_and_has_configured_std() {
    let p = params();
    let cfg = TruthConfig::default();
    let n = 40_000;
    let mut a = build_truth(&cfg, &noisy_sensors(7), TruthPlant::Qm(&p), TS).unwrap();
    let mut b = build_truth(&cfg, &noisy_sensors(7), TruthPlant::Qm(&p), TS).unwrap();
    let mut c = build_truth(&cfg, &noisy_sensors(8), TruthPlant::Qm(&p), TS).unwrap();
    let mut exact = build_truth(&cfg, &SensorConfig::default(), TruthPlant::Qm(&p), TS).unwrap();
    let (ya, yb, yc) = (
        measure_run(a.as_mut(), n),
        measure_run(b.as_mut(), n),
        measure_run(c.as_mut(), n),
    );
    let ye = run(exact.as_mut(), n - 1, |k| wiggly(k, TS));
    exact.advance(&wiggly(n - 1, TS)).unwrap();
    assert_eq!(ya, yb, "same seed, same noise");
    assert_ne!(ya, yc, "different seed, different noise");
    // the state is not affected by the noise
    let (mut z, mut f) = ([0.0; 2], [0.0; 2]);
    a.exact_outputs(&mut z, &mut f);
    let mut ze = [0.0; 2];
    let mut fe = [0.0; 2];
    exact.exact_outputs(&mut ze, &mut fe);
    assert_eq!((z, f), (ze, fe));
    let stds = [2e-6, 2e-6, 1.5, 1.5];
    for i in 0..4 {
        let e: Vec<f64> = ya.iter().zip(&ye).map(|(m, x)| m[i] - x[i]).collect();
        let mean = e.iter().sum::<f64>() / n as f64;
        let std = (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        // std estimate: relative sd 1/sqrt(2n) = 0.35 %; mean: sd std/sqrt(n) = 0.5 % of std
        assert!(
            rel(std, stds[i]) < 0.03,
            "output {i}: std {std} vs {}",
            stds[i]
        );
        assert!(mean.abs() < 0.03 * stds[i], "output {i}: mean {mean}");
    }
    // reset repeats the noise sequence
    a.reset();
    assert_eq!(measure_run(a.as_mut(), n), ya);
}

#[test]
fn truth_sensor_quantisation_to_multiples_of_quantum() {
    let p = params();
    let sensors = SensorConfig {
        seed: 3,
        lvdt_noise_std: 1e-6,
        load_cell_noise_std: 0.5,
        lvdt_quantum: 5e-6,
        load_cell_quantum: 2.0,
        ..Default::default()
    };
    for cfg in [
        TruthConfig::default(),
        TruthConfig::PaperLinear(PaperLinearConfig::default()),
    ] {
        let mut t = build_truth(&cfg, &sensors, TruthPlant::Qm(&p), TS).unwrap();
        let y = measure_run(t.as_mut(), 3000);
        let q = [5e-6, 5e-6, 2.0, 2.0];
        let mut distinct = [0usize; 4];
        for i in 0..4 {
            let mut levels: Vec<i64> = Vec::new();
            for v in &y {
                let r = v[i] / q[i];
                assert!(
                    (r - r.round()).abs() < 1e-9,
                    "output {i}: {} not on grid",
                    v[i]
                );
                levels.push(r.round() as i64);
            }
            levels.sort_unstable();
            levels.dedup();
            distinct[i] = levels.len();
        }
        // the signals span several quanta (the check is not vacuous)
        assert!(distinct.iter().all(|&d| d > 5), "levels {distinct:?}");
    }
}

// ---------------------------------------------------------------- config and errors

#[test]
fn truth_config_toml_and_validation_errors_name_the_key() {
    let p = params();
    let s = SensorConfig::default();
    let parse = |text: &str| toml::from_str::<TruthConfig>(text);
    assert_eq!(
        parse("model = \"rigid-body\"").unwrap(),
        TruthConfig::default()
    );
    let pl = parse("model = \"paper-linear\"\nintegrator = \"rk4\"\nsubsteps = 4").unwrap();
    assert_eq!(
        pl,
        TruthConfig::PaperLinear(PaperLinearConfig {
            integrator: LinearIntegrator::Rk4,
            substeps: 4
        })
    );
    let rb = parse(
        "model = \"rigid-body\"\nsubsteps = 4\n[actuator]\ngain = [40.0, 41.0]\ndelay_samples = 2\n\
         velocity_limit = [0.1, 0.1]\n[strut]\ncoulomb_friction = [5.0, 6.0]\n[body]\nmass_scale = 1.1",
    )
    .unwrap();
    let TruthConfig::RigidBody(rb) = rb else {
        panic!("wrong model")
    };
    assert_eq!(rb.actuator.gain, Some([40.0, 41.0]));
    assert_eq!(rb.actuator.pole, None);
    assert_eq!(rb.actuator.delay_samples, 2);
    assert_eq!(rb.strut.coulomb_friction, [5.0, 6.0]);
    assert_eq!(rb.body.mass_scale, 1.1);
    assert_eq!(rb.strut.stiffness_scale, [1.0, 1.0]);
    // round trip
    let back: TruthConfig =
        toml::from_str(&toml::to_string(&TruthConfig::RigidBody(rb.clone())).unwrap()).unwrap();
    assert_eq!(back, TruthConfig::RigidBody(rb));
    assert!(
        parse("model = \"rigid-body\"\nsubstep = 4").is_err(),
        "unknown key"
    );
    assert!(parse("model = \"rigid-body\"\n[actuator]\ngian = [1.0, 1.0]").is_err());
    assert!(parse("model = \"quantum\"").is_err());
    assert!(
        parse("model = \"paper-linear\"\n[actuator]\nlag = [0.1, 0.1]").is_err(),
        "rigid-body keys are not accepted by the paper-linear model"
    );
    // nested in a scenario file
    #[derive(serde::Deserialize)]
    struct Scenario {
        truth: TruthConfig,
        sensors: SensorConfig,
    }
    let sc: Scenario = toml::from_str(
        "[truth]\nmodel = \"rigid-body\"\n[truth.actuator]\nstroke_limit = [0.01, 0.02]\n\
         [sensors]\nseed = 5\nlvdt_noise_std = 1e-6",
    )
    .unwrap();
    let TruthConfig::RigidBody(rbs) = &sc.truth else {
        panic!("wrong model")
    };
    assert_eq!(rbs.actuator.stroke_limit, Some([0.01, 0.02]));
    assert_eq!((sc.sensors.seed, sc.sensors.lvdt_noise_std), (5, 1e-6));

    let field = |text: &str, sensors: &SensorConfig, ts: f64| match build_truth(
        &parse(text).unwrap(),
        sensors,
        TruthPlant::Qm(&p),
        ts,
    ) {
        Err(TruthError::Config(e)) => e.field,
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("accepted: {text}"),
    };
    assert_eq!(
        field("model = \"rigid-body\"\nsubsteps = 0", &s, TS),
        "truth.substeps"
    );
    assert_eq!(
        field("model = \"paper-linear\"\nsubsteps = 0", &s, TS),
        "truth.substeps"
    );
    assert_eq!(
        field(
            "model = \"rigid-body\"\n[actuator]\ngain = [-43.6, 43.6]",
            &s,
            TS
        ),
        "truth.actuator.gain[0]"
    );
    assert_eq!(
        field(
            "model = \"rigid-body\"\n[strut]\ndamping_scale = [1.0, nan]",
            &s,
            TS
        ),
        "truth.strut.damping_scale[1]"
    );
    assert_eq!(
        field(
            "model = \"rigid-body\"\n[actuator]\nlag = [0.0, -0.01]",
            &s,
            TS
        ),
        "truth.actuator.lag[1]"
    );
    assert_eq!(
        field(
            "model = \"rigid-body\"\n[body]\ninertia_scale = 0.0",
            &s,
            TS
        ),
        "truth.body.inertia_scale"
    );
    let bad_noise = SensorConfig {
        load_cell_noise_std: -1.0,
        ..Default::default()
    };
    assert_eq!(
        field("model = \"rigid-body\"", &bad_noise, TS),
        "sensors.load_cell_noise_std"
    );
    assert_eq!(field("model = \"rigid-body\"", &s, 0.0), "ts");
    assert_eq!(field("model = \"paper-linear\"", &s, f64::NAN), "ts");
    let mut bad_rig = p.clone();
    bad_rig.c3[1] = -1.0;
    match build_truth(&TruthConfig::default(), &s, TruthPlant::Qm(&bad_rig), TS) {
        Err(TruthError::Config(e)) => assert_eq!(e.field, "rig.c3[1]"),
        _ => panic!("bad rig accepted"),
    }
}

#[test]
fn truth_advance_reports_bad_inputs_and_non_finite_state() {
    let p = params();
    for cfg in [
        TruthConfig::default(),
        TruthConfig::PaperLinear(PaperLinearConfig::default()),
    ] {
        let mut t = build_truth(&cfg, &SensorConfig::default(), TruthPlant::Qm(&p), TS).unwrap();
        assert!(matches!(
            t.advance(&[1.0]),
            Err(TruthError::Dimension {
                expected: 2,
                got: 1,
                ..
            })
        ));
        t.advance(&[1e-3, 1e-3]).unwrap();
        match t.advance(&[0.0, f64::NAN]) {
            Err(TruthError::NonFiniteInput {
                t: time,
                channel: 1,
                ..
            }) => {
                assert!(rel(time, TS) < 1e-15)
            }
            other => panic!("{other:?}"),
        }
        // the rejected input did not move the state
        assert!(rel(t.time(), TS) < 1e-15);
        let mut failed = None;
        for k in 0..2000 {
            if let Err(e) = t.advance(&[f64::MAX, -f64::MAX]) {
                failed = Some((k, e));
                break;
            }
        }
        match failed {
            Some((_, TruthError::NonFinite { t: time })) => assert!(time > TS),
            other => panic!("overflow not detected: {other:?}"),
        }
    }
}

/// Regression (found by the paper sweep): an actuator lag shorter than the RK4 substep made
/// the explicit integration of the lag unstable (the truth blew up at t = 0.042 s for
/// lag = 0.027 ms, 8 substeps at 1 ms). The lag is now advanced in closed form.
#[test]
fn regression_short_actuator_lag_is_stable_and_exact() {
    for lag in [2.7e-5, 1e-6, 1e-9] {
        let mut cfg = RigidBodyConfig::default();
        cfg.actuator.lag = [lag, lag];
        let mut t = rigid(&cfg, 1e-3);
        let y = run(&mut t, 2000, |k| wiggly(k, 1e-3));
        let peak = y.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(peak.is_finite() && peak < 1e4, "lag {lag}: peak {peak:e}");
        // A vanishing lag approaches the lag-free model; for lag << substep the first RK4
        // stage still sees the previous command, a first-order-in-h difference (~1e-3).
        let mut t0 = rigid(&RigidBodyConfig::default(), 1e-3);
        let y0 = run(&mut t0, 2000, |k| wiggly(k, 1e-3));
        if lag <= 1e-6 {
            let err = max_rel_err(&y, &y0);
            assert!(err < 2e-3, "lag {lag}: {err:e}");
        }
    }
}
