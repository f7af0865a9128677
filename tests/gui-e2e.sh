#!/bin/sh
# The application end to end under Xvfb and a D-Bus session, against
# lasmapd --sim, driven through AT-SPI by tests/gui-e2e.py (dogtail): once
# in English and once under LANG=es_ES.UTF-8 with the menus found by
# their Spanish names. Skipped (77), saying why, when there is no X
# server to start, no dogtail or no AT-SPI.
. "${top_srcdir:?}/tests/gui-env.sh"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-gui-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT INT TERM
mkdir -p "$tmp/locale/es/LC_MESSAGES"
msgfmt -o "$tmp/locale/es/LC_MESSAGES/lasmap.mo" "$top/po/es.po" || exit 99

LASMAP_LOCALEDIR=$tmp/locale
export LASMAP_LOCALEDIR

fails=0
run() { # LANG lang-code
	start=$(date +%s)
	echo "== LANG=$1"
	LANG=$1 LC_ALL= LANGUAGE=$2 in_session 240 /usr/bin/python3 "$top/tests/gui-e2e.py" \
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
