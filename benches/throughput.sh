#!/bin/sh
# README "Performance": sweep throughput and single-solve phases of a build,
# optionally against a reference binary, runs alternated (this machine is
# shared: compare medians of alternated runs, never single runs).
# Usage: sh benches/throughput.sh [RUNS] [REF_BINARY]
set -e
RUNS=${1:-5}
REF=$2
B=target/release/tiresweep
cargo build --release
D=$(mktemp -d)
rate() { # binary sweep threads -> designs/s of one run
  rm -rf "$D/o"
  "$1" sweep "sweeps/$2.toml" --threads "$3" --out "$D/o" 2>&1 | sed -n 's/.*, \([0-9]*\) designs\/s.*/\1/p'
}
median() { tr ' ' '\n' | grep . | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)] " (" a[1] "-" a[NR] ")"}'; }
for case in "cord-angle-plies 2" "cord-angle-plies 1" "lhs-cord-rubber 2"; do
  set -- $case
  new="" ; ref=""
  for i in $(seq "$RUNS"); do
    new="$new $(rate $B "$1" "$2")"
    [ -n "$REF" ] && ref="$ref $(rate "$REF" "$1" "$2")"
  done
  echo "$1, $2 threads: $(echo $new | median) designs/s${REF:+, reference $(echo $ref | median)}"
done
echo "single load solve (tiresweep bench --repeat 100):"
$B bench --repeat 100
[ -n "$REF" ] && "$REF" bench --repeat 100
rm -rf "$D"
