#!/bin/sh
# lasmap-pca track: a simulated drive through the office demo world
# (a CARMEN log, and the same scans as a scan set whose poses are taken
# as the odometry), tracked with a PCA of a coarse grid; the output's
# form, tolerance checks against the true trajectory, the locale, and
# the errors.
set -u
tool="${top_builddir:?}/src/lasmap-pca"
sim="$top_builddir/src/lasmap-sim"
data="${top_srcdir:?}/data"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-track-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
fails=0 n=0

. "$top_srcdir/tests/cli-check.sh"
. "$top_srcdir/tests/es-locale.sh"

fail() { echo "FAIL $1"; fails=$((fails + 1)); }

has() { # name stream text
	grep -qF -- "$3" "$tmp/$1.$2" || { fail "$1: $2 lacks '$3':"; cat "$tmp/$1.$2"; }
}

# A coarse grid (1 m, 5 degrees, 181 beams in cm mode) and a drive of
# 40 scans (181 beams, cm mode), with its true trajectory.
cp "$data/office.yaml" "$data/office.pgm" "$tmp/" &&
"$sim" grid "$tmp/office.yaml" -o "$tmp/grid.lss" --beams 181 --units cm --step 1 \
	--angle-step 5 >/dev/null 2>&1 &&
"$tool" build -q "$tmp/grid.lss" -o "$tmp/env.pca" --world "$tmp/office.yaml" &&
"$sim" convert "$tmp/grid.lss" "$tmp/grid.txt" >/dev/null 2>&1 &&
# The same set without the world it carries (the text form's world block
# dropped), for a PCA with no world recorded.
awk '/^world /{skip = $3 + 1} skip > 0 {skip--; next} {print}' "$tmp/grid.txt" \
	> "$tmp/bare.txt" &&
"$tool" build -q "$tmp/bare.txt" -o "$tmp/bare.pca" &&
"$sim" drive "$tmp/office.yaml" -o "$tmp/drive.log" --truth "$tmp/truth.txt" --beams 181 \
	--units cm --steps 40 --seed 4 >/dev/null 2>&1 ||
	{ echo "FAIL: cannot make the fixture"; exit 1; }

# Right: every line "timestamp x y theta_deg state" with '.' decimals;
# localized within 10 scans, and from then on every scan within 0.5 m
# and 10 degrees of the truth (matched by line: the drive's scans are
# the truth's).
right() { # name truth
	n=$((n + 1))
	if ! awk '
		FNR == NR { x[FNR] = $2; y[FNR] = $3; t[FNR] = $4 * 57.29577951308232; next }
		NF != 5 || $1 !~ /^-?[0-9]+\.[0-9]+$/ || $2 !~ /^-?[0-9]+\.[0-9]+$/ ||
		$3 !~ /^-?[0-9]+\.[0-9]+$/ || $4 !~ /^-?[0-9]+\.[0-9]+$/ ||
		$5 !~ /^(lost|ambiguous|localized)$/ { print "bad line " FNR ": " $0; bad = 1; exit }
		{ k++ }
		!first && $5 == "localized" { first = k }
		first {
			e = sqrt(($2 - x[k]) ^ 2 + ($3 - y[k]) ^ 2); h = $4 - t[k]
			while (h > 180) h -= 360; while (h < -180) h += 360
			if (e > 0.5 || h > 10 || h < -10) { print "scan " k " off by " e " m, " h " deg"; bad = 1 }
		}
		END {
			if (k != 40) { print k " lines, expected 40"; bad = 1 }
			if (!first || first > 10) { print "first localized at " first; bad = 1 }
			exit bad
		}' "$2" "$tmp/$1.out"; then
		fail "$1: not tracked"
	fi
}

check log 0 "$tool" track "$tmp/env.pca" "$tmp/drive.log" && right log "$tmp/truth.txt"
has log err "40 scans: localized"
has log err "ms per scan"

# The same scans as a scan set, the true poses as the odometry.
awk 'FNR == NR { p[FNR] = $2 " " $3 " " $4; next }
	$1 == "FLASER" { k++; s = ""
		for (i = 3; i < 3 + $2; i++) s = s ($i + 0 >= 80 ? "inf" : $i) " "
		r[k] = s }
	END { print "LASMAP-SCANSET 1"; print "scans " k; print "rays 181"
		print "start_rad -1.5707963267948966"; print "step_rad 0.017453292519943295"
		print "max_range_m 81.91"; print "ranges"
		for (i = 1; i <= k; i++) print r[i]
		print "poses"; for (i = 1; i <= k; i++) print p[i] }' \
	"$tmp/truth.txt" "$tmp/drive.log" > "$tmp/drive.txt"
check set 0 "$tool" track -q "$tmp/env.pca" "$tmp/drive.txt" && right set "$tmp/truth.txt"
[ ! -s "$tmp/set.err" ] || fail "set: -q printed a summary"
# A scan set's timestamps are the scans' indices.
[ "$(head -1 "$tmp/set.out" | cut -d' ' -f1)" = "0.000000" ] || fail "set: first timestamp"

# -v: four more columns.
check verbose 0 "$tool" track -v -q "$tmp/env.pca" "$tmp/drive.log" &&
	{ awk 'NF != 9 { exit 1 }' "$tmp/verbose.out" || fail "verbose: not 9 columns"; }

# Options take the user's decimal separator; the output is '.' always.
if have_es; then
	check es 0 env LC_ALL=es_ES.UTF-8 "$tool" track --sigma-m 0,1 "$tmp/env.pca" "$tmp/drive.log" &&
		{ cmp -s "$tmp/es.out" "$tmp/log.out" || fail "es: output differs from the C locale's"; }
else
	skip_es 1
fi

check help 0 "$tool" track --help && { has help out "Usage:"; has help out "--through-m"; }
check no-args 2 "$tool" track "$tmp/env.pca" && has no-args err "expected a PCA file and a log"
check bad-value 2 "$tool" track --beams 0 "$tmp/env.pca" "$tmp/drive.log" && has bad-value err "--beams"
check bad-share 2 "$tool" track --localized-share 2 "$tmp/env.pca" "$tmp/drive.log"
check keep 2 "$tool" track --seeds 2 --keep-seeds 3 "$tmp/env.pca" "$tmp/drive.log"
check no-world 1 "$tool" track "$tmp/bare.pca" "$tmp/drive.log" && has no-world err "--world"
check with-world 0 "$tool" track -q --world "$tmp/office.yaml" "$tmp/bare.pca" "$tmp/drive.log"
check missing 1 "$tool" track "$tmp/env.pca" "$tmp/nothing.log" && has missing err "nothing.log"
check not-pca 1 "$tool" track "$tmp/drive.log" "$tmp/drive.log"
check one-scan 1 "$tool" track "$tmp/env.pca" "$top_srcdir/tests/data/sim/box-scan.expected" &&
	has one-scan err "one scan"
: > "$tmp/empty.log"
check empty 1 "$tool" track "$tmp/env.pca" "$tmp/empty.log" && has empty err "holds no scan"
# Scans of another geometry (361 beams) are refused with the line.
"$sim" drive "$tmp/office.yaml" -o "$tmp/wide.log" --steps 3 >/dev/null 2>&1
check geometry 1 "$tool" track "$tmp/env.pca" "$tmp/wide.log" && has geometry err "wide.log:"
# A map that is not the one the PCA was built in.
sed 's/^origin:.*/origin: [1.0, 0.0, 0.0]/' "$tmp/office.yaml" > "$tmp/moved.yaml"
check other-world 1 "$tool" track --world "$tmp/moved.yaml" "$tmp/env.pca" "$tmp/drive.log" &&
	has other-world err "checksum"
check other-world-ok 0 "$tool" track -q --no-world-check --world "$tmp/moved.yaml" "$tmp/env.pca" \
	"$tmp/drive.log"

echo "track-cli: $n checks, $fails failed"
[ "$fails" = 0 ]
