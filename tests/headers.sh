#!/bin/sh
# Every public header must compile on its own, as C11 and as C++.
set -u
top=${top_srcdir:?}
status=0
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-headers-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
n=0
for h in "$top"/lib/liblasmap/lasmap.h "$top"/lib/liblasmap/lasmap/*.h ${EXTRA_HEADERS:-}; do
	[ -f "$h" ] || continue
	name=${h#"$top"/}
	inc=$(basename "$(dirname "$h")")/$(basename "$h")
	case $h in */liblasmap/lasmap.h) inc=lasmap.h ;; esac
	printf '#include <%s>\n#include <%s>\nint lm_header_test_dummy;\n' "$inc" "$inc" > "$tmp/t.c"
	if ! ${CC:-cc} -std=c11 -Wall -Wextra -Werror -fsyntax-only \
		-I"$top/lib/liblasmap" ${EXTRA_INCLUDES:-} "$tmp/t.c"; then
		echo "FAIL (C): $name"; status=1
	fi
	cp "$tmp/t.c" "$tmp/t.cc"
	if ! ${CXX:-c++} -Wall -Wextra -Werror -fsyntax-only \
		-I"$top/lib/liblasmap" ${EXTRA_INCLUDES:-} "$tmp/t.cc"; then
		echo "FAIL (C++): $name"; status=1
	fi
	n=$((n + 1))
done
echo "headers: $n checked alone as C and C++, status $status"
[ "$n" -gt 0 ] || exit 99
exit $status
