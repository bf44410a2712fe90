#!/bin/sh
# docs/performance.md: pareto and merge on large tables, time and peak memory.
# Needs GNU time (apt-get install time). Usage: sh benches/results.sh [DIR]
set -e
D=${1:-/tmp/tiresweep-bench}
B=target/release
cargo build --release --example big_results
mkdir -p "$D"
[ -f "$D/wide/results.csv" ] || $B/examples/big_results wide "$D/wide" 1000000
[ -f "$D/narrow/results.csv" ] || $B/examples/big_results narrow "$D/narrow" 1000000
[ -d "$D/shards/shard-7-of-8" ] || $B/examples/big_results shards "$D/shards" 10000000 8
t() { /usr/bin/time -f "  %e s wall, %U s user, %S s sys, peak RSS %M KB" "$@"; }
echo "pareto, 10^6 rows x 40 columns, 3 objectives:"
t $B/tiresweep pareto "$D/wide/results.csv" --objective max_cord_tension_N=min \
  --objective load_N=max --objective max_contact_pressure_Pa=min --out "$D/wide/pareto.csv"
echo "pareto, 10^6 rows x 3 objectives:"
t $B/tiresweep pareto "$D/narrow/results.csv" --objective f1=min --objective f2=min \
  --objective f3=min --out "$D/narrow/pareto.csv"
echo "merge, 8 shards, 10^7 rows:"
rm -rf "$D/merged"
t $B/tiresweep merge "$D"/shards/shard-*-of-8 --out "$D/merged"
