#!/usr/bin/env python3
"""Prints the README's vRTHS tables (markdown) from dss-nn output folders.

    for i in 1 2 3 4; do
      cargo run --release -- run configs/vrths-case$i.toml --out out/vrths-case$i
      cargo run --release -- sweep configs/vrths-case$i-sweep.toml --out out/vrths-case$i-sweep
    done
    python3 tools/vrths_table.py out

Reads <root>/vrths-case<i>/summary.csv and <root>/vrths-case<i>-sweep/sweep-summary.csv
(and sweep.csv for the failure count and the ratios to `ideal`).
"""
import csv
import os
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "out"
J = ["j1_ms", "j2", "j3", "j4", "j5", "j6", "j7", "j8", "j9"]
ROWS = ["pi-lead", "lqr", "lqr-nn-emod", "lqr-nn-composite", "ideal"]

print("Nominal plant, J1 in ms, J2-J9 in % (`summary.csv`):\n")
print("| case | controller | " + " | ".join(j.upper().replace("_MS", "") for j in J) + " | status |")
print("|---|---|" + "---|" * (len(J) + 1))
for i in range(1, 5):
    p = os.path.join(root, f"vrths-case{i}", "summary.csv")
    if not os.path.exists(p):
        continue
    for r in csv.DictReader(open(p)):
        print(f"| {i} | `{r['controller']}` | " + " | ".join(r[j] or "-" for j in J) + f" | {r['status']} |")

print("\nPerturbed plants, 20 draws each (`sweep-summary.csv`: median / worst; failed = diverged, "
      "over a limit or not run):\n")
print("| case | controller | J2 median | J2 worst | J4 median | J4 worst | J6 median | J7 median | failed |")
print("|---|---|---|---|---|---|---|---|---|")
for i in range(1, 5):
    p = os.path.join(root, f"vrths-case{i}-sweep", "sweep-summary.csv")
    if not os.path.exists(p):
        continue
    for r in csv.DictReader(open(p)):
        failed = int(r["diverged"]) + int(r.get("limit", 0)) + int(r["failed"])
        print(f"| {i} | `{r['controller']}` | {r['median_j2']} | {r['worst_j2']} | {r['median_j4']} | "
              f"{r['worst_j4']} | {r['median_j6']} | {r['median_j7']} | {failed} |")
