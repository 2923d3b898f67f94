#!/usr/bin/env python3
"""The CAREX / DAREX benchmark cases as scipy's own Riccati tests run them (issue #16).

Writes tests/golden/lti_carex.json with, for every case of scipy 1.14.1's
`TestSolveContinuousAre` and `TestSolveDiscreteAre` (scipy/linalg/tests/test_solvers.py):
the matrices, scipy's solution, the accuracy scipy's test asks of it and scipy's own
known-failure mark.

Sources of the data:
  CARE: Abels & Benner, "CAREX - A collection of benchmark examples for continuous-time
        algebraic Riccati equations (version 2.0)", SLICOT working note 1999-14, with the
        default parameters; examples 6, 15, 18, 19 are read from the .npz files shipped in
        scipy's test data (carex_*_data.npz), the rest are written out below.
  DARE: Abels & Benner, "DAREX ..." (SLICOT working note 1999-16) and the extra cases of
        scipy's test (gh-2251, complex data).

Accuracy, as scipy's tests check it:
  CARE: every entry of  X A + A^T X + Q - X B R^-1 B^T X  below 1.5 * 10^-decimal
        (numpy assert_array_almost_equal with scipy's `min_decimal`);
  DARE: every entry of  A^T X A - X + Q - A^T X B (R + B^T X B)^-1 B^T X A  at most `atol`
        (scipy's `max_tol`, with the two relaxations scipy applies).
A case scipy marks as a known failure (`xfail`) has no required accuracy here.

Accuracy of X (riccati_conditioning.py): per solved case the relative
condition numbers `kappa` (data) and `kappa_residual` (rounding of the equation's terms,
||L^-1|| with L the Lyapunov / Stein operator of the closed loop), `sep_inv` = ||L^-1||_2,
scipy's own first-order error `scipy_error` = ||L^-1 F(X)||_F / ||X||_F with the residual
F(X) in extended precision, and `x_newton`: scipy's X after Newton steps with
extended-precision residuals (error `newton_error`), the reference a solution is compared
with where scipy's X is itself inaccurate (CAREX 12: 6.3e-4).

Not written: CAREX example 20 (n = 421: its matrices alone would be ~14 MB of JSON; scipy
marks it a known failure) and the three complex-valued DARE cases (the Rust API is real);
both are listed under "omitted" with the reason.

Run from the repository root:  python3 tools/golden/lti_carex_golden.py
"""
import json
import os
import pathlib

import numpy as np
import scipy
import scipy.linalg as sla
from scipy.linalg import block_diag

import riccati_conditioning as rc

DATA = pathlib.Path(os.path.dirname(scipy.__file__)) / "linalg" / "tests" / "data"


def npz(k):
    d = np.load(DATA / f"carex_{k}_data.npz")
    return d["A"], d["B"], d["Q"], d["R"]


def m2(x):
    return np.atleast_2d(np.asarray(x, dtype=float))


def carex_cases():
    """(name, a, b, q, r, scipy known-failure reason or None, decimal or None)."""
    c = []
    c.append(("carex1", np.diag([1.0], 1), [[0], [1]], block_diag(1.0, 2.0), 1, None, 14))
    c.append(("carex2", [[4, 3], [-4.5, -3.5]], [[1], [-1]], [[9, 6], [6, 4.0]], 1, None, 12))
    c.append(("carex3",
              [[0, 1, 0, 0], [0, -1.89, 0.39, -5.53], [0, -0.034, -2.98, 2.43],
               [0.034, -0.0011, -0.99, -0.21]],
              [[0, 0], [0.36, -1.6], [-0.95, -0.032], [0.03, 0]],
              [[2.313, 2.727, 0.688, 0.023], [2.727, 4.271, 1.148, 0.323],
               [0.688, 1.148, 0.313, 0.102], [0.023, 0.323, 0.102, 0.083]],
              np.eye(2), None, 13))
    a4 = np.zeros((8, 8))
    diag = [-0.991, -1.051, -1.118, -1.548, -1.64, -1.721, -1.823, -1.943]
    sup = [0.529, 0.596, 0.596, 0.718, 0.799, 0.901, 1.021]
    sub = [0.522, 0.522, 0.522, 0.922, 0.922, 0.922, 0.922]
    for i in range(8):
        a4[i, i] = diag[i]
    for i in range(7):
        a4[i, i + 1] = sup[i]
        a4[i + 1, i] = sub[i]
    b4 = np.array([[3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00],
                   [-2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96]]).T * 0.001
    q4 = np.eye(8)
    q4[4:, 4:] = 0.1 * np.eye(4)
    for (i, j, v) in [(0, 4, 0.5), (0, 7, 0.1), (1, 4, 0.1), (2, 5, 0.5)]:
        q4[i, j] = q4[j, i] = v
    c.append(("carex4", a4, b4, q4, np.eye(2), None, 14))
    a5 = [[-4.019, 5.120, 0, 0, -2.082, 0, 0, 0, 0.870],
          [-0.346, 0.986, 0, 0, -2.340, 0, 0, 0, 0.970],
          [-7.909, 15.407, -4.069, 0, -6.450, 0, 0, 0, 2.680],
          [-21.816, 35.606, -0.339, -3.870, -17.800, 0, 0, 0, 7.390],
          [-60.196, 98.188, -7.907, 0.340, -53.008, 0, 0, 0, 20.400],
          [0, 0, 0, 0, 94.000, -147.200, 0, 53.200, 0],
          [0, 0, 0, 0, 0, 94.000, -147.200, 0, 0],
          [0, 0, 0, 0, 0, 12.800, 0.000, -31.600, 0],
          [0, 0, 0, 0, 12.800, 0.000, 0.000, 18.800, -31.600]]
    b5 = np.zeros((9, 3))
    b5[:5, 0] = [0.010, 0.003, 0.009, 0.024, 0.068]
    b5[:5, 1] = [-0.011, -0.021, -0.059, -0.162, -0.445]
    b5[0, 2] = -0.151
    c.append(("carex5", a5, b5, np.eye(9), np.eye(3), None, 11))
    c.append(("carex6",) + npz(6) + (None, 6))
    c.append(("carex7", [[1, 0], [0, -2.0]], [[1e-6], [0]], np.ones((2, 2)), 1.0,
              "Bad residual accuracy", None))
    c.append(("carex8", block_diag(-0.1, -0.02), [[0.100, 0.000], [0.001, 0.010]],
              [[100, 1000], [1000, 10000]], np.ones((2, 2)) + block_diag(1e-6, 0), None, 5))
    c.append(("carex9", [[0, 1e6], [0, 0]], [[0], [1.0]], np.eye(2), 1.0, None, 7))
    c.append(("carex10", [[1.0000001, 1], [1.0, 1.0000001]], np.eye(2), np.eye(2), np.eye(2),
              None, 14))
    c.append(("carex11", [[3, 1.0], [4, 2]], [[1], [1]], [[-11, -5], [-5, -2.0]], 1.0, None, 14))
    t12 = np.array([[1.0, -2, -2], [-2, 1, -2], [-2, -2, 1]])
    c.append(("carex12", np.array([[7e6, 2e6, 0], [2e6, 6e6, -2e6], [0, -2e6, 5e6]]) / 3,
              np.eye(3), t12 @ np.diag([1e-6, 1, 1e6]) @ t12 / 9, np.eye(3) * 1e6,
              "Bad Residual Accuracy", None))
    c.append(("carex13",
              [[0, 0.4, 0, 0], [0, 0, 0.345, 0], [0, -0.524e6, -0.465e6, 0.262e6],
               [0, 0, 0, -1e6]],
              [[0], [0], [0], [1e6]], np.diag([1, 0, 1, 0]), 1.0, None, 9))
    c.append(("carex14",
              [[-1e-6, 1, 0, 0], [-1, -1e-6, 0, 0], [0, 0, 1e-6, 1], [0, 0, -1, 1e-6]],
              np.ones((4, 1)), np.ones((4, 4)), 1.0, None, 14))
    c.append(("carex15",) + npz(15) + (None, 13))
    a16 = np.eye(64, k=-1) - 2 * np.eye(64) + np.eye(64, k=1)
    a16[0, 63] = a16[63, 0] = 1
    c.append(("carex16", a16, np.eye(64), np.eye(64), np.eye(64), None, 14))
    e1 = np.eye(21, 1)
    c.append(("carex17", np.diag(np.ones(20), 1), np.flipud(e1), e1 @ e1.T, 1,
              "Bad Residual Accuracy", None))
    c.append(("carex18",) + npz(18) + (None, 12))
    c.append(("carex19",) + npz(19) + ("Bad Residual Accuracy", None))
    return c


def darex_cases():
    """(name, a, b, q, r, scipy known-failure reason or None, atol)."""
    d = []
    d.append(("gh2251",
              [[0.63399379, 0.54906824, 0.76253406], [0.5404729, 0.53745766, 0.08731853],
               [0.27524045, 0.84922129, 0.4681622]],
              [[0.96861695], [0.05532739], [0.78934047]], np.eye(3), np.eye(1), None, 1.5e-14))
    d.append(("darex1", [[4, 3], [-4.5, -3.5]], [[1], [-1]], [[9, 6], [6, 4]], [[1]], None,
              1.5e-13))
    d.append(("darex2", [[0.9512, 0], [0, 0.9048]], [[4.877, 4.877], [-1.1895, 3.569]],
              [[0.005, 0], [0, 0.02]], [[1 / 3, 0], [0, 3]], None, 1.5e-16))
    d.append(("darex3", [[2, -1], [1, 0]], [[1], [0]], [[0, 0], [0, 1]], [[0]], None, 1.5e-18))
    d.append(("darex4", [[0, 1], [0, -1]], [[1, 0], [2, 1]],
              np.array([[-4, -4], [-4, 7]]) / 11, [[9, 3], [3, 1]], None, 1.5e-14))
    d.append(("darex5", [[0, 1], [0, 0]], [[0], [1]], [[1, 2], [2, 4]], [[1]], None, 1.5e-14))
    d.append(("darex6",
              [[0.998, 0.067, 0, 0], [-0.067, 0.998, 0, 0], [0, 0, 0.998, 0.153],
               [0, 0, -0.153, 0.998]],
              [[0.0033, 0.0200], [0.1000, -0.0007], [0.0400, 0.0073], [-0.0028, 0.1000]],
              [[1.87, 0, 0, -0.244], [0, 0.744, 0.205, 0], [0, 0.205, 0.589, 0],
               [-0.244, 0, 0, 1.048]], np.eye(2), None, 1.5e-13))
    d.append(("darex7",
              [[0.984750, -0.079903, 0.0009054, -0.0010765],
               [0.041588, 0.998990, -0.0358550, 0.0126840],
               [-0.546620, 0.044916, -0.3299100, 0.1931800],
               [2.662400, -0.100450, -0.9245500, -0.2632500]],
              [[0.0037112, 0.0007361], [-0.0870510, 9.3411e-6], [-1.198440, -4.1378e-4],
               [-3.192700, 9.2535e-4]], np.eye(4) * 1e-2, np.eye(2), None, 1.5e-14))
    d.append(("darex8",
              [[-0.6, -2.2, -3.6, -5.400018], [1.0, 0.6, 0.8, 3.399982],
               [0.0, 1.0, 1.8, 3.799982], [0.0, 0.0, 0.0, -0.999982]],
              [[1.0, -1.0, -1.0, -1.0], [0.0, 1.0, -1.0, -1.0], [0.0, 0.0, 1.0, -1.0],
               [0.0, 0.0, 0.0, 1.0]],
              [[2, 1, 3, 6], [1, 2, 2, 5], [3, 2, 6, 11], [6, 5, 11, 22]], np.eye(4), None,
              2.5e-13))
    d.append(("darex9",
              np.array([[95.4070, 1.9643, 0.3597, 0.0673, 0.0190],
                        [40.8490, 41.3170, 16.0840, 4.4679, 1.1971],
                        [12.2170, 26.3260, 36.1490, 15.9300, 12.3830],
                        [4.1118, 12.8580, 27.2090, 21.4420, 40.9760],
                        [0.1305, 0.5808, 1.8750, 3.6162, 94.2800]]) * 0.01,
              np.array([[0.0434, -0.0122], [2.6606, -1.0453], [3.7530, -5.5100],
                        [3.6076, -6.6000], [0.4617, -0.9148]]) * 0.01,
              np.eye(5), np.eye(2), None, 1.5e-13))
    q10 = np.zeros((6, 6))
    q10[:2, :2] = 1
    q10[3:5, 3:5] = [[1, -1], [-1, 1]]
    d.append(("darex10", np.kron(np.eye(2), np.diag([1, 1], k=1)),
              np.kron(np.eye(2), np.array([[0], [0], [1]])), q10, [[3, 0], [0, 1]], None,
              1.5e-14))
    d.append(("darex11", 0.001 * np.array(
        [[870.1, 135.0, 11.59, .5014, -37.22, .3484, 0, 4.242, 7.249],
         [76.55, 897.4, 12.72, 0.5504, -40.16, .3743, 0, 4.53, 7.499],
         [-127.2, 357.5, 817, 1.455, -102.8, .987, 0, 11.85, 18.72],
         [-363.5, 633.9, 74.91, 796.6, -273.5, 2.653, 0, 31.72, 48.82],
         [-960, 1645.9, -128.9, -5.597, 71.42, 7.108, 0, 84.52, 125.9],
         [-664.4, 112.96, -88.89, -3.854, 84.47, 13.6, 0, 144.3, 101.6],
         [-410.2, 693, -54.71, -2.371, 66.49, 12.49, .1063, 99.97, 69.67],
         [-179.9, 301.7, -23.93, -1.035, 60.59, 22.16, 0, 213.9, 35.54],
         [-345.1, 580.4, -45.96, -1.989, 105.6, 19.86, 0, 219.1, 215.2]]),
        0.001 * np.array([[4.7600, -0.5701, -83.6800], [0.8790, -4.7730, -2.7300],
                          [1.4820, -13.1200, 8.8760], [3.8920, -35.1300, 24.8000],
                          [10.3400, -92.7500, 66.8000], [7.2030, -61.5900, 38.3400],
                          [4.4540, -36.8300, 20.2900], [1.9710, -15.5400, 6.9370],
                          [3.7730, -30.2800, 14.6900]]),
        np.diag([50, 0, 0, 0, 50, 0, 0, 0, 0]), np.eye(3), None, 1.5e-12))
    d.append(("darex12", [[0, 1e6], [0, 0]], [[0], [1]], np.eye(2), [[1]], None, 2.0e-2))
    d.append(("darex13", np.array([[16, 10, -2], [10, 13, -8], [-2, -8, 7]]) / 9, np.eye(3),
              1e6 * np.eye(3), 1e6 * np.eye(3), None, 2.0e-4))
    d.append(("darex14",
              [[1 - 1e-8, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]],
              [[1e-8], [0], [0], [0]], np.diag([0, 0, 0, 1]), [[0.25]], None, 1.5e-6))
    d.append(("darex15", np.eye(100, k=1), np.flipud(np.eye(100, 1)), np.eye(100), [[1]],
              None, 1.5e-10))
    return d


def care_res(a, b, q, r, x):
    f = x @ b
    return x @ a + a.T @ x + q - f @ np.linalg.solve(r, f.T)


def dare_res(a, b, q, r, x):
    xa, xb = x @ a, x @ b
    return a.T @ xa - x + q - a.T @ xb @ np.linalg.solve(r + b.T @ xb, b.T @ xa)


def entry(name, a, b, q, r, fail, solver, resid):
    a, b, q, r = m2(a), m2(b), m2(q), m2(r)
    case = {"name": name, "n": a.shape[0], "m": b.shape[1], "a": a.tolist(), "b": b.tolist(),
            "q": q.tolist(), "r": r.tolist(), "scipy_xfail": fail}
    try:
        x = solver(a, b, q, r)
        case["x"] = x.tolist()
        case["scipy_max_abs_residual"] = float(np.max(np.abs(resid(a, b, q, r, x))))
    except (np.linalg.LinAlgError, ValueError) as e:
        case["x"] = None
        case["scipy_failure"] = str(e)
        return case
    kind = "care" if solver is sla.solve_continuous_are else "dare"
    case.update(rc.conditioning(kind, a, b, q, r, x))
    first, xn, err = rc.newton_refine(kind, a, b, q, r, x)
    case["scipy_error"] = first
    case["x_newton"] = xn.tolist()
    case["newton_error"] = err
    print(f"{name}: n {a.shape[0]}, kappa {case['kappa']:.2e}, kappa_residual "
          f"{case['kappa_residual']:.2e}, scipy error {first:.2e} -> {err:.2e} after Newton")
    return case


def main():
    care = []
    for (name, a, b, q, r, fail, dec) in carex_cases():
        c = entry(name, a, b, q, r, fail, sla.solve_continuous_are, care_res)
        c["decimal"] = dec
        c["max_abs_residual"] = None if dec is None else 1.5 * 10.0 ** (-dec)
        care.append(c)
    dare = []
    for (name, a, b, q, r, fail, atol) in darex_cases():
        c = entry(name, a, b, q, r, fail, sla.solve_discrete_are, dare_res)
        c["max_abs_residual"] = atol
        dare.append(c)
    out = {
        "generator": "tools/golden/lti_carex_golden.py",
        "versions": {"numpy": np.__version__, "scipy": scipy.__version__},
        "extended_precision_eps": float(np.finfo(np.longdouble).eps),
        "care": care,
        "dare": dare,
        "omitted": [
            {"name": "carex20", "reason": "n = 421 (about 14 MB of JSON); scipy marks it a "
                                          "known failure (Bad Residual Accuracy)"},
            {"name": "scipy DARE case 0", "reason": "complex A: the Rust API is real"},
            {"name": "scipy DARE case 1", "reason": "complex B: the Rust API is real"},
            {"name": "scipy DARE case 2", "reason": "complex Q, R: the Rust API is real"},
        ],
    }
    path = pathlib.Path(__file__).resolve().parents[2] / "tests" / "golden" / "lti_carex.json"
    path.write_text(json.dumps(out, indent=None, separators=(",", ":")) + "\n")
    print(f"wrote {path}: {len(care)} CARE, {len(dare)} DARE cases")


if __name__ == "__main__":
    main()
