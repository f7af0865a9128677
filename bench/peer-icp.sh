#!/bin/sh
# bench/peer-icp.sh BUILD SRC: MRPT's ICP beside lasmap-map on the Intel
# run, same pairs, same odometry, one run. Needs libmrpt-slam-dev
# (apt-get install libmrpt-slam-dev libmrpt-maps-dev libmrpt-obs-dev);
# skipped, saying so, where it is missing.
set -eu
build=${1:-.}
src=${2:-$(dirname "$0")/..}
intel=${INTEL:-$src/../shared/data/intel}
if [ ! -f /usr/include/mrpt/slam/include/mrpt/slam/CICP.h ]; then
	echo "bench/peer-icp: skipped: MRPT is not installed (apt-get install libmrpt-slam-dev)"
	exit 0
fi
[ -f "$intel/scans.log" ] || { echo "bench/peer-icp: skipped: no Intel run at $intel"; exit 0; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-peer-XXXXXX")
trap 'rm -rf "$tmp"' EXIT
inc=$(for d in /usr/include/mrpt/*/include; do printf -- '-I%s ' "$d"; done)
libs=$(ls /usr/lib/*/libmrpt-*.so | sed 's|.*/lib\(mrpt-[a-z0-9_-]*\)\.so|-l\1|' | tr '\n' ' ')
# shellcheck disable=SC2086
g++ -O2 -std=c++17 $inc -I"$src/lib/liblasmap" -I"$build" "$src/bench/peer-icp.cpp" \
	-o "$tmp/peer-icp" "$build/lib/liblasmap/.libs/liblasmap-core.a" $libs \
	$(pkg-config --libs openblas lapacke zlib yaml-0.1) -lcholmod -ldl -lpthread
ev() { LC_ALL=C "$build/src/lasmap-eval" "$1" "$intel/relations" |
	awk '/translational/ { t = $3 } /rotational/ { r = $3 } END { printf "%.4f m %.3f deg", t, r }'; }
echo "bench/peer-icp: MRPT ICP (point-to-point) and lasmap-map on the Intel run"
for cfg in "odometry 40 0.75 0.1" "odometry 100 0.5 0.05" "zero 100 0.5 0.05"; do
	set -- $cfg
	ms=$("$tmp/peer-icp" "$intel/scans.log" "$tmp/p.traj" "$@" 2>&1 |
		sed -n 's/.*, \([0-9.]*\) ms per pair/\1/p')
	printf '  MRPT ICP %-8s (iterations %s, threshold %s m, smallest %s m): %s, %s ms/pair\n' \
		"$1" "$2" "$3" "$4" "$(ev "$tmp/p.traj")" "$ms"
done
for est in odometry zero; do
	ms=$("$build/src/lasmap-map" "$intel/scans.log" -o "$tmp/l.traj" --estimate "$est" 2>&1 |
		sed -n 's/.*; \([0-9.]*\) ms per scan/\1/p')
	printf '  lasmap-map %-8s (defaults)                                    : %s, %s ms/scan\n' \
		"$est" "$(ev "$tmp/l.traj")" "$ms"
done
