#!/bin/sh
# can-utils <-> vcan_socketcan_test interop on vcan0.  Runs inside the VM:
#   tools/vcan-vm --file <vcan_socketcan_test> --file tests/vcan/interop.sh -- interop.sh
# 1. candump -L logs what our program sends (classic, extended, 64-byte FD).
# 2. cansend's frames (classic 123#DEADBEEF, FD 456##1...) reach our program.
# The expected frames are spelled out here, independently of the C++ code.
set -u
T=${VCAN_TEST_BIN:-vcan_socketcan_test}
IF=${VCAN_IF:-vcan0}
passed=0
failed=0
ok() { passed=$((passed + 1)); echo "ok   $*"; }
bad() { failed=$((failed + 1)); echo "FAIL $*"; }
tmp=$(mktemp -d)
short() { # long frames abbreviated in the report
    if [ ${#1} -gt 32 ]; then echo "$(echo "$1" | cut -c1-32)..."; else echo "$1"; fi
}

# 64 bytes (i * 3 + 1) & 0xFF as hex, the FD payload of the interop set.
fd_hex=
i=0
while [ $i -lt 64 ]; do
    fd_hex="$fd_hex$(printf '%02X' $(((i * 3 + 1) & 255)))"
    i=$((i + 1))
done

# Wait until a raw socket without filter is bound on $IF (candump with no filter
# registers in rcvlist_all), so no frame is sent before the logger listens.
wait_candump_bound() {
    n=0
    until grep -q "^ *$IF " /proc/net/can/rcvlist_all 2>/dev/null; do
        n=$((n + 1))
        [ $n -lt 500 ] || return 1
        sleep 0.01
    done
}

wait_file() {
    n=0
    until [ -e "$1" ]; do
        n=$((n + 1))
        [ $n -lt 500 ] || return 1
        sleep 0.01
    done
}

# --- 1. our program sends, candump logs ------------------------------------------------
candump -L -n 3 -T 10000 "$IF" >"$tmp/candump.log" 2>"$tmp/candump.err" &
dump=$!
if wait_candump_bound; then ok "candump bound to $IF"; else bad "candump did not bind to $IF"; fi
if "$T" --iface "$IF" send >"$tmp/send.out" 2>&1; then ok "vcan_socketcan_test send"; else
    bad "vcan_socketcan_test send"; cat "$tmp/send.out"; fi
wait $dump
echo "candump -L log:"
sed 's/^/  | /' "$tmp/candump.log"
# FD flags nibble: BRS (1); kernels since 6.0 also report CANFD_FDF (4), so 1 or 5.
for want in "$IF 321#1122334455667788" "$IF 1ABCDE01#010203" "$IF 456##[15]$fd_hex"; do
    if grep -q "^([0-9]*\.[0-9]*) $want\$" "$tmp/candump.log"; then
        ok "candump saw $(short "$want")"
    else
        bad "candump did not log: $want"
    fi
done
lines=$(wc -l <"$tmp/candump.log")
[ "$lines" -eq 3 ] && ok "candump logged exactly 3 frames" || bad "candump logged $lines frames, expected 3"

# --- 2. cansend sends, our program receives ------------------------------------------
recv_check() { # $1 = cansend frame, then recv arguments
    frame=$1
    shift
    rm -f "$tmp/ready"
    "$T" --iface "$IF" recv --ready-file "$tmp/ready" --timeout-ms 10000 "$@" >"$tmp/recv.out" 2>&1 &
    pid=$!
    if ! wait_file "$tmp/ready"; then
        bad "receiver for $frame not ready"
        kill $pid 2>/dev/null
        return
    fi
    cansend "$IF" "$frame" || bad "cansend $IF $frame"
    if wait $pid; then ok "cansend $IF $(short "$frame") received"; else
        bad "cansend $IF $frame not received correctly"; fi
    sed 's/^/  | /' "$tmp/recv.out"
}
recv_check 123#DEADBEEF --id 123 --data DEADBEEF
recv_check "456##1$fd_hex" --id 456 --data "$fd_hex" --fd

rm -rf "$tmp"
echo "interop: $passed passed, $failed failed"
[ $failed -eq 0 ]
