#!/bin/sh
# Files neither lost nor mixed (issue 15, items 5 to 11): devices, FIFOs
# and /dev/stdout written, never replaced; the emulator's --link never
# deletes a file; several outputs all or none; temporaries gone after
# SIGTERM/SIGHUP/SIGINT; the scanner restored when the reader of
# lasmap-lms goes away; inputs from pipes; and messages that say what is
# wrong, once.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
sim="$build/src/lasmap-sim"
map="$build/src/lasmap-map"
export_="$build/src/lasmap-export"
pca="$build/src/lasmap-pca"
align="$build/src/lasmap-align"
emu="$build/drivers/sick/lms-emulator"
lms="$build/drivers/sick/lasmap-lms"
world="$top/tests/data/sim/box.yaml"
pgm="$top/tests/data/sim/box.pgm"
log="$top/tests/data/carmen/intel-head.log"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-files-XXXXXX") || exit 99
pids=""
cleanup() {
	for p in $pids; do kill "$p" 2>/dev/null; done
	mountpoint -q "$tmp/full" 2>/dev/null && umount "$tmp/full"
	rm -rf "$tmp"
}
trap cleanup EXIT
n=0 fails=0
. "$top/tests/cli-check.sh"
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
says() { # name text: the command's stderr holds text
	grep -qF -- "$2" "$tmp/$1.err" || { fail "$1: stderr lacks \"$2\":"; cat "$tmp/$1.err"; }
}
lines() { # name count: stderr has exactly count lines
	[ "$(wc -l < "$tmp/$1.err")" = "$2" ] || { fail "$1: expected $2 line(s):"; cat "$tmp/$1.err"; }
}
no_temps() { # dir
	left=$(find "$1" -name '*.tmp-*' 2>/dev/null)
	[ -z "$left" ] || fail "temporaries left behind: $left"
}
LC_ALL=C
export LC_ALL
unset LASMAP_LIBGS
cd "$tmp" || exit 99
cp "$top/tests/data/export/room.lmap" room.lmap || exit 99

# ---- 5: non-regular targets are written, not replaced. Temporaries
# that cannot sit beside the target go to $TMPDIR.
mkdir stage || exit 99
TMPDIR=$tmp/stage
export TMPDIR
"$sim" scan "$world" --pose 0.5 0.5 0 -o ref.txt || exit 99
mkfifo fifo || exit 99
timeout 20 cat fifo > fifo.got &
check fifo-scan 0 "$sim" scan "$world" --pose 0.5 0.5 0 -o fifo
wait $!
[ -p fifo ] || fail "fifo-scan: the FIFO was replaced"
cmp -s ref.txt fifo.got || fail "fifo-scan: the reader did not get the scan"
# A scan set (its writer seeks back) and a PGM (Ghostscript writes it by
# name) reach a FIFO whole.
"$sim" grid "$world" -o ref.lss --angle-step 30 >/dev/null || exit 99
timeout 20 cat fifo > fifo.got &
check fifo-set 0 "$sim" grid "$world" -o fifo --angle-step 30
wait $!
[ -p fifo ] && cmp -s ref.lss fifo.got || fail "fifo-set: FIFO replaced or set differs"
"$export_" room.lmap --pgm ref.pgm >/dev/null || exit 99
timeout 20 cat fifo > fifo.got &
check fifo-pgm 0 "$export_" room.lmap --pgm fifo
wait $!
[ -p fifo ] && cmp -s ref.pgm fifo.got || fail "fifo-pgm: FIFO replaced or PGM differs"
[ -z "$(ls stage)" ] || fail "staged temporaries left: $(ls stage)"
# /dev/stdout is a descriptor: written, whether a pipe or a file. Our
# own link to /proc/self/fd/1 stands for it, so that a tool that still
# renamed over it would not replace the real /dev/stdout.
ln -s /proc/self/fd/1 stdout || exit 99
"$sim" scan "$world" --pose 0.5 0.5 0 -o stdout | cat > stdout.got
cmp -s ref.txt stdout.got || fail "stdout-pipe: the scan did not come out"
check stdout-file 0 "$sim" scan "$world" --pose 0.5 0.5 0 -o stdout
cmp -s ref.txt "$tmp/stdout-file.out" || fail "stdout-file: the scan did not come out"
[ -L stdout ] || fail "stdout: the link was replaced"
# A character device of our own (never the real /dev/null).
if mknod null c 1 3 2>/dev/null; then
	before=$(stat -c %F:%t:%T null)
	check chardev 0 "$sim" drive "$world" -o null --steps 20
	[ "$(stat -c %F:%t:%T null)" = "$before" ] || fail "chardev: null is now $(stat -c %F null)"
else
	echo "SKIP chardev: mknod needs root"
fi
# A link to a regular file stays a link; the file is replaced.
echo old > target.txt && ln -s target.txt link.txt
check link 0 "$sim" scan "$world" --pose 0.5 0.5 0 -o link.txt
[ -L link.txt ] && cmp -s ref.txt target.txt || fail "link: the link was replaced"

# ---- 6: lms-emulator --link never deletes someone's file.
echo precious > dev.link
check emu-link 1 "$emu" --link dev.link --duration 1
says emu-link "dev.link: already exists and is not a link to a pseudo-terminal"
[ "$(cat dev.link)" = precious ] || fail "emu-link: the file was replaced"

# ---- 7: all outputs or none.
echo old-pgm > k.pgm; echo old-eps > k.eps; mkdir yamldir
check export-dir 1 "$export_" room.lmap --pgm k.pgm --eps k.eps --yaml yamldir
says export-dir "yamldir: Is a directory"
[ "$(cat k.pgm k.eps)" = "old-pgm
old-eps" ] || fail "export-dir: k.pgm or k.eps replaced"
echo old-t > t.txt; echo old-m > m.lmap
check map-dir 1 "$map" -q "$log" -o t.txt --save-map m.lmap --map /nonexistent/m.pgm
says map-dir "/nonexistent/m.pgm: No such file or directory"
check map-gs 1 env LASMAP_LIBGS=/nonexistent/libgs.so "$map" -q "$log" -o t.txt \
	--save-map m.lmap --map m.pgm
says map-gs "Ghostscript library /nonexistent/libgs.so not found"
[ "$(cat t.txt m.lmap)" = "old-t
old-m" ] && [ ! -e m.pgm ] || fail "map: an output was written before the failure"
echo old-d > d.log
check drive-rel 1 "$sim" drive "$world" -o d.log --truth d.truth \
	--relations /nonexistent/d.rel --steps 20
says drive-rel "/nonexistent/d.rel: No such file or directory"
[ "$(cat d.log)" = old-d ] && [ ! -e d.truth ] || fail "drive-rel: an output was written"
check map-ok 0 "$map" -q "$log" -o t.txt --save-map m.lmap --map m.pgm
[ -s m.pgm ] && [ "$(cat t.txt)" != old-t ] || fail "map-ok: outputs not written"
no_temps .

# ---- 8: temporaries removed on SIGTERM, SIGHUP and SIGINT, and the
# signal is the exit status.
for sig in TERM:15 HUP:1 INT:2; do
	num=${sig#*:} sig=${sig%:*}
	mkdir "sig$sig"
	# A shell starts background jobs with SIGINT ignored: undo that.
	env --default-signal=INT "$sim" grid "$world" -o "sig$sig/big.lss" --step 0.1 \
		--angle-step 0.5 >/dev/null 2>&1 &
	p=$!
	i=0
	while [ -z "$(find "sig$sig" -name 'big.lss.tmp-*' -size +100k)" ] && [ $i -lt 100 ]; do
		sleep 0.1; i=$((i + 1))
	done
	[ $i -lt 100 ] || fail "sig$sig: the temporary never grew"
	kill -"$sig" $p
	wait $p
	st=$?
	[ $st -eq $((128 + num)) ] || fail "sig$sig: exit status $st"
	[ -z "$(ls "sig$sig")" ] || fail "sig$sig: left $(ls "sig$sig")"
done

# ---- 9: lasmap-lms | head: the scanner goes back to 9600 baud, stopped.
mkfifo emu.in || exit 99
sleep 30 > emu.in &
holder=$!
pids="$holder"
"$emu" --link "$tmp/lms" --duration 25 < emu.in > emu.out &
emu_pid=$!
pids="$pids $emu_pid"
i=0
while [ ! -e lms ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
status=$( { "$lms" -b 500000 -n 0 lms; echo $? > lms.status; } | head -c 3000 >/dev/null; cat lms.status)
[ "$status" = 141 ] || fail "lms-pipe: exit $status, expected 141 (SIGPIPE)"
echo stats > emu.in
i=0
while ! grep -q '^requests' emu.out && [ $i -lt 30 ]; do sleep 0.1; i=$((i + 1)); done
grep -q ' baud 9600 host_baud [0-9]* mode 0x25 ' emu.out ||
	{ fail "lms-pipe: the scanner was left streaming"; cat emu.out; }
kill $emu_pid $holder 2>/dev/null
wait $emu_pid 2>/dev/null
pids=""

# ---- 10: inputs through a pipe.
# (The world named: a set read from a pipe cannot be named as the
# world's file, as one read from its file is.)
"$pca" build ref.lss -o ref.pca --world "$world" >/dev/null || exit 99
cat ref.lss | "$pca" build /dev/stdin -o pipe.pca --world "$world" >/dev/null
cmp -s ref.pca pipe.pca || fail "pipe-set: the PCA of a piped binary set differs"
"$sim" grid "$world" -o set.txt --angle-step 30 >/dev/null || exit 99
gzip -c set.txt | "$pca" build /dev/stdin -o pipe2.pca --world "$world" >/dev/null
cmp -s ref.pca pipe2.pca || fail "pipe-text: the PCA of a piped gzip text set differs"
"$sim" scan "$pgm" --pose 0.5 0.5 0 > pgm.ref || exit 99
cat "$pgm" | "$sim" scan /dev/stdin --pose 0.5 0.5 0 > pgm.got
cmp -s pgm.ref pgm.got || fail "pipe-world: a PGM world through a pipe differs"
cat ref.txt | "$align" /dev/stdin ref.txt > align.got || fail "pipe-scan: exit $?"
"$pca" localize --world "$world" ref.pca ref.lss > loc.ref 2>/dev/null
cat ref.lss | "$pca" localize --world "$world" ref.pca /dev/stdin > loc.got 2>/dev/null
[ -s loc.ref ] && cmp -s loc.ref loc.got || fail "pipe-localize: differs"

# ---- 11: messages.
if mkdir full && mount -t tmpfs -o size=64k tmpfs full 2>/dev/null; then
	check full-text 1 "$sim" grid "$world" -o full/g.txt --angle-step 30
	says full-text "full/g.txt: No space left on device"
	check full-log 1 "$sim" drive "$world" -o full/d.log --steps 300
	says full-log "full/d.log: No space left on device"
	check full-pgm 1 "$export_" room.lmap --pgm full/k.pgm
	says full-pgm "full/k.pgm: Ghostscript failed"
	grep -q 'tmp-' "$tmp/full-pgm.err" && fail "full-pgm: the message names a temporary"
	[ -z "$(ls full)" ] || fail "full: left $(ls full)"
	umount full
else
	echo "SKIP full: cannot mount a tmpfs (needs root)"
fi
check yaml-dir 1 "$export_" room.lmap --format ros --pgm r.pgm --yaml /nonexistent/r.yaml
says yaml-dir "/nonexistent/r.yaml: No such file or directory"
check pca-world 1 "$pca" build ref.lss -o w.pca --world /nonexistent.yaml
says pca-world "/nonexistent.yaml: No such file or directory"
check world-dir 1 "$sim" scan . --pose 0 0 0
says world-dir ".: Is a directory"
printf 'POLAR 361 nan 0.5 8\n1\n' > nan.txt
check nan-start 1 "$align" nan.txt nan.txt
says nan-start "the start angle must be a finite number, not nan"
printf 'ROBOTLASER1 0 -1.5708 3.14159 0.0174533 80 0.01 0 5 1 2 3 nan 5 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 t h 0\n' > nan.log
check nan-carmen 1 "$map" nan.log -o nan.traj
says nan-carmen "reading 4 is not a number (nan)"
gzip -c ref.txt | head -c 10 > cut.gz
check gzip-cut 1 "$align" cut.gz ref.txt
says gzip-cut "cut.gz:1: the gzip data is cut short"
check window 2 "$align" -w 90 ref.txt ref.txt
says window "at least 0° and below 90° (not 90°)"
check bad-long 2 "$sim" grid --bogus
says bad-long "lasmap-sim: unknown or ambiguous option '--bogus'"
lines bad-long 2
check bad-arg 2 "$export_" room.lmap --pgm
says bad-arg "lasmap-export: option '--pgm' needs an argument"
lines bad-arg 2
check bad-short 2 "$lms" -Z x
says bad-short "lasmap-lms: unknown option '-Z'"
lines bad-short 2

echo "files-cli: $n commands, $fails failures"
[ $fails -eq 0 ]
