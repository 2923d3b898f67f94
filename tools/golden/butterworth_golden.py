#!/usr/bin/env python3
"""Golden values for the digital Butterworth low-pass (src/lti/butterworth.rs), the filter of
the adaptive time series compensator (src/controller/ats.rs).

Writes tests/golden/butterworth.json with, per case, scipy 1.14.1 / numpy 2.1.3 (the versions
pinned in tools/golden/requirements.txt):

    sos = scipy.signal.butter(order, cutoff_hz, btype='low', fs=1/ts, output='sos')
    y = scipy.signal.sosfilt(sos, x)
    w, h = scipy.signal.sosfreqz(sos, worN=freqs_hz, fs=1/ts)

The input is a formula the Rust test evaluates itself (no stored input):
    x[k] = (k >= 10) + 0.3 sin(2 pi 7 t) + 0.2 sin(2 pi 61 t) + 0.1 sin(2 pi 0.37 fs t),
    t = k ts, k = 0..n-1.

Cases: the compensator's default (6th order, 20 Hz, 4096 Hz), an odd order (3rd, 50 Hz,
1 kHz), a 4th order at 5 Hz, 1024 Hz.

Run from the repository root:  python3 tools/golden/butterworth_golden.py
"""
import json
import pathlib

import numpy as np
import scipy
import scipy.signal


def signal(n, ts):
    k = np.arange(n)
    t = k * ts
    fs = 1.0 / ts
    return ((k >= 10).astype(float) + 0.3 * np.sin(2 * np.pi * 7.0 * t)
            + 0.2 * np.sin(2 * np.pi * 61.0 * t) + 0.1 * np.sin(2 * np.pi * 0.37 * fs * t))


def case(name, order, cutoff_hz, ts, n):
    sos = scipy.signal.butter(order, cutoff_hz, btype="low", fs=1.0 / ts, output="sos")
    x = signal(n, ts)
    y = scipy.signal.sosfilt(sos, x)
    freqs = [cutoff_hz / 4.0, cutoff_hz / 2.0, cutoff_hz, 2.0 * cutoff_hz, 4.0 * cutoff_hz]
    _, h = scipy.signal.sosfreqz(sos, worN=freqs, fs=1.0 / ts)
    return {"name": name, "order": order, "cutoff_hz": cutoff_hz, "ts": ts, "n": n,
            "sos": [[float(v) for v in row] for row in sos],
            "y": [float(v) for v in y],
            "freqs_hz": freqs, "gain": [float(abs(v)) for v in h]}


def main():
    cases = [
        case("ats_default", 6, 20.0, 1.0 / 4096.0, 2048),
        case("odd_order", 3, 50.0, 1e-3, 1024),
        case("fourth_order", 4, 5.0, 1.0 / 1024.0, 1024),
    ]
    out = {"generator": "tools/golden/butterworth_golden.py",
           "scipy": scipy.__version__, "numpy": np.__version__, "cases": cases}
    path = pathlib.Path("tests/golden/butterworth.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
