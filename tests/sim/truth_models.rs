//! Tests of the physical-substructure truth models (paper-linear and rigid-body): linear
//! behaviour, equilibria and energy. Nonlinear effects, sensors and configuration errors are
//! in `truth_effects.rs`.
//!
//! Where the expected values come from:
//! - closed forms: static solutions, actuator step responses, eqs. (5)-(10) transfer functions,
//!   the rigid-body frequency response `F = Me s^2 (Me s^2 + C s + K)^-1 (C s + K) G_A u`
//!   derived in end coordinates (independent of the implementation's heave/pitch coordinates);
//! - exact sampled-data responses of those linear models (ZOH via nalgebra's `exp`, computed
//!   here from matrices built in this file);
//! - identities (strut force = end-mass matrix times end accelerations, energy decay).

#![allow(clippy::needless_range_loop)] // channel-indexed formulas read better with j

use dss_nn::model::QmParams;
use dss_nn::truth::{
    BodyState, LinearIntegrator, PaperLinearConfig, PaperLinearTruth, PhysicalSubstructure,
    RigidBodyConfig, RigidBodyTruth, SensorConfig, paper_linear_matrices,
};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

pub(crate) const TS: f64 = 1e-3;

pub(crate) fn params() -> QmParams {
    QmParams::default()
}

pub(crate) fn rigid(cfg: &RigidBodyConfig, ts: f64) -> RigidBodyTruth {
    RigidBodyTruth::new(cfg, &SensorConfig::default(), &params(), ts).unwrap()
}

pub(crate) fn paper(integrator: LinearIntegrator, substeps: usize, ts: f64) -> PaperLinearTruth {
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
pub(crate) fn run(
    t: &mut dyn PhysicalSubstructure,
    n: usize,
    u: impl Fn(usize) -> [f64; 2],
) -> Vec<[f64; 4]> {
    let mut out = vec![outputs(t)];
    for k in 0..n {
        t.advance(&u(k)).unwrap();
        out.push(outputs(t));
    }
    out
}

/// A deterministic, broadband test input (commands ~ 1e-3).
pub(crate) fn wiggly(k: usize, ts: f64) -> [f64; 2] {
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
pub(crate) fn max_rel_err(got: &[[f64; 4]], want: &[[f64; 4]]) -> f64 {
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

pub(crate) fn rel(a: f64, b: f64) -> f64 {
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
