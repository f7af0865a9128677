#!/bin/sh
# lasmapd's command line and configuration: help, strict configuration
# files with line numbers, the loopback-only rule, --check on the
# simulated robot and on devices that are not there.
set -u
tool="${top_builddir:?}/src/lasmapd/lasmapd"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmapd-cli-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
fails=0 n=0
LC_ALL=C
export LC_ALL

. "${top_srcdir:?}/tests/cli-check.sh"

stderr_has() { # name text
	if ! grep -qF -- "$2" "$tmp/$1.err"; then
		echo "FAIL $1: stderr lacks '$2':"; cat "$tmp/$1.err"
		fails=$((fails + 1))
	fi
}

check help 0 "$tool" --help
grep -q -- "--sim-control" "$tmp/help.out" || { echo "FAIL help: no --sim-control"; fails=$((fails + 1)); }
check version 0 "$tool" --version
check no-device 2 "$tool"
stderr_has no-device "no device"
check sim-and-lms 2 "$tool" --sim --lms /dev/null
stderr_has sim-and-lms "--sim excludes"
check bad-baud 2 "$tool" --sim --baud 12345
stderr_has bad-baud "9600, 19200, 38400 or 500000"
check bad-address 2 "$tool" --sim --md22-address 0xB0
stderr_has bad-address "0x58 to 0x5F"
check bad-start 2 "$tool" --sim --start 1,2
stderr_has bad-start "--start needs"

# Configuration files: strict, errors name the file and the line.
printf '# comment\n\nlms = /dev/ttyUSB9\nbaud = 38400\nfrobnicate = 3\n' >"$tmp/unknown.conf"
check conf-unknown 2 "$tool" --config "$tmp/unknown.conf"
stderr_has conf-unknown "unknown.conf:5: unknown setting 'frobnicate'"
printf 'lms /dev/ttyUSB0\n' >"$tmp/noeq.conf"
check conf-noeq 2 "$tool" --config "$tmp/noeq.conf"
stderr_has conf-noeq "noeq.conf:1: expected 'key = value'"
printf 'queue = 12.5\n' >"$tmp/frac.conf"
check conf-frac 2 "$tool" --config "$tmp/frac.conf" --sim
stderr_has conf-frac "frac.conf:1: bad value for queue"
printf 'deadman =\n' >"$tmp/empty.conf"
check conf-empty 2 "$tool" --config "$tmp/empty.conf"
stderr_has conf-empty "empty.conf:1: no value for deadman"
check conf-missing 2 "$tool" --config "$tmp/nonexistent.conf"
stderr_has conf-missing "cannot open"

# Beyond loopback only with a token; the token is never printed.
check no-token 1 "$tool" --sim --listen 0.0.0.0:0 --check
stderr_has no-token "needs --token-file"
printf 'short\n' >"$tmp/short.token"
check short-token 1 "$tool" --sim --token-file "$tmp/short.token" --check
stderr_has short-token "shorter than 16 bytes"

# The shipped example configuration parses, with its devices swapped for
# the simulated robot's (the command line overrides the file).
grep -v '^\(lms\|i2c\) =' "$top_srcdir/data/lasmapd/lasmapd.conf.example" >"$tmp/example.conf"
printf 'secret-token-0123456789\n' >"$tmp/good.token"
check example 0 "$tool" --config "$tmp/example.conf" --sim --listen 127.0.0.1:0 \
	--token-file "$tmp/good.token" --check
grep -q "secret-token" "$tmp/example.out" "$tmp/example.err" &&
	{ echo "FAIL example: the token was printed"; fails=$((fails + 1)); }

# --check opens the devices: the simulated robot's pass, absent ones fail.
check sim-check 0 "$tool" --sim --listen 127.0.0.1:0 --check
grep -q "devices are fine" "$tmp/sim-check.out" || { echo "FAIL sim-check"; fails=$((fails + 1)); }
check absent-lms 1 "$tool" --lms "$tmp/no-such-tty" --listen 127.0.0.1:0 --check
stderr_has absent-lms "no-such-tty"
check absent-i2c 1 "$tool" --i2c "$tmp/no-such-i2c" --listen 127.0.0.1:0 --check
stderr_has absent-i2c "no-such-i2c"
check bad-world 1 "$tool" --sim "$tmp/nothing.yaml" --listen 127.0.0.1:0 --check
check start-in-wall 1 "$tool" --sim --start 0.3,0.3,0 --listen 127.0.0.1:0 --check
stderr_has start-in-wall "not free"

# The systemd unit as installed, checked by systemd when it is there.
if command -v systemd-analyze >/dev/null 2>&1; then
	sed -e "s|@bindir@|${top_builddir}/src/lasmapd|g" -e 's|@sysconfdir@|/etc|g' \
		"$top_srcdir/data/lasmapd/lasmapd.service.in" >"$tmp/lasmapd.service"
	check unit 0 systemd-analyze verify "$tmp/lasmapd.service"
fi

echo "lasmapd-cli: $n checks, $fails failed"
[ "$fails" = 0 ]
