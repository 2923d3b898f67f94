//! The guard of `[nn.guard]` on small closed forms: the l1 gain of a first-order system, the
//! bound on `u_f`, the fade when the compensation doubles the error, the dead zone and the
//! excitation test.

use dss_nn::lti::TimeBase;
use dss_nn::nn::{Guard, GuardConfig, GuardParts, l1_gain};
use nalgebra::DMatrix;

fn m(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

#[test]
fn l1_gain_of_first_order_systems() {
    // h_0 = d, h_k = c a^(k-1) b: sum |h| = |d| + |c b| / (1 - |a|)
    for (a, b, c, d) in [
        (0.5, 1.0, 2.0, 0.0),
        (-0.9, 0.3, 1.0, 0.25),
        (0.99, -1.0, 0.01, 0.0),
    ] {
        let g = l1_gain(&m(a), &m(b), &m(c), &m(d), 1_000_000);
        let want = f64::abs(d) + f64::abs(c * b) / (1.0 - f64::abs(a));
        assert!((g - want).abs() <= 1e-12 * want, "a = {a}: {g} vs {want}");
    }
    // an oscillating impulse response: the l1 gain exceeds the DC gain |C (I - A)^-1 B|
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -0.9, 1.8 * 0.95_f64.cos()]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let dc = (&c * (DMatrix::identity(2, 2) - &a).try_inverse().unwrap() * &b)[(0, 0)].abs();
    let g = l1_gain(&a, &b, &c, &DMatrix::zeros(1, 1), 100_000);
    assert!(g > 1.5 * dc, "l1 {g}, dc {dc}");
}

/// A guard on the continuous loop `x' = -10 x + (-u_f)`... fed `-u_f`: `G_yu = 10/(s+10)` up
/// to the factor, sampled at 1 ms, with the given limits and gains.
fn guard(cfg: GuardConfig, gains: (f64, f64), limits: (f64, f64)) -> Guard {
    let (a, bu, c) = (m(-10.0), m(-10.0), m(1.0));
    let parts = GuardParts::new(
        &cfg,
        &a,
        &bu,
        &c,
        TimeBase::Continuous,
        1e-3,
        gains,
        limits,
        1e-6,
    )
    .unwrap();
    Guard::new(&parts, 1e-3).unwrap()
}

#[test]
fn the_bound_is_the_limit_share_over_the_l1_gain() {
    let cfg = GuardConfig {
        enabled: true,
        ..GuardConfig::default()
    };
    // stroke: 0.5 * 7 mm / 1.75 = 2 mm; velocity: 0.5 * 0.3 / 50 = 3 mm: the stroke binds
    let mut g = guard(cfg, (1.75, 50.0), (7e-3, 0.3));
    let mut out = [0.0];
    g.before(&[1.0], &[0.0]);
    g.after(&[5e-3], &mut out);
    assert!((out[0] - 2e-3).abs() < 1e-15, "{}", out[0]);
    g.before(&[1.0], &[0.0]);
    g.after(&[-1e-3], &mut out);
    assert_eq!(out[0], -1e-3);
}

#[test]
fn compensation_that_doubles_the_error_is_faded_out_without_a_step() {
    let cfg = GuardConfig {
        enabled: true,
        fade_s: 0.2,
        ..GuardConfig::default()
    };
    let mut g = guard(cfg, (1.0, 1.0), (f64::INFINITY, f64::INFINITY));
    let (mut out, mut last, mut max_jump) = ([0.0], 1.0, 0.0_f64);
    let mut y_prev_uf = 0.0;
    for k in 0..4000 {
        let t = k as f64 * 1e-3;
        let y0 = 1e-3 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        // the "plant": the applied u_f adds its filtered value to the error (G_yu[u_a])
        let y = y0 + y_prev_uf;
        g.before(&[1.0], &[y]);
        let fade = g.fade();
        max_jump = max_jump.max((fade - last).abs());
        last = fade;
        // a law that doubles the error: u_f with G_yu[u_f] = y0
        g.after(&[y0], &mut out);
        y_prev_uf = 0.99 * y_prev_uf + 0.01 * out[0] * 1.0; // rough G_yu, plant-side only
    }
    assert_eq!(g.fallbacks(), 1);
    assert_eq!(g.fade(), 0.0, "faded out");
    assert!(
        max_jump <= 1e-3 / 0.2 + 1e-12,
        "largest change of the fade {max_jump} per sample"
    );
}

#[test]
fn learning_freezes_in_the_dead_zone_and_without_excitation() {
    let cfg = GuardConfig {
        enabled: true,
        dead_zone: 1.0,
        ..GuardConfig::default()
    };
    let mut g = guard(cfg, (1.0, 1.0), (f64::INFINITY, f64::INFINITY));
    let mut out = [0.0];
    // no excitation at all: frozen whatever the error
    for _ in 0..100 {
        assert!(!g.before(&[0.0], &[1e-3]));
        g.after(&[0.0], &mut out);
    }
    // excited, large error: learning
    let mut learned = false;
    for _ in 0..200 {
        learned = g.before(&[1.0], &[1e-3]);
        g.after(&[0.0], &mut out);
    }
    assert!(learned);
    // excited, an error far below the noise floor (sigma = 1 µm): frozen again once the
    // dead zone's window has forgotten the large error
    for _ in 0..2000 {
        learned = g.before(&[1.0], &[1e-9]);
        g.after(&[0.0], &mut out);
    }
    assert!(!learned);
    // the excitation falls to 1e-4 of its peak power: frozen
    for _ in 0..200 {
        g.before(&[1.0], &[1e-3]);
        g.after(&[0.0], &mut out);
    }
    for _ in 0..5000 {
        learned = g.before(&[1e-2], &[1e-3]);
        g.after(&[0.0], &mut out);
    }
    assert!(!learned);
}
