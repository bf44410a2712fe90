#!/bin/sh
# The report page at scale (docs/performance.md, "The report page"): its size
# for 10^4-design sweeps with 2 and 4 objectives, and the time to build it
# from a 10^6-row table (the 10^4 rows copied 100 times under new ids: the
# same columns, a 6,400-design front). Usage: sh benches/report_scale.sh [DIR]
set -eu
dir=${1:-/tmp/report-scale}
bin=${BIN:-target/release/tiresweep}
cargo build --release --quiet
mkdir -p "$dir"
sed 's/samples = 64/samples = 10000/' sweeps/lhs-cord-rubber.toml > "$dir/lhs2.toml"
sed 's/deflection_m = "min"/deflection_m = "min"\nmax_interply_shear_Pa = "min"\nmax_contact_pressure_Pa = "min"/' \
    "$dir/lhs2.toml" > "$dir/lhs4.toml"
for s in lhs2 lhs4; do
    "$bin" sweep "$dir/$s.toml" --out "$dir/$s" --force --no-report 2>/dev/null
    /usr/bin/time -f "$s: report %e s wall, %M KB peak" "$bin" report "$dir/$s"
done
big="$dir/rows-1e6"
mkdir -p "$big"
cp "$dir/lhs2/summary.json" "$dir/lhs2/tire.hash" "$dir/lhs2/units" "$big/"
sed 's/samples = 10000/samples = 1000000/' "$dir/lhs2/sweep.toml" > "$big/sweep.toml"
awk -F, -v OFS=, 'NR == 1 { head = $0; next } { $1 = ""; rows[n++] = substr($0, 2) }
    END { print head; for (k = 0; k < 100; k++) for (i = 0; i < n; i++) print k * n + i, rows[i] }' \
    "$dir/lhs2/results.csv" > "$big/results.csv"
for run in 1 2 3; do
    /usr/bin/time -f "10^6 rows, run $run: report %e s wall, %M KB peak" "$bin" report "$big" --pictures 0
done
