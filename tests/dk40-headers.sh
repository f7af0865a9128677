#!/bin/sh
# The drivers/dk40 headers compile alone as C and C++, like the library's.
top=${top_srcdir:?}
EXTRA_HEADERS="$top/drivers/dk40/lm-*.h" \
EXTRA_INCLUDES="-I$top/drivers -I$top/drivers/dk40" \
	exec sh "$top/tests/headers.sh"
