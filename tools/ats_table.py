#!/usr/bin/env python3
"""Prints the tables of docs/ats.md (markdown) from dss-nn output folders.

    for i in 1 2 3 4; do
      dss-nn run configs/vrths-case$i.toml --controllers pi-lead,lqr,ats,ideal \
          --out out/ats/case$i
      dss-nn sweep configs/vrths-case$i-sweep.toml --controllers pi-lead,lqr,ats,ideal \
          --out out/ats/case$i-sweep
    done
    python3 tools/ats_table.py out/ats

Reads <root>/case<i>/summary.csv and <root>/case<i>-sweep/sweep.csv. Ratios are to the
nominal `ideal` row of the same case (J as reported, i.e. rounded to 0.01 %). Median and
worst over the draws that completed; "failed" counts the draws that did not (diverged, over a
limit, not run).
"""
import csv
import os
import statistics
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "out/ats"
ROWS = ["pi-lead", "lqr", "ats", "ideal"]
JS = ["j2", "j4", "j6", "j7"]


def rows(path):
    return list(csv.DictReader(open(path)))


def fmt(v):
    return f"{v:.2f}"


print("Nominal plant (J in %, ratio to `ideal` in parentheses):\n")
print("| case | row | J1 (ms) | J2 | J4 | J6 | J7 |")
print("|---|---|---|---|---|---|---|")
ideal = {}
for i in range(1, 5):
    p = os.path.join(root, f"case{i}", "summary.csv")
    if not os.path.exists(p):
        continue
    by = {r["controller"]: r for r in rows(p)}
    ideal[i] = {j: float(by["ideal"][j]) for j in JS}
    for c in ROWS:
        if c not in by:
            continue
        r = by[c]
        if r["status"] != '"ok"' and r["status"] != "ok":
            print(f"| {i} | `{c}` | {r['status']} | | | | |")
            continue
        cells = [f"{float(r[j]):.2f} ({float(r[j]) / ideal[i][j]:.2f})" for j in JS]
        print(f"| {i} | `{c}` | {r['j1_ms']} | " + " | ".join(cells) + " |")

print("\nPerturbed plants, 20 draws each: median / worst, as ratios to the nominal `ideal` row:\n")
print("| case | row | J2 median / worst | J4 median / worst | J6 median / worst | J7 median / worst | failed |")
print("|---|---|---|---|---|---|---|")
per_draw = {}
for i in range(1, 5):
    p = os.path.join(root, f"case{i}-sweep", "sweep.csv")
    if not os.path.exists(p) or i not in ideal:
        continue
    table = rows(p)
    for c in ROWS:
        mine = [r for r in table if r["controller"] == c]
        okr = [r for r in mine if r["status"] == "ok"]
        failed = len(mine) - len(okr)
        cells = []
        for j in JS:
            v = [float(r[j]) / ideal[i][j] for r in okr]
            cells.append(f"{fmt(statistics.median(v))} / {fmt(max(v))}" if v else "-")
        print(f"| {i} | `{c}` | " + " | ".join(cells) + f" | {failed} |")
    # per draw: ats against lqr
    lqr = {r["sample"]: r for r in table if r["controller"] == "lqr" and r["status"] == "ok"}
    ats = {r["sample"]: r for r in table if r["controller"] == "ats" and r["status"] == "ok"}
    common = sorted(set(lqr) & set(ats), key=int)
    per_draw[i] = {
        j: (sum(float(ats[k][j]) <= float(lqr[k][j]) for k in common), len(common),
            max(float(ats[k][j]) / float(lqr[k][j]) for k in common),
            min(float(ats[k][j]) / float(lqr[k][j]) for k in common))
        for j in JS}

print("\n`ats` against `lqr` on the same draw: draws where `ats` is at most `lqr`, "
      "and the range of `ats` / `lqr`:\n")
print("| case | J2: draws (ratios) | J4: draws (ratios) | J6: draws (ratios) | J7: draws (ratios) |")
print("|---|---|---|---|---|")
for i, d in per_draw.items():
    cells = [f"{d[j][0]} of {d[j][1]} ({d[j][3]:.2f} ... {d[j][2]:.2f})" for j in JS]
    print(f"| {i} | " + " | ".join(cells) + " |")
