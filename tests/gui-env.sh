# Sourced by the GUI tests (tests/gui-e2e.sh, tests/gui-shell.sh): finds
# the programs they drive and skips (77), saying why, when something the
# run needs is missing; then sets up what the application needs from the
# session. Sets $top, $build, $app, $lasmapd, $client.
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
for tool in xvfb-run:xvfb Xvfb:xvfb xauth:xauth dbus-run-session:dbus msgfmt:gettext; do
	command -v "${tool%%:*}" >/dev/null ||
		skip "${tool%%:*} not found (package ${tool#*:})"
done
[ -x /usr/libexec/at-spi-bus-launcher ] || skip "AT-SPI not installed (package at-spi2-core)"
/usr/bin/python3 -c 'import dogtail, pyatspi' 2>/dev/null ||
	skip "dogtail not importable by /usr/bin/python3 (package python3-dogtail)"
[ -f "$build/ui/gschemas.compiled" ] || skip "the GSettings schema was not compiled"

# Its compiled schema, settings kept in memory, the accessibility bridge on.
unset GTK_A11Y NO_AT_BRIDGE GTK_MODULES
GSETTINGS_SCHEMA_DIR=$build/ui
GSETTINGS_BACKEND=memory
# Under --enable-sanitizers: what GTK, fontconfig and the accessibility
# bridge keep until exit is no leak of ours, and LeakSanitizer would turn
# the application's exit status into 23.
ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0
export GSETTINGS_SCHEMA_DIR GSETTINGS_BACKEND ASAN_OPTIONS

# An X server of its own and a D-Bus session for one command.
in_session() { # timeout-s command...
	t=$1; shift
	timeout -k 10 "$t" xvfb-run -a -s "-screen 0 1280x900x24 -nolisten tcp" \
		dbus-run-session -- "$@"
}
