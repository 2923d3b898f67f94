#!/usr/bin/env python3
"""Golden values for the loop margins (src/lti/margins.rs).

Writes tests/golden/margins.json with the inputs (state-space realizations by control.ss,
sample periods) and the outputs of python-control 0.10.1 / scipy 1.14.1 / numpy 2.1.3 (the
versions pinned in tools/golden/requirements.txt):

- control.stability_margins(L, returnall=True, method='poly'): every gain margin (absolute) and
  phase crossover frequency, every phase margin (deg) and gain crossover frequency, and the
  stability margin sm = min |1 + L| = 1/||S||_inf with its frequency; and the default
  (returnall=False) selection: gm with the smallest |log gm|, pm with the smallest |pm|.
- the same crossovers refined by scipy.optimize.brentq on the exact frequency response (the
  polynomial method loses digits for discrete loops: 3e-7 deg in a phase margin here), the
  margins there, and a phase crossover at Nyquist (L(-1) < 0), which the polynomial method omits.
- disk margins (python-control 0.10.1 has none): alpha = 1 / sup_w |S + (sigma - 1)/2| for
  sigma = 0, 1, -1, computed here independently from the exact frequency response (numpy on
  python-control's evaluation of L) on a 200 000-point log grid, the best point refined by
  scipy.optimize.minimize_scalar (bounded, xatol 1e-13) over its neighbouring intervals.

Loops (negative feedback, closed loops stable):
- "third_order": 2 / (s (s+1) (s+2))          (textbook: GM = 3, PM = 32.6 deg)
- "flexible": 2/(s(s+1)) * (16/36) (s^2 + 0.24 s + 36)/(s^2 + 0.24 s + 16)
  (a lightly damped mode: three gain crossovers, two phase crossovers, one PM < 0)
- "proper": (0.3 s^2 + s + 4) / ((s+1)(s+2))  (D != 0, no phase crossover)
- "negative_dc": -0.5 / (s + 1)               (phase crossover at w = 0, GM = 2)
- "third_order_zoh": ZOH of "third_order" at ts = 0.1 s
- "flexible_zoh": ZOH of 2/(s(s+1)) * (16/9)(s^2 + 0.12 s + 9)/(s^2 + 0.16 s + 16) at ts = 0.05 s

Run from the repository root:  python3 tools/golden/margins_golden.py
"""
import json
import pathlib
import warnings

import control
import numpy as np
import scipy.optimize

S = control.tf("s")


def mat(m):
    m = np.atleast_2d(np.asarray(m, dtype=float))
    return [[float(x) for x in row] for row in m]


def floats(v):
    return [float(x) for x in np.asarray(v, dtype=float).ravel()]


def num_or_none(x):
    x = float(x)
    return x if np.isfinite(x) else None


def response(sys, w):
    if sys.isctime():
        return sys(1j * w)
    return sys(np.exp(1j * w * sys.dt))


def disk_alpha(sys, sigma):
    """1 / sup |S + (sigma-1)/2| on the axis (w in [wlo, whi]) and its frequency."""
    c = (sigma - 1.0) / 2.0
    if sys.isctime():
        w = np.logspace(-5, 5, 200_000)
    else:
        w = np.logspace(-5, np.log10(np.pi / sys.dt), 200_000)
    v = np.abs(1.0 / (1.0 + response(sys, w)) + c)
    k = int(np.argmax(v))
    if 0 < k < len(w) - 1:
        f = lambda lw: -abs(1.0 / (1.0 + response(sys, np.exp(lw))) + c)
        r = scipy.optimize.minimize_scalar(
            f, bounds=(np.log(w[k - 1]), np.log(w[k + 1])), method="bounded",
            options={"xatol": 1e-13})
        wpk, vpk = float(np.exp(r.x)), float(-r.fun)
        if vpk < v[k]:
            wpk, vpk = float(w[k]), float(v[k])
    else:
        wpk, vpk = float(w[k]), float(v[k])
    return {"sigma": sigma, "alpha": 1.0 / vpk, "peak": vpk, "omega": wpk,
            "grid_edge": bool(k in (0, len(w) - 1))}


def refine(sys, ws, kind):
    """Crossovers of python-control refined by brentq on the exact response (bracket +-1e-4)."""
    f = {"gain": lambda w: abs(response(sys, w)) - 1.0,
         "phase": lambda w: response(sys, w).imag}[kind]
    out = []
    for w in ws:
        if w == 0.0:  # L(0) is real: nothing to refine
            out.append(0.0)
            continue
        out.append(float(scipy.optimize.brentq(f, w * (1 - 1e-4), w * (1 + 1e-4),
                                               xtol=1e-15, rtol=1e-15)))
    return out


def refined(L, wpc, wgc):
    wp = refine(L, wpc, "phase")
    wg = refine(L, wgc, "gain")
    with np.errstate(divide="ignore"):
        gm = [float(1.0 / abs(response(L, w))) for w in wp]
    pm = [float(np.remainder(np.angle(response(L, w), deg=True), 360.0) - 180.0) for w in wg]
    nyq = None
    if not L.isctime():
        v = complex(L(-1.0))
        if v.real < 0:
            nyq = {"omega": float(np.pi / L.dt), "gain_margin": float(1.0 / abs(v))}
    return {"phase_crossover_w": wp, "gain_margins": gm, "gain_crossover_w": wg,
            "phase_margins_deg": pm, "nyquist_crossover": nyq}


def case(name, L):
    sys = control.ss(L)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, pm, sm, wpc, wgc, wms = control.stability_margins(L, returnall=True, method="poly")
        sel = control.stability_margins(L, method="poly")
    cl = control.feedback(L, 1)
    poles = cl.poles()
    stable = bool(np.all(poles.real < 0)) if L.isctime() else bool(np.all(np.abs(poles) < 1))
    assert stable, name
    return {
        "name": name,
        "ts": None if L.isctime() else float(L.dt),
        "a": mat(sys.A), "b": mat(sys.B), "c": mat(sys.C), "d": mat(sys.D),
        "all": {
            "gain_margins": floats(gm), "phase_crossover_w": floats(wpc),
            "phase_margins_deg": floats(pm), "gain_crossover_w": floats(wgc),
            "stability_margins": floats(sm), "stability_margin_w": floats(wms),
        },
        # brentq on the exact response from python-control's crossovers (its polynomial
        # method loses digits for discrete loops), with the margins there; and the phase
        # crossover at Nyquist (L(-1) real and negative) that the polynomial method omits.
        "refined": refined(L, wpc, wgc),
        "selected": {
            "gain_margin": num_or_none(sel[0]), "phase_margin_deg": num_or_none(sel[1]),
            "stability_margin": num_or_none(sel[2]), "phase_crossover_w": num_or_none(sel[3]),
            "gain_crossover_w": num_or_none(sel[4]),
        },
        "disk": [disk_alpha(L, sg) for sg in (0.0, 1.0, -1.0)],
    }


def main():
    s = S
    third = 2 / (s * (s + 1) * (s + 2))
    flex = 2 / (s * (s + 1)) * (16 / 36) * (s**2 + 0.24 * s + 36) / (s**2 + 0.24 * s + 16)
    flex9 = 2 / (s * (s + 1)) * (16 / 9) * (s**2 + 0.12 * s + 9) / (s**2 + 0.16 * s + 16)
    cases = [
        case("third_order", third),
        case("flexible", flex),
        case("proper", (0.3 * s**2 + s + 4) / ((s + 1) * (s + 2))),
        case("negative_dc", -0.5 / (s + 1)),
        case("third_order_zoh", control.c2d(third, 0.1, "zoh")),
        case("flexible_zoh", control.c2d(flex9, 0.05, "zoh")),
    ]
    out = {
        "generator": "tools/golden/margins_golden.py",
        "versions": {"control": control.__version__, "numpy": np.__version__,
                     "scipy": scipy.__version__},
        "cases": cases,
    }
    path = pathlib.Path(__file__).resolve().parents[2] / "tests" / "golden" / "margins.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
