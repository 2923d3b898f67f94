#!/usr/bin/env python3
"""compare.py A B: every CSV cell equal by parsed value, JSON equal by value (run.json without
its command line, working directory and memory peak), md/other text equal."""
import csv, json, os, sys
a, b = sys.argv[1], sys.argv[2]
def files(root):
    out = set()
    for dp, _, fs in os.walk(root):
        for f in fs:
            out.add(os.path.relpath(os.path.join(dp, f), root))
    return out
fa, fb = files(a), files(b)
bad = 0
if fa != fb:
    print("file sets differ:", sorted(fa ^ fb)); bad += 1
def num(x):
    try: return float(x)
    except ValueError: return x
n = 0
for f in sorted(fa & fb):
    pa, pb = os.path.join(a, f), os.path.join(b, f)
    if f.endswith('.csv'):
        ra = list(csv.reader(open(pa))); rb = list(csv.reader(open(pb)))
        if len(ra) != len(rb): print(f, "rows", len(ra), len(rb)); bad += 1; continue
        for i, (x, y) in enumerate(zip(ra, rb)):
            if len(x) != len(y) or any(num(p) != num(q) for p, q in zip(x, y)):
                print(f, "row", i, x[:6], y[:6]); bad += 1; break
        n += 1
    elif f.endswith('.json'):
        ja, jb = json.load(open(pa)), json.load(open(pb))
        if os.path.basename(f) == 'run.json':
            # the invocation, not the outputs: binary path, output folder, memory peak
            for j in (ja, jb):
                for k in ('command_line', 'peak_rss_mb', 'working_directory'):
                    j.pop(k, None)
        if ja != jb: print(f, "json differs"); bad += 1
        n += 1
    elif f.endswith('.md') or f.endswith('.txt') or f.endswith('.toml'):
        if open(pa).read() != open(pb).read(): print(f, "text differs"); bad += 1
        n += 1
print(f"compared {n} files ({len(fa)} in all), {bad} differences")
sys.exit(1 if bad else 0)
