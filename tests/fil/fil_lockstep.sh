#!/bin/sh
# tools/fil-run (the Cortex-M4F image under QEMU as the firmware node) in lockstep
# on the UDP transport against fuelpump-sim: the same checks as hil_lockstep.sh for
# the Linux firmware (../app/lockstep_checks.sh), and a serial link that lost nothing.
#   fil_lockstep.sh LAUNCHER BIN_DIR ELF OUT_DIR CONTROLLER PORT
# LAUNCHER: tools/fil-run (given ELF), or tools/hil (run with --fw qemu-m4f; it
# finds the image next to BIN_DIR itself).
set -eu
run=$1; bin=$2; elf=$3; out=$4; ctrl=$5; port=$6
case "$(basename "$run")" in hil) node="--fw qemu-m4f" ;; *) node="--elf $elf" ;; esac
"$run" --bin "$bin" $node --bus "udp:127.0.0.1:$port" --mode lockstep --case 3 --controller "$ctrl" \
  --out "$out" >/dev/null 2>"$out.err" || { cat "$out.err"; exit 1; }
sh "$(dirname "$0")/../app/lockstep_checks.sh" "$bin" "$out" "$ctrl"
# the serial link lost nothing either way
grep -q '(0 bad COBS, 0 bad CRC, 0 too long, 0 unknown, 0 UART overruns, 0 not sent); bridge received [0-9]* packets (0 bad COBS, 0 bad CRC, 0 too long, 0 unknown)' "$out/fw.log" \
  || { cat "$out/fw.log"; echo "the serial link saw bad packets"; exit 1; }
grep 'steps/s' "$out/fw.log" || true
echo "$ctrl: the firmware node was the Cortex-M4F image (qemu-m4f)"
