#!/bin/sh
# The committed demo world is what data/make-office draws.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-office-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
"$build/data/make-office" "$tmp" || { echo "office-world: make-office failed"; exit 1; }
status=0
for f in office.pgm office.yaml; do
	if ! cmp -s "$tmp/$f" "$top/data/$f"; then
		echo "office-world: data/$f differs from what data/make-office draws"
		status=1
	fi
done
echo "office-world: data/office.pgm and data/office.yaml checked, status $status"
exit $status
