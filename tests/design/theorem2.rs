//! How far (12) is from Theorem 2's structural assumptions (`design::coordinates`), computed by
//! an independent route: the disturbance residual by a least-squares solve through the normal
//! equations (Cholesky of `B_uᵀ B_u`) instead of the library's SVD projector, `P` by the
//! Kronecker form of `Aᵀ P + P A = -I` (LU) instead of Bartels-Stewart, and the least-squares
//! `F` through the normal equations `(C Cᵀ) Fᵀ = C P B_u` instead of an SVD of `Cᵀ`.
//! Tolerances: `1e-9` relative (the normal equations square the condition numbers, about
//! `1e3` here). The balanced realization of the minimal part of (12) is checked against the
//! transfer function of (12) and its own Gramians.

use std::path::Path;

use dss_nn::design::{FChoice, LawCoordinates, Realization};
use dss_nn::lti::{StateSpace, TimeBase};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use nalgebra::{Complex, DMatrix};

fn setup(name: &str) -> Setup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("configs/{name}.toml"));
    Setup::new(&Scenario::load(&path).unwrap()).unwrap()
}

/// `‖B_d - B_u X‖ / ‖B_d‖` with `X` from the normal equations.
fn residual_by_normal_equations(b_d: &DMatrix<f64>, b_u: &DMatrix<f64>) -> f64 {
    let g = b_u.transpose() * b_u;
    let x = g.cholesky().unwrap().solve(&(b_u.transpose() * b_d));
    (b_d - b_u * x).norm() / b_d.norm()
}

/// `P` of `Aᵀ P + P A = -I` from `(I ⊗ Aᵀ + Aᵀ ⊗ I) vec P = -vec I`.
fn lyapunov_by_kronecker(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let i = DMatrix::<f64>::identity(n, n);
    let k = i.kronecker(&a.transpose()) + a.transpose().kronecker(&i);
    let rhs = nalgebra::DVector::from_column_slice((-&i).as_slice());
    let p = k.lu().solve(&rhs).unwrap();
    DMatrix::from_column_slice(n, n, p.as_slice())
}

fn matching_by_normal_equations(lc: &LawCoordinates) -> (f64, f64) {
    let p = lyapunov_by_kronecker(&lc.a);
    let pb = &p * &lc.b_u;
    let c = &lc.c;
    let ft = (c * c.transpose()).lu().solve(&(c * &pb)).unwrap();
    let ls = (&pb - c.transpose() * &ft).norm() / pb.norm();
    let id = (&pb - c.transpose()).norm() / pb.norm();
    (ls, id)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn residuals_of_the_matched_scenario_by_an_independent_route() {
    for name in ["matched", "paper"] {
        let s = setup(name);
        for realization in [Realization::Physical, Realization::Balanced] {
            let lc = s.closed_loop().law_coordinates(realization).unwrap();
            let r_d = lc.disturbance_residual();
            let r_d_ne = residual_by_normal_equations(&lc.b_d, &lc.b_u);
            let (_, f_ls) = lc.matching(&FChoice::LeastSquares).unwrap();
            let (_, f_id) = lc.matching(&FChoice::Identity { gain: 1.0 }).unwrap();
            let (ls_ne, id_ne) = matching_by_normal_equations(&lc);
            println!(
                "{name} {realization:?}: r_d {r_d:.6} ({r_d_ne:.6}), r_F ls {:.6} ({ls_ne:.6}), identity {:.4} ({id_ne:.4})",
                f_ls.residual, f_id.residual
            );
            assert!(rel(r_d, r_d_ne) < 1e-9, "{name} {realization:?} r_d");
            assert!(
                rel(f_ls.residual, ls_ne) < 1e-9,
                "{name} {realization:?} r_F"
            );
            assert!(
                rel(f_id.residual, id_ne) < 1e-9,
                "{name} {realization:?} r_F id"
            );
            // neither assumption holds: both residuals stay far from 0
            assert!(r_d > 0.5 && f_ls.residual > 0.5, "{name} {realization:?}");
        }
        // physical coordinates: d and u_f act on disjoint states, exactly
        let lc = s
            .closed_loop()
            .law_coordinates(Realization::Physical)
            .unwrap();
        assert!((lc.b_u.transpose() * &lc.b_d).iter().all(|&v| v == 0.0));
        assert!((lc.disturbance_residual() - 1.0).abs() < 1e-15);
    }
}

#[test]
fn balanced_realization_of_the_minimal_part_of_12() {
    for name in ["matched", "paper"] {
        let s = setup(name);
        let cl = &s.closed_loop();
        let lc = cl.law_coordinates(Realization::Balanced).unwrap();
        let (t, hsv) = (lc.t.as_ref().unwrap(), lc.hsv.as_ref().unwrap());
        let r = lc.n_states();
        assert!(r < cl.n_states(), "{name}: (12) is not minimal");
        assert_eq!(t.shape(), (r, cl.n_states()));
        // the same transfer function from [d, -u_f] to y
        let tf = |a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>| {
            StateSpace::new(
                a.clone(),
                b.clone(),
                c.clone(),
                DMatrix::zeros(c.nrows(), b.ncols()),
                TimeBase::Continuous,
            )
            .unwrap()
        };
        let cat = |bd: &DMatrix<f64>, bu: &DMatrix<f64>| {
            let mut b = DMatrix::zeros(bd.nrows(), bd.ncols() + bu.ncols());
            b.columns_mut(0, bd.ncols()).copy_from(bd);
            b.columns_mut(bd.ncols(), bu.ncols()).copy_from(bu);
            b
        };
        let full = tf(&cl.a, &cat(&cl.b_d, &cl.b_u), &cl.c);
        let bal = tf(&lc.a, &cat(&lc.b_d, &lc.b_u), &lc.c);
        let peak = hsv[0];
        for w in [0.3, 3.0, 30.0, 300.0] {
            let s1 = full.eval(Complex::new(0.0, w)).unwrap();
            let s2 = bal.eval(Complex::new(0.0, w)).unwrap();
            let gap = (s1 - s2).iter().map(|z| z.norm()).fold(0.0, f64::max);
            // the truncated HSVs are below 1e-10 sigma_1; the bound is 2 sum of them
            assert!(gap < 1e-8 * peak, "{name} at {w} rad/s: {gap:e}");
        }
        // both Gramians of the balanced realization are diag(sigma_1..sigma_r)
        let wc = dss_nn::lti::lyap(&lc.a, &(bal.b() * bal.b().transpose())).unwrap();
        let wo = dss_nn::lti::lyap(&lc.a.transpose(), &(lc.c.transpose() * &lc.c)).unwrap();
        for (i, j) in (0..r).flat_map(|i| (0..r).map(move |j| (i, j))) {
            let want = if i == j { hsv[i] } else { 0.0 };
            assert!(
                (wc[(i, j)] - want).abs() < 1e-8 * peak,
                "{name} Wc[{i},{j}]"
            );
            assert!(
                (wo[(i, j)] - want).abs() < 1e-8 * peak,
                "{name} Wo[{i},{j}]"
            );
        }
        // z = T x maps (12)'s dynamics on the subspace a zero state reaches: T A = A_z T
        // on the columns of the reachability matrix from [d, -u_f] (the dropped HSVs are
        // exactly 0: truly non-minimal states), up to rounding amplified by cond(T)^2
        // (cond(T) = 87 for matched.toml, 2.6e4 for paper.toml; measured 3e-11 and 1e-6)
        let sv = t.clone().svd(false, false).singular_values;
        let cond = sv.max() / sv.min();
        let tol = 100.0 * f64::EPSILON * cond * cond;
        assert!(
            hsv.iter().skip(r).all(|&h| h == 0.0),
            "{name}: dropped HSVs"
        );
        let b = cat(&cl.b_d, &cl.b_u);
        let mut v = b.clone();
        for _ in 0..3 {
            let lhs = t * &cl.a * &v;
            let rhs = &lc.a * (t * &v);
            let scale = lhs.amax().max(1e-300);
            let gap = (lhs - rhs).amax() / scale;
            println!("{name}: |T A v - A_z T v| / |T A v| = {gap:.2e} (tolerance {tol:.2e})");
            assert!(gap < tol, "{name}: T A != A_z T: {gap:e}");
            v = &cl.a * v;
            let vmax = v.amax();
            v /= vmax;
        }
    }
}
