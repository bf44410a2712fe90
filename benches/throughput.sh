#!/bin/sh
# docs/performance.md: sweep throughput and single-solve phases of a build,
# optionally against reference binaries, runs alternated (this machine is
# shared: compare medians of alternated runs, never single runs).
# Each sweep figure is given twice: the rate the sweep prints (designs over
# its own run, files included) and the whole process (designs over the wall
# time of `tiresweep sweep ...`, start-up, backend choice and the Pareto
# front, plot and summary at the end included).
# Usage: sh benches/throughput.sh [RUNS] [REF_BINARY ...]
set -e
RUNS=${1:-5}
[ $# -gt 0 ] && shift
REFS="$*" # paths without spaces
B=target/release/tiresweep
cargo build --release
D=$(mktemp -d)
now() { date +%s.%N; }
rate() { # binary sweep threads -> "printed whole" designs/s of one run
  rm -rf "$D/o"
  t0=$(now)
  "$1" sweep "sweeps/$2.toml" --threads "$3" --out "$D/o" > "$D/log" 2>&1
  t1=$(now)
  n=$(sed -n 's/^\([0-9]*\) designs (.*/\1/p' "$D/log")
  printed=$(sed -n 's/.*, \([0-9]*\) designs\/s.*/\1/p' "$D/log")
  echo "$printed $(echo "$n $t0 $t1" | awk '{printf "%.0f", $1 / ($3 - $2)}')"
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
    printed=$(grep "^$bin " "$D/runs" | cut -d' ' -f2 | tr '\n' ' ' | median)
    whole=$(grep "^$bin " "$D/runs" | cut -d' ' -f3 | tr '\n' ' ' | median)
    echo "$1, $2 threads, $bin: $printed designs/s printed, $whole whole process"
  done
done
echo "single load solve (tiresweep bench --repeat 100):"
for bin in "$B" $REFS; do echo "$bin:"; "$bin" bench --repeat 100; done
rm -rf "$D"
