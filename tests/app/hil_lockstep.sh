#!/bin/sh
# tools/hil in lockstep on the UDP transport against fuelpump-sim: bit for bit.
#   hil_lockstep.sh TOOLS_HIL BIN_DIR OUT_DIR CONTROLLER
set -eu
hil=$1; bin=$2; out=$3; ctrl=$4
"$hil" --bin "$bin" --bus udp:127.0.0.1:15200 --mode lockstep --case 3 --controller "$ctrl" --out "$out" >/dev/null 2>"$out.err" || { cat "$out.err"; exit 1; }
"$bin/fuelpump-sim" --case 3 --controller "$ctrl" --csv "$out/sim.csv" --json > "$out/sim.json"
cmp "$out/sim.csv" "$out/run.csv"
cmp "$out/sim.json" "$out/metrics.json"
lines=$(wc -l < "$out/run.csv")
[ "$lines" -eq 8002 ] || { echo "run.csv has $lines lines, expected 8002"; exit 1; }
echo "$ctrl: run.csv and metrics.json bit-identical to fuelpump-sim ($lines lines)"
