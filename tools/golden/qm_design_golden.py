#!/usr/bin/env python3
"""Golden values for the LQR/Kalman 2-DOF DSS design (paper Sec. II-B, III-A, IV-A).

Generates ``tests/golden/qm_design.json`` with numpy 2.1.3 / scipy 1.14.1 / python-control
0.10.1 (pins in tools/golden/requirements.txt). Run from the repository root:

    python3 tools/golden/qm_design_golden.py

The output is deterministic (fixed seed, fixed grids); rerunning reproduces the file
byte for byte on the same library versions.

Two cases
---------
``qm``  (top level of the JSON): the quasi-motorcycle SiM DSS with Table II parameters.
    G1 = diag(G_yd1, G_yd2)                                       (4 states)
    G2 = G_A = diag(G_A1, G_A2), G_Aj = 43.6/(s + 37.6)           (2 states)
    G0 = G_I G_A = diag(G_yf) [[P2, P3], [P3, P1]] s^2 diag(G31 G_A1, G32 G_A2)  (10 states)
    with G_ydj = (c_j s + k_j)/(m_j s^2 + c_j s + k_j), G_yfj = 1/(m_j s^2 + c_j s + k_j),
    G_3j = (c3j s + k3j)/(m3j s^2 + c3j s + k3j), m3j = m3 L_j / L,
    P1 = (m3 L1^2 + J)/L^2, P2 = (m3 L2^2 + J)/L^2, P3 = (m3 L1 L2 - J)/L^2.
``msd`` (key "msd"): a SISO mass-spring-damper DSS, defined by transfer functions whose
    numerator/denominator coefficient lists (highest power first) are stored in the JSON:
    G1 = (c s + k)/(m s^2 + c s + k)                       (base-excited numerical mass)
    G2 = a/(s + a)                                         (actuator, a = 20 rad/s)
    G0 = m_p s^2 a / ((m s^2 + c s + k)(s + a))            (inertial force of a physical
                                                            mass m_p on the actuator, fed
                                                            back onto the numerical mass)
    with m = 1 kg, k = 1000 N/m, c = 10 N s/m, m_p = 0.2 kg.

Design (both cases; the realizations are hand-written in physical coordinates, checked
against direct transfer-function evaluation):
    augmented system (36): Abar = blkdiag(A0, A1, A2), Bbar_u = [B0; 0; B2],
        Bbar_d = [0; B1; 0], Cbar = [-C0, C1, -C2];
    LQR: Q = Cbar^T Cbar, R = 0.01 I, K = R^-1 Bbar_u^T X,
        Abar^T X + X Abar - X Bbar_u R^-1 Bbar_u^T X + Q = 0
        (scipy.linalg.solve_continuous_are, then two Newton-Kleinman steps);
    Kalman: process noise through Bbar_u, Qn = I, Rn = 0.25 I, L = Y Cbar^T Rn^-1,
        Abar Y + Y Abar^T - Y Cbar^T Rn^-1 Cbar Y + Bbar_u Qn Bbar_u^T = 0;
    controller (39) (typo read as B_cy = L, C_c = -K): A_c = Abar - L Cbar - Bbar_u K,
        K_y ~ (A_c, L, -K, 0), K_d ~ (A_c, Bbar_d, -K, 0), u = K_d d + K_y y;
    closed loop (12), state [x_p; xh], inputs (d, -u_f), output y:
        A = [[Abar, -Bbar_u K], [L Cbar, A_c]], B_d = [[Bbar_d], [Bbar_d]],
        B_u = [[-Bbar_u], [0]], C = [Cbar, 0].

JSON layout (same for the top level and for "msd")
--------------------------------------------------
    {
      "generator": {"script", "numpy", "scipy", "control", "seed"},   # top level only
      "msd": {...the same layout for the SISO case...},               # top level only
      "description": str,
      "parameters": {name: value, ...},               # SI units
      "transfer_functions": {...}                      # msd only: {"G1": {"num": [...],
                                                       #  "den": [...]}, "G0": ..., "G2": ...}
      "dims": {"n0", "n1", "n2", "n_aug", "n_cl", "n_u", "n_d", "n_y"},
      "freq_hz": [f_0, ..., f_{F-1}],                  # Hz; s = j 2 pi f
      "systems": {
         "K_y" | "K_d" | "G1" | "Gu" | "G0" | "G2" | "GCL_d" | "GCL_uf": {
             "re": [F x n_out x n_in nested lists], "im": [same]
         }
      },                                               # response at s = j 2 pi freq_hz[i]
                                                       # "Gu" = G0 + G2; "GCL_d": d -> y,
                                                       # "GCL_uf": (-u_f) -> y of (12)
      "poles": {"lqr": eig(Abar - Bbar_u K), "kalman": eig(Abar - L Cbar),
                "closed_loop": eig(A of (12))},        # each {"re": [...], "im": [...]},
                                                       # sorted by real part, then imag
      "C_Bu": [[...]],                                 # C B_u of (12) (invariant)
      "realization": {"A0","B0","C0","A1","B1","C1","A2","B2","C2"},  # the coordinates
                                                       # used here (row-major nested lists)
      "gains": {"K": [[...]], "L": [[...]]},           # realization-dependent, valid only
                                                       # for "realization" above
      "checks": {"care_residual_rel", "kalman_care_residual_rel",
                 "realization_tf_rel_err": {"G0","G1","G2"},
                 "newton_refinement_rel_change": {"K", "L"},
                 "lqr_vs_control_lqr_rel", "lqe_vs_control_lqe_rel",
                 "gcl_vs_tf_formula_rel": {"GCL_d", "GCL_uf"},
                 "separation_pole_max_abs_dev",   # closed-loop poles vs LQR U Kalman poles
                 "similarity_max_rel_dev": {"K_y", "K_d", "GCL_d", "GCL_uf"},
                 "similarity_gain_change_rel": {"K", "L"},
                 "similarity_transform_cond": [cond(T0), cond(T1), cond(T2)],
                 "similarity_closed_loop_pole_max_abs_dev"}
    }
Relative residuals: ||res||_F / (||A^T X||_F + ||X A||_F + ||X B R^-1 B^T X||_F + ||Q||_F).
"""

import json
import os
import sys

import control
import numpy as np
import scipy
import scipy.linalg as sla

SEED = 20240611
REL_TOL_REALIZATION = 1e-10
REL_TOL_SIMILARITY = 1e-8

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "golden",
                   "qm_design.json")


# --------------------------------------------------------------------------------------
# generic helpers
# --------------------------------------------------------------------------------------
def freqresp(a, b, c, d, s):
    """C (sI - A)^-1 B + D at the complex frequency s."""
    n = a.shape[0]
    return c @ np.linalg.solve(s * np.eye(n) - a, b) + d


def rel_err(x, ref):
    return float(np.linalg.norm(x - ref) / np.linalg.norm(ref))


def care_residual_rel(a, b, q, r, x):
    """Relative residual of A^T X + X A - X B R^-1 B^T X + Q = 0."""
    g = x @ b @ np.linalg.solve(r, b.T) @ x
    res = a.T @ x + x @ a - g + q
    scale = (np.linalg.norm(a.T @ x) + np.linalg.norm(x @ a) + np.linalg.norm(g)
             + np.linalg.norm(q))
    return float(np.linalg.norm(res) / scale)


def newton_kleinman(a, b, q, r, x, steps=2):
    """Refine a stabilizing CARE solution by Newton-Kleinman steps (Kleinman 1968):
    (A - B K)^T X+ + X+ (A - B K) + Q + K^T R K = 0 with K = R^-1 B^T X (Bartels-Stewart).

    The part of K acting on the states that u cannot reach (x1, i.e. what K_d sees) is
    sensitive to the accuracy of X; two steps make it agree across realizations."""
    for _ in range(steps):
        k = np.linalg.solve(r, b.T @ x)
        ak = a - b @ k
        x = sla.solve_continuous_lyapunov(ak.T, -(q + k.T @ r @ k))
        x = 0.5 * (x + x.T)
    return x


def sorted_eig(m):
    ev = np.linalg.eigvals(m)
    # round the sort keys so conjugate pairs order deterministically (-imag first)
    order = np.lexsort((np.round(ev.imag, 9), np.round(ev.real, 9)))
    ev = ev[order]
    return {"re": ev.real.tolist(), "im": ev.imag.tolist()}


def blkdiag(*ms):
    return sla.block_diag(*ms)


def tolist(m):
    return np.asarray(m, dtype=float).tolist()


# --------------------------------------------------------------------------------------
# design (36)-(39) and closed loop (12)
# --------------------------------------------------------------------------------------
def design(blocks):
    """blocks = ((A0,B0,C0), (A1,B1,C1), (A2,B2,C2)). Returns a dict of design matrices."""
    (a0, b0, c0), (a1, b1, c1), (a2, b2, c2) = blocks
    n0, n1, n2 = a0.shape[0], a1.shape[0], a2.shape[0]
    nu, nd, ny = b0.shape[1], b1.shape[1], c0.shape[0]
    abar = blkdiag(a0, a1, a2)
    bu = np.vstack([b0, np.zeros((n1, nu)), b2])
    bd = np.vstack([np.zeros((n0, nd)), b1, np.zeros((n2, nd))])
    cbar = np.hstack([-c0, c1, -c2])
    q = cbar.T @ cbar
    r = 0.01 * np.eye(nu)
    x0 = sla.solve_continuous_are(abar, bu, q, r)
    x = newton_kleinman(abar, bu, q, r, x0)
    k = np.linalg.solve(r, bu.T @ x)
    qn = np.eye(nu)
    rn = 0.25 * np.eye(ny)
    y0 = sla.solve_continuous_are(abar.T, cbar.T, bu @ qn @ bu.T, rn)
    y = newton_kleinman(abar.T, cbar.T, bu @ qn @ bu.T, rn, y0)
    l = y @ cbar.T @ np.linalg.inv(rn)
    refine = {"K": rel_err(np.linalg.solve(r, bu.T @ x0), k),
              "L": rel_err(y0 @ cbar.T @ np.linalg.inv(rn), l)}
    ac = abar - l @ cbar - bu @ k
    n = abar.shape[0]
    a_cl = np.block([[abar, -bu @ k], [l @ cbar, ac]])
    bd_cl = np.vstack([bd, bd])
    bu_cl = np.vstack([-bu, np.zeros((n, nu))])
    c_cl = np.hstack([cbar, np.zeros((ny, n))])
    return dict(abar=abar, bu=bu, bd=bd, cbar=cbar, q=q, r=r, x=x, k=k, qn=qn, rn=rn, y=y,
                l=l, ac=ac, a_cl=a_cl, refine=refine, bd_cl=bd_cl, bu_cl=bu_cl, c_cl=c_cl,
                dims=dict(n0=n0, n1=n1, n2=n2, n_aug=n, n_cl=2 * n, n_u=nu, n_d=nd, n_y=ny))


def responses(blocks, dz, s):
    """All requested frequency responses at complex frequency s."""
    (a0, b0, c0), (a1, b1, c1), (a2, b2, c2) = blocks
    ac, l, k, bd = dz["ac"], dz["l"], dz["k"], dz["bd"]
    ny, nu = c0.shape[0], b0.shape[1]
    nd = b1.shape[1]
    g0 = freqresp(a0, b0, c0, np.zeros((ny, nu)), s)
    g1 = freqresp(a1, b1, c1, np.zeros((ny, nd)), s)
    g2 = freqresp(a2, b2, c2, np.zeros((ny, nu)), s)
    ky = freqresp(ac, l, -k, np.zeros((nu, ny)), s)
    kd = freqresp(ac, bd, -k, np.zeros((nu, nd)), s)
    gcl_d = freqresp(dz["a_cl"], dz["bd_cl"], dz["c_cl"], np.zeros((ny, nd)), s)
    gcl_uf = freqresp(dz["a_cl"], dz["bu_cl"], dz["c_cl"], np.zeros((ny, nu)), s)
    return {"K_y": ky, "K_d": kd, "G1": g1, "Gu": g0 + g2, "G0": g0, "G2": g2,
            "GCL_d": gcl_d, "GCL_uf": gcl_uf}


def random_similarity(blocks, rng):
    """Apply x_i = T_i z_i with random well-conditioned T_i (A -> T^-1 A T, ...)."""
    out = []
    conds = []
    for a, b, c in blocks:
        n = a.shape[0]
        t = np.eye(n) + 0.5 * rng.standard_normal((n, n))
        d = np.diag(10.0 ** rng.uniform(-1.0, 1.0, n))
        t = t @ d
        ti = np.linalg.inv(t)
        out.append((ti @ a @ t, ti @ b, c @ t))
        conds.append(float(np.linalg.cond(t)))
    return out, conds


def build_case(blocks, tf_direct, freq_hz, params, description, rng):
    """Run design, all checks, and return the JSON dict of one case."""
    dz = design(blocks)
    dims = dz["dims"]
    s_all = 2j * np.pi * np.asarray(freq_hz)

    # realization vs direct TF evaluation, at the grid and a few extra points
    checks = {"realization_tf_rel_err": {}}
    s_check = np.concatenate([s_all, [0.3 + 2.0j, 5.0 - 40.0j, 1e3j]])
    names = ["G0", "G1", "G2"]
    for name, (a, b, c) in zip(names, blocks):
        worst = 0.0
        for s in s_check:
            g = freqresp(a, b, c, np.zeros((c.shape[0], b.shape[1])), s)
            worst = max(worst, rel_err(g, tf_direct[name](s)))
        assert worst < REL_TOL_REALIZATION, (name, worst)
        checks["realization_tf_rel_err"][name] = worst

    # Riccati residuals and python-control cross-checks
    checks["care_residual_rel"] = care_residual_rel(dz["abar"], dz["bu"], dz["q"], dz["r"],
                                                    dz["x"])
    checks["kalman_care_residual_rel"] = care_residual_rel(
        dz["abar"].T, dz["cbar"].T, dz["bu"] @ dz["qn"] @ dz["bu"].T, dz["rn"], dz["y"])
    assert checks["care_residual_rel"] < 1e-10, checks["care_residual_rel"]
    assert checks["kalman_care_residual_rel"] < 1e-10, checks["kalman_care_residual_rel"]
    k_ctrl, _, _ = control.lqr(dz["abar"], dz["bu"], dz["q"], dz["r"])
    l_ctrl, _, _ = control.lqe(dz["abar"], dz["bu"], dz["cbar"], dz["qn"], dz["rn"])
    checks["newton_refinement_rel_change"] = dz["refine"]
    checks["lqr_vs_control_lqr_rel"] = rel_err(np.asarray(k_ctrl), dz["k"])
    checks["lqe_vs_control_lqe_rel"] = rel_err(np.asarray(l_ctrl), dz["l"])
    assert checks["lqr_vs_control_lqr_rel"] < 1e-8
    assert checks["lqe_vs_control_lqe_rel"] < 1e-8

    # stability
    poles = {"lqr": sorted_eig(dz["abar"] - dz["bu"] @ dz["k"]),
             "kalman": sorted_eig(dz["abar"] - dz["l"] @ dz["cbar"]),
             "closed_loop": sorted_eig(dz["a_cl"])}
    for key, p in poles.items():
        assert max(p["re"]) < 0.0, (key, max(p["re"]))

    # separation principle: eig(A of (12)) = eig(Abar - Bbar_u K) U eig(Abar - L Cbar)
    union = np.concatenate([np.array(poles[k]["re"]) + 1j * np.array(poles[k]["im"])
                            for k in ("lqr", "kalman")])
    cl = np.array(poles["closed_loop"]["re"]) + 1j * np.array(poles["closed_loop"]["im"])
    checks["separation_pole_max_abs_dev"] = float(max(np.min(np.abs(union - p)) for p in cl))
    assert checks["separation_pole_max_abs_dev"] < 1e-6

    c_bu = dz["c_cl"] @ dz["bu_cl"]

    # responses and the transfer-function identities of Sec. III-A
    sys_resp = {name: {"re": [], "im": []} for name in
                ["K_y", "K_d", "G1", "Gu", "G0", "G2", "GCL_d", "GCL_uf"]}
    worst_d = worst_uf = 0.0
    for s in s_all:
        rsp = responses(blocks, dz, s)
        for name, g in rsp.items():
            sys_resp[name]["re"].append(g.real.tolist())
            sys_resp[name]["im"].append(g.imag.tolist())
        ny = rsp["Gu"].shape[0]
        sens = np.linalg.inv(np.eye(ny) + rsp["Gu"] @ rsp["K_y"])
        worst_d = max(worst_d, rel_err(rsp["GCL_d"], sens @ (rsp["G1"] - rsp["Gu"] @ rsp["K_d"])))
        worst_uf = max(worst_uf, rel_err(rsp["GCL_uf"], sens @ rsp["Gu"]))
    checks["gcl_vs_tf_formula_rel"] = {"GCL_d": worst_d, "GCL_uf": worst_uf}
    assert worst_d < 1e-8 and worst_uf < 1e-8, (worst_d, worst_uf)

    # realization independence under a random similarity transform of each block
    blocks_t, conds = random_similarity(blocks, rng)
    dz_t = design(blocks_t)
    dev = {name: 0.0 for name in ["K_y", "K_d", "GCL_d", "GCL_uf"]}
    for s in s_all:
        r0 = responses(blocks, dz, s)
        r1 = responses(blocks_t, dz_t, s)
        for name in dev:
            dev[name] = max(dev[name], rel_err(r1[name], r0[name]))
    assert max(dev.values()) < REL_TOL_SIMILARITY, dev
    checks["similarity_max_rel_dev"] = dev
    checks["similarity_transform_cond"] = conds
    checks["similarity_gain_change_rel"] = {"K": rel_err(dz_t["k"], dz["k"]),
                                            "L": rel_err(dz_t["l"], dz["l"])}
    p_t = sorted_eig(dz_t["a_cl"])
    pole_dev = float(np.max(np.abs(np.array(p_t["re"]) + 1j * np.array(p_t["im"])
                                   - np.array(poles["closed_loop"]["re"])
                                   - 1j * np.array(poles["closed_loop"]["im"]))))
    checks["similarity_closed_loop_pole_max_abs_dev"] = pole_dev

    (a0, b0, c0), (a1, b1, c1), (a2, b2, c2) = blocks
    return {
        "description": description,
        "parameters": params,
        "dims": dims,
        "freq_hz": [float(f) for f in freq_hz],
        "systems": sys_resp,
        "poles": poles,
        "C_Bu": tolist(c_bu),
        "realization": {"A0": tolist(a0), "B0": tolist(b0), "C0": tolist(c0),
                        "A1": tolist(a1), "B1": tolist(b1), "C1": tolist(c1),
                        "A2": tolist(a2), "B2": tolist(b2), "C2": tolist(c2)},
        "gains": {"K": tolist(dz["k"]), "L": tolist(dz["l"])},
        "checks": checks,
    }


# --------------------------------------------------------------------------------------
# QM blocks in physical coordinates
# --------------------------------------------------------------------------------------
QM = dict(m3=229.0, J=62.7, L=1.6, L1=0.8, L2=0.8, k31=34.8e3, k32=39.5e3, c31=717.0,
          c32=970.0, m1=12.3, m2=15.7, k1=384e3, k2=409e3, c1=700.0, c2=816.0,
          ga1=43.6, pa1=37.6, ga2=43.6, pa2=37.6)


def qm_derived(p):
    L = p["L"]
    return dict(m31=p["m3"] * p["L1"] / L, m32=p["m3"] * p["L2"] / L,
                P1=(p["m3"] * p["L1"] ** 2 + p["J"]) / L ** 2,
                P2=(p["m3"] * p["L2"] ** 2 + p["J"]) / L ** 2,
                P3=(p["m3"] * p["L1"] * p["L2"] - p["J"]) / L ** 2)


def qm_blocks(p):
    """Hand-written physical realizations of G0 (10), G1 (4), G2 (2).

    G0 state: [a1, a2, yb1, vb1, yb2, vb2, w1, dw1, w2, dw2]
      a_j   actuator displacement,  a_j' = -pa_j a_j + ga_j u_j
      yb_j  strut end-mass (m3j) displacement, vb_j = yb_j' (physical velocity):
            m3j vb_j' = c3j (a_j' - vb_j) + k3j (a_j - yb_j)
      f = [[P2, P3], [P3, P1]] [vb1', vb2']        (eqs. (5)-(8), inertial forces)
      w_j   wheel displacement response to f_j, dw_j = w_j':
            m_j dw_j' = f_j - c_j dw_j - k_j w_j,  output w_j  (G0 u = G_yf f)
    G1 state: [y1, v1, y2, v2], v_j = y_j' - (c_j/m_j) d_j (velocity minus the feedthrough
      of the tyre damper, so that d' is not needed):  G_ydj = (c_j s + k_j)/(m_j s^2 + ...)
    G2 state: [a1, a2], a_j' = -pa_j a_j + ga_j u_j.
    """
    dv = qm_derived(p)
    m3j = [dv["m31"], dv["m32"]]
    k3 = [p["k31"], p["k32"]]
    c3 = [p["c31"], p["c32"]]
    mw = [p["m1"], p["m2"]]
    kw = [p["k1"], p["k2"]]
    cw = [p["c1"], p["c2"]]
    ga = [p["ga1"], p["ga2"]]
    pa = [p["pa1"], p["pa2"]]
    mmat = np.array([[dv["P2"], dv["P3"]], [dv["P3"], dv["P1"]]])

    # G2
    a2 = np.diag([-pa[0], -pa[1]])
    b2 = np.diag(ga)
    c2 = np.eye(2)

    # G0
    a0 = np.zeros((10, 10))
    b0 = np.zeros((10, 2))
    ia = [0, 1]
    iyb = [2, 4]
    ivb = [3, 5]
    iw = [6, 8]
    idw = [7, 9]
    # rows of vb_j' = acc_x[j] @ x + acc_u[j] @ u
    acc_x = np.zeros((2, 10))
    acc_u = np.zeros((2, 2))
    for j in range(2):
        a0[ia[j], ia[j]] = -pa[j]
        b0[ia[j], j] = ga[j]
        a0[iyb[j], ivb[j]] = 1.0
        # m vb' = c (a' - vb) + k (a - yb), a' = -pa a + ga u
        acc_x[j, ia[j]] = (c3[j] * (-pa[j]) + k3[j]) / m3j[j]
        acc_x[j, ivb[j]] = -c3[j] / m3j[j]
        acc_x[j, iyb[j]] = -k3[j] / m3j[j]
        acc_u[j, j] = c3[j] * ga[j] / m3j[j]
        a0[ivb[j], :] = acc_x[j]
        b0[ivb[j], :] = acc_u[j]
    f_x = mmat @ acc_x
    f_u = mmat @ acc_u
    for j in range(2):
        a0[iw[j], idw[j]] = 1.0
        a0[idw[j], :] = f_x[j] / mw[j]
        a0[idw[j], iw[j]] += -kw[j] / mw[j]
        a0[idw[j], idw[j]] += -cw[j] / mw[j]
        b0[idw[j], :] = f_u[j] / mw[j]
    c0 = np.zeros((2, 10))
    c0[0, iw[0]] = 1.0
    c0[1, iw[1]] = 1.0

    # G1
    a1 = np.zeros((4, 4))
    b1 = np.zeros((4, 2))
    c1 = np.zeros((2, 4))
    for j in range(2):
        iy, iv = 2 * j, 2 * j + 1
        a1[iy, iv] = 1.0
        a1[iv, iy] = -kw[j] / mw[j]
        a1[iv, iv] = -cw[j] / mw[j]
        b1[iy, j] = cw[j] / mw[j]
        b1[iv, j] = kw[j] / mw[j] - (cw[j] / mw[j]) ** 2
        c1[j, iy] = 1.0
    return (a0, b0, c0), (a1, b1, c1), (a2, b2, c2)


def qm_tf_direct(p):
    dv = qm_derived(p)

    def gyd(j, s):
        m, c, k = [(p["m1"], p["c1"], p["k1"]), (p["m2"], p["c2"], p["k2"])][j]
        return (c * s + k) / (m * s * s + c * s + k)

    def gyf(j, s):
        m, c, k = [(p["m1"], p["c1"], p["k1"]), (p["m2"], p["c2"], p["k2"])][j]
        return 1.0 / (m * s * s + c * s + k)

    def g3(j, s):
        m, c, k = [(dv["m31"], p["c31"], p["k31"]), (dv["m32"], p["c32"], p["k32"])][j]
        return (c * s + k) / (m * s * s + c * s + k)

    def ga(j, s):
        return [p["ga1"], p["ga2"]][j] / (s + [p["pa1"], p["pa2"]][j])

    def g1(s):
        return np.diag([gyd(0, s), gyd(1, s)])

    def g2(s):
        return np.diag([ga(0, s), ga(1, s)])

    def g0(s):
        gi = np.array([[gyf(0, s) * dv["P2"] * s * s * g3(0, s),
                        gyf(0, s) * dv["P3"] * s * s * g3(1, s)],
                       [gyf(1, s) * dv["P3"] * s * s * g3(0, s),
                        gyf(1, s) * dv["P1"] * s * s * g3(1, s)]])
        return gi @ g2(s)

    return {"G0": g0, "G1": g1, "G2": g2}


# --------------------------------------------------------------------------------------
# SISO mass-spring-damper case
# --------------------------------------------------------------------------------------
MSD = dict(m=1.0, k=1000.0, c=10.0, m_p=0.2, a=20.0)


def msd_tfs(p):
    m, k, c, mp, a = p["m"], p["k"], p["c"], p["m_p"], p["a"]
    den_msd = [m, c, k]
    return {
        "G1": {"num": [c, k], "den": den_msd},
        "G2": {"num": [a], "den": [1.0, a]},
        "G0": {"num": [mp * a, 0.0, 0.0], "den": np.polymul(den_msd, [1.0, a]).tolist()},
    }


def msd_blocks(p):
    """Physical realizations.

    G2: a' = -a_p a + a_p u (actuator displacement a; a_p = p["a"]).
    G0: state [a, w, v]; the inertial force f = m_p a'' of the physical mass would need u',
        so the momentum-like state v = w' - (m_p/m) a' is used instead:
        m w'' + c w' + k w = m_p a''  =>  v' = (-k w - c w')/m,  w' = v + (m_p/m) a'.
    G1: state [y, v], v = y' - (c/m) d.
    """
    m, k, c, mp, ap = p["m"], p["k"], p["c"], p["m_p"], p["a"]
    a2 = np.array([[-ap]])
    b2 = np.array([[ap]])
    c2 = np.array([[1.0]])
    r = mp / m
    # a' = -ap a + ap u;  w' = v + r a' ; v' = -(k/m) w - (c/m) w'
    a0 = np.array([[-ap, 0.0, 0.0],
                   [-r * ap, 0.0, 1.0],
                   [c / m * r * ap, -k / m, -c / m]])
    b0 = np.array([[ap], [r * ap], [-c / m * r * ap]])
    c0 = np.array([[0.0, 1.0, 0.0]])
    a1 = np.array([[0.0, 1.0], [-k / m, -c / m]])
    b1 = np.array([[c / m], [k / m - (c / m) ** 2]])
    c1 = np.array([[1.0, 0.0]])
    return (a0, b0, c0), (a1, b1, c1), (a2, b2, c2)


def msd_tf_direct(p):
    tfs = msd_tfs(p)

    def make(name):
        num, den = tfs[name]["num"], tfs[name]["den"]
        return lambda s: np.array([[np.polyval(num, s) / np.polyval(den, s)]])

    return {name: make(name) for name in ["G0", "G1", "G2"]}


# --------------------------------------------------------------------------------------
def main():
    rng = np.random.default_rng(SEED)
    grid = np.logspace(-1.0, 2.0, 30)
    freq_hz = np.unique(np.concatenate([grid, [2.0, 5.0, 10.0]]))

    qm_params = dict(QM)
    qm_params.update(qm_derived(QM))
    qm = build_case(qm_blocks(QM), qm_tf_direct(QM), freq_hz, qm_params,
                    "Quasi-motorcycle SiM DSS (Table II), LQR/Kalman 2-DOF design of "
                    "Sec. IV-A (eqs. 36-39) and closed loop (12)", rng)
    msd = build_case(msd_blocks(MSD), msd_tf_direct(MSD), freq_hz, dict(MSD),
                     "SISO mass-spring-damper DSS, same design weights as the QM case", rng)
    msd["transfer_functions"] = msd_tfs(MSD)
    # the 2x2 C B_u invariant of the QM case
    assert np.allclose(qm["C_Bu"], 43.6 * np.eye(2), rtol=0, atol=1e-12), qm["C_Bu"]

    out = {"generator": {"script": "tools/golden/qm_design_golden.py",
                         "numpy": np.__version__, "scipy": scipy.__version__,
                         "control": control.__version__, "seed": SEED}}
    out.update(qm)
    out["msd"] = msd
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "w") as fh:
        json.dump(out, fh, indent=1, sort_keys=True)
        fh.write("\n")

    for name, case in [("qm", qm), ("msd", msd)]:
        cl = np.array(case["poles"]["closed_loop"]["re"])
        print(f"[{name}] dims {case['dims']}")
        print(f"[{name}] closed-loop poles real part in [{cl.min():.6g}, {cl.max():.6g}]")
        print(f"[{name}] C_Bu {case['C_Bu']}")
        for key, val in case["checks"].items():
            print(f"[{name}] {key}: {val}")
    print(f"wrote {os.path.normpath(OUT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
