#!/bin/sh
# tools/hil's run length (UDP): --duration in lockstep runs exactly that long,
# and a real-time run without --duration runs the scenario (the engine
# controller's clock starts with the plant, not before it).
#   hil_durations.sh TOOLS_HIL BIN_DIR OUT_DIR
set -u
hil=$1; bin=$2; out=$3
mkdir -p "$out"
fail=0
no() { echo "FAILED: $*"; fail=1; }

# Lockstep, --duration 1: 1 s at 20 kHz is 20000 periods, so SensorFrames 0..20000:
# 20001 firmware steps, 20001 rows plus the header in run.csv.
if "$hil" --bin "$bin" --bus udp:127.0.0.1:15230 --mode lockstep --case 3 --duration 1 --out "$out/lockstep_1s" \
  >"$out/lockstep_1s.out" 2>&1; then
  lines=$(wc -l <"$out/lockstep_1s/run.csv")
  [ "$lines" -eq 20002 ] || no "lockstep --duration 1: run.csv has $lines lines, expected 20002"
  grep -q ' 20001 steps, 20001 sensor frames (0 lost' "$out/lockstep_1s.out" || no "lockstep --duration 1: not 20001 firmware steps"
else
  cat "$out/lockstep_1s.out"; no "lockstep --duration 1 failed"
fi

# Real time, no --duration (unprivileged: no SCHED_FIFO on a shared machine). The
# firmware must have stepped (it stays in standby without the engine controller's
# commands) and its steps must be in run.csv (stale_rows below all the rows).
if "$hil" --bin "$bin" --bus udp:127.0.0.1:15230 --mode realtime --unprivileged --case 3 --out "$out/realtime" \
  >"$out/realtime.out" 2>&1; then
  steps=$(sed -n 's/^fuelpump-fw: \([0-9]*\) steps,.*/\1/p' "$out/realtime.out")
  [ "${steps:-0}" -gt 0 ] || no "realtime: the firmware ran ${steps:-no} steps"
  rows=$(($(wc -l <"$out/realtime/run.csv") - 1))
  stale=$(sed -n 's/.*"stale_rows": \([0-9]*\).*/\1/p' "$out/realtime/metrics.json")
  [ -n "$stale" ] && [ "$stale" -lt "$rows" ] || no "realtime: stale_rows ${stale:-missing} of $rows rows"
  grep -Eq 'fuelpump-engine: realtime, [1-9][0-9]* FuelCommands sent, [1-9][0-9]* telemetry' "$out/realtime.out" \
    || no "realtime: the engine controller saw no telemetry"
else
  cat "$out/realtime.out"; no "realtime without --duration failed"
fi
[ $fail -eq 0 ] && echo "lockstep --duration 1: 20001 steps; realtime without --duration: the firmware ran: ok"
exit $fail
