#!/bin/sh
# lasmap-motors on the simulated MD22: each case's output (stdout, stderr
# and exit status) is compared with tests/data/dk40/<case>.out.
# REGEN=1 rewrites the expected files (review them before committing).
set -u
bin=${top_builddir:?}/src/lasmap-motors
data=${top_srcdir:?}/tests/data/dk40
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-motors-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
LC_ALL=C
LANGUAGE=
export LC_ALL LANGUAGE
status=0
n=0
. "${top_srcdir:?}/tests/es-locale.sh"

check() { # case args...
	name=$1
	shift
	"$bin" "$@" >"$tmp/$name.out" 2>&1
	echo "exit $?" >>"$tmp/$name.out"
	n=$((n + 1))
	if [ "${REGEN:-}" = 1 ]; then
		cp "$tmp/$name.out" "$data/$name.out"
	elif ! cmp -s "$data/$name.out" "$tmp/$name.out"; then
		echo "FAIL: $name (lasmap-motors $*)"
		diff -u "$data/$name.out" "$tmp/$name.out"
		status=1
	fi
}

check help --help
check probe --sim probe
check regs --sim --address 0x5d regs
check pad-forward-left --sim --duration 0 --speed 50 pad forward-left
check pad-original-name --sim --duration 0.25 --speed 80 pad turnover_right
check velocity --sim --duration 0 velocity 0.25 0.5
check velocity-limited --sim --duration 0 --max-speed 0.4 velocity 0.6 0
check stop --sim stop
check eight-bit-address --sim --address 0xB0 probe
check bad-pad --sim pad sideways
check bad-speed --sim --speed 120 pad forward
check no-adapter --device /dev/i2c-nonexistent-250 probe
check no-command --sim
check velocity-negative --sim --duration 0 velocity -0.2 -0.5
check velocity-huge --sim --duration 0 velocity 1e308 1e308
check address-wide --sim --address 0x100000058 probe
if have_es; then
	LC_ALL=es_ES.UTF-8 check velocity-es --sim --duration 0 velocity 0,25 0
else
	skip_es 1
fi

echo "motors-cli: $n cases, status $status"
exit $status
