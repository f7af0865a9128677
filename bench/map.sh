#!/bin/sh
# bench/map BUILD SRC: lasmap-map on every kit, side by side with the
# odometry alone and (where Debian's libmrpt-slam-dev is installed) with
# MRPT's ICP fed the same pairs: relation error, failed steps, wall and
# processor time per scan; then the growth on simulated runs of the office
# world. DATA=dir of kits (default ../shared/data next to the tree; each
# kit a folder with scans.log, odom.txt, relations); GROWTH="1000 4000
# 16000" the simulated run lengths (GROWTH= to skip).
set -eu
build=${1:-.}
src=${2:-$(dirname "$0")/..}
map="$build/src/lasmap-map"
eval_="$build/src/lasmap-eval"
data=${DATA:-$src/../shared/data}
growth=${GROWTH-1000 4000 16000}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-bench-XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM

err() { # traj relations: "0.0497 m 0.583°"
	LC_ALL=C "$eval_" "$1" "$2" |
		awk '/translational/ { t = $3 } /rotational/ { r = $3 } END { printf "%.4f m %.3f°", t, r }'
}

# Run a command, keep its standard error, print "wall cpu" seconds.
timed() { # command...
	s=$(date +%s.%N)
	c0=$(awk '{ print $14 + $15 + $16 + $17 }' /proc/$$/stat)
	"$@" 2> "$tmp/err" >/dev/null
	c1=$(awk '{ print $14 + $15 + $16 + $17 }' /proc/$$/stat)
	e=$(date +%s.%N)
	awk -v s="$s" -v e="$e" -v c="$((c1 - c0))" -v hz="$(getconf CLK_TCK)" \
		'BEGIN { printf "%.2f %.2f", e - s, c / hz }'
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
for kit in "$src/data/room-loop" "$data"/*/; do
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

[ -n "$growth" ] || exit 0
echo "bench/map: growth on simulated drives of the office world (seed 7)"
for n in $growth; do
	"$build/src/lasmap-sim" drive "$src/data/office.yaml" -o "$tmp/g.log" \
		--relations "$tmp/g.rel" --steps "$n" --seed 7 >/dev/null 2>&1
	mem=""
	if [ -x /usr/bin/time ]; then
		set -- $(/usr/bin/time -f '%e %U %S %M' "$map" "$tmp/g.log" -o "$tmp/g.traj" 2>&1 |
			tail -n 1)
		mem=", peak $(($4 / 1024)) MB"
		set -- "$1" "$(awk -v u="$2" -v s="$3" 'BEGIN { print u + s }')"
	else
		set -- $(timed "$map" "$tmp/g.log" -o "$tmp/g.traj")
	fi
	printf '  %6d scans: %8.2f s wall %8.2f s cpu, %6.2f ms/scan%s; %s\n' "$n" "$1" "$2" \
		"$(awk -v w="$1" -v n="$n" 'BEGIN { print 1000 * w / n }')" "$mem" \
		"$(err "$tmp/g.traj" "$tmp/g.rel")"
done
