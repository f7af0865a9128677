#!/bin/sh
# bench/peer-sim.sh [BUILD [SRC]]: lasmap-sim grid on one thread beside
# MRPT's laserScanSimulator for the same poses (bench/peer-sim.cpp), on the
# office demo world's 0.5 m grid at 4 degrees (65,970 scans of 361 rays),
# timed side by side by bench/paired.sh (docs/BENCHMARKS.md). Then lasmap-pca
# build beside the numpy + OpenBLAS script bench/pca-numpy.py on an
# 82,800 x 361 set (0.61 m, 2 degrees). Needs libmrpt-maps-dev and
# python3-numpy; says so and skips what is missing.
set -eu
build=$(cd "${1:-_build}" && pwd)
src=$(cd "${2:-$(dirname "$0")/..}" && pwd)
world=$src/data/office.yaml
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-peer-sim-XXXXXX")
trap 'rm -rf "$tmp"' EXIT
paired="sh $src/bench/paired.sh"
if [ -f /usr/include/mrpt/maps/include/mrpt/maps/COccupancyGridMap2D.h ]; then
	inc=$(for d in /usr/include/mrpt/*/include; do printf -- '-I%s ' "$d"; done)
	libs=$(ls /usr/lib/*/libmrpt-*.so | sed 's|.*/lib\(mrpt-[a-z0-9_-]*\)\.so|-l\1|' | tr '\n' ' ')
	# shellcheck disable=SC2086
	g++ -O2 -std=c++17 $inc "$src/bench/peer-sim.cpp" -o "$tmp/peer-sim" $libs
	"$build/src/lasmap-sim" grid "$world" -o "$tmp/poses.lss" --angle-step 4 --threads 1 >/dev/null
	echo "lasmap-sim grid --threads 1 (A) beside MRPT laserScanSimulator (B):"
	$paired -n 3 --vs "$tmp/peer-sim $world $tmp/poses.lss $tmp/mrpt.out" -- \
		"$build/src/lasmap-sim" grid "$world" -o "$tmp/ours.lss" --angle-step 4 --threads 1
	rm -f "$tmp/poses.lss" "$tmp/ours.lss" "$tmp/mrpt.out"
else
	echo "bench/peer-sim: MRPT skipped: apt-get install libmrpt-maps-dev"
fi
if /usr/bin/python3 -c 'import numpy' 2>/dev/null; then
	"$build/src/lasmap-sim" grid "$world" -o "$tmp/pca.lss" --step 0.61 --angle-step 2 >/dev/null
	echo "lasmap-pca build (A) beside bench/pca-numpy.py (B):"
	$paired -n 5 --vs "/usr/bin/python3 $src/bench/pca-numpy.py $tmp/pca.lss $tmp/np.npz" -- \
		"$build/src/lasmap-pca" build -q "$tmp/pca.lss" -o "$tmp/pca.pca"
else
	echo "bench/peer-sim: numpy skipped: apt-get install python3-numpy"
fi
