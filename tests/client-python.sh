#!/bin/sh
# A second-language client (issue 11, acceptance 2): the Python module is
# generated from lib/liblasmap/protocol/lasmap.proto with protoc into a
# temporary directory, and tests/client-python.py, written from the schema
# and docs/protocol.md alone, reads 10 scans from a real lasmapd --sim on
# a free port (with a token, and a wrong token refused first).
# Skipped (77) without /usr/bin/python3's protobuf module or protoc.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
python=/usr/bin/python3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-python-XXXXXX") || exit 99
server=$build/src/lasmapd/lasmapd
. "$top/tests/lasmapd-sim.sh"

command -v protoc >/dev/null || { echo "client-python: no protoc (package protobuf-compiler)"; exit 77; }
"$python" -c 'import google.protobuf' 2>/dev/null ||
	{ echo "client-python: no python3-protobuf"; exit 77; }
[ -x "$server" ] || { echo "client-python: lasmapd not built"; exit 77; }

protoc --python_out="$tmp" -I"$top/lib/liblasmap/protocol" \
	"$top/lib/liblasmap/protocol/lasmap.proto" || exit 99
printf 'python-test-token-0123456789\n' > "$tmp/token"
start_lasmapd --token-file "$tmp/token"

PYTHONPATH=$tmp "$python" "$top/tests/client-python.py" 127.0.0.1 "$port" \
	"$tmp/token" 10
status=$?
[ "$status" = 0 ] || { echo "lasmapd's log:"; cat "$tmp/lasmapd.log"; }
exit $status
