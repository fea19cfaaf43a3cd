#!/bin/sh
# The HAL's SocketCAN self-test on vcan0, inside the VM of tools/vcan-vm:
#   tools/vcan-vm --file <hal_socketcan_selftest> --file tests/hal/hal_vcan_selftest.sh -- hal_vcan_selftest.sh
# 1. creates vcan1 with MTU 16 (classic only) for the CAN FD refusal check;
# 2. starts candump -L on vcan0 for the first 7 frames;
# 3. runs hal_socketcan_selftest, whose monitor bus logs the same 7 frames with our
#    candump writer;
# 4. compares the two logs without time stamps (candump prints the FD flags nibble as
#    5 on kernels that add CANFD_FDF, ours as 1: normalised).
set -u
T=${HAL_TEST_BIN:-hal_socketcan_selftest}
IF=${VCAN_IF:-vcan0}
tmp=$(mktemp -d)
failed=0

classic=
if ip link add dev vcan1 type vcan 2>/dev/null && ip link set dev vcan1 mtu 16 && ip link set dev vcan1 up; then
    classic="--classic-iface vcan1"
else
    echo "note: could not create vcan1 (MTU 16); the classic-only check is skipped"
fi

candump -L -n 7 -T 20000 "$IF" >"$tmp/candump.log" 2>"$tmp/candump.err" &
dump=$!
n=0
until grep -q "^ *$IF " /proc/net/can/rcvlist_all 2>/dev/null; do
    n=$((n + 1))
    if [ $n -ge 500 ]; then echo "FAIL candump did not bind to $IF"; failed=1; break; fi
    sleep 0.01
done

# shellcheck disable=SC2086
"$T" --iface "$IF" --log "$tmp/ours.log" $classic
rc=$?
[ $rc -eq 0 ] || failed=1
wait $dump

strip() { sed -e 's/^([0-9]*\.[0-9]*) //' -e 's/##5/##1/' "$1"; }
strip "$tmp/candump.log" >"$tmp/a"
strip "$tmp/ours.log" >"$tmp/b"
lines=$(wc -l <"$tmp/a")
if [ "$lines" -eq 7 ] && cmp -s "$tmp/a" "$tmp/b"; then
    echo "ok   our candump writer logged the 7 frames exactly as candump -L did"
else
    echo "FAIL candump -L and our log differ (candump $lines lines):"
    echo "--- candump -L"; cat "$tmp/candump.log"; cat "$tmp/candump.err"
    echo "--- ours"; cat "$tmp/ours.log"
    failed=1
fi
# every line of ours parses as candump's format: time stamp with 6 fractional digits
if grep -qv '^([0-9]\{10\}\.[0-9]\{6\}) vcan0 [0-9A-F]\{3\}##\?[0-9A-F]*$' "$tmp/ours.log"; then
    echo "FAIL a line of our log is not in candump -L format"; failed=1
else
    echo "ok   our log lines are '(SSSSSSSSSS.UUUUUU) vcan0 ID#HEX' / 'ID##1HEX'"
fi
rm -rf "$tmp"
[ $failed -eq 0 ] && echo "hal_vcan_selftest: OK" || echo "hal_vcan_selftest: FAILED"
[ $failed -eq 0 ]
