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
"$bin/fuelpump-engine" --bus "udp:127.0.0.1:$((p+2)):$((p+1))" --case 3 --mode lockstep 2>"$out/engine.log" &
engine=$!
sleep 0.3
"$bin/fuelpump-plant" --bus "udp:127.0.0.1:$p:$((p+1)),$((p+2))" --case 3 --mode lockstep 2>"$out/plant1.log" &
plant=$!
sleep 0.25
kill -KILL "$plant"; wait "$plant" 2>/dev/null
sleep 1.5   # the new plant (counter back at 0) restarts the firmware before its 5 s lockstep I/O timeout
fail=0
"$bin/fuelpump-plant" --bus "udp:127.0.0.1:$p:$((p+1)),$((p+2))" --case 3 --mode lockstep 2>"$out/plant2.log" \
  || { echo "FAILED: the new emulator's run did not complete"; fail=1; }
kill -TERM "$fw" "$engine" 2>/dev/null; wait "$fw"; wait "$engine"
cat "$out/fw.log" "$out/plant2.log"
grep -Eq ' 1 safe stops, 1 recoveries' "$out/fw.log" || { echo "FAILED: expected 1 safe stop and 1 recovery"; fail=1; }
[ $fail -eq 0 ] && echo "killed emulator: safe stop; new emulator: whole run answered: ok"
exit $fail
