#!/usr/bin/env python3
"""Golden values for component substructures (model::structure) on the vRTHS benchmark's case 1.

Generates ``tests/golden/vrths_components.json`` with numpy 2.1.3 / scipy 1.14.1 /
python-control 0.10.1 (pins in tools/golden/requirements.txt). Run from the repository root:

    python3 tools/golden/vrths_components_golden.py

From the same matrices as dss-nn (data/vrths/structures.toml case 1; the specimen and the
servo-hydraulic transfer system of the benchmark, Silva et al. 2020), independently of the
Rust code:
- the numerical substructure N: M_N x'' + C_N x' + K_N x = -M iota a_g - P f, with
  M_N = M - P m_e P^T, ... (python-control `ss` from the second-order matrices);
- the reference structure R: M x'' + C x' + K x = -M iota a_g;
- the specimen S(s) = m_e s^2 + c_e s + k_e closing N's interface: control.feedback(N_f, S)
  must equal R's response (an identity the test checks too);
- the transfer system T: u -> [x; F] (5 states, README equations) and the DSS blocks of
  eq. (1): G1 = N(a_g -> x1), G0 = T_F in series with -N(f -> x1), G2 = T_x,
  built with control.series / control.ss;
responses at s = j 2 pi f for the frequency grid, outputs ordered floor 1, 2, 3.
"""
import json
import tomllib

import numpy as np
import scipy
import control

with open("data/vrths/structures.toml", "rb") as fh:
    cases = tomllib.load(fh)
case = cases["case1"]
M = np.array(case["m"]); C = np.array(case["c"]); K = np.array(case["k"])
n = M.shape[0]
iota = np.ones((n, 1))
m_e, k_e, zeta_e = 29.13, 1.19e6, 0.0097
c_e = 2 * zeta_e * np.sqrt(k_e * m_e)
a1b0, beta1, beta2, a2, a3, g = 2.1283e13, 425.0, 9.9976e4, 4.2297e6, 3.3, 1.0261
P = np.zeros((n, 1)); P[0, 0] = 1.0
MN = M - m_e * P @ P.T; CN = C - c_e * P @ P.T; KN = K - k_e * P @ P.T


def second_order(Mm, Cm, Km, loads):
    Minv = np.linalg.inv(Mm)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Km, -Minv @ Cm]])
    B = np.vstack([np.zeros((n, loads.shape[1])), Minv @ loads])
    Cc = np.hstack([np.eye(n), np.zeros((n, n))])
    return control.ss(A, B, Cc, np.zeros((n, loads.shape[1])))


N = second_order(MN, CN, KN, np.hstack([-M @ iota, -P]))
R = second_order(M, C, K, -M @ iota)
# transfer system, states [v, v', F, x, x'] (valve output v)
At = np.zeros((5, 5)); Bt = np.zeros((5, 1)); Ct = np.zeros((2, 5))
At[0, 1] = 1; At[1, 0] = -beta2; At[1, 1] = -beta1; At[1, 3] = -a1b0; Bt[1, 0] = a1b0 * g
At[2, 0] = 1; At[2, 2] = -a3; At[2, 4] = -a2
At[3, 4] = 1; At[4, 2] = 1 / m_e; At[4, 3] = -k_e / m_e; At[4, 4] = -c_e / m_e
Ct[0, 3] = 1; Ct[1, 2] = 1
T = control.ss(At, Bt, Ct, np.zeros((2, 1)))
G1 = N[0, 0]
G0 = control.series(T[1, 0], -N[0, 1])
G2 = T[0, 0]
# specimen closing the interface: x = N_a a_g + N_f f, f = S x (S improper: evaluate pointwise)
freq = np.round(np.logspace(-1, 2.5, 15), 6).tolist()


def resp(sys, s):
    return np.atleast_2d(np.asarray(sys(s)))


def cplx(z):
    z = np.asarray(z)
    return {"re": z.real.tolist(), "im": z.imag.tolist()}


closed = []
for f in freq:
    s = 2j * np.pi * f
    Nf = resp(N, s)  # 3 x 2
    S = m_e * s**2 + c_e * s + k_e
    # x = Na a + Nf_col f, f = S x1  =>  x1 = Na1 a / (1 - Nf1 S)
    x1 = Nf[0, 0] / (1 - Nf[0, 1] * S)
    closed.append(Nf[:, 0] + Nf[:, 1] * S * x1)
out = {
    "generator": {"script": "tools/golden/vrths_components_golden.py", "numpy": np.__version__,
                  "scipy": scipy.__version__, "control": control.__version__},
    "freq_hz": freq,
    "numerical": cplx([resp(N, 2j * np.pi * f) for f in freq]),
    "reference": cplx([resp(R, 2j * np.pi * f) for f in freq]),
    "numerical_closed_by_specimen": cplx(closed),
    "g0": cplx([resp(G0, 2j * np.pi * f)[0, 0] for f in freq]),
    "g1": cplx([resp(G1, 2j * np.pi * f)[0, 0] for f in freq]),
    "g2": cplx([resp(G2, 2j * np.pi * f)[0, 0] for f in freq]),
    "reference_poles": sorted([[p.real, p.imag] for p in R.poles()]),
    "g0_dc": float(np.real(control.dcgain(G0))),
    "g2_dc": float(np.real(control.dcgain(G2))),
}
with open("tests/golden/vrths_components.json", "w") as fh:
    json.dump(out, fh, indent=1)
    fh.write("\n")
print("wrote tests/golden/vrths_components.json")
