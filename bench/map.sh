#!/bin/sh
# bench/map BUILD SRC: lasmap-map on every kit, side by side with the
# odometry alone and (where Debian's libmrpt-slam-dev is installed) with
# MRPT's ICP fed the same pairs: relation error, failed steps, wall and
# processor time per scan; then the growth on simulated runs of the office
# world, with the loop-closing share; then a 4,791-scan, 361-beam
# simulated run (the fr079 size) beside MRPT's ICP classic. DATA=dir of
# kits (default ../shared/data next to the tree; each kit a folder with
# scans.log, odom.txt, relations; DATA=none to skip); GROWTH="1000 4000
# 16000" the simulated run lengths (GROWTH= to skip); SIM360=4791 the
# scans of the 361-beam run (SIM360= to skip).
set -eu
build=${1:-.}
src=${2:-$(dirname "$0")/..}
map="$build/src/lasmap-map"
eval_="$build/src/lasmap-eval"
data=${DATA:-$src/../shared/data}
growth=${GROWTH-1000 4000 16000}
sim360=${SIM360-4791}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-bench-XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM

err() { # traj relations: "0.0497 m 0.583°"
	LC_ALL=C "$eval_" "$1" "$2" |
		awk '/translational/ { t = $3 } /rotational/ { r = $3 } END { printf "%.4f m %.3f°", t, r }'
}

# Run a command, keep its standard error, print "wall cpu" seconds (the
# processor time from GNU time; without it, wall time only and cpu 0).
timed() { # command...
	if [ -x /usr/bin/time ]; then
		/usr/bin/time -f '%e %U %S' -o "$tmp/time" "$@" 2> "$tmp/err" >/dev/null
		awk '{ printf "%.2f %.2f", $1, $2 + $3 }' "$tmp/time"
		return
	fi
	s=$(date +%s.%N)
	"$@" 2> "$tmp/err" >/dev/null
	e=$(date +%s.%N)
	awk -v s="$s" -v e="$e" 'BEGIN { printf "%.2f 0", e - s }'
}

ours() { # label log relations scans args...
	label=$1 log=$2 rel=$3 n=$4; shift 4
	set -- $(timed "$map" "$log" -o "$tmp/t.traj" "$@") "$@"
	wall=$1 cpu=$2; shift 2
	failed=$(sed -n 's/.*, \([0-9]*\) failed,.*/\1/p' "$tmp/err" | tail -n 1)
	printf '  %-30s %s  %4s failed  %6.2f ms/scan wall %6.2f cpu  (%s s)\n' "$label" \
		"$(err "$tmp/t.traj" "$rel")" "${failed:-?}" \
		"$(awk -v w="$wall" -v n="$n" 'BEGIN { print 1000 * w / n }')" \
		"$(awk -v c="$cpu" -v n="$n" 'BEGIN { print 1000 * c / n }')" "$wall"
}

peer=""
if [ -f /usr/include/mrpt/slam/include/mrpt/slam/CICP.h ]; then
	inc=$(for d in /usr/include/mrpt/*/include; do printf -- '-I%s ' "$d"; done)
	libs=$(ls /usr/lib/*/libmrpt-*.so | sed 's|.*/lib\(mrpt-[a-z0-9_-]*\)\.so|-l\1|' | tr '\n' ' ')
	# shellcheck disable=SC2086
	g++ -O2 -std=c++17 $inc -I"$src/lib/liblasmap" -I"$build" "$src/bench/peer-icp.cpp" \
		-o "$tmp/peer-icp" "$build/lib/liblasmap/.libs/liblasmap-core.a" $libs \
		$(pkg-config --libs openblas lapacke zlib yaml-0.1) -lcholmod -ldl -lpthread && peer="$tmp/peer-icp"
fi

echo "bench/map: lasmap-map per kit (relation error mean, translational and rotational)"
[ "$data" = none ] && kits="" || kits=$(ls -d "$data"/*/ 2>/dev/null || true)
for kit in "$src/data/room-loop" $kits; do
	kit=${kit%/}
	if [ -f "$kit.log" ]; then
		log=$kit.log rel=$kit.relations odom=""
	elif [ -f "$kit/scans.log" ]; then
		log=$kit/scans.log rel=$kit/relations odom=$kit/odom.txt
	else
		continue
	fi
	n=$(grep -c 'LASER' "$log" || true)
	echo " $(basename "$kit") ($n scans):"
	[ -n "$odom" ] && printf '  %-30s %s\n' "odometry alone" "$(err "$odom" "$rel")"
	ours "defaults (odometry estimate)" "$log" "$rel" "$n"
	ours "no loop closing" "$log" "$rel" "$n" --loop-closure off
	ours "zero estimate" "$log" "$rel" "$n" --estimate zero
	ours "--method histogram" "$log" "$rel" "$n" --method histogram
	if [ -n "$peer" ]; then
		for est in odometry zero; do
			set -- $(timed "$peer" "$log" "$tmp/p.traj" "$est")
			printf '  %-30s %s                %6.2f ms/scan wall %6.2f cpu  (%s s)\n' \
				"MRPT ICP classic, $est" "$(err "$tmp/p.traj" "$rel")" \
				"$(awk -v w="$1" -v n="$n" 'BEGIN { print 1000 * w / n }')" \
				"$(awk -v c="$2" -v n="$n" 'BEGIN { print 1000 * c / n }')" "$1"
		done
	fi
done

# Wall, processor seconds and peak memory of one lasmap-map run:
# "wall cpu rss_kb" (peak memory only with GNU time).
measured() { # log args...
	log=$1; shift
	if [ -x /usr/bin/time ]; then
		/usr/bin/time -f '%e %U %S %M' "$map" "$log" -o "$tmp/g.traj" -q "$@" 2>&1 |
			tail -n 1 | awk '{ printf "%s %.2f %s", $1, $2 + $3, $4 }'
	else
		printf '%s 0' "$(timed "$map" "$log" -o "$tmp/g.traj" -q "$@")"
	fi
}

if [ -n "$growth" ]; then
	echo "bench/map: growth on simulated drives of the office world (seed 7)"
	echo "  scans   wall s    cpu s  peak MB  ms/scan  (no loop closing: wall s, cpu s)  relation error"
	prev_n="" prev_w=""
	for n in $growth; do
		"$build/src/lasmap-sim" drive "$src/data/office.yaml" -o "$tmp/g.log" \
			--relations "$tmp/g.rel" --steps "$n" --seed 7 >/dev/null 2>&1
		set -- $(measured "$tmp/g.log")
		w=$1 c=$2 mb=$(($3 / 1024))
		e=$(err "$tmp/g.traj" "$tmp/g.rel")
		set -- $(measured "$tmp/g.log" --loop-closure off)
		printf '  %6d %8.2f %8.2f %8d %8.2f  (%8.2f %8.2f)  %s\n' "$n" "$w" "$c" "$mb" \
			"$(awk -v w="$w" -v n="$n" 'BEGIN { print 1000 * w / n }')" "$1" "$2" "$e"
		[ -n "$prev_n" ] && awk -v a="$w" -v b="$prev_w" -v n="$n" -v p="$prev_n" \
			'BEGIN { printf "         %d scans / %d scans: %.2f x the time\n", n, p, a / b }'
		prev_n=$n prev_w=$w
	done
fi

[ -n "$sim360" ] || exit 0
echo "bench/map: a $sim360-scan, 361-beam simulated run of the office world (seed 7)"
"$build/src/lasmap-sim" drive "$src/data/office.yaml" -o "$tmp/s.log" \
	--relations "$tmp/s.rel" --steps "$sim360" --beams 361 --seed 7 >/dev/null 2>&1
ours "defaults" "$tmp/s.log" "$tmp/s.rel" "$sim360"
ours "no loop closing" "$tmp/s.log" "$tmp/s.rel" "$sim360" --loop-closure off
if [ -n "$peer" ]; then
	set -- $(timed "$peer" "$tmp/s.log" "$tmp/p.traj" odometry)
	printf '  %-30s %s                %6.2f ms/scan wall %6.2f cpu  (%s s)\n' \
		"MRPT ICP classic, odometry" "$(err "$tmp/p.traj" "$tmp/s.rel")" \
		"$(awk -v w="$1" -v n="$sim360" 'BEGIN { print 1000 * w / n }')" \
		"$(awk -v c="$2" -v n="$sim360" 'BEGIN { print 1000 * c / n }')" "$1"
fi
