//! The quasi-motorcycle (QM) rig of Sec. II-B, parameters of Table II.
//!
//! Sign conventions: displacements positive up (m), forces `f3j` are the inertial forces of
//! the body on the strut base / wheel hub (N), positive down on the wheel, as in eqs. (3)-(6):
//! `y_j = G_ydj d_j - G_yfj f_j`.

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, human, positive};

/// QM rig parameters (Table II) and the identified actuators of eqs. (9)-(10).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QmParams {
    /// Body mass m3 (kg).
    pub m3: f64,
    /// Body pitch moment of inertia J (kg m^2).
    pub j: f64,
    /// Body length L (m).
    pub l: f64,
    /// Front end to centre of mass L1 (m).
    pub l1: f64,
    /// Rear end to centre of mass L2 (m).
    pub l2: f64,
    /// Front / rear suspension stiffness k31, k32 (N/m).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub k3: [f64; 2],
    /// Front / rear suspension damping c31, c32 (N s/m).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub c3: [f64; 2],
    /// Front / rear wheel mass m1, m2 (kg).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub m_wheel: [f64; 2],
    /// Front / rear tyre stiffness k1, k2 (N/m).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub k_wheel: [f64; 2],
    /// Front / rear tyre damping c1, c2 (N s/m).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub c_wheel: [f64; 2],
    /// Actuator model `G_Ay = gain / (s + pole)`: gain (1/s), eqs. (9)-(10).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub actuator_gain: [f64; 2],
    /// Actuator pole (rad/s).
    #[serde(deserialize_with = "crate::config::channels::exact")]
    pub actuator_pole: [f64; 2],
}

impl Default for QmParams {
    fn default() -> Self {
        Self {
            m3: 229.0,
            j: 62.7,
            l: 1.60,
            l1: 0.800,
            l2: 0.800,
            k3: [34.8e3, 39.5e3],
            c3: [717.0, 970.0],
            m_wheel: [12.3, 15.7],
            k_wheel: [384e3, 409e3],
            c_wheel: [700.0, 816.0],
            actuator_gain: [43.6, 43.6],
            actuator_pole: [37.6, 37.6],
        }
    }
}

impl QmParams {
    /// Front end mass of the decoupled design model, `m31 = m3 L1 / L`.
    pub fn m31(&self) -> f64 {
        self.m3 * self.l1 / self.l
    }
    /// Rear end mass of the decoupled design model, `m32 = m3 L2 / L`.
    pub fn m32(&self) -> f64 {
        self.m3 * self.l2 / self.l
    }
    /// End-point inertia coefficients `(P1, P2, P3)` of eqs. (5)-(6).
    pub fn p_coeffs(&self) -> (f64, f64, f64) {
        let l2sq = self.l * self.l;
        let p1 = (self.m3 * self.l1 * self.l1 + self.j) / l2sq;
        let p2 = (self.m3 * self.l2 * self.l2 + self.j) / l2sq;
        let p3 = (self.m3 * self.l1 * self.l2 - self.j) / l2sq;
        (p1, p2, p3)
    }

    /// Rejects physically impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("m3", self.m3)?;
        positive("j", self.j)?;
        positive("l", self.l)?;
        positive("l1", self.l1)?;
        positive("l2", self.l2)?;
        for i in 0..2 {
            positive(&format!("k3[{i}]"), self.k3[i])?;
            positive(&format!("c3[{i}]"), self.c3[i])?;
            positive(&format!("m_wheel[{i}]"), self.m_wheel[i])?;
            positive(&format!("k_wheel[{i}]"), self.k_wheel[i])?;
            positive(&format!("c_wheel[{i}]"), self.c_wheel[i])?;
            positive(&format!("actuator_gain[{i}]"), self.actuator_gain[i])?;
            positive(&format!("actuator_pole[{i}]"), self.actuator_pole[i])?;
        }
        let sum = self.l1 + self.l2;
        if (sum - self.l).abs() > 1e-9 * self.l {
            return Err(ConfigError::new(
                "l",
                format!("L1 + L2 = {} must equal L = {}", human(sum), human(self.l)),
            ));
        }
        Ok(())
    }
}

use nalgebra::{Complex, DMatrix};

use crate::lti::{LtiError, StateSpace, TimeBase};

/// The three blocks of the DSS framework (Fig. 1) for the QM single-mode substructuring,
/// realized minimally in physical coordinates (well scaled, unlike companion forms).
#[derive(Debug, Clone)]
pub struct QmBlocks {
    /// `G0 = G_I G_A`: u -> G_yf (P s^2 G_3 G_A) u, 10 states
    /// `[y31, y32, y_b31, v_b31, y_b32, v_b32, w1, w1', w2, w2']`.
    pub g0: StateSpace,
    /// `G1 = G_d = diag(G_yd1, G_yd2)`: d -> wheel response, 4 states `[y1, y1' - c1/m1 d1, ...]`.
    pub g1: StateSpace,
    /// `G2 = G_A = diag(G_Ay1, G_Ay2)`: u -> actuator displacement, 2 states `[y31, y32]`.
    pub g2: StateSpace,
}

impl QmParams {
    /// Realizes `G0, G1, G2` of Sec. II-B (eqs. (3)-(10)).
    ///
    /// `G0 u = G_yf f` with `f = M_e s^2 [G31 G_A1 u1; G32 G_A2 u2]`, `M_e = [[P2, P3], [P3, P1]]`:
    /// actuators `y3j' = -p y3j + g uj`, decoupled end masses
    /// `m3j y_b3j'' = k3j (y3j - y_b3j) + c3j (y3j' - y_b3j')` and wheels driven by `+f`
    /// (`mj wj'' + cj wj' + kj wj = fj`), so that `z1 = G1 d - G0 u` (eq. (1)).
    pub fn blocks(&self) -> Result<QmBlocks, LtiError> {
        let tb = TimeBase::Continuous;
        // G0 = G_yf (f from the linear physical substructure): forces of `physical_linear`
        // in series with the wheels driven by +f. State order: the physical states
        // [y31, y32, y_b31, v_b31, y_b32, v_b32], then [w1, w1', w2, w2'].
        let forces = self.physical_linear()?.select_outputs(&[2, 3])?;
        let mut aw = DMatrix::zeros(4, 4);
        let mut bw = DMatrix::zeros(4, 2);
        let mut cw = DMatrix::zeros(2, 4);
        for j in 0..2 {
            let (k, c, m) = (self.k_wheel[j], self.c_wheel[j], self.m_wheel[j]);
            let (iw, iwd) = (2 * j, 2 * j + 1);
            aw[(iw, iwd)] = 1.0;
            aw[(iwd, iw)] = -k / m;
            aw[(iwd, iwd)] = -c / m;
            bw[(iwd, j)] = 1.0 / m;
            cw[(j, iw)] = 1.0;
        }
        let wheels_f = StateSpace::new(aw, bw, cw, DMatrix::zeros(2, 2), tb)?;
        let g0 = forces.series(&wheels_f)?;

        let mut a1 = DMatrix::zeros(4, 4);
        let mut b1 = DMatrix::zeros(4, 2);
        let mut c1 = DMatrix::zeros(2, 4);
        for j in 0..2 {
            let (k, c, m) = (self.k_wheel[j], self.c_wheel[j], self.m_wheel[j]);
            let (i1, i2) = (2 * j, 2 * j + 1);
            a1[(i1, i2)] = 1.0;
            a1[(i2, i1)] = -k / m;
            a1[(i2, i2)] = -c / m;
            b1[(i1, j)] = c / m;
            b1[(i2, j)] = k / m - (c / m) * (c / m);
            c1[(j, i1)] = 1.0;
        }
        let g1 = StateSpace::new(a1, b1, c1, DMatrix::zeros(2, 2), tb)?;

        let mut a2 = DMatrix::zeros(2, 2);
        let mut b2 = DMatrix::zeros(2, 2);
        for j in 0..2 {
            a2[(j, j)] = -self.actuator_pole[j];
            b2[(j, j)] = self.actuator_gain[j];
        }
        let g2 = StateSpace::new(a2, b2, DMatrix::identity(2, 2), DMatrix::zeros(2, 2), tb)?;
        Ok(QmBlocks { g0, g1, g2 })
    }

    /// The numerical substructure: both wheels, eqs. (3)-(4), `y_j = G_ydj d_j - G_yfj f_j`.
    /// Inputs `[d1, d2, f1, f2]`, outputs `z1 = [y1, y2]`, states as in [`QmBlocks::g1`].
    pub fn wheels(&self) -> Result<StateSpace, LtiError> {
        let g1 = self.blocks()?.g1;
        let (a, b1, c, _) = g1.into_parts();
        let mut b = DMatrix::zeros(4, 4);
        b.view_mut((0, 0), (4, 2)).copy_from(&b1);
        for j in 0..2 {
            b[(2 * j + 1, 2 + j)] = -1.0 / self.m_wheel[j];
        }
        StateSpace::new(a, b, c, DMatrix::zeros(2, 4), TimeBase::Continuous)
    }

    /// The linear physical substructure of the design model (actuators + decoupled end masses):
    /// inputs `u`, outputs `[y31, y32, f31, f32]` with `f = M_e [y_b31''; y_b32'']` (eqs. (5)-(10)).
    /// The force outputs have a direct feedthrough from `u` (damper driven by `y3j'`).
    pub fn physical_linear(&self) -> Result<StateSpace, LtiError> {
        let (p1, p2, p3) = self.p_coeffs();
        let me = [[p2, p3], [p3, p1]];
        let m3 = [self.m31(), self.m32()];
        // states [y31, y32, y_b31, v_b31, y_b32, v_b32]
        let mut a = DMatrix::zeros(6, 6);
        let mut b = DMatrix::zeros(6, 2);
        let mut acc_row = [[0.0; 6]; 2];
        let mut acc_u = [0.0; 2];
        for j in 0..2 {
            let (g, p) = (self.actuator_gain[j], self.actuator_pole[j]);
            let (k, c, m) = (self.k3[j], self.c3[j], m3[j]);
            let (ia, iy, iv) = (j, 2 + 2 * j, 3 + 2 * j);
            a[(ia, ia)] = -p;
            b[(ia, j)] = g;
            a[(iy, iv)] = 1.0;
            acc_row[j][ia] = (k - c * p) / m;
            acc_row[j][iy] = -k / m;
            acc_row[j][iv] = -c / m;
            acc_u[j] = c * g / m;
            for col in 0..6 {
                a[(iv, col)] = acc_row[j][col];
            }
            b[(iv, j)] = acc_u[j];
        }
        let mut c = DMatrix::zeros(4, 6);
        let mut d = DMatrix::zeros(4, 2);
        c[(0, 0)] = 1.0;
        c[(1, 1)] = 1.0;
        for j in 0..2 {
            for i in 0..2 {
                for col in 0..6 {
                    c[(2 + j, col)] += me[j][i] * acc_row[i][col];
                }
                d[(2 + j, i)] += me[j][i] * acc_u[i];
            }
        }
        StateSpace::new(a, b, c, d, TimeBase::Continuous)
    }

    /// The emulated system's strut velocities under perfect synchronization (`z2 = z1`): both
    /// wheels (eqs. (3)-(4)) carrying the body of Table II as one rigid body (mass `m3`,
    /// pitch inertia `J`) on the two struts, without the actuators. Inputs `d` (m), outputs
    /// `v_j = w_j' - y_b3j'` (m/s, the strut base's velocity relative to the body end:
    /// positive when the strut compresses).
    ///
    /// States `[w1, x1, w2, x2, y_b31, v_b31, y_b32, v_b32]` with `w_j' = x_j + (c_j/m_j) d_j`
    /// (the tyre damper's `d'` absorbed as in [`QmBlocks::g1`]); strut forces
    /// `F_j = k3j (w_j - y_b3j) + c3j (w_j' - y_b3j')`,
    /// `m_j w_j'' = k_j (d_j - w_j) + c_j (d_j' - w_j') - F_j` and
    /// `M_e [y_b31''; y_b32''] = F` with the end-point inertia `M_e = [[P2, P3], [P3, P1]]` of
    /// eqs. (5)-(6), which is exactly the rigid body seen at its two ends. (The design model's
    /// `G0` decouples the ends into `m31`, `m32`; here the coupling is kept, since the point
    /// is to predict when the real struts' friction and damping switch.) Used by the
    /// composite law's velocity channels.
    pub fn strut_velocity_model(&self) -> Result<StateSpace, LtiError> {
        let (p1, p2, p3) = self.p_coeffs();
        let det = p2 * p1 - p3 * p3;
        let me_inv = [[p1 / det, -p3 / det], [-p3 / det, p2 / det]];
        let nx = 8;
        let ncol = nx + 2;
        // Rows over [states | d] of w_j', F_j and y_b3j''.
        let mut wd = [vec![0.0; ncol], vec![0.0; ncol]];
        let mut force = [vec![0.0; ncol], vec![0.0; ncol]];
        for j in 0..2 {
            let (cw, mw) = (self.c_wheel[j], self.m_wheel[j]);
            let (iw, ix, iy, iv) = (2 * j, 2 * j + 1, 4 + 2 * j, 5 + 2 * j);
            wd[j][ix] = 1.0;
            wd[j][nx + j] = cw / mw;
            let (k3, c3) = (self.k3[j], self.c3[j]);
            for col in 0..ncol {
                force[j][col] = c3 * wd[j][col];
            }
            force[j][iw] += k3;
            force[j][iy] -= k3;
            force[j][iv] -= c3;
        }
        let mut a = DMatrix::zeros(nx, nx);
        let mut b = DMatrix::zeros(nx, 2);
        let mut c = DMatrix::zeros(2, nx);
        let mut d = DMatrix::zeros(2, 2);
        for j in 0..2 {
            let (kw, cw, mw) = (self.k_wheel[j], self.c_wheel[j], self.m_wheel[j]);
            let (iw, ix, iy, iv) = (2 * j, 2 * j + 1, 4 + 2 * j, 5 + 2 * j);
            // w' = x + (c/m) d
            a[(iw, ix)] = 1.0;
            b[(iw, j)] = cw / mw;
            // x' = w'' - (c/m) d' = (k d - k w - c x - (c^2/m) d - F) / m
            a[(ix, iw)] = -kw / mw;
            a[(ix, ix)] = -cw / mw;
            b[(ix, j)] = kw / mw - (cw / mw) * (cw / mw);
            for col in 0..nx {
                a[(ix, col)] -= force[j][col] / mw;
            }
            for col in 0..2 {
                b[(ix, col)] -= force[j][nx + col] / mw;
            }
            // y_b' = v_b, v_b' = (M_e^-1 F)_j
            a[(iy, iv)] = 1.0;
            for i in 0..2 {
                for col in 0..nx {
                    a[(iv, col)] += me_inv[j][i] * force[i][col];
                }
                for col in 0..2 {
                    b[(iv, col)] += me_inv[j][i] * force[i][nx + col];
                }
            }
            // v_j = w_j' - v_b3j
            for col in 0..nx {
                c[(j, col)] = wd[j][col];
            }
            c[(j, iv)] -= 1.0;
            d[(j, j)] = wd[j][nx + j];
        }
        StateSpace::new(a, b, c, d, TimeBase::Continuous)
    }

    /// Direct evaluation of the paper's transfer-function matrices `(G0, G1, G2)` at a complex
    /// frequency `s` (eqs. (3)-(10)), independent of any realization: the reference for tests.
    /// Returns `[G0, G1, G2]`.
    pub fn transfer_matrices(&self, s: Complex<f64>) -> [DMatrix<Complex<f64>>; 3] {
        let (p1, p2, p3) = self.p_coeffs();
        let m3 = [self.m31(), self.m32()];
        let one = Complex::new(1.0, 0.0);
        let gyd = |j: usize| {
            (s * self.c_wheel[j] + self.k_wheel[j])
                / (s * s * self.m_wheel[j] + s * self.c_wheel[j] + self.k_wheel[j])
        };
        let gyf =
            |j: usize| one / (s * s * self.m_wheel[j] + s * self.c_wheel[j] + self.k_wheel[j]);
        let g3 = |j: usize| {
            (s * self.c3[j] + self.k3[j]) / (s * s * m3[j] + s * self.c3[j] + self.k3[j])
        };
        let ga = |j: usize| one * self.actuator_gain[j] / (s + self.actuator_pole[j]);
        let pm = [[p2, p3], [p3, p1]];
        let mut g0 = DMatrix::zeros(2, 2);
        let mut g1 = DMatrix::zeros(2, 2);
        let mut g2 = DMatrix::zeros(2, 2);
        for i in 0..2 {
            g1[(i, i)] = gyd(i);
            g2[(i, i)] = ga(i);
            for j in 0..2 {
                g0[(i, j)] = gyf(i) * pm[i][j] * s * s * g3(j) * ga(j);
            }
        }
        [g0, g1, g2]
    }
}
