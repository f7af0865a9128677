#!/bin/sh
# bench/gui under Xvfb: the live-scan update with 100 photoscans on the
# canvas, in place (ours), in place without the layers' image, and
# re-created per scan (the baselines), one after the other in one run.   Usage: bench/gui.sh [BUILD_DIR] [ARGS...]
set -eu
build=${1:-_build}
[ $# -gt 0 ] && shift
prog=$build/bench/gui
[ -x "$prog" ] || { echo "bench/gui.sh: build it first: make -C $build bench/gui" >&2; exit 1; }
run() { if [ -n "${DISPLAY:-}" ]; then "$@"; else xvfb-run -a -s '-screen 0 1280x1024x24' "$@"; fi; }
for mode in inplace nocache recreate; do
	run "$prog" --mode "$mode" "$@"
done
