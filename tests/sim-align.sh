#!/bin/sh
# Acceptance of issue 4 with the alignment issue: two scans simulated in
# the demo world from known poses, aligned by lasmap-align, give back the
# known relative pose (CUR in REF's frame).
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
sim=$build/src/lasmap-sim
align=$build/src/lasmap-align
world=$top/data/office.yaml
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-sim-align-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
[ -x "$align" ] || { echo "sim-align: $align not built"; exit 99; }
passes=0
fails=0

# case NAME X1 Y1 DEG1 X2 Y2 DEG2 [lasmap-sim options]: REF at pose 1, CUR
# at pose 2 (world frame, noisy LMS scans with their own seeds).
case_() {
	name=$1 x1=$2 y1=$3 t1=$4 x2=$5 y2=$6 t2=$7
	shift 7
	"$sim" scan "$world" --pose "$x1" "$y1" "$t1" --seed 11 "$@" -o "$tmp/ref.scan" &&
	"$sim" scan "$world" --pose "$x2" "$y2" "$t2" --seed 12 "$@" -o "$tmp/cur.scan" || {
		echo "FAIL $name: lasmap-sim"; fails=$((fails + 1)); return; }
	got=$("$align" "$tmp/ref.scan" "$tmp/cur.scan") || {
		echo "FAIL $name: lasmap-align"; fails=$((fails + 1)); return; }
	if echo "$got" | awk -v x1="$x1" -v y1="$y1" -v t1="$t1" -v x2="$x2" \
		-v y2="$y2" -v t2="$t2" -v name="$name" '
		{
			pi = atan2(0, -1); a = t1 * pi / 180
			dx = cos(a) * (x2 - x1) + sin(a) * (y2 - y1)
			dy = -sin(a) * (x2 - x1) + cos(a) * (y2 - y1)
			dt = t2 - t1; while (dt > 180) dt -= 360; while (dt <= -180) dt += 360
			e = sqrt(($1 - dx) ^ 2 + ($2 - dy) ^ 2); et = $3 - dt
			if (et < 0) et = -et
			printf "%s: expected %.4f %.4f %.3f, lasmap-align %s %s %s (error %.4f m, %.3f deg)\n",
				name, dx, dy, dt, $1, $2, $3, e, et
			exit !(e < 0.03 && et < 0.5)
		}'; then
		passes=$((passes + 1))
	else
		echo "FAIL $name"; fails=$((fails + 1))
	fi
}

case_ "room A, 361 beams" 3 4 90 3.2 4.4 105
case_ "corridor" 12 7 0 12.5 7.1 -10
case_ "room C, turning right" 15.5 1.3 180 15.2 1.6 160
case_ "room E, 181 beams" 6 9 45 6.3536 9.0707 75 --beams 181

echo "sim-align: $passes passed, $fails failed"
[ "$fails" = 0 ]
