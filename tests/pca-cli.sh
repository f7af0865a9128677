#!/bin/sh
# Golden-output and error tests of lasmap-pca, on a coarse grid of the
# office demo world (1 m, 10 degrees) made by bench/pca-sim.
# REGEN=1 rewrites the expected files (review them before committing).
set -u
tool="${top_builddir:?}/src/lasmap-pca"
sim="$top_builddir/bench/pca-sim"
data="${top_srcdir:?}/data"
gold="$top_srcdir/tests/data/pca"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-pca-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
fails=0 n=0

. "$top_srcdir/tests/cli-check.sh"
. "${top_srcdir:?}/tests/es-locale.sh"

same() { # name expected-file
	if ! cmp -s "$tmp/$1.out" "$2"; then
		echo "FAIL $1: output differs from $2"; diff "$2" "$tmp/$1.out"
		fails=$((fails + 1))
	fi
}

# Golden files hold numbers that BLAS rounding may move in the last
# printed digit (how the work is split depends on the processor): equal
# words, and numbers within 0.002 + 1e-4 of their size.
near() { # name expected-file
	if ! awk -v gold="$2" '
		function num(s) { return s ~ /^-?[0-9]+(\.[0-9]+)?$/ }
		{ if ((getline g < gold) <= 0) { bad = 1; exit }
		  n = split($0, a, /[ ,:{}\[\]"]+/); m = split(g, b, /[ ,:{}\[\]"]+/)
		  if (n != m) { bad = 1; exit }
		  for (i = 1; i <= n; i++) {
			if (num(a[i]) && num(b[i])) {
				d = a[i] - b[i]; if (d < 0) d = -d
				s = b[i] < 0 ? -b[i] : b[i]
				if (d > 2e-3 + 1e-4 * s) { bad = 1; exit }
			} else if (a[i] != b[i]) { bad = 1; exit }
		  } }
		END { if (!bad && (getline g < gold) > 0) bad = 1; exit bad }' "$tmp/$1.out"; then
		echo "FAIL $1: output differs from $2"; diff "$2" "$tmp/$1.out"
		fails=$((fails + 1))
	fi
}

golden() { # name args...
	name=$1; shift
	check "$name" 0 "$tool" "$@" || return 0
	if [ "${REGEN:-}" = 1 ]; then
		cp "$tmp/$name.out" "$gold/$name.expected"
	fi
	near "$name" "$gold/$name.expected"
}

has() { # name stream text
	if ! grep -qF -- "$3" "$tmp/$1.$2"; then
		echo "FAIL $1: $2 lacks '$3':"; cat "$tmp/$1.$2"
		fails=$((fails + 1))
	fi
}

# The sets: the grid, and four scans between its points with noise and
# people near the robot.
"$sim" grid "$data/office.yaml" "$tmp/grid.lss" --step 1 --heading 10 >/dev/null &&
"$sim" test "$data/office.yaml" "$tmp/test.lss" --count 4 --seed 3 --step 1 >/dev/null &&
"$sim" test "$data/office.yaml" "$tmp/test.txt" --count 4 --seed 3 --step 1 --text >/dev/null ||
	{ echo "FAIL: cannot make the scan sets"; exit 1; }

check build 0 "$tool" build "$tmp/grid.lss" -o "$tmp/env.pca" --variance 0.9 \
	--world "$data/office.yaml" &&
	{ has build out "scans:        6696 of 361 rays"; has build out "eigenvectors: 12 of 361";
	  has build out "world:        "; has build out "time:         covariance pass"; }
# The progress bar: on a terminal only.
[ ! -s "$tmp/build.err" ] || { echo "FAIL build: output on stderr without a terminal"; fails=$((fails + 1)); }
if command -v script >/dev/null 2>&1; then
	n=$((n + 1))
	script -qec "'$tool' build -q '$tmp/grid.lss' -o '$tmp/tty.pca' --eigens 3" /dev/null \
		> "$tmp/tty.out" 2>&1
	grep -q "covariance \[###" "$tmp/tty.out" && grep -q "projection \[###" "$tmp/tty.out" &&
		grep -q "6696/6696" "$tmp/tty.out" ||
		{ echo "FAIL progress: no progress bar on a terminal"; cat "$tmp/tty.out"; fails=$((fails + 1)); }
fi
check build-noworld 0 "$tool" build -q "$tmp/grid.lss" -o "$tmp/bare.pca" --eigens 5 &&
	[ ! -s "$tmp/build-noworld.out" ] ||
	{ echo "FAIL build-noworld: --quiet printed something"; fails=$((fails + 1)); }

# info: the recorded world's directory shown as @DATA@.
check info 0 "$tool" info "$tmp/env.pca" &&
	sed "s|$(cd "$data" && pwd)|@DATA@|" "$tmp/info.out" > "$tmp/info-rel.out" &&
	{ [ "${REGEN:-}" != 1 ] || cp "$tmp/info-rel.out" "$gold/info.expected"; } &&
	near info-rel "$gold/info.expected"
golden info-bare info "$tmp/bare.pca"

# localize: verified (the default) and plain, from a binary set, a text
# set and a CARMEN log of the same scans.
golden localize localize "$tmp/env.pca" "$tmp/test.lss"
check localize-text 0 "$tool" localize "$tmp/env.pca" "$tmp/test.txt" &&
	same localize-text "$tmp/localize.out"
awk '/^ranges/ { r = 1; next } /^poses/ { r = 0; p = 1; next }
	r { n = NF; line[++k] = ""; for (i = 1; i <= NF; i++)
		line[k] = line[k] " " ($i == "inf" ? "81.9" : $i) }
	p && NF == 3 { print "FLASER " n line[++j] " " $1 " " $2 " " $3 " " $1 " " $2 " " $3 " " j " test " j }' \
	"$tmp/test.txt" > "$tmp/test.log"
check localize-carmen 0 "$tool" localize "$tmp/env.pca" "$tmp/test.log" &&
	same localize-carmen "$tmp/localize.out"
golden localize-plain localize --method plain "$tmp/env.pca" "$tmp/test.lss"
golden localize-top localize --method plain --top 3 "$tmp/env.pca" "$tmp/test.lss"
golden localize-json localize --json --top 2 "$tmp/env.pca" "$tmp/test.lss"
# The distinct places and the ambiguity flag travel in the JSON.
check localize-places 0 "$tool" localize --json "$tmp/env.pca" "$tmp/test.lss" &&
	{ has localize-places out '"places": [{"x": '; has localize-places out '"ambiguous": ';
	  has localize-places out '"margin": '; }
# An ambiguity margin of 1 flags every answer with a second place, plainly.
check localize-ambiguous 0 "$tool" localize --ambiguity-margin 1 "$tmp/env.pca" "$tmp/test.lss" &&
	has localize-ambiguous out "# scan 0 is ambiguous: these places score within 1 of the best"
# The reference search, on this small world.
check localize-exhaustive 0 "$tool" localize --method exhaustive --exhaustive-keep 32 \
	"$tmp/env.pca" "$tmp/test.lss" &&
	[ "$(grep -vc '^#' "$tmp/localize-exhaustive.out")" = 4 ] ||
	{ echo "FAIL localize-exhaustive: not four answers"; fails=$((fails + 1)); }
check bad-penalty 2 "$tool" localize --ray-penalty -1 "$tmp/env.pca" "$tmp/test.lss" &&
	has bad-penalty err "--ray-penalty"
check localize-polar 0 "$tool" localize --method plain "$tmp/env.pca" "$data/room-cur.scan" &&
	[ "$(wc -l < "$tmp/localize-polar.out")" = 1 ] ||
	{ echo "FAIL localize-polar: not one line"; fails=$((fails + 1)); }
# The PCA file without a world: --world gives it.
check localize-world 0 "$tool" localize --world "$data/office.yaml" "$tmp/bare.pca" "$tmp/test.lss"

# The user's locale changes nothing, and its decimal comma is accepted.
if have_es; then
	check es 0 env LC_ALL=es_ES.UTF-8 "$tool" localize --occlusion 0,3 "$tmp/env.pca" "$tmp/test.lss" &&
		same es "$tmp/localize.out"
	check es-info 0 env LC_ALL=es_ES.UTF-8 "$tool" info "$tmp/bare.pca" &&
		same es-info "$tmp/info-bare.out"
else
	skip_es 2
fi

# eval: the share found and the median errors.
check eval 0 "$tool" eval "$tmp/env.pca" "$tmp/test.lss" &&
	{ has eval out "scans:         4"; has eval out "within 0.5 m and 10 deg: "; has eval out "median error:"; }
check eval-json 0 "$tool" eval --json --method plain "$tmp/env.pca" "$tmp/test.lss" &&
	has eval-json out '"method": "plain"'

# Files that cannot be used: exit 1, naming the file and what is wrong.
check missing 1 "$tool" info "$tmp/nope.pca" && has missing err "nope.pca"
cp "$tmp/env.pca" "$tmp/corrupt.pca"
printf 'X' | dd of="$tmp/corrupt.pca" bs=1 seek=3000 conv=notrunc 2>/dev/null
check corrupt 1 "$tool" localize "$tmp/corrupt.pca" "$tmp/test.lss" &&
	has corrupt err "corrupt.pca: offset" && has corrupt err "checksum mismatch"
head -c 5000 "$tmp/env.pca" > "$tmp/short.pca"
check truncated 1 "$tool" info "$tmp/short.pca" && has truncated err "short.pca: offset 5000: file truncated"
check not-pca 1 "$tool" info "$tmp/grid.lss" && has not-pca err "not a LasMap PCA file"
{ echo "POLAR 181 -90 1 8.191"; awk 'BEGIN { for (i = 0; i < 181; i++) printf "2.5 "; print "" }'; } > "$tmp/s181.scan"
check geometry 1 "$tool" localize "$tmp/env.pca" "$tmp/s181.scan" &&
	has geometry err "wrong geometry" && has geometry err "181 rays"
"$sim" grid "$data/office.yaml" "$tmp/other.lss" --step 3 --heading 90 >/dev/null
printf 'P2\n4 4\n255\n0 0 0 0\n0 254 254 0\n0 254 254 0\n0 0 0 0\n' > "$tmp/other.pgm"
check world-mismatch 1 "$tool" localize --world "$tmp/other.pgm" "$tmp/env.pca" "$tmp/test.lss" &&
	has world-mismatch err "is not the one the PCA was built in"
check no-world 1 "$tool" localize "$tmp/bare.pca" "$tmp/test.lss" && has no-world err "needs the world map"
check eval-not-set 2 "$tool" eval "$tmp/env.pca" "$data/room-cur.scan" && has eval-not-set err "not a scan set"

# Bad usage: exit 2.
check no-command 2 "$tool" && has no-command err "expected a command"
check bad-command 2 "$tool" frobnicate && has bad-command err "unknown command"
check no-output 2 "$tool" build "$tmp/grid.lss" && has no-output err "-o ENV.pca"
check both-rules 2 "$tool" build "$tmp/grid.lss" -o "$tmp/x.pca" --variance 0.9 --eigens 3
check bad-variance 2 "$tool" build "$tmp/grid.lss" -o "$tmp/x.pca" --variance 1.5 && has bad-variance err "--variance"
check bad-method 2 "$tool" localize --method best "$tmp/env.pca" "$tmp/test.lss" && has bad-method err "--method"
check bad-top 2 "$tool" localize --top 0 "$tmp/env.pca" "$tmp/test.lss"
check bad-trim 2 "$tool" eval --trim 0 "$tmp/env.pca" "$tmp/test.lss"
check bad-max-range 2 "$tool" build "$tmp/grid.lss" -o "$tmp/x.pca" --max-range -3 && has bad-max-range err "--max-range"
check bad-field-weight 2 "$tool" eval --field-weight 2 "$tmp/env.pca" "$tmp/test.lss" && has bad-field-weight err "--field-weight"
check one-arg 2 "$tool" localize "$tmp/env.pca"
[ ! -e "$tmp/x.pca" ] || { echo "FAIL: a refused build wrote a file"; fails=$((fails + 1)); }

# --help of every command: every option with its default.
check help 0 "$tool" --help && has help out "localize ENV.pca SCANS"
check help-build 0 "$tool" build --help && has help-build out "(default 0.99)" &&
	has help-build out "BLAS block (default 1024)" && has help-build out "read twice (default 1024)" &&
	has help-build out "(default 12)"
check help-localize 0 "$tool" localize --help && has help-localize out "(default 128)" &&
	has help-localize out "(default 4096)" && has help-localize out "(default 0.3; plain: 0)" &&
	has help-localize out "alignment alone (default 0.7)" &&
	has help-localize out "--ray-penalty" && has help-localize out "--ambiguity-margin" &&
	has help-localize out "plain|verified|exhaustive" &&
	has help-localize out "(default: verified)" && has help-localize out "(default 1)"
check help-eval 0 "$tool" eval --help && has help-eval out "(default 0.5 m)"

echo "lasmap-pca: $((n - fails)) of $n checks passed"
[ "$fails" = 0 ]
