#!/bin/sh
# The LasMap demo: align two example scans, then simulate a robot's run
# through an office floor, map it from its CARMEN log, export the map and
# measure the trajectory's accuracy; finally localize every scan of the
# run from scratch by PCA ("eigenscans").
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
	--relations "$out/office-run.relations" --truth "$out/office-run.truth" \
	--steps 400 --seed 1 2>&1 | sed 's/^/   /'
"$bin/lasmap-map" "$out/office-run.log" -o "$out/trajectory.txt" \
	--map "$out/office-map.pgm" --map-format ros 2>&1 | sed 's/^/   /'
echo "   Accuracy against the ground truth (relation metric):"
"$bin/lasmap-eval" "$out/trajectory.txt" "$out/office-run.relations" | sed 's/^/     /'
grep '^ODOM' "$out/office-run.log" | awk '{ print $8, $2, $3, $4 }' > "$out/odometry.txt"
echo "   The odometry alone:"
"$bin/lasmap-eval" "$out/odometry.txt" "$out/office-run.relations" | tail -n 2 | sed 's/^/     /'
echo
echo "3. Where am I? PCA localization with no odometry and no previous pose"
echo "   lasmap-sim simulates a scan every 0.5 m and 1 degree of the floor,"
echo "   lasmap-pca builds their principal components and localizes each scan"
echo "   of the run: the original's nearest neighbour in eigenspace (plain), and"
echo "   candidates verified against the map (the default)."
"$bin/lasmap-sim" grid "$top/data/office.yaml" -o "$out/office-grid.lss" 2>&1 | sed 's/^/   /'
"$bin/lasmap-pca" build "$out/office-grid.lss" -o "$out/office.pca" \
	--world "$top/data/office.yaml" 2>&1 | sed 's/^/   /'
rm -f "$out/office-grid.lss" # 400 MB; the PCA file keeps what localizing needs
for method in plain verified; do
	"$bin/lasmap-pca" localize --method "$method" "$out/office.pca" \
		"$out/office-run.log" > "$out/pca-$method.txt"
	# Found: within 0.5 m and 10 degrees of the true pose.
	LC_ALL=C awk -v m="$method" 'NR == FNR { x[NR] = $2; y[NR] = $3; t[NR] = $4; next }
		{ k++; dx = $1 - x[k]; dy = $2 - y[k]; e = sqrt(dx * dx + dy * dy)
		  a = $3 - t[k] * 180 / 3.14159265358979
		  while (a > 180) a -= 360; while (a < -180) a += 360
		  if (e <= 0.5 && a <= 10 && a >= -10) ok++ }
		END { printf "   %-8s  %d of %d scans found within 0.5 m and 10 degrees (%.1f %%)\n",
		      m, ok, k, 100 * ok / k }' "$out/office-run.truth" "$out/pca-$method.txt"
done
echo
echo "4. The simulated robot: lasmapd --sim serves the office floor over TCP"
echo "   (the emulated LMS on a pseudo-terminal, the simulated MD22, the same"
echo "   drivers as the robot); lasmap-client takes a photoscan, drives 1.5 s"
echo "   at 0.2 m/s turning left, takes another; lasmap-align compares the two"
echo "   scans with the odometry, which slips 2 %."
rm -f "$out/lasmapd.port"
"$build/src/lasmapd/lasmapd" --sim "$top/data/office.yaml" --start 8 3.5 0 \
	--listen 127.0.0.1:0 --port-file "$out/lasmapd.port" 2>"$out/lasmapd.log" &
lasmapd_pid=$!
trap 'kill $lasmapd_pid 2>/dev/null' EXIT INT TERM
i=0
while [ ! -s "$out/lasmapd.port" ]; do
	i=$((i + 1))
	if [ $i -gt 300 ] || ! kill -0 $lasmapd_pid 2>/dev/null; then
		echo "demo: lasmapd did not start:" >&2; cat "$out/lasmapd.log" >&2; exit 1
	fi
	sleep 0.1
done
client() { "$bin/lasmap-client" --server "127.0.0.1:$(cat "$out/lasmapd.port")" --timeout 20 "$@"; }
client photoscan "$out/before.scan"
set -- $(client state)
x0=$1 y0=$2 t0=$3
client drive 0.2 0.25 --duration 1.5
sleep 0.5 # the MD22's ramp to a stop
client photoscan "$out/after.scan"
set -- $(client state)
est=$(LC_ALL=C awk -v x0="$x0" -v y0="$y0" -v t0="$t0" -v x1="$1" -v y1="$2" -v t1="$3" 'BEGIN {
	r = t0 * 3.14159265358979 / 180; dx = x1 - x0; dy = y1 - y0
	printf "%.4f %.4f %.3f", cos(r) * dx + sin(r) * dy, -sin(r) * dx + cos(r) * dy, t1 - t0 }')
kill $lasmapd_pid 2>/dev/null; wait $lasmapd_pid 2>/dev/null || true
trap - EXIT INT TERM
set -- $est
printf '   odometry   dx %7s m   dy %7s m   dtheta %7s deg\n' "$1" "$2" "$3"
set -- $("$bin/lasmap-align" --estimate $est "$out/before.scan" "$out/after.scan")
printf '   scans      dx %7s m   dy %7s m   dtheta %7s deg   score %s\n' "$1" "$2" "$3" "$4"
echo
echo "Files: $out/office-run.log (the simulated CARMEN log),"
echo "       $out/trajectory.txt (timestamp x y theta per scan),"
echo "       $out/office-map.pgm and office-map.yaml (a ROS map_server map),"
echo "       $out/office.pca (the PCA) and pca-verified.txt (x y theta_deg distance),"
echo "       $out/before.scan and after.scan (photoscans from lasmapd --sim)."
echo "(x forward, y left, angles counter-clockwise; see README.md)"
