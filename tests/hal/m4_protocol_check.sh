#!/bin/sh
# hal/protocol on the Cortex-M4F: compile with the target's flags and our warnings as
# errors, then check that the objects need no OS, heap or exception symbols.
#   m4_protocol_check.sh CXX NM SIZE OUTDIR "WARNINGS" "INC1:INC2:..." SRC...
set -eu
cxx=$1 nm=$2 size=$3 out=$4 warnings=$5 incs=$6
shift 6
mkdir -p "$out"
inc_flags=
old_ifs=$IFS
IFS=:
for d in $incs; do inc_flags="$inc_flags -I$d"; done
IFS=$old_ifs
flags="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -std=c++17 -O2 -ffp-contract=off
 -fno-math-errno -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections -Werror"
objs=
for src in "$@"; do
    obj="$out/$(basename "$src" .cpp).o"
    # shellcheck disable=SC2086
    "$cxx" $flags $warnings $inc_flags -c "$src" -o "$obj"
    echo "ok   compiled $(basename "$src") for cortex-m4 (fpv4-sp-d16, hard float), -Werror"
    objs="$objs $obj"
done
# Linked together (relocatable, nothing from a library), what is still undefined must
# be memcpy/memset/memmove or an ARM EABI helper (__aeabi_*: double arithmetic,
# 64-bit shifts and divisions).
# shellcheck disable=SC2086
"$cxx" -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -nostdlib -r $objs -o "$out/all.o"
bad=$("$nm" -u "$out/all.o" | awk 'NF { print $NF }' | sort -u |
      grep -Ev '^(memcpy|memset|memmove|__aeabi_[a-z0-9_]+)$' || true)
if [ -n "$bad" ]; then
    echo "FAIL undefined symbols the target must not need:"
    echo "$bad"
    exit 1
fi
echo "ok   no undefined symbol beyond mem*/__aeabi_* (no OS, heap, exceptions, libm)"
# shellcheck disable=SC2086
"$size" $objs
