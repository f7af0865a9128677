#!/bin/sh
# Golden-output and error tests of lasmap-align.
set -u
tool="${top_builddir:?}/src/lasmap-align"
data="${top_srcdir:?}/data"
gold="$top_srcdir/tests/data/align"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-align-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
fails=0 n=0

. "$top_srcdir/tests/cli-check.sh"
. "${top_srcdir:?}/tests/es-locale.sh"

golden() { # name args...
	name=$1; shift
	check "$name" 0 "$tool" "$@" || return
	if ! cmp -s "$tmp/$name.out" "$gold/$name.expected"; then
		echo "FAIL $name: output differs"; diff "$gold/$name.expected" "$tmp/$name.out"
		fails=$((fails + 1))
	fi
}

stderr_has() { # name text
	if ! grep -qF -- "$2" "$tmp/$1.err"; then
		echo "FAIL $1: stderr lacks '$2':"; cat "$tmp/$1.err"
		fails=$((fails + 1))
	fi
}

# Golden outputs (the motion is 0.45 0.20 15°; see data/README.md).
golden refined "$data/room-ref.scan" "$data/room-cur.scan"
golden histogram --method histogram "$data/room-ref.scan" "$data/room-cur.scan"
golden json --json "$data/room-ref.scan" "$data/room-cur.scan"
golden estimate --estimate 0.4 -0.2 10 --k 6 "$data/room-ref.scan" "$data/room-cur.scan"
golden points "$data/room-ref.scan" "$gold/room-cur-points.txt"

# The user's locale changes neither the output nor what input is accepted.
if have_es; then
	check es 0 env LC_ALL=es_ES.UTF-8 "$tool" --estimate 0,4 -0,2 10 --k 6 \
		"$data/room-ref.scan" "$data/room-cur.scan" &&
		{ cmp -s "$tmp/es.out" "$gold/estimate.expected" ||
			{ echo "FAIL es: output differs under es_ES"; fails=$((fails + 1)); }; }
else
	skip_es 1
fi

# Unreadable input: exit 1, naming the file and line.
check missing 1 "$tool" "$tmp/nope.scan" "$data/room-cur.scan" && stderr_has missing "nope.scan"
printf '1 2\n3 4\n5 x\n' > "$tmp/bad.txt"
check malformed 1 "$tool" "$tmp/bad.txt" "$data/room-cur.scan" && stderr_has malformed "bad.txt:3: not a number"
{ echo "POLAR 361 -90 0.5 8.191"; head -n 2 "$data/room-cur.scan" | tail -n 1 | cut -d' ' -f2-; } > "$tmp/short.scan"
check wrong-n 1 "$tool" "$data/room-ref.scan" "$tmp/short.scan" && stderr_has wrong-n "short.scan:2: expected 361 readings, found 360"
printf 'POLAR 361 -90 0.5 8.191\n' > "$tmp/empty.scan"
check no-readings 1 "$tool" "$data/room-ref.scan" "$tmp/empty.scan" && stderr_has no-readings "no readings"

# Bad usage: exit 2.
check no-args 2 "$tool" && stderr_has no-args "expected two scan files"
check one-arg 2 "$tool" "$data/room-ref.scan"
check bad-method 2 "$tool" --method best "$data/room-ref.scan" "$data/room-cur.scan" && stderr_has bad-method "--method"
check bad-number 2 "$tool" --estimate 1 x 3 "$data/room-ref.scan" "$data/room-cur.scan" && stderr_has bad-number "not a number"
check short-estimate 2 "$tool" "$data/room-ref.scan" "$data/room-cur.scan" --estimate 1 2
check bad-window 2 "$tool" --window-deg 120 "$data/room-ref.scan" "$data/room-cur.scan" && stderr_has bad-window "rotation window"
check bad-k 2 "$tool" --k 0 "$data/room-ref.scan" "$data/room-cur.scan"
check help 0 "$tool" --help && grep -q -- "--method" "$tmp/help.out" ||
	{ echo "FAIL help: no --method in --help"; fails=$((fails + 1)); }

echo "lasmap-align: $((n - fails)) of $n checks passed"
[ "$fails" = 0 ]
