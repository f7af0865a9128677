#!/bin/sh
# bench/map: scans aligned per second by lasmap-map, per method and mode,
# on the room loop fixture (40 scans) and, when it is there, the Intel run
# (INTEL=path/to/intel; default ../shared/data/intel next to the tree).
set -eu
build=${1:-.}
src=${2:-$(dirname "$0")/..}
map="$build/src/lasmap-map"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-bench-XXXXXX")
trap 'rm -rf "$tmp"' EXIT
intel=${INTEL:-$src/../shared/data/intel}

one() { # label log args...
	label=$1 log=$2; shift 2
	summary=$("$map" "$log" -o "$tmp/t.traj" "$@" 2>&1 | tail -n 1)
	scans=$(echo "$summary" | sed -n 's/.*: \([0-9]*\) scans.*/\1/p')
	ms=$(echo "$summary" | sed -n 's/.*; \([0-9.]*\) ms per scan.*/\1/p')
	rate=$(awk -v ms="$ms" 'BEGIN { printf "%.0f", (ms > 0) ? 1000 / ms : 0 }')
	acc=""
	if [ -n "${rel:-}" ]; then
		acc=$(LC_ALL=C "$build/src/lasmap-eval" "$tmp/t.traj" "$rel" |
			awk '/translational/ { t = $3 } /rotational/ { r = $3 } END { printf "  %.4f m %.3f deg", t, r }')
	fi
	printf '  %-34s %5s scans %8s ms/scan %7s scans/s%s\n' "$label" "$scans" "$ms" "$rate" "$acc"
}

echo "bench/map: lasmap-map wall time per scan (one thread)"
for log in "$src/data/room-loop.log" "$intel/scans.log"; do
	[ -f "$log" ] || continue
	case $log in
	*room-loop*) rel="$src/data/room-loop.relations"; echo " room loop fixture:" ;;
	*) rel="$intel/relations"; echo " Intel run:" ;;
	esac
	one "refined chain odometry (default)" "$log"
	one "refined chain odometry, no loops" "$log" --loop-closure off
	one "refined map odometry" "$log" --mode map
	one "refined chain zero" "$log" --estimate zero
	one "histogram chain odometry" "$log" --method histogram
	one "histogram chain odometry, no loops" "$log" --method histogram --loop-closure off
done
