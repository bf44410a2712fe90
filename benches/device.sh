#!/bin/sh
# The device benchmark (docs/performance.md, "GPU backend"): the CPU and GPU backends
# on one machine, the README sweep, a load-controlled sweep and a generated
# sweep of 16,384 designs, with the per-stage split and the parity of the
# two backends' results. Prints one table and writes it to
# $OUT/device-table.md (the device runner's output folder) or ./device-table.md.
#
# On the build machine (a stripped binary travels; with debug info it is
# over 80 MB):
#   sh benches/device.sh --prepare        # -> target/device/tiresweep
# On the GPU machine, from the repository root:
#   sh benches/device.sh [BINARY]         # default target/device/tiresweep
# Knobs: DEVICE_DESIGNS (generated sweep size, default 16384),
# DEVICE_SHARD (e.g. 0/8: a shard of the shipped sweeps, for a dry run on a
# software device), WGPU_ADAPTER_NAME (which adapter, as for `sweep`).
# Needs only sh, awk and the binary. Estimated (not yet measured) at about
# a minute on a 16-core host with an H100, CPU runs included: the CPU
# backend's ~12k designs/s and the GPU path's host bound, about the same,
# over 16,384 + 216 + 64 designs, twice; under the 5 minutes allowed.
set -eu
if [ "${1:-}" = "--prepare" ]; then
  cargo build --release
  mkdir -p target/device
  strip -o target/device/tiresweep target/release/tiresweep
  ls -l target/device/tiresweep
  exit 0
fi
BIN=${1:-target/device/tiresweep}
N=${DEVICE_DESIGNS:-16384}
SHARD=${DEVICE_SHARD:-0/1}
D=$(mktemp -d)
TABLE=${OUT:-.}/device-table.md
trap 'rm -rf "$D"' EXIT

# the generated sweep: a Latin hypercube over the design variables an
# engineer sweeps, at the README sweep's deflection
cat >"$D/generated.toml" <<TOML
tire = "cooper-8.00-14"
[load]
deflection = "1.0 in"
[axes]
"plies.crown_angle" = { from = "30 deg", to = "44 deg" }
"plies.count" = [2, 4, 6, 8]
"plies.cord_modulus" = { from = "2.5 GPa", to = "5 GPa" }
"rubber.shear_modulus" = { from = "0.6 MPa", to = "1.6 MPa" }
"inflation.pressure" = { from = "16 psi", to = "36 psi" }
[sampling]
method = "lhs"
samples = $N
seed = 21
[objectives]
max_cord_tension_crown_N = "min"
load_N = "max"
TOML

# summary.json field -> value (numbers and strings, no nesting)
field() { sed -n "s/^ *\"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1" | head -n 1; }
# stage_seconds.<stage>.host (or .device, as $3)
stage() { awk -v s="\"$2\"" -v k="\"${3:-host}\"" '$1 == s":" {f = 1} f && $1 == k":" {gsub(/[",]/, "", $2); print $2; exit}' "$1"; }
# worst relative difference of numeric cells, and the count of other cells
# (status, integers) that differ, between two results.csv
parity() {
  awk -F, 'NR == FNR {a[FNR] = $0; next}
    FNR > 1 {
      n = split(a[FNR], x, ","); split($0, y, ",")
      for (i = 1; i <= n; i++) {
        if (x[i] == y[i]) continue
        num = x[i] ~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/ && y[i] ~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/
        if (num && (x[i] ~ /[.eE]/ || y[i] ~ /[.eE]/)) {
          d = x[i] - y[i]; if (d < 0) d = -d
          m = x[i] < 0 ? -x[i] : x[i]; if (m < 1e-300) m = 1e-300
          if (d / m > w) w = d / m
        } else c++
      }
    }
    END {printf "%.2e %d", w, c}' "$1" "$2"
}

{
  echo "# tiresweep device benchmark ($(date -u +%Y-%m-%d))"
  echo
  "$BIN" gpu-info | sed 's/^/    /'
  echo "    host: $(nproc) cores, $(uname -m)"
  echo
  echo "| sweep | designs | cpu designs/s | gpu designs/s | gpu/cpu | gpu host s: prepare / assemble / inflate / factor / solve | gpu device s: assemble / factor / compliance / contact | device stages | finished on CPU | worst rel. diff | discrete mismatches |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
} >"$D/table"
for sweep in sweeps/cord-angle-plies.toml sweeps/lhs-cord-rubber.toml "$D/generated.toml"; do
  name=$(basename "$sweep" .toml)
  shard=$SHARD
  [ "$name" = generated ] && shard=0/1
  for b in cpu gpu; do
    "$BIN" sweep "$sweep" --backend "$b" --shard "$shard" --out "$D/$name-$b" --no-report >"$D/$name-$b.log" 2>&1 || {
      echo "$name on $b failed:"; tail -n 5 "$D/$name-$b.log"; exit 1; }
  done
  i=${shard%/*}; c=${shard#*/}
  sc=$D/$name-cpu/shard-$i-of-$c; sg=$D/$name-gpu/shard-$i-of-$c
  [ "$c" = 1 ] && { sc=$D/$name-cpu; sg=$D/$name-gpu; }
  rc=$(field "$sc/summary.json" designs_per_second)
  rg=$(field "$sg/summary.json" designs_per_second)
  n=$(field "$sg/summary.json" designs_evaluated_this_run)
  split=$(for st in prepare assemble inflate factor solve; do printf '%.3f ' "$(stage "$sg/summary.json" "$st")"; done)
  dsplit=$(for st in assemble factor compliance contact; do printf '%s ' "$(stage "$sg/summary.json" "$st" device)"; done)
  stages=$(awk '/"device_stages"/ {f = 1} f {print} f && /\]/ {exit}' "$sg/summary.json" | tr -d ' \n"' | sed 's/device_stages://; s/,$//')
  oncpu=$(field "$sg/summary.json" designs_finished_on_cpu)
  set -- $(parity "$sc/results.csv" "$sg/results.csv")
  printf '| %s | %s | %.0f | %.0f | %.2fx | %s | %s | %s | %s | %s | %s |\n' \
    "$name" "$n" "$rc" "$rg" "$(awk -v a="$rg" -v b="$rc" 'BEGIN {print a / b}')" \
    "$split" "$dsplit" "$stages" "$oncpu" "$1" "$2" >>"$D/table"
done
cat "$D/table"
cp "$D/table" "$TABLE"
echo "written to $TABLE"
