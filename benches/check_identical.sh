#!/bin/sh
# Byte-identical outputs of the shipped sweeps (and of a small sweep that
# mixes both kinematics): binary BIN against a
# reference binary REF (e.g. one built from the commit before a refactor).
# Every file a sweep writes is compared with cmp, except summary.json, whose
# timing fields (seconds, rates) are dropped first, and tire.hash (with
# summary.json's tire_hash), which is bookkeeping whose scheme may change:
# folders that hold an earlier scheme's hash still resume and merge, as
# tests/it/sweep_folders.rs checks.
# Usage: sh benches/check_identical.sh REF BIN [DIR]
set -e
REF=$1
BIN=$2
D=${3:-/tmp/tiresweep-identical}
rm -rf "$D" && mkdir -p "$D"
st=0
strip_times() {
  python3 -c '
import json, sys
# timings, the folder path and the hash (compared as tire.hash)
TIMES = {"seconds", "designs_per_second", "stage_seconds", "sweep", "tire_hash"}
def drop(v):
    if isinstance(v, dict):
        return {k: drop(x) for k, x in v.items() if k not in TIMES}
    if isinstance(v, list):
        return [drop(x) for x in v]
    return v
print(json.dumps(drop(json.load(open(sys.argv[1]))), indent=1))' "$1"
}
# the shipped sweeps, and a small one that mixes both kinematics
mkdir -p "$D/sweeps"
cp sweeps/*.toml "$D/sweeps/"
cat >"$D/sweeps/both-kinematics.toml" <<'TOML'
tire = "cooper-8.00-14"

[load]
deflection = "1 in"

[axes]
"plies.crown_angle" = { from = "32 deg", to = "40 deg", steps = 3 }
"inflation.pressure" = ["24 psi", "28 psi"]
"model.kinematics" = ["linear", "nonlinear"]

[sampling]
method = "grid"

[objectives]
load_N = "max"
max_cord_tension_crown_N = "min"
TOML
for s in cord-angle-plies lhs-cord-rubber obstacle-harshness both-kinematics; do
  "$REF" sweep "$D/sweeps/$s.toml" --threads 2 --backend cpu --out "$D/ref-$s" >"$D/ref-$s.log" 2>&1
  "$BIN" sweep "$D/sweeps/$s.toml" --threads 2 --backend cpu --out "$D/new-$s" >"$D/new-$s.log" 2>&1
  for f in $(cd "$D/ref-$s" && find . -type f | sort); do
    case "$f" in
      ./summary.json)
        strip_times "$D/ref-$s/$f" >"$D/ref.json"
        strip_times "$D/new-$s/$f" >"$D/new.json"
        cmp -s "$D/ref.json" "$D/new.json" || { echo "$s: $f differs (beyond timings)"; st=1; } ;;
      ./tire.hash) ;;
      *)
        cmp -s "$D/ref-$s/$f" "$D/new-$s/$f" || { echo "$s: $f differs"; st=1; } ;;
    esac
  done
  # the printed summary line, less its timing
  sed "s/ in [0-9.]* s, [0-9]* designs\/s//; s|$D/ref-||" "$D/ref-$s.log" >"$D/ref.log"
  sed "s/ in [0-9.]* s, [0-9]* designs\/s//; s|$D/new-||" "$D/new-$s.log" >"$D/new.log"
  cmp -s "$D/ref.log" "$D/new.log" || { echo "$s: printed output differs"; diff "$D/ref.log" "$D/new.log" | head -5; st=1; }
  [ $st -ne 0 ] || echo "$s: identical"
done
exit $st
