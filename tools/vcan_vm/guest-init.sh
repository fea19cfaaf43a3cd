#!/bin/sh
# /init (PID 1) of the vcan-vm initramfs; runs under busybox ash inside the VM.
#
# Channels (set up by tools/vcan_vm/vcan_vm.py on the QEMU command line):
#   ttyS0  kernel console and the status markers "@@vcan-vm:...@@" read by the runner
#   ttyS1  stdout of the user's command
#   ttyS2  stderr of the user's command
# The verdict leaves through isa-debug-exit (I/O port 0xf4): QEMU exits with
# (byte << 1) | 1.  The runner takes the exact exit status from the "rc=" marker and
# cross-checks it against QEMU's exit status.
#
# Files the runner adds in a second cpio segment:
#   /vcan-vm/cmd.sh    the command line, already shell-quoted
#   /vcan-vm/env.sh    exported variables (--env)
#   /vcan-vm/fault     optional: fault injection for the runner's own tests

export PATH=/usr/local/bin:/usr/local/sbin:/usr/bin:/usr/sbin:/bin:/sbin
export HOME=/root TERM=dumb

say() { echo "@@vcan-vm:$*@@"; }

drain() {
    # stty applies settings with TCSADRAIN: it returns once the UART has sent
    # everything, so no output is lost when QEMU exits right after.
    stty -F /dev/ttyS1 raw -echo 115200 2>/dev/null
    stty -F /dev/ttyS2 raw -echo 115200 2>/dev/null
}

finish() { # $1 = byte for isa-debug-exit (0..127)
    drain
    printf "\\$(printf '%03o' "$1")" | dd of=/dev/port bs=1 seek=244 count=1 conv=notrunc 2>/dev/null
    # Not reached when isa-debug-exit is present.
    poweroff -f
    while :; do sleep 60; done
}

fail() { # $1 = message
    say "error=$1"
    finish 126
}

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mkdir -p /dev/pts /dev/shm
mount -t devpts devpts /dev/pts
mount -t tmpfs tmpfs /dev/shm
[ -c /dev/ttyS1 ] && [ -c /dev/ttyS2 ] || fail "serial ports ttyS1/ttyS2 missing"
drain
say booted
# Only emergencies on the console from here on (a panic raises the level itself).
echo 1 >/proc/sys/kernel/printk

FAULT=
[ -f /vcan-vm/fault ] && FAULT=$(cat /vcan-vm/fault)

KDIR=/lib/modules/$(uname -r)
for m in can can-raw can-dev vcan; do
    out=$(insmod "$KDIR/$m.ko" 2>&1) || fail "insmod $m.ko failed: $out"
done

ip link set lo up 2>/dev/null
if [ "$FAULT" != skip-vcan ]; then
    out=$(ip link add dev vcan0 type vcan 2>&1) || fail "ip link add vcan0 failed: $out"
    out=$(ip link set vcan0 up 2>&1) || fail "ip link set vcan0 up failed: $out"
fi
[ -d /sys/class/net/vcan0 ] || fail "vcan0 missing after setup"
mtu=$(cat /sys/class/net/vcan0/mtu)
flags=$(cat /sys/class/net/vcan0/flags)
[ $((flags & 1)) = 1 ] || fail "vcan0 is not up (flags $flags)"
say "vcan0 mtu=$mtu"

[ -f /vcan-vm/env.sh ] && . /vcan-vm/env.sh
[ "$FAULT" = panic ] && echo c >/proc/sysrq-trigger

cd /root || fail "cannot cd /root"
say begin
sh /vcan-vm/cmd.sh </dev/null >/dev/ttyS1 2>/dev/ttyS2
rc=$?
cd /
say "rc=$rc"
[ "$rc" -gt 127 ] && finish 127
finish "$rc"
