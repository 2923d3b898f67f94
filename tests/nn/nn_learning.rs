//! Closed-loop learning on a stable 2x2 plant whose disturbance lies in the span of the
//! basis (the matching assumption (15) holds exactly):
//!
//! `x' = A x + B_u (-u_f) + B_u w_true^T Phi(d)`, `y = C x`, `C = B_u^T P`,
//! `A^T P + P A = -I`, so `P B_u = C^T F^T` holds with `F = I`.
//!
//! The plant is discretized exactly (ZOH) for inputs held over the sample, the same hold
//! the compensator assumes (`u_f[k]` and `Phi_k` applied over `[k, k+1)`), so `W = w_true`
//! cancels the disturbance exactly.

use dss_nn::nn::{
    BasisConfig, EModLaw, LawConfig, NnCompensator, ParamErrorLaw, SigmoidBasis, TapHistory,
    WeightIntegrator,
};
use nalgebra::{DMatrix, DVector};

const TS: f64 = 1e-3;

struct Plant {
    a: DMatrix<f64>,
    bu: DMatrix<f64>,
    c: DMatrix<f64>,
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
}

fn plant() -> Plant {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            -1.0, 2.0, 0.0, 0.0, //
            -2.0, -1.0, 0.5, 0.0, //
            0.0, 0.0, -2.0, 1.0, //
            0.3, 0.0, -1.0, -3.0,
        ],
    );
    let re_max = a
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(re_max < -0.5, "A must be Hurwitz, max Re = {re_max}");
    let bu = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 0.0, 0.5, 0.2, 1.0, 0.0, 0.3]);
    // Lyapunov A^T P + P A = -I via Kronecker products (column-major vec).
    let i4 = DMatrix::<f64>::identity(4, 4);
    let kron = i4.kronecker(&a.transpose()) + a.transpose().kronecker(&i4);
    let rhs = DVector::from_column_slice((-&i4).as_slice());
    let p = DMatrix::from_column_slice(4, 4, kron.lu().solve(&rhs).unwrap().as_slice());
    let res = a.transpose() * &p + &p * &a + &i4;
    assert!(
        res.abs().max() < 1e-12,
        "Lyapunov residual {}",
        res.abs().max()
    );
    let c = bu.transpose() * &p;
    // ZOH: exp([[A, B], [0, 0]] ts) = [[Ad, Bd], [0, I]].
    let mut aug = DMatrix::zeros(6, 6);
    aug.view_mut((0, 0), (4, 4)).copy_from(&(&a * TS));
    aug.view_mut((0, 4), (4, 2)).copy_from(&(&bu * TS));
    let e = aug.exp();
    Plant {
        ad: e.view((0, 0), (4, 4)).into_owned(),
        bd: e.view((0, 4), (4, 2)).into_owned(),
        a,
        bu,
        c,
    }
}

fn basis_config() -> BasisConfig {
    BasisConfig {
        a: 2.0,
        b: 1.0,
        c: 0.5,
        input_scale: 1.0,
        taps: 2,
        tap_spacing: 25,
        bias: false,
    }
}

fn w_true() -> DMatrix<f64> {
    // N = 4 (2 channels x 2 taps) by nu = 2
    DMatrix::from_row_slice(4, 2, &[0.8, -0.5, -0.6, 0.3, 0.4, 0.9, 0.2, -0.7])
}

fn excitation(t: f64) -> [f64; 2] {
    use std::f64::consts::PI;
    [
        2.0 * (2.0 * PI * 0.7 * t).sin(),
        1.5 * (2.0 * PI * 1.1 * t + 0.5).sin(),
    ]
}

struct Run {
    /// RMS of ||y|| over consecutive 1 s windows.
    y_rms: Vec<f64>,
    /// ||W - w_true||_F at the end of each 1 s window.
    w_err: Vec<f64>,
}

fn simulate(law: Option<&LawConfig>, seconds: usize) -> Run {
    let p = plant();
    let basis = SigmoidBasis::new(&basis_config(), 2).unwrap();
    let mut hist = TapHistory::new(&basis);
    let mut phi = DVector::zeros(basis.n_basis());
    let wt = w_true();
    let mut nn = law.map(|l| {
        NnCompensator::new(&basis, l, DMatrix::identity(2, 2), &p.a, &p.bu, TS, 1e6).unwrap()
    });
    let mut x = DVector::<f64>::zeros(4);
    let mut uf = [0.0; 2];
    let spw = (1.0 / TS).round() as usize;
    let (mut y_rms, mut w_err) = (Vec::new(), Vec::new());
    let mut acc = 0.0;
    for k in 0..seconds * spw {
        let d = excitation(k as f64 * TS);
        let y = &p.c * &x;
        acc += y.norm_squared();
        hist.push(&d);
        basis.eval(&hist, &mut phi);
        if let Some(nn) = nn.as_mut() {
            let status = nn.step(&d, y.as_slice(), x.as_slice(), &mut uf);
            assert!(status.is_ok(), "{status:?} at k = {k}");
            // the compensator's basis is the one the disturbance is built from
            assert_eq!(nn.phi(), &phi);
        }
        let input = wt.transpose() * &phi - DVector::from_column_slice(&uf);
        x = &p.ad * &x + &p.bd * input;
        if (k + 1) % spw == 0 {
            y_rms.push((acc / spw as f64).sqrt());
            acc = 0.0;
            w_err.push(match nn.as_ref() {
                Some(nn) => (nn.weights() - &wt).norm(),
                None => wt.norm(),
            });
        }
    }
    Run { y_rms, w_err }
}

fn tail(v: &[f64]) -> f64 {
    v[v.len() - 5..].iter().sum::<f64>() / 5.0
}

fn report(label: &str, r: &Run) {
    println!(
        "{label}: RMS ||y|| first 1 s {:.4e}, last 5 s {:.4e}; ||W - w*||_F at 5/10/20/60 s: {:.4} {:.4} {:.4} {:.3e}",
        r.y_rms[0],
        tail(&r.y_rms),
        r.w_err[4],
        r.w_err[9],
        r.w_err[19],
        r.w_err[59]
    );
}

const SECONDS: usize = 60;

fn emod_run() -> Run {
    simulate(
        Some(&LawConfig::EMod(EModLaw {
            gamma: 20.0,
            sigma: 0.0002,
        })),
        SECONDS,
    )
}

#[test]
fn both_laws_learn_the_matched_disturbance() {
    // Same gradient gain for both; (32) adds the parameter-error term with k = 10 ts and
    // l = 1/s (a 1 s memory spanning the slow excitation, so L is well conditioned).
    let perr = LawConfig::ParamError(ParamErrorLaw {
        gamma: 20.0,
        sigma: 5.0,
        k: 0.01,
        l: 1.0,
        integrator: WeightIntegrator::Euler,
        ..ParamErrorLaw::default()
    });
    let open = simulate(None, SECONDS);
    let r18 = emod_run();
    let r32 = simulate(Some(&perr), SECONDS);
    let w_norm = w_true().norm();
    let y0 = tail(&open.y_rms);
    println!("uncompensated: RMS ||y|| last 5 s {y0:.4e}; ||w*||_F = {w_norm:.4}");
    report("law (18) gamma 20, sigma 2e-4", &r18);
    report("law (32) gamma 20, sigma 5, k 0.01, l 1", &r32);

    // Both reduce the error substantially ...
    assert!(tail(&r18.y_rms) < 0.25 * y0);
    assert!(tail(&r32.y_rms) < 1e-4 * y0);
    // ... (18) learns W slowly but steadily ...
    assert!(r18.w_err[59] < r18.w_err[19] && r18.w_err[19] < r18.w_err[4]);
    assert!(r18.w_err[59] < 0.75 * w_norm);
    // ... (32) converges to w_true, far faster.
    assert!(r32.w_err[19] < 0.1 * r18.w_err[19]);
    assert!(r32.w_err[59] < 1e-3);
}

#[test]
fn paper_filter_constants_need_sigma_scaled_with_l() {
    // With the paper's k = 1 ms and l = 100/s, L ~ Phi_f Phi_f^T / l is small and close to
    // rank one over its 10 ms memory, so the parameter-error term is ~100 times weaker than
    // with l = 1; scaling sigma with l restores fast convergence. sigma = 10 l = 1000: with
    // the exact sampling of (28) (the default since issue 19) sigma = 500 = 5 l leaves
    // ||W - w*|| at 0.10 of (18)'s after 60 s (measured 0.1045 / 1.004); the exponential-Euler
    // sampling held the bracket of (28b) at its start-of-sample value, which with k = ts
    // overstates Q (by about 60 %, tests/nn/nn_filters.rs), so the same sigma acted stronger
    // there (0.049 at sigma = 500). sigma = 1000 gives 0.040 now.
    let r18 = emod_run();
    let run = |sigma: f64| {
        simulate(
            Some(&LawConfig::ParamError(ParamErrorLaw {
                gamma: 20.0,
                sigma,
                k: 0.001,
                l: 100.0,
                integrator: WeightIntegrator::Euler,
                ..ParamErrorLaw::default()
            })),
            SECONDS,
        )
    };
    let weak = run(5.0);
    let strong = run(1000.0);
    report("law (18) gamma 20", &r18);
    report("law (32) gamma 20, sigma 5, k 1e-3, l 100", &weak);
    report("law (32) gamma 20, sigma 1000, k 1e-3, l 100", &strong);
    report(
        "law (32) paper gains (gamma 5.5, sigma 1, k 1e-3, l 100)",
        &simulate(
            Some(&LawConfig::ParamError(ParamErrorLaw::default())),
            SECONDS,
        ),
    );
    report(
        "law (18) paper gains (gamma 30, sigma 2e-4)",
        &simulate(Some(&LawConfig::EMod(EModLaw::default())), SECONDS),
    );
    // sigma = 5: barely different from (18) (measured: 1.081 vs 1.004, 8 %).
    assert!((weak.w_err[59] / r18.w_err[59] - 1.0).abs() < 0.2);
    // sigma = 1000: an order of magnitude closer to w_true than (18) after 60 s.
    assert!(strong.w_err[59] < 0.1 * r18.w_err[59]);
    assert!(tail(&strong.y_rms) < 0.05 * tail(&r18.y_rms));
}
