#!/bin/sh
# The application shell end to end (tests/gui-shell.py): under Xvfb and a
# D-Bus session, against lasmapd --sim, driven through AT-SPI. Skipped
# (77), saying why, when there is no X server to start, no dogtail or no
# AT-SPI.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
skip() { echo "SKIP: $*"; exit 77; }

app=$build/ui/lasmap
[ -x "$app" ] || skip "ui/lasmap was not built"
lasmapd=$build/src/lasmapd/lasmapd
[ -f "$lasmapd" ] && [ -x "$lasmapd" ] || skip "lasmapd was not built"
client=$build/src/lasmap-client
[ -x "$client" ] || skip "lasmap-client was not built"
command -v xvfb-run >/dev/null || skip "xvfb-run not found (package xvfb)"
command -v xauth >/dev/null || skip "xauth not found (package xauth)"
command -v dbus-run-session >/dev/null || skip "dbus-run-session not found (package dbus)"
[ -x /usr/libexec/at-spi-bus-launcher ] || skip "AT-SPI not installed (package at-spi2-core)"
/usr/bin/python3 -c 'import dogtail, pyatspi' 2>/dev/null ||
	skip "dogtail not importable by /usr/bin/python3 (package python3-dogtail)"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-shell-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT INT TERM
unset GTK_A11Y NO_AT_BRIDGE GTK_MODULES
GSETTINGS_SCHEMA_DIR=$build/ui
GSETTINGS_BACKEND=memory
# (leaks in GTK's and fontconfig's caches are not the program's)
ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0
export GSETTINGS_SCHEMA_DIR GSETTINGS_BACKEND ASAN_OPTIONS
LANG=C.UTF-8 LC_ALL= LANGUAGE= timeout -k 10 170 \
	xvfb-run -a -s "-screen 0 1280x900x24 -nolisten tcp" \
	dbus-run-session -- /usr/bin/python3 "$top/tests/gui-shell.py" \
	--app "$app" --lasmapd "$lasmapd" --client "$client" \
	--world "$top/data/office.yaml" --tmp "$tmp"
rc=$?
[ $rc -eq 0 ] || { echo "lasmap's log:"; cat "$tmp/lasmap.log" 2>/dev/null; }
exit $rc
