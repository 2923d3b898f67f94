//! Shared scaffolding of the integration tests: scenario loading, the discrete `G_yu` of
//! (12) through the lti path, the composite compensator as the controller builds it, the
//! matched learning case, and the sampled-data loop of the nominal scenario composed as one
//! linear system (independent of the simulation code).
#![allow(dead_code)] // each test crate uses a subset

use std::ops::AddAssign;
use std::path::Path;

use dss_nn::lti::{Discretization, zoh_matrices};
use dss_nn::nn::{CompositeCompensator, CompositeLaw, NnStatus};
use dss_nn::scenario::Scenario;
use dss_nn::signal::{Excitation, RoadIso8608, RoadIso8608Config};
use dss_nn::sim::Setup;
use nalgebra::{DMatrix, DVector};

/// `configs/<name>` of the crate.
pub fn scenario(name: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs")
            .join(name),
    )
    .unwrap()
}

/// Discrete `G_yu` (Ad, Bd, C) at `ts` through the lti path: `-(A, B_u, C)` then ZOH.
pub fn g_yu(setup: &Setup, ts: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let g = setup
        .closed_loop()
        .g_y_neg_uf()
        .negate()
        .c2d(ts, Discretization::Zoh)
        .unwrap();
    let (a, b, c, d) = g.into_parts();
    assert_eq!(d.abs().max(), 0.0);
    (a, b, c)
}

/// The composite compensator as the controller builds it: with the scenario rig's
/// strut-velocity model.
pub fn composite(setup: &Setup, law: &CompositeLaw, ts: f64) -> CompositeCompensator {
    let cl = &setup.closed_loop();
    let velocity = setup.scenario().rig.strut_velocity_model().unwrap();
    CompositeCompensator::with_velocity_model(
        law,
        2,
        &cl.a,
        &cl.b_u,
        &cl.c,
        ts,
        1e6,
        Some(&velocity),
    )
    .unwrap()
}

/// Matched case with a linear basis of `taps` taps `tap_spacing` samples apart (`law` must
/// say so, with `input_scale`, `bias` on and no other channels): the disturbance is exactly
/// `-G_yu[W*^T Phi(d)]` for a known `W*`, the plant is the discrete `G_yu` simulated here,
/// `d` the ISO 8608 road for 30 s at 1 kHz. Returns `||W - W*|| / ||W*||` at the end.
pub fn matched_case_weight_error(setup: &Setup, law: &CompositeLaw) -> f64 {
    const TS: f64 = 1e-3;
    let (ad, bd, c) = g_yu(setup, TS);
    let nx = ad.nrows();
    let mut comp = composite(setup, law, TS);
    let n = comp.n_basis();
    assert_eq!(n, 2 * law.taps + 1, "linear taps and a bias only");
    let w_star = DMatrix::from_fn(n, 2, |i, j| {
        2e-3 * (1.0 + (i as f64 + 2.0 * j as f64).cos())
    });
    let road = RoadIso8608::new(&RoadIso8608Config {
        duration: 30.0,
        ..RoadIso8608Config::default()
    })
    .unwrap();
    // The disturbance generator: G_yu driven by -W*^T Phi(d), Phi built like the law's.
    let mut z_dist = DVector::<f64>::zeros(nx);
    let mut z = DVector::<f64>::zeros(nx);
    let mut hist: Vec<[f64; 2]> = Vec::new();
    let (mut d, mut uf) = ([0.0; 2], [0.0; 2]);
    let (taps, m) = (law.taps, law.tap_spacing);
    for k in 0..30_000usize {
        road.eval(k as f64 * TS, &mut d);
        hist.push(d);
        let y: Vec<f64> = (&c * (&z_dist + &z)).iter().copied().collect();
        assert_eq!(comp.step(&d, &y, &[], &mut uf), NnStatus::Ok);
        let mut phi = DVector::<f64>::zeros(n);
        for ch in 0..2 {
            for j in 0..taps {
                let v = k.checked_sub(j * m).map_or(0.0, |kk| hist[kk][ch]);
                phi[ch * taps + j] = law.input_scale * v;
            }
        }
        phi[n - 1] = 1.0;
        let u_star = w_star.transpose() * &phi;
        z_dist = &ad * &z_dist - &bd * u_star;
        z = &ad * &z + &bd * DVector::from_column_slice(&uf);
    }
    assert!(comp.monitor().min_eig_l.unwrap() > 0.0);
    (comp.weights() - &w_star).norm() / w_star.norm()
}

/// The sampled-data loop as `X[k+1] = M X[k] + N_d d[k] + N_f u_f[k]`, `y[k] = H_y X[k]`,
/// `X = [x_phys (6), u_prev (2), x_w (4), x_c]`, `u[k] = C_c x_c[k] + u_f[k]` (from
/// `QmParams::physical_linear`, `QmParams::wheels` and the discretized controller (39)).
pub struct Composition {
    /// Sample period (s).
    pub ts: f64,
    /// `M`.
    pub m: DMatrix<f64>,
    /// `N_d`.
    pub n_d: DMatrix<f64>,
    /// `N_f`.
    pub n_f: DMatrix<f64>,
    /// `H_y`.
    pub h_y: DMatrix<f64>,
}

pub fn composition(setup: &Setup) -> Composition {
    let sc = &setup.scenario();
    let ts = sc.sample_time;
    let (ap, bp, cp, dp) = sc.rig.physical_linear().unwrap().into_parts();
    let (php, gap) = zoh_matrices(&ap, &bp, ts).unwrap();
    let (aw, bw, cw, _) = sc.rig.wheels().unwrap().into_parts();
    let (phw, gaw) = zoh_matrices(&aw, &bw, ts).unwrap();
    let c = &setup.discrete_controller();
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
    Composition {
        ts,
        m,
        n_d,
        n_f,
        h_y,
    }
}

/// Independent reference for the composite law's regressor: one simulation of the discrete
/// `G_yu` per regressor column `i N + n`, driven by `e_i Phi_n` (no delay-line shortcut, no
/// state shared with the law).
pub struct PsiReference {
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    c: DMatrix<f64>,
    n: usize,
    zs: Vec<DVector<f64>>,
    /// Largest `|Psi_law - Psi_ref|` so far.
    pub worst: f64,
    /// Largest `|Psi_ref|` so far.
    pub scale: f64,
}

impl PsiReference {
    /// `n` basis functions, 2 outputs, `G_yu` at `ts` through the lti path.
    pub fn new(setup: &Setup, ts: f64, n: usize) -> Self {
        let (ad, bd, c) = g_yu(setup, ts);
        let zs = vec![DVector::zeros(ad.nrows()); 2 * n];
        Self {
            ad,
            bd,
            c,
            n,
            zs,
            worst: 0.0,
            scale: 0.0,
        }
    }

    /// Compares the law's `Psi[k]` with the reference outputs, then advances the reference
    /// with this sample's basis `phi`.
    pub fn compare_and_advance(&mut self, regressor: &DMatrix<f64>, phi: &DVector<f64>) {
        for (col, z) in self.zs.iter_mut().enumerate() {
            let psi_ref = &self.c * &*z;
            for r in 0..2 {
                self.worst = self.worst.max((regressor[(r, col)] - psi_ref[r]).abs());
                self.scale = self.scale.max(psi_ref[r].abs());
            }
            let (i, nb) = (col / self.n, col % self.n);
            *z = &self.ad * &*z + self.bd.column(i) * phi[nb];
        }
    }

    /// The regressor was excited (peak > 1e-3) and matched to 1e-10 of its peak.
    pub fn assert_matches(&self) {
        assert!(self.scale > 1e-3, "regressor not excited: {}", self.scale);
        assert!(
            self.worst <= 1e-10 * self.scale,
            "Psi error {:e} vs scale {:e}",
            self.worst,
            self.scale
        );
    }
}
