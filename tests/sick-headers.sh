#!/bin/sh
# The driver headers of drivers/sick compile on their own, as C and C++,
# like the library's.
top=${top_srcdir:?}
EXTRA_HEADERS=$(ls "$top"/drivers/sick/lm-sick*.h) \
EXTRA_INCLUDES="-I$top/drivers" exec sh "$top/tests/headers.sh"
