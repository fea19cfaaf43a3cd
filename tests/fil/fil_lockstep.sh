#!/bin/sh
# tools/fil-run (the Cortex-M4F image under QEMU as the firmware node) in lockstep
# on the UDP transport against fuelpump-sim: bit for bit, as hil_lockstep.sh checks
# the Linux firmware.
#   fil_lockstep.sh LAUNCHER BIN_DIR ELF OUT_DIR CONTROLLER PORT
# LAUNCHER: tools/fil-run (given ELF), or tools/hil (run with --fw qemu-m4f; it
# finds the image next to BIN_DIR itself).
set -eu
run=$1; bin=$2; elf=$3; out=$4; ctrl=$5; port=$6
case "$(basename "$run")" in hil) node="--fw qemu-m4f" ;; *) node="--elf $elf" ;; esac
"$run" --bin "$bin" $node --bus "udp:127.0.0.1:$port" --mode lockstep --case 3 --controller "$ctrl" \
  --out "$out" >/dev/null 2>"$out.err" || { cat "$out.err"; exit 1; }
"$bin/fuelpump-sim" --case 3 --controller "$ctrl" --csv "$out/sim.csv" --json > "$out/sim.json"
cmp "$out/sim.csv" "$out/run.csv"
cmp "$out/sim.json" "$out/metrics.json"
lines=$(wc -l < "$out/run.csv")
[ "$lines" -eq 8002 ] || { echo "run.csv has $lines lines, expected 8002"; exit 1; }
grep -q ' 0 late answers, 0 missed deadlines, 0 answers to other frames, 0 bad frames' "$out/plant.log" \
  || { cat "$out/plant.log"; echo "lockstep: the plant saw late or stray answers"; exit 1; }
grep -q '8001 steps, 8001 sensor frames (0 lost, 0 repeated, 0 bad)' "$out/fw.log" \
  || { cat "$out/fw.log"; echo "lockstep: the firmware missed SensorFrames"; exit 1; }
# the serial link lost nothing either way
grep -q '(0 bad COBS, 0 bad CRC, 0 too long, 0 unknown, 0 UART overruns, 0 not sent); bridge received [0-9]* packets (0 bad COBS, 0 bad CRC, 0 too long, 0 unknown)' "$out/fw.log" \
  || { cat "$out/fw.log"; echo "the serial link saw bad packets"; exit 1; }
back=$(awk -F'[().]' '{ s = $2 + 0; us = $3 + 0 } NR > 1 && (s < ps || (s == ps && us < pus)) { n++ }
  { ps = s; pus = us } END { print n + 0 }' "$out/bus.log")
[ "$back" -eq 0 ] || { echo "bus.log: the time stamp steps back $back times"; exit 1; }
grep 'steps/s' "$out/fw.log" || true
echo "$ctrl (qemu-m4f): run.csv and metrics.json bit-identical to fuelpump-sim ($lines lines), bus.log in time order"
