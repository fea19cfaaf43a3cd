#!/bin/sh
# One fault scenario over the HIL bus in lockstep (UDP), against the same run in
# process: run.csv and metrics.json bit for bit fuelpump-sim's (not for a
# recovery by itself), then
# hil_fault_check on the firmware's bus.log (detection time, reaction,
# TelemetryFaults 0x303 frame, recovery, period by period).
#   hil_fault_lockstep.sh LAUNCHER BIN_DIR CHECK OUT_DIR PORT SCENARIO BIT REACTION RECOVERY MAX_DETECT_MS
#                         [--arith float|fixed] [--elf ELF] [--max-mean-err-pct X] [--overspeed-rpm N]
# LAUNCHER: tools/hil (the Linux firmware), or tools/fil-run with --elf (the
# Cortex-M4F image under QEMU as the firmware node). --arith fixed: the firmware's
# fixed-point core (tools/hil --arith fixed) against fuelpump-sim --arith fixed.
# --max-mean-err-pct X: the HIL run's metrics.json mean_abs_rel_err_pct (the
# scenario's [metrics] window) at most X (a fault the drive carries on through).
# --overspeed-rpm N: the firmware's overspeed trip in all three runs (tools/hil
# --overspeed-rpm, fuelpump-sim --set overspeed_rpm=N, hil_fault_check's in-process run).
set -eu
hil=$1; bin=$2; check=$3; out=$4; port=$5; scenario=$6; bit=$7; reaction=$8; recovery=$9; shift 9; max_ms=$1
shift
node=""; arith=float; max_err=""; hil_limits=""; sim_limits=""; check_limits=""
while [ $# -gt 0 ]; do
  case "$1" in
    --arith) [ $# -ge 2 ] || { echo "hil_fault_lockstep.sh: --arith needs a value" >&2; exit 2; }
             arith=$2; shift 2 ;;
    --elf) [ $# -ge 2 ] || { echo "hil_fault_lockstep.sh: --elf needs a file" >&2; exit 2; }
           node="--elf $2"; shift 2 ;;
    --max-mean-err-pct) [ $# -ge 2 ] || { echo "hil_fault_lockstep.sh: --max-mean-err-pct needs a value" >&2; exit 2; }
                        max_err=$2; shift 2 ;;
    --overspeed-rpm) [ $# -ge 2 ] || { echo "hil_fault_lockstep.sh: --overspeed-rpm needs a value" >&2; exit 2; }
                     hil_limits="--overspeed-rpm $2"; sim_limits="--set overspeed_rpm=$2"; check_limits="--overspeed-rpm $2"
                     shift 2 ;;
    *) echo "hil_fault_lockstep.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
case "$arith" in float|fixed) ;; *) echo "hil_fault_lockstep.sh: --arith '$arith' is not float or fixed" >&2; exit 2 ;; esac
arith_arg=""; [ "$arith" = float ] || arith_arg="--arith $arith"
"$hil" --bin "$bin" $node $arith_arg $hil_limits --bus "udp:127.0.0.1:$port" --mode lockstep --scenario "$scenario" --out "$out" \
  >"$out.out" 2>"$out.err" || { cat "$out.err"; exit 1; }
"$bin/fuelpump-sim" --scenario "$scenario" --arith "$arith" $sim_limits --csv "$out/sim.csv" --json > "$out/sim.json"
# a recovery by itself is not bit for bit (hil_fault_check.cpp says why): the rest is
if [ "$recovery" != self ]; then
  cmp "$out/sim.csv" "$out/run.csv"
  cmp "$out/sim.json" "$out/metrics.json"
  same="run.csv and metrics.json bit-identical to fuelpump-sim"
else
  same="recovery by itself: compared up to the restart"
fi
"$check" --scenario "$scenario" --bus-log "$out/bus.log" --bit "$bit" --reaction "$reaction" --recovery "$recovery" \
  --max-detect-ms "$max_ms" --arith "$arith" $check_limits
if [ -n "$max_err" ]; then
  err=$(sed -n 's/.*"mean_abs_rel_err_pct": \([^,}]*\).*/\1/p' "$out/metrics.json")
  awk -v e="$err" -v m="$max_err" 'BEGIN { exit !(e ~ /^[0-9.eE+-]+$/ && e + 0 <= m + 0) }' || {
    echo "FAIL: mean flow error over the scenario's window '$err' %, limit $max_err % (metrics.json)"; exit 1; }
  echo "[ figure ] $(basename "$scenario") ($arith) over HIL: mean flow error $err % over the [metrics] window (limit $max_err %)"
fi
echo "$(basename "$scenario") ($arith): $same"
