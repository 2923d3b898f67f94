//! Closed forms and identities for the LTI state-space core: c2d of first-order and double
//! integrator systems, Tustin of 1/(s+a), lightly damped resonance, interconnections checked
//! through frequency responses, similarity/balance invariance, minreal, TF realization.

use dss_nn::lti::FeedbackSign;
use dss_nn::lti::{Discretization, zoh_matrices};
use dss_nn::lti::{Poly, TransferFunction};
use dss_nn::lti::{StateSpace, TimeBase};
use nalgebra::{Complex, DMatrix};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

const C: TimeBase = TimeBase::Continuous;

fn c(re: f64, im: f64) -> Complex<f64> {
    Complex::new(re, im)
}

fn dm(r: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, cols, v)
}

fn rel_c(x: &DMatrix<Complex<f64>>, y: &DMatrix<Complex<f64>>) -> f64 {
    assert_eq!(x.shape(), y.shape());
    let scale = y.iter().map(|z| z.norm()).fold(f64::MIN_POSITIVE, f64::max);
    x.iter()
        .zip(y.iter())
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max)
        / scale
}

fn random_stable(rng: &mut StdRng, n: usize, m: usize, p: usize) -> StateSpace {
    let mut draw =
        |r: usize, k: usize| DMatrix::<f64>::from_fn(r, k, |_, _| rng.random_range(-1.0..1.0));
    let a0 = draw(n, n);
    // Gershgorin shift: every eigenvalue has real part <= -0.5.
    let shift = (0..n)
        .map(|i| a0.row(i).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
        + 0.5;
    let a = a0 - DMatrix::identity(n, n) * shift;
    StateSpace::new(a, draw(n, m), draw(p, n), draw(p, m), C).unwrap()
}

const OMEGAS: [f64; 5] = [0.0, 0.07, 0.9, 3.3, 41.0];

fn at(sys: &StateSpace, w: f64) -> DMatrix<Complex<f64>> {
    sys.eval(c(0.0, w)).unwrap()
}

#[test]
fn lti_ss_zoh_first_order_closed_form() {
    for (a, ts) in [(2.0, 0.01), (0.5, 0.3), (40.0, 0.001)] {
        let g = StateSpace::new(
            dm(1, 1, &[-a]),
            dm(1, 1, &[a]),
            dm(1, 1, &[1.0]),
            dm(1, 1, &[0.0]),
            C,
        )
        .unwrap();
        let d = g.c2d(ts, Discretization::Zoh).unwrap();
        let pole = (-a * ts).exp();
        assert!((d.a()[(0, 0)] - pole).abs() <= 1e-15 * pole);
        let gain = d.c()[(0, 0)] * d.b()[(0, 0)];
        let want = -(-a * ts).exp_m1();
        assert!((gain - want).abs() <= 1e-14 * want, "{gain} vs {want}");
        // dc gain preserved exactly by ZOH.
        assert!((d.dc_gain().unwrap()[(0, 0)] - 1.0).abs() <= 1e-12);
    }
}

#[test]
fn lti_ss_zoh_double_integrator_closed_form() {
    for ts in [1e-3, 0.1, 2.0] {
        let (ad, bd) =
            zoh_matrices(&dm(2, 2, &[0.0, 1.0, 0.0, 0.0]), &dm(2, 1, &[0.0, 1.0]), ts).unwrap();
        let want_a = dm(2, 2, &[1.0, ts, 0.0, 1.0]);
        let want_b = dm(2, 1, &[ts * ts / 2.0, ts]);
        assert!((ad - &want_a).amax() <= 1e-15 * want_a.amax());
        assert!((bd - &want_b).amax() <= 1e-15 * want_b.amax());
    }
}

#[test]
fn lti_ss_tustin_first_order_closed_form() {
    for (a, ts) in [(2.0, 0.01), (3.0, 0.5)] {
        let g = StateSpace::new(
            dm(1, 1, &[-a]),
            dm(1, 1, &[1.0]),
            dm(1, 1, &[1.0]),
            dm(1, 1, &[0.0]),
            C,
        )
        .unwrap();
        let d = g.c2d(ts, Discretization::Tustin).unwrap();
        // scipy convention: M = 1 + a ts/2, Ad = (1 - a ts/2)/M, Bd = ts/M, Cd = 1/M, Dd = ts/(2M).
        let m = 1.0 + a * ts / 2.0;
        let want = [(1.0 - a * ts / 2.0) / m, ts / m, 1.0 / m, ts / (2.0 * m)];
        let got = [d.a()[(0, 0)], d.b()[(0, 0)], d.c()[(0, 0)], d.d()[(0, 0)]];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 1e-15 * w.abs().max(1.0), "{g} vs {w}");
        }
        // G(z) = ts (z + 1) / ((2 + a ts) z - (2 - a ts)) at points on and off the unit circle.
        for z in [c(1.0, 0.0), c(0.3, 0.9), c(-0.7, 0.1), c(2.0, -1.0)] {
            let want = (z + 1.0) * ts / (z * (2.0 + a * ts) - (2.0 - a * ts));
            let got = d.eval(z).unwrap()[(0, 0)];
            assert!((got - want).norm() <= 1e-14 * want.norm(), "z = {z}");
        }
    }
}

#[test]
fn lti_ss_lightly_damped_resonance_closed_form() {
    let zeta = 1e-3;
    for wn in [5.0, 2.0 * std::f64::consts::PI * 100.0] {
        // Physical coordinates x = [q, q'], G = wn^2 / (s^2 + 2 zeta wn s + wn^2).
        let g = StateSpace::new(
            dm(2, 2, &[0.0, 1.0, -wn * wn, -2.0 * zeta * wn]),
            dm(2, 1, &[0.0, wn * wn]),
            dm(1, 2, &[1.0, 0.0]),
            dm(1, 1, &[0.0]),
            C,
        )
        .unwrap();
        let rel = [0.0, 1e-5, -1e-5, 1e-3, -1e-3, 1e-2, 0.5, 3.0];
        let omega: Vec<f64> = rel.iter().map(|r| wn * (1.0 + r)).collect();
        let fr = g.freq_response(&omega).unwrap();
        for (w, h) in omega.iter().zip(&fr) {
            let want = c(wn * wn, 0.0) / c(wn * wn - w * w, 2.0 * zeta * wn * w);
            let e = (h[(0, 0)] - want).norm() / want.norm();
            assert!(e <= 1e-10, "wn {wn} w {w}: rel err {e:e}");
        }
        // Peak gain 1/(2 zeta) at w = wn.
        assert!((fr[0][(0, 0)].norm() - 1.0 / (2.0 * zeta)).abs() <= 1e-9 / (2.0 * zeta));
    }
}

#[test]
fn lti_ss_discrete_freq_response_uses_unit_circle() {
    let mut rng = StdRng::seed_from_u64(7);
    let g = random_stable(&mut rng, 4, 2, 3);
    let ts = 0.02;
    let d = g.c2d(ts, Discretization::Zoh).unwrap();
    let omega = [0.1, 10.0, 100.0];
    let fr = d.freq_response(&omega).unwrap();
    for (w, h) in omega.iter().zip(&fr) {
        let z = Complex::from_polar(1.0, w * ts);
        assert!(rel_c(h, &d.eval(z).unwrap()) <= 1e-13);
    }
}

#[test]
fn lti_ss_series_parallel_feedback_identities() {
    let mut rng = StdRng::seed_from_u64(11);
    let g = random_stable(&mut rng, 4, 2, 3);
    let h = random_stable(&mut rng, 3, 3, 2); // next: 3 inputs -> 2 outputs
    let g2 = random_stable(&mut rng, 2, 2, 3);
    let k = random_stable(&mut rng, 3, 3, 2); // K: 3 outputs of G -> 2 inputs of G
    let ser = g.series(&h).unwrap();
    let par = g.parallel(&g2).unwrap();
    let fbn = g.feedback(&k, FeedbackSign::Negative).unwrap();
    let fbp = g.feedback(&k, FeedbackSign::Positive).unwrap();
    assert_eq!((ser.n_inputs(), ser.n_outputs(), ser.n_states()), (2, 2, 7));
    for w in OMEGAS {
        let (gw, hw, g2w, kw) = (at(&g, w), at(&h, w), at(&g2, w), at(&k, w));
        assert!(rel_c(&at(&ser, w), &(&hw * &gw)) <= 1e-12, "series at {w}");
        assert!(
            rel_c(&at(&par, w), &(&gw + &g2w)) <= 1e-12,
            "parallel at {w}"
        );
        let eye = DMatrix::<Complex<f64>>::identity(3, 3);
        let neg = (&eye + &gw * &kw).lu().solve(&gw).unwrap();
        let pos = (&eye - &gw * &kw).lu().solve(&gw).unwrap();
        assert!(
            rel_c(&at(&fbn, w), &neg) <= 1e-11,
            "negative feedback at {w}"
        );
        assert!(
            rel_c(&at(&fbp, w), &pos) <= 1e-11,
            "positive feedback at {w}"
        );
    }
}

#[test]
fn lti_ss_feedback_static_gains_and_unity() {
    // G = 1/(s+1), K = 1: closed loop 1/(s+2); with D terms: G = 2 (static), K = 3 -> 2/7.
    let g = StateSpace::new(
        dm(1, 1, &[-1.0]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[0.0]),
        C,
    )
    .unwrap();
    let k = StateSpace::gain(dm(1, 1, &[1.0]), C).unwrap();
    let cl = g.feedback(&k, FeedbackSign::Negative).unwrap();
    assert!((cl.a()[(0, 0)] + 2.0).abs() <= 1e-15);
    let cl = StateSpace::gain(dm(1, 1, &[2.0]), C)
        .unwrap()
        .feedback(
            &StateSpace::gain(dm(1, 1, &[3.0]), C).unwrap(),
            FeedbackSign::Negative,
        )
        .unwrap();
    assert!((cl.d()[(0, 0)] - 2.0 / 7.0).abs() <= 1e-15);
}

#[test]
fn lti_ss_append_select_stack_concat_negate() {
    let mut rng = StdRng::seed_from_u64(13);
    let g = random_stable(&mut rng, 3, 2, 2);
    let h = random_stable(&mut rng, 2, 1, 3);
    let h2 = random_stable(&mut rng, 2, 2, 3);
    let app = g.append(&h).unwrap();
    let st = g.stack_outputs(&h2).unwrap();
    let h3 = random_stable(&mut rng, 1, 3, 2);
    let cat = g.concat_inputs(&h3).unwrap();
    let sel_in = app.select_inputs(&[2, 0]).unwrap();
    let sel_out = app.select_outputs(&[4, 1, 1]).unwrap();
    let neg = g.negate();
    for w in OMEGAS {
        let (gw, hw) = (at(&g, w), at(&h, w));
        let aw = at(&app, w);
        let mut want = DMatrix::zeros(5, 3);
        want.view_mut((0, 0), (2, 2)).copy_from(&gw);
        want.view_mut((2, 2), (3, 1)).copy_from(&hw);
        assert!(rel_c(&aw, &want) <= 1e-13, "append at {w}");
        let sw = at(&sel_in, w);
        for i in 0..5 {
            assert_eq!(sw[(i, 0)], aw[(i, 2)]);
            assert_eq!(sw[(i, 1)], aw[(i, 0)]);
        }
        let ow = at(&sel_out, w);
        for j in 0..3 {
            assert_eq!(ow[(0, j)], aw[(4, j)]);
            assert_eq!(ow[(1, j)], aw[(1, j)]);
            assert_eq!(ow[(2, j)], aw[(1, j)]);
        }
        let mut want = DMatrix::zeros(5, 2);
        want.view_mut((0, 0), (2, 2)).copy_from(&gw);
        want.view_mut((2, 0), (3, 2)).copy_from(&at(&h2, w));
        assert!(rel_c(&at(&st, w), &want) <= 1e-13, "stack at {w}");
        let mut want = DMatrix::zeros(2, 5);
        want.view_mut((0, 0), (2, 2)).copy_from(&gw);
        want.view_mut((0, 2), (2, 3)).copy_from(&at(&h3, w));
        assert!(rel_c(&at(&cat, w), &want) <= 1e-13, "concat at {w}");
        assert!(rel_c(&at(&neg, w), &(-&gw)) <= 1e-15, "negate at {w}");
    }
}

#[test]
fn lti_ss_similarity_and_balance_leave_response_unchanged() {
    let mut rng = StdRng::seed_from_u64(17);
    let g = random_stable(&mut rng, 5, 2, 2);
    let t = DMatrix::from_fn(5, 5, |i, j| if i == j { 2.0 } else { 0.0 })
        + DMatrix::from_fn(5, 5, |_, _| rng.random_range(-0.5..0.5));
    let gt = g.similarity(&t).unwrap();
    // Badly scaled coordinates: x = diag(10^k) z.
    let scale = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        1e-4, 1.0, 1e3, 1e5, 1e-2,
    ]));
    let bad = g.similarity(&scale).unwrap();
    let bal = bad.balance();
    for w in OMEGAS {
        let gw = at(&g, w);
        assert!(rel_c(&at(&gt, w), &gw) <= 1e-12, "similarity at {w}");
        assert!(rel_c(&at(&bad, w), &gw) <= 1e-10, "scaled at {w}");
        // The badly scaled system's own response is only accurate to ~1e-12 (rounding in
        // the Hessenberg reduction of a matrix with entries from 1e-9 to 1e9); the balanced
        // one is back at the accuracy of the original coordinates.
        assert!(
            rel_c(&at(&bal, w), &gw) <= 1e-13,
            "balance of scaled system at {w}"
        );
        assert!(rel_c(&at(&g.balance(), w), &gw) <= 1e-13, "balance at {w}");
    }
    // Balancing brings the entries back near the unscaled size (entries of g are <= ~4).
    let big = |s: &StateSpace| s.a().amax().max(s.b().amax()).max(s.c().amax());
    assert!(big(&bad) > 1e6);
    assert!(big(&bal) < 50.0, "balanced entries still {}", big(&bal));
}

fn cond2(m: &DMatrix<f64>) -> f64 {
    let sv = m.clone().singular_values();
    sv.max() / sv.min()
}

#[test]
fn lti_ss_tf_to_ss_is_well_scaled() {
    // Suspension-like (c s + k)/(m s^2 + c s + k): k = 4e5 N/m, m = 12 kg, c = 300 Ns/m.
    let (m, cc, k) = (12.0, 300.0, 4.0e5);
    let tf = TransferFunction::new(&[cc, k], &[m, cc, k], C).unwrap();
    let raw = tf.to_ss_canonical().unwrap();
    let ss = tf.to_ss().unwrap();
    let wn = (k / m).sqrt(); // 182.6 rad/s, the natural scale of the entries
    let big = |s: &StateSpace| s.a().amax().max(s.b().amax()).max(s.c().amax());
    assert!(big(&raw) > 3e4);
    assert!(big(&ss) <= 4.0 * wn, "entries {}", big(&ss));
    assert!(
        cond2(raw.a()) > 1e3 * cond2(ss.a()),
        "cond raw {} balanced {}",
        cond2(raw.a()),
        cond2(ss.a())
    );
    assert!(cond2(ss.a()) < 10.0);
    for s in [c(0.0, 1.0), c(0.0, wn), c(-3.0, 50.0), c(0.0, 1e4)] {
        let want = tf.eval(s);
        assert!((ss.eval(s).unwrap()[(0, 0)] - want).norm() <= 1e-12 * want.norm());
    }
}

#[test]
fn lti_ss_tf_eval_matches_realization_at_random_points() {
    let mut rng = StdRng::seed_from_u64(23);
    for deg in 1..=6 {
        let den: Vec<f64> = (0..=deg)
            .map(|i| {
                if i == 0 {
                    rng.random_range(0.5..2.0)
                } else {
                    rng.random_range(-3.0..3.0)
                }
            })
            .collect();
        let num: Vec<f64> = (0..=deg).map(|_| rng.random_range(-3.0..3.0)).collect();
        let tf = TransferFunction::new(&num, &den, C).unwrap();
        let ss = tf.to_ss().unwrap();
        assert_eq!(ss.n_states(), deg);
        for _ in 0..5 {
            let s = c(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
            let want = tf.eval(s);
            let got = ss.eval(s).unwrap()[(0, 0)];
            assert!(
                (got - want).norm() <= 1e-10 * want.norm(),
                "deg {deg} s {s}"
            );
        }
    }
}

#[test]
fn lti_ss_tf_series_parallel_and_poly_ops() {
    let g = TransferFunction::new(&[1.0, 2.0], &[1.0, 3.0, 5.0], C).unwrap();
    let h = TransferFunction::new(&[4.0], &[2.0, 1.0], C).unwrap();
    let ser = g.series(&h).unwrap();
    let par = g.parallel(&h).unwrap();
    for s in [c(0.3, 1.0), c(-1.0, 4.0)] {
        assert!((ser.eval(s) - g.eval(s) * h.eval(s)).norm() <= 1e-14 * ser.eval(s).norm());
        assert!((par.eval(s) - (g.eval(s) + h.eval(s))).norm() <= 1e-14 * par.eval(s).norm());
    }
    let p = Poly::new(&[0.0, 0.0, 1.0, -3.0, 2.0]).unwrap(); // (s-1)(s-2)
    assert_eq!(p.coeffs(), &[1.0, -3.0, 2.0]);
    assert_eq!(p.degree(), 2);
    let q = Poly::new(&[1.0, 0.0]).unwrap(); // s
    assert_eq!(p.mul(&q).coeffs(), &[1.0, -3.0, 2.0, 0.0]);
    assert_eq!(p.add(&q).coeffs(), &[1.0, -2.0, 2.0]);
    assert!(p.add(&Poly::new(&[-1.0, 3.0, -2.0]).unwrap()).is_zero());
    let mut r: Vec<f64> = p.mul(&q).roots().unwrap().iter().map(|z| z.re).collect();
    r.sort_by(f64::total_cmp);
    for (got, want) in r.iter().zip([0.0, 1.0, 2.0]) {
        assert!((got - want).abs() <= 1e-14);
    }
    assert!((p.eval(c(3.0, 0.0)) - c(2.0, 0.0)).norm() == 0.0);
}

#[test]
fn lti_ss_minreal_cancelled_pole_zero_pair() {
    // (s + 1) / ((s + 1)(s + 2)) = 1 / (s + 2).
    let tf = TransferFunction::new(&[1.0, 1.0], &[1.0, 3.0, 2.0], C).unwrap();
    let raw = tf.to_ss_canonical().unwrap();
    assert_eq!(raw.n_states(), 2);
    assert_eq!(raw.controllable_dim(None).unwrap(), 2);
    assert_eq!(raw.observable_dim(None).unwrap(), 1);
    let min = raw.minreal(None).unwrap();
    assert_eq!(min.n_states(), 1);
    assert!((min.poles().unwrap()[0] - c(-2.0, 0.0)).norm() <= 1e-14);
    for w in OMEGAS {
        let want = c(1.0, 0.0) / c(2.0, w);
        assert!((at(&min, w)[(0, 0)] - want).norm() <= 1e-14 * want.norm());
    }
    assert_eq!(tf.to_ss().unwrap().n_states(), 1);
}

#[test]
fn lti_ss_minreal_duplicated_block_and_uncontrollable_part() {
    let mut rng = StdRng::seed_from_u64(29);
    let g = random_stable(&mut rng, 3, 1, 1);
    // [G; G] driven by one input: 6 states, 3 controllable.
    let split = StateSpace::gain(dm(2, 1, &[1.0, 1.0]), C).unwrap();
    let dup = split.series(&g.append(&g).unwrap()).unwrap();
    assert_eq!(dup.n_states(), 6);
    assert_eq!(dup.controllable_dim(None).unwrap(), 3);
    let min = dup.minreal(None).unwrap();
    assert_eq!(min.n_states(), 3);
    // G + G: 6 states, minimal order 3.
    let sum = g.parallel(&g).unwrap().minreal(None).unwrap();
    assert_eq!(sum.n_states(), 3);
    // Uncontrollable block appended: states 3..5 not driven by the input.
    let free = random_stable(&mut rng, 2, 1, 1);
    let a = nalgebra::DMatrix::from_fn(5, 5, |i, j| match (i < 3, j < 3) {
        (true, true) => g.a()[(i, j)],
        (false, false) => free.a()[(i - 3, j - 3)],
        (false, true) => 0.0,
        (true, false) => 0.7, // coupling from the free states into G: still uncontrollable
    });
    let b = DMatrix::from_fn(5, 1, |i, _| if i < 3 { g.b()[(i, 0)] } else { 0.0 });
    let cm = DMatrix::from_fn(1, 5, |_, j| if j < 3 { g.c()[(0, j)] } else { 1.0 });
    let unc = StateSpace::new(a, b, cm, g.d().clone(), C).unwrap();
    assert_eq!(unc.controllable_dim(None).unwrap(), 3);
    let unc_min = unc.minreal(None).unwrap();
    assert_eq!(unc_min.n_states(), 3);
    for w in OMEGAS {
        let gw = at(&g, w);
        assert!(rel_c(&at(&min, w), &DMatrix::from_element(2, 1, gw[(0, 0)])) <= 1e-12);
        assert!(rel_c(&at(&sum, w), &(&gw * c(2.0, 0.0))) <= 1e-12);
        assert!(rel_c(&at(&unc_min, w), &gw) <= 1e-12);
        assert!(rel_c(&at(&unc, w), &gw) <= 1e-12);
    }
    // A minimal system comes back unchanged.
    assert_eq!(g.minreal(None).unwrap(), g);
}

#[test]
fn lti_ss_from_tf_matrix_is_minimal() {
    // [[1/(s+1), 2/(s+1)], [1/(s+2), 1/(s+1)]]: McMillan degree 3 (residue at -1 has rank 2,
    // at -2 rank 1); the entry-wise realization has 4 states.
    let tf = |n: &[f64], d: &[f64]| TransferFunction::new(n, d, C).unwrap();
    let entries = vec![
        vec![tf(&[1.0], &[1.0, 1.0]), tf(&[2.0], &[1.0, 1.0])],
        vec![tf(&[1.0], &[1.0, 2.0]), tf(&[1.0], &[1.0, 1.0])],
    ];
    let sys = StateSpace::from_tf_matrix(&entries).unwrap();
    assert_eq!((sys.n_outputs(), sys.n_inputs(), sys.n_states()), (2, 2, 3));
    for w in OMEGAS {
        let s = c(0.0, w);
        let got = sys.eval(s).unwrap();
        for i in 0..2 {
            for j in 0..2 {
                let want = entries[i][j].eval(s);
                assert!(
                    (got[(i, j)] - want).norm() <= 1e-12 * want.norm(),
                    "({i},{j}) at {w}"
                );
            }
        }
    }
}

#[test]
fn lti_ss_poles_stability_dc_gain() {
    let g = StateSpace::new(
        dm(2, 2, &[0.0, 1.0, -4.0, -0.4]),
        dm(2, 1, &[0.0, 4.0]),
        dm(1, 2, &[1.0, 0.0]),
        dm(1, 1, &[0.5]),
        C,
    )
    .unwrap();
    let mut p = g.poles().unwrap();
    p.sort_by(|a, b| a.im.total_cmp(&b.im));
    let im = (4.0f64 - 0.04).sqrt();
    assert!((p[0] - c(-0.2, -im)).norm() <= 1e-14 && (p[1] - c(-0.2, im)).norm() <= 1e-14);
    assert!(g.is_stable().unwrap());
    assert!((g.dc_gain().unwrap()[(0, 0)] - 1.5).abs() <= 1e-14);
    let unstable = StateSpace::new(
        dm(1, 1, &[0.1]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[0.0]),
        C,
    )
    .unwrap();
    assert!(!unstable.is_stable().unwrap());
    let d = StateSpace::new(
        dm(1, 1, &[0.5]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[0.0]),
        TimeBase::Discrete { ts: 0.1 },
    )
    .unwrap();
    assert!(d.is_stable().unwrap());
    assert!((d.dc_gain().unwrap()[(0, 0)] - 2.0).abs() <= 1e-15);
    let d2 = StateSpace::new(
        dm(1, 1, &[-1.5]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[0.0]),
        TimeBase::Discrete { ts: 0.1 },
    )
    .unwrap();
    assert!(!d2.is_stable().unwrap());
}

#[test]
fn lti_ss_from_tf_matrix_badly_scaled_shared_denominator() {
    // Suspension-like entries over one denominator m s^2 + c s + k: every entry has both
    // poles, residue matrices have rank 2, so the McMillan degree is 4 (8 states entry-wise).
    let (m, cc, k) = (12.0, 300.0, 4.0e5);
    let den = [m, cc, k];
    let tf = |n: &[f64]| TransferFunction::new(n, &den, C).unwrap();
    let entries = vec![
        vec![tf(&[cc, k]), tf(&[k])],
        vec![tf(&[cc, 0.0]), tf(&[cc, k])],
    ];
    let sys = StateSpace::from_tf_matrix(&entries).unwrap();
    assert_eq!(sys.n_states(), 4);
    let wn = (k / m).sqrt();
    for w in [0.0, 1.0, 0.99 * wn, wn, 10.0 * wn] {
        let s = c(0.0, w);
        let got = sys.eval(s).unwrap();
        let want = DMatrix::from_fn(2, 2, |i, j| entries[i][j].eval(s));
        // Relative to the largest entry (entry (1,0) = c s / den vanishes at s = 0).
        let e = rel_c(&got, &want);
        assert!(e <= 1e-10, "at {w}: rel err {e:e}");
    }
}
