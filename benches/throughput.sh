#!/bin/sh
# README "Performance": sweep throughput and single-solve phases of a build,
# optionally against reference binaries, runs alternated (this machine is
# shared: compare medians of alternated runs, never single runs).
# Usage: sh benches/throughput.sh [RUNS] [REF_BINARY ...]
set -e
RUNS=${1:-5}
[ $# -gt 0 ] && shift
REFS="$*" # paths without spaces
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
  : > "$D/runs"
  for i in $(seq "$RUNS"); do
    for bin in "$B" $REFS; do
      echo "$bin $(rate "$bin" "$1" "$2")" >> "$D/runs"
    done
  done
  for bin in "$B" $REFS; do
    echo "$1, $2 threads, $bin: $(grep "^$bin " "$D/runs" | cut -d' ' -f2 | tr '\n' ' ' | median) designs/s"
  done
done
echo "single load solve (tiresweep bench --repeat 100):"
for bin in "$B" $REFS; do echo "$bin:"; "$bin" bench --repeat 100; done
rm -rf "$D"
