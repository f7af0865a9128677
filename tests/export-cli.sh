#!/bin/sh
# lasmap-export against golden outputs (tests/data/export): the map
# description, the ROS and Stage exports (stdout, YAML, EPS, PGM), the
# same files under a Spanish locale, and the failure paths.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
tool="$build/src/lasmap-export"
data="$top/tests/data/export"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-export-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 99
cp "$data/room.lmap" room.lmap || exit 99
status=0
checks=0

fail() { echo "FAIL: $*"; status=1; }
. "${top_srcdir:?}/tests/es-locale.sh"
same() { # golden actual
	checks=$((checks + 1))
	cmp -s "$1" "$2" || { fail "$2 differs from $(basename "$1")"; diff "$1" "$2" | head -n 6; }
}
exits() { # expected-status command...
	want=$1; shift
	checks=$((checks + 1))
	"$@" >out.txt 2>err.txt
	got=$?
	[ "$got" = "$want" ] || { fail "exit $got, not $want: $*"; cat err.txt; }
}
says() { # file text
	checks=$((checks + 1))
	grep -qF -- "$2" "$1" || { fail "$1 lacks \"$2\":"; cat "$1"; }
}
absent() {
	checks=$((checks + 1))
	[ ! -e "$1" ] || fail "$1 should not exist"
}

LC_ALL=C
export LC_ALL
unset LASMAP_LIBGS

# The map and the image it would make.
exits 0 "$tool" room.lmap
same "$data/room-info.txt" out.txt

# ROS: PGM, EPS and the YAML named after the PGM.
exits 0 "$tool" room.lmap --format ros --pgm room.pgm --eps room.eps
same "$data/room-ros.txt" out.txt
same "$data/room-ros.yaml" room.yaml
same "$data/room-ros.eps" room.eps
same "$data/room-ros.pgm" room.pgm

# Occupancy walls: a ros PGM of the same size whose obstacles are a
# subset of the circles' (hits that outweigh the rays through the cell).
exits 0 "$tool" room.lmap --format ros --walls occupancy --pgm occ.pgm
says out.txt "occ.pgm: "
checks=$((checks + 1))
[ "$(wc -c < occ.pgm)" = "$(wc -c < room.pgm)" ] || fail "occ.pgm: not the size of room.pgm"
checks=$((checks + 1))
cmp -s occ.pgm room.pgm && fail "occ.pgm: the same pixels as the circles"
exits 2 "$tool" room.lmap --walls occupancy --pgm x.pgm
says err.txt "--walls=occupancy paints a ros PGM"
exits 2 "$tool" room.lmap --format ros --walls occupancy --pgm x.pgm --eps x.eps
exits 2 "$tool" room.lmap --format ros --walls thin --pgm x.pgm
says err.txt "'thin' is neither 'points' nor 'occupancy'"
absent x.eps

# Stage 1.3 at 4 cm: no YAML unless asked for.
exits 0 "$tool" room.lmap --resolution 0.04 --pgm stage.pgm
same "$data/room-stage.txt" out.txt
same "$data/room-stage.pgm" stage.pgm
absent stage.yaml

# The same files under a locale with decimal commas, where the user may
# type the resolution with a comma too.
if have_es; then
	mkdir es
	exits 0 env LC_ALL=es_ES.UTF-8 "$tool" room.lmap -f ros -r 0,05 \
		--pgm es/room.pgm --eps es/room.eps
	same room.pgm es/room.pgm
	same room.eps es/room.eps
	same room.yaml es/room.yaml
else
	skip_es 1
fi

# Ghostscript missing: a clear error, the previous files untouched.
cp room.pgm keep.pgm
exits 1 env LASMAP_LIBGS=/nonexistent/libgs.so.10 "$tool" room.lmap \
	--format ros --pgm keep.pgm --eps keep.eps
says err.txt "Ghostscript library /nonexistent/libgs.so.10 not found: install libgs10"
same room.pgm keep.pgm
absent keep.eps
absent keep.yaml

# A map file cut short names its line.
printf 'LASMAP-MAP 1\nSCANS 1\n' > cut.lmap
exits 1 "$tool" cut.lmap --pgm cut.pgm
says err.txt "cut.lmap:3: truncated: expected SCAN"
absent cut.pgm
exits 1 "$tool" missing.lmap
says err.txt "missing.lmap"

# Usage errors.
exits 2 "$tool"
exits 2 "$tool" room.lmap --format png --pgm x.pgm
says err.txt "'png' is neither 'stage' nor 'ros'"
exits 2 "$tool" room.lmap --resolution -1 --pgm x.pgm
exits 2 "$tool" room.lmap --resolution abc --pgm x.pgm
exits 2 "$tool" room.lmap --yaml x.yaml
exits 2 "$tool" room.lmap --no-such-option
absent x.pgm

# Every option is in --help.
exits 0 "$tool" --help
for o in pgm eps yaml format resolution margin point-radius free-range walls help version; do
	says out.txt "--$o"
done
exits 0 "$tool" --version
says out.txt "lasmap-export"

for f in *.tmp-* es/*.tmp-*; do
	[ -e "$f" ] && fail "temporary file left: $f"
done
echo "export-cli: $checks checks, status $status"
exit $status
