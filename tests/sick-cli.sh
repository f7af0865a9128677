#!/bin/sh
# lms-emulator and lasmap-lms: their --help, a scan of the emulator's room
# read through a real pty (golden output, the same bytes under es_ES),
# commands on the emulator's standard input, and exit codes.
set -u
top=${top_srcdir:?}
bin=${top_builddir:?}/drivers/sick
data=$top/tests/data/sick
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-sick-cli-XXXXXX") || exit 99
emu_pid=""
cleanup() {
	[ -n "$emu_pid" ] && kill "$emu_pid" 2>/dev/null
	rm -rf "$tmp"
}
trap cleanup EXIT
status=0
fail() { echo "FAIL: $*"; status=1; }
. "${top_srcdir:?}/tests/es-locale.sh"

LC_ALL=C "$bin/lms-emulator" --help > "$tmp/help1" || fail "lms-emulator --help exit"
cmp -s "$tmp/help1" "$data/lms-emulator-help.txt" || { fail "lms-emulator --help differs"; diff "$data/lms-emulator-help.txt" "$tmp/help1"; }
LC_ALL=C "$bin/lasmap-lms" --help > "$tmp/help2" || fail "lasmap-lms --help exit"
cmp -s "$tmp/help2" "$data/lasmap-lms-help.txt" || { fail "lasmap-lms --help differs"; diff "$data/lasmap-lms-help.txt" "$tmp/help2"; }

# The emulator in the background, told to stop by itself after 30 s.
"$bin/lms-emulator" --link "$tmp/lms" --pose 1,0.5,30 --duration 30 < /dev/null > "$tmp/emu.out" &
emu_pid=$!
i=0
while [ ! -e "$tmp/lms" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
[ "$(head -n 1 "$tmp/emu.out")" = "$tmp/lms" ] || fail "the emulator did not print its device"
LC_ALL=C "$bin/lasmap-lms" -b 500000 -r 1 -u mm -n 2 "$tmp/lms" > "$tmp/scan.c" ||
	fail "lasmap-lms exit"
cmp -s "$tmp/scan.c" "$data/room-scan.txt" || { fail "scan differs from the golden file"; diff "$data/room-scan.txt" "$tmp/scan.c" | head -5; }
if have_es; then
	LC_ALL=es_ES.UTF-8 "$bin/lasmap-lms" -b 38400 -r 1 -u mm -n 2 "$tmp/lms" > "$tmp/scan.es" ||
		fail "lasmap-lms exit under es_ES"
	cmp -s "$tmp/scan.es" "$data/room-scan.txt" || fail "es_ES output differs from C"
else
	skip_es 1
fi
kill "$emu_pid"
wait "$emu_pid" 2>/dev/null
emu_pid=""
[ -e "$tmp/lms" ] && fail "the emulator left its link behind"

# Commands on standard input; quit ends it.
{ sleep 0.5; echo "pose 0 0 90"; echo "stats"; echo "quit"; } |
	"$bin/lms-emulator" --link "$tmp/lms2" --duration 20 > "$tmp/cmd.out"
grep -q '^requests 0 .* baud 9600 .* present 1$' "$tmp/cmd.out" || { fail "stats line"; cat "$tmp/cmd.out"; }

# Exit codes: usage errors 2, an unusable device 1 with the reason.
LC_ALL=C "$bin/lasmap-lms" --baud abc x 2>/dev/null; [ $? -eq 2 ] || fail "usage exit code"
LC_ALL=C "$bin/lms-emulator" --corrupt 2 2>/dev/null; [ $? -eq 2 ] || fail "emulator usage exit code"
LC_ALL=C "$bin/lasmap-lms" /nonexistent/ttyS9 2> "$tmp/err"; [ $? -eq 1 ] || fail "device exit code"
grep -q 'no such device' "$tmp/err" || fail "device error message"

echo "sick-cli: status $status"
exit $status
