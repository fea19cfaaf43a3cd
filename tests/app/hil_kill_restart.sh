#!/bin/sh
# Real time on UDP: the emulator is killed mid-run; the firmware must go to its
# safe state (PWM disabled, fault counted), and resume when a new emulator starts.
#   hil_kill_restart.sh BIN_DIR OUT_DIR
set -u
bin=$1; out=$2
mkdir -p "$out"
p=15300
"$bin/fuelpump-fw" --bus "udp:127.0.0.1:$((p+1)):$p,$((p+2))" 2>"$out/fw.log" &
fw=$!
"$bin/fuelpump-fadec" --bus "udp:127.0.0.1:$((p+2)):$((p+1))" --case 3 --mode realtime --duration-s 30 2>"$out/fadec.log" &
fadec=$!
sleep 0.3
"$bin/fuelpump-plant" --bus "udp:127.0.0.1:$p:$((p+1)),$((p+2))" --case 3 --mode realtime 2>"$out/plant1.log" &
plant=$!
sleep 0.15
kill -KILL "$plant"; wait "$plant" 2>/dev/null
sleep 0.2   # 10x the firmware's 20 ms I/O timeout
"$bin/fuelpump-plant" --bus "udp:127.0.0.1:$p:$((p+1)),$((p+2))" --case 3 --mode realtime 2>"$out/plant2.log"
sleep 0.05
kill -TERM "$fw" "$fadec"; wait "$fw"; wait "$fadec"
cat "$out/fw.log"
fail=0
grep -Eq ' [1-9][0-9]* safe stops' "$out/fw.log" || { echo "FAILED: no safe stop after the emulator was killed"; fail=1; }
grep -Eq ' [1-9][0-9]* recoveries' "$out/fw.log" || { echo "FAILED: no recovery with the new emulator"; fail=1; }
[ $fail -eq 0 ] && echo "safe stop on a killed emulator, recovery on a new one: ok"
exit $fail
