//! Validation mode (configs/nominal.toml): with the `paper-linear` truth and ideal sensors the
//! simulated DSS test must equal the linear sampled-data closed loop. The reference here is an
//! independent code path: one big discrete-time linear system composed from the
//! ZOH-discretized design-model blocks (`QmParams::physical_linear`, `QmParams::wheels`, the
//! discretized controller (39)), iterated as `X[k+1] = M X[k] + N d[k]`.

use std::path::Path;

use dss_nn::lti::discretize::zoh_matrices;
use dss_nn::scenario::{ControllerKind, Scenario};
use dss_nn::sim::run::{Quiet, RunStatus, run_controller};
use dss_nn::sim::setup::{Setup, build_truth};
use std::ops::AddAssign;

use nalgebra::{DMatrix, DVector};

fn nominal() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/nominal.toml");
    Scenario::load(&path).unwrap()
}

/// The sampled-data loop of the nominal scenario as one linear system
/// `X[k+1] = M X[k] + N_d d[k] + N_f u_f[k]`, `y[k] = H_y X[k]`, with
/// `X = [x_phys (6), u_prev (2), x_w (4), x_c (16)]` and `u[k] = C_c x_c[k] + u_f[k]`.
struct Composition {
    m: DMatrix<f64>,
    n_d: DMatrix<f64>,
    n_f: DMatrix<f64>,
    h_y: DMatrix<f64>,
}

fn composition(sc: &Scenario, setup: &Setup) -> Composition {
    let ts = sc.sample_time;
    let (ap, bp, cp, dp) = sc.rig.physical_linear().unwrap().into_parts();
    let (php, gap) = zoh_matrices(&ap, &bp, ts).unwrap();
    let (aw, bw, cw, _) = sc.rig.wheels().unwrap().into_parts();
    let (phw, gaw) = zoh_matrices(&aw, &bw, ts).unwrap();
    let c = &setup.controller;
    let nc = c.a.nrows();
    let (ip, iu, iw, ic) = (0, 6, 8, 12);
    let nx = ic + nc;
    // z2 = Cp[0..2] x_p; f = Cp[2..4] x_p + Dp[2..4] u_prev; z1 = Cw x_w; y = z1 - z2.
    let mut h_y = DMatrix::zeros(2, nx);
    let mut h_f = DMatrix::zeros(2, nx);
    let mut h_u = DMatrix::zeros(2, nx); // u without u_f
    h_y.view_mut((0, iw), (2, 4)).copy_from(&cw);
    h_y.view_mut((0, ip), (2, 6)).copy_from(&(-cp.rows(0, 2)));
    h_f.view_mut((0, ip), (2, 6)).copy_from(&cp.rows(2, 2));
    h_f.view_mut((0, iu), (2, 2)).copy_from(&dp.rows(2, 2));
    h_u.view_mut((0, ic), (2, nc)).copy_from(&c.c);
    let mut m = DMatrix::zeros(nx, nx);
    let mut n_d = DMatrix::zeros(nx, 2);
    let mut n_f = DMatrix::zeros(nx, 2);
    m.view_mut((ip, ip), (6, 6)).copy_from(&php);
    m.view_mut((ip, 0), (6, nx)).add_assign(&(&gap * &h_u));
    n_f.view_mut((ip, 0), (6, 2)).copy_from(&gap);
    m.view_mut((iu, 0), (2, nx)).copy_from(&h_u);
    n_f.view_mut((iu, 0), (2, 2))
        .copy_from(&DMatrix::identity(2, 2));
    m.view_mut((iw, iw), (4, 4)).add_assign(&phw);
    m.view_mut((iw, 0), (4, nx))
        .add_assign(&(gaw.columns(2, 2) * &h_f));
    n_d.view_mut((iw, 0), (4, 2)).copy_from(&gaw.columns(0, 2));
    m.view_mut((ic, ic), (nc, nc)).add_assign(&c.a);
    m.view_mut((ic, 0), (nc, nx)).add_assign(&(&c.b_y * &h_y));
    n_d.view_mut((ic, 0), (nc, 2)).add_assign(&c.b_d);
    Composition { m, n_d, n_f, h_y }
}

/// Max |y_sim - y_comp| and max |y_comp| over the trace, the composition driven by the
/// recorded d and u_f.
fn compare(comp: &Composition, trace: &dss_nn::sim::run::Trace) -> (f64, f64) {
    let mut x = DVector::zeros(comp.m.nrows());
    let (mut worst, mut scale) = (0.0_f64, 0.0_f64);
    for k in 0..trace.len() {
        let d = DVector::from_column_slice(&[trace.d[0][k], trace.d[1][k]]);
        let uf = DVector::from_column_slice(&[trace.uf[0][k], trace.uf[1][k]]);
        let y = &comp.h_y * &x;
        for i in 0..2 {
            worst = worst.max((y[i] - trace.y[i][k]).abs());
            scale = scale.max(y[i].abs());
        }
        x = &comp.m * &x + &comp.n_d * d + &comp.n_f * uf;
    }
    (worst, scale)
}

#[test]
fn nominal_simulation_equals_independent_discrete_composition() {
    let sc = nominal();
    let setup = Setup::new(&sc).unwrap();
    let signal = dss_nn::signal::build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut truth = build_truth(&sc, &setup).unwrap();
    let r = run_controller(
        &setup,
        ControllerKind::Lqr,
        truth.as_mut(),
        signal.as_ref(),
        &mut Quiet,
    )
    .unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    assert_eq!(r.trace.len(), 20001);
    assert!(r.trace.uf.iter().flatten().all(|v| *v == 0.0));
    let (worst, scale) = compare(&composition(&sc, &setup), &r.trace);
    assert!(
        scale > 1e-5,
        "the error signal is not trivially small ({scale:e})"
    );
    assert!(
        worst <= 1e-9 * scale,
        "simulation vs composition: max |dy| = {worst:e}, max |y| = {scale:e}"
    );
}

/// The compensator output is ADDED to the linear control, u = K_d d + K_y y + u_f, so that it
/// enters the closed loop (12) as -u_f through B_u: the simulation with law (18) equals the
/// composition driven by the recorded u_f, and the composition's DC gain from u_f to y is
/// -G_CL,uf(0) of (12).
#[test]
fn compensator_sign_matches_closed_loop_12() {
    let sc = nominal();
    let setup = Setup::new(&sc).unwrap();
    let signal = dss_nn::signal::build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut truth = build_truth(&sc, &setup).unwrap();
    let r = run_controller(
        &setup,
        ControllerKind::LqrNnEmod,
        truth.as_mut(),
        signal.as_ref(),
        &mut Quiet,
    )
    .unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    let uf_max = r
        .trace
        .uf
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(uf_max > 1e-4, "the compensator must be active ({uf_max:e})");
    let comp = composition(&sc, &setup);
    let (worst, scale) = compare(&comp, &r.trace);
    assert!(
        worst <= 1e-9 * scale,
        "max |dy| = {worst:e}, max |y| = {scale:e}"
    );

    // DC gain from u_f to y of the sampled loop vs (12) at s = 0 with input -u_f.
    let n = comp.m.nrows();
    let dc_sampled = &comp.h_y
        * (DMatrix::identity(n, n) - &comp.m)
            .lu()
            .solve(&comp.n_f)
            .unwrap();
    let dc_12 = -setup.closed_loop.g_y_neg_uf().dc_gain().unwrap();
    let err = (&dc_sampled - &dc_12).norm() / dc_12.norm();
    assert!(
        err <= 1e-8,
        "DC gain u_f -> y: sampled {dc_sampled} vs (12) {dc_12}"
    );
    // Positive u_f lowers y at DC (the direction the gradient term of (18) relies on).
    assert!(dc_12[(0, 0)] < 0.0 && dc_12[(1, 1)] < 0.0);
}
