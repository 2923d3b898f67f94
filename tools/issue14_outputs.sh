#!/usr/bin/env bash
# usage: tools/issue14_outputs.sh BIN OUTROOT [CHECKOUT]
# Runs every output issue 14 names (run: paper, nominal, msd, road, upchirp; design: paper,
# msd; an 8-sample sweep of paper-sweep.toml) with the binary BIN into OUTROOT, reading the
# configs of CHECKOUT (default: this checkout). Compare two such trees with
# tools/compare_outputs.py A B.
set -euo pipefail
BIN=$1; OUT=$2; cd "${3:-$(dirname "$0")/..}"
rm -rf "$OUT"; mkdir -p "$OUT"
for s in paper nominal msd road upchirp; do "$BIN" run configs/$s.toml --out "$OUT/run-$s" --quiet; done
for s in paper msd; do "$BIN" design configs/$s.toml --out "$OUT/design-$s" --quiet; done
"$BIN" sweep configs/paper-sweep.toml --samples 8 --out "$OUT/sweep8" --quiet
echo outputs done
