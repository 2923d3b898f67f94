//! Balanced truncation (`dss_nn::lti::balred`): closed forms, Gramian identities, invariance,
//! the a-priori H∞ error bound on dense frequency grids, golden HSVs from scipy 1.14.1
//! (`tools/golden/lti_balred_golden.py` -> `tests/golden/lti_balred.json`) and error cases.

use dss_nn::lti::LtiError;
use dss_nn::lti::{HSV_ZERO_TOL, balred, hsvd, order_for_tolerance};
use dss_nn::lti::{StateSpace, TimeBase};
use dss_nn::lti::{dlyap, lyap};
use nalgebra::{Complex, DMatrix, DVector};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use serde_json::Value;

const GOLDEN: &str = include_str!("../golden/lti_balred.json");
const TS: f64 = 0.01;

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn randn(rng: &mut StdRng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| StandardNormal.sample(rng))
}

fn spectral_abscissa(a: &DMatrix<f64>) -> f64 {
    a.clone()
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.clone()
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Random stable system: continuous (`A = randn - shift I`) or discrete (scaled to spectral
/// radius `rho`).
fn random_sys(rng: &mut StdRng, n: usize, m_: usize, p: usize, time: TimeBase) -> StateSpace {
    let a0 = randn(rng, n, n);
    let a = match time {
        TimeBase::Continuous => {
            let shift = spectral_abscissa(&a0) + 0.3;
            &a0 - DMatrix::identity(n, n) * shift
        }
        TimeBase::Discrete { .. } => &a0 * (0.95 / spectral_radius(&a0)),
    };
    let b = randn(rng, n, m_);
    let c = randn(rng, p, n);
    let d = randn(rng, p, m_);
    StateSpace::new(a, b, c, d, time).unwrap()
}

fn gramians(sys: &StateSpace) -> (DMatrix<f64>, DMatrix<f64>) {
    let (a, b, c) = (sys.a(), sys.b(), sys.c());
    let bbt = b * b.transpose();
    let ctc = c.transpose() * c;
    match sys.time() {
        TimeBase::Continuous => (lyap(a, &bbt).unwrap(), lyap(&a.transpose(), &ctc).unwrap()),
        TimeBase::Discrete { .. } => (
            dlyap(a, &bbt).unwrap(),
            dlyap(&a.transpose(), &ctc).unwrap(),
        ),
    }
}

fn sigma_max(g: &DMatrix<Complex<f64>>) -> f64 {
    g.clone().singular_values().max()
}

/// max over `omega` of sigma_max(G1(jw) - G2(jw)).
fn grid_err(g1: &StateSpace, g2: &StateSpace, omega: &[f64]) -> (f64, usize) {
    let f1 = g1.freq_response(omega).unwrap();
    let f2 = g2.freq_response(omega).unwrap();
    let mut best = (0.0, 0);
    for (k, (x, y)) in f1.iter().zip(&f2).enumerate() {
        let e = sigma_max(&(x - y));
        if e > best.0 {
            best = (e, k);
        }
    }
    best
}

fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / (n - 1) as f64))
        .collect()
}

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

/// Grid maximum of the error, refined 8 times around the best point (bracket shrunk by 10 each
/// time). Still a lower estimate of the H∞ norm.
fn refined_err(g1: &StateSpace, g2: &StateSpace, grid: &[f64]) -> f64 {
    let (mut best, k) = grid_err(g1, g2, grid);
    let mut lo = grid[k.saturating_sub(1)];
    let mut hi = grid[(k + 1).min(grid.len() - 1)];
    for _ in 0..8 {
        let fine = linspace(lo, hi, 41);
        let (e, j) = grid_err(g1, g2, &fine);
        best = best.max(e);
        let w = (hi - lo) / 10.0;
        lo = (fine[j] - w).max(grid[0]);
        hi = fine[j] + w;
    }
    best
}

fn max_rel_diff(x: &DVector<f64>, y: &DVector<f64>) -> f64 {
    x.iter()
        .zip(y.iter())
        .map(|(a, b)| (a - b).abs() / b.abs())
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------------
// 1. Closed forms and Gramians of the balanced realization.
// ---------------------------------------------------------------------------------------------

#[test]
fn first_order_continuous_closed_form() {
    // G = b c / (s + a): Wc = b^2/(2a), Wo = c^2/(2a), hsv = |b c| / (2a).
    for &(a, b, c) in &[(3.0, 2.0, -1.5), (0.01, 0.3, 7.0), (250.0, -4.0, -0.02)] {
        let sys = StateSpace::new(
            m(1, 1, &[-a]),
            m(1, 1, &[b]),
            m(1, 1, &[c]),
            m(1, 1, &[0.7]),
            TimeBase::Continuous,
        )
        .unwrap();
        let hsv = hsvd(&sys).unwrap();
        let want = (b * c).abs() / (2.0 * a);
        let rel = (hsv[0] - want).abs() / want;
        assert!(
            rel <= 1e-14,
            "a = {a}: hsv {} vs {want}, rel {rel:e}",
            hsv[0]
        );
        let red = balred(&sys, 1).unwrap();
        let (wc, wo) = gramians(&red.sys);
        assert!((wc[(0, 0)] - want).abs() <= 1e-12 * want, "Wc {wc}");
        assert!((wo[(0, 0)] - want).abs() <= 1e-12 * want, "Wo {wo}");
        assert_eq!(red.sys.d()[(0, 0)], 0.7);
        assert!((red.sys.a()[(0, 0)] + a).abs() <= 1e-13 * a);
        assert_eq!(red.error_bound, 0.0);
    }
}

#[test]
fn decoupled_modes_closed_form() {
    // B = diag(b), C = diag(c), A = diag(-a): Gramians diagonal, hsv_i = |b_i c_i| / (2 a_i).
    let a = [1.0, 3.0, 10.0, 0.5, 40.0];
    let b = [1.0, 2.0, 0.5, 1.0, 3.0];
    let c = [2.0, 1.0, 3.0, 0.2, 1.5];
    let n = a.len();
    let sys = StateSpace::new(
        DMatrix::from_diagonal(&DVector::from_iterator(n, a.iter().map(|x| -x))),
        DMatrix::from_diagonal(&DVector::from_row_slice(&b)),
        DMatrix::from_diagonal(&DVector::from_row_slice(&c)),
        DMatrix::zeros(n, n),
        TimeBase::Continuous,
    )
    .unwrap();
    let mut want: Vec<f64> = (0..n).map(|i| (b[i] * c[i]).abs() / (2.0 * a[i])).collect();
    want.sort_by(|x, y| y.partial_cmp(x).unwrap());
    let want = DVector::from_vec(want);
    let hsv = hsvd(&sys).unwrap();
    let rel = max_rel_diff(&hsv, &want);
    println!("decoupled modes: hsv {hsv:?}, max rel err {rel:e}");
    assert!(rel <= 1e-13, "hsv {hsv} want {want} rel {rel:e}");
}

#[test]
fn first_order_discrete_closed_form() {
    // x+ = a x + b u, y = c x: Wc = b^2/(1-a^2), Wo = c^2/(1-a^2), hsv = |b c|/(1 - a^2).
    for &(a, b, c) in &[(0.8, 1.5, 0.7), (-0.6, 2.0, -0.1), (0.999, 0.01, 0.02)] {
        let sys = StateSpace::new(
            m(1, 1, &[a]),
            m(1, 1, &[b]),
            m(1, 1, &[c]),
            m(1, 1, &[0.0]),
            TimeBase::Discrete { ts: TS },
        )
        .unwrap();
        let hsv = hsvd(&sys).unwrap();
        let want = (b * c).abs() / (1.0 - a * a);
        let rel = (hsv[0] - want).abs() / want;
        assert!(
            rel <= 1e-12,
            "a = {a}: hsv {} vs {want}, rel {rel:e}",
            hsv[0]
        );
    }
}

/// Gramians of the order-r continuous balanced truncation are diag(hsv_1..r); for discrete
/// systems only the full-order balanced realization (r = n) has this property.
#[test]
fn balanced_realization_has_equal_diagonal_gramians() {
    let mut rng = StdRng::seed_from_u64(0xba1a);
    let mut worst: f64 = 0.0;
    for time in [TimeBase::Continuous, TimeBase::Discrete { ts: TS }] {
        let sys = random_sys(&mut rng, 7, 2, 3, time);
        let orders: &[usize] = match time {
            TimeBase::Continuous => &[7, 4, 2],
            TimeBase::Discrete { .. } => &[7],
        };
        for &r in orders {
            let red = balred(&sys, r).unwrap();
            assert_eq!(red.sys.n_states(), r);
            assert_eq!(red.sys.d(), sys.d());
            assert_eq!(red.sys.time(), time);
            let (wc, wo) = gramians(&red.sys);
            let want = DMatrix::from_diagonal(&red.hsv.rows(0, r).into_owned());
            let ec = (&wc - &want).amax() / red.hsv[0];
            let eo = (&wo - &want).amax() / red.hsv[0];
            worst = worst.max(ec).max(eo);
            assert!(ec <= 1e-10 && eo <= 1e-10, "{time} r = {r}: {ec:e} {eo:e}");
        }
    }
    println!("balanced Gramians: max |W - diag(hsv)| / hsv[0] = {worst:e}");
}

// ---------------------------------------------------------------------------------------------
// 2. Invariance and non-minimal systems.
// ---------------------------------------------------------------------------------------------

#[test]
fn hsv_invariant_under_similarity() {
    let mut rng = StdRng::seed_from_u64(11);
    let mut worst: f64 = 0.0;
    for time in [TimeBase::Continuous, TimeBase::Discrete { ts: TS }] {
        let sys = random_sys(&mut rng, 8, 2, 2, time);
        let t = DMatrix::identity(8, 8) + randn(&mut rng, 8, 8) * 0.3;
        let sys2 = sys.similarity(&t).unwrap();
        let (h1, h2) = (hsvd(&sys).unwrap(), hsvd(&sys2).unwrap());
        println!("{time}: hsv {h1:?}");
        // 1e-9 relative, plus the conditioning term 4 eps sigma_1^2 / sigma_i of an HSV as a
        // function of the Gramians (module docs, "Accuracy"; it dominates below ~1e-3 sigma_1).
        for (i, (&x, &y)) in h2.iter().zip(h1.iter()).enumerate() {
            let tol = 1e-9 * y + 4.0 * f64::EPSILON * h1[0] * h1[0] / y;
            println!(
                "  hsv[{i}] = {y:e}: rel change {:e}, |err|/tol {:.3}",
                (x - y).abs() / y,
                (x - y).abs() / tol
            );
            worst = worst.max((x - y).abs() / tol);
            assert!((x - y).abs() <= tol, "{time}: hsv[{i}] {x:e} vs {y:e}");
        }
    }
    println!("similarity invariance: max |err| / tol = {worst:.3}");
}

/// Appends a stable mode that is uncontrollable (`uncontrollable = true`) or unobservable,
/// coupled to the rest through `A`, then hides the structure by a random similarity.
fn add_hidden_mode(rng: &mut StdRng, sys: &StateSpace, uncontrollable: bool) -> StateSpace {
    let n = sys.n_states();
    let pole = match sys.time() {
        TimeBase::Continuous => -2.0,
        TimeBase::Discrete { .. } => 0.3,
    };
    let mut a = DMatrix::zeros(n + 1, n + 1);
    a.view_mut((0, 0), (n, n)).copy_from(sys.a());
    a[(n, n)] = pole;
    let mut b = DMatrix::zeros(n + 1, sys.n_inputs());
    b.rows_mut(0, n).copy_from(sys.b());
    let mut c = DMatrix::zeros(sys.n_outputs(), n + 1);
    c.columns_mut(0, n).copy_from(sys.c());
    if uncontrollable {
        // x_{n} is driven by nobody, but feeds the other states and the output.
        let col = randn(rng, n, 1);
        a.view_mut((0, n), (n, 1)).copy_from(&col);
        c.column_mut(n)
            .copy_from(&randn(rng, sys.n_outputs(), 1).column(0));
    } else {
        // x_{n} is driven by the states and the input, but nobody sees it.
        let row = randn(rng, 1, n);
        a.view_mut((n, 0), (1, n)).copy_from(&row);
        b.row_mut(n)
            .copy_from(&randn(rng, 1, sys.n_inputs()).row(0));
    }
    let big = StateSpace::new(a, b, c, sys.d().clone(), sys.time()).unwrap();
    let t = DMatrix::identity(n + 1, n + 1) + randn(rng, n + 1, n + 1) * 0.3;
    big.similarity(&t).unwrap()
}

#[test]
fn hidden_mode_adds_zero_hsv_and_truncation_removes_it() {
    let mut rng = StdRng::seed_from_u64(2024);
    for time in [TimeBase::Continuous, TimeBase::Discrete { ts: TS }] {
        for uncontrollable in [true, false] {
            let sys = random_sys(&mut rng, 6, 2, 2, time);
            let big = add_hidden_mode(&mut rng, &sys, uncontrollable);
            let h = hsvd(&sys).unwrap();
            let hb = hsvd(&big).unwrap();
            let rel = max_rel_diff(&hb.rows(0, 6).into_owned(), &h);
            let zero = hb[6] / hb[0];
            let red = balred(&big, 6).unwrap();
            let omega = logspace(-3.0, 3.0, 400);
            let omega: Vec<f64> = match time {
                TimeBase::Continuous => omega,
                TimeBase::Discrete { ts } => linspace(0.0, std::f64::consts::PI / ts, 400),
            };
            let g = sys.freq_response(&omega).unwrap();
            let gr = red.sys.freq_response(&omega).unwrap();
            let scale = g.iter().map(sigma_max).fold(0.0, f64::max);
            let err = g
                .iter()
                .zip(&gr)
                .map(|(x, y)| sigma_max(&(x - y)))
                .fold(0.0, f64::max)
                / scale;
            println!(
                "{time}, uncontrollable = {uncontrollable}: hsv rel change {rel:e}, \
                 extra hsv / hsv[0] = {zero:e}, truncated freq resp rel err {err:e}"
            );
            assert!(rel <= 1e-9, "kept HSVs changed by {rel:e}");
            assert!(zero <= 1e-15, "extra HSV {zero:e} of hsv[0] is not ~0");
            // Keeping the zero HSV is refused.
            assert!(matches!(balred(&big, 7), Err(LtiError::Dimension { .. })));
            assert!(err <= 1e-9, "truncated response differs by {err:e}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. The error bound on dense frequency grids.
// ---------------------------------------------------------------------------------------------

fn check_error_bound(time: TimeBase, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut ratios_hi: Vec<f64> = Vec::new();
    let mut ratios_lo: Vec<f64> = Vec::new();
    for n in [10, 20, 30] {
        let sys = random_sys(&mut rng, n, 2, 2, time);
        let grid: Vec<f64> = match time {
            TimeBase::Continuous => {
                let mut g = vec![0.0];
                g.extend(logspace(-4.0, 4.0, 3000));
                g
            }
            TimeBase::Discrete { ts } => linspace(0.0, std::f64::consts::PI / ts, 3000),
        };
        let hsv = hsvd(&sys).unwrap();
        // Orders whose bound is at least 1e-6 hsv[0], so that the rounding of G - G_r on the
        // grid (~1e-15 ||G||) is negligible against the 1e-9 relative slack: 1, n/4, n/2 and
        // the largest such order.
        let r_max = (1..n)
            .rev()
            .find(|&r| 2.0 * hsv.iter().skip(r).sum::<f64>() >= 1e-6 * hsv[0])
            .unwrap();
        let mut orders = vec![1, n / 4, n / 2, r_max, n - 1];
        orders.retain(|&r| r <= r_max || (r == n - 1 && hsv[r] >= 1e-6 * hsv[0]));
        orders.dedup();
        println!("{time} n = {n}: orders {orders:?}");
        for r in orders {
            let red = balred(&sys, r).unwrap();
            assert!(
                red.sys.is_stable().unwrap(),
                "{time} n = {n} r = {r}: unstable"
            );
            let bound = 2.0 * hsv.iter().skip(r).sum::<f64>();
            assert!((red.error_bound - bound).abs() <= 1e-14 * bound);
            let (coarse, _) = grid_err(&sys, &red.sys, &grid);
            let est = refined_err(&sys, &red.sys, &grid);
            assert!(est >= coarse);
            assert!(
                est <= bound * (1.0 + 1e-9),
                "{time} n = {n} r = {r}: ||G - Gr|| >= {est:e} > bound {bound:e}"
            );
            // Lower bound hsv_{r+1} <= ||G - Gr||_inf: the grid only gives a lower estimate
            // of the sup, refined around the grid maximum; checked with a 1e-3 slack.
            assert!(
                est >= hsv[r] * (1.0 - 1e-3),
                "{time} n = {n} r = {r}: estimate {est:e} < hsv[r+1] {:e}",
                hsv[r]
            );
            println!(
                "  r = {r}: est/bound {:.6}, est/hsv_(r+1) {:.4}",
                est / bound,
                est / hsv[r]
            );
            if time == TimeBase::Continuous && r == n - 1 {
                // Glover (1984): discarding only sigma_n (simple) gives exactly 2 sigma_n.
                assert!(
                    (est / bound - 1.0).abs() <= 1e-6,
                    "n = {n}: ||G - G_(n-1)|| {est:e} vs 2 hsv_n {bound:e}"
                );
            }
            ratios_hi.push(est / bound);
            ratios_lo.push(est / hsv[r]);
        }
    }
    println!(
        "{time}: max est/bound {:.4}, min est/hsv_(r+1) {:.4}",
        ratios_hi.iter().cloned().fold(0.0, f64::max),
        ratios_lo.iter().cloned().fold(f64::INFINITY, f64::min)
    );
}

#[test]
fn error_bound_continuous() {
    check_error_bound(TimeBase::Continuous, 77);
}

#[test]
fn error_bound_discrete() {
    check_error_bound(TimeBase::Discrete { ts: TS }, 78);
}

#[test]
fn order_for_tolerance_meets_its_definition() {
    let hsv = DVector::from_row_slice(&[10.0, 5.0, 1.0, 0.1, 0.01, 0.001]);
    // 2 * tails: r=5: 0.002, r=4: 0.022, r=3: 0.222, r=2: 2.222, r=1: 12.222
    assert_eq!(order_for_tolerance(&hsv, 0.0), 6);
    assert_eq!(order_for_tolerance(&hsv, 2.1e-4), 5);
    assert_eq!(order_for_tolerance(&hsv, 1.9e-4), 6);
    assert_eq!(order_for_tolerance(&hsv, 0.0223), 3);
    assert_eq!(order_for_tolerance(&hsv, 0.0221), 4);
    assert_eq!(order_for_tolerance(&hsv, 0.2223), 2);
    assert_eq!(order_for_tolerance(&hsv, 10.0), 1);
    assert_eq!(order_for_tolerance(&hsv, f64::NAN), 6);
    assert_eq!(order_for_tolerance(&hsv, -1.0), 6);
    assert_eq!(order_for_tolerance(&DVector::zeros(0), 0.1), 0);
    assert_eq!(order_for_tolerance(&DVector::zeros(3), 0.0), 1);
    // With a real system: the chosen order meets its bound, one fewer does not.
    let mut rng = StdRng::seed_from_u64(5);
    let sys = random_sys(&mut rng, 12, 2, 2, TimeBase::Continuous);
    let h = hsvd(&sys).unwrap();
    let r = order_for_tolerance(&h, 1e-2);
    let red = balred(&sys, r).unwrap();
    assert!(red.error_bound <= 1e-2 * h[0]);
    assert!(2.0 * h.iter().skip(r - 1).sum::<f64>() > 1e-2 * h[0]);
}

// ---------------------------------------------------------------------------------------------
// 4. Golden HSVs (scipy 1.14.1).
// ---------------------------------------------------------------------------------------------

fn jmat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let nc = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().unwrap())
}

#[test]
fn golden_hsv_scipy() {
    let g: Value = serde_json::from_str(GOLDEN).unwrap();
    let cases = g["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 5);
    for cs in cases {
        let time = match cs["ts"].as_f64() {
            None => TimeBase::Continuous,
            Some(ts) => TimeBase::Discrete { ts },
        };
        let sys = StateSpace::new(
            jmat(&cs["a"]),
            jmat(&cs["b"]),
            jmat(&cs["c"]),
            jmat(&cs["d"]),
            time,
        )
        .unwrap();
        let want: Vec<f64> = cs["hsv"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let hsv = hsvd(&sys).unwrap();
        assert_eq!(hsv.len(), want.len());
        // Tolerance 1e-8 sigma_i + 4 eps sigma_1^2 / sigma_i: 1e-8 relative wherever the
        // problem allows it, plus the conditioning of sigma_i as a function of the Gramians
        // (errors eps ||W|| perturb sigma_i^2 by ~eps sigma_1^2), which binds only below
        // ~1e-4 sigma_1 and which the scipy reference has as well (module docs, "Accuracy").
        let mut worst: f64 = 0.0;
        for (i, (&h, &w)) in hsv.iter().zip(&want).enumerate() {
            let rel = (h - w).abs() / w;
            println!("{} hsv[{i}] = {h:e} want {w:e} rel {rel:e}", cs["name"]);
            if w > 1e-10 * want[0] {
                let tol = 1e-8 * w + 4.0 * f64::EPSILON * want[0] * want[0] / w;
                worst = worst.max((h - w).abs() / tol);
                assert!(
                    (h - w).abs() <= tol,
                    "{}: hsv[{i}] {h:e} vs {w:e}",
                    cs["name"]
                );
            }
        }
        println!("{}: max |err| / tol = {worst:.3}", cs["name"]);
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Error cases.
// ---------------------------------------------------------------------------------------------

#[test]
fn unstable_systems_are_refused() {
    let cont = StateSpace::new(
        m(2, 2, &[-1.0, 1.0, 0.0, 0.5]),
        m(2, 1, &[1.0, 1.0]),
        m(1, 2, &[1.0, 0.0]),
        m(1, 1, &[0.0]),
        TimeBase::Continuous,
    )
    .unwrap();
    for err in [hsvd(&cont).unwrap_err(), balred(&cont, 1).unwrap_err()] {
        match &err {
            LtiError::Unstable { real_part, .. } => assert!((real_part - 0.5).abs() < 1e-12),
            e => panic!("wrong error {e:?}"),
        }
        let msg = err.to_string();
        assert!(
            msg.contains("not stable") && msg.contains("Re s < 0"),
            "{msg}"
        );
    }
    // A pole exactly at s = 0 (integrator) is not asymptotically stable either.
    let integ = StateSpace::new(
        m(1, 1, &[0.0]),
        m(1, 1, &[1.0]),
        m(1, 1, &[1.0]),
        m(1, 1, &[0.0]),
        TimeBase::Continuous,
    )
    .unwrap();
    assert!(matches!(hsvd(&integ), Err(LtiError::Unstable { .. })));
    let disc = StateSpace::new(
        m(2, 2, &[0.5, 0.0, 0.0, -1.1]),
        m(2, 1, &[1.0, 1.0]),
        m(1, 2, &[1.0, 1.0]),
        m(1, 1, &[0.0]),
        TimeBase::Discrete { ts: TS },
    )
    .unwrap();
    let err = balred(&disc, 1).unwrap_err();
    match &err {
        LtiError::Unstable { real_part, .. } => {
            assert!((real_part - 1.1f64.ln() / TS).abs() < 1e-9, "{real_part}")
        }
        e => panic!("wrong error {e:?}"),
    }
    assert!(err.to_string().contains("|z| < 1"), "{err}");
}

#[test]
fn bad_orders_are_refused() {
    let mut rng = StdRng::seed_from_u64(3);
    let sys = random_sys(&mut rng, 4, 1, 1, TimeBase::Continuous);
    for order in [0, 5, 100] {
        let err = balred(&sys, order).unwrap_err();
        match &err {
            LtiError::Dimension { what, got, .. } => {
                assert!(what.contains("order"));
                assert_eq!(got, &order.to_string());
            }
            e => panic!("wrong error {e:?}"),
        }
        let msg = err.to_string();
        assert!(
            msg.contains("balred: order") && msg.contains("1..=4"),
            "{msg}"
        );
    }
    assert!(balred(&sys, 4).is_ok());
}

#[test]
fn keeping_a_zero_hsv_is_refused() {
    // A state with B = 0 and no coupling: exactly zero Gramian row, hsv exactly 0.
    let sys = StateSpace::new(
        m(2, 2, &[-1.0, 0.0, 0.0, -2.0]),
        m(2, 1, &[1.0, 0.0]),
        m(1, 2, &[1.0, 1.0]),
        m(1, 1, &[0.0]),
        TimeBase::Continuous,
    )
    .unwrap();
    let hsv = hsvd(&sys).unwrap();
    assert!(hsv[1] <= HSV_ZERO_TOL * hsv[0], "{hsv}");
    let err = balred(&sys, 2).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, LtiError::Dimension { .. }));
    assert!(
        msg.contains("numerically zero") && msg.contains("hsv[1]") && msg.contains("at most 1"),
        "{msg}"
    );
    let red = balred(&sys, 1).unwrap();
    assert!((red.hsv[0] - 0.5).abs() < 1e-14);
}
