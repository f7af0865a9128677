#!/bin/sh
# Acceptance 3 of issue 5: the PCA localization of scans simulated on the
# office demo world, plain (the original's method) against verified, and
# how the share found changes with the variance threshold, the number of
# candidates verified and the occlusion-robust proposals. Prints Markdown
# tables (docs/BENCHMARKS.md). Takes about ten minutes on two cores.
#
#   bench/pca-eval.sh [BUILD_DIR [QUERIES [SEED]]]   (_build, 500, 7)
#
# The grid: every 0.5 m and 1 degree (bench/pca-sim grid). The queries:
# random poses between the grid points, any heading, 1 cm range noise,
# 10 % of the beams replaced by ranges of 0.5 to 2 m in runs of 6 to 18
# beams (people near the robot); also poses anywhere in free space, and
# poses without people. Found = within 0.5 m and 10 degrees. A miss where
# the world looks alike: the pose found aligns as well as the true one
# (lasmap-pca eval; the demo world repeats its rooms).
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$top/_build}" && pwd)
queries=${2:-500}
seed=${3:-7}
tool="$build/src/lasmap-pca"
sim="$build/bench/pca-sim"
world="$top/data/office.yaml"
[ -x "$tool" ] && [ -x "$sim" ] ||
	{ echo "build lasmap-pca and bench/pca-sim first (make check)" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-pca-eval-XXXXXX")
trap 'rm -rf "$tmp"' EXIT

"$sim" grid "$world" "$tmp/grid.lss" >&2
"$sim" test "$world" "$tmp/between.lss" --count "$queries" --seed "$seed" >&2
"$sim" test "$world" "$tmp/anywhere.lss" --count "$queries" --seed "$seed" --anywhere >&2
"$sim" test "$world" "$tmp/clear.lss" --count "$queries" --seed "$seed" --occluded 0 >&2

field() { # json name
	printf '%s\n' "$1" | sed -n "s/.*\"$2\": \([^,}]*\).*/\1/p"
}

row() { # label pca set args...
	label=$1 pca=$2 set=$3; shift 3
	j=$("$tool" eval --json "$@" "$pca" "$set")
	alike=$(field "$j" alike)
	case " $* " in *" --method plain "*) alike="-" ;; esac
	printf '| %s | %s of %s (%.1f %%) | %s | %.3f m | %.2f deg | %.3f m | %.1f ms |\n' "$label" \
		"$(field "$j" within)" "$(field "$j" scans)" \
		"$(awk "BEGIN { print 100 * $(field "$j" share) }")" "$alike" \
		"$(field "$j" median_m)" "$(field "$j" median_deg)" "$(field "$j" p90_m)" \
		"$(field "$j" ms_per_scan)"
}

header() {
	echo "| $1 | found | misses where the world looks alike | median position error | median heading error | 90th percentile position | time per scan |"
	echo "|---|---|---|---|---|---|---|"
}

for v in 0.99 0.9 0.95 0.999; do
	"$tool" build -q "$tmp/grid.lss" -o "$tmp/v$v.pca" --variance "$v" --world "$world"
done
env="$tmp/v0.99.pca"
echo "Scan set: $("$tool" info "$env" | sed -n 's/^scans (num_muestras): *//p') scans;" \
	"PCA at 99 %: $("$tool" info "$env" | sed -n 's/^eigenvectors (num_eigens): *//p')."
echo

echo "Methods, $queries scans between the grid points (99 % of the variance):"
echo
header method
row "plain (the original's)" "$env" "$tmp/between.lss" --method plain
row "plain, occluded rays filled (--occlusion 0.3)" "$env" "$tmp/between.lss" --method plain --occlusion 0.3
row "plain, trimmed re-ranking (--trim 0.8)" "$env" "$tmp/between.lss" --method plain --trim 0.8
row "plain, both" "$env" "$tmp/between.lss" --method plain --occlusion 0.3 --trim 0.8
row "verified, proposals as the original (--occlusion 0 --trim 1)" "$env" "$tmp/between.lss" --occlusion 0 --trim 1
row "verified, the eigenspace's proposals only (--sweep 0)" "$env" "$tmp/between.lss" --sweep 0
row "verified, before pca-ray2 (--ray-penalty 0 --candidates 64)" "$env" "$tmp/between.lss" --ray-penalty 0 --candidates 64
row "verified, 64 candidates (--candidates 64)" "$env" "$tmp/between.lss" --candidates 64
row "**verified (default)**" "$env" "$tmp/between.lss"
row "exhaustive reference (--method exhaustive; seconds per scan)" "$env" "$tmp/between.lss" --method exhaustive
echo

echo "Other queries (99 %):"
echo
header "method, queries"
row "plain, poses anywhere in free space" "$env" "$tmp/anywhere.lss" --method plain
row "verified, poses anywhere in free space" "$env" "$tmp/anywhere.lss"
row "plain, between the grid points, no people" "$env" "$tmp/clear.lss" --method plain
row "verified, between the grid points, no people" "$env" "$tmp/clear.lss"
echo

echo "Variance threshold (scans between the grid points):"
echo
header "variance kept: eigenvectors, method"
for v in 0.9 0.95 0.99 0.999; do
	k=$("$tool" info "$tmp/v$v.pca" | sed -n 's/^eigenvectors (num_eigens): *\([0-9]*\),.*/\1/p')
	row "$v: $k, plain" "$tmp/v$v.pca" "$tmp/between.lss" --method plain
	row "$v: $k, verified" "$tmp/v$v.pca" "$tmp/between.lss"
done
echo

echo "Candidates verified (99 %, scans between the grid points; the best 4, or all"
echo "if fewer, refined):"
echo
header "candidates"
for c in 1 4 16 64 128; do
	r=4
	[ "$c" -ge 4 ] || r=$c
	row "$c" "$env" "$tmp/between.lss" --candidates "$c" --refined "$r"
done
