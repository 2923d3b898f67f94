//! Closed forms and residual identities for `lti::lyapunov` and `lti::riccati` on seeded
//! random systems (n = 2..50) and under proptest.
//!
//! Tolerances: relative residuals (formulas written out here, independent of the library's
//! own checks, which reject anything above 1e-10) ≤ 1e-12 (Lyapunov, Sylvester) and
//! ≤ 1e-11 (CARE, random systems with ‖X‖ up to ~1e8); solutions exactly symmetric;
//! `X ≥ 0` up to `-1e-12 ‖X‖`; closed loops strictly Hurwitz.

use dss_nn::lti::real_schur;
use dss_nn::lti::riccati::{care, lqe, lqr};
use dss_nn::lti::{dlyap, lyap, sylvester};
use nalgebra::{Complex, DMatrix};
use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

fn randn(rng: &mut StdRng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| StandardNormal.sample(rng))
}

/// Hurwitz by construction: symmetric part `-(M Mᵀ/n + 0.1 I)`, plus a random skew part.
fn random_stable(rng: &mut StdRng, n: usize) -> DMatrix<f64> {
    let m = randn(rng, n, n);
    let s = randn(rng, n, n);
    -(&m * m.transpose() / n as f64 + DMatrix::identity(n, n) * 0.1) + (&s - s.transpose())
}

fn random_spd(rng: &mut StdRng, n: usize, floor: f64) -> DMatrix<f64> {
    let m = randn(rng, n, n);
    &m * m.transpose() / n as f64 + DMatrix::identity(n, n) * floor
}

fn eig(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    m.complex_eigenvalues().iter().copied().collect()
}

fn max_re(m: &DMatrix<f64>) -> f64 {
    eig(m)
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn min_sym_eig(x: &DMatrix<f64>) -> f64 {
    x.clone().symmetric_eigenvalues().min()
}

fn lyap_rel_res(a: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    (a * x + x * a.transpose() + q).norm() / (2.0 * a.norm() * x.norm() + q.norm())
}

/// Relative CARE residual with `X G X` evaluated in the factored form `(X B̃)(X B̃)ᵀ`,
/// `B̃ = B L⁻ᵀ`, `R = L Lᵀ`: forming `G` explicitly limits the attainable accuracy to about
/// `ε ‖G‖ ‖X‖²`, far above the true residual when `X` is large (‖X‖ up to ~1e6 here).
fn care_rel_res(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let l = r.clone().cholesky().unwrap().l();
    let bt = l
        .solve_lower_triangular(&b.transpose())
        .unwrap()
        .transpose();
    let y = x * bt;
    let xgx = &y * y.transpose();
    (a.transpose() * x + x * a - &xgx + q).norm()
        / (q.norm() + 2.0 * a.norm() * x.norm() + xgx.norm())
}

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

#[test]
fn lti_are_double_integrator_closed_form() {
    // A = [[0,1],[0,0]], B = [0;1], Q = diag(q, 0), R = r:
    // S = [[s2 s3 / r, s2], [s2, s3]] with s2 = sqrt(q r), s3 = sqrt(2 r s2),
    // K = [sqrt(q/r), sqrt(2 sqrt(q/r))], poles w (-1 ± i)/sqrt(2), w = (q/r)^(1/4).
    let a = m(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    for &(q, r) in &[(1.0, 1.0), (100.0, 0.01), (0.3, 7.0)] {
        let d = lqr(&a, &b, &m(2, 2, &[q, 0.0, 0.0, 0.0]), &m(1, 1, &[r])).unwrap();
        let s2 = (q * r).sqrt();
        let s3 = (2.0 * r * s2).sqrt();
        let s = m(2, 2, &[s2 * s3 / r, s2, s2, s3]);
        let k = m(1, 2, &[(q / r).sqrt(), (2.0 * (q / r).sqrt()).sqrt()]);
        assert!((&d.s - &s).norm() <= 1e-13 * s.norm(), "S {} vs {s}", d.s);
        assert!((&d.k - &k).norm() <= 1e-13 * k.norm(), "K {} vs {k}", d.k);
        let w = (q / r).powf(0.25);
        let p = Complex::new(-w / 2f64.sqrt(), w / 2f64.sqrt());
        assert_eq!(d.poles.len(), 2);
        assert!((d.poles[0] - p.conj()).norm() <= 1e-12 * w);
        assert!((d.poles[1] - p).norm() <= 1e-12 * w);
    }
}

#[test]
fn lti_are_scalar_lqe_closed_form() {
    // x' = a x + w, y = x + v: 2 a p - p²/rn + qn = 0, p = rn (a + sqrt(a² + qn/rn)),
    // L = p / rn, pole a - L = -sqrt(a² + qn/rn).
    let (a, qn, rn) = (0.7, 2.0, 0.5);
    let d = lqe(
        &m(1, 1, &[a]),
        &m(1, 1, &[1.0]),
        &m(1, 1, &[1.0]),
        &m(1, 1, &[qn]),
        &m(1, 1, &[rn]),
    )
    .unwrap();
    let root = (a * a + qn / rn).sqrt();
    let p = rn * (a + root);
    assert!((d.p[(0, 0)] - p).abs() <= 1e-14 * p);
    assert!((d.l[(0, 0)] - p / rn).abs() <= 1e-14 * p / rn);
    assert!((d.poles[0].re + root).abs() <= 1e-14 * root);
}

#[test]
fn lti_are_lyap_sylvester_dlyap_random_residuals() {
    let mut rng = StdRng::seed_from_u64(0x1a2b_3c4d);
    let mut worst = [0.0f64; 3];
    for n in 2..=50 {
        let a = random_stable(&mut rng, n);
        let q = random_spd(&mut rng, n, 0.1);
        let x = lyap(&a, &q).unwrap();
        let res = lyap_rel_res(&a, &q, &x);
        worst[0] = worst[0].max(res);
        assert!(res <= 1e-12, "lyap n={n}: residual {res:e}");
        assert_eq!(x, x.transpose(), "lyap n={n}: X not symmetric");
        assert!(min_sym_eig(&x) > 0.0, "lyap n={n}: X not positive definite");
        // The transposed form Aᵀ P + P A = -Q.
        let p = lyap(&a.transpose(), &q).unwrap();
        let res_t = (a.transpose() * &p + &p * &a + &q).norm() / (2.0 * a.norm() * p.norm());
        assert!(res_t <= 1e-12, "lyap^T n={n}: residual {res_t:e}");

        let mb = 1 + n / 3;
        let b = random_stable(&mut rng, mb);
        let c = randn(&mut rng, n, mb);
        let x = sylvester(&a, &b, &c).unwrap();
        let res = (&a * &x + &x * &b - &c).norm() / ((a.norm() + b.norm()) * x.norm() + c.norm());
        worst[1] = worst[1].max(res);
        assert!(res <= 1e-12, "sylvester n={n}: residual {res:e}");

        let ad = &a / (1.05 * eig(&a).iter().map(|l| l.norm()).fold(0.0, f64::max));
        let x = dlyap(&ad, &q).unwrap();
        let res = (&ad * &x * ad.transpose() - &x + &q).norm()
            / ((ad.norm().powi(2) + 1.0) * x.norm() + q.norm());
        worst[2] = worst[2].max(res);
        assert!(res <= 1e-12, "dlyap n={n}: residual {res:e}");
        assert_eq!(x, x.transpose());
        assert!(min_sym_eig(&x) > 0.0);
    }
    eprintln!(
        "worst relative residuals n=2..50: lyap {:.2e}, sylvester {:.2e}, dlyap {:.2e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn lti_are_real_schur_random() {
    let mut rng = StdRng::seed_from_u64(7);
    for n in [1, 2, 3, 10, 50] {
        let a = randn(&mut rng, n, n);
        let (u, t) = real_schur(&a).unwrap();
        assert!((&u * &t * u.transpose() - &a).norm() <= 1e-13 * a.norm() * n as f64);
        assert!((u.transpose() * &u - DMatrix::identity(n, n)).norm() <= 1e-13 * n as f64);
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(t[(i, j)], 0.0);
            }
        }
    }
}

#[test]
fn lti_are_care_random_residuals() {
    let mut rng = StdRng::seed_from_u64(0xca4e);
    let mut worst = 0.0f64;
    let mut unstable_open_loop = 0;
    for n in 2..=50 {
        // Single-input random systems with n > 6 are often nearly uncontrollable
        // (e.g. n = 9, m = 1 here: ||X|| ~ 1e8, scipy's own relative residual 7.7e-10),
        // which tests conditioning rather than the solver: use 2..4 inputs there.
        let mi = if n <= 6 { 1 + n % 3 } else { 2 + n % 3 };
        // Spectral radius ~2, about half the eigenvalues unstable. (Unscaled randn A at
        // n ~ 40 with 2 inputs gives ||X|| ~ 1e8 and scipy's residual ~1e-8: a
        // conditioning test, not a solver test.)
        let a = randn(&mut rng, n, n) * (2.0 / (n as f64).sqrt());
        let b = randn(&mut rng, n, mi);
        let q = if n % 2 == 0 {
            random_spd(&mut rng, n, 0.01)
        } else {
            // Rank-one state weight Cᵀ C: (C, A) detectable for generic C.
            let c = randn(&mut rng, 1, n);
            c.transpose() * c
        };
        let r = random_spd(&mut rng, mi, 0.5);
        if max_re(&a) > 0.0 {
            unstable_open_loop += 1;
        }
        let d = lqr(&a, &b, &q, &r).unwrap_or_else(|e| panic!("care n={n}: {e}"));
        let res = care_rel_res(&a, &b, &q, &r, &d.s);
        worst = worst.max(res);
        assert!(res <= 1e-11, "care n={n}: residual {res:e}");
        assert_eq!(d.s, d.s.transpose(), "care n={n}: X not symmetric");
        assert!(
            min_sym_eig(&d.s) >= -1e-12 * d.s.norm(),
            "care n={n}: X not PSD"
        );
        let acl = &a - &b * &d.k;
        assert!(max_re(&acl) < 0.0, "care n={n}: closed loop not Hurwitz");
        assert!(d.poles.iter().all(|p| p.re < 0.0));
        let k = r.clone().try_inverse().unwrap() * (b.transpose() * &d.s);
        assert!((&k - &d.k).norm() <= 1e-12 * k.norm());
    }
    assert!(unstable_open_loop > 40, "test should cover unstable A");
    eprintln!("worst relative CARE residual n=2..50: {worst:.2e}");
}

#[test]
fn lti_are_stabilizable_not_controllable() {
    // Controllable unstable block (eigenvalues 1, -2) and an unreachable stable block
    // (eigenvalues -1, -3) coupled into the first block; B zero on the second block.
    let a = m(
        4,
        4,
        &[
            0.0, 1.0, 0.5, 0.0, //
            2.0, -1.0, 0.0, 1.0, //
            0.0, 0.0, -1.0, 3.0, //
            0.0, 0.0, 0.0, -3.0,
        ],
    );
    let b = m(4, 1, &[0.0, 1.0, 0.0, 0.0]);
    let q = DMatrix::identity(4, 4);
    let r = m(1, 1, &[0.5]);
    let d = lqr(&a, &b, &q, &r).unwrap();
    let res = care_rel_res(&a, &b, &q, &r, &d.s);
    assert!(res <= 1e-13, "residual {res:e}");
    assert!(min_sym_eig(&d.s) > 0.0);
    // Uncontrollable modes are invariant under feedback: -1 and -3 stay closed-loop poles.
    for want in [-1.0, -3.0] {
        assert!(
            d.poles
                .iter()
                .any(|p| (p - Complex::new(want, 0.0)).norm() <= 1e-10),
            "pole {want} missing from {:?}",
            d.poles
        );
    }
    assert!(d.poles.iter().all(|p| p.re < 0.0));
}

#[test]
fn lti_are_paper_shaped_uncontrollable_16() {
    // 16 states, 2 inputs, 6 stable states not reachable (the shape of the paper's eq. (36)).
    let mut rng = StdRng::seed_from_u64(36);
    let (nc, nu) = (10, 6);
    let n = nc + nu;
    let mut a = DMatrix::zeros(n, n);
    a.view_mut((0, 0), (nc, nc))
        .copy_from(&randn(&mut rng, nc, nc));
    a.view_mut((0, nc), (nc, nu))
        .copy_from(&randn(&mut rng, nc, nu));
    let a22 = random_stable(&mut rng, nu);
    a.view_mut((nc, nc), (nu, nu)).copy_from(&a22);
    let mut b = DMatrix::zeros(n, 2);
    b.view_mut((0, 0), (nc, 2))
        .copy_from(&randn(&mut rng, nc, 2));
    let q = DMatrix::identity(n, n);
    let r = DMatrix::identity(2, 2) * 0.25;
    let d = lqr(&a, &b, &q, &r).unwrap();
    let res = care_rel_res(&a, &b, &q, &r, &d.s);
    assert!(res <= 1e-12, "residual {res:e}");
    assert!(d.poles.iter().all(|p| p.re < 0.0));
    for l in eig(&a22) {
        assert!(
            d.poles.iter().any(|p| (p - l).norm() <= 1e-8 * l.norm()),
            "uncontrollable mode {l} not a closed-loop pole"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any stable A (negative definite symmetric part) and SPD Q: lyap succeeds with a small
    /// residual and X > 0.
    #[test]
    fn lti_are_prop_lyap(n in 1usize..7, seed in any::<u64>()) {
        let mut rng = StdRng::seed_from_u64(seed);
        let a = random_stable(&mut rng, n);
        let q = random_spd(&mut rng, n, 0.05);
        let x = lyap(&a, &q).unwrap();
        prop_assert!(lyap_rel_res(&a, &q, &x) <= 1e-13);
        prop_assert!(min_sym_eig(&x) > 0.0);
    }

    /// Arbitrary A, square well-conditioned B (controllable), Q > 0, R > 0: CARE succeeds,
    /// X > 0, closed loop Hurwitz.
    #[test]
    fn lti_are_prop_care(n in 1usize..7, scale in 0.1f64..5.0, seed in any::<u64>()) {
        let mut rng = StdRng::seed_from_u64(seed);
        let a = randn(&mut rng, n, n) * scale;
        let b = DMatrix::identity(n, n) + randn(&mut rng, n, n) * 0.2;
        let q = random_spd(&mut rng, n, 0.05);
        let r = random_spd(&mut rng, n, 0.2);
        let x = care(&a, &b, &q, &r).unwrap();
        prop_assert!(care_rel_res(&a, &b, &q, &r, &x) <= 1e-12);
        prop_assert!(min_sym_eig(&x) > 0.0);
        let g = &b * r.clone().try_inverse().unwrap() * b.transpose();
        prop_assert!(max_re(&(&a - g * &x)) < 0.0);
    }
}

/// Controller-canonical realization of `prod (s - p_i)` (entries up to ~4e12 for the 8th
/// order case): badly scaled realizations of this kind give Lyapunov and Riccati solutions
/// with condition numbers near 1e16, the hard case for a solver.
fn companion(roots: &[f64]) -> DMatrix<f64> {
    let n = roots.len();
    let mut c = vec![1.0f64];
    for r in roots {
        let mut nc = vec![0.0; c.len() + 1];
        for (i, v) in c.iter().enumerate() {
            nc[i] += v;
            nc[i + 1] -= v * r;
        }
        c = nc;
    }
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..n {
        a[(n - 1, j)] = -c[n - j];
    }
    a
}

#[test]
fn lti_are_lyap_badly_scaled_companion() {
    // Without balancing, the Schur eigenvalues of this matrix are too inaccurate for the
    // separation test (|λ + λ| vs 1e3 ε ‖A‖ ≈ 1.6) and lyap reported NoUniqueSolution.
    let a = companion(&[-1.0, -3.0, -10.0, -40.0, -100.0, -200.0, -300.0, -500.0]);
    assert!(a.amax() > 1e12);
    let n = a.nrows();
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    for q in [DMatrix::identity(n, n), &b * b.transpose()] {
        let x = lyap(&a, &q).unwrap();
        let res = lyap_rel_res(&a, &q, &x);
        assert!(res <= 1e-14, "residual {res:e}");
        assert_eq!(x, x.transpose());
        // X is positive definite (controllable pair): check via Cholesky, scale-free.
        assert!(x.clone().cholesky().is_some());
    }
    let ad = companion(&[-0.5, -0.2, 0.1, 0.3, 0.6, -0.7, 0.05, 0.9]);
    let x = dlyap(&ad, &DMatrix::identity(n, n)).unwrap();
    let res = (&ad * &x * ad.transpose() - &x + DMatrix::identity(n, n)).norm()
        / ((ad.norm().powi(2) + 1.0) * x.norm() + (n as f64).sqrt());
    assert!(res <= 1e-13, "dlyap residual {res:e}");
}
