#!/bin/sh
# Global localization over a sequence (`lasmap-pca track`) on real runs
# and on the office world simulation, from an unknown start, scored
# against the ground truth; a kidnapping (the log cut and spliced to
# another place, the odometry none the wiser); and the uniform-cloud
# baseline (AMCL's way, bench/track-uniform: the same likelihood,
# particles spread over the free space) on the same logs. Prints
# Markdown tables (docs/BENCHMARKS.md, "Tracking").
#
# Each real kit's world is drawn from its gt.txt (lasmap-map --poses),
# so that the world, the PCA and the scores share the ground truth's
# frame. The PCA grid: 0.5 m x 1 degree (the default) for Intel and the
# office, 1 m x 2 degrees for Edmonton (its free space would make the
# default grid 14.5 million scans); 24 eigenvectors (the tracker wants
# proposals, not answers: the 99 % rule keeps 86 and 166 here, 3 to 7
# times the cost per query). Right = within 0.5 m and 10 degrees.
# Takes about ten minutes (the baseline is most of it).
#
#   bench/track.sh [BUILD_DIR [DATA_DIR]]   (_build, ../shared/data)
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$top/_build}" && pwd)
data=${2:-$top/../shared/data}
src="$build/src"
uniform="$build/bench/track-uniform"
score="$top/bench/track-score.awk"
for t in lasmap-map lasmap-pca lasmap-sim lasmap-export; do
	[ -x "$src/$t" ] || { echo "track: build src/$t first" >&2; exit 2; }
done
[ -x "$uniform" ] || { echo "track: make bench/track-uniform first" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-track-XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
export LC_ALL=C

field() { # "key value ..." key
	printf '%s\n' "$1" | awk -v k="$2" '{ for (i = 1; i < NF; i++) if ($i == k) print $(i + 1) }'
}

# world KIT_DIR NAME STEP ANGLE: NAME.yaml and NAME.pca in $tmp
world() {
	"$src/lasmap-map" -q "$1/scans.log" --poses "$1/gt.txt" --save-map "$tmp/$2.lmap"
	"$src/lasmap-export" --format ros -p "$tmp/$2.pgm" "$tmp/$2.lmap" >/dev/null 2>&1
	pca_of "$2" "$3" "$4"
}

pca_of() { # NAME STEP ANGLE
	"$src/lasmap-sim" grid "$tmp/$1.yaml" -o "$tmp/$1.lss" --beams 181 --units cm \
		--step "$2" --angle-step "$3" >/dev/null 2>&1
	"$src/lasmap-pca" build -q "$tmp/$1.lss" -o "$tmp/$1.pca" --world "$tmp/$1.yaml" --eigens 24
	rm -f "$tmp/$1.lss"
}

# The log cut after scan A and spliced at a later scan B; the odometry of the
# scans from B on re-based so that it goes on from scan A's as if the
# robot had not moved (carried).
splice() { # LOG A B
	awk -v a="$2" -v b="$3" '
	function rebase(x, y, t,   dx, dy, c, s, lx, ly) {
		dx = x - bx; dy = y - by; c = cos(bt); s = sin(bt)
		lx = c * dx + s * dy; ly = -s * dx + c * dy
		c = cos(at); s = sin(at)
		X = ax + c * lx - s * ly; Y = ay + s * lx + c * ly; T = at + t - bt
	}
	$1 != "FLASER" { next }
	{ k++; n = $2; o = 3 + n }
	k == a { ax = $(o + 3); ay = $(o + 4); at = $(o + 5) }
	k == b { bx = $(o + 3); by = $(o + 4); bt = $(o + 5) }
	k <= a { print; next }
	k < b { next }
	{
		rebase($(o + 3), $(o + 4), $(o + 5))
		$(o + 3) = sprintf("%.6f", X); $(o + 4) = sprintf("%.6f", Y); $(o + 5) = sprintf("%.6f", T)
		$o = $(o + 3); $(o + 1) = $(o + 4); $(o + 2) = $(o + 5)
		print
	}' "$1"
}

gt_dist() { # GT A B: metres between the true poses of scans A and B
	awk -v a="$2" -v b="$3" 'NR == a { x = $2; y = $3 } NR == b { printf "%.1f", sqrt(($2 - x) ^ 2 + ($3 - y) ^ 2) }' "$1"
}

ms() { sed -n 's/.* \([0-9.]*\) ms per scan.*/\1/p' "$1" | tail -1; }

rows=""
kidnap=""
versus=""
run() { # LABEL GT LOG PCA WORLD BASELINE_SCANS
	"$src/lasmap-pca" track "$4" "$3" > "$tmp/out" 2> "$tmp/err"
	s=$(awk -f "$score" "$2" "$tmp/out")
	rows="$rows$(printf '| %s | %s | %s | %s of %s (%.2f %%) | %.3f m, %.2f deg | %.2f m | %s ms |' \
		"$1" "$(field "$s" scans)" "$(field "$s" first)" "$(field "$s" within)" \
		"$(field "$s" after)" "$(awk "BEGIN { print 100 * $(field "$s" share) }")" \
		"$(field "$s" median_m)" "$(field "$s" median_deg)" "$(field "$s" p99_m)" "$(ms "$tmp/err")")
"
	first=$(field "$s" converged)
	ours_ms=$(ms "$tmp/err")
	# The baseline on the first scans (it is slow), side by side: the
	# tracker on the same cut.
	awk -v m="$6" '$1 == "FLASER" && ++k > m { exit } $1 == "FLASER"' "$3" > "$tmp/head.log"
	"$src/lasmap-pca" track "$4" "$tmp/head.log" > "$tmp/out" 2> "$tmp/err"
	ours=$(awk -f "$score" "$2" "$tmp/out")
	ours_ms=$(ms "$tmp/err")
	"$uniform" "$5" "$tmp/head.log" > "$tmp/uout" 2> "$tmp/uerr"
	theirs=$(awk -f "$score" "$2" "$tmp/uout")
	versus="$versus$(printf '| %s | %s | %s | %s | %s ms | %s | %s | %s ms |' "$1" "$6" \
		"$(field "$ours" converged)" "$(field "$ours" within)" "$ours_ms" \
		"$(field "$theirs" converged)" "$(field "$theirs" within)" "$(ms "$tmp/uerr")")
"
}

kidnapped() { # LABEL GT LOG PCA A B
	splice "$3" "$5" "$6" > "$tmp/spliced.log"
	"$src/lasmap-pca" track "$4" "$tmp/spliced.log" > "$tmp/out" 2> "$tmp/err"
	s=$(awk -v splice="$5" -f "$score" "$2" "$tmp/out")
	kidnap="$kidnap$(printf '| %s | %s -> %s (%s m apart) | %s | %s of %s |' "$1" "$5" "$6" \
		"$(gt_dist "$2" "$5" "$6")" "$(field "$s" recovery)" "$(field "$s" within_after_splice)" \
		"$(field "$s" after_splice)")
"
}

world "$data/intel" intel 0.5 1
run "Intel (910 scans)" "$data/intel/gt.txt" "$data/intel/scans.log" "$tmp/intel.pca" "$tmp/intel.yaml" 100
kidnapped "Intel" "$data/intel/gt.txt" "$data/intel/scans.log" "$tmp/intel.pca" 300 600
kidnapped "Intel" "$data/intel/gt.txt" "$data/intel/scans.log" "$tmp/intel.pca" 450 800

world "$data/edmonton" edmonton 1 2
run "Edmonton (340 scans)" "$data/edmonton/gt.txt" "$data/edmonton/scans.log" "$tmp/edmonton.pca" "$tmp/edmonton.yaml" 60
kidnapped "Edmonton" "$data/edmonton/gt.txt" "$data/edmonton/scans.log" "$tmp/edmonton.pca" 110 230
kidnapped "Edmonton" "$data/edmonton/gt.txt" "$data/edmonton/scans.log" "$tmp/edmonton.pca" 60 170

# The office world, simulated: a drive of 500 scans with biased, noisy
# odometry and its true trajectory.
cp "$top/data/office.yaml" "$top/data/office.pgm" "$tmp/"
"$src/lasmap-sim" drive "$tmp/office.yaml" -o "$tmp/office.log" --truth "$tmp/office-gt.txt" \
	--beams 181 --units cm --steps 500 >/dev/null 2>&1
pca_of office 0.5 1
run "office world, simulated (500 scans)" "$tmp/office-gt.txt" "$tmp/office.log" "$tmp/office.pca" "$tmp/office.yaml" 100
kidnapped "office world" "$tmp/office-gt.txt" "$tmp/office.log" "$tmp/office.pca" 150 350

echo "| run | scans | first localized (scan) | right after that | median error of the right | p99 error | time per scan |"
echo "|---|---|---|---|---|---|---|"
printf '%s' "$rows"
echo
echo "| kidnapping | cut after -> resumed at scan | scans to recover | right after recovery + 20 |"
echo "|---|---|---|---|"
printf '%s' "$kidnap"
echo
echo "| run | first scans | PCA-seeded tracker: converged at scan | right | time per scan | uniform cloud (AMCL's way): converged at scan | right | time per scan |"
echo "|---|---|---|---|---|---|---|---|"
printf '%s' "$versus"
