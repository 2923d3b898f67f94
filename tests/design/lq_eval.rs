//! The discrete design's own cost and the H2 norm of `d -> y` by Stein equations
//! (`design::SampledLqProblem`), for the discrete, delay-aware controller and the
//! ZOH-discretized continuous one on the same sampled design model:
//! - closed forms: a scalar LQG (golden ratio), the optimal cost `tr(S W) + tr(Kᵀ R̃ K P)` and
//!   the pulse cost `tr(Γ_dᵀ S Γ_d)` from the Riccati solutions, the completion of squares
//!   `J = tr(S W) + E[(u + K x)ᵀ R̃ (u + K x)]` for a controller that is not optimal;
//! - optimality: the discrete design's cost is not above the continuous controller's (relative
//!   rounding tolerance 1e-9), and its gains are a stationary point of the cost;
//! - the H2 norm against the energy of the pulse response;
//! - a long simulation average of the stage cost as a sanity check only;
//! - the numbers README's "A discrete, delay-aware design" quotes (printed by `dss-nn design
//!   configs/paper-discrete.toml`).

use std::path::Path;

use dss_nn::design::{
    DesignMethod, DesignWeights, DiscreteController, DiscreteLqgDesign, DssPlant, LqgDesign,
    SampledLqProblem,
};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Relative tolerance of quantities that agree up to rounding (Stein and Riccati solutions
/// with relative residuals near 1e-14, sums of a few hundred products).
const ROUNDING: f64 = 1e-9;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

fn paper_plant() -> DssPlant {
    let sc = Scenario::default();
    let b = sc.rig.blocks().unwrap();
    DssPlant::new(b.g0, b.g1, b.g2).unwrap()
}

fn discrete(plant: &DssPlant, delay: usize, ts: f64) -> DiscreteLqgDesign {
    let w = DesignWeights {
        method: DesignMethod::Discrete,
        delay_samples: delay,
        ..DesignWeights::default()
    };
    DiscreteLqgDesign::new(plant, &w, ts).unwrap()
}

/// The observer-based controller `u = -K x̂`, `x̂⁺ = Φ x̂ + Γ u + Γ_d d + L (y - C x̂)` of
/// gains `k`, `l` on the problem's model.
fn observer_controller(
    pb: &SampledLqProblem,
    k: &DMatrix<f64>,
    l: &DMatrix<f64>,
) -> DiscreteController {
    DiscreteController {
        a: &pb.phi - &pb.gamma_u * k - l * &pb.c,
        b_d: pb.gamma_d.clone(),
        b_y: l.clone(),
        c: -k,
        ts: pb.ts,
    }
}

/// `R̃ = R + Γᵀ S Γ`.
fn r_tilde(pb: &SampledLqProblem, s: &DMatrix<f64>) -> DMatrix<f64> {
    &pb.r + pb.gamma_u.transpose() * s * &pb.gamma_u
}

fn one(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

#[test]
fn scalar_lqg_cost_pulse_cost_and_h2_have_their_closed_forms() {
    // x⁺ = x + u + w + d, y = x + v, Q = R = W = V = 1: both Riccati equations are
    // s² - s - 1 = 0, s = p = φ (golden ratio), K = L = φ / (1 + φ) = 1 / φ. Then
    // J* = s W + K² (R + s) p = φ + φ³ / φ² = 2 φ = 1 + √5; the pulse cost is s = φ; the
    // pulse response of d -> y is (1 - 1/φ)^k = φ^(-2k), so ‖G_yd‖₂² = 1 / (1 - φ^-4).
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let pb = SampledLqProblem {
        phi: one(1.0),
        gamma_u: one(1.0),
        gamma_d: one(1.0),
        c: one(1.0),
        q: one(1.0),
        n: one(0.0),
        r: one(1.0),
        w: one(1.0),
        v: one(1.0),
        ts: 1.0,
    };
    let ctrl = observer_controller(&pb, &one(1.0 / phi), &one(1.0 / phi));
    let j = pb.lq_cost(&ctrl).unwrap();
    assert!(rel(j.total, 1.0 + 5f64.sqrt()) < 1e-14, "J = {}", j.total);
    assert!(rel(j.state + j.cross + j.input, j.total) < 1e-15);
    assert_eq!(j.cross, 0.0);
    let jd = pb.d_pulse_cost(&ctrl).unwrap();
    assert!(rel(jd.total, phi) < 1e-14, "pulse cost {}", jd.total);
    let h2 = pb.h2_d_to_y(&ctrl).unwrap();
    assert!(
        rel(h2, (1.0 / (1.0 - phi.powi(-4))).sqrt()) < 1e-14,
        "H2 {h2}"
    );
    // a cross weight N enters as 2 E[x u]: with N = 0.1 the cost rises by 0.2 E[x u] < 0
    let pbn = SampledLqProblem {
        n: one(0.1),
        ..pb.clone()
    };
    let jn = pbn.lq_cost(&ctrl).unwrap();
    assert!(jn.cross < 0.0 && rel(jn.total, j.total + jn.cross) < 1e-14);
    // an unstable loop is refused, not evaluated
    let bad = observer_controller(&pb, &one(-1.0), &one(1.0 / phi));
    assert!(pb.lq_cost(&bad).is_err());
}

#[test]
fn the_discrete_design_is_optimal_for_its_own_sampled_cost() {
    let plant = paper_plant();
    let cont = LqgDesign::new(&plant, &DesignWeights::default()).unwrap();
    let ts = 1e-3;
    let b = cont.discretize(ts).unwrap();
    for delay in [0, 1, 2] {
        let dd = discrete(&plant, delay, ts);
        let pb = dd.lq_problem();
        let a = dd.controller();
        let (s, k, p) = (dd.lqr_s(), dd.k(), dd.kalman_p());
        let rt = r_tilde(pb, s);
        // (a) the discrete controller: the Stein value is the Riccati closed form
        let ja = pb.lq_cost(&a).unwrap().total;
        let j_star = (s * &pb.w).trace() + (k.transpose() * &rt * k * p).trace();
        assert!(
            rel(ja, j_star) < ROUNDING,
            "delay {delay}: Stein {ja:e}, closed form {j_star:e}"
        );
        // (b) the ZOH-discretized continuous controller on the same model and delay
        let jb = pb.lq_cost(&b).unwrap().total;
        assert!(
            ja <= jb * (1.0 + ROUNDING),
            "delay {delay}: discrete {ja:e} above continuous {jb:e}"
        );
        // completion of squares for (b): J = tr(S W) + E[(u + K x)ᵀ R̃ (u + K x)], the
        // expectation from the same Stein covariance, taken through u + K x = C_k ξ + K x
        let ab = pb.loop_matrix(&b).unwrap();
        let (n, nk) = (pb.phi.nrows(), b.a.nrows());
        let mut noise = DMatrix::zeros(n + nk, n + nk);
        noise.view_mut((0, 0), (n, n)).copy_from(&pb.w);
        noise
            .view_mut((n, n), (nk, nk))
            .copy_from(&(&b.b_y * &pb.v * b.b_y.transpose()));
        let x = dss_nn::lti::dlyap(&ab, &noise).unwrap();
        let mut e = DMatrix::zeros(k.nrows(), n + nk);
        e.view_mut((0, 0), (k.nrows(), n)).copy_from(k);
        e.view_mut((0, n), (k.nrows(), nk)).copy_from(&b.c);
        let excess = (e.transpose() * &rt * &e * &x).trace();
        let jb_cs = (s * &pb.w).trace() + excess;
        assert!(
            rel(jb, jb_cs) < ROUNDING,
            "delay {delay}: Stein {jb:e}, completion of squares {jb_cs:e}"
        );
        // the pulse cost of d: tr(Γ_dᵀ S Γ_d) for (a), not lower for (b)
        let jda = pb.d_pulse_cost(&a).unwrap().total;
        let jd_star = (pb.gamma_d.transpose() * s * &pb.gamma_d).trace();
        assert!(
            rel(jda, jd_star) < ROUNDING,
            "delay {delay}: {jda:e} vs {jd_star:e}"
        );
        let jdb = pb.d_pulse_cost(&b).unwrap().total;
        assert!(
            jda <= jdb * (1.0 + ROUNDING),
            "delay {delay}: {jda:e} vs {jdb:e}"
        );
    }
}

#[test]
fn the_discrete_gains_are_a_stationary_point_of_the_cost() {
    // J(K + t ΔK, L + t ΔL) = J0 + g t + h t² / 2 + O(t³): at the optimum g = 0, so the odd
    // part |J(t) - J(-t)| / 2 is O(t³), far below the even part (J(t) + J(-t)) / 2 - J0 ~ t².
    // A non-optimal point (the continuous gains) has g ≠ 0: there the odd part dominates.
    let plant = paper_plant();
    let dd = discrete(&plant, 1, 1e-3);
    let pb = dd.lq_problem();
    let (k, l) = (dd.k().clone(), dd.l().clone());
    let wave = |i: usize, j: usize, f: f64| ((i * 31 + j * 17) as f64 * f).sin();
    let dk = DMatrix::from_fn(k.nrows(), k.ncols(), |i, j| k[(i, j)] * wave(i, j, 0.7));
    let dl = DMatrix::from_fn(l.nrows(), l.ncols(), |i, j| l[(i, j)] * wave(i, j, 1.3));
    let parts = |k: &DMatrix<f64>, l: &DMatrix<f64>, t: f64| {
        let j = |t: f64| {
            let c = observer_controller(pb, &(k + &dk * t), &(l + &dl * t));
            pb.lq_cost(&c).unwrap().total
        };
        let (jp, j0, jm) = (j(t), j(0.0), j(-t));
        ((jp - jm).abs() / 2.0, (jp + jm) / 2.0 - j0, j0)
    };
    let t = 1e-3;
    let (odd, even, j0) = parts(&k, &l, t);
    assert!(even > 0.0, "curvature {even:e}");
    assert!(odd < 1e-2 * even, "odd {odd:e}, even {even:e}, J0 {j0:e}");
    // the same test fails away from the optimum: gains 10 % off along the same direction
    let (odd, even, _) = parts(&(&k + &dk * 0.1), &(&l + &dl * 0.1), t);
    assert!(odd > 10.0 * even, "odd {odd:e}, even {even:e}");
}

#[test]
fn the_stationary_cost_does_not_see_the_feedforward_columns_the_d_channel_does() {
    // No noise reaches x1 (the states d drives through G1; B_u has no x1 rows), so the
    // predictor's x1 rows are zero and x̂1 = 0 under noise: the x1 columns of K (the
    // feedforward K_d) leave the cost unchanged, and change the d -> y channel.
    let plant = paper_plant();
    let sizes = plant.augmented().block_sizes;
    let (x1, n1) = (sizes[0], sizes[1]);
    let dd = discrete(&plant, 1, 1e-3);
    let pb = dd.lq_problem();
    let l1 = dd.l().rows(x1, n1).norm();
    assert!(l1 <= 1e-12 * dd.l().norm(), "x1 rows of L: {l1:e}");
    let mut k = dd.k().clone();
    k.columns_mut(x1, n1).scale_mut(1.5);
    let c = observer_controller(pb, &k, dd.l());
    let a = dd.controller();
    let (j0, j1) = (pb.lq_cost(&a).unwrap().total, pb.lq_cost(&c).unwrap().total);
    assert!(rel(j1, j0) < ROUNDING, "cost {j0:e} -> {j1:e}");
    let (h0, h1) = (pb.h2_d_to_y(&a).unwrap(), pb.h2_d_to_y(&c).unwrap());
    assert!(h1 > 1.1 * h0, "H2 {h0} -> {h1}");
    assert!(pb.d_pulse_cost(&c).unwrap().total > pb.d_pulse_cost(&a).unwrap().total);
}

#[test]
fn h2_norm_is_the_energy_of_the_pulse_response() {
    let plant = paper_plant();
    let cont = LqgDesign::new(&plant, &DesignWeights::default()).unwrap();
    let dd = discrete(&plant, 1, 1e-3);
    let pb = dd.lq_problem();
    for ctrl in [dd.controller(), cont.discretize(1e-3).unwrap()] {
        let g = pb.g_yd(&ctrl).unwrap();
        let rho = g
            .poles()
            .unwrap()
            .iter()
            .map(|p| p.norm())
            .fold(0.0, f64::max);
        // enough samples that rho^(2 n) is below 1e-15
        let steps = (15.0 * 10f64.ln() / (-2.0 * rho.ln())).ceil() as usize;
        assert!(steps < 100_000, "slowest pole {rho}");
        let mut x = g.b().clone();
        let mut energy = 0.0;
        for _ in 0..steps {
            energy += (g.c() * &x).norm_squared();
            x = g.a() * x;
        }
        let h2 = pb.h2_d_to_y(&ctrl).unwrap();
        assert!(
            rel(h2 * h2, energy) < ROUNDING,
            "Stein {:e}, pulse energy {energy:e}",
            h2 * h2
        );
    }
}

#[test]
fn a_long_simulation_average_agrees_with_the_stein_cost() {
    // sanity check only (the assertions above are the tests): 4e5 samples of the loop with
    // the continuous controller (not optimal, so no closed form) under the design's noise,
    // the stage cost averaged; its standard error is about 1 % here
    let plant = paper_plant();
    let cont = LqgDesign::new(&plant, &DesignWeights::default()).unwrap();
    let dd = discrete(&plant, 1, 1e-3);
    let pb = dd.lq_problem();
    let ctrl = cont.discretize(1e-3).unwrap();
    let want = pb.lq_cost(&ctrl).unwrap().total;
    let eig = pb.w.clone().symmetric_eigen();
    let w_half =
        &eig.eigenvectors * DMatrix::from_diagonal(&eig.eigenvalues.map(|v| v.max(0.0).sqrt()));
    let v_sd = pb.v[(0, 0)].sqrt();
    let (n, ny) = (pb.phi.nrows(), pb.c.nrows());
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut gauss = |m: usize| DMatrix::from_fn(m, 1, |_, _| StandardNormal.sample(&mut rng));
    let mut x = DMatrix::zeros(n, 1);
    let mut xi = DMatrix::zeros(ctrl.a.nrows(), 1);
    let (burn, steps) = (20_000, 400_000);
    let mut sum = 0.0;
    for k in 0..burn + steps {
        let u = &ctrl.c * &xi;
        if k >= burn {
            sum += (x.transpose() * &pb.q * &x
                + 2.0 * x.transpose() * &pb.n * &u
                + u.transpose() * &pb.r * &u)[(0, 0)];
        }
        let y = &pb.c * &x + gauss(ny) * v_sd;
        xi = &ctrl.a * &xi + &ctrl.b_y * y;
        x = &pb.phi * &x + &pb.gamma_u * u + &w_half * gauss(n);
    }
    let got = sum / steps as f64;
    assert!(rel(got, want) < 0.05, "simulated {got:e}, Stein {want:e}");
}

#[test]
fn the_numbers_readme_quotes() {
    // README "A discrete, delay-aware design" (printed by `dss-nn design
    // configs/paper-discrete.toml` and `configs/paper-discrete-ise.toml`): the discrete
    // design wins its own cost, its d-pulse cost and the H2 norm of d -> y, and loses the
    // quasi-static gain of d -> y that the 2-10 Hz chirp sees; lqr_r = 1e-3 brings that gain
    // to the continuous reference's (paper weights)
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let load =
        |f: &str| Setup::new(&Scenario::load(&root.join("configs").join(f)).unwrap()).unwrap();
    let dc = |pb: &SampledLqProblem, c: &DiscreteController| {
        pb.g_yd(c)
            .unwrap()
            .dc_gain()
            .unwrap()
            .singular_values()
            .max()
    };
    let setup = load("paper-discrete.toml");
    let dd = setup.discrete().unwrap();
    let pb = dd.lq_problem();
    let (a, b) = (dd.controller(), setup.design().discretize(1e-3).unwrap());
    let quoted = [
        (pb.lq_cost(&a).unwrap().total, 4.210034e-2),
        (pb.lq_cost(&b).unwrap().total, 4.269636e-2),
        (pb.d_pulse_cost(&a).unwrap().total, 9.826418e-5),
        (pb.d_pulse_cost(&b).unwrap().total, 1.266177e-4),
        (pb.h2_d_to_y(&a).unwrap(), 0.212774),
        (pb.h2_d_to_y(&b).unwrap(), 0.271617),
        (dc(pb, &a), 0.37856),
        (dc(pb, &b), 0.20710),
    ];
    for (i, (got, want)) in quoted.iter().enumerate() {
        assert!(
            rel(*got, *want) < 1e-4,
            "quantity {i}: {got:e}, README {want:e}"
        );
    }
    // the first 1 + delay samples of the pulse response of d -> y, y[1] = C Γ_d and
    // y[2] = C Φ Γ_d, are the same for both controllers (no causal control reaches y
    // earlier); the l2 optimum leaves their area (the quasi-static gain) standing
    for (k, want) in [(0, 0.0703), (1, 0.0946)] {
        let markov = |c: &DiscreteController| {
            let g = pb.g_yd(c).unwrap();
            g.c() * g.a().pow(k) * g.b()
        };
        let (ha, hb) = (markov(&a), markov(&b));
        let fixed = &pb.c * pb.phi.pow(k) * &pb.gamma_d;
        assert!((&ha - &fixed).norm() <= ROUNDING * fixed.norm(), "k = {k}");
        assert!((&hb - &fixed).norm() <= ROUNDING * fixed.norm(), "k = {k}");
        let sv = fixed.singular_values().max();
        assert!(rel(sv, want) < 1e-3, "k = {k}: {sv}");
    }
    // cheap control (lqr_r = 1e-8): the quasi-static gain stops near that area
    let mut cheap = Scenario::load(&root.join("configs/paper-discrete.toml")).unwrap();
    cheap.design.lqr_r = 1e-8;
    let cheap = Setup::new(&cheap).unwrap();
    let cd = cheap.discrete().unwrap();
    let g = dc(cd.lq_problem(), &cd.controller());
    assert!(rel(g, 0.1432) < 1e-3, "cheap quasi-static gain {g}");
    let tuned = load("paper-discrete-ise.toml");
    let td = tuned.discrete().unwrap();
    assert_eq!(tuned.scenario().design.lqr_r, 1e-3);
    let g = dc(td.lq_problem(), &td.controller());
    assert!(
        rel(g, 0.1969) < 1e-3 && g < dc(pb, &b),
        "tuned quasi-static gain {g}"
    );
}
