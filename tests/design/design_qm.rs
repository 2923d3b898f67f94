//! The QM DSS design (Sec. II-B, IV-A): block realizations, augmented system (36),
//! LQR/Kalman controller (39) and closed loop (12), against the paper's transfer functions,
//! identities, and golden values from python-control (tools/golden/qm_design_golden.py).

use dss_nn::design::{ClosedLoop, DssPlant, FChoice, LqgDesign};
use dss_nn::lti::{StateSpace, TimeBase};
use dss_nn::model::QmParams;
use nalgebra::{Complex, DMatrix};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use serde_json::Value;

fn golden() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/qm_design.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("golden file")).expect("json")
}

fn cmat(v: &Value, f: usize) -> DMatrix<Complex<f64>> {
    let re = &v["re"][f];
    let im = &v["im"][f];
    let p = re.as_array().unwrap().len();
    let m = re[0].as_array().unwrap().len();
    DMatrix::from_fn(p, m, |i, j| {
        Complex::new(re[i][j].as_f64().unwrap(), im[i][j].as_f64().unwrap())
    })
}

/// Max over frequencies and entries of |a - b| / (|b| + 1e-9 max|b|).
fn max_rel_dev(a: &[DMatrix<Complex<f64>>], b: &[DMatrix<Complex<f64>>]) -> f64 {
    let scale = b
        .iter()
        .flat_map(|m| m.iter().map(|c| c.norm()))
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        for (u, v) in x.iter().zip(y.iter()) {
            worst = worst.max((u - v).norm() / (v.norm() + 1e-9 * scale));
        }
    }
    worst
}

fn omega(freq_hz: &[f64]) -> Vec<f64> {
    freq_hz
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect()
}

fn design(p: &QmParams) -> (DssPlant, LqgDesign, ClosedLoop) {
    let b = p.blocks().unwrap();
    let plant = DssPlant::new(b.g0, b.g1, b.g2).unwrap();
    let d = LqgDesign::new(&plant, &Default::default()).unwrap();
    let cl = ClosedLoop::new(&d).unwrap();
    (plant, d, cl)
}

#[test]
fn qm_blocks_match_paper_transfer_functions() {
    let p = QmParams::default();
    let b = p.blocks().unwrap();
    assert_eq!(
        (b.g0.n_states(), b.g1.n_states(), b.g2.n_states()),
        (10, 4, 2)
    );
    for &s in &[
        Complex::new(0.0, 1.0),
        Complex::new(0.0, 20.0),
        Complex::new(-3.0, 60.0),
        Complex::new(0.5, 200.0),
        Complex::new(0.0, 600.0),
    ] {
        let [g0, g1, g2] = p.transfer_matrices(s);
        for (name, sys, want) in [("G0", &b.g0, g0), ("G1", &b.g1, g1), ("G2", &b.g2, g2)] {
            let got = sys.eval(s).unwrap();
            let scale = want.iter().map(|c| c.norm()).fold(0.0, f64::max);
            for (x, y) in got.iter().zip(want.iter()) {
                assert!(
                    (x - y).norm() <= 1e-10 * scale,
                    "{name} at s = {s}: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn qm_design_matches_python_control_golden() {
    let g = golden();
    let freq: Vec<f64> = g["freq_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let w = omega(&freq);
    let (plant, d, cl) = design(&QmParams::default());
    assert_eq!(d.augmented().n_states(), 16);
    assert_eq!(cl.n_states(), 32);
    let systems: Vec<(&str, StateSpace)> = vec![
        ("K_y", d.k_y()),
        ("K_d", d.k_d()),
        ("G1", plant.g1().clone()),
        ("Gu", plant.gu().unwrap()),
        ("G0", plant.g0().clone()),
        ("G2", plant.g2().clone()),
        ("GCL_d", cl.g_yd()),
        ("GCL_uf", cl.g_y_neg_uf()),
    ];
    for (name, sys) in systems {
        let got = sys.freq_response(&w).unwrap();
        let want: Vec<_> = (0..freq.len())
            .map(|f| cmat(&g["systems"][name], f))
            .collect();
        let dev = max_rel_dev(&got, &want);
        assert!(dev <= 1e-6, "{name}: max relative deviation {dev:e} > 1e-6");
    }
}

fn poles_of(v: &Value) -> Vec<Complex<f64>> {
    let re = v["re"].as_array().unwrap();
    let im = v["im"].as_array().unwrap();
    re.iter()
        .zip(im)
        .map(|(r, i)| Complex::new(r.as_f64().unwrap(), i.as_f64().unwrap()))
        .collect()
}

/// Every pole of `a` has a partner in `b` within `tol` relative (a greedy one-to-one match).
pub(crate) fn same_poles(a: &[Complex<f64>], b: &[Complex<f64>], tol: f64) -> Result<(), String> {
    if a.len() != b.len() {
        return Err(format!("{} vs {} poles", a.len(), b.len()));
    }
    let mut used = vec![false; b.len()];
    for p in a {
        let (k, dist) = b
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .map(|(i, q)| (i, (p - q).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        if dist > tol * p.norm().max(1.0) {
            return Err(format!(
                "pole {p} has no partner (closest at distance {dist:e})"
            ));
        }
        used[k] = true;
    }
    Ok(())
}

#[test]
fn qm_poles_match_golden_and_separation_principle() {
    let g = golden();
    let (_, d, cl) = design(&QmParams::default());
    same_poles(cl.poles(), &poles_of(&g["poles"]["closed_loop"]), 1e-6).unwrap();
    same_poles(d.lqr_poles(), &poles_of(&g["poles"]["lqr"]), 1e-6).unwrap();
    same_poles(d.kalman_poles(), &poles_of(&g["poles"]["kalman"]), 1e-6).unwrap();
    // Separation: eig(A) of (12) = eig(Abar - Bbar_u K) ∪ eig(Abar - L Cbar).
    let union: Vec<_> = d
        .lqr_poles()
        .iter()
        .chain(d.kalman_poles())
        .copied()
        .collect();
    same_poles(cl.poles(), &union, 1e-7).unwrap();
}

#[test]
fn qm_high_frequency_gain_of_closed_loop() {
    let (_, _, cl) = design(&QmParams::default());
    let cb = &cl.c * &cl.b_u;
    let want = DMatrix::identity(2, 2) * 43.6;
    assert!((cb - want).norm() <= 1e-12 * 43.6);
}

fn random_similarity(sys: &StateSpace, rng: &mut StdRng) -> StateSpace {
    let n = sys.n_states();
    // Well-conditioned random T = I + 0.3 * random.
    let t =
        DMatrix::identity(n, n) + DMatrix::from_fn(n, n, |_, _| 0.3 * (rng.random::<f64>() - 0.5));
    sys.similarity(&t).unwrap()
}

#[test]
fn qm_controller_responses_are_realization_independent() {
    let p = QmParams::default();
    let b = p.blocks().unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    let plant2 = DssPlant::new(
        random_similarity(&b.g0, &mut rng),
        random_similarity(&b.g1, &mut rng),
        random_similarity(&b.g2, &mut rng),
    )
    .unwrap();
    let d2 = LqgDesign::new(&plant2, &Default::default()).unwrap();
    let (_, d1, _) = design(&p);
    assert!(
        (d1.k() - d2.k()).norm() > 1e-3 * d1.k().norm(),
        "gains should change"
    );
    let w = omega(&[0.1, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0]);
    for (a, c) in [(d1.k_y(), d2.k_y()), (d1.k_d(), d2.k_d())] {
        let dev = max_rel_dev(&a.freq_response(&w).unwrap(), &c.freq_response(&w).unwrap());
        assert!(dev <= 1e-8, "realization dependence {dev:e}");
    }
}

#[test]
fn matching_f_residuals_are_reported() {
    let (_, _, cl) = design(&QmParams::default());
    let p = cl.lyapunov_p(None).unwrap();
    // P solves Aᵀ P + P A = -I.
    let res = (cl.a.transpose() * &p + &p * &cl.a + DMatrix::identity(32, 32)).norm();
    assert!(
        res <= 1e-9 * (2.0 * cl.a.norm() * p.norm()),
        "Lyapunov residual {res:e}"
    );
    let ls = cl.matching_f(&p, &FChoice::LeastSquares).unwrap();
    let id = cl.matching_f(&p, &FChoice::Identity { gain: 1.0 }).unwrap();
    // Least squares is the best F in the Frobenius sense, so no worse than the identity.
    assert!(ls.residual <= id.residual + 1e-12);
    assert!(ls.residual > 0.0 && ls.residual <= 1.0);
    assert_eq!(id.f, DMatrix::identity(2, 2));
    // Explicit of the wrong shape is an error naming F.
    let bad = cl.matching_f(
        &p,
        &FChoice::Explicit {
            rows: vec![vec![1.0]],
        },
    );
    assert!(bad.unwrap_err().to_string().contains("F"));
    let _ = TimeBase::Continuous;
}

#[test]
fn msd_design_from_transfer_functions_matches_golden() {
    use dss_nn::lti::TransferFunction;
    let g = golden();
    let m = &g["msd"];
    let tf = |name: &str| {
        let e = &m["transfer_functions"][name];
        let v = |k: &str| -> Vec<f64> {
            e[k].as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let t = TransferFunction::new(&v("num"), &v("den"), TimeBase::Continuous).unwrap();
        StateSpace::from_tf_matrix(&[vec![t]]).unwrap()
    };
    let plant = DssPlant::new(tf("G0"), tf("G1"), tf("G2")).unwrap();
    let aug = plant.augmented();
    assert_eq!(aug.block_sizes, [3, 2, 1]);
    let d = LqgDesign::new(&plant, &Default::default()).unwrap();
    let cl = ClosedLoop::new(&d).unwrap();
    let freq: Vec<f64> = m["freq_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let w = omega(&freq);
    for (name, sys) in [
        ("K_y", d.k_y()),
        ("K_d", d.k_d()),
        ("Gu", plant.gu().unwrap()),
        ("GCL_d", cl.g_yd()),
        ("GCL_uf", cl.g_y_neg_uf()),
    ] {
        let got = sys.freq_response(&w).unwrap();
        let want: Vec<_> = (0..freq.len())
            .map(|f| cmat(&m["systems"][name], f))
            .collect();
        let dev = max_rel_dev(&got, &want);
        assert!(dev <= 1e-6, "msd {name}: max relative deviation {dev:e}");
    }
    same_poles(cl.poles(), &poles_of(&m["poles"]["closed_loop"]), 1e-6).unwrap();
}
