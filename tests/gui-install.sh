#!/bin/sh
# make install DESTDIR=...: the application, its desktop file (valid), its
# AppStream metainfo (valid under appstreamcli validate), its GSettings
# schema (compiles strictly) and its icon land where desktops look, with
# the Spanish translations merged into the desktop file and the metainfo.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
[ -x "$build/ui/lasmap" ] || { echo "SKIP: the desktop application is not built"; exit 77; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-install-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT INT TERM
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }

make -s -C "$build" install DESTDIR="$tmp/root" > "$tmp/install.log" 2>&1 ||
	{ cat "$tmp/install.log"; echo "FAIL make install"; exit 1; }
prefix=$(sed -n 's/^prefix = //p' "$build/Makefile")
datarootdir=$(sed -n 's/^datarootdir = //p' "$build/Makefile" | sed "s|\${prefix}|$prefix|")
bindir=$(sed -n 's/^bindir = //p' "$build/Makefile" | sed "s|\${exec_prefix}|$prefix|")
share=$tmp/root$datarootdir
id=org.lasmap.LasMap

[ -x "$tmp/root$bindir/lasmap" ] || fail "no $bindir/lasmap"
desktop=$share/applications/$id.desktop
metainfo=$share/metainfo/$id.metainfo.xml
schema=$share/glib-2.0/schemas/$id.gschema.xml
icon=$share/icons/hicolor/scalable/apps/$id.svg
for f in "$desktop" "$metainfo" "$schema" "$icon"; do
	[ -s "$f" ] || fail "not installed: ${f#$tmp/root}"
done
# With DESTDIR the schemas are left for the package's trigger to compile.
[ -e "$share/glib-2.0/schemas/gschemas.compiled" ] &&
	fail "gschemas.compiled installed under DESTDIR"

if command -v desktop-file-validate >/dev/null; then
	desktop-file-validate "$desktop" > "$tmp/dfv" 2>&1 ||
		{ fail "desktop-file-validate:"; cat "$tmp/dfv"; }
else
	echo "desktop-file-validate not found (desktop-file-utils): not validated"
fi
grep -q '^Exec=lasmap' "$desktop" || fail "the desktop file does not run lasmap"
grep -q '^Icon=org.lasmap.LasMap$' "$desktop" || fail "the desktop file names another icon"
grep -q '^Comment\[es\]=' "$desktop" || fail "no Spanish comment in the desktop file"

if command -v appstreamcli >/dev/null; then
	appstreamcli validate --no-net --pedantic "$metainfo" > "$tmp/asv" 2>&1 ||
		{ fail "appstreamcli validate:"; cat "$tmp/asv"; }
	# (the desktop id the metainfo launches is the one installed)
	grep -q "<launchable type=\"desktop-id\">$id.desktop</launchable>" "$metainfo" ||
		fail "the metainfo launches another desktop id"
else
	echo "appstreamcli not found (appstream): not validated"
fi
grep -q 'xml:lang="es"' "$metainfo" || fail "no Spanish in the metainfo"

mkdir -p "$tmp/schemas"
cp "$schema" "$tmp/schemas/"
glib-compile-schemas --strict --targetdir="$tmp/schemas" "$tmp/schemas" > "$tmp/gcs" 2>&1 ||
	{ fail "glib-compile-schemas --strict:"; cat "$tmp/gcs"; }
[ "$(GSETTINGS_SCHEMA_DIR=$tmp/schemas GSETTINGS_BACKEND=memory gsettings get $id grid-spacing 2>&1)" = 1 ] ||
	fail "the installed schema does not give grid-spacing 1"
grep -q '<svg' "$icon" || fail "the icon is not an SVG"

echo "gui-install: $fails failures"
[ "$fails" = 0 ]
