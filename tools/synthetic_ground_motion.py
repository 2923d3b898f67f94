#!/usr/bin/env python3
"""Writes data/vrths/synthetic-clough-penzien-seed2024.csv: a synthetic ground acceleration,
stationary Clough-Penzien filtered white noise times a deterministic envelope, in the format
of the vRTHS record (`t,ag`, s and m/s^2).

Run from the repository root: python3 tools/synthetic_ground_motion.py
Python 3 standard library only; the output is fixed by the constants below (seeded, and the
same bytes on every machine: IEEE arithmetic in a fixed order, repr() of each float).

The model (Clough and Penzien, Dynamics of Structures, 1975; Kanai 1957, Tajimi 1960):
white noise w(t) drives the Kanai-Tajimi soil filter
    x_g'' + 2 zeta_g omega_g x_g' + omega_g^2 x_g = -w,
whose absolute acceleration a_kt = -(2 zeta_g omega_g x_g' + omega_g^2 x_g) is high-passed by
the Clough-Penzien filter
    x_f'' + 2 zeta_f omega_f x_f' + omega_f^2 x_f = a_kt,   a_s = x_f''
(which removes the white noise's unbounded ground velocity and displacement at low
frequency). The stationary a_s is shaped by the envelope of Jennings, Housner and Tsai (1968),
    e(t) = (t/t1)^2 (t < t1),  1 (t1 <= t <= t2),  exp(-c (t - t2)) (t > t2),
with t counted from the onset, and scaled to a peak of PGA m/s^2.

Parameter values, fixed before the record was run and not tuned on any result:
- omega_g = 15.6 rad/s, zeta_g = 0.6: Kanai-Tajimi's classic firm-soil values;
- omega_f = 1.56 rad/s (0.1 omega_g), zeta_f = 0.6: the usual Clough-Penzien choice;
- t1 = 2 s, t2 = 10 s, c = 0.25 /s: a strong phase of about 10 s and a decay over 20 s, the
  shape of a moderate near-field record;
- PGA = 3.135 m/s^2, the unscaled peak of the El Centro 1940 NS record in data/vrths/, so that
  the benchmark's 40 % intensity (`scale = 0.4`) gives the same peak ground acceleration;
- 5 s of zeros before the onset and 5.2 s after the motion (31 s long), 41.2 s in all, as the
  El Centro record has (5 s before, 41.18 s in all); record step 0.01 s;
- the noise is band-limited white noise (a Gaussian value held over each 0.01 s step, the
  vRTHS benchmark's noise blocks), integrated by RK4 with 10 substeps per step;
- seed 2024 (Python's random.Random, Mersenne Twister, gauss()).
"""
import math
import random

SEED = 2024
DT = 0.01  # s, record step
SUBSTEPS = 10  # RK4 steps per record step
LEAD = 5.0  # s of zeros before the onset
MOTION = 31.0  # s of motion
TAIL = 5.2  # s of zeros after it
OMEGA_G, ZETA_G = 15.6, 0.6  # Kanai-Tajimi soil filter
OMEGA_F, ZETA_F = 1.56, 0.6  # Clough-Penzien high-pass
T1, T2, C = 2.0, 10.0, 0.25  # envelope (s, s, 1/s)
PGA = 3.135  # m/s^2
OUT = "data/vrths/synthetic-clough-penzien-seed2024.csv"


def derivative(s, w):
    """The four states (x_g, x_g', x_f, x_f') under the held noise value w; returns the
    derivatives and the output a_s = x_f''."""
    xg, vg, xf, vf = s
    a_kt = -(2.0 * ZETA_G * OMEGA_G * vg + OMEGA_G * OMEGA_G * xg)
    ag = -w - 2.0 * ZETA_G * OMEGA_G * vg - OMEGA_G * OMEGA_G * xg
    af = a_kt - 2.0 * ZETA_F * OMEGA_F * vf - OMEGA_F * OMEGA_F * xf
    return (vg, ag, vf, af), af


def rk4(s, w, h):
    k1, _ = derivative(s, w)
    k2, _ = derivative(tuple(x + 0.5 * h * k for x, k in zip(s, k1)), w)
    k3, _ = derivative(tuple(x + 0.5 * h * k for x, k in zip(s, k2)), w)
    k4, _ = derivative(tuple(x + h * k for x, k in zip(s, k3)), w)
    return tuple(x + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)
                 for x, a, b, c, d in zip(s, k1, k2, k3, k4))


def envelope(t):
    if t < T1:
        return (t / T1) ** 2
    if t <= T2:
        return 1.0
    return math.exp(-C * (t - T2))


def main():
    rng = random.Random(SEED)
    n_motion = round(MOTION / DT)
    state = (0.0, 0.0, 0.0, 0.0)
    raw = []
    for k in range(n_motion + 1):
        _, a = derivative(state, 0.0)  # the output at t_k (no feedthrough of w into x_f'')
        raw.append(a * envelope(k * DT))
        w = rng.gauss(0.0, 1.0)
        for _ in range(SUBSTEPS):
            state = rk4(state, w, DT / SUBSTEPS)
    raw[-1] = 0.0  # the motion ends at rest
    peak = max(abs(v) for v in raw)
    scale = PGA / peak
    n_lead, n_tail = round(LEAD / DT), round(TAIL / DT)
    ag = [0.0] * n_lead + [v * scale for v in raw] + [0.0] * n_tail
    with open(OUT, "w") as fh:
        fh.write("t,ag\n")
        for k, v in enumerate(ag):
            fh.write(f"{round(k * DT, 10)!r},{v!r}\n")
    i = max(range(len(ag)), key=lambda k: abs(ag[k]))
    print(f"wrote {OUT}: {len(ag)} samples, {DT} s apart, 0 to {round((len(ag) - 1) * DT, 10)} s, "
          f"peak {abs(ag[i]):.4g} m/s^2 at {round(i * DT, 10)} s")


if __name__ == "__main__":
    main()
