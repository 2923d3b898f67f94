#!/usr/bin/env python3
"""Golden values for src/lti/lyapunov.rs and src/lti/riccati.rs (issue #2).

Writes tests/golden/lti_are.json: seeded random inputs together with the outputs of
scipy.linalg.solve_continuous_lyapunov / solve_discrete_lyapunov / solve_sylvester /
solve_continuous_are and control.lqr / control.lqe, at the versions pinned in
tools/golden/requirements.txt (numpy 2.1.3, scipy 1.14.1, control 0.10.1).

Conventions mapped to the Rust API:
  lyap(a, q)      : A X + X A^T + Q = 0  == scipy solve_continuous_lyapunov(a, -q)
  dlyap(a, q)     : A X A^T - X + Q = 0  == scipy solve_discrete_lyapunov(a, q)
  sylvester(a,b,c): A X + X B = C        == scipy solve_sylvester(a, b, c)
  care(a,b,q,r)   : A^T X + X A - X B R^-1 B^T X + Q = 0 == scipy solve_continuous_are
  lqr / lqe       : python-control lqr(A, B, Q, R) / lqe(A, G, C, QN, RN)

Run from the repository root:  python3 tools/golden/lti_are_golden.py
"""
import json
import pathlib

import control
import numpy as np
import scipy
import scipy.linalg as sla

SEED = 20240502
SIZES = [3, 8, 16, 30]


def mat(m):
    return np.atleast_2d(np.asarray(m, dtype=float)).tolist()


def cplx(v):
    return [[float(np.real(z)), float(np.imag(z))] for z in np.asarray(v).ravel()]


def pole_conditioning(acl, poles):
    """Eigenvalue condition numbers 1/|y^H x| (unit left/right eigenvectors) of acl, in the
    order of `poles`, and ||acl||_F: a pole is determined to about cond * eps * ||acl||."""
    w, vl, vr = sla.eig(acl, left=True, right=True)
    conds = []
    for p in np.asarray(poles).ravel():
        i = int(np.argmin(np.abs(w - p)))
        y, x = vl[:, i], vr[:, i]
        conds.append(float(np.linalg.norm(y) * np.linalg.norm(x) / abs(np.vdot(y, x))))
    return conds, float(np.linalg.norm(acl))


def stable(rng, n, margin=0.5):
    """Random matrix shifted so that every eigenvalue has real part <= -margin."""
    a = rng.standard_normal((n, n))
    shift = np.max(np.linalg.eigvals(a).real) + margin
    return a - shift * np.eye(n)


def spd(rng, n, floor=0.1):
    m = rng.standard_normal((n, n))
    return m @ m.T / n + floor * np.eye(n)


def psd(rng, n, rank):
    m = rng.standard_normal((n, rank))
    return m @ m.T


def main():
    rng = np.random.default_rng(SEED)
    out = {
        "meta": {
            "generator": "tools/golden/lti_are_golden.py",
            "seed": SEED,
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "control": control.__version__,
            "layout": "matrices as lists of rows; complex numbers as [re, im]",
        },
        "lyap": [],
        "dlyap": [],
        "sylvester": [],
        "care": [],
        "lqe": [],
    }
    for n in SIZES:
        a = stable(rng, n)
        q = spd(rng, n)
        x = sla.solve_continuous_lyapunov(a, -q)
        out["lyap"].append({"name": f"lyap/{n}", "a": mat(a), "q": mat(q), "x": mat(x)})

        a = rng.standard_normal((n, n))
        a *= 0.9 / np.max(np.abs(np.linalg.eigvals(a)))
        q = spd(rng, n)
        x = sla.solve_discrete_lyapunov(a, q)
        out["dlyap"].append({"name": f"dlyap/{n}", "a": mat(a), "q": mat(q), "x": mat(x)})

        m = max(1, n // 2)
        a = stable(rng, n)
        b = stable(rng, m)
        c = rng.standard_normal((n, m))
        x = sla.solve_sylvester(a, b, c)
        out["sylvester"].append(
            {"name": f"sylvester/{n}x{m}", "a": mat(a), "b": mat(b), "c": mat(c), "x": mat(x)}
        )

        # CARE / LQR: A random (typically unstable), B with m = 1..3 inputs.
        m = min(3, max(1, n // 4))
        a = rng.standard_normal((n, n))
        b = rng.standard_normal((n, m))
        q = psd(rng, n, n) / n + 0.01 * np.eye(n)
        r = spd(rng, m, 0.5)
        x = sla.solve_continuous_are(a, b, q, r)
        k, s, e = control.lqr(a, b, q, r)
        conds, acl_norm = pole_conditioning(a - b @ k, e)
        out["care"].append(
            {
                "name": f"care/{n}",
                "a": mat(a), "b": mat(b), "q": mat(q), "r": mat(r),
                "x": mat(x), "k": mat(k), "s": mat(s), "poles": cplx(e),
                "pole_cond": conds, "acl_norm": acl_norm,
            }
        )

        # LQE: A random with spectral radius ~2 (unstable), G n x w, C p x n. (Unscaled
        # randn A with only 3 outputs at n = 30 gives ||P|| ~ 1e6 and a Riccati condition
        # number at which scipy and this crate legitimately differ by ~1e-9.)
        w = min(4, max(1, n // 4))
        p = min(4, max(1, n // 4))
        a = 2.0 * rng.standard_normal((n, n)) / np.sqrt(n)
        # G and Qn on a dyadic grid (multiples of 1/8 and 1/4): G Qn G^T is then computed
        # exactly, hence exactly symmetric, which python-control's lqe insists on.
        g = np.round(8.0 * rng.standard_normal((n, w))) / 8.0
        c = rng.standard_normal((p, n))
        mq = np.round(4.0 * rng.standard_normal((w, w))) / 4.0
        qn = mq @ mq.T + 0.5 * np.eye(w)
        rn = spd(rng, p, 0.25)
        l, pp, e = control.lqe(a, g, c, qn, rn)
        conds, acl_norm = pole_conditioning(a - l @ c, e)
        out["lqe"].append(
            {
                "name": f"lqe/{n}",
                "a": mat(a), "g": mat(g), "c": mat(c), "qn": mat(qn), "rn": mat(rn),
                "l": mat(l), "p": mat(pp), "poles": cplx(e),
                "pole_cond": conds, "acl_norm": acl_norm,
            }
        )

    # Stabilizable but not controllable, shaped like the paper's eq. (36): 16 states, 2
    # inputs, 6 stable states not reachable from u (block-diagonal A, B zero on that block),
    # then hidden by a random orthogonal change of coordinates.
    nc, nu, m = 10, 6, 2
    a1 = rng.standard_normal((nc, nc))
    a2 = stable(rng, nu, margin=0.3)
    a12 = rng.standard_normal((nc, nu))
    a = np.block([[a1, a12], [np.zeros((nu, nc)), a2]])
    b = np.vstack([rng.standard_normal((nc, m)), np.zeros((nu, m))])
    t, _ = np.linalg.qr(rng.standard_normal((nc + nu, nc + nu)))
    a = t @ a @ t.T
    b = t @ b
    q = np.eye(nc + nu)
    r = 0.25 * np.eye(m)
    x = sla.solve_continuous_are(a, b, q, r)
    k, s, e = control.lqr(a, b, q, r)
    conds, acl_norm = pole_conditioning(a - b @ k, e)
    # PBH: every eigenvalue of the A2 block is an uncontrollable mode of (A, B).
    for lam in np.linalg.eigvals(a2):
        sv = np.linalg.svd(np.hstack([a - lam * np.eye(nc + nu), b]), compute_uv=False)
        assert sv[-1] < 1e-10 * sv[0], sv[-1]
    ctrb_rank = nc
    out["care"].append(
        {
            "name": "care/uncontrollable-16",
            "controllable_rank": ctrb_rank,
            "a": mat(a), "b": mat(b), "q": mat(q), "r": mat(r),
            "x": mat(x), "k": mat(k), "s": mat(s), "poles": cplx(e),
            "pole_cond": conds, "acl_norm": acl_norm,
        }
    )

    # Badly scaled: controller-canonical (companion) realizations, entries up to ~4e12,
    # ||X|| up to ~3e25 (realizations this badly scaled are the hard case for a solver).
    for roots in ([-2, -5, -10, -20, -30, -50], [1, -3, -10, -40, -100, -200, -300, -500]):
        n = len(roots)
        coeffs = np.poly(roots)
        a = np.zeros((n, n))
        a[:-1, 1:] = np.eye(n - 1)
        a[-1, :] = -coeffs[1:][::-1]
        b = np.zeros((n, 1))
        b[-1, 0] = 1.0
        q = np.eye(n)
        r = np.eye(1)
        x = sla.solve_continuous_are(a, b, q, r)
        k, s, e = control.lqr(a, b, q, r)
        conds, acl_norm = pole_conditioning(a - b @ k, e)
        out["care"].append(
            {
                "name": f"care/companion-{n}",
                "a": mat(a), "b": mat(b), "q": mat(q), "r": mat(r),
                "x": mat(x), "k": mat(k), "s": mat(s), "poles": cplx(e),
                "pole_cond": conds, "acl_norm": acl_norm,
            }
        )

    path = pathlib.Path("tests/golden/lti_are.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
