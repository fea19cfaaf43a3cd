#!/bin/sh
# fuelpump-pwm-echo, the firmware stand-in of tools/bench-rig's "stand-in" part: a
# lockstep plant run against it ends only if every SensorFrame got its answer (the
# plant waits for each, and counts answers to other frames), and the stand-in says it
# answered them all. Also at 10 kHz, the rate the stand-in is there for.
#   pwm_echo.sh BIN_DIR OUT_DIR
set -u
bin=$1; out=$2
mkdir -p "$out"
p=15590
fail=0
printf 'inverter.f_pwm_Hz = 10000\nintegration.substeps_per_pwm = 4\n' > "$out/p10k.txt"
for rate in 20k 10k; do
  params=""; [ "$rate" = 20k ] || params="--params $out/p10k.txt"
  "$bin/fuelpump-pwm-echo" --bus "udp:127.0.0.1:$((p+1)):$p" 2>"$out/echo_$rate.log" &
  echo_pid=$!
  sleep 0.3
  "$bin/fuelpump-plant" --bus "udp:127.0.0.1:$p:$((p+1))" --case 3 --duration-s 0.05 $params --mode lockstep \
    --answer-timeout-ms 5000 2>"$out/plant_$rate.log" || { echo "FAILED ($rate): the plant's run did not complete"; fail=1; }
  kill -TERM "$echo_pid"; wait "$echo_pid" || { echo "FAILED ($rate): fuelpump-pwm-echo ended with an error"; fail=1; }
  cat "$out/plant_$rate.log" "$out/echo_$rate.log"
  # 50 ms: the plant integrates 1000 (500) periods and sends one SensorFrame more, the last
  periods=$([ "$rate" = 20k ] && echo 1000 || echo 500); frames=$((periods + 1))
  grep -q "lockstep, $periods periods, 0 late answers, 0 missed deadlines, 0 answers to other frames, 0 bad frames" \
    "$out/plant_$rate.log" || { echo "FAILED ($rate): expected $periods periods, each answered"; fail=1; }
  grep -q "fuelpump-pwm-echo: $frames SensorFrames answered, 0 bad frames, 0 sends failed" "$out/echo_$rate.log" \
    || { echo "FAILED ($rate): the stand-in did not answer $frames SensorFrames"; fail=1; }
done
[ $fail -eq 0 ] && echo "fuelpump-pwm-echo answers every SensorFrame at 20 and 10 kHz: ok"
exit $fail
