//! Laws (18) and (32): single updates against hand computations, the exact filters against
//! closed forms, structural properties (Gamma = 0, symmetry/PSD of L, coordinate
//! invariance) and divergence handling.

#![allow(clippy::needless_range_loop)] // index loops mirror the hand computation

use dss_nn::nn::{
    BasisConfig, Divergence, EModLaw, LawConfig, MatrixFilter, NnCompensator, NnStatus,
    ParamErrorLaw, SigmoidBasis, WeightIntegrator,
};
use nalgebra::{DMatrix, DVector};

fn basis(nd: usize, taps: usize, spacing: usize, bias: bool) -> SigmoidBasis {
    let cfg = BasisConfig {
        a: 2.0,
        b: 1.0,
        c: 0.5,
        input_scale: 1.0,
        taps,
        tap_spacing: spacing,
        bias,
    };
    SigmoidBasis::new(&cfg, nd).unwrap()
}

/// S(v) = 2 / (1 + e^-v) - 0.5, the test basis.
fn s(v: f64) -> f64 {
    2.0 / (1.0 + (-v).exp()) - 0.5
}

fn empty() -> DMatrix<f64> {
    DMatrix::zeros(0, 0)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn emod_two_steps_by_hand() {
    // nd = 1, taps = 2, spacing 1, bias: Phi = [S(d(k)), S(d(k-1)), 1], N = 3.
    // nu = ny = 2, F = [[2, 1], [0, -1]], ts = 0.01, gamma = 3, sigma = 0.5.
    let b = basis(1, 2, 1, true);
    let law = LawConfig::EMod(EModLaw {
        gamma: 3.0,
        sigma: 0.5,
    });
    let f = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 0.0, -1.0]);
    let mut nn = NnCompensator::new(&b, &law, f, &empty(), &empty(), 0.01, 1e6).unwrap();
    assert!(!nn.needs_state());
    let mut uf = [9.0; 2];

    // k = 0: d = 1, y = (0.4, 0.1). W0 = 0 -> uf = 0.
    assert_eq!(nn.step(&[1.0], &[0.4, 0.1], &[], &mut uf), NnStatus::Ok);
    assert_eq!(uf, [0.0, 0.0]);
    // F y = (2*0.4 + 0.1, -0.1) = (0.9, -0.1); ||y|| irrelevant as W0 = 0.
    // W1 = ts gamma Phi0 (F y)^T = 0.03 * Phi0 * (0.9, -0.1).
    let phi0 = [s(1.0), s(0.0), 1.0];
    let mut w1 = [[0.0; 2]; 3];
    for i in 0..3 {
        w1[i] = [0.03 * phi0[i] * 0.9, 0.03 * phi0[i] * -0.1];
    }
    for i in 0..3 {
        for j in 0..2 {
            assert!(close(nn.weights()[(i, j)], w1[i][j], 1e-15));
        }
    }

    // k = 1: d = -2, y = (-0.3, 0.4). Phi1 = [S(-2), S(1), 1].
    assert_eq!(nn.step(&[-2.0], &[-0.3, 0.4], &[], &mut uf), NnStatus::Ok);
    let phi1 = [s(-2.0), s(1.0), 1.0];
    for j in 0..2 {
        let want = w1[0][j] * phi1[0] + w1[1][j] * phi1[1] + w1[2][j] * phi1[2];
        assert!(close(uf[j], want, 1e-15), "uf[{j}]");
    }
    // F y = (2*-0.3 + 0.4, -0.4) = (-0.2, -0.4); ||y|| = 0.5.
    // W2 = W1 (1 - ts gamma sigma ||y||) + ts gamma Phi1 (F y)^T
    //    = W1 * (1 - 0.03*0.5*0.5) + 0.03 Phi1 (-0.2, -0.4).
    let fy = [-0.2, -0.4];
    for i in 0..3 {
        for j in 0..2 {
            let want = w1[i][j] * (1.0 - 0.0075) + 0.03 * phi1[i] * fy[j];
            assert!(close(nn.weights()[(i, j)], want, 1e-14), "W2[{i},{j}]");
        }
    }
    let mon = nn.monitor();
    assert_eq!(mon.min_eig_l, None);
    assert_eq!(mon.steps, 2);
    assert!(close(mon.weight_norm, nn.weights().norm(), 1e-15));
}

#[test]
fn param_error_three_steps_by_hand() {
    // nx = 2, nu = ny = 1, N = 1 (nd = 1, one tap, no bias): Phi = S(d(k)).
    let b = basis(1, 1, 1, false);
    let (ts, k, l, gamma, sigma) = (0.01, 0.02, 5.0, 2.0, 0.7);
    let law = LawConfig::ParamError(ParamErrorLaw {
        gamma,
        sigma,
        k,
        l,
        integrator: WeightIntegrator::Euler,
        matrix_filter: MatrixFilter::ExponentialEuler,
    });
    let a = [[-1.0, 0.5], [0.0, -2.0]];
    let bu = [1.0, 0.5];
    let fgain = 1.5;
    let am = DMatrix::from_row_slice(2, 2, &[a[0][0], a[0][1], a[1][0], a[1][1]]);
    let bm = DMatrix::from_column_slice(2, 1, &bu);
    let mut nn = NnCompensator::new(
        &b,
        &law,
        DMatrix::from_element(1, 1, fgain),
        &am,
        &bm,
        ts,
        1e6,
    )
    .unwrap();
    assert!(nn.needs_state());

    let ds = [1.0, -0.5, 2.0];
    let ys = [0.4, -0.2, 0.3];
    let xs = [[0.3, -0.2], [0.1, 0.4], [-0.2, 0.1]];
    let af = (-ts / k).exp();
    let al = (-l * ts).exp();
    let bl = (1.0 - al) / l;

    // Hand recursion with scalars (N = 1, nu = 1): W, L scalars; x_f, Q in R^2.
    let (mut w, mut lm, mut pf) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut xf, mut q) = ([0.0_f64; 2], [0.0_f64; 2]);
    let mut uf = [0.0];
    for step in 0..3 {
        let status = nn.step(&[ds[step]], &[ys[step]], &xs[step], &mut uf);
        assert_eq!(status, NnStatus::Ok);
        let phi = s(ds[step]);
        // output from W_k
        assert!(close(uf[0], w * phi, 1e-15), "uf at step {step}");
        // M = B_u W L - Q (2x1); M^T B_u scalar
        let m = [bu[0] * w * lm - q[0], bu[1] * w * lm - q[1]];
        let mtb = m[0] * bu[0] + m[1] * bu[1];
        let w_next = w + ts * gamma * (phi * ys[step] * fgain - sigma * mtb);
        // bracket = (x - x_f)/k - A x_f + B_u W Phi_f
        let x = xs[step];
        let br = [
            (x[0] - xf[0]) / k - (a[0][0] * xf[0] + a[0][1] * xf[1]) + bu[0] * w * pf,
            (x[1] - xf[1]) / k - (a[1][0] * xf[0] + a[1][1] * xf[1]) + bu[1] * w * pf,
        ];
        q = [al * q[0] + bl * br[0] * pf, al * q[1] + bl * br[1] * pf];
        lm = al * lm + bl * pf * pf;
        xf = [
            af * xf[0] + (1.0 - af) * x[0],
            af * xf[1] + (1.0 - af) * x[1],
        ];
        pf = af * pf + (1.0 - af) * phi;
        w = w_next;

        assert!(close(nn.weights()[(0, 0)], w, 1e-14), "W at step {step}");
        assert!(close(nn.l_matrix().unwrap()[(0, 0)], lm, 1e-14));
        assert!(close(nn.q_matrix().unwrap()[(0, 0)], q[0], 1e-14));
        assert!(close(nn.q_matrix().unwrap()[(1, 0)], q[1], 1e-14));
        assert!(close(nn.x_f().unwrap()[0], xf[0], 1e-14));
        assert!(close(nn.x_f().unwrap()[1], xf[1], 1e-14));
        assert!(close(nn.phi_f().unwrap()[0], pf, 1e-14));
    }
    // The parameter-error term was active in the last step (L, Q nonzero from step 2 on).
    assert!(lm > 0.0 && q[0] != 0.0);
}

#[test]
fn gamma_zero_keeps_weights_and_output_zero() {
    let b = basis(2, 3, 2, true);
    let a = DMatrix::from_fn(
        3,
        3,
        |i, j| if i == j { -1.0 } else { 0.1 * (i + j) as f64 },
    );
    let bu = DMatrix::from_fn(3, 2, |i, j| 1.0 + i as f64 - j as f64);
    let laws = [
        LawConfig::EMod(EModLaw {
            gamma: 0.0,
            sigma: 0.3,
        }),
        LawConfig::ParamError(ParamErrorLaw {
            gamma: 0.0,
            ..ParamErrorLaw::default()
        }),
    ];
    for law in &laws {
        let mut nn =
            NnCompensator::new(&b, law, DMatrix::identity(2, 2), &a, &bu, 1e-3, 1e6).unwrap();
        let mut uf = [1.0; 2];
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            let d = [3.0 * (5.0 * t).sin(), -2.0 * (7.0 * t).cos()];
            let y = [(3.0 * t).sin(), 0.5];
            let x = [t.sin(), t.cos(), 1.0];
            assert!(nn.step(&d, &y, &x, &mut uf).is_ok());
            assert_eq!(uf, [0.0, 0.0]);
        }
        assert!(nn.weights().iter().all(|&w| w == 0.0));
        assert_eq!(nn.monitor().max_abs_uf, 0.0);
    }
}

#[test]
fn exact_filters_match_first_order_step_response() {
    // Unit step in x and constant d: x_f(t) = 1 - e^{-t/k}, Phi_f(t) = Phi (1 - e^{-t/k}).
    // k = ts = 1 ms (the paper's k), where forward Euler would be at its stability limit.
    for &(k, ts) in &[(1e-3, 1e-3), (0.05, 1e-3), (2e-3, 5e-3)] {
        let b = basis(1, 2, 1, false);
        let law = LawConfig::ParamError(ParamErrorLaw {
            gamma: 0.0,
            sigma: 1.0,
            k,
            l: 100.0,
            integrator: WeightIntegrator::Euler,
            ..ParamErrorLaw::default()
        });
        let a = DMatrix::from_element(1, 1, -1.0);
        let bu = DMatrix::from_element(1, 1, 1.0);
        let mut nn =
            NnCompensator::new(&b, &law, DMatrix::identity(1, 1), &a, &bu, ts, 1e6).unwrap();
        let mut uf = [0.0];
        let d = 0.7;
        // From sample 1 on both taps hold d; use d from the start and compare the first tap.
        for n in 1..=200 {
            assert!(nn.step(&[d], &[0.0], &[1.0], &mut uf).is_ok());
            let t = n as f64 * ts;
            let want = 1.0 - (-t / k).exp();
            assert!(
                (nn.x_f().unwrap()[0] - want).abs() < 1e-12,
                "x_f at t = {t} (k = {k}, ts = {ts})"
            );
            assert!((nn.phi_f().unwrap()[0] - s(d) * want).abs() < 1e-12);
        }
    }
}

/// Two channels of sinusoids, law (32) with Gamma = 0 (pure filter behaviour).
fn run_l(d_of_t: impl Fn(f64) -> [f64; 2], steps: usize) -> (NnCompensator, f64) {
    let b = basis(2, 2, 20, true);
    let law = LawConfig::ParamError(ParamErrorLaw {
        gamma: 0.0,
        sigma: 1.0,
        k: 0.01,
        l: 2.0,
        integrator: WeightIntegrator::Euler,
        ..ParamErrorLaw::default()
    });
    let a = DMatrix::from_element(1, 1, -1.0);
    let bu = DMatrix::from_element(1, 2, 1.0);
    let mut nn = NnCompensator::new(&b, &law, DMatrix::identity(2, 1), &a, &bu, 1e-3, 1e6).unwrap();
    let mut uf = [0.0; 2];
    let mut worst_asym = 0.0_f64;
    for n in 0..steps {
        let t = n as f64 * 1e-3;
        assert!(nn.step(&d_of_t(t), &[0.0], &[0.0], &mut uf).is_ok());
        if n % 100 == 0 {
            let l = nn.l_matrix().unwrap();
            worst_asym = worst_asym.max((l - l.transpose()).abs().max());
            let eig = l.clone().symmetric_eigenvalues();
            let min = eig.min();
            // Rounding allowance of the eigen solver and of the recursion: 64 N eps lambda_max.
            let tol = 64.0 * 5.0 * f64::EPSILON * eig.max();
            assert!(min >= -tol, "L not PSD at t = {t}: {min} (tol {tol:e})");
        }
    }
    (nn, worst_asym)
}

#[test]
fn l_symmetric_psd_and_positive_definite_under_pe() {
    let (nn, asym) = run_l(
        |t| {
            [
                2.0 * (2.0 * std::f64::consts::PI * 1.3 * t).sin(),
                1.5 * (2.0 * std::f64::consts::PI * 2.9 * t + 0.4).sin(),
            ]
        },
        8000,
    );
    assert_eq!(asym, 0.0, "L is kept exactly symmetric");
    let mon = nn.monitor();
    let min_eig = mon.min_eig_l.unwrap();
    // N = 5 (2 channels x 2 taps + bias): all directions excited.
    assert!(min_eig > 1e-6, "min eig(L) = {min_eig}");

    // Constant excitation: Phi is constant, L converges to a rank-one matrix.
    let (nn_const, _) = run_l(|_| [0.3, -0.8], 8000);
    let l = nn_const.l_matrix().unwrap();
    let eig = l.clone().symmetric_eigenvalues();
    assert!(eig.max() > 0.1, "dominant direction {}", eig.max());
    assert!(nn_const.monitor().min_eig_l.unwrap().abs() < 1e-12 * eig.max());
    println!("PE: min eig(L) = {min_eig:.3e}; constant d: eigs = {eig:?}");
}

/// Random orthogonal matrix from the QR factor of a fixed pseudo-random matrix.
fn orthogonal(n: usize, seed: u64) -> DMatrix<f64> {
    let mut state = seed;
    let m = DMatrix::from_fn(n, n, |_, _| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    });
    m.qr().q()
}

fn drive(
    nn: &mut NnCompensator,
    t_state: Option<&DMatrix<f64>>,
    steps: usize,
) -> Vec<DMatrix<f64>> {
    let mut out = Vec::new();
    let mut uf = [0.0; 2];
    for n in 0..steps {
        let t = n as f64 * 1e-3;
        let d = [(3.0 * t).sin(), 0.5 * (5.0 * t).cos()];
        let y = [0.2 * (2.0 * t).sin(), 0.1 * (4.0 * t).cos() + 0.05];
        let x = DVector::from_fn(3, |i, _| ((i + 1) as f64 * t).sin() + 0.1 * i as f64);
        let x = match t_state {
            Some(tm) => tm * x,
            None => x,
        };
        assert!(nn.step(&d, &y, x.as_slice(), &mut uf).is_ok());
        if n % 50 == 0 {
            out.push(nn.weights().clone());
        }
    }
    out
}

#[test]
fn coordinate_invariance() {
    let b = basis(2, 2, 3, false);
    let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.4, 0.0, -0.3, -2.0, 0.5, 0.1, 0.0, -3.0]);
    let bu = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.5, 1.0, -0.2, 0.7]);
    let f = DMatrix::from_row_slice(2, 2, &[1.0, 0.2, -0.1, 0.8]);

    // (18) ignores (A, B_u): a general (non-orthogonal) similarity gives identical weights.
    let emod = LawConfig::EMod(EModLaw {
        gamma: 30.0,
        sigma: 0.01,
    });
    let tsim = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 0.0, 0.5, 3.0, 1.0, 0.0, 1.0]);
    let tinv = tsim.clone().try_inverse().unwrap();
    let mut n1 = NnCompensator::new(&b, &emod, f.clone(), &a, &bu, 1e-3, 1e6).unwrap();
    let mut n2 = NnCompensator::new(
        &b,
        &emod,
        f.clone(),
        &(&tsim * &a * &tinv),
        &(&tsim * &bu),
        1e-3,
        1e6,
    )
    .unwrap();
    assert_eq!(
        drive(&mut n1, None, 2000),
        drive(&mut n2, Some(&tsim), 2000)
    );

    // (32) with x -> T x, A -> T A T^T, B_u -> T B_u, T orthogonal: same weights up to rounding.
    let pe = LawConfig::ParamError(ParamErrorLaw {
        gamma: 5.0,
        sigma: 50.0,
        k: 0.01,
        l: 10.0,
        integrator: WeightIntegrator::Euler,
        ..ParamErrorLaw::default()
    });
    let t = orthogonal(3, 7);
    assert!((&t.transpose() * &t - DMatrix::identity(3, 3)).abs().max() < 1e-14);
    let mut p1 = NnCompensator::new(&b, &pe, f.clone(), &a, &bu, 1e-3, 1e6).unwrap();
    let mut p2 = NnCompensator::new(
        &b,
        &pe,
        f.clone(),
        &(&t * &a * t.transpose()),
        &(&t * &bu),
        1e-3,
        1e6,
    )
    .unwrap();
    let w1 = drive(&mut p1, None, 3000);
    let w2 = drive(&mut p2, Some(&t), 3000);
    let scale = w1.last().unwrap().norm();
    assert!(scale > 1e-3, "weights moved: {scale}");
    let worst = w1
        .iter()
        .zip(&w2)
        .map(|(a, b)| (a - b).abs().max())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-12 * scale.max(1.0),
        "orthogonal transform changed W by {worst}"
    );

    // ... but not under a general similarity (so the check above is not vacuous).
    let mut p3 =
        NnCompensator::new(&b, &pe, f, &(&tsim * &a * &tinv), &(&tsim * &bu), 1e-3, 1e6).unwrap();
    let w3 = drive(&mut p3, Some(&tsim), 3000);
    let diff = (w3.last().unwrap() - w1.last().unwrap()).abs().max();
    assert!(diff > 1e-6 * scale, "similarity should change (32): {diff}");
}

#[test]
fn divergence_detected_and_state_kept() {
    let b = basis(2, 2, 1, false);
    for law in [
        LawConfig::EMod(EModLaw {
            gamma: 1e12,
            sigma: 0.0,
        }),
        LawConfig::ParamError(ParamErrorLaw {
            gamma: 1e12,
            ..ParamErrorLaw::default()
        }),
    ] {
        let a = DMatrix::from_element(1, 1, -1.0);
        let bu = DMatrix::from_element(1, 2, 1.0);
        let mut nn =
            NnCompensator::new(&b, &law, DMatrix::identity(2, 1), &a, &bu, 1e-3, 1e3).unwrap();
        let mut uf = [0.0; 2];
        // A tiny error keeps the first update within the bound ...
        assert!(nn.step(&[0.1, 0.2], &[1e-10], &[0.0], &mut uf).is_ok());
        let w_good = nn.weights().clone();
        assert!(w_good.norm() > 0.0 && w_good.norm() <= 1e3);
        // ... a real one blows it past the bound.
        let status = nn.step(&[0.1, 0.2], &[1.0], &[0.0], &mut uf);
        match status {
            NnStatus::Diverged {
                reason: Divergence::WeightBound { norm, bound },
            } => {
                assert!(norm > 1e3 && bound == 1e3);
            }
            other => panic!("expected WeightBound, got {other:?}"),
        }
        assert_eq!(nn.weights(), &w_good, "weights not corrupted");
        assert!(nn.weights().iter().all(|w| w.is_finite()));
        // this sample's output came from the last good W
        let want = w_good.transpose() * nn.phi();
        assert_eq!(uf.as_slice(), want.as_slice());
        assert!(close(nn.monitor().weight_norm, w_good.norm(), 1e-15));
        assert_eq!(nn.monitor().steps, 1);
    }

    // Non-finite inputs: Diverged, uf = 0, nothing changed.
    let law = LawConfig::ParamError(ParamErrorLaw::default());
    let a = DMatrix::from_element(1, 1, -1.0);
    let bu = DMatrix::from_element(1, 2, 1.0);
    let mut nn = NnCompensator::new(&b, &law, DMatrix::identity(2, 1), &a, &bu, 1e-3, 1e3).unwrap();
    let mut uf = [0.0; 2];
    for _ in 0..10 {
        assert!(nn.step(&[0.1, 0.2], &[0.3], &[0.1], &mut uf).is_ok());
    }
    let w = nn.weights().clone();
    let l = nn.l_matrix().unwrap().clone();
    for (d, y, x, sig, idx) in [
        ([f64::NAN, 0.0], [0.0], [0.0], "d", 0),
        ([0.0, f64::INFINITY], [0.0], [0.0], "d", 1),
        ([0.0, 0.0], [f64::NAN], [0.0], "y", 0),
        ([0.0, 0.0], [0.0], [f64::NEG_INFINITY], "x", 0),
    ] {
        let mut uf = [5.0; 2];
        assert_eq!(
            nn.step(&d, &y, &x, &mut uf),
            NnStatus::Diverged {
                reason: Divergence::NonFiniteInput {
                    signal: sig,
                    index: idx
                }
            }
        );
        assert_eq!(uf, [0.0, 0.0]);
        assert_eq!(nn.weights(), &w);
        assert_eq!(nn.l_matrix().unwrap(), &l);
    }
    // Wrong lengths are reported, not panicked on.
    assert!(matches!(
        nn.step(&[0.0], &[0.0], &[0.0], &mut uf),
        NnStatus::LengthMismatch {
            what: "d",
            expected: 2,
            got: 1
        }
    ));
    assert!(matches!(
        nn.step(&[0.0, 0.0], &[0.0], &[], &mut uf),
        NnStatus::LengthMismatch {
            what: "x",
            expected: 1,
            got: 0
        }
    ));
    // reset returns to the initial state
    nn.reset();
    assert!(nn.weights().iter().all(|&v| v == 0.0));
    assert!(nn.l_matrix().unwrap().iter().all(|&v| v == 0.0));
    assert_eq!(nn.monitor().steps, 0);
}

#[test]
fn constructor_rejects_bad_dimensions() {
    let b = basis(2, 2, 1, false);
    let law = LawConfig::ParamError(ParamErrorLaw::default());
    let a = DMatrix::from_element(3, 3, -1.0);
    let e = NnCompensator::new(
        &b,
        &law,
        DMatrix::identity(2, 2),
        &a,
        &DMatrix::zeros(3, 1),
        1e-3,
        1.0,
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("B_u: expected 3x2"), "{e}");
    let e = NnCompensator::new(
        &b,
        &law,
        DMatrix::identity(2, 2),
        &a,
        &DMatrix::zeros(3, 2),
        0.0,
        1.0,
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "`ts`: must be > 0, got 0");
    let mut a_nan = a.clone();
    a_nan[(1, 2)] = f64::NAN;
    let e = NnCompensator::new(
        &b,
        &law,
        DMatrix::identity(2, 2),
        &a_nan,
        &DMatrix::zeros(3, 2),
        1e-3,
        1.0,
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "A has a non-finite entry at (1, 2)");
}

#[test]
fn param_error_semi_implicit_three_steps_by_hand() {
    // Same setting as the Euler test; the weight step is backward Euler in the L W G term:
    // W+ (1 + ts gamma sigma L G) = W + ts gamma (Phi F y + sigma Q^T B_u), G = B_u^T B_u.
    let b = basis(1, 1, 1, false);
    let (ts, k, l, gamma, sigma) = (0.01, 0.02, 5.0, 2.0, 0.7);
    let law = LawConfig::ParamError(ParamErrorLaw {
        gamma,
        sigma,
        k,
        l,
        integrator: WeightIntegrator::SemiImplicit,
        matrix_filter: MatrixFilter::ExponentialEuler,
    });
    let a = [[-1.0, 0.5], [0.0, -2.0]];
    let bu = [1.0, 0.5];
    let fgain = 1.5;
    let am = DMatrix::from_row_slice(2, 2, &[a[0][0], a[0][1], a[1][0], a[1][1]]);
    let bm = DMatrix::from_column_slice(2, 1, &bu);
    let mut nn = NnCompensator::new(
        &b,
        &law,
        DMatrix::from_element(1, 1, fgain),
        &am,
        &bm,
        ts,
        1e6,
    )
    .unwrap();
    let ds = [1.0, -0.5, 2.0];
    let ys = [0.4, -0.2, 0.3];
    let xs = [[0.3, -0.2], [0.1, 0.4], [-0.2, 0.1]];
    let af = (-ts / k).exp();
    let al = (-l * ts).exp();
    let bl = (1.0 - al) / l;
    let g = bu[0] * bu[0] + bu[1] * bu[1];
    let (mut w, mut lm, mut pf) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut xf, mut q) = ([0.0_f64; 2], [0.0_f64; 2]);
    let mut uf = [0.0];
    for step in 0..3 {
        assert_eq!(
            nn.step(&[ds[step]], &[ys[step]], &xs[step], &mut uf),
            NnStatus::Ok
        );
        let phi = s(ds[step]);
        assert!(close(uf[0], w * phi, 1e-15));
        let qtb = q[0] * bu[0] + q[1] * bu[1];
        let rhs = w + ts * gamma * (phi * ys[step] * fgain + sigma * qtb);
        let w_next = rhs / (1.0 + ts * gamma * sigma * lm * g);
        let x = xs[step];
        let br = [
            (x[0] - xf[0]) / k - (a[0][0] * xf[0] + a[0][1] * xf[1]) + bu[0] * w * pf,
            (x[1] - xf[1]) / k - (a[1][0] * xf[0] + a[1][1] * xf[1]) + bu[1] * w * pf,
        ];
        q = [al * q[0] + bl * br[0] * pf, al * q[1] + bl * br[1] * pf];
        lm = al * lm + bl * pf * pf;
        xf = [
            af * xf[0] + (1.0 - af) * x[0],
            af * xf[1] + (1.0 - af) * x[1],
        ];
        pf = af * pf + (1.0 - af) * phi;
        w = w_next;
        assert!(close(nn.weights()[(0, 0)], w, 1e-14), "W at step {step}");
    }
    assert!(lm > 0.0);
}

#[test]
fn param_error_semi_implicit_is_stable_where_euler_is_not() {
    // A stiff parameter-error term: ts gamma sigma lambda(L) lambda(G) >> 2. Forward Euler
    // blows up; the semi-implicit step stays bounded and settles.
    let b = basis(1, 1, 1, false);
    let am = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
    let bm = DMatrix::from_column_slice(2, 1, &[1000.0, 300.0]);
    let run = |integrator| {
        let law = LawConfig::ParamError(ParamErrorLaw {
            gamma: 5.5,
            sigma: 1.0,
            k: 0.001,
            l: 100.0,
            integrator,
            ..ParamErrorLaw::default()
        });
        let mut nn = NnCompensator::new(
            &b,
            &law,
            DMatrix::from_element(1, 1, 1.0),
            &am,
            &bm,
            1e-3,
            1e6,
        )
        .unwrap();
        let mut uf = [0.0];
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            let d = (2.0 * std::f64::consts::PI * 3.0 * t).sin();
            let x = [0.01 * d, -0.02 * d];
            if !nn.step(&[d], &[0.001 * d], &x, &mut uf).is_ok() {
                return None;
            }
        }
        Some((nn.weights()[(0, 0)], nn.l_matrix().unwrap()[(0, 0)]))
    };
    assert_eq!(
        run(WeightIntegrator::Euler),
        None,
        "forward Euler should diverge"
    );
    let (w, l) = run(WeightIntegrator::SemiImplicit).expect("semi-implicit stays bounded");
    // The case is stiff: ts gamma sigma lambda(L) lambda(G) with lambda(G) = |B_u|^2 = 1.09e6.
    assert!(1e-3 * 5.5 * l * 1.09e6 > 2.0, "not stiff: L = {l}");
    assert!(w.is_finite() && w.abs() < 10.0, "W = {w}");
}
