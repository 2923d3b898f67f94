//! Validation mode (configs/nominal.toml): with the `paper-linear` truth and ideal sensors the
//! simulated DSS test must equal the linear sampled-data closed loop. The reference here is an
//! independent code path: one big discrete-time linear system composed from the
//! ZOH-discretized design-model blocks (`QmParams::physical_linear`, `QmParams::wheels`, the
//! discretized controller (39)), iterated as `X[k+1] = M X[k] + N d[k]`.

use std::path::Path;

use dss_nn::scenario::Scenario;

use dss_nn::controller::ControllerKind;
use dss_nn::sim::Setup;
use dss_nn::sim::{Quiet, RunStatus, run_controller};

use crate::common::{Composition, composition};
use nalgebra::{DMatrix, DVector};

fn nominal() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/nominal.toml");
    Scenario::load(&path).unwrap()
}

/// Max |y_sim - y_comp| and max |y_comp| over the trace, the composition driven by the
/// recorded d and u_f.
fn compare(comp: &Composition, trace: &dss_nn::sim::Trace) -> (f64, f64) {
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
    let mut truth = setup.truth().unwrap();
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
    let (worst, scale) = compare(&composition(&setup), &r.trace);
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
    let mut truth = setup.truth().unwrap();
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
    let comp = composition(&setup);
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
    let dc_12 = -setup.closed_loop().g_y_neg_uf().dc_gain().unwrap();
    let err = (&dc_sampled - &dc_12).norm() / dc_12.norm();
    assert!(
        err <= 1e-8,
        "DC gain u_f -> y: sampled {dc_sampled} vs (12) {dc_12}"
    );
    // Positive u_f lowers y at DC (the direction the gradient term of (18) relies on).
    assert!(dc_12[(0, 0)] < 0.0 && dc_12[(1, 1)] < 0.0);
}
