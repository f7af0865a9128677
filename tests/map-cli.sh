#!/bin/sh
# lasmap-map and lasmap-eval: accuracy on a simulated loop, exports,
# locale independence, golden output, and errors.
set -u
map="${top_builddir:?}/src/lasmap-map"
eval="$top_builddir/src/lasmap-eval"
fix="${top_srcdir:?}/tests/data/map"
data="$top_srcdir/data"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-map-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
fails=0 n=0

fail() { echo "FAIL $*"; fails=$((fails + 1)); }
. "${top_srcdir:?}/tests/es-locale.sh"

run() { # name expected-status command...
	name=$1 want=$2; shift 2
	n=$((n + 1))
	"$@" >"$tmp/$name.out" 2>"$tmp/$name.err"
	got=$?
	[ "$got" = "$want" ] || { fail "$name: exit $got, expected $want"; cat "$tmp/$name.err"; return 1; }
}

stderr_has() { grep -qF -- "$2" "$tmp/$1.err" || { fail "$1: stderr lacks '$2'"; cat "$tmp/$1.err"; }; }

# accuracy NAME MAX_M MAX_DEG: the relation errors of $tmp/NAME.traj.
accuracy() {
	"$eval" --json "$tmp/$1.traj" "$data/room-loop.relations" > "$tmp/$1.json" ||
		{ fail "$1: lasmap-eval failed"; return; }
	awk -v m="$2" -v d="$3" -v name="$1" '{
		match($0, /"trans_mean_m": [0-9.]+/); t = substr($0, RSTART + 16, RLENGTH - 16) + 0
		match($0, /"rot_mean_deg": [0-9.]+/); r = substr($0, RSTART + 16, RLENGTH - 16) + 0
		printf "  %-18s %.4f m %.3f deg\n", name, t, r
		exit !(t <= m && r <= d) }' "$tmp/$1.json" ||
		fail "$1: less accurate than $2 m / $3 deg"
}

# The odometry alone is 8 cm and 3.3° off on this loop.
run refined 0 "$map" -q "$data/room-loop.log" -o "$tmp/refined.traj" && accuracy refined 0.01 0.2
run zero 0 "$map" -q --estimate zero "$data/room-loop.log" -o "$tmp/zero.traj" && accuracy zero 0.02 0.3
run histogram 0 "$map" -q --method histogram "$data/room-loop.log" -o "$tmp/histogram.traj" &&
	accuracy histogram 0.03 0.5
run mapmode 0 "$map" -q --mode map "$data/room-loop.log" -o "$tmp/mapmode.traj" && accuracy mapmode 0.02 0.3
run noloops 0 "$map" -q --loop-closure off "$data/room-loop.log" -o "$tmp/noloops.traj" &&
	accuracy noloops 0.02 0.3
[ "$(wc -l < "$tmp/refined.traj")" = 40 ] || fail "refined: expected 40 poses"

# The summary says what happened.
run summary 0 "$map" "$data/room-loop.log" -o "$tmp/summary.traj"
stderr_has summary "40 scans"
stderr_has summary "loop closures"

# Exports: Stage PGM, ROS PGM + YAML, the map file.
run ros 0 "$map" -q "$data/room-loop.log" -o "$tmp/ros.traj" --map "$tmp/ros.pgm" \
	--map-format ros --save-map "$tmp/room.lmap"
[ "$(head -c 2 "$tmp/ros.pgm")" = P5 ] || fail "ros: not a binary PGM"
grep -q '^resolution: 0.05' "$tmp/ros.yaml" || fail "ros: YAML resolution"
grep -q '^image: ros.pgm' "$tmp/ros.yaml" || fail "ros: YAML image"
[ -s "$tmp/room.lmap" ] || fail "ros: no map file"
run stage 0 "$map" -q "$data/room-loop.log" -o "$tmp/stage.traj" --map "$tmp/stage.pgm" --eps "$tmp/stage.eps"
[ "$(head -c 2 "$tmp/stage.pgm")" = P5 ] && [ -s "$tmp/stage.eps" ] || fail "stage: no PGM or EPS"

# Files do not depend on the user's locale.
if have_es; then
	run es 0 env LC_ALL=es_ES.UTF-8 "$map" -q "$data/room-loop.log" -o "$tmp/es.traj" \
		--map "$tmp/es.pgm" --map-format ros --resolution 0,05
	cmp -s "$tmp/es.traj" "$tmp/ros.traj" || fail "es: trajectory differs under es_ES"
	cmp -s "$tmp/es.yaml" "$tmp/ros.yaml" 2>/dev/null ||
		{ sed 's/es.pgm/ros.pgm/' "$tmp/es.yaml" | cmp -s - "$tmp/ros.yaml" ||
			fail "es: YAML differs under es_ES"; }
else
	skip_es 1
fi

# lasmap-eval golden output.
run eval-text 0 "$eval" "$fix/odometry.traj" "$data/room-loop.relations" &&
	{ cmp -s "$tmp/eval-text.out" "$fix/eval-text.expected" || fail "eval-text: output differs"; }
run eval-json 0 "$eval" --json "$fix/odometry.traj" "$data/room-loop.relations" &&
	{ cmp -s "$tmp/eval-json.out" "$fix/eval-json.expected" || fail "eval-json: output differs"; }

# Errors.
run missing 1 "$map" "$tmp/none.log" -o "$tmp/x.traj" && stderr_has missing "none.log"
printf 'ODOM 0 0 0 0 0 0 0 h 0\nFLASER 3 1 1 x 0 0 0 0 0 0 0 h 0\n' > "$tmp/bad.log"
run malformed 1 "$map" "$tmp/bad.log" -o "$tmp/x.traj" && stderr_has malformed "bad.log:2:"
printf 'ODOM 0 0 0 0 0 0 0 h 0\n' > "$tmp/nolaser.log"
run nolaser 1 "$map" "$tmp/nolaser.log" -o "$tmp/x.traj" && stderr_has nolaser "no laser scans"
[ ! -e "$tmp/x.traj" ] || fail "errors: a trajectory was written"
run unwritable 1 "$map" -q "$data/room-loop.log" -o "$tmp/no/such/dir.traj"
run no-output 2 "$map" "$data/room-loop.log" && stderr_has no-output "-o TRAJECTORY"
run bad-mode 2 "$map" "$data/room-loop.log" -o "$tmp/x.traj" --mode best
run bad-yaml 2 "$map" "$data/room-loop.log" -o "$tmp/x.traj" --map "$tmp/x.pgm" --yaml "$tmp/x.yaml"
run bad-score 2 "$map" "$data/room-loop.log" -o "$tmp/x.traj" --min-score 2
run help 0 "$map" --help && grep -q -- "--loop-closure" "$tmp/help.out" || fail "help: no --loop-closure"
printf '0 0 0 0\n0.25 1 x 0\n' > "$tmp/bad.traj"
run eval-bad 1 "$eval" "$tmp/bad.traj" "$data/room-loop.relations" && stderr_has eval-bad "bad.traj:2: not a number"
printf '100 0 0 0\n' > "$tmp/far.traj"
run eval-nomatch 1 "$eval" "$tmp/far.traj" "$data/room-loop.relations" && stderr_has eval-nomatch "no relation matches"
run eval-usage 2 "$eval" "$fix/odometry.traj"

echo "lasmap-map/lasmap-eval: $((n - fails)) of $n checks passed"
[ "$fails" = 0 ]
