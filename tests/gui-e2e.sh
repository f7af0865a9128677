#!/bin/sh
# The application end to end under Xvfb and a D-Bus session, against
# lasmapd --sim, driven through AT-SPI by tests/gui-e2e.py (dogtail): once
# in English and once under LANG=es_ES.UTF-8 with the menus found by
# their Spanish names. Skipped (77), saying why, when there is no X
# server to start, no dogtail or no AT-SPI.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}

skip() { echo "SKIP: $*"; exit 77; }

app=$build/ui/lasmap
[ -x "$app" ] || skip "ui/lasmap was not built"
lasmapd=
for p in "$build/src/lasmapd" "$build/src/lasmapd/lasmapd"; do
	[ -f "$p" ] && [ -x "$p" ] && { lasmapd=$p; break; }
done
[ -n "$lasmapd" ] || skip "lasmapd was not built"
command -v xvfb-run >/dev/null || skip "xvfb-run not found (package xvfb)"
command -v Xvfb >/dev/null || skip "Xvfb not found (package xvfb)"
command -v xauth >/dev/null || skip "xauth not found (package xauth)"
command -v dbus-run-session >/dev/null || skip "dbus-run-session not found (package dbus)"
command -v msgfmt >/dev/null || skip "msgfmt not found (package gettext)"
[ -x /usr/libexec/at-spi-bus-launcher ] || skip "AT-SPI not installed (package at-spi2-core)"
/usr/bin/python3 -c 'import dogtail, pyatspi' 2>/dev/null ||
	skip "dogtail not importable by /usr/bin/python3 (package python3-dogtail)"
[ -f "$build/ui/gschemas.compiled" ] || skip "the GSettings schema was not compiled"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-gui-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT INT TERM
mkdir -p "$tmp/locale/es/LC_MESSAGES"
msgfmt -o "$tmp/locale/es/LC_MESSAGES/lasmap.mo" "$top/po/es.po" || exit 99

# What the application needs from the session: its compiled schema,
# settings kept in memory, the accessibility bridge on.
unset GTK_A11Y NO_AT_BRIDGE GTK_MODULES
GSETTINGS_SCHEMA_DIR=$build/ui
GSETTINGS_BACKEND=memory
LASMAP_LOCALEDIR=$tmp/locale
export GSETTINGS_SCHEMA_DIR GSETTINGS_BACKEND LASMAP_LOCALEDIR
# Under --enable-sanitizers: what GTK, fontconfig and the accessibility
# bridge keep until exit is no leak of ours, and LeakSanitizer would turn
# the application's exit status into 23.
ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0
export ASAN_OPTIONS

fails=0
run() { # LANG lang-code
	start=$(date +%s)
	echo "== LANG=$1"
	LANG=$1 LC_ALL= LANGUAGE=$2 timeout -k 10 240 \
		xvfb-run -a -s "-screen 0 1280x900x24 -nolisten tcp" \
		dbus-run-session -- /usr/bin/python3 "$top/tests/gui-e2e.py" \
		--app "$app" --lasmapd "$lasmapd" --world "$top/data/office.yaml" \
		--localedir "$tmp/locale" --lang "$2" --out "$tmp/out-$2"
	rc=$?
	echo "== LANG=$1: status $rc in $(( $(date +%s) - start )) s"
	[ $rc -eq 0 ] || fails=$((fails + 1))
}

run C.UTF-8 en
if locale -a 2>/dev/null | grep -qi '^es_ES\.utf-\?8$'; then
	run es_ES.UTF-8 es
else
	echo "SKIP: the es_ES.UTF-8 locale is not installed (package locales): Spanish run skipped"
fi
[ $fails -eq 0 ]
