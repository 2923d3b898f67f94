#!/usr/bin/env python3
"""Golden Hankel singular values for src/lti/balred.rs.

Writes tests/golden/lti_balred.json with the inputs (A, B, C, D, time base) and the HSVs
computed with scipy 1.14.1 / numpy 2.1.3 (pins in tools/golden/requirements.txt):

    continuous: Wc = solve_continuous_lyapunov(A, -B B^T), Wo = solve_continuous_lyapunov(A^T, -C^T C)
    discrete:   Wc = solve_discrete_lyapunov(A, B B^T),    Wo = solve_discrete_lyapunov(A^T, C^T C)
    hsv = sqrt(eigvals(Wc Wo)), sorted descending.

(python-control 0.10.1 `control.hsvd` needs slycot, which is not installed, so scipy is used.)
As a cross-check the script also computes the HSVs by the square-root method (numpy eigh
factors, SVD of Lo^T Lc) and stores the largest relative disagreement between the two,
`hsv_method_spread`, over the HSVs above 1e-10 of the largest.

Run from the repository root:  python3 tools/golden/lti_balred_golden.py
"""
import json
import pathlib

import numpy as np
import scipy
import scipy.linalg as sla
import scipy.signal

SEED = 20240917


def mat(m):
    m = np.atleast_2d(np.asarray(m, dtype=float))
    return [[float(x) for x in row] for row in m]


def gramians(a, b, c, discrete):
    if discrete:
        wc = sla.solve_discrete_lyapunov(a, b @ b.T)
        wo = sla.solve_discrete_lyapunov(a.T, c.T @ c)
    else:
        wc = sla.solve_continuous_lyapunov(a, -b @ b.T)
        wo = sla.solve_continuous_lyapunov(a.T, -c.T @ c)
    return wc, wo


def hsv_eig(a, b, c, discrete):
    wc, wo = gramians(a, b, c, discrete)
    w = np.linalg.eigvals(wc @ wo)
    return np.sort(np.sqrt(np.abs(w.real)))[::-1]


def hsv_sqrt(a, b, c, discrete):
    wc, wo = gramians(a, b, c, discrete)

    def factor(w):
        w = 0.5 * (w + w.T)
        lam, q = np.linalg.eigh(w)
        return q * np.sqrt(np.clip(lam, 0.0, None))

    return np.linalg.svd(factor(wo).T @ factor(wc), compute_uv=False)


def random_stable_c(rng, n, m, p):
    a = rng.standard_normal((n, n))
    shift = max(np.linalg.eigvals(a).real) + 0.2 + rng.uniform(0, 1)
    a = a - shift * np.eye(n)
    return a, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))


def random_stable_d(rng, n, m, p, rho):
    a = rng.standard_normal((n, n))
    a = a * (rho / max(abs(np.linalg.eigvals(a))))
    return a, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))


def main():
    rng = np.random.default_rng(SEED)
    cases = []

    def add(name, a, b, c, d, ts):
        discrete = ts is not None
        h1 = hsv_eig(a, b, c, discrete)
        h2 = hsv_sqrt(a, b, c, discrete)
        keep = h1 > 1e-10 * h1[0]
        spread = float(np.max(np.abs(h1[keep] - h2[keep]) / h1[keep]))
        cases.append({
            "name": name,
            "ts": ts,
            "a": mat(a), "b": mat(b), "c": mat(c), "d": mat(d),
            "hsv": [float(x) for x in h1],
            "hsv_method_spread": spread,
        })

    a, b, c, d = random_stable_c(rng, 6, 2, 2)
    add("random_c_6x2x2", a, b, c, d, None)
    a, b, c, d = random_stable_c(rng, 9, 1, 1)
    add("random_c_9x1x1", a, b, c, d, None)
    # Two-mass spring-damper chain (lightly damped), force in, positions out.
    k1, k2, c1, c2, m1, m2 = 40.0, 15.0, 0.4, 0.2, 1.0, 0.5
    a2 = np.array([[0, 1, 0, 0],
                   [-(k1 + k2) / m1, -(c1 + c2) / m1, k2 / m1, c2 / m1],
                   [0, 0, 0, 1],
                   [k2 / m2, c2 / m2, -k2 / m2, -c2 / m2]])
    b2 = np.array([[0.0], [1.0 / m1], [0.0], [0.0]])
    c2m = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    d2 = np.zeros((2, 1))
    add("two_mass_c", a2, b2, c2m, d2, None)
    a, b, c, d = random_stable_d(rng, 6, 2, 1, 0.9)
    add("random_d_6x2x1", a, b, c, d, 0.01)
    ts = 0.05
    ad, bd, cd, dd, _ = scipy.signal.cont2discrete((a2, b2, c2m, d2), ts, method="zoh")
    add("two_mass_zoh", ad, bd, cd, dd, ts)

    out = {
        "generator": "tools/golden/lti_balred_golden.py",
        "versions": {"numpy": np.__version__, "scipy": scipy.__version__},
        "seed": SEED,
        "cases": cases,
    }
    path = pathlib.Path("tests/golden/lti_balred.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    for cs in cases:
        print(cs["name"], ["%.3e" % x for x in cs["hsv"]], "spread %.1e" % cs["hsv_method_spread"])


if __name__ == "__main__":
    main()
