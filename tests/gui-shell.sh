#!/bin/sh
# The application shell end to end (tests/gui-shell.py): under Xvfb and a
# D-Bus session, against lasmapd --sim, driven through AT-SPI. Skipped
# (77), saying why, when there is no X server to start, no dogtail or no
# AT-SPI.
. "${top_srcdir:?}/tests/gui-env.sh"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-shell-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT INT TERM
LANG=C.UTF-8 LC_ALL= LANGUAGE= in_session 170 /usr/bin/python3 "$top/tests/gui-shell.py" \
	--app "$app" --lasmapd "$lasmapd" --client "$client" \
	--world "$top/data/office.yaml" --tmp "$tmp"
rc=$?
[ $rc -eq 0 ] || { echo "lasmap's log:"; cat "$tmp/lasmap.log" 2>/dev/null; }
exit $rc
