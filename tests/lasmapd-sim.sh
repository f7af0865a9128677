# Sourced by the shell tests that talk to a real server: start_lasmapd
# runs lasmapd --sim on a free loopback port with the given extra
# arguments, its log in $tmp/lasmapd.log, and waits for its port file;
# sets $pid and $port, and the EXIT trap stops it and removes $tmp.
# Needs $tmp (a fresh directory) and $server (the lasmapd binary).
pid=
cleanup() {
	[ -z "$pid" ] || { kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; }
	rm -rf "$tmp"
}
trap cleanup EXIT

start_lasmapd() { # lasmapd-args...
	"$server" --sim --listen 127.0.0.1:0 --port-file "$tmp/port" "$@" \
		> "$tmp/lasmapd.log" 2>&1 &
	pid=$!
	i=0
	while [ ! -s "$tmp/port" ] && [ $i -lt 200 ]; do
		kill -0 "$pid" 2>/dev/null || break
		sleep 0.05; i=$((i + 1))
	done
	[ -s "$tmp/port" ] || { echo "lasmapd did not start"; cat "$tmp/lasmapd.log"; exit 99; }
	port=$(cat "$tmp/port")
}
