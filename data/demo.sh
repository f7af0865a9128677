#!/bin/sh
# The LasMap demo: align two example scans, then simulate a robot's run
# through an office floor, map it from its CARMEN log, export the map and
# measure the trajectory's accuracy.
# Usage: data/demo.sh [BUILD_DIR]
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/_build}
case $build in /*) ;; *) build=$top/$build ;; esac
bin="$build/src"
[ -x "$bin/lasmap-align" ] || { echo "demo: $bin/lasmap-align is not built (run ./bootstrap.sh)" >&2; exit 1; }
out="$build/demo"
mkdir -p "$out"

echo "LasMap demo"
echo
echo "1. Photoscan alignment by histogram cross-correlation"
echo "   Two scans of a room, the second taken after moving 0.45 m forward,"
echo "   0.20 m right and turning 15 degrees left; no estimate is given."
for method in histogram refined; do
	set -- $("$bin/lasmap-align" --method "$method" "$top/data/room-ref.scan" "$top/data/room-cur.scan")
	printf '   %-9s  dx %7s m   dy %7s m   dtheta %7s deg   score %s\n' \
		"$method" "$1" "$2" "$3" "$4"
done
echo
echo "2. Mapping a simulated run through an office floor (data/office.yaml):"
echo "   lasmap-sim drives a robot with a 361-ray LMS for 400 steps, its odometry"
echo "   2 % long, drifting 0.5 degrees per step and noisy; lasmap-map maps the log."
"$bin/lasmap-sim" drive "$top/data/office.yaml" -o "$out/office-run.log" \
	--relations "$out/office-run.relations" --steps 400 --seed 1 2>&1 | sed 's/^/   /'
"$bin/lasmap-map" "$out/office-run.log" -o "$out/trajectory.txt" \
	--map "$out/office-map.pgm" --map-format ros 2>&1 | sed 's/^/   /'
echo "   Accuracy against the ground truth (relation metric):"
"$bin/lasmap-eval" "$out/trajectory.txt" "$out/office-run.relations" | sed 's/^/     /'
grep '^ODOM' "$out/office-run.log" | awk '{ print $8, $2, $3, $4 }' > "$out/odometry.txt"
echo "   The odometry alone:"
"$bin/lasmap-eval" "$out/odometry.txt" "$out/office-run.relations" | tail -n 2 | sed 's/^/     /'
echo
echo "Files: $out/office-run.log (the simulated CARMEN log),"
echo "       $out/trajectory.txt (timestamp x y theta per scan),"
echo "       $out/office-map.pgm and office-map.yaml (a ROS map_server map)."
echo "(x forward, y left, angles counter-clockwise; see README.md)"
