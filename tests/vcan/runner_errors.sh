#!/bin/sh
# Host-side checks of tools/vcan-vm itself: exit status pass-through, argument quoting,
# stdout/stderr separation, and the distinct errors for timeout, kernel panic and a
# missing vcan0.  Boots the VM about seven times.
#   tests/vcan/runner_errors.sh [path/to/tools/vcan-vm]
set -u
here=$(cd "$(dirname -- "$0")" && pwd)
VM=${1:-$here/../../tools/vcan-vm}
passed=0
failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ok() { passed=$((passed + 1)); echo "ok   $*"; }
bad() { failed=$((failed + 1)); echo "FAIL $*"; }

expect_rc() { # $1 = expected status, $2 = description, rest = vcan-vm arguments
    want=$1 what=$2
    shift 2
    "$VM" "$@" >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ "$rc" -eq "$want" ]; then ok "$what: exit $rc"; else
        bad "$what: exit $rc, expected $want"
        sed 's/^/  out| /' "$tmp/out"
        sed 's/^/  err| /' "$tmp/err"
    fi
}

native=${FUELPUMP_VCAN_NATIVE:-}
[ "$native" = 0 ] && native=

expect_rc 7 "exit status passes through" -- sh -c 'echo to-stdout; echo to-stderr >&2; exit 7'
if [ "$(cat "$tmp/out")" = to-stdout ]; then ok "stdout is exactly the command's"; else
    bad "stdout was: $(cat "$tmp/out")"; fi
grep -qx to-stderr "$tmp/err" && ok "stderr carries the command's stderr" || bad "stderr lacks to-stderr"

expect_rc 200 "exit status above 127 passes through" -- sh -c 'exit 200'

cat >"$tmp/argv.sh" <<'EOF'
#!/bin/sh
for a in "$@"; do printf '<%s>\n' "$a"; done
printf 'env=<%s>\n' "$VCAN_VM_SELFTEST"
EOF
chmod +x "$tmp/argv.sh"
expect_rc 0 "--file and --env" --file "$tmp/argv.sh" --env "VCAN_VM_SELFTEST=a 'b' \$c" \
    -- argv.sh "two words" "it's" '$HOME' ''
printf '%s\n' "<two words>" "<it's>" '<$HOME>' '<>' "env=<a 'b' \$c>" >"$tmp/want"
if cmp -s "$tmp/out" "$tmp/want"; then ok "arguments and environment arrive unchanged"; else
    bad "arguments mangled:"; sed 's/^/  | /' "$tmp/out"; fi

expect_rc 127 "missing command" -- /no/such/command

if [ -z "$native" ]; then
    start=$(date +%s)
    expect_rc 124 "hang past --timeout" --timeout 15 -- sleep 600
    took=$(($(date +%s) - start))
    [ "$took" -lt 60 ] && ok "timeout honoured (${took} s)" || bad "timeout took ${took} s"
    grep -q "timeout: the command did not finish" "$tmp/err" && ok "timeout message" || bad "no timeout message"

    expect_rc 120 "guest kernel panic" --fault panic -- true
    grep -q "guest kernel panic" "$tmp/err" && ok "panic message" || bad "no panic message"

    expect_rc 121 "vcan0 missing" --fault skip-vcan -- true
    grep -q "vcan0 missing" "$tmp/err" && ok "vcan0 message" || bad "no vcan0 message"
fi

echo "runner_errors: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
