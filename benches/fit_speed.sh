#!/bin/sh
# tiresweep fit: a two-key fit (plies.cord_modulus, rubber.shear_modulus,
# their plausible ranges) to 15 synthetic rig points (load at 0.3-1.1 in,
# 20/28/36 psi) of the cooper tire with both keys changed, in each
# kinematics; RUNS wall times each, alternated with the reference binaries.
# Usage: sh benches/fit_speed.sh [RUNS] [REF_BINARY ...]
set -eu
RUNS=${1:-3}
[ $# -gt 0 ] && shift
cargo build --release --quiet
BINS="$(pwd)/target/release/tiresweep $*"
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
B=$(pwd)/target/release/tiresweep
cd "$DIR"
for m in linear nonlinear; do
  echo "pressure_psi,deflection_in,load_lbf" > rig-$m.csv
  for p in 20 28 36; do
    "$B" curve --pressure "$p psi" --set model.kinematics=$m --set plies.cord_modulus="4.5 GPa" \
      --set rubber.shear_modulus="1.5 MPa" --from "0.3 in" --to "1.1 in" --steps 5 --units us \
      --out c.csv --plot c.svg 2>/dev/null
    tail -n +2 c.csv | awk -F, -v p="$p" '{ print p "," $1 "," $2 }' >> rig-$m.csv
  done
done
for m in linear nonlinear; do
  for i in $(seq "$RUNS"); do
    for b in $BINS; do
      s=$(date +%s.%N)
      "$b" fit --data rig-$m.csv --set model.kinematics=$m --fit plies.cord_modulus \
        --fit rubber.shear_modulus > out.txt 2>&1
      e=$(date +%s.%N)
      printf '%s\t%s\trun %s\t%.2f s\t%s\n' "$m" "$b" "$i" "$(echo "$e - $s" | bc)" \
        "$(grep -o '[0-9]* iterations, [0-9]* evaluations' out.txt)"
    done
  done
done
