#!/bin/sh
# What a new user trips over (issue 15, items 12-21): inputs that must be
# refused rather than taken silently, option forms that agree between the
# tools, the interlaced LMS scans at every rate, the README's figures.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-ux-XXXXXX") || exit 99
emu_pid=""
cleanup() {
	[ -n "$emu_pid" ] && kill "$emu_pid" 2>/dev/null
	rm -rf "$tmp"
}
trap cleanup EXIT
. "$top/tests/cli-check.sh"
. "$top/tests/es-locale.sh"
LC_ALL=C
LANGUAGE=
export LC_ALL LANGUAGE
n=0 fails=0
align=$build/src/lasmap-align sim=$build/src/lasmap-sim map=$build/src/lasmap-map
export_=$build/src/lasmap-export pca=$build/src/lasmap-pca
emu=$build/drivers/sick/lms-emulator lms=$build/drivers/sick/lasmap-lms
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
err_has() { # name text
	grep -q -- "$2" "$tmp/$1.err" || { fail "$1: stderr lacks '$2':"; cat "$tmp/$1.err"; }
}
ref=$top/data/room-ref.scan cur=$top/data/room-cur.scan

# ---------------------------------------------------------- 12: refusals
check align-far 1 "$align" --estimate 100 0 0 "$ref" "$cur" && err_has align-far "score 0"
[ -s "$tmp/align-far.out" ] && fail "align-far: printed a pose"
check grid-tiny 2 "$sim" grid "$top/tests/data/sim/box.yaml" --step 1e-300 -o "$tmp/g.lss" &&
	err_has grid-tiny "10^"
check grid-empty 1 "$sim" grid "$top/tests/data/sim/box.yaml" --margin 5 -o "$tmp/g.lss" &&
	err_has grid-empty "0 scans"
[ -e "$tmp/g.lss" ] && fail "grid: a refused grid left a file"
check grid 0 "$sim" grid "$top/tests/data/sim/box.yaml" --step 1 --angle-step 90 \
	--beams 181 --noise 0 -o "$tmp/set.lss"
# Binary header: flags (offset 20) other than 1 (a world follows the
# scans) and reserved bytes (56-63) other than 0 are refused.
patch() { # in out offset byte
	cp "$1" "$2" && printf "$4" | dd of="$2" bs=1 seek="$3" conv=notrunc 2>/dev/null
}
patch "$tmp/set.lss" "$tmp/flags.lss" 20 '\002'
check flags 1 "$sim" convert "$tmp/flags.lss" "$tmp/flags.txt" && err_has flags "flags"
patch "$tmp/set.lss" "$tmp/reserved.lss" 60 '\377'
check reserved 1 "$sim" convert "$tmp/reserved.lss" "$tmp/reserved.txt" && err_has reserved "reserved"
# Text set: an extra pose line after the last scan's.
check to-text 0 "$sim" convert "$tmp/set.lss" "$tmp/set.txt"
{ cat "$tmp/set.txt"; echo "1 2 0"; } > "$tmp/extra.txt"
check extra-pose 1 "$sim" convert "$tmp/extra.txt" "$tmp/extra.lss" && err_has extra-pose "more pose lines"
{ cat "$tmp/set.txt"; echo "# a comment"; echo; } > "$tmp/comment.txt"
check trailing-comment 0 "$sim" convert "$tmp/comment.txt" "$tmp/comment.lss"
# gzip without its 8-byte trailer (CRC and length).
gzip -c "$tmp/set.txt" > "$tmp/set.txt.gz"
check gzip 0 "$sim" convert "$tmp/set.txt.gz" "$tmp/gz.lss"
size=$(wc -c < "$tmp/set.txt.gz")
head -c $((size - 8)) "$tmp/set.txt.gz" > "$tmp/cut.txt.gz"
check gzip-cut 1 "$sim" convert "$tmp/cut.txt.gz" "$tmp/cut.lss" && err_has gzip-cut "cut short"
# Emulator: NaN poses, as an option or a command; a set with a bad scan.
check emu-nan 2 "$emu" --pose nan,0,0 --duration 0.1 && err_has emu-nan "not a number"
check emu-nan3 2 "$emu" --pose 1 nan 0 --duration 0.1
{ sleep 0.3; echo "pose 1 nan 0"; echo "quit"; } > "$tmp/cmds"
check emu-nan-cmd 0 "$emu" --duration 10 < "$tmp/cmds" && err_has emu-nan-cmd "finite numbers"
patch "$tmp/set.lss" "$tmp/badscan.lss" $((64 + (24 + 4 * 181) * 3)) '\377\377\377\377\377\377\377\377'
check emu-replay-bad 1 "$emu" --replay "$tmp/badscan.lss" --duration 0.1 &&
	err_has emu-replay-bad "scan 4"

# ---------------------------------------------------------- 19: options
check pose-words 0 "$sim" scan "$top/tests/data/sim/box.yaml" --pose 1.5 2 30 --beams 181 --noise 0
check pose-commas 0 "$sim" scan "$top/tests/data/sim/box.yaml" --pose 1.5,2,30 --beams 181 --noise 0
cmp -s "$tmp/pose-words.out" "$tmp/pose-commas.out" || fail "sim: --pose X,Y,DEG differs from X Y DEG"
check pose-bad 2 "$sim" scan "$top/tests/data/sim/box.yaml" --pose 1,2,x
check estimate-commas 0 "$align" --estimate 0.4,-0.2,10 "$ref" "$cur"
check estimate-words 0 "$align" --estimate 0.4 -0.2 10 "$ref" "$cur"
cmp -s "$tmp/estimate-words.out" "$tmp/estimate-commas.out" || fail "align: --estimate forms differ"
{ sleep 0.3; echo "stats"; echo "quit"; } > "$tmp/stats"
check emu-units 0 "$emu" --units mm --pose 1 0.5 30 --duration 10 < "$tmp/stats" &&
	{ grep -q ' unit mm ' "$tmp/emu-units.out" || fail "emu-units: not mm"; }
check emu-unit-alias 0 "$emu" --unit mm --pose 1,0.5,30 --duration 10 < "$tmp/stats"
"$emu" --help | grep -q -- '--units=UNIT' || fail "emulator --help does not name --units"
"$emu" --help | grep -q -- '--unit=' && fail "emulator --help names the hidden --unit"
check map-png 2 "$map" -q "$top/data/room-loop.log" -o "$tmp/t.traj" --map "$tmp/m.png" &&
	err_has map-png "PGM"
[ -e "$tmp/t.traj" ] && fail "map-png: wrote the trajectory"
check export-png 2 "$export_" "$top/tests/data/export/room.lmap" --pgm "$tmp/m.PNG"
check map-eps-only 0 "$map" -q "$top/data/room-loop.log" -o "$tmp/t.traj" --eps "$tmp/m.eps"
head -c 11 "$tmp/m.eps" 2>/dev/null | grep -q '^%!PS-Adobe' || fail "map-eps-only: no EPS written"
check map-yaml-alone 2 "$map" -q "$top/data/room-loop.log" -o "$tmp/t.traj" --yaml "$tmp/m.yaml" \
	--map-format ros

# ---------------------------------------------------------- 18: figures
# The README quotes docs/BENCHMARKS.md: the Intel figures and the office
# grid's size must be what BENCHMARKS.md says.
readme=$(tr '\n' ' ' < "$top/README.md")
n=$((n + 1))
intel=$(echo "$readme" | sed -n 's/.*`docs\/BENCHMARKS.md` (\([0-9.]*\) m and \([0-9.]*\)° with odometry.*/\1 \2/p')
set -- $intel
if [ $# != 2 ]; then
	fail "README: no '(X m and Y° with odometry' after docs/BENCHMARKS.md"
else
	grep -q "lasmap-map, defaults | odometry | \*\*$1 m\*\*.*\*\*$2°\*\*" "$top/docs/BENCHMARKS.md" ||
		fail "README quotes $1 m and $2° but BENCHMARKS.md's defaults row says otherwise"
fi
n=$((n + 1))
grid=$(sed -n 's/.*lasmap-sim grid data\/office.yaml -o grid.lss *# \([0-9,]*\) scans.*/\1/p' "$top/README.md")
[ -n "$grid" ] && grep -q "office grid: $grid scans" "$top/docs/BENCHMARKS.md" ||
	fail "README's office grid ($grid scans) is not BENCHMARKS.md's 'office grid: N scans'"

# ---------------------------------------------------------- 20: progress, languages
check convert-progress 0 "$sim" --progress convert "$tmp/set.lss" "$tmp/p.txt" &&
	err_has convert-progress "converting"
check convert-quiet 0 "$sim" convert "$tmp/set.lss" "$tmp/q.txt"
[ -s "$tmp/convert-quiet.err" ] && fail "convert: a progress bar on a file"
mkdir -p "$tmp/locale/es/LC_MESSAGES"
domain=$(sed -n 's/^#define GETTEXT_PACKAGE "\(.*\)"$/\1/p' "$build/config.h")
if [ -n "$domain" ] && msgfmt -o "$tmp/locale/es/LC_MESSAGES/$domain.mo" "$top/po/es.po" 2>/dev/null &&
	grep -q '^#define ENABLE_NLS 1' "$build/config.h" && have_es; then
	es() { env LASMAP_LOCALEDIR="$tmp/locale" LANGUAGE=es LC_ALL=es_ES.UTF-8 "$@"; }
	check export-es 0 es "$export_" "$top/tests/data/export/room.lmap"
	grep -E '\(-?[0-9]+,[0-9]+, ' "$tmp/export-es.out" && fail "export-es: a comma pair of comma decimals"
	grep -q 'desde (-\?[0-9]*,[0-9]*; ' "$tmp/export-es.out" || { fail "export-es: no '(x; y)' pair"; cat "$tmp/export-es.out"; }
	check eval-es 0 es "$build/src/lasmap-eval" "$top/tests/data/map/odometry.traj" \
		"$top/data/room-loop.relations"
	grep -q 'error de traslación' "$tmp/eval-es.out" || { fail "eval-es: not in Spanish"; cat "$tmp/eval-es.out"; }
else
	skip_es 2
fi

# ---------------------------------------------------------- 15, 16: the tree
n=$((n + 1))
[ -e "$top/0" ] && fail "a stray file named 0 at the top of the tree"
if [ -f "$top/.gitignore" ] && command -v git >/dev/null &&
	git -C "$top" rev-parse --git-dir >/dev/null 2>&1; then
	n=$((n + 1))
	git -C "$top" check-ignore -q _build/Makefile && git -C "$top" check-ignore -q _build-sanitizers/Makefile ||
		fail ".gitignore does not ignore _build/ and _build-sanitizers/"
fi
# A Check suite without the Spanish locale: passes, and says it skipped.
if [ -x "$build/tests/check_io" ]; then
	mkdir -p "$tmp/noloc"
	check noloc 0 env LOCPATH="$tmp/noloc" "$build/tests/check_io" &&
		{ grep -q 'check_io: skipped 1 check: the es_ES.UTF-8 locale is not installed' "$tmp/noloc.out" ||
		  { fail "noloc: no skip note"; cat "$tmp/noloc.out"; }; }
fi

# ---------------------------------------------------------- 14: interlaced
# The emulator at 9600 like a scanner at power-on; the driver switches.
"$emu" --link "$tmp/lms" --duration 120 < /dev/null > "$tmp/emu.out" 2>&1 &
emu_pid=$!
i=0
while [ ! -e "$tmp/lms" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
for baud in 9600 19200 38400; do
	check "il-$baud" 1 "$lms" -b $baud -i -n 1 -t 3000 "$tmp/lms" &&
		err_has "il-$baud" "need 500000 baud"
	check "plain-$baud" 0 "$lms" -b $baud -n 1 -t 5000 "$tmp/lms"
	[ "$(grep -c . "$tmp/plain-$baud.out")" -ge 1 ] || fail "plain-$baud: no scan"
done
check il-500000 0 "$lms" -b 500000 -i -n 3 -t 3000 "$tmp/lms"
check il-1deg 0 "$lms" -b 38400 -r 1 -i -n 1 -t 3000 "$tmp/lms"
kill "$emu_pid" 2>/dev/null
wait "$emu_pid" 2>/dev/null
emu_pid=""

echo "ux-cli: $((n - fails)) of $n checks passed"
[ "$fails" = 0 ]
