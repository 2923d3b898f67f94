//! The sampled filters (24) + (28) of law (32) against a fine-step integration of the
//! continuous filters, and law (32) in other state coordinates (`set_state_map`).
//!
//! Reference: over each sample the compensator's inputs `x_k`, `Phi_k` and weights `W_k`
//! are held (the weights are frozen here, `gamma = 0`, `W = W0 ≠ 0`), and the continuous
//! ODEs `k x_f' = x - x_f`, `k Phi_f' = Phi - Phi_f`, `L' = -l L + Phi_f Phi_fᵀ`,
//! `Q' = -l Q + [(x - x_f)/k - A x_f + B_u Wᵀ Phi_f] Phi_fᵀ` are integrated with classical
//! RK4 at `h = ts / 400`. The fastest rate is `max(1/k, l, 2/k) ≤ 2000 /s`, so
//! `h λ ≤ 5e-3` and RK4's global error is at the `1e-13` level relative; the exact
//! sampling must agree to `1e-10` relative (measured: at most `1.1e-12`), while the
//! exponential-Euler sampling is off by about 1 % in `L` and 60 % in `Q` with `k = ts`
//! (measured `1.07e-2`, `6.23e-1`; asserted to the README's digits: `L` within 1 ± 0.5 %,
//! `Q` within 60 ± 5 %), and first order in `ts`.

use dss_nn::nn::{
    BasisConfig, LawConfig, MatrixFilter, NnCompensator, ParamErrorLaw, SigmoidBasis,
    WeightIntegrator,
};
use nalgebra::{DMatrix, DVector};

const TS: f64 = 1e-3;

fn basis() -> SigmoidBasis {
    let cfg = BasisConfig {
        a: 2.0,
        b: 1.5,
        c: 0.5,
        input_scale: 1.0,
        taps: 2,
        tap_spacing: 3,
        bias: true,
    };
    SigmoidBasis::new(&cfg, 2).unwrap()
}

fn system() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let a = DMatrix::from_row_slice(3, 3, &[-4.0, 1.5, 0.0, -2.0, -3.0, 0.7, 0.3, 0.0, -9.0]);
    let bu = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.5, 2.0, -0.2, 0.7]);
    // N = 2 channels x 2 taps + bias = 5
    let w0 = DMatrix::from_row_slice(
        5,
        2,
        &[0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.25, -0.1, 0.6, 0.05],
    );
    (a, bu, w0)
}

fn inputs(n: usize) -> ([f64; 2], [f64; 3]) {
    inputs_at(n as f64 * TS)
}

fn inputs_at(t: f64) -> ([f64; 2], [f64; 3]) {
    (
        [0.8 * (23.0 * t).sin(), 0.5 * (41.0 * t + 0.3).cos()],
        [
            (31.0 * t).sin(),
            0.4 * (57.0 * t).cos() + 0.2,
            -0.7 * (13.0 * t).sin(),
        ],
    )
}

/// Continuous filter state `(x_f, Phi_f, L, Q)`.
#[derive(Clone)]
struct Filters {
    xf: DVector<f64>,
    pf: DVector<f64>,
    l: DMatrix<f64>,
    q: DMatrix<f64>,
}

impl Filters {
    fn zeros(nx: usize, n: usize) -> Self {
        Self {
            xf: DVector::zeros(nx),
            pf: DVector::zeros(n),
            l: DMatrix::zeros(n, n),
            q: DMatrix::zeros(nx, n),
        }
    }
    fn axpy(&self, h: f64, d: &Filters) -> Filters {
        Filters {
            xf: &self.xf + &d.xf * h,
            pf: &self.pf + &d.pf * h,
            l: &self.l + &d.l * h,
            q: &self.q + &d.q * h,
        }
    }
}

struct Held<'a> {
    a: &'a DMatrix<f64>,
    bu: &'a DMatrix<f64>,
    w: &'a DMatrix<f64>,
    x: &'a DVector<f64>,
    phi: &'a DVector<f64>,
    k: f64,
    l: f64,
}

fn rhs(s: &Filters, h: &Held<'_>) -> Filters {
    let bracket = (h.x - &s.xf) / h.k - h.a * &s.xf + h.bu * (h.w.transpose() * &s.pf);
    Filters {
        xf: (h.x - &s.xf) / h.k,
        pf: (h.phi - &s.pf) / h.k,
        l: &s.l * (-h.l) + &s.pf * s.pf.transpose(),
        q: &s.q * (-h.l) + bracket * s.pf.transpose(),
    }
}

/// One sample `ts` of the continuous filters by RK4 with `substeps` steps.
fn rk4_sample(s: &Filters, h: &Held<'_>, ts: f64, substeps: usize) -> Filters {
    let dt = ts / substeps as f64;
    let mut s = s.clone();
    for _ in 0..substeps {
        let k1 = rhs(&s, h);
        let k2 = rhs(&s.axpy(0.5 * dt, &k1), h);
        let k3 = rhs(&s.axpy(0.5 * dt, &k2), h);
        let k4 = rhs(&s.axpy(dt, &k3), h);
        s = s
            .axpy(dt / 6.0, &k1)
            .axpy(dt / 3.0, &k2)
            .axpy(dt / 3.0, &k3)
            .axpy(dt / 6.0, &k4);
    }
    s
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max()
}

/// Worst relative gap of `L` and `Q` to the reference over the second half of `samples`
/// samples of `ts` (in the first samples `L` and `Q` are tiny and build up from zero).
fn worst_gap(ts: f64, k: f64, l: f64, filter: MatrixFilter, samples: usize) -> (f64, f64) {
    let (a, bu, w0) = system();
    let law = LawConfig::ParamError(ParamErrorLaw {
        gamma: 0.0,
        sigma: 1.0,
        k,
        l,
        integrator: WeightIntegrator::Euler,
        matrix_filter: filter,
    });
    let basis = basis();
    let mut nn =
        NnCompensator::new(&basis, &law, DMatrix::identity(2, 2), &a, &bu, ts, 1e6).unwrap();
    nn.set_weights(&w0).unwrap();
    let mut reference = Filters::zeros(3, basis.n_basis());
    let (mut gap_l, mut gap_q) = (0.0_f64, 0.0_f64);
    let mut uf = [0.0; 2];
    for n in 0..samples {
        let (d, x) = inputs_at(n as f64 * ts);
        assert!(nn.step(&d, &[0.1, -0.2], &x, &mut uf).is_ok());
        assert_eq!(nn.weights(), &w0, "gamma = 0 freezes W");
        let (xv, phi) = (DVector::from_column_slice(&x), nn.phi().clone());
        let held = Held {
            a: &a,
            bu: &bu,
            w: &w0,
            x: &xv,
            phi: &phi,
            k,
            l,
        };
        reference = rk4_sample(&reference, &held, ts, 400);
        // (24) is exact for held inputs in both variants
        let gx = (nn.x_f().unwrap() - &reference.xf).abs().max() / reference.xf.abs().max();
        assert!(gx < 1e-12, "x_f gap {gx:.2e} at sample {n}");
        if 2 * n >= samples {
            gap_l = gap_l.max(rel(nn.l_matrix().unwrap(), &reference.l));
            gap_q = gap_q.max(rel(nn.q_matrix().unwrap(), &reference.q));
        }
    }
    (gap_l, gap_q)
}

#[test]
fn exact_matrix_filters_match_a_fine_step_integration() {
    // the paper's k = ts = 1 ms, l = 100; a slower k; and l = 1/k, where the closed form of
    // I_1 degenerates to ts e^{-l ts}
    for &(k, l) in &[(1e-3, 100.0), (5e-3, 300.0), (1e-3, 1000.0)] {
        let (gl, gq) = worst_gap(TS, k, l, MatrixFilter::Exact, 60);
        println!("exact (28), k = {k}, l = {l}: worst relative gap L {gl:.2e}, Q {gq:.2e}");
        assert!(
            gl < 1e-10 && gq < 1e-10,
            "k = {k}, l = {l}: L {gl:.2e}, Q {gq:.2e}"
        );
    }
    // the exponential-Euler sampling is first order: far off with k = ts (README: "off by
    // 1 % in `L` and 60 % in `Q`", asserted to those digits)
    let (gl, gq) = worst_gap(TS, 1e-3, 100.0, MatrixFilter::ExponentialEuler, 60);
    println!("exponential Euler, k = 1e-3, l = 100: L {gl:.2e}, Q {gq:.2e}");
    assert!(
        (0.005..0.015).contains(&gl) && (0.55..0.65).contains(&gq),
        "L {gl:.2e}, Q {gq:.2e}"
    );
}

#[test]
fn exponential_euler_error_is_first_order_in_the_sample_time() {
    // The same filters (k = 4 ms, l = 50 /s) over the same 0.2 s, sampled at 1 ms and 0.5 ms:
    // the exponential-Euler gap halves, the exact sampling stays at rounding level.
    let (g1, _) = worst_gap(1e-3, 4e-3, 50.0, MatrixFilter::ExponentialEuler, 200);
    let (g2, _) = worst_gap(5e-4, 4e-3, 50.0, MatrixFilter::ExponentialEuler, 400);
    println!("exponential Euler: ts = 1 ms -> {g1:.3e}, 0.5 ms -> {g2:.3e}");
    let ratio = g1 / g2;
    assert!((1.7..2.3).contains(&ratio), "ratio {ratio}");
    let (e1, _) = worst_gap(1e-3, 4e-3, 50.0, MatrixFilter::Exact, 200);
    assert!(e1 < 1e-10, "exact: {e1:.2e}");
}

#[test]
fn state_map_is_applied_before_the_filters() {
    // Law (32) given x with the map T equals law (32) given T x directly.
    let (a, bu, _) = system();
    let t = DMatrix::from_row_slice(
        3,
        4,
        &[1.0, 0.2, 0.0, -0.3, 0.0, 0.9, 0.4, 0.1, 0.5, 0.0, 1.1, 0.2],
    );
    let law = LawConfig::ParamError(ParamErrorLaw {
        gamma: 20.0,
        sigma: 5.0,
        ..ParamErrorLaw::default()
    });
    let basis = basis();
    let f = DMatrix::identity(2, 2);
    let mut direct = NnCompensator::new(&basis, &law, f.clone(), &a, &bu, TS, 1e6).unwrap();
    let mut mapped = NnCompensator::new(&basis, &law, f, &a, &bu, TS, 1e6).unwrap();
    mapped.set_state_map(&t).unwrap();
    assert_eq!(mapped.state_map(), Some(&t));
    let (mut u1, mut u2) = ([0.0; 2], [0.0; 2]);
    for n in 0..500 {
        let (d, x3) = inputs(n);
        let x = DVector::from_column_slice(&[x3[0], x3[1], x3[2], 0.3 * x3[0] - x3[2]]);
        let tx = &t * &x;
        let y = [0.05 * x3[1], -0.02 * x3[0]];
        assert!(direct.step(&d, &y, tx.as_slice(), &mut u1).is_ok());
        assert!(mapped.step(&d, &y, x.as_slice(), &mut u2).is_ok());
        for j in 0..2 {
            assert!(
                (u1[j] - u2[j]).abs() <= 1e-13 * (1.0 + u1[j].abs()),
                "n = {n}"
            );
        }
    }
    assert!(direct.weights().norm() > 1e-3);
    // the state passed to the step must have T's column count
    assert!(
        !mapped
            .step(&[0.0, 0.0], &[0.0, 0.0], &[0.0; 3], &mut u2)
            .is_ok()
    );
    // a wrong map is refused
    assert!(mapped.set_state_map(&DMatrix::zeros(2, 4)).is_err());
}

#[test]
fn law32_in_rescaled_coordinates_is_law32_with_sigma_times_c_squared() {
    // z = c x (every state in another unit): A_z = A, B_z = c B_u. Then x_f, Q, M scale by c
    // and M^T B_u by c^2: the law with sigma in z is the law with c^2 sigma in x
    // (design::coordinates). c = 1024 keeps every scaling exact in binary floating point.
    let (a, bu, _) = system();
    let c = 1024.0;
    let basis = basis();
    let f = DMatrix::identity(2, 2);
    let law = |sigma: f64| {
        LawConfig::ParamError(ParamErrorLaw {
            gamma: 20.0,
            sigma,
            ..ParamErrorLaw::default()
        })
    };
    let mut in_z =
        NnCompensator::new(&basis, &law(0.01), f.clone(), &a, &(&bu * c), TS, 1e6).unwrap();
    in_z.set_state_map(&(DMatrix::identity(3, 3) * c)).unwrap();
    let mut in_x =
        NnCompensator::new(&basis, &law(0.01 * c * c), f.clone(), &a, &bu, TS, 1e6).unwrap();
    let mut plain = NnCompensator::new(&basis, &law(0.01), f, &a, &bu, TS, 1e6).unwrap();
    let (mut u1, mut u2, mut u3) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let mut gap_plain: f64 = 0.0;
    for n in 0..2000 {
        let (d, x) = inputs(n);
        let y = [0.05 * x[1], -0.02 * x[0]];
        assert!(in_z.step(&d, &y, &x, &mut u1).is_ok());
        assert!(in_x.step(&d, &y, &x, &mut u2).is_ok());
        assert!(plain.step(&d, &y, &x, &mut u3).is_ok());
        for j in 0..2 {
            assert!(
                (u1[j] - u2[j]).abs() <= 1e-12 * (1e-3 + u2[j].abs()),
                "n = {n}: {} vs {}",
                u1[j],
                u2[j]
            );
            gap_plain = gap_plain.max((u1[j] - u3[j]).abs());
        }
    }
    // and it is not the law in x with the same sigma
    assert!(gap_plain > 1e-3 * in_z.weights().norm(), "{gap_plain:e}");
}
