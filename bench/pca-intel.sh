#!/bin/sh
# The PCA localization in a real building: the Intel Research Lab run
# (910 real SICK scans of 180 beams, with ground truth). The world map is
# drawn from the run itself (every scan at its ground-truth pose,
# lasmap-export --format ros), the PCA set is simulated in that map on the
# default grid (0.5 m, 1 degree; 181 beams in cm mode, the 181st real beam
# taken as no echo), and every real scan is then localized from scratch.
# Found = within 0.5 m and 10 degrees of the ground truth. Prints a
# Markdown table (docs/BENCHMARKS.md). Takes about five minutes.
#
#   bench/pca-intel.sh [BUILD_DIR [INTEL_DIR]]   (_build, ../shared/data/intel)
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$top/_build}" && pwd)
intel=${2:-$top/../shared/data/intel}
pca="$build/src/lasmap-pca"
for f in "$intel/gt.txt" "$intel/scans.log"; do
	[ -r "$f" ] || { echo "pca-intel: cannot read $f" >&2; exit 2; }
done
for t in lasmap-pca lasmap-sim lasmap-export; do
	[ -x "$build/src/$t" ] || { echo "pca-intel: build src/$t first" >&2; exit 2; }
done
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-pca-intel-XXXXXX")
trap 'rm -rf "$tmp"' EXIT

LC_ALL=C awk -f "$top/bench/carmen-gt-map.awk" "$intel/gt.txt" "$intel/scans.log" > "$tmp/intel.lmap"
"$build/src/lasmap-export" --format ros -p "$tmp/intel.pgm" "$tmp/intel.lmap" >&2
"$build/src/lasmap-sim" grid "$tmp/intel.yaml" -o "$tmp/grid.lss" --beams 181 --units cm >&2

# The real scans as a scan set with their true poses: readings of 80 m
# and more (the LMS's "no echo" in cm mode) and the missing 181st beam
# are +inf.
LC_ALL=C awk '
	FNR == NR { x[NR] = $2; y[NR] = $3; t[NR] = $4; next }
	$1 == "FLASER" {
		k++; line = ""
		for (i = 3; i < 3 + $2; i++)
			line = line ($i + 0 >= 80 || $i + 0 <= 0 ? "inf" : $i) " "
		r[k] = line "inf"
	}
	END {
		print "LASMAP-SCANSET 1"; print "scans " k; print "rays 181"
		print "start_rad -1.5707963267948966"; print "step_rad 0.017453292519943295"
		print "max_range_m 81.91"; print "ranges"
		for (i = 1; i <= k; i++) print r[i]
		print "poses"
		for (i = 1; i <= k; i++) print x[i], y[i], t[i]
	}' "$intel/gt.txt" "$intel/scans.log" > "$tmp/real.txt"

"$pca" build -q "$tmp/grid.lss" -o "$tmp/capped.pca" --world "$tmp/intel.yaml"
"$pca" build -q "$tmp/grid.lss" -o "$tmp/full.pca" --world "$tmp/intel.yaml" --max-range 0

field() { # json name
	printf '%s\n' "$1" | sed -n "s/.*\"$2\": \([^,}]*\).*/\1/p"
}

row() { # label pca args...
	label=$1 env=$2; shift 2
	j=$("$pca" eval --json "$@" "$env" "$tmp/real.txt")
	printf '| %s | %s of %s (%.1f %%) | %.3f m | %.2f deg | %.1f ms |\n' "$label" \
		"$(field "$j" within)" "$(field "$j" scans)" \
		"$(awk "BEGIN { print 100 * $(field "$j" share) }")" \
		"$(field "$j" median_m)" "$(field "$j" median_deg)" "$(field "$j" ms_per_scan)"
}

echo "Intel Research Lab, real scans: $("$pca" info "$tmp/capped.pca" | sed -n 's/^scans (num_muestras): *//p') simulated scans in the map of the run;" \
	"$("$pca" info "$tmp/capped.pca" | sed -n 's/^eigenvectors (num_eigens): *\([0-9]*\),.*/\1/p') eigenvectors at 99 %."
echo
echo "| method | found | median position error | median heading error | time per scan |"
echo "|---|---|---|---|---|"
row "plain, readings up to 81.9 m (--max-range 0)" "$tmp/full.pca" --method plain
row "plain, readings capped at 12 m (default)" "$tmp/capped.pca" --method plain
row "verified, up to 81.9 m, alignment score only (--field-weight 0)" "$tmp/full.pca" --field-weight 0 --proposals 1024
row "verified, capped, alignment score only (--field-weight 0 --proposals 1024)" "$tmp/capped.pca" --field-weight 0 --proposals 1024
row "verified, capped, likelihood field, 1024 proposals" "$tmp/capped.pca" --proposals 1024
row "**verified (default)**" "$tmp/capped.pca"
# Issue 14: the ray-consistency term, and the exhaustive reference search
# (slow: seconds per scan), side by side with the fast method.
row "verified, ray-consistency term (--ray-penalty 1)" "$tmp/capped.pca" --ray-penalty 1
row "exhaustive, 0.25 m x 2 deg, field only (--method exhaustive)" "$tmp/capped.pca" --method exhaustive
row "exhaustive, ray-consistency term (--method exhaustive --ray-penalty 1)" "$tmp/capped.pca" --method exhaustive --ray-penalty 1
