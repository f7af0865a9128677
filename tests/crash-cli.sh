#!/bin/sh
# Issue 15, items 1-3: far readings, overflowing estimates, empty inputs
# and failed writes end in a clear error (or a result), never in a crash,
# undefined behaviour, a huge allocation or a leak. The sanitizer build
# turns a leak or UB into a different exit status, which fails here.
set -u
bin="${top_builddir:?}/src"
data="${top_srcdir:?}/data"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-crash-XXXXXX") || exit 99
mnt=
trap '[ -n "$mnt" ] && umount "$mnt" 2>/dev/null; rm -rf "$tmp"' EXIT
fails=0 n=0

. "$top_srcdir/tests/cli-check.sh"

# A sanitizer's report (a leak, UB) counts as a failure whatever the exit
# status: LeakSanitizer exits 1, as the error would.
clean() { # name expected-status command...
	check "$@" || return 1
	if grep -qE 'Sanitizer|runtime error' "$tmp/$1.err"; then
		echo "FAIL $1: sanitizer report:"; cat "$tmp/$1.err"
		fails=$((fails + 1)); return 1
	fi
}

stderr_has() { # name text
	if ! grep -qF -- "$2" "$tmp/$1.err"; then
		echo "FAIL $1: stderr lacks '$2':"; cat "$tmp/$1.err"
		fails=$((fails + 1))
	fi
}

# A plain build may run under a memory limit, which catches an attempt
# to allocate hundreds of GB; ASan reserves terabytes of address space.
limit=
if ! grep -q -e '-fsanitize=address' "$top_builddir/Makefile"; then
	limit="ulimit -v 2000000;"
fi
limited() { # command... : run under the limit when there is one
	sh -c "$limit"' exec "$@"' sh "$@"
}

readings() { # first-reading : 361 readings, the first given, then walls
	awk -v f="$1" 'BEGIN { printf "%s", f;
		for (i = 1; i < 361; i++) printf " %.3f", 2 + (i % 90) / 60; print "" }'
}
robotlaser() { # max-range first-reading time
	printf 'ROBOTLASER1 0 -1.5707963 3.1415926 0.0087266 %s 0.01 0 361 %s 0 ' "$1" \
		"$(readings "$2")"
	printf '0 0 0 0 0 0 0 0 0.55 0.375 1000000 %s host %s\n' "$3" "$3"
}

# 1. Far but finite points and readings, in every input path.
echo '1e20 1e20' >"$tmp/far.txt"
# The room's second scan, declaring a huge maximum range, with one far
# reading: the reading is out of range and the rest still aligns.
far_room() { # first-reading
	echo 'POLAR 361 -90 0.5 1e308'
	tail -n +2 "$data/room-cur.scan" | awk -v f="$1" '{ $1 = f; print }'
}
far_room 1e20 >"$tmp/far.polar"
far_room 1e9 >"$tmp/far9.polar"
far_room 1e12 >"$tmp/far12.polar"
clean far-points 1 "$bin/lasmap-align" "$tmp/far.txt" "$data/room-ref.scan" &&
	stderr_has far-points "far.txt:1: the point lies beyond the 1000 m a scan can hold"
for f in far far9 far12; do
	for m in refined histogram; do
		# The far reading is out of range: the rest of the scan aligns,
		# in a bounded amount of memory.
		if clean "$f-$m" 0 limited "$bin/lasmap-align" --method "$m" \
			"$data/room-ref.scan" "$tmp/$f.polar"; then
			[ "$(wc -l <"$tmp/$f-$m.out")" = 1 ] ||
				{ echo "FAIL $f-$m: no result line"; fails=$((fails + 1)); }
		fi
		clean "$f-$m-ref" 0 limited "$bin/lasmap-align" --method "$m" \
			--projection-filter "$tmp/$f.polar" "$data/room-ref.scan"
	done
done
{ robotlaser 1e308 1e20 1.0; robotlaser 1e308 1e20 2.0; robotlaser 1e308 1e9 3.0; } \
	>"$tmp/far.log"
for mode in chain map; do
	if clean "map-$mode" 0 limited "$bin/lasmap-map" --mode "$mode" "$tmp/far.log" \
		-o "$tmp/far-$mode.traj"; then
		[ "$(wc -l <"$tmp/far-$mode.traj")" = 3 ] ||
			{ echo "FAIL map-$mode: not 3 poses"; fails=$((fails + 1)); }
	fi
done

# 2. An estimate whose shift overflows the histogram lags; an empty
#    trajectory.
clean estimate-1e19 1 "$bin/lasmap-align" --estimate 1e19 0 0 \
	"$data/room-ref.scan" "$data/room-cur.scan" &&
	stderr_has estimate-1e19 "the estimate (1e+19, 0) m lies beyond 100000 m"
clean estimate-1e5 1 "$bin/lasmap-align" --estimate 0 -1.5e5 0 --method histogram \
	"$data/room-ref.scan" "$data/room-cur.scan"
: >"$tmp/empty.traj"
clean eval-empty 1 "$bin/lasmap-eval" "$tmp/empty.traj" "$data/room-loop.relations" &&
	stderr_has eval-empty "no relation matches"

# 3. Leaks on the way out: localize an input with no scan; drive with
#    relations that cannot be written; grid onto a full disk.
clean grid 0 "$bin/lasmap-sim" grid "$top_srcdir/tests/data/sim/box.yaml" \
	-o "$tmp/box.lss" --step 1 --angle-step 60 --beams 181
clean pca 0 "$bin/lasmap-pca" build -q "$tmp/box.lss" -o "$tmp/box.pca" --eigens 3 \
	--world "$top_srcdir/tests/data/sim/box.yaml"
echo 'ODOM 0 0 0 0 0 0 1.0 host 1.0' >"$tmp/noscan.log"
clean localize-none 1 "$bin/lasmap-pca" localize "$tmp/box.pca" "$tmp/noscan.log" &&
	stderr_has localize-none "noscan.log holds no scan"
clean drive-relations 1 "$bin/lasmap-sim" drive "$top_srcdir/tests/data/sim/box.yaml" \
	-o "$tmp/drive.log" --steps 20 --relations "$tmp/missing/dir/r.txt" &&
	stderr_has drive-relations "cannot write the relations"
mkdir "$tmp/full"
if mount -t tmpfs -o size=64k tmpfs "$tmp/full" 2>/dev/null; then
	mnt="$tmp/full"
	clean grid-full 1 "$bin/lasmap-sim" grid "$top_srcdir/tests/data/sim/box.yaml" \
		-o "$tmp/full/box.lss" --step 0.25 --angle-step 10 &&
		stderr_has grid-full "cannot write the scan set"
	[ -z "$(ls "$tmp/full")" ] ||
		{ echo "FAIL grid-full: left $(ls "$tmp/full")"; fails=$((fails + 1)); }
	umount "$mnt" && mnt=
else
	echo "SKIP grid-full: cannot mount a tmpfs (needs root)"
fi

echo "$n checks, $fails failed"
[ "$fails" = 0 ]
