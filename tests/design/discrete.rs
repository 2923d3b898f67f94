//! The discrete, delay-aware LQG design (`[design] method = "discrete"`,
//! `design::DiscreteLqgDesign`) against independent constructions: the closed loop's poles
//! against the feedback interconnection of the ZOH plant, a shift-register delay and the
//! controller built here from `lti` blocks; the separation principle; the delay buffer against
//! a direct simulation of the delayed input; the gains against the continuous design as
//! `ts -> 0` (first order); the scenario path.

use std::path::Path;

use dss_nn::design::{
    ClosedLoop, DesignMethod, DesignWeights, DiscreteLqgDesign, DssPlant, LqgDesign,
};
use dss_nn::lti::Discretization;
use dss_nn::lti::FeedbackSign;
use dss_nn::lti::{StateSpace, TimeBase};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use nalgebra::{Complex, DMatrix};

fn paper_plant() -> DssPlant {
    let sc = Scenario::default();
    let b = sc.rig.blocks().unwrap();
    DssPlant::new(b.g0, b.g1, b.g2).unwrap()
}

fn weights(delay: usize) -> DesignWeights {
    DesignWeights {
        method: DesignMethod::Discrete,
        delay_samples: delay,
        ..DesignWeights::default()
    }
}

fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

/// Largest distance from each pole of `a` to its nearest pole of `b` (a matching that
/// tolerates the order of nearly equal poles).
fn pole_distance(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .map(|p| {
            b.iter()
                .map(|q| (p - q).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// Largest backward error of the poles `p` as eigenvalues of `m`: `σ_min(m - p I) / ‖m‖`.
/// Unlike the distance between computed poles, it is well conditioned for repeated or
/// defective eigenvalues (the delay's poles near `z = 0`), where eigenvalues themselves move
/// by `eps^(1/k)`.
fn backward_error(m: &DMatrix<f64>, poles: &[Complex<f64>]) -> f64 {
    let n = m.nrows();
    let mc = m.map(|v| Complex::new(v, 0.0));
    poles
        .iter()
        .map(|p| {
            let shifted = &mc - DMatrix::<Complex<f64>>::identity(n, n) * *p;
            shifted.singular_values().min() / m.norm()
        })
        .fold(0.0, f64::max)
}

/// `n` samples of delay on `nu` channels as a discrete shift register.
fn delay_block(nu: usize, n: usize, ts: f64) -> StateSpace {
    let m = n * nu;
    let mut a = DMatrix::zeros(m, m);
    for i in 1..n {
        for j in 0..nu {
            a[(i * nu + j, (i - 1) * nu + j)] = 1.0;
        }
    }
    let mut b = DMatrix::zeros(m, nu);
    let mut c = DMatrix::zeros(nu, m);
    for j in 0..nu {
        b[(j, j)] = 1.0;
        c[(j, (n - 1) * nu + j)] = 1.0;
    }
    StateSpace::new(a, b, c, DMatrix::zeros(nu, nu), TimeBase::Discrete { ts }).unwrap()
}

#[test]
fn closed_loop_poles_match_an_independent_interconnection() {
    let plant = paper_plant();
    let aug = plant.augmented();
    let ts = 1e-3;
    for delay in [0, 1, 2] {
        let dd = DiscreteLqgDesign::new(&plant, &weights(delay), ts).unwrap();
        let cl = dd.closed_loop().unwrap();
        assert_eq!(cl.time_base, TimeBase::Discrete { ts });
        // u -> y of (36), ZOH at ts, behind `delay` samples of shift register
        let p = StateSpace::new(
            aug.a.clone(),
            aug.b_u.clone(),
            aug.c.clone(),
            DMatrix::zeros(aug.n_outputs(), aug.n_inputs()),
            TimeBase::Continuous,
        )
        .unwrap()
        .c2d(ts, Discretization::Zoh)
        .unwrap();
        let p = if delay == 0 {
            p
        } else {
            delay_block(aug.n_inputs(), delay, ts).series(&p).unwrap()
        };
        // the controller's y -> u part, u = K_y y
        let ctrl = dd.controller();
        let ky = StateSpace::new(
            ctrl.a.clone(),
            ctrl.b_y.clone(),
            ctrl.c.clone(),
            DMatrix::zeros(ctrl.c.nrows(), ctrl.b_y.ncols()),
            TimeBase::Discrete { ts },
        )
        .unwrap();
        let loop_ = p.feedback(&ky, FeedbackSign::Positive).unwrap();
        let want = sorted(loop_.poles().unwrap());
        let got = sorted(cl.poles().to_vec());
        assert_eq!(got.len(), want.len(), "delay {delay}");
        // each loop's poles are eigenvalues of the other's state matrix to rounding
        let e1 = backward_error(loop_.a(), &got);
        let e2 = backward_error(&cl.a, &want);
        assert!(
            e1 < 1e-12 && e2 < 1e-12,
            "delay {delay}: backward errors {e1:e}, {e2:e}"
        );
        // without delay states the poles are simple and agree directly; the delay's poles
        // near z = 0 form defective blocks, which move by eps^(1/k) and are checked by the
        // backward error only
        if delay == 0 {
            let dist = pole_distance(&got, &want);
            assert!(dist < 1e-9, "pole distance {dist:e}");
        }
        assert!(got.iter().all(|p| p.norm() < 1.0));
        // separation principle: LQR poles and Kalman poles
        let mut sep = dd.lqr_poles().to_vec();
        sep.extend_from_slice(dd.kalman_poles());
        let e3 = backward_error(&cl.a, &sep);
        assert!(
            e3 < 1e-12,
            "delay {delay}: separation, backward error {e3:e}"
        );
        // the delay adds nu * delay states to each half of (12)
        assert_eq!(cl.n_states(), 2 * (aug.n_states() + delay * aug.n_inputs()));
    }
}

#[test]
fn the_delay_buffer_applies_u_delay_samples_late() {
    let plant = paper_plant();
    let aug = plant.augmented();
    let (n, nu, nd) = (aug.n_states(), aug.n_inputs(), aug.n_excitations());
    let ts = 1e-3;
    let delay = 3;
    let dd = DiscreteLqgDesign::new(&plant, &weights(delay), ts).unwrap();
    // the plant alone, ZOH of (36) with inputs [u; d], stepped with u[k - delay]
    let mut b = DMatrix::zeros(n, nu + nd);
    b.view_mut((0, 0), (n, nu)).copy_from(&aug.b_u);
    b.view_mut((0, nu), (n, nd)).copy_from(&aug.b_d);
    let (phi, gamma) = dss_nn::lti::zoh_matrices(&aug.a, &b, ts).unwrap();
    let u = |k: usize| DMatrix::from_fn(nu, 1, |i, _| ((k * (i + 2)) as f64 * 0.37).sin());
    let d = |k: usize| DMatrix::from_fn(nd, 1, |i, _| 1e-3 * ((k + i) as f64 * 0.11).cos());
    let mut xp = DMatrix::zeros(n, 1);
    let mut xa = DMatrix::zeros(dd.phi().nrows(), 1);
    let mut worst: f64 = 0.0;
    for k in 0..200 {
        let ud = if k >= delay {
            u(k - delay)
        } else {
            DMatrix::zeros(nu, 1)
        };
        let mut v = DMatrix::zeros(nu + nd, 1);
        v.view_mut((0, 0), (nu, 1)).copy_from(&ud);
        v.view_mut((nu, 0), (nd, 1)).copy_from(&d(k));
        xp = &phi * &xp + &gamma * v;
        xa = dd.phi() * &xa + dd.gamma_u() * u(k) + dd.gamma_d() * d(k);
        let y_ref = &aug.c * &xp;
        let y = dd.c() * &xa;
        worst = worst.max((y - &y_ref).norm() / y_ref.norm().max(1e-300));
    }
    assert!(worst < 1e-12, "relative output difference {worst:e}");
}

#[test]
fn gains_tend_to_the_continuous_design_at_first_order() {
    let plant = paper_plant();
    let cont = LqgDesign::new(&plant, &DesignWeights::default()).unwrap();
    let err = |ts: f64| {
        let dd = DiscreteLqgDesign::new(&plant, &weights(0), ts).unwrap();
        let k = (dd.k() - cont.k()).norm() / cont.k().norm();
        // the predictor gain L_d ~ ts L of the continuous filter
        let l = (dd.l() / ts - cont.l()).norm() / cont.l().norm();
        (k, l)
    };
    let (k1, l1) = err(1e-4);
    let (k2, l2) = err(1e-5);
    assert!(k2 < 1e-2 && l2 < 1e-2, "ts = 1e-5: K {k2:e}, L {l2:e}");
    // first order: ten times smaller ts, about ten times smaller error
    for (name, a, b) in [("K", k1, k2), ("L", l1, l2)] {
        let ratio = a / b;
        assert!((5.0..20.0).contains(&ratio), "{name}: error ratio {ratio}");
    }
}

#[test]
fn the_discrete_scenario_runs_through_setup_and_the_continuous_one_is_unchanged() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sc = Scenario::load(&root.join("configs/paper-discrete.toml")).unwrap();
    assert_eq!(sc.design.method, DesignMethod::Discrete);
    let setup = Setup::new(&sc).unwrap();
    let dd = setup.discrete().unwrap();
    assert_eq!(dd.delay_samples(), 1);
    assert_eq!(
        setup.closed_loop().time_base,
        TimeBase::Discrete { ts: 1e-3 }
    );
    assert_eq!(setup.discrete_controller(), &dd.controller());
    // the state sources have the discrete loop's dimensions
    assert_eq!(setup.observer().n_states(), setup.closed_loop().n_states());
    assert_eq!(
        setup.design_model().n_states() + setup.discrete_controller().a.nrows(),
        setup.closed_loop().n_states()
    );
    // the paper scenario keeps the continuous design
    let paper = Setup::new(&Scenario::load(&root.join("configs/paper.toml")).unwrap()).unwrap();
    assert!(paper.discrete().is_none());
    assert_eq!(paper.closed_loop().time_base, TimeBase::Continuous);
    let cl = ClosedLoop::new(paper.design()).unwrap();
    assert_eq!(cl.a, paper.closed_loop().a);
}

#[test]
fn a_delay_without_the_discrete_method_is_refused_naming_the_key() {
    let text = "[design]\ndelay_samples = 2\n";
    let e = Scenario::from_toml_str(text, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`design.delay_samples`"), "{e}");
    assert!(e.contains("method = \"discrete\""), "{e}");
    let text = "[design]\nmethod = \"discrete\"\ndelay_samples = 51\n";
    let e = Scenario::from_toml_str(text, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`design.delay_samples`: must be <= 50"), "{e}");
    let text = "[design]\nmethod = \"sampled\"\n";
    let e = Scenario::from_toml_str(text, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("continuous") && e.contains("discrete"), "{e}");
}
