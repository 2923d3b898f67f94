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
    let n = r.trace.len();
    assert_eq!(n, 20001);

    // Independent composition. X = [x_phys (6), u_prev (2), x_w (4), x_c (16)].
    let ts = sc.sample_time;
    let (ap, bp, cp, dp) = sc.rig.physical_linear().unwrap().into_parts();
    let (php, gap) = zoh_matrices(&ap, &bp, ts).unwrap();
    let (aw, bw, cw, _) = sc.rig.wheels().unwrap().into_parts();
    let (phw, gaw) = zoh_matrices(&aw, &bw, ts).unwrap();
    let c = &setup.controller;
    let nc = c.a.nrows();
    let (ip, iu, iw, ic) = (0, 6, 8, 12);
    let nx = ic + nc;
    // Rows: z2 = Cp[0..2] x_p; f = Cp[2..4] x_p + Dp[2..4] u_prev; z1 = Cw x_w; y = z1 - z2;
    // u = Cc x_c.
    let mut h_y = DMatrix::zeros(2, nx); // y = H_y X
    let mut h_f = DMatrix::zeros(2, nx); // f = H_f X
    let mut h_u = DMatrix::zeros(2, nx); // u = H_u X
    h_y.view_mut((0, iw), (2, 4)).copy_from(&cw);
    h_y.view_mut((0, ip), (2, 6)).copy_from(&(-cp.rows(0, 2)));
    h_f.view_mut((0, ip), (2, 6)).copy_from(&cp.rows(2, 2));
    h_f.view_mut((0, iu), (2, 2)).copy_from(&dp.rows(2, 2));
    h_u.view_mut((0, ic), (2, nc)).copy_from(&c.c);
    let mut m = DMatrix::zeros(nx, nx);
    let mut nd = DMatrix::zeros(nx, 2);
    m.view_mut((ip, ip), (6, 6)).copy_from(&php);
    m.view_mut((ip, 0), (6, nx)).add_assign(&(&gap * &h_u));
    m.view_mut((iu, 0), (2, nx)).copy_from(&h_u);
    m.view_mut((iw, iw), (4, 4)).add_assign(&phw);
    m.view_mut((iw, 0), (4, nx))
        .add_assign(&(gaw.columns(2, 2) * &h_f));
    nd.view_mut((iw, 0), (4, 2)).copy_from(&gaw.columns(0, 2));
    m.view_mut((ic, ic), (nc, nc)).add_assign(&c.a);
    m.view_mut((ic, 0), (nc, nx)).add_assign(&(&c.b_y * &h_y));
    nd.view_mut((ic, 0), (nc, 2)).add_assign(&c.b_d);

    let mut x = DVector::zeros(nx);
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for k in 0..n {
        let d = DVector::from_column_slice(&[r.trace.d[0][k], r.trace.d[1][k]]);
        let y = &h_y * &x;
        for i in 0..2 {
            worst = worst.max((y[i] - r.trace.y[i][k]).abs());
            scale = scale.max(y[i].abs());
        }
        x = &m * &x + &nd * d;
    }
    assert!(
        scale > 1e-5,
        "the error signal is not trivially small ({scale:e})"
    );
    assert!(
        worst <= 1e-9 * scale,
        "simulation vs composition: max |dy| = {worst:e}, max |y| = {scale:e}"
    );
}
