#!/usr/bin/env python3
"""Golden values for `dare` with an R that is not positive definite.

Writes tests/golden/lti_darex.json: scipy.linalg.solve_discrete_are(a, b, q, r) (versions
pinned in tools/golden/requirements.txt: numpy 2.1.3, scipy 1.14.1) for

  darex3, darex4  the DAREX examples 3 and 4 (Abels & Benner, "DAREX - A collection of
                  benchmark examples for discrete-time algebraic Riccati equations (version
                  2.0)", SLICOT working note 1999-16, default parameters) exactly as scipy's
                  own test runs them (scipy/linalg/tests/test_solvers.py,
                  TestSolveDiscreteAre cases 6 and 7; case 7 without the cross term S):
                  R = 0 and R = [[9, 3], [3, 1]] (rank 1). Their exact solutions are known
                  and checked here in rational arithmetic: X = I and X = Q.
  seeded random   R = 0, R positive semidefinite of rank 1, R indefinite and the scalar
                  a = 2, b = 1, q = 1, r = -0.1 (x = 0.5 exactly), all with R + B^T X B > 0.

and, per case, what a test needs to set a justified tolerance:

  kappa       the normwise relative condition number of X with respect to (A, B, Q, R):
              ||J||_2 ||(A, B, Q, R)||_F / ||X||_F with J = -L^-1 dF/d(A, B, Q, R),
              L(E) = A_c^T E A_c - E the derivative of the residual map F at X. The
              derivatives dF/d(data) are taken by the complex step (exact to rounding):
              a solution computed from data rounded to double precision is determined to
              about kappa * eps relative.
  sep_inv     ||L^-1||_2 (Kronecker form): first-order error ||L^-1|| ||Res|| of an
              approximate solution with residual Res.
  gram_eigs   eigenvalues of R + B^T X B (all > 0 is what `dare` requires when R is not
              positive definite), closed-loop spectral radius, scipy's max |residual|.

Run from the repository root:  python3 tools/golden/lti_darex_golden.py
"""
import json
import pathlib
from fractions import Fraction

import numpy as np
import scipy
import scipy.linalg as sla

SEED = 20260530


def mat(m):
    return np.atleast_2d(np.asarray(m, dtype=float)).tolist()


def residual(a, b, q, r, x):
    """A^T X A - X - A^T X B (R + B^T X B)^-1 B^T X A + Q with plain transposes, so that it
    is analytic in every argument (complex step)."""
    xa = x @ a
    s = r + b.T @ x @ b
    return a.T @ xa - x + q - (a.T @ x @ b) @ np.linalg.solve(s, b.T @ xa)


def complex_step_jacobian(f, m, h=1e-30):
    """d vec(f(M)) / d vec(M) (column-major vec) by the complex step."""
    cols = []
    for j in range(m.shape[1]):
        for i in range(m.shape[0]):
            mp = m.astype(complex)
            mp[i, j] += 1j * h
            cols.append(np.imag(f(mp)).ravel(order="F") / h)
    return np.array(cols).T


def conditioning(a, b, q, r, x):
    lx = complex_step_jacobian(lambda xx: residual(a, b, q, r, xx), x)
    parts = [
        complex_step_jacobian(lambda aa: residual(aa, b, q, r, x), a),
        complex_step_jacobian(lambda bb: residual(a, bb, q, r, x), b),
        complex_step_jacobian(lambda qq: residual(a, b, qq, r, x), q),
        complex_step_jacobian(lambda rr: residual(a, b, q, rr, x), r),
    ]
    j = -np.linalg.solve(lx, np.hstack(parts))
    data = np.sqrt(sum(np.linalg.norm(m) ** 2 for m in (a, b, q, r)))
    kappa = np.linalg.norm(j, 2) * data / np.linalg.norm(x)
    sep_inv = np.linalg.norm(np.linalg.inv(lx), 2)
    # The same L in closed form, as a check of the complex step: A_c^T (x) A_c^T - I.
    k = np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)
    acl = a - b @ k
    lk = np.kron(acl.T, acl.T) - np.eye(x.size)
    assert np.allclose(lx, lk, rtol=1e-12, atol=1e-12), "complex-step L = A_c^T (x) A_c^T - I"
    return float(kappa), float(sep_inv), acl


def exact_residual(a, b, q, r, x):
    """The residual in rational arithmetic (entries given as Fractions); 2 x 2 Gram only."""
    def mm(p, s):
        return [[sum(p[i][k] * s[k][j] for k in range(len(s))) for j in range(len(s[0]))]
                for i in range(len(p))]

    def tr(p):
        return [list(row) for row in zip(*p)]

    def add(p, s, c=1):
        return [[p[i][j] + c * s[i][j] for j in range(len(p[0]))] for i in range(len(p))]

    xa, xb = mm(x, a), mm(x, b)
    s = add(r, mm(tr(b), xb))
    if len(s) == 1:
        si = [[1 / s[0][0]]]
    else:
        det = s[0][0] * s[1][1] - s[0][1] * s[1][0]
        si = [[s[1][1] / det, -s[0][1] / det], [-s[1][0] / det, s[0][0] / det]]
    t = mm(mm(mm(tr(a), xb), si), mm(tr(b), xa))
    return add(add(add(mm(tr(a), xa), x, -1), q), t, -1)


def fr(m):
    return [[Fraction(v) for v in row] for row in m]


def darex_cases():
    """(name, a, b, q, r, exact X as Fractions or None)."""
    f = Fraction
    a3, b3, q3, r3 = [[2, -1], [1, 0]], [[1], [0]], [[0, 0], [0, 1]], [[0]]
    x3 = fr([[1, 0], [0, 1]])
    assert exact_residual(fr(a3), fr(b3), fr(q3), fr(r3), x3) == fr([[0, 0], [0, 0]])
    a4, b4, r4 = [[0, 1], [0, -1]], [[1, 0], [2, 1]], [[9, 3], [3, 1]]
    q4 = [[f(-4, 11), f(-4, 11)], [f(-4, 11), f(7, 11)]]
    assert exact_residual(fr(a4), fr(b4), q4, fr(r4), q4) == fr([[0, 0], [0, 0]])
    return [
        ("darex3", a3, b3, q3, r3, x3),
        ("darex4", a4, b4, np.array([[-4, -4], [-4, 7]]) * (1 / 11), r4, q4),
    ]


def random_cases():
    rng = np.random.default_rng(SEED)
    out = []

    def system(n, m):
        a = rng.standard_normal((n, n))
        a *= 1.3 / np.max(np.abs(np.linalg.eigvals(a)))
        b = rng.standard_normal((n, m))
        g = rng.standard_normal((n, n))
        q = g @ g.T / n + 0.1 * np.eye(n)
        return a, b, q

    a, b, q = system(5, 1)
    out.append(("random5_r_zero", a, b, q, np.zeros((1, 1)), None))
    a, b, q = system(6, 2)
    out.append(("random6_r_zero", a, b, q, np.zeros((2, 2)), None))
    a, b, q = system(8, 2)
    v = rng.standard_normal((2, 1))
    out.append(("random8_r_rank1", a, b, q, v @ v.T, None))
    a, b, q = system(10, 3)
    w = rng.standard_normal((3, 2))
    out.append(("random10_r_rank2", a, b, q, w @ w.T, None))
    a, b, q = system(4, 2)
    out.append(("random4_r_indefinite", a, b, q, np.diag([0.5, -0.05]), None))
    out.append(("scalar_r_negative", [[2.0]], [[1.0]], [[1.0]], [[-0.1]],
                [[Fraction(1, 2)]]))
    return out


def main():
    cases = []
    for (name, a, b, q, r, exact) in darex_cases() + random_cases():
        a, b, q, r = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (a, b, q, r))
        x = sla.solve_discrete_are(a, b, q, r)
        kappa, sep_inv, acl = conditioning(a, b, q, r, x)
        gram = np.linalg.eigvalsh(r + b.T @ x @ b)
        assert np.min(gram) > 0, f"{name}: R + B^T X B must be positive definite"
        assert np.min(np.linalg.eigvalsh(r)) <= 1e-12, f"{name}: R must not be definite"
        rho = float(np.max(np.abs(np.linalg.eigvals(acl))))
        assert rho < 1, name
        case = {
            "name": name, "a": mat(a), "b": mat(b), "q": mat(q), "r": mat(r), "x": mat(x),
            "kappa": kappa, "sep_inv": sep_inv, "gram_eigs": gram.tolist(),
            "closed_loop_radius": rho,
            "scipy_max_abs_residual": float(np.max(np.abs(residual(a, b, q, r, x)))),
        }
        if exact is not None:
            xe = np.array([[float(v) for v in row] for row in exact])
            case["x_exact"] = mat(xe)
            case["scipy_rel_error_vs_exact"] = float(np.linalg.norm(x - xe) / np.linalg.norm(xe))
        cases.append(case)
        print(f"{name}: kappa {kappa:.3e}, sep_inv {sep_inv:.3e}, "
              f"min eig(R + B^T X B) {np.min(gram):.3e}, rho {rho:.3f}")
    out = {
        "generator": "tools/golden/lti_darex_golden.py",
        "seed": SEED,
        "versions": {"numpy": np.__version__, "scipy": scipy.__version__},
        "layout": "matrices as lists of rows",
        "cases": cases,
    }
    path = pathlib.Path(__file__).resolve().parents[2] / "tests" / "golden" / "lti_darex.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}: {len(cases)} cases")


if __name__ == "__main__":
    main()
