//! The composite law's velocity channels, sign-like channel low-pass, low-passed learning
//! signals and time-sliced Newton factorization (src/nn/composite/), against independent
//! code: the rigid-body strut-velocity model against the equations of motion solved in the
//! frequency domain, the basis and regressor against a hand-written simulation, `L` and `Q`
//! against hand-filtered sums, and the sliced Newton step against the known weights of a
//! matched case.

use std::path::Path;

use crate::common::scenario;
use dss_nn::lti::Discretization;
use dss_nn::model::QmParams;
use dss_nn::nn::{BasisShape, CompositeCompensator, CompositeLaw, NnStatus};
use dss_nn::scenario::Scenario;
use dss_nn::signal::build_signal;
use dss_nn::sim::Setup;
use nalgebra::Complex;
use nalgebra::{DMatrix, DVector, Matrix4, Vector4};

const TS: f64 = 1e-3;

fn build(setup: &Setup, law: &CompositeLaw) -> CompositeCompensator {
    crate::common::composite(setup, law, TS)
}

/// Strut velocities of the emulated rigid-body QM from the equations of motion at `s`:
/// unknowns `[W1, W2, Yb1, Yb2]`, `(m s^2 + c s + k) W_j + F_j = (c s + k) D_j`,
/// `F_j = (k3 + c3 s)(W_j - Yb_j)`, `M_e s^2 Yb = F`; `V_j = s (W_j - Yb_j)` per unit `D_i`.
fn strut_velocity_reference(p: &QmParams, s: Complex<f64>) -> [[Complex<f64>; 2]; 2] {
    let (p1, p2, p3) = p.p_coeffs();
    let me = [[p2, p3], [p3, p1]];
    let zero = Complex::new(0.0, 0.0);
    let mut a = Matrix4::from_element(zero);
    let ks: Vec<Complex<f64>> = (0..2).map(|j| p.k3[j] + p.c3[j] * s).collect();
    for j in 0..2 {
        let tyre = p.m_wheel[j] * s * s + p.c_wheel[j] * s + p.k_wheel[j];
        // wheel j: tyre W_j + ks_j (W_j - Yb_j) = rhs
        a[(j, j)] = tyre + ks[j];
        a[(j, 2 + j)] = -ks[j];
        // body: sum_i Me[j][i] s^2 Yb_i - ks_j (W_j - Yb_j) = 0
        for i in 0..2 {
            a[(2 + j, 2 + i)] += me[j][i] * s * s;
        }
        a[(2 + j, j)] -= ks[j];
        a[(2 + j, 2 + j)] += ks[j];
    }
    let lu = a.lu();
    let mut out = [[zero; 2]; 2];
    for i in 0..2 {
        let mut rhs = Vector4::from_element(zero);
        rhs[i] = p.c_wheel[i] * s + p.k_wheel[i];
        let x = lu.solve(&rhs).unwrap();
        for j in 0..2 {
            out[j][i] = s * (x[j] - x[2 + j]);
        }
    }
    out
}

/// The strut-velocity model equals the rigid-body equations of motion (1e-11 of the peak
/// over 0.05-200 Hz, 1e-9 relative from 0.5 Hz) for Table II and for an asymmetric body; it is stable and its DC gain is 0
/// (a static road offset leaves the struts at rest).
#[test]
fn strut_velocity_model_matches_rigid_body_equations() {
    let asym = QmParams {
        l1: 0.6,
        l2: 1.0,
        j: 80.0,
        ..QmParams::default()
    };
    for p in [QmParams::default(), asym] {
        let model = p.strut_velocity_model().unwrap();
        assert!(model.poles().unwrap().iter().all(|z| z.re < 0.0));
        let freqs: Vec<f64> = (0..41)
            .map(|i| 0.05 * (4000.0f64).powf(i as f64 / 40.0))
            .collect();
        let pairs: Vec<_> = freqs
            .iter()
            .map(|f| {
                let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
                (model.eval(s).unwrap(), strut_velocity_reference(&p, s))
            })
            .collect();
        let peak = pairs
            .iter()
            .flat_map(|(_, r)| r.iter().flatten().map(|v| v.norm()))
            .fold(0.0, f64::max);
        // Relative to the band's peak everywhere; relative to the frequency's own size
        // from 0.5 Hz on (below, V ~ s^2 and both computations lose digits to cancellation:
        // 6e-8 at 0.05 Hz, falling as 1/f^2).
        let (mut worst_abs, mut worst_rel) = (0.0f64, 0.0f64);
        for (f, (g, r)) in freqs.iter().zip(&pairs) {
            let scale = r.iter().flatten().map(|v| v.norm()).fold(0.0, f64::max);
            for j in 0..2 {
                for k in 0..2 {
                    let e = (g[(j, k)] - r[j][k]).norm();
                    worst_abs = worst_abs.max(e / peak);
                    if *f >= 0.5 {
                        worst_rel = worst_rel.max(e / scale);
                    }
                }
            }
        }
        assert!(worst_abs < 1e-11, "vs the peak: {worst_abs:e}");
        assert!(worst_rel < 1e-9, "relative from 0.5 Hz: {worst_rel:e}");
        let dc = model.dc_gain().unwrap();
        assert!(dc.abs().max() < 1e-12, "DC gain {dc}");
    }
}

/// Basis and regressor with velocity channels: the strut velocity stepped here from the
/// ZOH-discretized model, `tanh`, the two-section low-pass and the taps by hand; `Psi`
/// columns from one independent `G_yu` simulation per column (1e-10 relative).
#[test]
fn velocity_channel_regressor_matches_independent_simulation() {
    let sc = scenario("paper.toml");
    let setup = Setup::new(&sc).unwrap();
    let law = CompositeLaw {
        gamma: 0.0,
        filter_tol: 0.0,
        rate: 0.0,
        taps: 2,
        tap_spacing: 7,
        velocity_taps: 3,
        velocity_tap_spacing: 5,
        velocity_scale: 300.0,
        channel_cutoff_hz: 12.0,
        ..CompositeLaw::default()
    };
    let mut comp = build(&setup, &law);
    let n = comp.n_basis();
    assert_eq!(n, 2 * (2 + 3) + 1);
    let vmodel = sc
        .rig
        .strut_velocity_model()
        .unwrap()
        .c2d(TS, Discretization::Zoh)
        .unwrap();
    let (va, vb, vc, vd) = vmodel.into_parts();
    let mut xv = DVector::<f64>::zeros(va.nrows());
    let pole = (-2.0 * std::f64::consts::PI * 12.0 * TS).exp();
    let mut lp = [[0.0f64; 2]; 2];
    let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut hist: Vec<[f64; 2]> = Vec::new();
    let mut vhist: Vec<[f64; 2]> = Vec::new();
    let mut psi_ref = crate::common::PsiReference::new(&setup, TS, n);
    let (mut d, mut uf) = ([0.0; 2], [0.0; 2]);
    let (mut worst_phi, mut scale_v) = (0.0f64, 0.0f64);
    for k in 0..3000usize {
        // from 9 s on: amplitude large enough for the velocity channels to saturate
        signal.eval(9.0 + k as f64 * TS, &mut d);
        hist.push(d);
        let dk = DVector::from_column_slice(&d);
        let v = &vc * &xv + &vd * &dk;
        xv = &va * &xv + &vb * &dk;
        let mut vf = [0.0; 2];
        for ch in 0..2 {
            let f = (300.0 * v[ch]).tanh();
            lp[ch][0] = pole * lp[ch][0] + (1.0 - pole) * f;
            lp[ch][1] = pole * lp[ch][1] + (1.0 - pole) * lp[ch][0];
            vf[ch] = lp[ch][1];
            scale_v = scale_v.max(f.abs());
        }
        vhist.push(vf);
        assert_eq!(comp.step(&d, &[0.0, 0.0], &[], &mut uf), NnStatus::Ok);
        let lagged = |h: &Vec<[f64; 2]>, lag: usize, ch: usize| {
            k.checked_sub(lag).map_or(0.0, |kk| h[kk][ch])
        };
        let mut phi = DVector::<f64>::zeros(n);
        for ch in 0..2 {
            for j in 0..2 {
                phi[ch * 2 + j] = (law.input_scale * lagged(&hist, 7 * j, ch)).tanh();
            }
            for j in 0..3 {
                phi[4 + ch * 3 + j] = lagged(&vhist, 5 * j, ch);
            }
        }
        phi[n - 1] = 1.0;
        for (a, b) in comp.phi().iter().zip(phi.iter()) {
            worst_phi = worst_phi.max((a - b).abs());
        }
        psi_ref.compare_and_advance(comp.regressor(), &phi);
    }
    assert!(scale_v > 0.9, "velocity channel not saturating: {scale_v}");
    assert!(worst_phi <= 1e-12, "basis error {worst_phi:e}");
    psi_ref.assert_matches();
}

/// With `error_cutoff_hz > 0`, `L` and `Q` are the windowed sums of the low-passed `Psi`
/// and `y0` (two exact first-order sections each), while `regressor()` and `y0()` stay the
/// raw signals: recomputed here from those accessors (1e-12 relative), with fixed non-zero
/// weights so that `y0` and `y` differ.
#[test]
fn learning_signals_are_low_passed_before_l_and_q() {
    let sc = scenario("paper.toml");
    let setup = Setup::new(&sc).unwrap();
    let law = CompositeLaw {
        gamma: 0.0,
        rate: 0.0,
        error_cutoff_hz: 20.0,
        ..CompositeLaw::default()
    };
    let mut comp = build(&setup, &law);
    let n = comp.n_basis();
    let p = 2 * n;
    // fixed non-zero weights (both rates 0), so that y0 = y - G_yu[u_f] differs from y
    let w_fixed = DMatrix::from_fn(n, 2, |i, j| 1e-3 * ((i + 3 * j) as f64).sin());
    comp.set_weights(&w_fixed).unwrap();
    let mut y_minus_y0 = 0.0f64;
    let pole = (-2.0 * std::f64::consts::PI * 20.0 * TS).exp();
    let alpha = (-law.l * TS).exp();
    let beta = (1.0 - alpha) / law.l;
    let mut s1 = DMatrix::<f64>::zeros(2, p + 1);
    let mut s2 = DMatrix::<f64>::zeros(2, p + 1);
    let mut l_ref = DMatrix::<f64>::zeros(p, p);
    let mut q_ref = DVector::<f64>::zeros(p);
    let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
    let (mut d, mut uf) = ([0.0; 2], [0.0; 2]);
    for k in 0..2000usize {
        let t = 5.0 + k as f64 * TS;
        signal.eval(t, &mut d);
        // a measured error with content above and below the cut-off
        let y = [
            3e-5 * (2.0 * std::f64::consts::PI * 8.0 * t).sin(),
            2e-5 * (2.0 * std::f64::consts::PI * 60.0 * t).cos(),
        ];
        assert_eq!(comp.step(&d, &y, &[], &mut uf), NnStatus::Ok);
        y_minus_y0 = y_minus_y0.max((comp.y0()[0] - y[0]).abs());
        let mut raw = DMatrix::<f64>::zeros(2, p + 1);
        raw.columns_mut(0, p).copy_from(comp.regressor());
        raw.column_mut(p).copy_from(comp.y0());
        for (i, v) in raw.iter().enumerate() {
            s1[i] = pole * s1[i] + (1.0 - pole) * v;
            s2[i] = pole * s2[i] + (1.0 - pole) * s1[i];
        }
        let psi_f = s2.columns(0, p).into_owned();
        let y0_f = s2.column(p).into_owned();
        l_ref = l_ref * alpha + psi_f.transpose() * &psi_f * beta;
        q_ref = q_ref * alpha - psi_f.transpose() * y0_f * beta;
    }
    let el = (comp.l_matrix() - &l_ref).abs().max() / l_ref.abs().max();
    let eq = (comp.q_vector() - &q_ref).abs().max() / q_ref.abs().max();
    assert!(l_ref.abs().max() > 0.0 && q_ref.abs().max() > 0.0);
    assert!(y_minus_y0 > 1e-6, "u_f did not reach y0: {y_minus_y0:e}");
    assert!(el < 1e-12, "L error {el:e}");
    assert!(eq < 1e-12, "Q error {eq:e}");
}

/// The time-sliced Newton factorization (`newton_slices` = 1, 3, 8) in the matched case of
/// tests/nn/composite_law.rs (`y = G_yu[u_f - W*^T Phi]` simulated here, linear basis, road
/// input): the learned weights reach `W*` to 1e-3 relative within 30 s whatever the slicing.
#[test]
fn sliced_newton_step_converges_to_known_weights() {
    let sc = scenario("nominal.toml");
    let setup = Setup::new(&sc).unwrap();
    for slices in [1, 3, 8] {
        let law = CompositeLaw {
            shape: BasisShape::Linear,
            input_scale: 43.0,
            taps: 4,
            tap_spacing: 25,
            delta: 0.0,
            velocity_taps: 0,
            newton_slices: slices,
            ..CompositeLaw::default()
        };
        let err = crate::common::matched_case_weight_error(&setup, &law);
        assert!(
            err < 1e-3,
            "newton_slices = {slices}: relative weight error {err:e}"
        );
    }
}

/// Velocity channels need the strut-velocity model: the library names the field, and a
/// transfer-function plant that asks for them is rejected when the scenario is read.
#[test]
fn velocity_channels_need_a_model() {
    let sc = scenario("paper.toml");
    let setup = Setup::new(&sc).unwrap();
    let cl = &setup.closed_loop();
    let err = CompositeCompensator::new(&sc.nn.composite, 2, &cl.a, &cl.b_u, &cl.c, TS, 1e6)
        .unwrap_err()
        .to_string();
    assert!(err.contains("velocity_taps"), "{err}");
    // newton_slices = 0 is refused by name
    let law = CompositeLaw {
        newton_slices: 0,
        ..CompositeLaw::default()
    };
    let err = law.validate().unwrap_err().to_string();
    assert!(err.contains("newton_slices"), "{err}");

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/msd.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replace(
        "controllers = [\"lqr\", \"lqr-nn-emod\"]",
        "controllers = [\"lqr\", \"lqr-nn-composite\"]",
    );
    assert!(text.contains("lqr-nn-composite"));
    let err = Scenario::from_toml_str(&text, "msd.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("nn.composite.velocity_taps"), "{err}");
    let ok = format!("{text}\n[nn.composite]\nvelocity_taps = 0\n");
    Scenario::from_toml_str(&ok, "msd.toml").unwrap();
}

/// Balanced truncation of the regressor filter (`filter_tol`, default 1e-3): on the paper
/// loop the minimal 26-state `G_yu` becomes 12 states (the Hankel singular values drop by
/// 160x after the 12th); the regressor stays within 1e-4 of its peak of the full filter's
/// (measured 1.3e-5; the H-infinity error bound is 1e-3 of the largest HSV), and the full
/// closed-loop run on the rigid-body rig (paper chirp, 8 s) changes its ISE by less than
/// 0.02 % (the README's "ISE unchanged to 0.02 %"; measured 0.005 %).
#[test]
fn balanced_truncation_of_the_regressor_filter_keeps_results() {
    use dss_nn::controller::ControllerKind;
    use dss_nn::sim::metrics::ise;
    use dss_nn::sim::{Quiet, RunStatus, run_controller};

    let sc = scenario("paper.toml");
    let setup = Setup::new(&sc).unwrap();
    let full_law = CompositeLaw {
        filter_tol: 0.0,
        ..sc.nn.composite.clone()
    };
    let mut full = build(&setup, &full_law);
    let mut reduced = build(&setup, &sc.nn.composite);
    assert_eq!(full.filter_order(), 26);
    assert_eq!(reduced.filter_order(), 12);
    // same weights, same inputs: compare the regressors sample by sample
    let w = DMatrix::from_fn(full.n_basis(), 2, |i, j| 1e-3 * ((2 * i + j) as f64).cos());
    full.set_weights(&w).unwrap();
    reduced.set_weights(&w).unwrap();
    let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
    let (mut d, mut u1, mut u2) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for k in 0..3000usize {
        signal.eval(10.0 + k as f64 * TS, &mut d);
        assert_eq!(full.step(&d, &[0.0, 0.0], &[], &mut u1), NnStatus::Ok);
        assert_eq!(reduced.step(&d, &[0.0, 0.0], &[], &mut u2), NnStatus::Ok);
        let diff = (full.regressor() - reduced.regressor()).abs().max();
        worst = worst.max(diff);
        peak = peak.max(full.regressor().abs().max());
    }
    assert!(peak > 1e-2, "regressor not excited: {peak}");
    assert!(
        worst < 1e-4 * peak,
        "truncated regressor: {worst:e} of peak {peak:e}"
    );

    let run = |law: &CompositeLaw| {
        let mut sc = sc.clone();
        sc.nn.composite = law.clone();
        if let dss_nn::signal::SignalConfig::Chirp(c) = &mut sc.signal {
            c.duration = 8.0;
            c.ramp_time = 8.0;
        }
        let setup = Setup::new(&sc).unwrap();
        let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
        let mut truth = setup.truth().unwrap();
        let r = run_controller(
            &setup,
            ControllerKind::LqrNnComposite,
            truth.as_mut(),
            signal.as_ref(),
            &mut Quiet,
        )
        .unwrap();
        assert_eq!(r.status, RunStatus::Completed);
        assert_eq!(r.trace.y[0].len(), 8001);
        r.trace.y.iter().map(|y| ise(y, TS)).sum::<f64>()
    };
    let (ise_full, ise_reduced) = (run(&full_law), run(&sc.nn.composite));
    let rel = (ise_reduced - ise_full).abs() / ise_full;
    println!("ISE full {ise_full:e}, reduced {ise_reduced:e}: relative change {rel:e}");
    assert!(ise_full > 1e-10 && ise_full < 1e-7, "ISE {ise_full:e}");
    assert!(
        rel < 2e-4,
        "ISE full {ise_full:e}, reduced {ise_reduced:e} ({rel:e})"
    );
}
