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

# A log in a file is read twice (no copy of every scan held); one from a
# pipe is held: the same trajectory, with a laser that writes "no echo"
# as a reading (6 m here, the largest reading of most scans) too.
awk '$1 == "FLASER" { for (i = 3; i < 3 + $2; i++) if ($i + 0 >= 3.5) $i = "6.0" } { print }' \
	"$data/room-loop.log" > "$tmp/ceiling.log"
for log in room-loop ceiling; do
	f="$data/$log.log"; [ "$log" = ceiling ] && f="$tmp/ceiling.log"
	run "file-$log" 0 "$map" -q "$f" -o "$tmp/file-$log.traj" &&
		cat "$f" | run "pipe-$log" 0 "$map" -q /dev/stdin -o "$tmp/pipe-$log.traj" &&
		{ cmp -s "$tmp/file-$log.traj" "$tmp/pipe-$log.traj" ||
			fail "$log: read from a pipe, another trajectory"; }
done
cmp -s "$tmp/file-ceiling.traj" "$tmp/file-room-loop.traj" && fail "ceiling: the cut rays changed nothing"
# A file is surveyed in two halves on two threads and read on a thread
# ahead of the mapper: the same trajectory when every scan is in the
# second half (the laser kind chosen is the log's first), from gzip (read
# whole), and a bad line late in the log named with its line.
{ i=0; while [ $i -lt 3000 ]; do echo "# padding line $i, more than the scans' bytes"; i=$((i + 1)); done
  cat "$data/room-loop.log"; } > "$tmp/late.log"
run late 0 "$map" -q "$tmp/late.log" -o "$tmp/late.traj" &&
	{ cmp -s "$tmp/late.traj" "$tmp/file-room-loop.traj" || fail "late: another trajectory"; }
gzip -c "$data/room-loop.log" > "$tmp/room.log.gz"
run gzip 0 "$map" -q "$tmp/room.log.gz" -o "$tmp/gzip.traj" &&
	{ cmp -s "$tmp/gzip.traj" "$tmp/file-room-loop.traj" || fail "gzip: another trajectory"; }
{ cat "$data/room-loop.log"; printf 'FLASER 3 1 1 x 0 0 0 0 0 0 0 h 0\n'; } > "$tmp/bad-late.log"
run bad-late 1 "$map" -q "$tmp/bad-late.log" -o "$tmp/x.traj" &&
	stderr_has bad-late "bad-late.log:$(wc -l < "$tmp/bad-late.log"): FLASER"
run no-rear 1 "$map" -q --laser rear "$data/room-loop.log" -o "$tmp/x.traj" &&
	stderr_has no-rear "no laser scans"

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

# --poses: the map drawn from a trajectory, no alignment. The mapper's
# own trajectory gives back the mapper's map, but for the pixels the
# file's rounding to the micrometre moves (1 of 539,004 here).
run poses-own 0 "$map" -q "$data/room-loop.log" --poses "$tmp/refined.traj" \
	-o "$tmp/poses-own.traj" --map "$tmp/poses-own.pgm" --save-map "$tmp/poses-own.lmap"
run poses-ref 0 "$map" -q "$data/room-loop.log" -o "$tmp/poses-ref.traj" --map "$tmp/poses-ref.pgm"
[ "$(wc -c < "$tmp/poses-own.pgm")" = "$(wc -c < "$tmp/poses-ref.pgm")" ] &&
	[ "$(cmp -l "$tmp/poses-own.pgm" "$tmp/poses-ref.pgm" | wc -l)" -le 10 ] ||
	fail "poses-own: map differs from the mapper's"
cmp -s "$tmp/poses-own.traj" "$tmp/refined.traj" || fail "poses-own: trajectory not kept"
[ "$(grep -c '^POSE' "$tmp/poses-own.lmap")" = 40 ] || fail "poses-own: expected 40 scans in the map"
# A trajectory with gaps (tests/data/map/README.md): one scan interpolated,
# nine left out and named; the poses used are the golden trajectory.
run poses-gap 0 "$map" "$data/room-loop.log" --poses "$fix/gap-poses.traj" \
	-o "$tmp/poses-gap.traj" --save-map "$tmp/poses-gap.lmap" &&
	{ cmp -s "$tmp/poses-gap.traj" "$fix/gap-poses.expected" || fail "poses-gap: trajectory differs"; }
stderr_has poses-gap "40 scans, 31 at their pose"
stderr_has poses-gap "(1 interpolated), 9 left out (no pose)"
stderr_has poses-gap "9 (2.000000 s), 10 (2.250000 s), 34 (8.250000 s)"
[ "$(grep -c '^POSE' "$tmp/poses-gap.lmap")" = 31 ] || fail "poses-gap: expected 31 scans in the map"
run poses-nogap 0 "$map" -q "$data/room-loop.log" --poses "$fix/gap-poses.traj" --max-gap 0 \
	-o "$tmp/poses-nogap.traj"
[ "$(wc -l < "$tmp/poses-nogap.traj")" = 30 ] || fail "poses-nogap: expected 30 poses"
# Bad poses: nothing written.
printf 'garbage\n' > "$tmp/p-garbage.traj"
printf '0 0 0 0\n0.25 nan 0 0\n' > "$tmp/p-nan.traj"
printf '0 0 0 0\n0.5 1 0 0\n0.25 2 0 0\n' > "$tmp/p-order.traj"
: > "$tmp/p-empty.traj"
printf '100 0 0 0\n' > "$tmp/p-far.traj"
run poses-garbage 1 "$map" -q "$data/room-loop.log" --poses "$tmp/p-garbage.traj" --save-map "$tmp/p.lmap" &&
	stderr_has poses-garbage 'p-garbage.traj:1: not a number'
run poses-nan 1 "$map" -q "$data/room-loop.log" --poses "$tmp/p-nan.traj" --save-map "$tmp/p.lmap" &&
	stderr_has poses-nan 'p-nan.traj:2: numbers must be finite'
run poses-order 1 "$map" -q "$data/room-loop.log" --poses "$tmp/p-order.traj" --save-map "$tmp/p.lmap" &&
	stderr_has poses-order 'pose 3: time 0.250000 is not after'
run poses-empty 1 "$map" -q "$data/room-loop.log" --poses "$tmp/p-empty.traj" --save-map "$tmp/p.lmap" &&
	stderr_has poses-empty 'no pose'
run poses-far 1 "$map" -q "$data/room-loop.log" --poses "$tmp/p-far.traj" --save-map "$tmp/p.lmap" &&
	stderr_has poses-far 'the poses from 100.000000'
[ ! -e "$tmp/p.lmap" ] || fail "poses errors: a map was written"
run poses-noout 2 "$map" "$data/room-loop.log" --poses "$fix/gap-poses.traj" &&
	stderr_has poses-noout "--poses needs an output"
run poses-badgap 2 "$map" "$data/room-loop.log" --poses "$fix/gap-poses.traj" -o "$tmp/x.traj" --max-gap -1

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
