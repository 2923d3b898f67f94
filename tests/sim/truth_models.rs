//! Tests of the physical-substructure truth models (paper-linear and rigid-body).
//!
//! Where the expected values come from:
//! - closed forms: static solutions, actuator step responses, eqs. (5)-(10) transfer functions,
//!   the rigid-body frequency response `F = Me s^2 (Me s^2 + C s + K)^-1 (C s + K) G_A u`
//!   derived in end coordinates (independent of the implementation's heave/pitch coordinates);
//! - exact sampled-data responses of those linear models (ZOH via nalgebra's `exp`, computed
//!   here from matrices built in this file);
//! - identities (strut force = end-mass matrix times end accelerations, energy decay).

#![allow(clippy::needless_range_loop)] // channel-indexed formulas read better with j

use dss_nn::model::qm::QmParams;
use dss_nn::truth::{
    BodyState, LinearIntegrator, PaperLinearConfig, PaperLinearTruth, PhysicalSubstructure,
    RigidBodyConfig, RigidBodyTruth, SensorConfig, TruthConfig, TruthError, TruthPlant,
    build_truth, paper_linear_matrices,
};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

const TS: f64 = 1e-3;

fn params() -> QmParams {
    QmParams::default()
}

fn rigid(cfg: &RigidBodyConfig, ts: f64) -> RigidBodyTruth {
    RigidBodyTruth::new(cfg, &SensorConfig::default(), &params(), ts).unwrap()
}

fn paper(integrator: LinearIntegrator, substeps: usize, ts: f64) -> PaperLinearTruth {
    let cfg = PaperLinearConfig {
        integrator,
        substeps,
    };
    PaperLinearTruth::new(&cfg, &SensorConfig::default(), &params(), ts).unwrap()
}

/// Outputs `[y31, y32, f31, f32]`.
fn outputs(t: &dyn PhysicalSubstructure) -> [f64; 4] {
    let (mut z, mut f) = ([0.0; 2], [0.0; 2]);
    t.exact_outputs(&mut z, &mut f);
    [z[0], z[1], f[0], f[1]]
}

/// Simulates `n` samples with input `u(k)`; returns the outputs at `t_0 .. t_n`.
fn run(t: &mut dyn PhysicalSubstructure, n: usize, u: impl Fn(usize) -> [f64; 2]) -> Vec<[f64; 4]> {
    let mut out = vec![outputs(t)];
    for k in 0..n {
        t.advance(&u(k)).unwrap();
        out.push(outputs(t));
    }
    out
}

/// A deterministic, broadband test input (commands ~ 1e-3).
fn wiggly(k: usize, ts: f64) -> [f64; 2] {
    let t = k as f64 * ts;
    [
        1e-3 * ((7.0 * t).sin() + 0.5 * (53.0 * t).cos() + 0.3 * (180.0 * t).sin()),
        1e-3 * (0.8 * (11.0 * t).cos() - 0.4 * (97.0 * t).sin() + 0.2 * (260.0 * t).cos()),
    ]
}

fn end_mass_matrix(p: &QmParams) -> DMatrix<f64> {
    let (p1, p2, p3) = p.p_coeffs();
    DMatrix::from_row_slice(2, 2, &[p2, p3, p3, p1])
}

/// Rigid-body linear model in end coordinates, derived independently of the implementation:
/// `Me e'' = K (y3 - e) + C (y3' - e')`, `y3' = -p y3 + g u`, outputs `[y3; F]`,
/// `F = K (y3 - e) + C (y3' - e')`. State `[y31, y32, e1, e2, e1', e2']`.
fn rigid_matrices(p: &QmParams) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let me_inv = end_mass_matrix(p).try_inverse().unwrap();
    let k = DMatrix::from_diagonal(&DVector::from_row_slice(&p.k3));
    let c = DMatrix::from_diagonal(&DVector::from_row_slice(&p.c3));
    let g = DMatrix::from_diagonal(&DVector::from_row_slice(&p.actuator_gain));
    let pp = DMatrix::from_diagonal(&DVector::from_row_slice(&p.actuator_pole));
    // F = [K - C p, -K, -C] x + C g u
    let mut cf = DMatrix::zeros(2, 6);
    cf.view_mut((0, 0), (2, 2)).copy_from(&(&k - &c * &pp));
    cf.view_mut((0, 2), (2, 2)).copy_from(&(-&k));
    cf.view_mut((0, 4), (2, 2)).copy_from(&(-&c));
    let df = &c * &g;
    let mut a = DMatrix::zeros(6, 6);
    a.view_mut((0, 0), (2, 2)).copy_from(&(-&pp));
    a.view_mut((2, 4), (2, 2))
        .copy_from(&DMatrix::identity(2, 2));
    a.view_mut((4, 0), (2, 6)).copy_from(&(&me_inv * &cf));
    let mut b = DMatrix::zeros(6, 2);
    b.view_mut((0, 0), (2, 2)).copy_from(&g);
    b.view_mut((4, 0), (2, 2)).copy_from(&(&me_inv * &df));
    let mut cm = DMatrix::zeros(4, 6);
    cm[(0, 0)] = 1.0;
    cm[(1, 1)] = 1.0;
    cm.view_mut((2, 0), (2, 6)).copy_from(&cf);
    let mut dm = DMatrix::zeros(4, 2);
    dm.view_mut((2, 0), (2, 2)).copy_from(&df);
    (a, b, cm, dm)
}

/// ZOH discretization via the augmented matrix exponential.
fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, ts: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * ts));
    let e = aug.exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// Reference sampled-data simulation: `x_{k+1} = Ad x_k + Bd u_k`, `y_k = C x_k + D u_{k-1}`.
fn run_discrete(
    (ad, bd): &(DMatrix<f64>, DMatrix<f64>),
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    n: usize,
    u: impl Fn(usize) -> [f64; 2],
) -> Vec<[f64; 4]> {
    let mut x = DVector::zeros(ad.nrows());
    let mut u_prev = DVector::zeros(2);
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let y = c * &x + d * &u_prev;
        out.push([y[0], y[1], y[2], y[3]]);
        if k < n {
            let uk = DVector::from_row_slice(&u(k));
            x = ad * &x + bd * &uk;
            u_prev = uk;
        }
    }
    out
}

fn to_complex(m: &DMatrix<f64>) -> DMatrix<C64> {
    m.map(|v| C64::new(v, 0.0))
}

/// `C (sI - A)^-1 B + D` at complex `s`.
fn freq_resp(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    s: C64,
) -> DMatrix<C64> {
    let n = a.nrows();
    let si_a = DMatrix::<C64>::identity(n, n) * s - to_complex(a);
    let x = si_a.lu().solve(&to_complex(b)).unwrap();
    to_complex(c) * x + to_complex(d)
}

/// Discrete response of the sampled-data loop: `C (zI - Ad)^-1 Bd + D z^-1`.
fn discrete_resp(
    (ad, bd): &(DMatrix<f64>, DMatrix<f64>),
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    z: C64,
) -> DMatrix<C64> {
    let n = ad.nrows();
    let zi_a = DMatrix::<C64>::identity(n, n) * z - to_complex(ad);
    let x = zi_a.lu().solve(&to_complex(bd)).unwrap();
    to_complex(c) * x + to_complex(d) / z
}

/// Maximum absolute difference over all samples and outputs, relative to the largest
/// magnitude of the reference per output row.
fn max_rel_err(got: &[[f64; 4]], want: &[[f64; 4]]) -> f64 {
    max_rel_err_rows(got, want, 0..4)
}

/// As [`max_rel_err`] over the output rows `rows` only.
fn max_rel_err_rows(got: &[[f64; 4]], want: &[[f64; 4]], rows: std::ops::Range<usize>) -> f64 {
    let mut worst: f64 = 0.0;
    for i in rows {
        let scale = want.iter().map(|y| y[i].abs()).fold(0.0, f64::max);
        let err = got
            .iter()
            .zip(want)
            .map(|(g, w)| (g[i] - w[i]).abs())
            .fold(0.0, f64::max);
        worst = worst.max(err / scale);
    }
    worst
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

// ---------------------------------------------------------------- paper-linear model

#[test]
fn truth_paper_matrices_match_eqs_5_to_10() {
    let p = params();
    let (a, b, c, d) = paper_linear_matrices(&p);
    let (p1, p2, p3) = p.p_coeffs();
    let m = [p.m31(), p.m32()];
    for w in [0.5, 3.0, 20.0, 63.0, 400.0] {
        let s = C64::new(0.0, w);
        let h = freq_resp(&a, &b, &c, &d, s);
        let ga: Vec<C64> = (0..2)
            .map(|j| C64::new(p.actuator_gain[j], 0.0) / (s + p.actuator_pole[j]))
            .collect();
        let g3: Vec<C64> = (0..2)
            .map(|j| {
                let num = s * p.c3[j] + p.k3[j];
                num / (s * s * m[j] + num)
            })
            .collect();
        // (5)-(6) with (7)-(10)
        let want = [
            [ga[0], C64::new(0.0, 0.0)],
            [C64::new(0.0, 0.0), ga[1]],
            [s * s * p2 * g3[0] * ga[0], s * s * p3 * g3[1] * ga[1]],
            [s * s * p3 * g3[0] * ga[0], s * s * p1 * g3[1] * ga[1]],
        ];
        for (i, row) in want.iter().enumerate() {
            let scale = row[0].norm().max(row[1].norm());
            for (jj, wv) in row.iter().enumerate() {
                let err = (h[(i, jj)] - wv).norm() / scale;
                assert!(err < 1e-12, "w = {w}, H[{i},{jj}]: rel err {err:e}");
            }
        }
    }
}

#[test]
fn truth_paper_exact_step_reproduces_sampled_data_loop() {
    let p = params();
    let (a, b, c, d) = paper_linear_matrices(&p);
    let disc = zoh(&a, &b, TS);
    let n = 3000;
    let want = run_discrete(&disc, &c, &d, n, |k| wiggly(k, TS));
    let mut t = paper(LinearIntegrator::Exact, 1, TS);
    let got = run(&mut t, n, |k| wiggly(k, TS));
    let err = max_rel_err(&got, &want);
    assert!(err < 1e-11, "exact ZOH step vs reference loop: {err:e}");
}

#[test]
fn truth_paper_rk4_converges_at_fourth_order_to_exact_step() {
    let ts = 0.01;
    let n = 200;
    let mut exact = paper(LinearIntegrator::Exact, 1, ts);
    let want = run(&mut exact, n, |k| wiggly(k, ts));
    let errs: Vec<f64> = [2, 4, 8, 16]
        .iter()
        .map(|&s| {
            let mut t = paper(LinearIntegrator::Rk4, s, ts);
            // force outputs (the actuator rows share the same RK4 error with the rigid body)
            max_rel_err_rows(&run(&mut t, n, |k| wiggly(k, ts)), &want, 2..4)
        })
        .collect();
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        // 16 in the limit; the coarsest pair (p h = 0.19) sees the next Taylor term
        assert!(
            (14.5..17.8).contains(&ratio),
            "errors {errs:?}, ratio {ratio}"
        );
    }
    // many substeps: agreement to near round-off
    let mut fine = paper(LinearIntegrator::Rk4, 64, ts);
    let err = max_rel_err(&run(&mut fine, n, |k| wiggly(k, ts)), &want);
    assert!(err < 1e-10, "RK4 x64 vs exact: {err:e}");
}

/// Steady-state response to a sampled sinusoid `u_k = sin(w k ts)` on `channel`: compares the
/// simulated outputs over whole periods with `Im(H z^k)`, `H` a 4-vector; returns the worst
/// relative error.
fn sine_steady_state_err(
    t: &mut dyn PhysicalSubstructure,
    channel: usize,
    hz: f64,
    h: &[C64],
) -> f64 {
    let ts = t.sample_time();
    let w = 2.0 * std::f64::consts::PI * hz;
    let settle = (8.0 / ts) as usize;
    let window = (1.0 / ts) as usize;
    let u = |k: usize| {
        let mut u = [0.0; 2];
        u[channel] = 1e-3 * (w * k as f64 * ts).sin();
        u
    };
    let y = run(t, settle + window, u);
    let mut worst: f64 = 0.0;
    let max_amp = 1e-3 * h.iter().map(|v| v.norm()).fold(0.0, f64::max);
    for i in 0..4 {
        // outputs with (numerically) zero response are compared on the scale of the largest
        let amp = (1e-3 * h[i].norm()).max(1e-6 * max_amp);
        for (k, yk) in y.iter().enumerate().skip(settle) {
            let z = C64::from_polar(1.0, w * k as f64 * ts);
            let pred = 1e-3 * (h[i] * z).im;
            worst = worst.max((yk[i] - pred).abs() / amp);
        }
    }
    worst
}

#[test]
fn truth_paper_sine_response_matches_transfer_functions() {
    let p = params();
    let (a, b, c, d) = paper_linear_matrices(&p);
    let disc = zoh(&a, &b, TS);
    for (channel, hz) in [(0, 2.0), (0, 10.0), (1, 5.0), (1, 25.0)] {
        let w = 2.0 * std::f64::consts::PI * hz;
        let z = C64::from_polar(1.0, w * TS);
        // exact discrete response of the sampled-data loop
        let hd = discrete_resp(&disc, &c, &d, z);
        let hcol: Vec<C64> = (0..4).map(|i| hd[(i, channel)]).collect();
        let mut t = paper(LinearIntegrator::Exact, 1, TS);
        let err = sine_steady_state_err(&mut t, channel, hz, &hcol);
        assert!(err < 1e-10, "{hz} Hz ch {channel}: {err:e}");
        // ... which is the continuous response with the ZOH half-sample delay (strictly proper
        // part) and the one-sample delay of the feedthrough read at t_k^-, up to O((w ts)^2)
        let hc = freq_resp(&a, &b, &c, &d, C64::new(0.0, w));
        for i in 0..4 {
            let dij = C64::new(d[(i, channel)], 0.0);
            let approx = (hc[(i, channel)] - dij) * C64::from_polar(1.0, -w * TS / 2.0)
                + dij * C64::from_polar(1.0, -w * TS);
            let scale = hc[(i, channel)].norm();
            if scale == 0.0 {
                continue;
            }
            let e = (hd[(i, channel)] - approx).norm() / scale;
            assert!(e < 0.5 * (w * TS).powi(2), "{hz} Hz out {i}: {e:e}");
        }
    }
}

// ---------------------------------------------------------------- rigid-body model

#[test]
fn truth_rigid_strut_forces_equal_end_mass_matrix_times_end_accelerations() {
    let p = params();
    let me = end_mass_matrix(&p);
    let mut nonlinear = RigidBodyConfig::default();
    nonlinear.strut.cubic_stiffness = [4e8, 6e8];
    nonlinear.strut.rebound_ratio = [0.6, 1.5];
    nonlinear.strut.coulomb_friction = [30.0, 45.0];
    for cfg in [RigidBodyConfig::default(), nonlinear] {
        let mut t = rigid(&cfg, TS);
        t.advance(&[2e-3, -1e-3]).unwrap();
        t.set_actuator_displacements([1.5e-3, -0.7e-3]);
        t.set_body_state(BodyState {
            heave: 0.4e-3,
            heave_rate: -0.02,
            pitch: 1.1e-3,
            pitch_rate: 0.05,
        });
        let a = t.end_accelerations();
        let f = t.strut_forces();
        let (mut z, mut fo) = ([0.0; 2], [0.0; 2]);
        t.exact_outputs(&mut z, &mut fo);
        assert_eq!(f, fo, "load cells read the strut forces");
        for i in 0..2 {
            let want = me[(i, 0)] * a[0] + me[(i, 1)] * a[1];
            assert!(rel(f[i], want) < 1e-12, "F{i} = {} vs Me a = {want}", f[i]);
        }
    }
}

#[test]
fn truth_rigid_linear_matches_independent_sampled_model() {
    let p = params();
    let (a, b, c, d) = rigid_matrices(&p);
    let disc = zoh(&a, &b, TS);
    let n = 3000;
    let want = run_discrete(&disc, &c, &d, n, |k| wiggly(k, TS));
    let mut t = rigid(&RigidBodyConfig::default(), TS);
    let got = run(&mut t, n, |k| wiggly(k, TS));
    let err = max_rel_err(&got, &want);
    // RK4, 8 substeps of 125 us: local error ~ (37.6 * 1.25e-4)^5 / 120
    assert!(
        err < 1e-10,
        "rigid-body RK4 vs exact sampled model: {err:e}"
    );
}

#[test]
fn truth_rigid_sine_response_matches_derived_frequency_response() {
    let p = params();
    let me = end_mass_matrix(&p).map(|v| C64::new(v, 0.0));
    let (a, b, c, d) = rigid_matrices(&p);
    // the test matrices reproduce the derived transfer matrix
    // F = Me s^2 (Me s^2 + C s + K)^-1 (C s + K) G_A
    for w in [1.0, 12.6, 62.8, 300.0] {
        let s = C64::new(0.0, w);
        let h = freq_resp(&a, &b, &c, &d, s);
        let mut dyn_m = &me * (s * s);
        let mut cs_k = DMatrix::<C64>::zeros(2, 2);
        let mut ga = DMatrix::<C64>::zeros(2, 2);
        for j in 0..2 {
            dyn_m[(j, j)] += s * p.c3[j] + p.k3[j];
            cs_k[(j, j)] = s * p.c3[j] + p.k3[j];
            ga[(j, j)] = C64::new(p.actuator_gain[j], 0.0) / (s + p.actuator_pole[j]);
        }
        let hf = &me * (s * s) * dyn_m.lu().solve(&(cs_k * &ga)).unwrap();
        for i in 0..2 {
            for j in 0..2 {
                let e = (h[(2 + i, j)] - hf[(i, j)]).norm() / hf[(i, i)].norm();
                assert!(e < 1e-12, "w = {w}: H_F[{i},{j}] rel err {e:e}");
                let e = (h[(i, j)] - ga[(i, j)]).norm() / ga[(i, i)].norm();
                assert!(e < 1e-12, "w = {w}: H_y[{i},{j}] rel err {e:e}");
            }
        }
    }
    // the simulated rig's steady-state sinusoid response equals the sampled-data response
    let disc = zoh(&a, &b, TS);
    for (channel, hz) in [(0, 2.0), (0, 10.0), (1, 4.0), (1, 20.0)] {
        let w = 2.0 * std::f64::consts::PI * hz;
        let hd = discrete_resp(&disc, &c, &d, C64::from_polar(1.0, w * TS));
        let hcol: Vec<C64> = (0..4).map(|i| hd[(i, channel)]).collect();
        let mut t = rigid(&RigidBodyConfig::default(), TS);
        let err = sine_steady_state_err(&mut t, channel, hz, &hcol);
        assert!(err < 1e-10, "{hz} Hz ch {channel}: {err:e}");
    }
}

#[test]
fn truth_rigid_differs_from_paper_design_model() {
    // the decoupled design model is not the rig: the force responses differ noticeably
    let p = params();
    let (a, b, c, d) = rigid_matrices(&p);
    let (pa, pb, pc, pd) = paper_linear_matrices(&p);
    let s = C64::new(0.0, 2.0 * std::f64::consts::PI * 3.0);
    let hr = freq_resp(&a, &b, &c, &d, s);
    let hp = freq_resp(&pa, &pb, &pc, &pd, s);
    let e = (hr[(2, 0)] - hp[(2, 0)]).norm() / hp[(2, 0)].norm();
    assert!(e > 0.05, "rigid vs paper f31/u1 at 3 Hz differ by only {e}");
}

#[test]
fn truth_rigid_rk4_converges_at_fourth_order() {
    let p = params();
    let ts = 0.01;
    let n = 200;
    let (a, b, c, d) = rigid_matrices(&p);
    let want = run_discrete(&zoh(&a, &b, ts), &c, &d, n, |k| wiggly(k, ts));
    let errs: Vec<f64> = [2, 4, 8, 16]
        .iter()
        .map(|&s| {
            let cfg = RigidBodyConfig {
                substeps: s,
                ..Default::default()
            };
            max_rel_err_rows(
                &run(&mut rigid(&cfg, ts), n, |k| wiggly(k, ts)),
                &want,
                2..4,
            )
        })
        .collect();
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        // 16 in the limit; the coarsest pair (p h = 0.19) sees the next Taylor term
        assert!(
            (14.5..17.8).contains(&ratio),
            "errors {errs:?}, ratio {ratio}"
        );
    }
}

// ---------------------------------------------------------------- equilibria and energy

#[test]
fn truth_zero_input_zero_state_stays_exactly_zero() {
    let mut nl = RigidBodyConfig::default();
    nl.strut.cubic_stiffness = [1e8; 2];
    nl.strut.rebound_ratio = [0.5; 2];
    nl.strut.coulomb_friction = [20.0; 2];
    nl.actuator.lag = [0.01; 2];
    nl.actuator.delay_samples = 2;
    let mut models: Vec<Box<dyn PhysicalSubstructure>> = vec![
        Box::new(paper(LinearIntegrator::Exact, 1, TS)),
        Box::new(paper(LinearIntegrator::Rk4, 4, TS)),
        Box::new(rigid(&RigidBodyConfig::default(), TS)),
        Box::new(rigid(&nl, TS)),
    ];
    for m in models.iter_mut() {
        let y = run(m.as_mut(), 2000, |_| [0.0; 2]);
        assert!(y.iter().all(|v| v.iter().all(|&x| x == 0.0)));
    }
}

#[test]
fn truth_constant_input_settles_to_static_solution() {
    let p = params();
    let u = [2e-3, -3e-3];
    let y3: Vec<f64> = (0..2)
        .map(|j| p.actuator_gain[j] * u[j] / p.actuator_pole[j])
        .collect();
    let n = 12_000; // 12 s; slowest mode decays at ~3.7 1/s
    let mut nl = RigidBodyConfig::default();
    nl.strut.cubic_stiffness = [5e8; 2];
    nl.strut.rebound_ratio = [0.5, 2.0];
    nl.actuator.lag = [0.02, 0.01];
    for cfg in [RigidBodyConfig::default(), nl] {
        let mut t = rigid(&cfg, TS);
        let y = run(&mut t, n, |_| u);
        let last = y[n];
        let ends = t.end_displacements();
        for j in 0..2 {
            assert!(
                rel(last[j], y3[j]) < 1e-10,
                "y3{j} = {} vs {}",
                last[j],
                y3[j]
            );
            assert!(
                rel(ends[j], y3[j]) < 1e-9,
                "end {j} = {} vs {}",
                ends[j],
                y3[j]
            );
            // force scale k y3 ~ 100 N
            assert!(last[2 + j].abs() < 1e-9 * p.k3[j] * y3[j].abs());
        }
    }
    let mut t = paper(LinearIntegrator::Exact, 1, TS);
    let y = run(&mut t, n, |_| u);
    let x = t.state();
    for j in 0..2 {
        assert!(rel(y[n][j], y3[j]) < 1e-12);
        assert!(rel(x[2 + j], y3[j]) < 1e-10);
        assert!(y[n][2 + j].abs() < 1e-9 * p.k3[j] * y3[j].abs());
    }
}

#[test]
fn truth_rigid_energy_never_increases_with_actuators_held() {
    let mut nl = RigidBodyConfig::default();
    nl.strut.cubic_stiffness = [2e9, 1e9];
    nl.strut.rebound_ratio = [0.4, 1.8];
    nl.strut.coulomb_friction = [25.0, 40.0];
    for cfg in [RigidBodyConfig::default(), nl] {
        let mut t = rigid(&cfg, TS);
        t.set_body_state(BodyState {
            heave: 3e-3,
            heave_rate: 0.05,
            pitch: -4e-3,
            pitch_rate: 0.1,
        });
        let e0 = t.mechanical_energy();
        let mut e_prev = e0;
        for k in 0..5000 {
            t.advance(&[0.0; 2]).unwrap();
            let e = t.mechanical_energy();
            assert!(
                e <= e_prev + 1e-14 * e0,
                "energy rose at k = {k}: {e_prev} -> {e}"
            );
            e_prev = e;
        }
        assert_eq!(t.actuator_displacements(), [0.0; 2]);
        assert!(e_prev < 1e-6 * e0, "energy after 5 s: {e_prev} of {e0}");
    }
}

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
