# Sourced by the command-line tests: run a command, keep its output in
# $tmp/NAME.out and $tmp/NAME.err, and count a failure unless it exits
# with the expected status. Needs $tmp, and counters n and fails.
check() { # name expected-status command...
	name=$1 want=$2; shift 2
	n=$((n + 1))
	"$@" >"$tmp/$name.out" 2>"$tmp/$name.err"
	got=$?
	if [ "$got" != "$want" ]; then
		echo "FAIL $name: exit $got, expected $want"; cat "$tmp/$name.err"
		fails=$((fails + 1)); return 1
	fi
	return 0
}
