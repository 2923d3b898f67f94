//! The composite filtered-regressor law (src/nn/composite/) against independent code paths:
//! the regressor against `G_yu = -C (sI - A)^-1 B_u` discretized by the lti `c2d` path and
//! stepped here column by column; `y0` against the disturbance that was added; frozen weights
//! in the closed loop; and convergence of the learned weights to a known feedforward.

use std::path::Path;

use crate::common::scenario;
use dss_nn::controller::ControllerKind;
use dss_nn::nn::{BasisShape, CompositeCompensator, CompositeLaw, NnStatus};
use dss_nn::scenario::Scenario;
use dss_nn::signal::{Excitation, RoadIso8608, RoadIso8608Config, build_signal};
use dss_nn::sim::Setup;
use dss_nn::sim::{Quiet, RunStatus, run_controller};
use nalgebra::{DMatrix, DVector};

const TS: f64 = 1e-3;

fn g_yu(setup: &Setup) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    crate::common::g_yu(setup, TS)
}

fn build(setup: &Setup, law: &CompositeLaw) -> CompositeCompensator {
    crate::common::composite(setup, law, TS)
}

/// Psi[k] equals the output of an independent simulation of G_yu driven by e_i Phi_n (one
/// copy per column, no delay-line shortcut), and y0 = y - G_yu[u_f] recovers the disturbance
/// exactly when y = disturbance + G_yu[u_f] with fixed non-zero weights.
#[test]
fn regressor_and_y0_match_independent_simulation() {
    let sc = scenario("nominal.toml");
    let setup = Setup::new(&sc).unwrap();
    let (ad, bd, c) = g_yu(&setup);
    let nx = ad.nrows();
    let law = CompositeLaw {
        gamma: 0.0,
        filter_tol: 0.0,
        rate: 0.0,
        ..CompositeLaw::default()
    };
    let mut comp = build(&setup, &law);
    let n = comp.n_basis();
    let w_fixed = DMatrix::from_fn(n, 2, |i, j| 1e-3 * ((i + 3 * j) as f64).sin());
    comp.set_weights(&w_fixed).unwrap();
    let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut psi_ref = crate::common::PsiReference::new(&setup, TS, n);
    let mut z_uf = DVector::<f64>::zeros(nx);
    let (mut d, mut uf) = ([0.0; 2], [0.0; 2]);
    let mut worst_y0 = 0.0f64;
    let mut scale_y = 0.0f64;
    for k in 0..4000 {
        let t = k as f64 * TS;
        signal.eval(t, &mut d);
        let dist = [2e-4 * (7.0 * t).sin(), -1e-4 * (3.0 * t).cos()];
        let y_uf = &c * &z_uf;
        let y = [dist[0] + y_uf[0], dist[1] + y_uf[1]];
        assert_eq!(comp.step(&d, &y, &[], &mut uf), NnStatus::Ok);
        let phi = comp.phi().clone();
        psi_ref.compare_and_advance(comp.regressor(), &phi);
        for (r, dr) in dist.iter().enumerate() {
            worst_y0 = worst_y0.max((comp.y0()[r] - dr).abs());
            scale_y = scale_y.max(dr.abs());
        }
        z_uf = &ad * &z_uf + &bd * DVector::from_column_slice(&uf);
    }
    psi_ref.assert_matches();
    assert!(
        worst_y0 <= 1e-10 * scale_y,
        "y0 error {worst_y0:e} vs scale {scale_y:e}"
    );
    // the weights stayed frozen
    assert_eq!(comp.weights(), w_fixed);
}

/// Rate channels (and their `|.|` part) against code written here: the basis values from the
/// raw excitation history (`tanh` of the scaled displacement and of the scaled backward
/// difference `(d[k] - d[k - m_v]) / (m_v ts)`, zero before the start), and the regressor
/// columns against one independent `G_yu` simulation per column driven by those values (no
/// delay-line shortcut, no shared state with the law). Uneven tap counts and spacings so that
/// a wrong offset or slot shows.
#[test]
fn rate_channel_regressor_matches_independent_simulation() {
    let sc = scenario("nominal.toml");
    let setup = Setup::new(&sc).unwrap();
    let law = CompositeLaw {
        gamma: 0.0,
        filter_tol: 0.0,
        rate: 0.0,
        taps: 2,
        tap_spacing: 7,
        rate_taps: 3,
        rate_tap_spacing: 4,
        rate_lag: 2,
        rate_scale: 30.0,
        rate_abs: true,
        velocity_taps: 0,
        channel_cutoff_hz: 0.0,
        ..CompositeLaw::default()
    };
    let mut comp = build(&setup, &law);
    let n = comp.n_basis();
    assert_eq!(n, 2 * (2 + 3 + 3) + 1);
    let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut hist: Vec<[f64; 2]> = Vec::new();
    let lagged = |hist: &Vec<[f64; 2]>, k: usize, lag: usize, ch: usize| {
        k.checked_sub(lag).map_or(0.0, |kk| hist[kk][ch])
    };
    let mut psi_ref = crate::common::PsiReference::new(&setup, TS, n);
    let (mut d, mut uf) = ([0.0; 2], [0.0; 2]);
    let (mut worst_phi, mut scale_rate) = (0.0f64, 0.0f64);
    for k in 0..4000usize {
        signal.eval(k as f64 * TS, &mut d);
        hist.push(d);
        assert_eq!(comp.step(&d, &[0.0, 0.0], &[], &mut uf), NnStatus::Ok);
        // the basis from the raw history
        let mut phi = DVector::<f64>::zeros(n);
        for ch in 0..2 {
            for j in 0..2 {
                phi[ch * 2 + j] = (law.input_scale * lagged(&hist, k, 7 * j, ch)).tanh();
            }
            for j in 0..3 {
                // the rate at k - 4 j is zero before the start (both samples before it)
                let v = if k >= 4 * j {
                    (lagged(&hist, k, 4 * j, ch) - lagged(&hist, k, 4 * j + 2, ch)) / (2.0 * TS)
                } else {
                    0.0
                };
                let r = (law.rate_scale * v).tanh();
                phi[4 + ch * 3 + j] = r;
                phi[10 + ch * 3 + j] = r.abs();
                scale_rate = scale_rate.max(r.abs());
            }
        }
        phi[n - 1] = 1.0;
        for (a, b) in comp.phi().iter().zip(phi.iter()) {
            worst_phi = worst_phi.max((a - b).abs());
        }
        psi_ref.compare_and_advance(comp.regressor(), &phi);
    }
    assert!(scale_rate > 0.3, "rate basis not excited: {scale_rate}");
    assert!(worst_phi <= 1e-12, "basis error {worst_phi:e}");
    psi_ref.assert_matches();
}

/// Rate parameters are validated with their names.
#[test]
fn rate_parameters_are_validated() {
    let sc = scenario("nominal.toml");
    let setup = Setup::new(&sc).unwrap();
    let cl = &setup.closed_loop();
    for (law, field) in [
        (
            CompositeLaw {
                rate_scale: 0.0,
                rate_taps: 6,
                ..CompositeLaw::default()
            },
            "rate_scale",
        ),
        (
            CompositeLaw {
                rate_scale: f64::NAN,
                rate_taps: 6,
                ..CompositeLaw::default()
            },
            "rate_scale",
        ),
        (
            CompositeLaw {
                rate_lag: 0,
                rate_taps: 6,
                ..CompositeLaw::default()
            },
            "rate_lag",
        ),
    ] {
        let err = CompositeCompensator::new(&law, 2, &cl.a, &cl.b_u, &cl.c, TS, 1e6)
            .unwrap_err()
            .to_string();
        assert!(err.contains(field), "{field}: {err}");
    }
    // no rate channels: the rate scale is not used and not checked
    let law = CompositeLaw {
        rate_taps: 0,
        rate_scale: 0.0,
        ..CompositeLaw::default()
    };
    let comp = build(&setup, &law);
    assert_eq!(comp.n_basis(), 2 * (6 + 2) + 1);
}

/// With both gains zero the weights stay at zero, u_f = 0 and the closed loop is exactly
/// the LQR run (same truth, same signal); y0 is then the uncompensated error itself.
#[test]
fn frozen_zero_weights_reproduce_lqr() {
    let mut sc = scenario("paper.toml");
    sc.nn.composite.gamma = 0.0;
    sc.nn.composite.rate = 0.0;
    if let dss_nn::signal::SignalConfig::Chirp(c) = &mut sc.signal {
        c.duration = 3.0;
    }
    let setup = Setup::new(&sc).unwrap();
    let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut truth = setup.truth().unwrap();
    let run = |kind, truth: &mut dyn dss_nn::truth::PhysicalSubstructure| {
        run_controller(&setup, kind, truth, signal.as_ref(), &mut Quiet).unwrap()
    };
    let a = run(ControllerKind::Lqr, truth.as_mut());
    let b = run(ControllerKind::LqrNnComposite, truth.as_mut());
    assert_eq!(b.status, RunStatus::Completed);
    assert_eq!(a.trace.y, b.trace.y);
    assert!(b.trace.uf.iter().flatten().all(|v| *v == 0.0));
}

/// Matched case with a linear basis: the disturbance is exactly `-G_yu[W*^T Phi(d)]` for a
/// known `W*` (the model-inverse feedforward is then `W*` itself), the plant is the same
/// discrete `G_yu` (independent simulation) and `d` is the ISO 8608 road. The learned
/// weights must reach `W*` to 1e-3 relative within 30 s. (Taps 25 ms apart and `delta = 0`:
/// with 10 ms taps the low-frequency road makes `L` ill-conditioned and the relative
/// regularisation `delta tr L` biases the solution.)
#[test]
fn linear_basis_learns_model_inverse_feedforward() {
    let sc = scenario("nominal.toml");
    let setup = Setup::new(&sc).unwrap();
    let law = CompositeLaw {
        shape: BasisShape::Linear,
        input_scale: 43.0,
        taps: 4,
        tap_spacing: 25,
        delta: 0.0,
        rate_taps: 0,
        velocity_taps: 0,
        ..CompositeLaw::default()
    };
    let err = crate::common::matched_case_weight_error(&setup, &law);
    assert!(err < 1e-3, "relative weight error {err:e}");
}

/// ISO 8608 road: averaged Welch PSD against Gd(n) in octave bands (15 %), variance against
/// the closed form (2 %), rear delay, determinism and seed dependence.
#[test]
fn road_iso8608_psd_delay_determinism() {
    let cfg = RoadIso8608Config {
        speed: 1.0,
        ramp_time: 0.0,
        duration: 400.0,
        ..RoadIso8608Config::default()
    };
    let gd0 = 64e-6; // class B
    let n0 = 0.1;
    // variance: sum over the cosines vs ∫ Gd dn = Gd0 n0^2 (1/n_min - 1/n_max)
    let road = RoadIso8608::new(&cfg).unwrap();
    let var_closed = gd0 * n0 * n0 * (1.0 / cfg.n_min - 1.0 / cfg.n_max);
    assert!((road.variance() / var_closed - 1.0).abs() < 0.02);

    // Welch: x sampled at dx = 0.1 m (t = x / v with v = 1), Hann segments of 512 samples
    // (51.2 m, 0.0195 cycle/m bins), 50 % overlap, 8 seeds of 360 m each.
    let dx = 0.1;
    let seg = 512usize;
    let nbins = 160; // up to 3.1 cycle/m
    let mut psd = vec![0.0; nbins];
    let mut count = 0usize;
    let hann: Vec<f64> = (0..seg)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / seg as f64).cos())
        .collect();
    let wss: f64 = hann.iter().map(|w| w * w).sum();
    for seed in 0..8u64 {
        let r = RoadIso8608::new(&RoadIso8608Config {
            seed,
            ..cfg.clone()
        })
        .unwrap();
        let x: Vec<f64> = (0..3600).map(|i| r.profile(i as f64 * dx)).collect();
        let mut start = 0;
        while start + seg <= x.len() {
            for (b, p) in psd.iter_mut().enumerate() {
                let (mut re, mut im) = (0.0, 0.0);
                for i in 0..seg {
                    let ang = 2.0 * std::f64::consts::PI * (b * i) as f64 / seg as f64;
                    let v = x[start + i] * hann[i];
                    re += v * ang.cos();
                    im -= v * ang.sin();
                }
                // one-sided PSD in m^2/(cycle/m)
                *p += 2.0 * dx * (re * re + im * im) / wss;
            }
            count += 1;
            start += seg / 2;
        }
    }
    let df = 1.0 / (seg as f64 * dx);
    for p in psd.iter_mut() {
        *p /= count as f64;
    }
    // octave bands inside the band, away from its edges
    let mut lo = 0.08;
    while lo * 2.0 <= 2.5 {
        let hi = lo * 2.0;
        let (mut est, mut want, mut k) = (0.0, 0.0, 0);
        for (b, p) in psd.iter().enumerate() {
            let n = b as f64 * df;
            if n >= lo && n < hi {
                est += p;
                want += gd0 * (n / n0).powi(-2);
                k += 1;
            }
        }
        assert!(k >= 3);
        let ratio = est / want;
        assert!(
            (ratio - 1.0).abs() < 0.15,
            "octave [{lo}, {hi}) cycle/m: PSD ratio {ratio}"
        );
        lo = hi;
    }

    // rear wheel = front delayed by wheelbase / speed; determinism; seeds differ
    let r = RoadIso8608::new(&RoadIso8608Config::default()).unwrap();
    let tau = 1.7 / 2.0;
    assert_eq!(r.delays(), [0.0, tau]);
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    for i in 0..200 {
        let t = 3.0 + 0.0173 * i as f64;
        r.eval(t + tau, &mut a);
        r.eval(t, &mut b);
        assert!((a[1] - b[0]).abs() <= 1e-14, "{} vs {}", a[1], b[0]);
    }
    r.eval(0.5, &mut a);
    assert_eq!(a[1], 0.0);
    let r2 = RoadIso8608::new(&RoadIso8608Config::default()).unwrap();
    let r3 = RoadIso8608::new(&RoadIso8608Config {
        seed: 2,
        ..RoadIso8608Config::default()
    })
    .unwrap();
    r2.eval(7.3, &mut b);
    r.eval(7.3, &mut a);
    assert_eq!(a, b);
    r3.eval(7.3, &mut b);
    assert_ne!(a, b);
}

/// `reset` rebuilds the state: after 1.5 s of learning on the paper chirp (every stage
/// active: velocity channels, both low-passes, and the Newton factorization sliced over
/// 1 and 3 samples, so that a reset also lands mid-factorization), a reset compensator
/// repeats a fresh one's outputs, weights, `L` and monitors bit for bit.
#[test]
fn composite_reset_repeats_a_fresh_compensator_bit_for_bit() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::load(&root.join("configs/paper.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let cl = &setup.closed_loop();
    let velocity = sc.rig.strut_velocity_model().unwrap();
    let signal = build_signal(&sc.signal, root).unwrap();
    let build = |law: &CompositeLaw| {
        CompositeCompensator::with_velocity_model(
            law,
            2,
            &cl.a,
            &cl.b_u,
            &cl.c,
            1e-3,
            1e6,
            Some(&velocity),
        )
        .unwrap()
    };
    let run = |c: &mut CompositeCompensator, samples: usize| -> Vec<u64> {
        let mut bits = Vec::new();
        let (mut d, mut uf) = ([0.0; 2], [0.0; 2]);
        for k in 0..samples {
            let t = k as f64 * 1e-3;
            signal.eval(t, &mut d);
            let y = [1e-5 * (25.0 * t).sin(), 1e-5 * (31.0 * t).cos()];
            assert_eq!(c.step(&d, &y, &[], &mut uf), NnStatus::Ok);
            bits.extend(uf.iter().map(|v| v.to_bits()));
        }
        bits.extend(c.weight_vector().iter().map(|v| v.to_bits()));
        bits.extend(c.l_matrix().iter().map(|v| v.to_bits()));
        bits.push(c.monitor().max_abs_uf.to_bits());
        bits.push(c.monitor().steps);
        bits
    };
    for slices in [1, 3] {
        let law = CompositeLaw {
            newton_slices: slices,
            ..sc.nn.composite.clone()
        };
        let (mut fresh, mut used) = (build(&law), build(&law));
        let _ = run(&mut used, 1501);
        assert!(used.weight_vector().norm() > 0.0);
        used.reset();
        assert_eq!(used.weight_vector().norm(), 0.0);
        assert_eq!(used.monitor().steps, 0);
        assert_eq!(
            run(&mut used, 800),
            run(&mut fresh, 800),
            "newton_slices = {slices}"
        );
    }
}
