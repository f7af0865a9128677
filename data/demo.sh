#!/bin/sh
# The LasMap demo: align two example scans and show the motion found.
# Usage: data/demo.sh [BUILD_DIR]
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/_build}
case $build in /*) ;; *) build=$top/$build ;; esac
align="$build/src/lasmap-align"
[ -x "$align" ] || { echo "demo: $align is not built (run ./bootstrap.sh)" >&2; exit 1; }

echo "LasMap demo: photoscan alignment by histogram cross-correlation"
echo "Two scans of a room, the second taken after moving 0.45 m forward,"
echo "0.20 m right and turning 15 degrees left; no estimate is given."
echo
for method in histogram refined; do
	set -- $("$align" --method "$method" "$top/data/room-ref.scan" "$top/data/room-cur.scan")
	printf '  %-9s  dx %7s m   dy %7s m   dtheta %7s deg   score %s\n' \
		"$method" "$1" "$2" "$3" "$4"
done
echo
echo "(x forward, y left, angles counter-clockwise; see README.md)"
