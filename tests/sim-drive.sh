#!/bin/sh
# lasmap-sim drive: a log that lasmap-map can map, its ground truth, its
# determinism and locale independence, and its errors.
set -u
sim="${top_builddir:?}/src/lasmap-sim"
map="$top_builddir/src/lasmap-map"
eval="$top_builddir/src/lasmap-eval"
world="${top_srcdir:?}/data/office.yaml"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-drive-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
fails=0 n=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
. "${top_srcdir:?}/tests/es-locale.sh"
run() { name=$1 want=$2; shift 2; n=$((n + 1))
	"$@" >"$tmp/$name.out" 2>"$tmp/$name.err"; got=$?
	[ "$got" = "$want" ] || { fail "$name: exit $got, expected $want"; cat "$tmp/$name.err"; return 1; }; }

run drive 0 "$sim" drive "$world" -o "$tmp/d.log" --relations "$tmp/d.rel" \
	--truth "$tmp/d.truth" --steps 150 --beams 181 --seed 5
[ "$(grep -c '^FLASER 181 ' "$tmp/d.log")" = 150 ] || fail "drive: expected 150 FLASER lines of 181 rays"
[ "$(grep -c '^ODOM ' "$tmp/d.log")" = 150 ] || fail "drive: expected 150 ODOM lines"
[ "$(wc -l < "$tmp/d.truth")" = 150 ] || fail "drive: expected 150 true poses"
# The truth scores zero against its own relations; the odometry does not.
"$eval" --json "$tmp/d.truth" "$tmp/d.rel" | grep -q '"trans_mean_m": 0.0000,' ||
	fail "drive: the truth does not match its relations"
grep '^ODOM' "$tmp/d.log" | awk '{ print $8, $2, $3, $4 }' > "$tmp/odo.traj"
odo=$("$eval" "$tmp/odo.traj" "$tmp/d.rel" | awk '/translational/ { print $3 }')
awk -v t="$odo" 'BEGIN { exit !(t > 0.05) }' || fail "drive: the odometry is too good ($odo m)"
# lasmap-map maps it.
run map 0 "$map" -q "$tmp/d.log" -o "$tmp/m.traj"
acc=$("$eval" "$tmp/m.traj" "$tmp/d.rel" | awk '/translational/ { t = $3 } /rotational/ { r = $3 } END { print t, r }')
echo "  mapped: $acc (m, deg); odometry alone $odo m"
echo "$acc" | awk '{ exit !($1 <= 0.03 && $2 <= 0.3) }' || fail "map: $acc is not within 3 cm and 0.3 deg"
# The same seed gives the same log, whatever the locale.
if have_es; then
	run es 0 env LC_ALL=es_ES.UTF-8 "$sim" drive "$world" -o "$tmp/e.log" --steps 150 \
		--beams 181 --seed 5
	cmp -s "$tmp/d.log" "$tmp/e.log" || fail "es: the log differs under es_ES or between runs"
else
	skip_es 1
fi
run seed 0 "$sim" drive "$world" -o "$tmp/s.log" --steps 150 --beams 181 --seed 6
cmp -s "$tmp/d.log" "$tmp/s.log" && fail "seed: another seed gave the same drive"
# Errors.
run no-output 2 "$sim" drive "$world"
run fov 2 "$sim" drive "$world" -o "$tmp/x.log" --fov 100 --beams 201
run odo 2 "$sim" drive "$world" -o "$tmp/x.log" --odometry-error 1 0 -1 0
run steps 2 "$sim" drive "$world" -o "$tmp/x.log" --steps 1
run no-world 1 "$sim" drive "$tmp/none.yaml" -o "$tmp/x.log"
[ ! -e "$tmp/x.log" ] || fail "errors: a log was written"
echo "lasmap-sim drive: $((n - fails)) of $n checks passed"
[ "$fails" = 0 ]
