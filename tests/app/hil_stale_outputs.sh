#!/bin/sh
# A tools/hil run writes complete outputs or fails and says so (UDP):
#  1. a good lockstep run fills DIR;
#  2. the same DIR again, real time, with the firmware killed mid-run: the run
#     fails, names the firmware and its signal, and leaves none of the previous
#     run's data files nor partial ones (the report used to merge the old
#     fw_steps.csv with the new plant.csv and exit 0);
#  3. the same in lockstep (the plant then also ends with status 3, no answer).
#   hil_stale_outputs.sh TOOLS_HIL BIN_DIR OUT_DIR
set -u
hil=$1; bin=$2; out=$3
mkdir -p "$out"
dir=$out/reused
port=15340
tag="udp:127.0.0.1:$((port + 1))"  # the firmware's own port: in its command line only
fail=0
no() { echo "FAILED: $*"; fail=1; }
fw_pid() { ps -eo pid=,args= | awk -v t="$tag" 'index($0, t) && index($0, "fuelpump-fw") && !index($0, "awk") { print $1 }'; }
wait_plant() {
  i=0
  while [ $i -lt 100 ]; do
    ps -eo args= | grep -F "udp:127.0.0.1:$port:" | grep -q '[f]uelpump-plant' && return 0
    sleep 0.1; i=$((i + 1))
  done
  return 1
}
data="run.csv metrics.json bus.log fw_steps.csv plant.csv"

"$hil" --bin "$bin" --bus "udp:127.0.0.1:$port" --mode lockstep --case 3 --out "$dir" >"$out/good.out" 2>&1 \
  || { cat "$out/good.out"; no "the first (good) run failed"; exit 1; }
for f in $data; do [ -s "$dir/$f" ] || no "the good run wrote no $f"; done

kill_fw_run() { # $1 = name, then tools/hil's mode options
  name=$1; shift
  "$hil" --bin "$bin" --bus "udp:127.0.0.1:$port" --case 3 --out "$dir" "$@" >"$out/$name.out" 2>&1 &
  launcher=$!
  if ! wait_plant; then no "$name: the plant did not start"; kill -TERM "$launcher"; wait "$launcher"; return; fi
  sleep 0.3
  pid=$(fw_pid)
  [ -n "$pid" ] || { no "$name: no firmware process found"; kill -TERM "$launcher"; wait "$launcher"; return; }
  kill -KILL $pid
  rc=0; wait "$launcher" || rc=$?
  [ "$rc" -ne 0 ] || no "$name: tools/hil exited 0 with its firmware killed"
  grep -q 'tools/hil: FAILED: .*fuelpump-fw (the firmware) was killed by signal 9' "$out/$name.out" \
    || { sed 's/^/  | /' "$out/$name.out"; no "$name: the failure does not name the killed firmware"; }
  for f in $data; do [ ! -e "$dir/$f" ] || no "$name: $f is left in $dir"; done
  [ $fail -eq 0 ] && echo "ok: $name: firmware killed: exit $rc, named, no data files left"
}
kill_fw_run realtime --mode realtime --unprivileged --duration 3
kill_fw_run lockstep --mode lockstep --duration 30
exit $fail
