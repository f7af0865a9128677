#!/bin/sh
# lasmap-sim against golden output, round trips and usage errors.
set -u
top=${top_srcdir:?}
sim=${top_builddir:?}/src/lasmap-sim
data=$top/tests/data/sim
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-sim-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
fails=0
passes=0

ok() { passes=$((passes + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
. "${top_srcdir:?}/tests/es-locale.sh"

# expect_status CODE WHAT CMD...: the command exits with CODE.
expect_status() {
	want=$1; what=$2; shift 2
	"$@" >"$tmp/out" 2>"$tmp/err"
	got=$?
	if [ "$got" = "$want" ]; then ok; else bad "$what: exit $got, expected $want"; cat "$tmp/err"; fi
}

# One scan, exact readings: the golden file was checked by hand (beam 0
# sees the wall 1.75 m to the right, beam 90 the pillar 2.25 m ahead
# along its lower edge, beam 89 the far wall at 4.25 / cos 1 deg).
expect_status 0 "scan" "$sim" scan "$data/box.yaml" --pose 1.5 2 0 --beams 181 --noise 0
cmp -s "$tmp/out" "$data/box-scan.expected" && ok || bad "scan differs from box-scan.expected"
# The same with user input in a ',' locale: files stay in '.'.
if have_es; then
	LC_ALL=es_ES.UTF-8 "$sim" scan "$data/box.yaml" --pose 1,5 2,0 0 --beams 181 --noise 0 >"$tmp/es" 2>&1
	cmp -s "$tmp/es" "$data/box-scan.expected" && ok || bad "scan under es_ES differs"
else
	skip_es 1
fi
# To a file.
expect_status 0 "scan -o" "$sim" scan "$data/box.yaml" --pose 1.5 2 0 --beams 181 --noise 0 -o "$tmp/one.scan"
cmp -s "$tmp/one.scan" "$data/box-scan.expected" && ok || bad "scan -o differs"

# A small grid: 1 m spacing, four headings, exact readings. (1, 3) is on
# the unknown patch and (4, 2) inside the pillar: both skipped.
expect_status 0 "grid" "$sim" grid "$data/box.yaml" -o "$tmp/set.txt" --step 1 \
	--angle-step 90 --beams 181 --noise 0 --fill-gaps off
sed "s|$tmp/||" "$tmp/out" >"$tmp/summary"
echo "13 positions x 4 headings = 52 scans of 181 rays written to set.txt" >"$tmp/want"
cmp -s "$tmp/summary" "$tmp/want" && ok || { bad "grid summary"; cat "$tmp/summary"; }
cmp -s "$tmp/set.txt" "$data/box-grid.expected" && ok || bad "grid set differs from box-grid.expected"
# With its gaps filled (the default), one position more: the free strip
# left of the unknown patch, more than a step from every lattice point,
# at its first cell centre clear by the margin (0.625, 3.125); the
# lattice's scans come first, unchanged.
expect_status 0 "grid, gaps filled" "$sim" grid "$data/box.yaml" -o "$tmp/filled.txt" --step 1 \
	--angle-step 90 --beams 181 --noise 0
sed "s|$tmp/||" "$tmp/out" >"$tmp/summary"
echo "14 positions x 4 headings = 56 scans of 181 rays written to filled.txt" >"$tmp/want"
cmp -s "$tmp/summary" "$tmp/want" && ok || { bad "filled grid summary"; cat "$tmp/summary"; }
[ "$(sed '1,/^poses/d' "$tmp/filled.txt" | awk '{ print $1, $2 }' | uniq | tail -1)" = "0.625 3.125" ] &&
	ok || bad "the filled grid's last position is not (0.625, 3.125)"
expect_status 2 "--fill-gaps maybe" "$sim" grid "$data/box.yaml" -o "$tmp/x.txt" --fill-gaps maybe
# Text -> binary -> text gives the same bytes; the binary default by name.
expect_status 0 "convert to binary" "$sim" convert "$tmp/set.txt" "$tmp/set.lss"
expect_status 0 "convert back" "$sim" convert "$tmp/set.lss" "$tmp/back.txt"
cmp -s "$tmp/set.txt" "$tmp/back.txt" && ok || bad "text -> binary -> text differs"
expect_status 0 "grid binary" "$sim" grid "$data/box.yaml" -o "$tmp/direct.lss" --step 1 \
	--angle-step 90 --beams 181 --noise 0 --fill-gaps off
cmp -s "$tmp/set.lss" "$tmp/direct.lss" && ok || bad "converted and direct binary sets differ"
[ "$(head -c 8 "$tmp/direct.lss")" = LMSCNSET ] && ok || bad "binary set has no magic"

# The set carries the world it was simulated in (the cells, in the
# golden file above): lasmap-pca build records it without --world, and
# the set still works once moved away from the world's files.
pca=$top_builddir/src/lasmap-pca
mkdir "$tmp/w" "$tmp/moved"
cp "$data/box.yaml" "$data/box.pgm" "$tmp/w/"
"$sim" grid "$tmp/w/box.yaml" -o "$tmp/moved/wgrid.lss" --step 0.5 --angle-step 30 --beams 181 \
	--noise 0 >/dev/null || bad "grid for the world test"
"$sim" scan "$tmp/w/box.yaml" --pose 2.1 1.4 40 --beams 181 --noise 0 -o "$tmp/q.scan" ||
	bad "scan for the world test"
rm -r "$tmp/w"
expect_status 0 "build with the set's world" "$pca" build "$tmp/moved/wgrid.lss" -o "$tmp/w.pca" --eigens 8
grep -q "^world: *$tmp/moved/wgrid.lss (grid checksum" "$tmp/out" && ok ||
	{ bad "build did not record the set's world"; cat "$tmp/out"; }
expect_status 0 "localize with the set's world" "$pca" localize "$tmp/w.pca" "$tmp/q.scan"
awk '{ exit !($1 > 2.0 && $1 < 2.2 && $2 > 1.3 && $2 < 1.5 && $3 > 35 && $3 < 45) }' "$tmp/out" &&
	ok || { bad "localize with the set's world: $(cat "$tmp/out")"; }
# --world overrides it; a text copy carries it too.
expect_status 0 "build --world" "$pca" build -q "$tmp/moved/wgrid.lss" -o "$tmp/w2.pca" --eigens 8 \
	--world "$data/box.yaml"
expect_status 0 "info --world" "$pca" info "$tmp/w2.pca"
grep -q "^world: .*/box.yaml" "$tmp/out" && ok || bad "--world did not override the set's world"
expect_status 0 "convert with the world" "$sim" convert "$tmp/moved/wgrid.lss" "$tmp/wgrid.txt"
grep -q "^world 24 16 0.25 0 0 0$" "$tmp/wgrid.txt" && ok || bad "the text copy lost the world"
# A set without a world and no --world: nothing recorded, and the
# verified localization says what it needs.
awk '/^world / { skip = $3; next } skip > 0 { skip--; next } { print }' "$tmp/wgrid.txt" \
	> "$tmp/bare.txt"
expect_status 0 "build without any world" "$pca" build "$tmp/bare.txt" -o "$tmp/bare.pca" --eigens 8
grep -q "world: *none recorded" "$tmp/out" && ok || { bad "a world was recorded"; cat "$tmp/out"; }
expect_status 1 "localize without any world" "$pca" localize "$tmp/bare.pca" "$tmp/q.scan"
grep -q "needs the world map" "$tmp/err" && ok || { bad "no-world message"; cat "$tmp/err"; }

# Noise: reproducible whatever the threads, changed by the seed.
"$sim" grid "$data/box.yaml" -o "$tmp/n1.lss" --step 1 --angle-step 30 --threads 1 >/dev/null &&
"$sim" grid "$data/box.yaml" -o "$tmp/n2.lss" --step 1 --angle-step 30 --threads 3 >/dev/null &&
"$sim" grid "$data/box.yaml" -o "$tmp/n3.lss" --step 1 --angle-step 30 --seed 9 >/dev/null || bad "noisy grids"
cmp -s "$tmp/n1.lss" "$tmp/n2.lss" && ok || bad "1 and 3 threads differ"
cmp -s "$tmp/n1.lss" "$tmp/n3.lss" && bad "the seed changes nothing" || ok
cmp -s "$tmp/n1.lss" "$tmp/direct.lss" && bad "noise changes nothing" || ok

# Usage errors exit 2, unreadable input 1.
expect_status 2 "no command" "$sim"
expect_status 2 "unknown command" "$sim" fly "$data/box.yaml"
expect_status 2 "scan without pose" "$sim" scan "$data/box.yaml"
expect_status 2 "pose with two values" "$sim" scan "$data/box.yaml" --pose 1
expect_status 2 "bad beams" "$sim" scan "$data/box.yaml" --pose 1 1 0 --beams 180
expect_status 2 "bad fov" "$sim" scan "$data/box.yaml" --pose 1 1 0 --fov 90
expect_status 2 "range beyond mm mode" "$sim" scan "$data/box.yaml" --pose 1 1 0 --max-range 20
expect_status 0 "range in cm mode" "$sim" scan "$data/box.yaml" --pose 1 1 0 --max-range 20 --units cm
expect_status 2 "grid without -o" "$sim" grid "$data/box.yaml"
expect_status 2 "angle step not dividing 360" "$sim" grid "$data/box.yaml" -o "$tmp/x.lss" --angle-step 7
expect_status 2 "negative step" "$sim" grid "$data/box.yaml" -o "$tmp/x.lss" --step -1
expect_status 1 "missing world" "$sim" scan "$tmp/nowhere.yaml" --pose 1 1 0
grep -q "cannot load the world" "$tmp/err" && ok || bad "missing world message"
expect_status 1 "not a scan set" "$sim" convert "$data/box.yaml" "$tmp/y.lss"
[ ! -e "$tmp/y.lss" ] && ok || bad "a failed convert left a file"
expect_status 0 "help" "$sim" --help
grep -q -- "--angle-step" "$tmp/out" && ok || bad "help lacks --angle-step"

echo "sim-cli: $passes passed, $fails failed"
[ "$fails" = 0 ]
