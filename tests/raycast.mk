## Tests of world maps, ray casting, the LMS model, scan sets and
## lasmap-sim (issue 4).

RAYCAST_SUITES = \
	tests/check_scanset

if HAVE_CHECK
check_PROGRAMS += $(RAYCAST_SUITES)
TESTS += $(RAYCAST_SUITES)

tests_check_scanset_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_scanset_CFLAGS = $(TEST_CFLAGS) $(ZLIB_CFLAGS)
tests_check_scanset_LDADD = $(TEST_LIBS) $(ZLIB_LIBS)
endif
