#!/bin/sh
# lasmap-client against the real server, lasmapd --sim on a free port:
# scans in the polar format, the position, a drive that moves the
# odometry forward, and the motors free again afterwards.
set -u
bin=${top_builddir:?}/src/lasmap-client
server=${top_builddir:?}/src/lasmapd/lasmapd
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-client-d-XXXXXX") || exit 99
. "${top_srcdir:?}/tests/lasmapd-sim.sh"
n=0
fails=0
. "${top_srcdir:?}/tests/cli-check.sh"
[ -x "$server" ] || { echo "client-lasmapd: lasmapd not built"; exit 77; }

start_lasmapd --start 8,3.5,0
addr=127.0.0.1:$port

check scans 0 "$bin" --server "$addr" scans 2
n=$((n + 1))
[ "$(grep -c '^POLAR 361 -90 0.5 ' "$tmp/scans.out")" = 2 ] ||
	{ echo "FAIL scans: $(head -c 300 "$tmp/scans.out")"; fails=$((fails + 1)); }
check before 0 "$bin" --server "$addr" state
check drive 0 "$bin" --server "$addr" drive 0.2 0 --duration 1
sleep 0.5
check after 0 "$bin" --server "$addr" state
n=$((n + 1))
if ! awk 'NR == FNR { x0 = $1; next }
	  { d = $1 - x0; ok = d > 0.08 && d < 0.4 && $6 == "-" }
	  END { exit !ok }' "$tmp/before.out" "$tmp/after.out"; then
	echo "FAIL drive: x did not move about 0.2 m forward, or the motors are held:"
	cat "$tmp/before.out" "$tmp/after.out"; fails=$((fails + 1))
fi
echo "client-lasmapd: $n checks, $fails failed ($(cat "$tmp/before.out") -> $(cat "$tmp/after.out"))"
[ "$fails" = 0 ] || cat "$tmp/lasmapd.log"
[ "$fails" = 0 ]
