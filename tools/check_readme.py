#!/usr/bin/env python3
"""Reruns the commands behind the tables of numbers in README.md (and docs/*.md) and compares.

    python3 tools/check_readme.py                 # the fast tables (CI, .ci/run): ~25 s
    python3 tools/check_readme.py --slow          # also the law-(32) study, sweeps, vRTHS
    python3 tools/check_readme.py --only paper-ise,margins --out /tmp/rd --reuse

Python 3 standard library only. It runs the release binary (`--bin`, default
`$CARGO_TARGET_DIR/release/dss-nn` or `target/release/dss-nn`, as `cargo build --release` or
`cargo test --release` leave it) into a temporary folder (or `--out DIR`; `--reuse` skips a
command whose output is already there), reads the CSV / JSON files it wrote, and compares
every checked cell of the README's markdown tables with the measured value within the
printed digits: `|README - measured| <= half a unit of the README's last digit` (plus half a
unit of the source's last digit where the source is itself printed text, the law-(32)
study). Prints one line per checked value, then `N passed, M failed` alone on a line;
exits 1 on any mismatch (or a table it cannot find: a renamed heading or header fails).

The mapping, README table -> command -> file and column (`CHECKS` below):

  fast (CI)
    paper-ise    "Reproducing the paper", header `paper.toml` ISE y1 ...
                 run configs/paper.toml, configs/nominal.toml -> summary.csv ise_y1, ise_y2,
                 ise_total; "vs lqr" = ise_total / ise_total of lqr
    bands        "Reproducing the paper", header 2-5 s ...: run configs/paper.toml ->
                 timeseries-<id>.csv: RMS of sqrt(y1^2 + y2^2) over t in [a, b), max |uf1|;
                 the header's chirp frequencies from the chirp 10 -> 2 Hz over 20 s
    margins      "Reproducing the paper", header break point ...: design configs/paper.toml
                 -> design.json margins (phase margin and its frequency, delay margin, disk
                 margin alpha, its frequency, gain range and phase; gain margin null = inf)
    holdouts     "Beyond the paper: a composite ...", header scenario | `lqr` ...: run
                 configs/paper.toml, road.toml, upchirp.toml, paper-60s.toml -> summary.csv
                 ise_total; ratios lqr / composite and emod / composite; max_abs_uf
  slow (--slow; minutes on 2 cores, not in CI)
    law32-*      "Law (32), Theorem 2 ..." (five tables): cargo run --release --example
                 law32_study -> its markdown tables on stdout, row by row
    sweep        "Robustness sweep": sweep configs/paper-sweep.toml -> sweep-summary.csv
                 (median, p90, worst, wins, median ratio) and sweep.csv (worst ratio per rig)
    sweep-holdout "Hold-out: a fresh seed" (docs/sweeps.md): the same with --set sweep.seed=7
    vrths-*      "The RTHS benchmark" (three tables): run configs/vrths-case<i>.toml and
                 sweep configs/vrths-case<i>-sweep.toml -> summary.csv j1_ms..j9, status;
                 sweep-summary.csv median_j2, worst_j2, median_j4, worst_j4, diverged + failed
    vrths-law32  "Law (32) behind the guard" (docs/inverse-compensator.md): the nominal runs
                 above -> summary.csv j2, j4, j6, j7 of lqr, lqr-nn-param-error, lqr-nn-inverse;
                 max_abs_uf (um) and fallbacks of lqr-nn-param-error
    vrths-holdout "A hold-out record" (docs/inverse-compensator.md): run configs/vrths-case1,3
                 on data/vrths/synthetic-clough-penzien-seed2024.csv (40 %, and case 3 at 27 %)
                 with every row -> summary.csv j2, j4 (and / lqr), j6, j7, fallbacks; the rows
                 that stopped: status (stroke) and the times
    ats-*        "Results on the vRTHS benchmark" (docs/ats.md, three tables): run and sweep
                 of configs/vrths-case<i>*.toml with --controllers pi-lead,lqr,ats,ideal ->
                 summary.csv j1_ms, j2, j4, j6, j7 and their ratios to `ideal`; sweep.csv:
                 median / worst ratios to the nominal `ideal`, failed draws, and `ats` against
                 `lqr` draw by draw (draws with `ats` <= `lqr`, min ... max of the ratio)

Not checked: the tables of "A discrete, delay-aware design" (being revised separately), the
tuning history ("What each part buys", measured while tuning: no command reproduces it),
timings (Performance, C API), and tables without numbers. The numbers quoted in running text
that tests assert are asserted there (tests/design/design_margins.rs, tests/nn/, tests/lti/).
"""
import argparse
import glob
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONTROLLERS = ["lqr", "lqr-nn-emod", "lqr-nn-param-error", "lqr-nn-composite"]

# ---------------------------------------------------------------------------- markdown


def split_row(line):
    """Cells of a markdown table row: split on unescaped `|` (GFM), `\\|` kept as `|`."""
    body = line.strip()
    if body.startswith("|"):
        body = body[1:]
    if body.endswith("|") and not body.endswith("\\|"):
        body = body[:-1]
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", body)]


def parse_tables(text):
    """Every table of a markdown text: {heading, header, rows, line} (rows: lists of cells),
    the heading being the nearest one above it."""
    tables, heading, fence = [], "", False
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith("```"):
            fence = not fence
        elif not fence and line.startswith("#"):
            heading = line.lstrip("#").strip()
        elif (not fence and line.lstrip().startswith("|") and i + 1 < len(lines)
              and re.fullmatch(r"\s*\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*", lines[i + 1])):
            start = i
            header = split_row(line)
            rows = []
            i += 2
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(split_row(lines[i]))
                i += 1
            tables.append({"heading": heading, "header": header, "rows": rows, "line": start + 1})
            continue
        i += 1
    return tables


def find_table(tables, heading, header_has):
    """The one table under a heading starting with `heading` whose header has every cell
    of `header_has` (substring match); None if not exactly one."""
    hits = [t for t in tables if t["heading"].startswith(heading)
            and all(any(h in c for c in t["header"]) for h in header_has)]
    return hits[0] if len(hits) == 1 else None


# ---------------------------------------------------------------------------- numbers

# not inside a word (`y1`, `J9`), a unit may follow (`113x`, `5.00 Hz`, `141.1°`)
NUMBER = re.compile(r"∞|(?<![\w.])-?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\d.])")


def numbers(cell):
    """The numbers of a cell as (value, half a unit of the last printed digit)."""
    out = []
    for m in NUMBER.finditer(cell.replace("−", "-")):
        s = m.group(0)
        if s == "∞":
            out.append((math.inf, 0.0))
            continue
        mant, _, exp = s.partition("e")
        decimals = len(mant.partition(".")[2])
        out.append((float(s), 0.5 * 10.0 ** (-decimals) * 10.0 ** int(exp or 0)))
    return out


def tick(cell):
    """The first backticked token of a cell (`lqr-nn-emod` (law 18) -> lqr-nn-emod)."""
    m = re.search(r"`([^`]+)`", cell)
    return m.group(1) if m else cell.strip()


class Report:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def line(self, ok, what, detail):
        print(f"{'ok  ' if ok else 'FAIL'} {what}: {detail}")
        if ok:
            self.passed += 1
        else:
            self.failed += 1

    def cell(self, what, cell, want, source_half=0.0):
        """Compare a README cell with the expected values: a list of numbers (None: any), a
        string (text, compared whole), or a (numbers, text) pair."""
        if isinstance(want, str):
            self.line(cell == want, what, f"README {cell!r}, measured {want!r}")
            return
        got = numbers(cell)
        if len(got) != len(want):
            self.line(False, what, f"README {cell!r} has {len(got)} numbers, expected "
                                   f"{len(want)}: {want}")
            return
        for k, ((v, half), w) in enumerate(zip(got, want)):
            if w is None:
                continue
            if math.isinf(v) or math.isinf(w):
                ok = v == w
            else:
                ok = abs(v - w) <= (half + source_half) * (1 + 1e-9) + 1e-300
            tag = f"{what}" + (f" [{k + 1}]" if len(want) > 1 else "")
            self.line(ok, tag, f"README {v:g} (±{half:g}), measured {w:.6g}")


# ---------------------------------------------------------------------------- outputs


class Runner:
    def __init__(self, binary, out, reuse):
        self.binary, self.out, self.reuse = binary, out, reuse
        self.seconds = 0.0
        self.done = set()

    def dss(self, name, args, marker):
        """`dss-nn <args> --out OUT/name`, once per invocation of this script, and not at all
        with --reuse when OUT/name/marker exists."""
        folder = os.path.join(self.out, name)
        if folder in self.done:
            return folder
        self.done.add(folder)
        if not (self.reuse and os.path.exists(os.path.join(folder, marker))):
            t = time.monotonic()
            subprocess.run([self.binary] + args + ["--out", folder, "--quiet"], cwd=ROOT,
                           check=True)
            dt = time.monotonic() - t
            self.seconds += dt
            print(f"ran  dss-nn {' '.join(args)}  ({dt:.1f} s)")
        return folder

    def run(self, config):
        return self.dss(config, ["run", f"configs/{config}.toml", "--no-plots"], "summary.csv")

    def summary(self, config):
        path = os.path.join(self.run(config), "summary.csv")
        return {r["controller"]: r for r in csv.DictReader(open(path, newline=""))}

    def design(self, config):
        folder = self.dss(f"design-{config}", ["design", f"configs/{config}.toml", "--no-plots"],
                          "design.json")
        return json.load(open(os.path.join(folder, "design.json")))

    def sweep(self, config):
        return self.dss(config, ["sweep", f"configs/{config}.toml"], "sweep-summary.csv")

    def study(self):
        """The law-(32) study's stdout (cached in OUT/law32_study.md)."""
        path = os.path.join(self.out, "law32_study.md")
        if not (self.reuse and os.path.exists(path)):
            t = time.monotonic()
            text = subprocess.run(["cargo", "run", "--release", "--quiet", "--example",
                                   "law32_study"], cwd=ROOT, check=True, capture_output=True,
                                  text=True).stdout
            open(path, "w").write(text)
            self.seconds += time.monotonic() - t
            print(f"ran  cargo run --release --example law32_study  "
                  f"({time.monotonic() - t:.1f} s)")
        return open(path).read()


def f(x):
    return float(x) if x not in ("", None) else None


# ---------------------------------------------------------------------------- fast checks


def check_paper_ise(t, run, rep):
    runs = {c: run.summary(c) for c in ("paper", "nominal")}
    ref = {c: f(runs[c]["lqr"]["ise_total"]) for c in runs}
    cols = {  # header cell -> (scenario, value of a summary row)
        "`paper.toml` ISE y1": ("paper", lambda r: f(r["ise_y1"])),
        "ISE y2": ("paper", lambda r: f(r["ise_y2"])),
        "ISE total": ("paper", lambda r: f(r["ise_total"])),
        "`nominal.toml` ISE total": ("nominal", lambda r: f(r["ise_total"])),
    }
    for row in t["rows"]:
        key = tick(row[0])
        seen_total = {}
        for h, cell in zip(t["header"][1:], row[1:]):
            if h == "vs `lqr`":
                # the first "vs lqr" follows paper.toml's total, the second nominal.toml's
                sc = "paper" if "paper" not in seen_total else "nominal"
                seen_total[sc] = True
                v = f(runs[sc][key]["ise_total"]) / ref[sc]
                rep.cell(f"paper-ise {key} / {sc} vs lqr", cell, [v])
            else:
                sc, get = cols[h]
                rep.cell(f"paper-ise {key} / {h}", cell, [get(runs[sc][key])])


def read_series(folder, controller):
    with open(os.path.join(folder, f"timeseries-{controller}.csv"), newline="") as fh:
        r = csv.reader(fh)
        head = next(r)
        it, i1, i2, iu = (head.index(k) for k in ("t", "y1", "y2", "uf1"))
        rows = [(float(x[it]), float(x[i1]), float(x[i2]), float(x[iu])) for x in r]
    return rows


def check_bands(t, run, rep):
    folder = run.run("paper")
    windows = []
    for h in t["header"][1:]:
        m = re.match(r"(\d+)-(\d+) s \(([\d.]+)-([\d.]+) Hz\)", h)
        if m:
            a, b = float(m.group(1)), float(m.group(2))
            # the paper chirp: 10 -> 2 Hz, linear over 20 s
            rep.cell(f"bands header {h}", f"{m.group(3)} {m.group(4)}",
                     [10 - 0.4 * a, 10 - 0.4 * b])
            windows.append((a, b))
        else:
            windows.append(None)
    for row in t["rows"]:
        key = tick(row[0])
        series = read_series(folder, key)
        for w, h, cell in zip(windows, t["header"][1:], row[1:]):
            if w is None:  # max |u_f1|
                rep.cell(f"bands {key} / max |u_f1|", cell, [max(abs(s[3]) for s in series)])
                continue
            sq = [y1 * y1 + y2 * y2 for (tt, y1, y2, _) in series
                  if w[0] - 1e-9 <= tt < w[1] - 1e-9]
            rep.cell(f"bands {key} / {h}", cell, [math.sqrt(sum(sq) / len(sq))])


def check_margins(t, run, rep):
    m = run.design("paper")["margins"]
    rows = {f"u{e['channel']}": e for e in m["input_u"]}
    rows.update({f"y{e['channel']}": e for e in m["output_y"]})
    for row in t["rows"]:
        key = tick(row[0])
        e = rows[key]
        gm = math.inf if e["gain_margin_db"] is None else e["gain_margin_db"]
        rep.cell(f"margins {key} / gain margin", row[1], [gm])
        rep.cell(f"margins {key} / phase margin", row[2],
                 [e["phase_margin_deg"], e["phase_margin_freq_hz"]])
        rep.cell(f"margins {key} / delay margin (ms)", row[3], [1e3 * e["delay_margin_s"]])
        rep.cell(f"margins {key} / disk margin", row[4],
                 [e["disk_margin_alpha"], e["disk_margin_freq_hz"], e["disk_gain_range"][0],
                  e["disk_gain_range"][1], e["disk_phase_deg"]])


def check_holdouts(t, run, rep):
    for row in t["rows"]:
        sc = tick(row[0]).removesuffix(".toml")
        s = run.summary(sc)
        ise = {c: f(s[c]["ise_total"]) for c in CONTROLLERS}
        uf = {c: f(s[c]["max_abs_uf"]) for c in CONTROLLERS}
        comp = ise["lqr-nn-composite"]
        for c, cell in zip(CONTROLLERS, row[1:5]):
            rep.cell(f"holdouts {sc} / {c}", cell, [ise[c]])
        rep.cell(f"holdouts {sc} / composite vs lqr, vs emod", row[5],
                 [ise["lqr"] / comp, ise["lqr-nn-emod"] / comp])
        rep.cell(f"holdouts {sc} / max |u_f| composite, emod", row[6],
                 [uf["lqr-nn-composite"], uf["lqr-nn-emod"]])


# ---------------------------------------------------------------------------- slow checks


def study_tables(run):
    return parse_tables(run.study())


def compare_rows(name, t, src, rep, columns, key=None, label_cols=1):
    """README rows against the study's rows (matched by `key(cells)` or by position), the
    README's column i against the source's column columns[i] (None: skip)."""
    if key is None:
        pairs = list(zip(t["rows"], src["rows"]))
        if len(t["rows"]) != len(src["rows"]):
            rep.line(False, f"{name} rows", f"README {len(t['rows'])}, study {len(src['rows'])}")
    else:
        by = {key(r): r for r in src["rows"]}
        pairs = [(r, by.get(key(r))) for r in t["rows"]]
    for r, s in pairs:
        label = " ".join(tick(c) for c in r[:label_cols])
        if s is None:
            rep.line(False, f"{name} {label}", "no such row in the study's output")
            continue
        for i, j in enumerate(columns):
            if j is None:
                continue
            got = numbers(s[j])
            what = f"{name} {label} / {t['header'][i]}"
            if not got:
                rep.cell(what, r[i], s[j])  # text: `refused`, `not reached`
            else:
                rep.cell(what, r[i], [v for (v, _) in got], max(h for (_, h) in got))


def study_table(run, header_has):
    t = find_table(study_tables(run), "", header_has)
    if t is None:
        raise LookupError(f"law32_study printed no table with {header_has}")
    return t


def check_law32_filters(t, run, rep):
    src = study_table(run, ["exponential Euler", "exact / exponential Euler"])
    compare_rows("law32-filters", t, src, rep, [None, 1, 2, 3, 4], key=lambda r: tick(r[0]))


def check_law32_sources(t, run, rep):
    src = study_table(run, ["(32) `observer`"])
    compare_rows("law32-sources", t, src, rep, [None, 1, 2, 3, 4, 5],
                 key=lambda r: tick(r[0]))


def check_law32_residuals(t, run, rep):
    src = study_table(run, ["r_d", "‖F_ls‖"])
    key = lambda r: (tick(r[0]), r[1].split(",")[0].strip().lower())  # noqa: E731
    compare_rows("law32-residuals", t, src, rep, [None, None, 2, 3, 4, 5, 6], key=key,
                 label_cols=2)


def check_law32_matched(t, run, rep):
    src = study_table(run, ["gains", "same, 1 s window"])
    compare_rows("law32-matched", t, src, rep, [None, 1, 2, 3, 4, 5], label_cols=2)


def check_law32_coordinates(t, run, rep):
    src = study_table(run, ["balanced (minimal part)"])
    compare_rows("law32-coordinates", t, src, rep, [None, 1, 2, 3, 4], key=lambda r: tick(r[0]))


def check_sweep(t, run, rep, folder=None):
    folder = folder or run.sweep("paper-sweep")
    summ = {r["controller"]: r for r in csv.DictReader(open(os.path.join(folder,
                                                                          "sweep-summary.csv")))}
    per = {}
    for r in csv.DictReader(open(os.path.join(folder, "sweep.csv"))):
        per.setdefault(r["controller"], {})[r["sample"]] = f(r["ise_total"])
    for row in t["rows"]:
        c = tick(row[0])
        s = summ[c]
        rep.cell(f"sweep {c} / median", row[1], [f(s["median_ise_total"])])
        rep.cell(f"sweep {c} / p90", row[2], [f(s["p90_ise_total"])])
        rep.cell(f"sweep {c} / worst", row[3], [f(s["worst_ise_total"])])
        if c == "lqr":
            rep.cell(f"sweep {c} / wins", row[4], "-")
            rep.cell(f"sweep {c} / median ratio", row[5], [1.0])
            rep.cell(f"sweep {c} / worst ratio", row[6], [1.0])
            continue
        rep.cell(f"sweep {c} / wins", row[4],
                 [f(s["wins_vs_lqr"]), f(s["samples"]), 100 * f(s["win_rate_vs_lqr"])])
        rep.cell(f"sweep {c} / median ratio", row[5], [f(s["median_ise_ratio_vs_lqr"])])
        worst = max(v / per["lqr"][k] for k, v in per[c].items())
        rep.cell(f"sweep {c} / worst ratio", row[6], [worst])


def check_sweep_holdout(t, run, rep):
    # the fresh seed (hold-out): the same sweep with sweep.seed = 7
    folder = run.dss("paper-sweep-seed7", ["sweep", "configs/paper-sweep.toml", "--set",
                                          "sweep.seed=7"], "sweep-summary.csv")
    check_sweep(t, run, rep, folder)


J = ["j1_ms", "j2", "j3", "j4", "j5", "j6", "j7", "j8", "j9"]


def vrths(run, i):
    return run.summary(f"vrths-case{i}")


def check_vrths_published(t, run, rep):
    s = vrths(run, 1)["pi-lead"]
    for row in t["rows"]:
        if row[0] == "dss-nn":
            for j, cell in zip(J, row[1:]):
                rep.cell(f"vrths-published pi-lead / {j}", cell, [f(s[j])])


def check_vrths_nominal(t, run, rep):
    for row in t["rows"]:
        case, c = row[0], tick(row[1])
        s = vrths(run, int(case))[c]
        if s["status"] != "ok":
            # `stroke limit exceeded at t = 32.62 s`: the time the run stopped
            rep.cell(f"vrths-nominal {case} {c} / stopped at (s)", row[2],
                     [f(s["diverged_at_s"])])
            rep.line("stroke" in row[2] and "stroke" in s["status"],
                     f"vrths-nominal {case} {c} / status", f"README {row[2]!r}, "
                                                           f"measured {s['status']!r}")
            continue
        for j, cell in zip(J, row[2:]):
            rep.cell(f"vrths-nominal {case} {c} / {j}", cell, [f(s[j])])


def check_vrths_perturbed(t, run, rep):
    for row in t["rows"]:
        case, c = row[0], tick(row[1])
        folder = run.sweep(f"vrths-case{case}-sweep")
        s = {r["controller"]: r for r in
             csv.DictReader(open(os.path.join(folder, "sweep-summary.csv")))}[c]
        for col, cell in zip(["median_j2", "worst_j2", "median_j4", "worst_j4"], row[2:6]):
            rep.cell(f"vrths-perturbed {case} {c} / {col}", cell, [f(s[col])])
        rep.cell(f"vrths-perturbed {case} {c} / failed", row[6],
                 [f(s["diverged"]) + f(s.get("limit", "0")) + f(s["failed"])])


ATS_ROWS = "pi-lead,lqr,ats,ideal"
ATS_J = ["j2", "j4", "j6", "j7"]


def ats_nominal(run, i):
    folder = run.dss(f"ats-case{i}", ["run", f"configs/vrths-case{i}.toml", "--controllers",
                                      ATS_ROWS, "--no-plots"], "summary.csv")
    return {r["controller"]: r for r in csv.DictReader(open(os.path.join(folder,
                                                                          "summary.csv")))}


def ats_sweep(run, i):
    folder = run.dss(f"ats-case{i}-sweep", ["sweep", f"configs/vrths-case{i}-sweep.toml",
                                            "--controllers", ATS_ROWS], "sweep-summary.csv")
    return list(csv.DictReader(open(os.path.join(folder, "sweep.csv"))))


def check_ats_nominal(t, run, rep):
    for row in t["rows"]:
        case, c = int(row[0]), tick(row[1])
        s = ats_nominal(run, case)
        ideal = s["ideal"]
        rep.cell(f"ats-nominal {case} {c} / j1_ms", row[2], [f(s[c]["j1_ms"])])
        for j, cell in zip(ATS_J, row[3:]):
            rep.cell(f"ats-nominal {case} {c} / {j}", cell,
                     [f(s[c][j]), f(s[c][j]) / f(ideal[j])])


def check_ats_perturbed(t, run, rep):
    for row in t["rows"]:
        case, c = int(row[0]), tick(row[1])
        ideal = ats_nominal(run, case)["ideal"]
        mine = [r for r in ats_sweep(run, case) if r["controller"] == c]
        good = [r for r in mine if r["status"] == "ok"]
        for j, cell in zip(ATS_J, row[2:]):
            v = sorted(f(r[j]) / f(ideal[j]) for r in good)
            med = v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])
            rep.cell(f"ats-perturbed {case} {c} / {j}", cell, [med, v[-1]])
        if len(row) > 6:
            rep.cell(f"ats-perturbed {case} {c} / failed", row[6], [len(mine) - len(good)])


def check_ats_per_draw(t, run, rep):
    for row in t["rows"]:
        case = int(row[0])
        table = ats_sweep(run, case)
        by = {c: {r["sample"]: r for r in table if r["controller"] == c and r["status"] == "ok"}
              for c in ("lqr", "ats")}
        common = sorted(set(by["lqr"]) & set(by["ats"]), key=int)
        for j, cell in zip(ATS_J, row[1:]):
            ratios = [f(by["ats"][k][j]) / f(by["lqr"][k][j]) for k in common]
            rep.cell(f"ats-per-draw {case} / {j}", cell,
                     [sum(r <= 1.0 for r in ratios), len(common), min(ratios), max(ratios)])


def check_vrths_law32(t, run, rep):
    for row in t["rows"]:
        case = int(row[0])
        s = vrths(run, case)
        rows = ["lqr", "lqr-nn-param-error", "lqr-nn-inverse"]
        for j, cell in zip(ATS_J, row[1:5]):
            rep.cell(f"vrths-law32 {case} / {j}", cell, [f(s[c][j]) for c in rows])
        pe = s["lqr-nn-param-error"]
        rep.cell(f"vrths-law32 {case} / max |u_f| (um)", row[5], [1e6 * f(pe["max_abs_uf"])])
        rep.cell(f"vrths-law32 {case} / fallbacks", row[6], [f(pe["fallbacks"])])


HOLDOUT_RECORD = 'signal.path="../data/vrths/synthetic-clough-penzien-seed2024.csv"'
HOLDOUT_ROWS = ("pi-lead,lqr,lqr-nn-emod,lqr-nn-param-error,lqr-nn-composite,lqr-nn-inverse,"
                "ats,ideal")


def holdout(run, case, percent):
    args = ["run", f"configs/vrths-case{case}.toml", "--no-plots", "--set", HOLDOUT_RECORD,
            "--controllers", HOLDOUT_ROWS]
    if percent != 40:
        args += ["--set", f"signal.scale={percent / 100}"]
    folder = run.dss(f"holdout-case{case}-{percent}", args, "summary.csv")
    return {r["controller"]: r for r in csv.DictReader(open(os.path.join(folder,
                                                                          "summary.csv")))}


def check_vrths_holdout(t, run, rep):
    for row in t["rows"]:
        case, percent = (int(v) for v in re.findall(r"\d+", row[0]))
        s = holdout(run, case, percent)
        what = f"vrths-holdout {case} {percent} % {row[1]}"
        if "stroke" in row[2]:
            stopped = [c for c in s if c != "ideal"] if "every row" in row[1] else [tick(row[1])]
            for c in stopped:
                rep.line("stroke" in s[c]["status"], f"{what} / {c} status",
                         f"README {row[2]!r}, measured {s[c]['status']!r}")
            times = sorted(f(s[c]["diverged_at_s"]) for c in stopped)
            rep.cell(f"{what} / stopped at (s)", row[2].split(" at ")[-1],
                     [times[0], times[-1]] if len(times) > 1 else times)
            continue
        c, lqr = tick(row[1]), s["lqr"]
        for j, cell in zip(["j2", "j4"], row[2:4]):
            want = [f(s[c][j])]
            if lqr["status"] == "ok":
                want.append(f(s[c][j]) / f(lqr[j]))
            rep.cell(f"{what} / {j}", cell, want)
        for j, cell in zip(["j6", "j7"], row[4:6]):
            rep.cell(f"{what} / {j}", cell, [f(s[c][j])])
        rep.cell(f"{what} / fallbacks", row[6], [f(s[c]["fallbacks"])] if row[6] else [])


# id, slow, README heading (prefix), header cells the table must have, check
CHECKS = [
    ("paper-ise", False, "Reproducing the paper", ["`paper.toml` ISE y1", "`nominal.toml`"],
     check_paper_ise),
    ("bands", False, "Reproducing the paper", ["2-5 s", "max |u_f1|"], check_bands),
    ("margins", False, "Reproducing the paper", ["break point", "disk margin"], check_margins),
    ("holdouts", False, "Beyond the paper", ["`lqr-nn-composite`", "composite vs `lqr`"],
     check_holdouts),
    ("law32-filters", True, "Law (32), Theorem 2", ["law (32), exponential Euler"],
     check_law32_filters),
    ("law32-sources", True, "Law (32), Theorem 2", ["law (32) `observer`"], check_law32_sources),
    ("law32-residuals", True, "Law (32), Theorem 2", ["r_d", "cond(T)"], check_law32_residuals),
    ("law32-matched", True, "Law (32), Theorem 2", ["gains", "1 s window"], check_law32_matched),
    ("law32-coordinates", True, "Law (32), Theorem 2", ["balanced, minimal part", "physical"],
     check_law32_coordinates),
    ("sweep", True, "Robustness sweep", ["median ISE", "wins vs `lqr`"], check_sweep),
    ("sweep-holdout", True, "Hold-out", ["median ISE", "wins vs `lqr`"], check_sweep_holdout),
    ("vrths-published", True, "The RTHS benchmark", ["J1 (ms)"], check_vrths_published),
    ("vrths-nominal", True, "The RTHS benchmark", ["case", "row", "J9"], check_vrths_nominal),
    ("vrths-perturbed", True, "The RTHS benchmark", ["J2 median", "failed"],
     check_vrths_perturbed),
    ("vrths-law32", True, "Law (32) behind the guard", ["largest", "fallbacks"],
     check_vrths_law32),
    ("vrths-holdout", True, "A hold-out record", ["J2 (x `lqr`)", "fallbacks"],
     check_vrths_holdout),
    ("ats-nominal", True, "Results on the vRTHS benchmark", ["row", "J1 (ms)", "J7"],
     check_ats_nominal),
    ("ats-perturbed", True, "Results on the vRTHS benchmark", ["row", "J2 median / worst"],
     check_ats_perturbed),
    ("ats-per-draw", True, "Results on the vRTHS benchmark", ["J2: draws (ratios)"],
     check_ats_per_draw),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--slow", action="store_true", help="also the slow tables (minutes)")
    ap.add_argument("--only", help="comma-separated check ids (see the module docs)")
    ap.add_argument("--bin", help="the dss-nn binary (default: the release build)")
    ap.add_argument("--readme", default=os.path.join(ROOT, "README.md"))
    ap.add_argument("--out", help="output folder for the runs (default: a temporary one)")
    ap.add_argument("--reuse", action="store_true", help="skip runs whose output exists")
    args = ap.parse_args()
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    binary = args.bin or os.path.join(target, "release", "dss-nn")
    if not os.path.isfile(binary):
        sys.exit(f"error: {binary} not found: cargo build --release first (or --bin)")
    only = set(args.only.split(",")) if args.only else None
    if only and only - {c[0] for c in CHECKS}:
        sys.exit(f"error: unknown check ids {sorted(only - {c[0] for c in CHECKS})}")
    out = args.out or tempfile.mkdtemp(prefix="check-readme-")
    os.makedirs(out, exist_ok=True)
    # the README's tables and those of the pages under docs/ it links to
    pages = [args.readme] + sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))
    tables = [t for p in pages for t in parse_tables(open(p, encoding="utf-8").read())]
    run, rep = Runner(binary, out, args.reuse), Report()
    start = time.monotonic()
    try:
        for (cid, slow, heading, header_has, check) in CHECKS:
            if (only and cid not in only) or (not only and slow and not args.slow):
                continue
            t = find_table(tables, heading, header_has)
            if t is None:
                rep.line(False, cid, f"no single table under {heading!r} with {header_has}")
                continue
            try:
                check(t, run, rep)
            except (KeyError, LookupError, IndexError, ValueError, TypeError,
                    subprocess.CalledProcessError) as e:
                rep.line(False, cid, f"README line {t['line']}: {type(e).__name__}: {e}")
    finally:
        if not args.out:
            shutil.rmtree(out, ignore_errors=True)
    print(f"(commands {run.seconds:.1f} s of {time.monotonic() - start:.1f} s)")
    print(f"{rep.passed} passed, {rep.failed} failed")
    sys.exit(1 if rep.failed else 0)


if __name__ == "__main__":
    main()
