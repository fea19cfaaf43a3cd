#!/bin/sh
# The emulator is killed mid-run (lockstep, UDP): the firmware must detect the
# silent I/O link and go to its safe state, then run a new emulator's whole
# case from the start (lockstep: the new plant ends with status 0 only if
# every one of its SensorFrames was answered). Lockstep keeps this independent
# of the host's scheduling; the real-time behaviour is measured, not tested.
#   hil_kill_restart.sh BIN_DIR OUT_DIR
set -u
bin=$1; out=$2
mkdir -p "$out"
p=15300
"$bin/fuelpump-fw" --bus "udp:127.0.0.1:$((p+1)):$p,$((p+2))" 2>"$out/fw.log" &
fw=$!
trap 'kill -KILL $fw ${engine:-} ${plant:-} 2>/dev/null' EXIT
# The first plant and the engine run 600 s (1.2e7 periods, a few minutes even at
# the lockstep's best rate), so the first plant is always killed mid-run: a fixed
# sleep before the kill raced the whole 0.4 s case on a fast host, which then
# ended normally and left nothing to kill. The kill waits until the first plant
# has logged 500 rows (the firmware is running the drive), however loaded the host.
"$bin/fuelpump-engine" --bus "udp:127.0.0.1:$((p+2)):$((p+1))" --case 3 --mode lockstep --duration-s 600 \
  2>"$out/engine.log" &
engine=$!
sleep 0.3
rm -f "$out/plant1.csv"
"$bin/fuelpump-plant" --bus "udp:127.0.0.1:$p:$((p+1)),$((p+2))" --case 3 --mode lockstep --duration-s 600 \
  --log "$out/plant1.csv" 2>"$out/plant1.log" &
plant=$!
waited=0
while [ "$(wc -l <"$out/plant1.csv" 2>/dev/null || echo 0)" -lt 500 ]; do
  kill -0 "$plant" 2>/dev/null || { echo "FAILED: the first emulator ended before it was killed"; cat "$out/plant1.log"; exit 1; }
  waited=$((waited+1))
  [ $waited -lt 3000 ] || { echo "FAILED: the first emulator logged under 500 rows in 30 s"; exit 1; }
  sleep 0.01
done
kill -KILL "$plant"; wait "$plant" 2>/dev/null
echo "first emulator killed after $(wc -l <"$out/plant1.csv") logged rows"
sleep 1.5   # the new plant (counter back at 0) restarts the firmware before its 5 s lockstep I/O timeout
fail=0
"$bin/fuelpump-plant" --bus "udp:127.0.0.1:$p:$((p+1)),$((p+2))" --case 3 --mode lockstep 2>"$out/plant2.log" \
  || { echo "FAILED: the new emulator's run did not complete"; fail=1; }
kill -TERM "$fw" "$engine" 2>/dev/null; wait "$fw"; wait "$engine"
cat "$out/fw.log" "$out/plant2.log"
grep -Eq ' 1 safe stops, 1 recoveries' "$out/fw.log" || { echo "FAILED: expected 1 safe stop and 1 recovery"; fail=1; }
[ $fail -eq 0 ] && echo "killed emulator: safe stop; new emulator: whole run answered: ok"
exit $fail
