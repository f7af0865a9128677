#!/bin/sh
# lasmap-client against the suites' protocol server (tests/proto-serve),
# over real TCP on loopback: scans, photoscan, state, drive and pad (the
# server's counters say what reached it), and the errors of a bad command
# line, a wrong token and an absent server.
set -u
bin=${top_builddir:?}/src/lasmap-client
serve=${top_builddir:?}/tests/proto-serve
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-client-XXXXXX") || exit 99
pids=
cleanup() {
	for p in $pids; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
	rm -rf "$tmp"
}
trap cleanup EXIT
n=0
fails=0
. "${top_srcdir:?}/tests/cli-check.sh"

expect() { # name what-grep file
	n=$((n + 1))
	if ! grep -q -e "$2" "$3"; then
		echo "FAIL $1: '$2' not in $3:"; cat "$3"; fails=$((fails + 1))
	fi
}

start_server() { # tag [scan-hz [token]]: sets addr and pid
	tag=$1; shift
	"$serve" "$tmp/$tag.port" "$tmp/$tag.stats" "$@" >"$tmp/$tag.log" 2>&1 &
	pid=$!
	pids="$pids $pid"
	i=0
	while [ ! -s "$tmp/$tag.port" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
	[ -s "$tmp/$tag.port" ] || { echo "proto-serve did not start"; exit 99; }
	addr="127.0.0.1:$(cat "$tmp/$tag.port")"
}

stop_server() { # tag pid
	kill "$2"; wait "$2" 2>/dev/null
}

start_server main 75
main_pid=$pid

check help 0 "$bin" --help
expect help "scans N" "$tmp/help.out"

check scans 0 "$bin" --server "$addr" scans 3
n=$((n + 1))
if [ "$(grep -c '^POLAR 181 -90 1 8$' "$tmp/scans.out")" != 3 ] ||
   [ "$(grep -c '^$' "$tmp/scans.out")" != 2 ] ||
   [ "$(wc -l < "$tmp/scans.out")" != 8 ]; then
	echo "FAIL scans: not 3 scans with blank lines between"; cat "$tmp/scans.out"
	fails=$((fails + 1))
fi
expect scans-rays '^1 1.01 1.02 .* max 1.1 ' "$tmp/scans.out"

check photoscan 0 "$bin" --server "$addr" photoscan "$tmp/one.scan"
expect photoscan '^POLAR 181 -90 1 8$' "$tmp/one.scan"
check photoscan-nodir 1 "$bin" --server "$addr" photoscan "$tmp/no/such/dir.scan"
n=$((n + 1))
[ ! -e "$tmp/no" ] || { echo "FAIL photoscan-nodir left files"; fails=$((fails + 1)); }

# Numbers with '.' whatever the locale.
check state 0 env LC_ALL=es_ES.UTF-8 "$bin" --server "$addr" state
expect state '^1.5000 -0.2500 28.648 0.0000 0.0000 -$' "$tmp/state.out"

# 0.7 s of driving: the command and at least two refreshes, then a stop.
check drive 0 "$bin" --server "$addr" drive 0.2 0.1 --duration 0.7
check pad 0 "$bin" -s "$addr" pad forward-left --speed 30 --duration 0.1
# Negative numbers are arguments, not options.
check drive-back 0 "$bin" --server "$addr" drive -0.1 -0.2 --duration 0
stop_server main "$main_pid"
expect drive-refreshed '^velocities [4-9]$' "$tmp/main.stats"
expect drive-stopped '^stops 3$' "$tmp/main.stats"
expect pad-sent '^last_pad 3$' "$tmp/main.stats"
expect pad-speed '^last_pad_speed 30$' "$tmp/main.stats"
expect released '^holder 0$' "$tmp/main.stats"

# Bad command lines: nothing is sent (no server needed), exit 2.
check no-command 2 "$bin"
check bad-command 2 "$bin" fly
check scans-zero 2 "$bin" scans 0
check scans-word 2 "$bin" scans many
check bad-pad 2 "$bin" pad sideways
expect bad-pad "sideways" "$tmp/bad-pad.err"
check bad-speed 2 "$bin" pad forward --speed 150
check speed-not-for-state 2 "$bin" --speed 10 state
check bad-server 2 "$bin" --server "host:99999" state
check drive-args 2 "$bin" drive 0.1

# The server gone: a clear error, exit 1.
check no-server 1 "$bin" --server "$addr" --timeout 2 state
expect no-server "cannot connect" "$tmp/no-server.err"

# Tokens.
start_server tok 0 s3cret
tok_pid=$pid
printf 'wrong\n' > "$tmp/bad.token"
printf 's3cret\n' > "$tmp/good.token"
: > "$tmp/empty.token"
check token-missing 1 "$bin" --server "$addr" state
expect token-missing "bad-token" "$tmp/token-missing.err"
check token-wrong 1 "$bin" --server "$addr" --token-file "$tmp/bad.token" state
check token-good 0 "$bin" --server "$addr" --token-file "$tmp/good.token" state
check token-empty 1 "$bin" --server "$addr" --token-file "$tmp/empty.token" state
check token-nofile 1 "$bin" --server "$addr" --token-file "$tmp/none.token" state
stop_server tok "$tok_pid"
pids=

echo "client-cli: $n checks, $fails failed"
[ "$fails" = 0 ]
