"""Condition estimates and a Newton refinement for CARE / DARE solutions.

Used by lti_carex_golden.py. For a solution X of F(X) = 0 with

  CARE  F(X) = A^T X + X A + Q - X B R^-1 B^T X,            K = R^-1 B^T X
  DARE  F(X) = A^T X A - X + Q - A^T X B S^-1 B^T X A,      K = S^-1 B^T X A, S = R + B^T X B

and the closed loop A_c = A - B K, everything here is first-order perturbation theory:

  L       the derivative of F in X:  CARE  L(E) = A_c^T E + E A_c,
                                     DARE  L(E) = A_c^T E A_c - E
          (a Lyapunov / Stein operator, inverted by scipy's Lyapunov solvers);
  D       the derivative of F in the data at fixed X. Writing F = A_c^T Y' ... in the form
          CARE  F = A_c^T X + X A_c + Q + K^T R K,  DARE  F = A_c^T X A_c - X + Q + K^T R K,
          whose derivative in K vanishes at the solution (R K = B^T X resp. S K = B^T X A),
          D(dA, dB, dQ, dR) = dT^T Y + Y^T dT + dQ + K^T dR K  with  dT = dA - dB K and
          Y = X (CARE) or X A_c (DARE);
  J       = -L^-1 D, the derivative of X in the data.

Condition numbers (relative, Frobenius norms, the data as one vector (A, B, Q, R)):

  kappa           ||J||_2 ||(A, B, Q, R)||_F / ||X||_F: the error of X caused by relative
                  perturbations of size eps of the data (the DARE value equals
                  lti_darex_golden.py's complex-step kappa; checked there for DAREX 3, 4);
  kappa_residual  ||L^-1||_2 T / ||X||_F with T the Frobenius norms of the terms of F added
                  up (CARE: ||A^T X|| + ||X A|| + ||Q|| + ||X B R^-1 B^T X||; DARE:
                  ||A^T X A|| + ||X|| + ||Q|| + ||A^T X B S^-1 B^T X A||): the error caused by
                  rounding each term of F to relative eps, which the data-only kappa misses
                  when L is nearly singular (CAREX 17: kappa 73, ||L^-1|| 1.9e9).

A solver that is stable in the sense that its X solves the equation with data and terms
perturbed by a few eps has a relative error of a small multiple of (kappa + kappa_residual)
eps.

Accuracy of scipy's own X: its residual evaluated in extended precision (numpy.longdouble,
64-bit mantissa on x86-64; refused where longdouble is only double) gives the Newton
correction dX = -L^-1 F(X_scipy); ||dX||_F / ||X||_F is scipy's first-order error
(`scipy_error`), and X_scipy + dX (one or two steps, `x_newton`) is the solution to second
order in that error (`newton_error`, the same estimate at the refined X).
"""
import numpy as np
import scipy.linalg as sla
from scipy.sparse.linalg import LinearOperator, svds

# Dense operators up to this many entries, else ARPACK (scipy.sparse.linalg.svds).
DENSE_ENTRIES = 4e6

assert np.finfo(np.longdouble).eps < 1e-18, "needs an extended-precision numpy.longdouble"


def _gain(kind, a, b, r, x):
    if kind == "care":
        k = np.linalg.solve(r, b.T @ x)
        ac = a - b @ k
        return k, ac, x
    k = np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)
    ac = a - b @ k
    return k, ac, x @ ac


def _operators(kind, a, b, r, x):
    """(L^-1, L^-T, J, J^T) on flattened arrays, and the data's length."""
    n = a.shape[0]
    k, ac, y = _gain(kind, a, b, r, x)
    shapes = [a.shape, b.shape, (n, n), r.shape]
    sizes = [int(np.prod(s)) for s in shapes]

    def split(v):
        out, o = [], 0
        for s, sh in zip(sizes, shapes):
            out.append(v[o:o + s].reshape(sh))
            o += s
        return out

    def d(v):
        da, db, dq, dr = split(v)
        dt = da - db @ k
        return dt.T @ y + y.T @ dt + dq + k.T @ dr @ k

    def d_adj(w):
        gt = y @ (w + w.T)
        return np.concatenate([gt.ravel(), (-gt @ k.T).ravel(), w.ravel(), (k @ w @ k.T).ravel()])

    if kind == "care":
        def linv(m):
            return sla.solve_continuous_lyapunov(ac.T, m)

        def linv_adj(m):
            return sla.solve_continuous_lyapunov(ac, m)
    else:
        def linv(m):
            return sla.solve_discrete_lyapunov(ac.T, -m)

        def linv_adj(m):
            return sla.solve_discrete_lyapunov(ac, -m)

    def sq(v):
        return np.ravel(v).reshape(n, n)

    ops = (lambda v: linv(sq(v)).ravel(), lambda v: linv_adj(sq(v)).ravel(),
           lambda v: -linv(d(np.ravel(v))).ravel(), lambda w: -d_adj(linv_adj(sq(w))))
    return ops, sum(sizes)


def _norm2(matvec, rmatvec, rows, cols):
    if rows * cols <= DENSE_ENTRIES:
        dense = np.column_stack([matvec(e) for e in np.eye(cols)])
        return float(np.linalg.norm(dense, 2))
    op = LinearOperator((rows, cols), matvec=matvec, rmatvec=rmatvec, dtype=float)
    return float(svds(op, k=1, return_singular_vectors=False, tol=1e-8)[0])


def _terms(kind, a, b, q, r, x):
    if kind == "care":
        f = x @ b
        return [a.T @ x, x @ a, q, f @ np.linalg.solve(r, f.T)]
    xa, xb = x @ a, x @ b
    return [a.T @ xa, x, q, a.T @ xb @ np.linalg.solve(r + b.T @ xb, b.T @ xa)]


def conditioning(kind, a, b, q, r, x):
    """{kappa, kappa_residual, sep_inv} of the solution x (see the module docs)."""
    n = a.shape[0]
    (linv, linv_adj, jac, jac_adj), nd = _operators(kind, a, b, r, x)
    sep_inv = _norm2(linv, linv_adj, n * n, n * n)
    # the adjoint (used by ARPACK for the large cases): <J v, w> = <v, J^T w> up to the
    # rounding of the Lyapunov solves, which ||L^-1|| ||L|| amplifies
    rng = np.random.default_rng(0)
    v, w = rng.standard_normal(nd), rng.standard_normal(n * n)
    lhs, rhs = jac(v) @ w, v @ jac_adj(w)
    _, ac, _ = _gain(kind, a, b, r, x)
    cond_l = sep_inv * (2 * np.linalg.norm(ac, 2) + np.linalg.norm(ac, 2) ** 2 + 1)
    assert abs(lhs - rhs) <= 1e-13 * cond_l * abs(lhs), (lhs, rhs, cond_l)
    data = np.sqrt(sum(np.linalg.norm(m) ** 2 for m in (a, b, q, r)))
    xn = np.linalg.norm(x)
    norm_j = _norm2(jac, jac_adj, n * n, nd)
    if n <= 10:
        # the closed forms of L and D against the complex-step derivatives of F itself
        cs = -np.linalg.solve(_complex_step(kind, a, b, q, r, x, 4),
                              np.hstack([_complex_step(kind, a, b, q, r, x, i)
                                         for i in range(4)]))
        # (both sides solve with L: they agree to about cond(L) eps)
        tol = (1e-8 + 1e-14 * cond_l) * norm_j
        assert abs(np.linalg.norm(cs, 2) - norm_j) <= tol, (np.linalg.norm(cs, 2), norm_j)
    kappa = norm_j * data / xn
    t = sum(np.linalg.norm(m) for m in _terms(kind, a, b, q, r, x))
    return {"kappa": kappa, "kappa_residual": sep_inv * t / xn, "sep_inv": sep_inv}


def _residual(kind, a, b, q, r, x):
    """F with plain transposes (analytic in every argument, for the complex step)."""
    if kind == "care":
        return x @ a + a.T @ x + q - (x @ b) @ np.linalg.solve(r, b.T @ x)
    xa = x @ a
    return a.T @ xa - x + q - (a.T @ x @ b) @ np.linalg.solve(r + b.T @ x @ b, b.T @ xa)


def _complex_step(kind, a, b, q, r, x, which, h=1e-30):
    """d F / d (A, B, Q, R, X)[which], row-major flattening as in _operators."""
    args = [a, b, q, r, x]
    m = args[which]
    cols = []
    for idx in np.ndindex(m.shape):
        mp = m.astype(complex)
        mp[idx] += 1j * h
        cur = list(args)
        cur[which] = mp
        cols.append(np.imag(_residual(kind, *cur)).ravel() / h)
    return np.array(cols).T


def _solve_ld(s, rhs):
    """s^-1 rhs by Gaussian elimination with partial pivoting in numpy.longdouble."""
    s, rhs = s.copy(), rhs.copy()
    m = s.shape[0]
    for i in range(m):
        p = i + int(np.argmax(np.abs(s[i:, i])))
        s[[i, p]], rhs[[i, p]] = s[[p, i]], rhs[[p, i]]
        f = s[i + 1:, i:i + 1] / s[i, i]
        s[i + 1:, i:] -= f * s[i, i:]
        rhs[i + 1:] -= f * rhs[i]
    out = np.zeros_like(rhs)
    for i in range(m - 1, -1, -1):
        out[i] = (rhs[i] - s[i, i + 1:] @ out[i + 1:]) / s[i, i]
    return out


def residual_ld(kind, a, b, q, r, x):
    """F(x) evaluated in numpy.longdouble, rounded to double at the end."""
    a, b, q, r, x = (np.asarray(m, dtype=np.longdouble) for m in (a, b, q, r, x))
    if kind == "care":
        f = x @ b
        res = x @ a + a.T @ x + q - f @ _solve_ld(r, f.T)
    else:
        xa, xb = x @ a, x @ b
        res = a.T @ xa - x + q - a.T @ xb @ _solve_ld(r + b.T @ xb, b.T @ xa)
    return np.asarray(res, dtype=float)


def _newton_error(kind, a, b, q, r, x):
    (linv, _, _, _), _ = _operators(kind, a, b, r, x)
    dx = -linv(residual_ld(kind, a, b, q, r, x)).reshape(x.shape)
    return dx, float(np.linalg.norm(dx) / np.linalg.norm(x))


def newton_refine(kind, a, b, q, r, x, steps=2):
    """(scipy_error, x_newton, newton_error): x's first-order error, x after up to `steps`
    Newton steps with extended-precision residuals (stopping when a step does not halve the
    estimate), and the estimate at the result."""
    dx, first = _newton_error(kind, a, b, q, r, x)
    err = first
    for _ in range(steps):
        xn = x + dx
        xn = (xn + xn.T) / 2
        dxn, errn = _newton_error(kind, a, b, q, r, xn)
        if not errn < err / 2:
            break
        x, dx, err = xn, dxn, errn
    return first, x, err
