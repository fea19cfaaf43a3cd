#!/bin/sh
# tools/vcan-vm's choice of accelerator: a /dev/kvm that opens is not trusted
# until a probe guest reached /init under KVM; else TCG, and it says which.
#  1. a probe that cannot succeed (a bogus accelerator; a zero deadline):
#     TCG is chosen, said, and the guest runs the command;
#  2. FUELPUMP_VCAN_ACCEL=tcg skips the probe; a bad value is a runner error (125).
# Boots the VM three times.
#   tests/vcan/accel_probe.sh [path/to/tools/vcan-vm]
set -u
here=$(cd "$(dirname -- "$0")" && pwd)
VM=${1:-$here/../../tools/vcan-vm}
passed=0
failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ok() { passed=$((passed + 1)); echo "ok   $*"; }
bad() { failed=$((failed + 1)); echo "FAIL $*"; sed 's/^/  err| /' "$tmp/err"; }
native=${FUELPUMP_VCAN_NATIVE:-}
[ "$native" = 0 ] && native=
if [ -n "$native" ]; then echo "native mode: no VM, no accelerator to choose"; exit 0; fi
unset FUELPUMP_VCAN_ACCEL

# $1 = description, $2 = the text stderr must hold; environment set by the caller
boots_with() {
    if "$VM" --timeout 200 -- sh -c 'echo guest-ran' >"$tmp/out" 2>"$tmp/err" && grep -qx guest-ran "$tmp/out"; then
        if grep -qF -- "$2" "$tmp/err"; then ok "$1"; else bad "$1: stderr lacks '$2'"; fi
    else
        bad "$1: the guest did not run the command"
    fi
}
# Without a usable /dev/kvm there is nothing to probe: TCG, and it says why.
if [ -r /dev/kvm ] && [ -w /dev/kvm ]; then
    FUELPUMP_VCAN_PROBE_ACCEL=bogus boots_with "probe with a bogus accelerator fails: TCG" \
        "vcan-vm: accelerator: tcg (KVM unusable: a probe guest under -accel bogus failed"
    FUELPUMP_VCAN_PROBE_DEADLINE_S=0 boots_with "probe with a zero deadline fails: TCG" \
        "vcan-vm: accelerator: tcg (KVM unusable: probe deadline 0 s"
else
    boots_with "no usable /dev/kvm: TCG" "vcan-vm: accelerator: tcg (no usable /dev/kvm)"
fi
FUELPUMP_VCAN_ACCEL=tcg boots_with "FUELPUMP_VCAN_ACCEL=tcg" "vcan-vm: accelerator: tcg (FUELPUMP_VCAN_ACCEL=tcg)"

rc=0; FUELPUMP_VCAN_ACCEL=fast "$VM" -- true >"$tmp/out" 2>"$tmp/err" || rc=$?
if [ "$rc" -eq 125 ] && grep -q "FUELPUMP_VCAN_ACCEL='fast': expected tcg or kvm" "$tmp/err"; then
    ok "FUELPUMP_VCAN_ACCEL=fast: exit 125, said"
else
    bad "FUELPUMP_VCAN_ACCEL=fast: exit $rc"
fi
echo "accel_probe: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
