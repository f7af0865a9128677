#!/bin/sh
# Every symbol liblasmap exports, and every global its objects define,
# carries the lm_ prefix.
set -u
lib=lib/liblasmap/.libs/liblasmap.so
[ -f "$lib" ] || { echo "symbols: $lib not built"; exit 99; }
bad=$(nm -D --defined-only "$lib" | awk '$2 ~ /[TDBRW]/ {print $3}' |
	grep -v -e '^lm_' -e '^_init$' -e '^_fini$' -e '^_edata$' -e '^_end$' -e '^__bss_start$')
n=$(nm -D --defined-only "$lib" | grep -c ' T lm_')
objs=$(find lib drivers -path '*/.libs/*.o' 2>/dev/null)
[ -n "$objs" ] || { echo "symbols: no objects found"; exit 99; }
# (ASan's ODR indicators, __odr_asan.NAME, are named after their global.)
bad_obj=$(nm -g --defined-only $objs | awk 'NF == 3 {print $3}' | sed 's/^__odr_asan\.//' |
	grep -v '^lm_' | sort -u)
internal=$(nm -D --defined-only "$lib" | awk '{print $3}' | grep '^lm__' )
status=0
[ -z "$bad" ] || { echo "exported without lm_: $bad"; status=1; }
[ -z "$bad_obj" ] || { echo "global without lm_: $bad_obj"; status=1; }
[ -z "$internal" ] || { echo "internal lm__ symbols exported: $internal"; status=1; }
echo "symbols: $n exported functions, all lm_; objects checked: $(echo $objs | wc -w); status $status"
exit $status
