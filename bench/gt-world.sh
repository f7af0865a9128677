#!/bin/sh
# A shared kit's world in its ground truth's frame, so that a PCA
# localization or a `lasmap-pca track` run can be scored against gt.txt:
#
#   bench/gt-world.sh [-b BUILD_DIR] [--step M] [--angle-step DEG] [--walls MODE] KIT_DIR OUT_PREFIX
#
# KIT_DIR holds scans.log and gt.txt (/work/shared/data/intel, edmonton/;
# ../shared/data/README.md). It writes
#   OUT_PREFIX.lmap        the map: every scan at its gt.txt pose
#                          (lasmap-map --poses; scans without a pose named)
#   OUT_PREFIX.pgm, .yaml  that map as a ROS map (lasmap-export --format ros
#                          --walls occupancy, the default here: walls from
#                          hits against passes, one or two cells thick;
#                          --walls points: a circle per scan end point,
#                          bands 3-4 cells thick, in which true rays end
#                          early, so the ray-consistency term of the
#                          localization, on by default, would count
#                          against the truth: docs/BENCHMARKS.md, pca-ray2)
#   OUT_PREFIX-grid.lss    the PCA grid simulated in it (lasmap-sim grid,
#                          default 0.5 m and 1 degree; it carries the world)
#   OUT_PREFIX.pca         its PCA (lasmap-pca build: the world from the set)
#   OUT_PREFIX-real.txt    the kit's real scans as a text scan set with
#                          their gt.txt poses (lasmap-pca eval's input)
# The log's N readings become N + 1 rays (180 -> 181, as the LMS gives
# them over 180 degrees; the last ray no echo) in cm mode (81.91 m);
# readings of 80 m or more, zero, or the log's "no echo" ceiling (the
# largest reading of most scans, 51.15 m in Edmonton) are no echo.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
build=$top/_build
step= astep= walls=occupancy
while [ $# -gt 2 ]; do
	case $1 in
	-b) build=$2; shift 2 ;;
	--step) step=$2; shift 2 ;;
	--angle-step) astep=$2; shift 2 ;;
	--walls) walls=$2; shift 2 ;;
	*) echo "gt-world: unknown option $1" >&2; exit 2 ;;
	esac
done
[ $# = 2 ] || { sed -n 5p "$0" | sed 's/^#  *//' >&2; exit 2; }
kit=$1 out=$2
build=$(cd "$build" && pwd)
for f in "$kit/gt.txt" "$kit/scans.log"; do
	[ -r "$f" ] || { echo "gt-world: cannot read $f" >&2; exit 2; }
done
for t in lasmap-map lasmap-export lasmap-sim lasmap-pca; do
	[ -x "$build/src/$t" ] || { echo "gt-world: build src/$t first" >&2; exit 2; }
done
beams=$(awk '$1 == "FLASER" { print $2 + 1; exit }' "$kit/scans.log")
[ -n "$beams" ] || { echo "gt-world: no FLASER line in $kit/scans.log" >&2; exit 2; }

"$build/src/lasmap-map" "$kit/scans.log" --poses "$kit/gt.txt" --save-map "$out.lmap" -o "$out.traj"
"$build/src/lasmap-export" --format ros --walls "$walls" -p "$out.pgm" "$out.lmap"
"$build/src/lasmap-sim" grid "$out.yaml" -o "$out-grid.lss" --beams "$beams" --units cm \
	${step:+--step "$step"} ${astep:+--angle-step "$astep"}
"$build/src/lasmap-pca" build -q "$out-grid.lss" -o "$out.pca"

# The real scans at the poses lasmap-map used ($out.traj: the scans that
# have one, in order). The ceiling is found as lasmap-map does.
LC_ALL=C awk -v beams="$beams" '
	FNR == NR { t[NR] = $1; x[NR] = $2; y[NR] = $3; th[NR] = $4; np = NR; next }
	$1 == "FLASER" {
		k++; n = $2; m = -1
		for (i = 3; i < 3 + n; i++) {
			v = $i + 0; r[k, i - 3] = v
			if (v < 80 && v > 0 && v > m) m = v
		}
		mx[k] = m; cnt[m]++; ts[k] = $(NF - 2); nr[k] = n
	}
	END {
		best = 0; ceil = -1
		for (m in cnt) if (cnt[m] > best) { best = cnt[m]; ceil = m + 0 }
		if (k < 10 || 2 * best <= k) ceil = -1
		j = 1; used = 0
		for (s = 1; s <= k; s++) {
			while (j <= np && t[j] < ts[s] - 0.0005) j++
			if (j > np || t[j] > ts[s] + 0.0005) continue
			used++; line = ""
			for (i = 0; i < beams; i++) {
				v = i < nr[s] ? r[s, i] : 0
				line = line (v >= 80 || v <= 0 || (ceil > 0 && v >= ceil) ? "inf" : v) \
					(i + 1 < beams ? " " : "")
			}
			rl[used] = line; pl[used] = x[j] " " y[j] " " th[j]
		}
		print "LASMAP-SCANSET 1"; print "scans " used; print "rays " beams
		print "start_rad -1.5707963267948966"
		printf "step_rad %.17g\n", 3.141592653589793 / (beams - 1)
		print "max_range_m 81.91"; print "ranges"
		for (i = 1; i <= used; i++) print rl[i]
		print "poses"
		for (i = 1; i <= used; i++) print pl[i]
	}' "$out.traj" "$kit/scans.log" > "$out-real.txt"
rm -f "$out.traj"
echo "gt-world: $out.lmap, $out.pgm/.yaml, $out-grid.lss, $out.pca," \
	"$out-real.txt ($(sed -n 's/^scans *//p' "$out-real.txt") real scans)" >&2
