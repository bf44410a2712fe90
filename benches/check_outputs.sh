#!/bin/sh
# docs/performance.md: the shipped sweeps' results.csv of the binary BIN
# against those of a reference binary REF, column by column (1e-9 relative).
# Usage: sh benches/check_outputs.sh REF BIN [DIR]
set -e
REF=$1
BIN=$2
D=${3:-/tmp/tiresweep-check}
rm -rf "$D" && mkdir -p "$D"
st=0
for s in cord-angle-plies lhs-cord-rubber obstacle-harshness; do
  "$REF" sweep sweeps/$s.toml --threads 2 --backend cpu --out "$D/ref-$s" >/dev/null 2>&1
  "$BIN" sweep sweeps/$s.toml --threads 2 --backend cpu --out "$D/new-$s" >/dev/null 2>&1
  echo "$s:"
  python3 benches/compare_results.py "$D/ref-$s/results.csv" "$D/new-$s/results.csv" || st=1
done
exit $st
