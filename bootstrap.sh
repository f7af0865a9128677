#!/bin/sh
# Set up, build and run LasMap on Debian 12.
#   ./bootstrap.sh         install what is missing, build, run the demo
#   ./bootstrap.sh test    install what is missing, build, run every test
#                          (normal build, sanitizer build, make distcheck)
#                          and end with one line "N passed, N failed, N skipped"
set -eu
cd "$(dirname "$0")"
mode=${1:-demo}
case $mode in demo|test) ;; *) echo "usage: $0 [demo|test]" >&2; exit 2 ;; esac
jobs=$(nproc 2>/dev/null || echo 2)
as_root=""
[ "$(id -u)" = 0 ] || as_root=sudo

# ------------------------------------------------------------ packages
# One group per line: append a line for a new component.
pkgs="
build-essential g++ autoconf automake libtool autopoint gettext pkg-config
check libsubunit-dev
libopenblas-dev liblapacke-dev zlib1g-dev libyaml-dev libgs-dev
locales gzip
libi2c-dev kmod
protobuf-c-compiler libprotobuf-c-dev protobuf-compiler python3-protobuf
libsuitesparse-dev
libgtk-3-dev libgoocanvas-2.0-dev appstream desktop-file-utils
xvfb xauth dbus dbus-x11 at-spi2-core python3-dogtail imagemagick
"
missing=""
for p in $pkgs; do
	dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
		missing="$missing $p"
done
if [ -n "$missing" ]; then
	echo "== installing:$missing"
	# Wait for another apt (unattended upgrades, a second shell) to finish.
	$as_root apt-get -o DPkg::Lock::Timeout=600 update -q
	DEBIAN_FRONTEND=noninteractive $as_root apt-get -o DPkg::Lock::Timeout=600 \
		install -y -q --no-install-recommends $missing
fi

# The tests write files under a Spanish locale (',' decimals) and check
# that nothing changes: make sure that locale exists (without it those
# tests are skipped, and say so).
if [ "$mode" = test ] && ! locale -a 2>/dev/null | grep -qi '^es_ES\.utf-\?8$'; then
	echo "== generating the es_ES.UTF-8 locale"
	$as_root sed -i 's/^# *\(es_ES.UTF-8 UTF-8\)/\1/' /etc/locale.gen
	grep -q '^es_ES.UTF-8 UTF-8' /etc/locale.gen ||
		echo 'es_ES.UTF-8 UTF-8' | $as_root tee -a /etc/locale.gen >/dev/null
	$as_root locale-gen >/dev/null
fi

# ------------------------------------------------------------ helpers
t_start=$(date +%s)
say() { # message...
	el=$(($(date +%s) - t_start))
	printf '== [%d:%02d] %s\n' $((el / 60)) $((el % 60)) "$*"
}

# Configure (once) and build in a directory; output to DIR/build.log.
build() { # dir configure-args...
	dir=$1; shift
	mkdir -p "$dir"
	(cd "$dir" && { [ -f Makefile ] || ../configure -q "$@"; } &&
		make -s -j"$jobs") > "$dir/build.log" 2>&1
}

# make check in DIR, each test's result line as it finishes; the whole
# output in DIR/check.log. Returns make's status.
run_check() { # dir
	rm -f "$1/check.status"
	{ (cd "$1" && make -s -j"$jobs" check) 2>&1; echo $? > "$1/check.status"; } |
		tee "$1/check.log" |
		while IFS= read -r l; do
			case $l in PASS:*|FAIL:*|SKIP:*|ERROR:*|XPASS:*|XFAIL:*) say "  $l" ;; esac
		done
	return "$(cat "$1/check.status" 2>/dev/null || echo 1)"
}

# Every test of a tree: a Check suite counts its checks (and the checks it
# skipped, "skipped N"), any other test counts once by its result.
tally() { # dir -> prints "passed failed skipped"
	p=0 f=0 s=0 d=$1
	for trs in "$d"/tests/*.trs; do
		[ -f "$trs" ] || continue
		log=${trs%.trs}.log
		res=$(sed -n 's/^:test-result: //p' "$trs" | head -n 1)
		line=$(grep -E '^[0-9]+%: Checks: ' "$log" 2>/dev/null | tail -n 1 || true)
		if [ -n "$line" ]; then
			set -- $(echo "$line" | sed 's/[^0-9 ]//g')
			# "P%: Checks: N, Failures: F, Errors: E"; a skipped check
			# ended early and passed.
			k=$(sed -n 's/^.*: skipped \([0-9][0-9]*\) check.*/\1/p' "$log" | tail -n 1)
			k=${k:-0}
			p=$((p + $2 - $3 - $4 - k)); f=$((f + $3 + $4)); s=$((s + k))
			case $res in PASS|XFAIL|SKIP) ;; *) [ $(($3 + $4)) -gt 0 ] || f=$((f + 1)) ;; esac
		else
			k=$(sed -n 's/^.*: skipped \([0-9][0-9]*\) check.*/\1/p' "$log" | tail -n 1)
			s=$((s + ${k:-0}))
			case $res in
			PASS|XFAIL) p=$((p + 1)) ;;
			SKIP) s=$((s + 1)) ;;
			*) f=$((f + 1)) ;;
			esac
		fi
	done
	echo "$p $f $s"
}

# Each test's summary line (a Check suite's "Checks:" line, or a shell
# test's last line).
summaries() { # dir label
	say "results ($2)"
	for trs in "$1"/tests/*.trs; do
		[ -f "$trs" ] || continue
		log=${trs%.trs}.log
		name=$(basename "$log" .log)
		res=$(sed -n 's/^:test-result: //p' "$trs" | head -n 1)
		line=$(grep -E '^[0-9]+%: Checks: ' "$log" | tail -n 1 || true)
		skip=$(grep -E ': skipped [0-9]+ check' "$log" | tail -n 1 || true)
		[ -n "$line" ] || line=$(grep -v -e '^[[:space:]]*$' -e ' (exit status: [0-9]*)$' "$log" |
			sed -n '$p')
		printf '  %-5s %-24s %s%s\n' "$res" "$name" "$line" "${skip:+ ($skip)}"
	done
}

total_p=0 total_f=0 total_s=0
add() { total_p=$((total_p + $1)); total_f=$((total_f + $2)); total_s=$((total_s + $3)); }

finish() {
	say "done"
	echo "$total_p passed, $total_f failed, $total_s skipped"
	[ "$total_f" = 0 ]
	exit $?
}

# A phase that failed to build: its log's end, and one failure.
build_failed() { # dir
	tail -n 40 "$1/build.log"
	say "build FAILED in $1 (whole log: $1/build.log)"
	add 0 1 0
}

# After a tree's make check: its results, the failing logs, the counts.
report() { # dir label check-status
	summaries "$1" "$2"
	set -- "$1" "$2" "$3" $(tally "$1")
	say "$2: $4 passed, $5 failed, $6 skipped"
	if [ "$3" != 0 ] || [ "$5" != 0 ]; then
		say "FAILED ($2): test-suite.log follows"
		cat "$1/test-suite.log" 2>/dev/null || tail -n 60 "$1/check.log"
		[ "$5" != 0 ] || set -- "$1" "$2" "$3" "$4" 1 "$6"
	fi
	add "$4" "$5" "$6"
}

# Wait for a background job, saying every minute that it still runs.
wait_for() { # pid label -> its exit status
	while kill -0 "$1" 2>/dev/null; do
		n=0
		while [ $n -lt 60 ] && kill -0 "$1" 2>/dev/null; do sleep 1; n=$((n + 1)); done
		kill -0 "$1" 2>/dev/null && say "$2: still running"
	done
	st=0
	wait "$1" || st=$?
	return $st
}

if ! { [ -x configure ] && [ configure -nt configure.ac ]; }; then
	say "autogen.sh"
	./autogen.sh > autogen.log 2>&1 || {
		cat autogen.log; say "autogen.sh FAILED"
		[ "$mode" = test ] && { add 0 1 0; finish; }
		exit 1; }
fi

if [ "$mode" = demo ]; then
	say "building in _build"
	build _build || { build_failed _build; exit 1; }
	# The desktop application when there is a display to show it on,
	# else the command-line demo.
	if [ ! -x _build/ui/lasmap ]; then
		why="the desktop application was not built (no GTK 3 or GooCanvas 2)"
	elif [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
		why="no display (neither DISPLAY nor WAYLAND_DISPLAY is set)"
	elif ! _build/ui/lasmap --check-display 2>/dev/null; then
		why="the display ${WAYLAND_DISPLAY:-${DISPLAY:-}} cannot be opened"
	else
		echo "== starting the desktop application: lasmap --demo (a simulated robot)"
		exec _build/ui/lasmap --demo
	fi
	echo "== $why: running the command-line demo instead"
	exec sh data/demo.sh _build
fi

# ------------------------------------------------------------ test
# 1. The normal tree. 2. Its tests, while the sanitizer tree builds (tests
# wait on serial lines and timers: the cores have room). 3. The sanitizer
# tree's tests. 4. make distcheck. Steps 3 and 4 do not overlap: ASan
# tests of serial lines, timers and the GUI beside a whole second build
# and test run overloaded two cores until rates and deadlines slipped.
say "building in _build"
normal_ok=1
build _build || { build_failed _build; normal_ok=0; }

san_pid=""
say "building in _build-sanitizers (ASan + UBSan), in the background"
build _build-sanitizers --enable-sanitizers & san_pid=$!

if [ $normal_ok = 1 ]; then
	say "make check in _build"
	st=0
	run_check _build || st=$?
	report _build "normal build" $st
fi

san_ok=1
wait_for "$san_pid" "building _build-sanitizers" || { build_failed _build-sanitizers; san_ok=0; }

if [ $san_ok = 1 ]; then
	say "make check in _build-sanitizers"
	st=0
	run_check _build-sanitizers || st=$?
	report _build-sanitizers "ASan + UBSan build" $st
fi

dist_pid=""
if [ $normal_ok = 1 ]; then
	say "make distcheck (from _build)"
	(cd _build && make -s -j"$jobs" distcheck \
		DISTCHECK_CONFIGURE_FLAGS="--disable-dependency-tracking --enable-silent-rules" \
		> distcheck.log 2>&1) & dist_pid=$!
fi

if [ -n "$dist_pid" ]; then
	st=0
	wait_for "$dist_pid" "make distcheck" || st=$?
	grep -E '^# (TOTAL|PASS|SKIP|FAIL|ERROR):' _build/distcheck.log | tr '\n' ' ' |
		sed 's/^/  distcheck tests: /; s/ $/\n/'
	if [ $st = 0 ]; then
		say "make distcheck: passed"
		add 1 0 0
	else
		tail -n 60 _build/distcheck.log
		say "make distcheck FAILED (whole log: _build/distcheck.log)"
		add 0 1 0
	fi
fi
finish
