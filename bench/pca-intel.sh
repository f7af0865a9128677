#!/bin/sh
# The PCA localization in a real building: the Intel Research Lab run
# (910 real SICK scans of 180 beams, with ground truth). The world map is
# drawn from the run itself (every scan at its ground-truth pose, by
# bench/gt-world.sh: lasmap-map --poses gt.txt, lasmap-export --format
# ros --walls occupancy: thin walls), the PCA set is simulated in that map on the default grid (0.5 m,
# 1 degree; 181 beams in cm mode, the 181st real beam taken as no echo),
# and every real scan is then localized from scratch.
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
for t in lasmap-map lasmap-pca lasmap-sim lasmap-export; do
	[ -x "$build/src/$t" ] || { echo "pca-intel: build src/$t first" >&2; exit 2; }
done
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-pca-intel-XXXXXX")
trap 'rm -rf "$tmp"' EXIT

# The world, the grid, its PCA and the real scans, in the ground
# truth's frame (bench/gt-world.sh), and the PCA of full readings.
sh "$top/bench/gt-world.sh" -b "$build" "$intel" "$tmp/intel" >/dev/null 2>&1 ||
	{ echo "pca-intel: bench/gt-world.sh failed" >&2; exit 1; }
mv "$tmp/intel.pca" "$tmp/capped.pca"
mv "$tmp/intel-real.txt" "$tmp/real.txt"
"$pca" build -q "$tmp/intel-grid.lss" -o "$tmp/full.pca" --max-range 0

field() { # json name
	printf '%s\n' "$1" | sed -n "s/.*\"$2\": \([^,}]*\).*/\1/p"
}

row() { # label pca args...
	label=$1 env=$2; shift 2
	j=$("$pca" eval --json "$@" "$env" "$tmp/real.txt")
	printf '| %s | %s of %s (%.1f %%) | %.3f m | %.2f deg | %.1f ms | %s of %s |\n' "$label" \
		"$(field "$j" within)" "$(field "$j" scans)" \
		"$(awk "BEGIN { print 100 * $(field "$j" share) }")" \
		"$(field "$j" median_m)" "$(field "$j" median_deg)" "$(field "$j" ms_per_scan)" \
		"$(field "$j" unflagged_within)" "$(field "$j" unflagged)"
}

echo "Intel Research Lab, real scans: $("$pca" info "$tmp/capped.pca" | sed -n 's/^scans (num_muestras): *//p') simulated scans in the map of the run;" \
	"$("$pca" info "$tmp/capped.pca" | sed -n 's/^eigenvectors (num_eigens): *\([0-9]*\),.*/\1/p') eigenvectors at 99 %."
echo
echo "| method | found | median position error | median heading error | time per scan | not flagged ambiguous: right |"
echo "|---|---|---|---|---|---|"
row "plain, readings up to 81.9 m (--max-range 0)" "$tmp/full.pca" --method plain
row "plain, readings capped at 12 m (default)" "$tmp/capped.pca" --method plain
row "verified, up to 81.9 m, alignment score only (--field-weight 0)" "$tmp/full.pca" --field-weight 0 --proposals 1024
row "verified, capped, alignment score only (--field-weight 0 --proposals 1024)" "$tmp/capped.pca" --field-weight 0 --proposals 1024
row "verified, capped, likelihood field, 1024 proposals" "$tmp/capped.pca" --proposals 1024
row "verified, the eigenspace's proposals only (--sweep 0)" "$tmp/capped.pca" --sweep 0
# Before pca-ray2: the field alone, 64 candidates.
row "verified, no ray-consistency term (--ray-penalty 0 --candidates 64)" "$tmp/capped.pca" --ray-penalty 0 --candidates 64
row "verified, 64 candidates (--candidates 64)" "$tmp/capped.pca" --candidates 64
row "**verified (default: the ray-consistency term, 128 candidates)**" "$tmp/capped.pca"
# Issue 14: the exhaustive reference search (slow: seconds per scan),
# side by side with the fast method.
row "exhaustive, 0.25 m x 2 deg, field only (--method exhaustive --ray-penalty 0)" "$tmp/capped.pca" --method exhaustive --ray-penalty 0
row "exhaustive, ray-consistency term (--method exhaustive)" "$tmp/capped.pca" --method exhaustive
