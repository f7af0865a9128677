## The fast decimal reader under lm__strtod (same doubles as strtod), and
## its test against strtod.
lib_liblasmap_liblasmap_core_la_SOURCES += lib/liblasmap/base/decimal.c

if HAVE_CHECK
check_PROGRAMS += tests/check_decimal
TESTS += tests/check_decimal
tests_check_decimal_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_decimal_CFLAGS = $(TEST_CFLAGS)
tests_check_decimal_LDADD = $(TEST_LIBS)
endif
