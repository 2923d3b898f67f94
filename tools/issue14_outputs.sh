#!/usr/bin/env bash
# usage: outputs.sh BIN OUTROOT  -- runs every output named by issue 14
set -euo pipefail
BIN=$1; OUT=$2; cd "${3:-/work/main}"
rm -rf "$OUT"; mkdir -p "$OUT"
for s in paper nominal msd road upchirp; do "$BIN" run configs/$s.toml --out "$OUT/run-$s" --quiet; done
for s in paper msd; do "$BIN" design configs/$s.toml --out "$OUT/design-$s" --quiet; done
"$BIN" sweep configs/paper-sweep.toml --samples 8 --out "$OUT/sweep8" --quiet
echo outputs done
