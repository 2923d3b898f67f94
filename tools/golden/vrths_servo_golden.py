#!/usr/bin/env python3
"""Golden values for the servo-hydraulic transfer system of the vRTHS benchmark
(src/model/servo_hydraulic.rs).

Writes tests/golden/vrths_servo.json with the inputs (the nominal parameters of the benchmark)
and, computed by python-control / numpy at the versions pinned in
tools/golden/requirements.txt:

- the 5x5 realization in physical coordinates, state [v, v', F, x, xdot] (built here from the
  equations, independently of the Rust code) and its poles (numpy.linalg.eigvals);
- the transfer functions u -> x and u -> F of that realization (control.ss2tf, monic
  denominator; numerator coefficients at rounding level, |c| <= 1e-12 max|c|, dropped), and the
  denominator formed from the parameters by polynomial products (numpy.polymul);
- the frequency responses of both channels at a few frequencies and the DC gains
  (control.dcgain).

Run from the repository root:  python3 tools/golden/vrths_servo_golden.py
"""
import json
import pathlib

import control
import numpy as np

PARAMS = {"a1b0": 2.1283e13, "beta1": 425.0, "beta2": 9.9976e4, "a2": 4.2297e6, "a3": 3.3,
          "gain": 1.0261}
SPECIMEN = {"m_e": 29.13, "k_e": 1.19e6, "zeta_e": 0.0097}
OMEGA = [0.1, 10.0, 100.0, 202.0, 421.9, 1000.0, 1e4]


def mat(m):
    m = np.atleast_2d(np.asarray(m, dtype=float))
    return [[float(x) for x in row] for row in m]


def clist(v):
    v = np.asarray(v, dtype=complex).ravel()
    return {"re": [float(x) for x in v.real], "im": [float(x) for x in v.imag]}


def trim(num):
    """Drops the leading coefficients ss2tf leaves at rounding level (|c| <= 1e-12 max|c|)."""
    num = list(num)
    scale = max(abs(x) for x in num)
    while len(num) > 1 and abs(num[0]) <= 1e-12 * scale:
        num.pop(0)
    return num


def main():
    p, s = PARAMS, SPECIMEN
    m, k = s["m_e"], s["k_e"]
    c = 2.0 * s["zeta_e"] * np.sqrt(k * m)
    a = np.array([
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [-p["beta2"], -p["beta1"], 0.0, -p["a1b0"], 0.0],
        [1.0, 0.0, -p["a3"], 0.0, -p["a2"]],
        [0.0, 0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0 / m, -k / m, -c / m],
    ])
    b = np.array([[0.0], [p["a1b0"] * p["gain"]], [0.0], [0.0], [0.0]])
    cm = np.array([[0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0, 0.0]])
    d = np.zeros((2, 1))
    sys = control.ss(a, b, cm, d)
    poles = np.linalg.eigvals(a)

    tfs = {}
    for name, row in (("x", 0), ("force", 1)):
        sub = control.ss(a, b, cm[row:row + 1, :], d[row:row + 1, :])
        tf = control.ss2tf(sub)
        num = np.atleast_1d(np.squeeze(tf.num[0][0]))
        den = np.atleast_1d(np.squeeze(tf.den[0][0]))
        tfs[name] = {"num": [float(x) for x in trim(num)], "den": [float(x) for x in den]}

    valve = [1.0, p["beta1"], p["beta2"]]
    spec = [m, c, k]
    inner = np.polyadd(np.polymul([1.0, p["a3"]], spec), [p["a2"], 0.0])
    den_formed = np.polyadd(np.polymul(valve, inner), [p["a1b0"]])

    resp = [np.asarray(sys(1j * w)).reshape(2) for w in OMEGA]
    out = {
        "generator": "tools/golden/vrths_servo_golden.py",
        "versions": {"control": control.__version__, "numpy": np.__version__},
        "params": PARAMS,
        "specimen": SPECIMEN,
        "c_e": float(c),
        "a": mat(a), "b": mat(b), "c": mat(cm),
        "poles": clist(poles),
        "tf_x": tfs["x"],
        "tf_force": tfs["force"],
        "den_formed": [float(x) for x in den_formed],
        "omega": OMEGA,
        "freq_x": clist([r[0] for r in resp]),
        "freq_force": clist([r[1] for r in resp]),
        "dc_gain": [float(x) for x in np.asarray(control.dcgain(sys)).ravel()],
    }
    path = pathlib.Path("tests/golden/vrths_servo.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
