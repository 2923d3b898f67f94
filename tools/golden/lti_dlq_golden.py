#!/usr/bin/env python3
"""Golden values for dlqr / dlqe (src/lti/riccati/gains.rs, issue #16) from python-control.

Writes tests/golden/lti_dlq.json: a few discrete systems (a seeded random one, a lightly
damped sampled oscillator, one with a singular A: a pure delay chain) with
  control.dlqr(A, B, Q, R)       -> K, S, poles      (u[k] = -K x[k])
  control.dlqe(A, G, C, QN, RN)  -> L, P, poles      (L = A P C^T (C P C^T + RN)^-1, the
                                                       predictor gain; P a-priori covariance)
and the filter gain M = P C^T (C P C^T + RN)^-1 computed here from control's P (MATLAB's
dlqe returns this M). Versions pinned in tools/golden/requirements.txt.

Run from the repository root:  python3 tools/golden/lti_dlq_golden.py
"""
import json
import pathlib

import control
import numpy as np
import scipy

SEED = 20260516


def mat(m):
    return np.atleast_2d(np.asarray(m, dtype=float)).tolist()


def cplx(v):
    v = np.sort_complex(np.asarray(v, dtype=complex).ravel())
    return [[float(z.real), float(z.imag)] for z in v]


def systems():
    rng = np.random.default_rng(SEED)
    a = rng.standard_normal((5, 5))
    a *= 1.2 / np.max(np.abs(np.linalg.eigvals(a)))
    yield "random5", a, rng.standard_normal((5, 2)), rng.standard_normal((2, 5)), \
        rng.standard_normal((5, 3))
    ts, w, z = 1e-3, 2 * np.pi * 10, 0.02
    ac = np.array([[0, 1], [-w * w, -2 * z * w]])
    ad = scipy.linalg.expm(ac * ts)
    bd = np.linalg.solve(ac, (ad - np.eye(2))) @ np.array([[0], [1.0]])
    yield "oscillator_1khz", ad, bd, np.array([[1.0, 0]]), bd
    n = 4
    shift = np.eye(n, k=-1)
    shift[0, n - 1] = 0.0
    b = np.zeros((n, 1))
    b[0, 0] = 1
    c = np.zeros((1, n))
    c[0, n - 1] = 1
    a = shift + np.diag([0.5, 0, 0, 0])
    yield "delay_chain_singular_a", a, b, c, np.eye(n)


def main():
    cases = []
    for name, a, b, c, g in systems():
        n = a.shape[0]
        q = np.eye(n) + 0.1 * np.ones((n, n))
        r = np.eye(b.shape[1]) * 0.5
        k, s, e = control.dlqr(a, b, q, r)
        qn = np.eye(g.shape[1])
        rn = np.eye(c.shape[0]) * 0.25
        l, p, eo = control.dlqe(a, g, c, qn, rn)
        mgain = p @ c.T @ np.linalg.inv(c @ p @ c.T + rn)
        assert np.allclose(l, a @ mgain, rtol=1e-10, atol=1e-14), "control.dlqe L = A M"
        cases.append({
            "name": name, "a": mat(a), "b": mat(b), "c": mat(c), "g": mat(g),
            "q": mat(q), "r": mat(r), "qn": mat(qn), "rn": mat(rn),
            "k": mat(k), "s": mat(s), "lqr_poles": cplx(e),
            "l": mat(l), "m": mat(mgain), "p": mat(p), "lqe_poles": cplx(eo),
        })
    out = {
        "generator": "tools/golden/lti_dlq_golden.py",
        "versions": {"numpy": np.__version__, "scipy": scipy.__version__,
                     "control": control.__version__},
        "cases": cases,
    }
    path = pathlib.Path(__file__).resolve().parents[2] / "tests" / "golden" / "lti_dlq.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}: {len(cases)} cases")


if __name__ == "__main__":
    main()
