//! `lti::sampled` (Van Loan integrals): scalar closed forms, a 3-state system against
//! composite Simpson quadrature of the integrands (each point through nalgebra's `exp`), and
//! the small-`ts` limits stated in the module docs.

use dss_nn::lti::{sampled_cost, sampled_noise};
use nalgebra::DMatrix;

fn m1(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

#[test]
fn scalar_closed_forms() {
    let (a, b, q, r, g, qn) = (-3.0_f64, 2.0_f64, 5.0, 0.7, 1.5, 0.4);
    for ts in [1e-3, 0.1, 0.7] {
        // evaluated without cancellation: with x = a ts,
        // ∫ e^(2at) = expm1(2x) / (2a), ∫ (e^(2at) - e^(at)) = expm1(x)^2 / (2a),
        // ∫ (e^(at) - 1)^2 = f(x) / a with f(x) = expm1(2x)/2 - 2 expm1(x) + x
        // = Σ_{k>=3} (2^(k-1) - 2) x^k / k! (the series where the difference cancels)
        let x = a * ts;
        let i2 = (2.0 * x).exp_m1() / (2.0 * a);
        let i21 = x.exp_m1().powi(2) / (2.0 * a);
        let f = if x.abs() < 0.5 {
            let (mut term, mut sum) = (x * x / 2.0, 0.0); // x^k / k! at k = 2
            for k in 3..40 {
                term *= x / k as f64;
                sum += (2f64.powi(k - 1) - 2.0) * term;
            }
            sum
        } else {
            (2.0 * x).exp_m1() / 2.0 - 2.0 * x.exp_m1() + x
        };
        let want_q = q * i2;
        let want_n = q * b / a * i21;
        let want_r = r * ts + q * b * b / (a * a) * f / a;
        let (qd, n, rd) = sampled_cost(&m1(a), &m1(b), &m1(q), &m1(r), ts).unwrap();
        for (got, want, what) in [
            (qd[0], want_q, "Q_d"),
            (n[0], want_n, "N"),
            (rd[0], want_r, "R_d"),
        ] {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "ts = {ts}: {what} = {got:e}, closed form {want:e}"
            );
        }
        let qw = sampled_noise(&m1(a), &m1(g), &m1(qn), ts).unwrap();
        let want = g * g * qn * i2;
        assert!((qw[0] - want).abs() <= 1e-12 * want, "ts = {ts}: Q_w");
    }
}

/// Composite Simpson rule of a matrix-valued integrand on `[0, ts]` with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> DMatrix<f64>, ts: f64, n: usize) -> DMatrix<f64> {
    let h = ts / n as f64;
    let mut s = f(0.0) + f(ts);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += f(i as f64 * h) * w;
    }
    s * (h / 3.0)
}

#[test]
fn matrices_match_quadrature_of_the_integrands() {
    let a = DMatrix::from_row_slice(3, 3, &[-1.0, 4.0, 0.0, -4.0, -1.0, 0.5, 0.0, 0.0, -6.0]);
    let b = DMatrix::from_row_slice(3, 2, &[0.0, 1.0, 1.0, 0.0, 0.5, -2.0]);
    let c = DMatrix::from_row_slice(1, 3, &[1.0, -0.5, 2.0]);
    let q = c.transpose() * &c * 3.0;
    let r = DMatrix::from_row_slice(2, 2, &[0.2, 0.05, 0.05, 0.1]);
    let qn = DMatrix::from_row_slice(2, 2, &[1.0, 0.3, 0.3, 2.0]);
    let ts = 0.2;
    // Φ(t) = e^(At), Γ(t) = ∫_0^t e^(As) ds B from the ZOH block exponential at t
    let phi_gamma = |t: f64| {
        let mut m = DMatrix::zeros(5, 5);
        m.view_mut((0, 0), (3, 3)).copy_from(&a);
        m.view_mut((0, 3), (3, 2)).copy_from(&b);
        let e = (m * t).exp();
        (
            e.view((0, 0), (3, 3)).into_owned(),
            e.view((0, 3), (3, 2)).into_owned(),
        )
    };
    let n = 2000;
    let want_q = simpson(
        |t| {
            let (p, _) = phi_gamma(t);
            p.transpose() * &q * p
        },
        ts,
        n,
    );
    let want_n = simpson(
        |t| {
            let (p, g) = phi_gamma(t);
            p.transpose() * &q * g
        },
        ts,
        n,
    );
    let want_r = simpson(
        |t| {
            let (_, g) = phi_gamma(t);
            g.transpose() * &q * g + &r
        },
        ts,
        n,
    );
    let want_w = simpson(
        |t| {
            let (p, _) = phi_gamma(t);
            &p * &b * &qn * b.transpose() * p.transpose()
        },
        ts,
        n,
    );
    let (qd, nx, rd) = sampled_cost(&a, &b, &q, &r, ts).unwrap();
    let qw = sampled_noise(&a, &b, &qn, ts).unwrap();
    // Simpson's error at h = 1e-4 with ‖A‖ ~ 6: ~ (h ‖A‖)^4 / 180 relative, far below 1e-10
    for (got, want, what) in [
        (qd, want_q, "Q_d"),
        (nx, want_n, "N"),
        (rd, want_r, "R_d"),
        (qw, want_w, "Q_w"),
    ] {
        let err = (&got - &want).norm() / want.norm();
        assert!(err < 1e-10, "{what}: relative error {err:e}");
    }
}

#[test]
fn small_sample_time_limits() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -25.0, -2.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let q = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1.0]);
    let r = m1(0.5);
    // the neglected terms are O(ts ‖A‖) relative (‖A‖ ≈ 25 here)
    let ts = 1e-6;
    let (qd, nx, rd) = sampled_cost(&a, &b, &q, &r, ts).unwrap();
    assert!((&qd - &q * ts).norm() / (q.norm() * ts) < 1e-3);
    let n_lim = &q * &b * (ts * ts / 2.0);
    assert!((&nx - &n_lim).norm() / n_lim.norm() < 1e-3);
    assert!((rd[0] - r[0] * ts).abs() / (r[0] * ts) < 1e-6);
    let qw = sampled_noise(&a, &b, &m1(3.0), ts).unwrap();
    let w_lim = &b * 3.0 * b.transpose() * ts;
    assert!((&qw - &w_lim).norm() / w_lim.norm() < 1e-3);
}

#[test]
fn bad_arguments_are_errors() {
    let a = DMatrix::identity(2, 2);
    let b = DMatrix::zeros(2, 1);
    assert!(sampled_cost(&a, &b, &a, &m1(1.0), 0.0).is_err());
    assert!(sampled_cost(&a, &b, &m1(1.0), &m1(1.0), 0.1).is_err());
    assert!(sampled_noise(&a, &DMatrix::zeros(3, 1), &m1(1.0), 0.1).is_err());
    let mut bad = a.clone();
    bad[(0, 1)] = f64::NAN;
    assert!(sampled_noise(&bad, &b, &m1(1.0), 0.1).is_err());
}
