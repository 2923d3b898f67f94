#!/usr/bin/env python3
"""Golden values for the LTI state-space core (src/lti/{statespace,poly,discretize}.rs).

Writes tests/golden/lti_ss.json with BOTH the inputs (matrices, coefficients, frequencies,
sample periods) and the outputs computed by python-control / scipy / numpy at the versions
pinned in tools/golden/requirements.txt:

- c2d: scipy.signal.cont2discrete zoh and bilinear (Tustin, alpha = 1/2, no prewarping)
- freq: continuous frequency response C (jwI - A)^-1 B + D; discrete (zoh) at z = exp(jw ts)
- poles: numpy.linalg.eigvals(A); dc gain: control.dcgain
- interconnections: control.series / parallel / feedback (negative) frequency responses
- named transfer functions: poles, zeros, frequency response, dc gain

Run from the repository root:  python3 tools/golden/lti_ss_golden.py
"""
import json
import pathlib

import control
import numpy as np
import scipy
import scipy.signal

SEED = 20240611
OMEGA = [0.01, 0.3, 1.0, 3.7, 20.0, 150.0]
TS = 0.05


def mat(m):
    m = np.atleast_2d(np.asarray(m, dtype=float))
    return [[float(x) for x in row] for row in m]


def cmat(m):
    m = np.atleast_2d(np.asarray(m, dtype=complex))
    return {"re": mat(m.real), "im": mat(m.imag)}


def clist(v):
    v = np.asarray(v, dtype=complex).ravel()
    return {"re": [float(x) for x in v.real], "im": [float(x) for x in v.imag]}


def random_stable(rng, n, m, p, with_d=True):
    a = rng.standard_normal((n, n))
    shift = max(np.linalg.eigvals(a).real) + 0.3 + rng.uniform(0, 1)
    a = a - shift * np.eye(n)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    d = rng.standard_normal((p, m)) if with_d else np.zeros((p, m))
    return a, b, c, d


def ss_freq(sys, omega):
    return [cmat(np.atleast_2d(sys(1j * w))) for w in omega]


def dss_freq(sys, omega, ts):
    return [cmat(np.atleast_2d(sys(np.exp(1j * w * ts)))) for w in omega]


def main():
    rng = np.random.default_rng(SEED)
    systems = []
    for (n, m, p) in [(1, 1, 1), (3, 1, 1), (4, 2, 3), (6, 3, 2), (9, 2, 2)]:
        a, b, c, d = random_stable(rng, n, m, p)
        sys = control.ss(a, b, c, d)
        zoh = scipy.signal.cont2discrete((a, b, c, d), TS, method="zoh")
        tus = scipy.signal.cont2discrete((a, b, c, d), TS, method="bilinear")
        dz = control.ss(zoh[0], zoh[1], zoh[2], zoh[3], TS)
        dt = control.ss(tus[0], tus[1], tus[2], tus[3], TS)
        omega_d = [w for w in OMEGA if w < np.pi / TS]
        systems.append({
            "a": mat(a), "b": mat(b), "c": mat(c), "d": mat(d),
            "ts": TS,
            "zoh": {"a": mat(zoh[0]), "b": mat(zoh[1]), "c": mat(zoh[2]), "d": mat(zoh[3])},
            "tustin": {"a": mat(tus[0]), "b": mat(tus[1]), "c": mat(tus[2]), "d": mat(tus[3])},
            "omega": OMEGA,
            "freq": ss_freq(sys, OMEGA),
            "omega_d": omega_d,
            "freq_zoh": dss_freq(dz, omega_d, TS),
            "freq_tustin": dss_freq(dt, omega_d, TS),
            "poles": clist(np.linalg.eigvals(a)),
            "dc_gain": mat(control.dcgain(sys)),
            "dc_gain_zoh": mat(control.dcgain(dz)),
        })

    # Interconnections of two random systems (G: 2 in, 2 out; K: 2 in, 2 out).
    ga, gb, gc, gd = random_stable(rng, 4, 2, 2)
    ka, kb, kc, kd = random_stable(rng, 3, 2, 2)
    g = control.ss(ga, gb, gc, 0.3 * gd)
    k = control.ss(ka, kb, kc, 0.2 * kd)
    inter = {
        "g": {"a": mat(g.A), "b": mat(g.B), "c": mat(g.C), "d": mat(g.D)},
        "k": {"a": mat(k.A), "b": mat(k.B), "c": mat(k.C), "d": mat(k.D)},
        "omega": OMEGA,
        # series(g, k) in python-control is k * g (g first).
        "series": ss_freq(control.series(g, k), OMEGA),
        "parallel": ss_freq(control.parallel(g, k), OMEGA),
        "feedback_neg": ss_freq(control.feedback(g, k, sign=-1), OMEGA),
        "feedback_pos": ss_freq(control.feedback(g, k, sign=1), OMEGA),
    }

    # Named transfer functions.
    named = []
    tfs = [
        ("suspension", [300.0, 4.0e5], [12.0, 300.0, 4.0e5]),
        ("first_order", [2.0], [1.0, 2.0]),
        ("third_order", [1.0, 0.2, 4.0], [1.0, 2.0, 3.0, 1.0]),
        ("biproper", [2.0, 3.0, 5.0], [1.0, 0.4, 9.0]),
        ("light_damping", [25.0], [1.0, 2 * 1e-3 * 5.0, 25.0]),
    ]
    omega_tf = [0.1, 1.0, 4.99, 5.0, 30.0, 182.0, 1000.0]
    for name, num, den in tfs:
        tf = control.tf(num, den)
        named.append({
            "name": name, "num": num, "den": den,
            "omega": omega_tf,
            "freq": [cmat(np.atleast_2d(tf(1j * w))) for w in omega_tf],
            "poles": clist(np.roots(den)),
            "zeros": clist(np.roots(num)) if len(num) > 1 else clist([]),
            "dc_gain": float(np.real(control.dcgain(tf))),
        })

    out = {
        "generator": "tools/golden/lti_ss_golden.py",
        "versions": {"numpy": np.__version__, "scipy": scipy.__version__,
                     "control": control.__version__},
        "seed": SEED,
        "systems": systems,
        "interconnections": inter,
        "tfs": named,
    }
    path = pathlib.Path(__file__).resolve().parents[2] / "tests" / "golden" / "lti_ss.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
