#!/bin/sh
# tools/hil owns its three processes (UDP, lockstep, a long run):
#  1. SIGKILL of the launcher: no process of the run survives it (an orphaned
#     firmware would keep its port and serve the next run's plant).
#  2. SIGTERM of the launcher: it stops at once (not after the plant's run),
#     exits 143, says so, takes its processes with it and leaves no run.csv.
#   hil_launcher_owns.sh TOOLS_HIL BIN_DIR OUT_DIR
set -u
hil=$1; bin=$2; out=$3
mkdir -p "$out"
port=15320
tag="udp:127.0.0.1:1532"  # the run's ports 15320-15322: in each of its processes' command lines, and no other's
fail=0
no() { echo "FAILED: $*"; fail=1; }
ours() { ps -eo pid=,args= | awk -v t="$tag" 'index($0, t) && !index($0, "awk") { print $1 }'; }
cleanup() { for p in $(ours); do kill -KILL "$p" 2>/dev/null; done; }
# waits up to $1 tenths of a second until the plant of the run is up
wait_plant() {
  i=0
  while [ $i -lt "$1" ]; do
    ps -eo args= | grep -F "$tag" | grep -q '[f]uelpump-plant' && return 0
    sleep 0.1; i=$((i + 1))
  done
  return 1
}
# waits up to $1 tenths of a second until no process of the run is left
wait_gone() {
  i=0
  while [ $i -lt "$1" ]; do
    [ -z "$(ours)" ] && return 0
    sleep 0.1; i=$((i + 1))
  done
  return 1
}
run_hil() { # --duration 60 in lockstep: about a minute of work, far longer than the test waits
  "$hil" --bin "$bin" --bus "udp:127.0.0.1:$port" --mode lockstep --case 3 --duration 60 --out "$out/$1" \
    >"$out/$1.out" 2>&1 &
  launcher=$!
}

cleanup
# 1. SIGKILL
run_hil killed
if wait_plant 100; then
  kill -KILL "$launcher"; wait "$launcher" 2>/dev/null
  if wait_gone 30; then echo "ok: SIGKILL of tools/hil: its processes are gone"; else
    no "SIGKILL of tools/hil left: $(ps -eo pid=,args= | grep -F "$tag" | grep -v grep | cut -c1-60)"; fi
else
  no "the plant did not start"; cat "$out/killed.out"
  kill -KILL "$launcher" 2>/dev/null
fi
cleanup

# 2. SIGTERM
run_hil terminated
if wait_plant 100; then
  kill -TERM "$launcher"
  t0=$(date +%s)
  rc=0; wait "$launcher" || rc=$?
  took=$(($(date +%s) - t0))
  [ "$rc" -eq 143 ] || no "SIGTERM: tools/hil exited $rc, expected 143"
  [ "$took" -le 5 ] || no "SIGTERM: tools/hil took $took s to stop"
  grep -q 'tools/hil: FAILED: interrupted' "$out/terminated.out" || no "SIGTERM: no message"
  wait_gone 30 || no "SIGTERM of tools/hil left processes running"
  for f in run.csv metrics.json bus.log fw_steps.csv plant.csv; do
    [ ! -e "$out/terminated/$f" ] || no "SIGTERM: $f left behind as if the run were complete"
  done
  [ $fail -eq 0 ] && echo "ok: SIGTERM of tools/hil: stopped in $took s, status 143, no outputs, no processes"
else
  no "the plant did not start"; cat "$out/terminated.out"
fi
cleanup
exit $fail
