#!/usr/bin/env python3
"""Golden values for the Welch PSD of the DSS error (src/sim/spectrum.rs).

Writes tests/golden/welch.json with the inputs (signals, sample periods, segment lengths) and
the one-sided PSDs of scipy 1.14.1 / numpy 2.1.3 (the versions pinned in
tools/golden/requirements.txt):

    f, p = scipy.signal.welch(x, fs=1/ts, window='hann', nperseg=n, noverlap=n//2,
                              detrend='constant', scaling='density')

Cases (signals drawn from numpy's default_rng with fixed seeds, stored in the file):
- "noise_sine": white noise (sigma 1e-4) plus a 37 Hz sine of 2e-4, ts = 1e-3, N = 3000,
  n = 256 (22 segments);
- "offset_ramp": an offset, a slow ramp and noise, ts = 0.01, N = 1000, n = 64: the constant
  detrend removes each segment's mean, not the ramp;
- "one_segment": N = n = 128, ts = 2e-3 (one segment, no averaging);
- "short": N = 40, n = 16, ts = 5e-4 (4 segments; the tail of 8 samples is unused);
- "run_2s": N = 2001 (a 2 s run at 1 kHz), n = 128 from the segment-length rule.

Run from the repository root:  python3 tools/golden/welch_golden.py
"""
import json
import pathlib

import numpy as np
import scipy
import scipy.signal


def case(name, x, ts, n):
    f, p = scipy.signal.welch(x, fs=1.0 / ts, window="hann", nperseg=n, noverlap=n // 2,
                              detrend="constant", scaling="density")
    return {"name": name, "ts": ts, "nperseg": n, "x": [float(v) for v in x],
            "freq_hz": [float(v) for v in f], "psd": [float(v) for v in p]}


def main():
    cases = []
    rng = np.random.default_rng(20)
    t = np.arange(3000) * 1e-3
    cases.append(case("noise_sine", 1e-4 * rng.standard_normal(3000)
                      + 2e-4 * np.sin(2 * np.pi * 37.0 * t), 1e-3, 256))
    rng = np.random.default_rng(21)
    t = np.arange(1000) * 0.01
    cases.append(case("offset_ramp", 3e-3 + 1e-4 * t + 5e-5 * rng.standard_normal(1000),
                      0.01, 64))
    rng = np.random.default_rng(22)
    cases.append(case("one_segment", rng.standard_normal(128), 2e-3, 128))
    rng = np.random.default_rng(23)
    cases.append(case("short", rng.uniform(-1.0, 1.0, 40), 5e-4, 16))
    rng = np.random.default_rng(24)
    t = np.arange(2001) * 1e-3
    cases.append(case("run_2s", 1e-5 * rng.standard_normal(2001)
                      + 5e-5 * np.sin(2 * np.pi * 3.3 * t + 0.4), 1e-3, 128))
    out = {"generator": "tools/golden/welch_golden.py",
           "versions": {"numpy": np.__version__, "scipy": scipy.__version__},
           "cases": cases}
    path = pathlib.Path("tests/golden/welch.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
