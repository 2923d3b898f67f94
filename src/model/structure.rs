//! Component substructures: a linear structural model `M ẍ + C ẋ + K x = -M ι a_g - P f`
//! partitioned at its interface DOFs into a numerical substructure and a physical specimen.
//!
//! # Conventions
//! - `x` (m): DOF displacements relative to the ground; `a_g` (m/s²): the excitations (ground
//!   accelerations), one column of the influence matrix `ι` each (default: one excitation,
//!   `ι = 1`, every DOF moves with the ground).
//! - `f` (N): the interface forces, one per interface DOF, the force of the specimen on the
//!   structure with the sign of a restoring force (a spring specimen gives `f = k_e x_i`);
//!   `P` (n x n_if) selects the interface DOFs.
//! - The specimen (mass `m_e`, damping `c_e`, stiffness `k_e` at each interface DOF) is part of
//!   the reference structure `M, C, K` and is removed from the numerical substructure:
//!   `M_N = M - P M_e Pᵀ`, `C_N = C - P C_e Pᵀ`, `K_N = K - P K_e Pᵀ` (Silva et al. 2020, the
//!   vRTHS benchmark), while the load keeps the full mass, `-M ι a_g`.
//!
//! # Realizations (state `[x; ẋ]`, continuous, strictly proper)
//! - [`PartitionedStructure::numerical`]: inputs `[a_g; f]`, outputs the displacements ordered
//!   interface DOFs first, then the others in increasing DOF order:
//!   `ẍ = M_N⁻¹ (-M ι a_g - C_N ẋ - K_N x - P f)`.
//! - [`PartitionedStructure::reference`]: the unpartitioned structure (`M, C, K`) driven by
//!   `a_g`, same output order: the emulated system the DSS test reproduces when the transfer
//!   system is perfect.
//!
//! With a physical substructure `u -> [x_s; f]` (a transfer system acting on the specimen) the
//! DSS blocks of eq. (1) follow ([`PartitionedStructure::dss_blocks`]): `z1` = the interface
//! displacements, `z2 = x_s`, `y = z1 - z2 = G1 a_g - G0 u - G2 u` with `G1` = the numerical
//! substructure from `a_g` to `z1`, `G0` = the force channel `u -> f` in series with the
//! numerical substructure driven by `+f` (the minus sign of `-P f` is `G0`'s sign in (1)), and
//! `G2` = the transfer system's `u -> x_s`.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite};
use crate::lti::{LtiError, StateSpace, TimeBase};

/// A structural model as a scenario gives it (`[components.numerical]` with
/// `kind = "structure"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StructureConfig {
    /// Mass matrix (kg), n x n, symmetric positive definite.
    pub m: Vec<Vec<f64>>,
    /// Damping matrix (N s/m), n x n, symmetric positive semidefinite.
    pub c: Vec<Vec<f64>>,
    /// Stiffness matrix (N/m), n x n, symmetric positive definite.
    pub k: Vec<Vec<f64>>,
    /// Excitation influence matrix `ι`, one row per DOF and one column per excitation; default
    /// a single excitation acting on every DOF (`ι = [1; ...; 1]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub influence: Option<Vec<Vec<f64>>>,
    /// Interface DOFs, numbered from 1 (floor 1 = DOF 1), at least one, no repeats.
    pub interface_dofs: Vec<usize>,
    /// Whether the specimen's `m_e, c_e, k_e` are part of `M, C, K` and are to be removed from
    /// the numerical substructure (the benchmark's `M_N = M - M_e`; default true).
    #[serde(default = "yes")]
    pub subtract_specimen: bool,
}

fn yes() -> bool {
    true
}

/// The specimen at each interface DOF: mass (kg), damping (N s/m), stiffness (N/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpecimenShare {
    /// Mass `m_e` (kg).
    pub m: f64,
    /// Damping `c_e` (N s/m).
    pub c: f64,
    /// Stiffness `k_e` (N/m).
    pub k: f64,
}

/// A validated structure with its partition: the numerical substructure's and the reference
/// structure's matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct PartitionedStructure {
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    m_n: DMatrix<f64>,
    c_n: DMatrix<f64>,
    k_n: DMatrix<f64>,
    influence: DMatrix<f64>,
    /// Interface DOFs, 0-based.
    interface: Vec<usize>,
    /// Output order: interface DOFs first, then the others (0-based DOF indices).
    order: Vec<usize>,
}

/// `rows` as an `n x ncols` matrix of finite values; errors name `name[i]` / `name[i][j]`.
pub(crate) fn matrix(
    name: &str,
    rows: &[Vec<f64>],
    n: usize,
    ncols: usize,
) -> Result<DMatrix<f64>, ConfigError> {
    if rows.len() != n {
        return Err(ConfigError::new(
            name,
            format!("must have {n} rows, got {}", rows.len()),
        ));
    }
    let mut out = DMatrix::zeros(n, ncols);
    for (i, r) in rows.iter().enumerate() {
        if r.len() != ncols {
            return Err(ConfigError::new(
                format!("{name}[{i}]"),
                format!("must have {ncols} entries, got {}", r.len()),
            ));
        }
        for (j, v) in r.iter().enumerate() {
            finite(&format!("{name}[{i}][{j}]"), *v)?;
            out[(i, j)] = *v;
        }
    }
    Ok(out)
}

/// Symmetric to a relative `1e-10` of its largest entry, then definiteness from the
/// symmetric eigenvalues (`> 0`, or `>= -1e-12 ‖A‖` for semidefinite).
fn check_symmetric(name: &str, a: &DMatrix<f64>, definite: bool) -> Result<(), ConfigError> {
    let scale = a.amax();
    let n = a.nrows();
    for i in 0..n {
        for j in (i + 1)..n {
            if (a[(i, j)] - a[(j, i)]).abs() > 1e-10 * scale.max(f64::MIN_POSITIVE) {
                return Err(ConfigError::new(
                    format!("{name}[{i}][{j}]"),
                    format!(
                        "the matrix must be symmetric: {name}[{i}][{j}] = {} but {name}[{j}][{i}] = {}",
                        a[(i, j)],
                        a[(j, i)]
                    ),
                ));
            }
        }
    }
    let sym = (a + a.transpose()) * 0.5;
    let min = sym
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if definite && min <= 1e-12 * scale {
        return Err(ConfigError::new(
            name,
            format!("must be positive definite, its smallest eigenvalue is {min:.6e}"),
        ));
    }
    if !definite && min < -1e-12 * scale {
        return Err(ConfigError::new(
            name,
            format!("must be positive semidefinite, its smallest eigenvalue is {min:.6e}"),
        ));
    }
    Ok(())
}

impl StructureConfig {
    /// Number of DOFs (rows of `m`).
    pub fn n_dofs(&self) -> usize {
        self.m.len()
    }

    /// Number of excitations (columns of the influence matrix).
    pub fn n_excitations(&self) -> usize {
        self.influence
            .as_ref()
            .and_then(|i| i.first().map(Vec::len))
            .unwrap_or(1)
    }

    /// Checks shapes, symmetry and definiteness and forms the partition with the specimen
    /// `specimen` at every interface DOF; key paths are relative to this section (`m[0][1]`,
    /// `interface_dofs[0]`); `specimen_key` names where the specimen comes from in messages.
    ///
    /// # Errors
    /// [`ConfigError`] naming the key: a non-square or non-symmetric matrix, `M` or `K` not
    /// positive definite, `C` indefinite, an interface DOF out of range or repeated, or a
    /// specimen larger than its structure entry (`M_N` not positive definite, `k_e > K11`,
    /// `K_N` or `C_N` indefinite).
    pub fn partition(
        &self,
        specimen: SpecimenShare,
        specimen_key: &str,
    ) -> Result<PartitionedStructure, ConfigError> {
        let n = self.n_dofs();
        if n == 0 {
            return Err(ConfigError::new("m", "must be a non-empty square matrix"));
        }
        let m = matrix("m", &self.m, n, n)?;
        let c = matrix("c", &self.c, n, n)?;
        let k = matrix("k", &self.k, n, n)?;
        check_symmetric("m", &m, true)?;
        check_symmetric("c", &c, false)?;
        check_symmetric("k", &k, true)?;
        let influence = match &self.influence {
            None => DMatrix::from_element(n, 1, 1.0),
            Some(rows) => {
                let nd = rows.first().map(Vec::len).unwrap_or(0);
                if nd == 0 {
                    return Err(ConfigError::new(
                        "influence",
                        format!("must be a {n} x n_excitations matrix with at least one column"),
                    ));
                }
                matrix("influence", rows, n, nd)?
            }
        };
        if self.interface_dofs.is_empty() {
            return Err(ConfigError::new(
                "interface_dofs",
                "list at least one interface DOF (numbered from 1)",
            ));
        }
        let mut interface = Vec::with_capacity(self.interface_dofs.len());
        for (i, &dof) in self.interface_dofs.iter().enumerate() {
            if dof == 0 || dof > n {
                return Err(ConfigError::new(
                    format!("interface_dofs[{i}]"),
                    format!("DOF {dof} is out of range: the structure has DOFs 1..={n}"),
                ));
            }
            if interface.contains(&(dof - 1)) {
                return Err(ConfigError::new(
                    format!("interface_dofs[{i}]"),
                    format!("DOF {dof} is listed twice"),
                ));
            }
            interface.push(dof - 1);
        }
        let (mut m_n, mut c_n, mut k_n) = (m.clone(), c.clone(), k.clone());
        if self.subtract_specimen {
            for &i in &interface {
                m_n[(i, i)] -= specimen.m;
                c_n[(i, i)] -= specimen.c;
                k_n[(i, i)] -= specimen.k;
                if m_n[(i, i)] <= 0.0 {
                    return Err(ConfigError::new(
                        specimen_key,
                        format!(
                            "the specimen mass {} kg is not smaller than the structure's m[{i}][{i}] = {} kg: \
                             the numerical substructure would have a non-positive mass",
                            specimen.m,
                            m[(i, i)]
                        ),
                    ));
                }
            }
            for &i in &interface {
                if k_n[(i, i)] < 0.0 {
                    return Err(ConfigError::new(
                        format!("{specimen_key}.k_e"),
                        format!(
                            "the specimen stiffness {} N/m is larger than the structure's k[{i}][{i}] = {} N/m: \
                             the numerical substructure would have a negative stiffness (k_e <= K11 is required)",
                            specimen.k,
                            k[(i, i)]
                        ),
                    ));
                }
            }
            check_symmetric("m", &m_n, true).map_err(|e| {
                ConfigError::new(
                    specimen_key,
                    format!("with the specimen removed, {}", e.problem),
                )
            })?;
            // the partition identities M = M_N + M_e, K = K_N + K_e, C = C_N + C_e leave a
            // numerical substructure that is a structure: K_N, C_N positive semidefinite
            check_symmetric("k", &k_n, false).map_err(|e| {
                ConfigError::new(
                    format!("{specimen_key}.k_e"),
                    format!("with the specimen removed, the stiffness {}", e.problem),
                )
            })?;
            check_symmetric("c", &c_n, false).map_err(|e| {
                ConfigError::new(
                    specimen_key,
                    format!("with the specimen removed, the damping {}", e.problem),
                )
            })?;
        }
        let mut order = interface.clone();
        order.extend((0..n).filter(|i| !interface.contains(i)));
        Ok(PartitionedStructure {
            m,
            c,
            k,
            m_n,
            c_n,
            k_n,
            influence,
            interface,
            order,
        })
    }
}

impl PartitionedStructure {
    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.m.nrows()
    }
    /// Number of excitations.
    pub fn n_excitations(&self) -> usize {
        self.influence.ncols()
    }
    /// Number of interface DOFs.
    pub fn n_interface(&self) -> usize {
        self.interface.len()
    }
    /// Interface DOFs, 0-based.
    pub fn interface(&self) -> &[usize] {
        &self.interface
    }
    /// The output order of the realizations (0-based DOFs, interface first).
    pub fn output_order(&self) -> &[usize] {
        &self.order
    }
    /// The numerical substructure's `M_N, C_N, K_N`.
    pub fn numerical_matrices(&self) -> (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>) {
        (&self.m_n, &self.c_n, &self.k_n)
    }
    /// The reference structure's `M, C, K`.
    pub fn reference_matrices(&self) -> (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>) {
        (&self.m, &self.c, &self.k)
    }

    /// `[x; ẋ]` realization of `mass ẍ + damp ẋ + stiff x = loads` with the given load
    /// matrix (n x inputs) and the displacement outputs in [`Self::output_order`].
    fn realize(
        &self,
        mass: &DMatrix<f64>,
        damp: &DMatrix<f64>,
        stiff: &DMatrix<f64>,
        loads: &DMatrix<f64>,
    ) -> Result<StateSpace, LtiError> {
        let n = self.n_dofs();
        let chol = mass.clone().cholesky().ok_or(LtiError::Dimension {
            what: "structure mass matrix",
            expected: "positive definite".into(),
            got: "not positive definite".into(),
        })?;
        let (mk, mc, ml) = (chol.solve(stiff), chol.solve(damp), chol.solve(loads));
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-mk));
        a.view_mut((n, n), (n, n)).copy_from(&(-mc));
        let mut b = DMatrix::zeros(2 * n, loads.ncols());
        b.view_mut((n, 0), (n, loads.ncols())).copy_from(&ml);
        let mut c = DMatrix::zeros(n, 2 * n);
        for (row, &dof) in self.order.iter().enumerate() {
            c[(row, dof)] = 1.0;
        }
        let d = DMatrix::zeros(n, loads.ncols());
        StateSpace::new(a, b, c, d, TimeBase::Continuous)
    }

    /// The numerical substructure (module docs): inputs `[a_g; f]`, outputs all displacements
    /// (interface first), `2 n` states `[x; ẋ]`.
    ///
    /// # Errors
    /// [`LtiError`] if the matrices cannot be realized.
    pub fn numerical(&self) -> Result<StateSpace, LtiError> {
        let (n, nd, ni) = (self.n_dofs(), self.n_excitations(), self.n_interface());
        let mut loads = DMatrix::zeros(n, nd + ni);
        loads
            .view_mut((0, 0), (n, nd))
            .copy_from(&(-(&self.m * &self.influence)));
        for (j, &dof) in self.interface.iter().enumerate() {
            loads[(dof, nd + j)] = -1.0;
        }
        self.realize(&self.m_n, &self.c_n, &self.k_n, &loads)
    }

    /// The reference structure (module docs): inputs `a_g`, outputs all displacements
    /// (interface first), `2 n` states `[x; ẋ]`.
    ///
    /// # Errors
    /// [`LtiError`] if the matrices cannot be realized.
    pub fn reference(&self) -> Result<StateSpace, LtiError> {
        let loads = -(&self.m * &self.influence);
        self.realize(&self.m, &self.c, &self.k, &loads)
    }

    /// The DSS blocks of eq. (1) for a physical substructure `physical: u -> [x_s; f]`
    /// (`n_if` inputs, `2 n_if` outputs, strictly proper): `(G0, G1, G2)` (module docs).
    ///
    /// # Errors
    /// [`LtiError::Dimension`] when the physical substructure's shape does not fit the
    /// interface, or a realization error.
    pub fn dss_blocks(
        &self,
        physical: &StateSpace,
    ) -> Result<(StateSpace, StateSpace, StateSpace), LtiError> {
        dss_blocks_of(&self.numerical()?, self.n_excitations(), physical)
    }
}

/// The DSS blocks `(G0, G1, G2)` of a numerical substructure `numerical` (inputs
/// `[a_g (n_exc); f (n_if)]`, the first `n_if` outputs the interface displacements, `f`
/// entering with the sign of a restoring force) coupled to `physical: u -> [x_s; f]`
/// (module docs).
///
/// # Errors
/// [`LtiError::Dimension`] when the shapes do not fit.
pub fn dss_blocks_of(
    numerical: &StateSpace,
    n_exc: usize,
    physical: &StateSpace,
) -> Result<(StateSpace, StateSpace, StateSpace), LtiError> {
    let ni = physical.n_inputs();
    if physical.n_outputs() != 2 * ni || numerical.n_inputs() != n_exc + ni {
        return Err(LtiError::Dimension {
            what: "component DSS: physical substructure u -> [x_s; f]",
            expected: format!(
                "{} inputs and {} outputs for a numerical substructure with {} force inputs",
                numerical.n_inputs().saturating_sub(n_exc),
                2 * numerical.n_inputs().saturating_sub(n_exc),
                numerical.n_inputs().saturating_sub(n_exc)
            ),
            got: format!("{ni} inputs, {} outputs", physical.n_outputs()),
        });
    }
    if numerical.n_outputs() < ni {
        return Err(LtiError::Dimension {
            what: "component DSS: numerical substructure outputs",
            expected: format!("at least the {ni} interface displacements"),
            got: format!("{}", numerical.n_outputs()),
        });
    }
    let iface: Vec<usize> = (0..ni).collect();
    let at_interface = numerical.select_outputs(&iface)?;
    let g1 = at_interface.select_inputs(&(0..n_exc).collect::<Vec<_>>())?;
    let force_in: Vec<usize> = (n_exc..n_exc + ni).collect();
    let from_force = at_interface.select_inputs(&force_in)?.negate();
    let forces = physical.select_outputs(&(ni..2 * ni).collect::<Vec<_>>())?;
    let g0 = forces.series(&from_force)?;
    let g2 = physical.select_outputs(&iface)?;
    Ok((g0, g1, g2))
}

/// The interface displacement, velocity and acceleration of a numerical substructure from its
/// continuous realization `(A, B, C)` with `C B = 0` on the interface rows: `x_i = C_i x`,
/// `ẋ_i = C_i A x`, `ẍ_i = C_i A² x + C_i A B v` for inputs `v`. Used by the ideal transfer
/// system, whose specimen follows `x_i` exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct InterfaceKinematics {
    /// Rows `C_i` (displacement), n_if x n.
    pub disp: DMatrix<f64>,
    /// Rows `C_i A` (velocity).
    pub vel: DMatrix<f64>,
    /// Rows `C_i A²` (acceleration from the state).
    pub acc_state: DMatrix<f64>,
    /// Rows `C_i A B` (acceleration from the inputs).
    pub acc_input: DMatrix<f64>,
}

impl InterfaceKinematics {
    /// For the first `n_if` outputs of `numerical` (continuous).
    ///
    /// # Errors
    /// [`LtiError::Dimension`] when the interface outputs have a direct or first-order path
    /// from the inputs (`D ≠ 0` or `C_i B ≠ 0`: not displacements of a mechanical system).
    pub fn new(numerical: &StateSpace, n_if: usize) -> Result<Self, LtiError> {
        let (a, b) = (numerical.a(), numerical.b());
        let ci = numerical.c().rows(0, n_if).into_owned();
        let scale = (ci.amax() * a.amax() * b.amax()).max(f64::MIN_POSITIVE);
        let cb = &ci * b;
        if numerical.d().rows(0, n_if).amax() != 0.0 || cb.amax() > 1e-12 * scale {
            return Err(LtiError::Dimension {
                what: "ideal transfer system: interface outputs",
                expected: "displacements (relative degree 2: D = 0 and C B = 0)".into(),
                got: format!("max |C B| = {:.3e}", cb.amax()),
            });
        }
        let vel = &ci * a;
        let acc_state = &vel * a;
        let acc_input = &vel * b;
        Ok(Self {
            disp: ci,
            vel,
            acc_state,
            acc_input,
        })
    }

    /// `(x_i, ẋ_i, ẍ_i)` of interface `i` for the state `x` and inputs `v`.
    pub fn at(&self, i: usize, x: &DVector<f64>, v: &[f64]) -> (f64, f64, f64) {
        let xs = x.as_slice();
        let (d, vel) = self.displacement_velocity(i, xs);
        (
            d,
            vel,
            row(&self.acc_state, i, xs) + row(&self.acc_input, i, v),
        )
    }

    /// `(x_i, ẋ_i)` of interface `i` for the state `x` (no input needed).
    pub fn displacement_velocity(&self, i: usize, x: &[f64]) -> (f64, f64) {
        (row(&self.disp, i, x), row(&self.vel, i, x))
    }
}

/// Row `i` of `m` times `z`, summed in index order.
fn row(m: &DMatrix<f64>, i: usize, z: &[f64]) -> f64 {
    z.iter().enumerate().map(|(j, zj)| m[(i, j)] * zj).sum()
}
