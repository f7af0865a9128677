#!/bin/sh
# Set up, build and run LasMap on Debian 12.
#   ./bootstrap.sh         install what is missing, build, run the demo
#   ./bootstrap.sh test    install what is missing, build, run every test
#                          (normal build, sanitizer build, make distcheck)
set -eu
cd "$(dirname "$0")"
mode=${1:-demo}
case $mode in demo|test) ;; *) echo "usage: $0 [demo|test]" >&2; exit 2 ;; esac
jobs=$(nproc 2>/dev/null || echo 2)

# ------------------------------------------------------------ packages
pkgs="build-essential g++ autoconf automake libtool autopoint gettext
pkg-config check libsubunit-dev libopenblas-dev liblapacke-dev zlib1g-dev
locales gzip libi2c-dev kmod libyaml-dev libgs-dev libsuitesparse-dev"
missing=""
for p in $pkgs; do
	dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
		missing="$missing $p"
done
if [ -n "$missing" ]; then
	echo "== installing:$missing"
	as_root=""
	[ "$(id -u)" = 0 ] || as_root=sudo
	$as_root apt-get update -q
	DEBIAN_FRONTEND=noninteractive $as_root apt-get install -y -q \
		--no-install-recommends $missing
fi

# The tests write files under a Spanish locale (',' decimals) and check
# that nothing changes: make sure that locale exists.
if [ "$mode" = test ] && ! locale -a 2>/dev/null | grep -qi '^es_ES\.utf-\?8$'; then
	echo "== generating the es_ES.UTF-8 locale"
	as_root=""
	[ "$(id -u)" = 0 ] || as_root=sudo
	$as_root sed -i 's/^# *\(es_ES.UTF-8 UTF-8\)/\1/' /etc/locale.gen
	grep -q '^es_ES.UTF-8 UTF-8' /etc/locale.gen ||
		echo 'es_ES.UTF-8 UTF-8' | $as_root tee -a /etc/locale.gen >/dev/null
	$as_root locale-gen
fi

# ------------------------------------------------------------ build
[ -x configure ] && [ configure -nt configure.ac ] || ./autogen.sh >/dev/null
build() { # dir configure-args...
	dir=$1; shift
	mkdir -p "$dir"
	echo "== building in $dir"
	if ! (cd "$dir" && { [ -f Makefile ] || ../configure -q "$@"; } &&
		make -s -j"$jobs") > "$dir/build.log" 2>&1; then
		tail -n 40 "$dir/build.log"
		echo "== build FAILED in $dir (whole log: $dir/build.log)"
		exit 1
	fi
}

summaries() { # dir label
	echo "== Check suites ($2)"
	for log in "$1"/tests/*.log; do
		[ -f "$log" ] || continue
		name=$(basename "$log" .log)
		line=$(grep -E '^[0-9]+%: Checks: ' "$log" | tail -n 1 || true)
		res=$(grep -E '^(PASS|FAIL|SKIP|ERROR|XFAIL|XPASS):? ' "$log.trs" 2>/dev/null |
			head -n 1 || true)
		[ -n "$line" ] || line=$(grep -E '^[a-z/ -]+: .*(status|passed|skipped)' "$log" | tail -n 1 || true)
		printf '  %-24s %s\n' "$name" "${line:-$(sed -n '$p' "$log")}"
	done
}

check() { # dir label
	if (cd "$1" && make -s -j"$jobs" check >/dev/null 2>&1); then
		summaries "$1" "$2"
	else
		summaries "$1" "$2"
		echo "== FAILED ($2): test-suite.log follows"
		cat "$1"/test-suite.log
		exit 1
	fi
}

if [ "$mode" = demo ]; then
	build _build
	exec sh data/demo.sh _build
fi

build _build
check _build "normal build"
build _build-sanitizers --enable-sanitizers
check _build-sanitizers "ASan + UBSan build"
echo "== make distcheck"
(cd _build && make -s -j"$jobs" distcheck > distcheck.log 2>&1) || {
	tail -n 60 _build/distcheck.log
	echo "== make distcheck FAILED (whole log: _build/distcheck.log)"; exit 1; }
echo "== all tests passed"
