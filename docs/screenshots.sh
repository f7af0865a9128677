#!/bin/sh
# Make the README's screenshots (docs/screenshot-*.png) of the built
# application under Xvfb: ./docs/screenshots.sh [BUILDDIR] (default _build).
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$top/_build}" && pwd)
lasmapd=${LASMAPD:-$build/src/lasmapd}
[ -f "$lasmapd" ] && [ -x "$lasmapd" ] || lasmapd=$build/src/lasmapd/lasmapd
for t in xvfb-run dbus-run-session import; do
	command -v $t >/dev/null || { echo "$0: $t is needed (xvfb, dbus, imagemagick)" >&2; exit 1; }
done
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-shots-XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
unset GTK_A11Y NO_AT_BRIDGE GTK_MODULES
# A window of 1200 x 800, from settings of the run's own.
mkdir -p "$tmp/config/glib-2.0/settings"
printf '[org/lasmap/LasMap]\nwindow-size=(1200, 800)\n' > "$tmp/config/glib-2.0/settings/keyfile"
XDG_CONFIG_HOME=$tmp/config GSETTINGS_SCHEMA_DIR=$build/ui GSETTINGS_BACKEND=keyfile \
	LANG=C.UTF-8 LANGUAGE=en \
	timeout -k 10 300 xvfb-run -a -s "-screen 0 1280x900x24 -nolisten tcp" \
	dbus-run-session -- /usr/bin/python3 "$top/docs/screenshots.py" \
	--app "$build/ui/lasmap" --lasmapd "$lasmapd" --world "$top/data/office.yaml" \
	--out "$top/docs" --tmp "$tmp"
