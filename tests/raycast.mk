## Tests of world maps, ray casting, the LMS model, scan sets and
## lasmap-sim (issue 4).

RAYCAST_SUITES = \
	tests/check_lms \
	tests/check_raycast \
	tests/check_scanset \
	tests/check_world

RAYCAST_SHELL_TESTS = \
	tests/office-world.sh

EXTRA_DIST += $(RAYCAST_SHELL_TESTS)
TESTS += $(RAYCAST_SHELL_TESTS)

if HAVE_CHECK
check_PROGRAMS += $(RAYCAST_SUITES)
TESTS += $(RAYCAST_SUITES)

tests_check_scanset_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_scanset_CFLAGS = $(TEST_CFLAGS) $(ZLIB_CFLAGS)
tests_check_scanset_LDADD = $(TEST_LIBS) $(ZLIB_LIBS)

tests_check_lms_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_lms_CFLAGS = $(TEST_CFLAGS)
tests_check_lms_LDADD = $(TEST_LIBS)
tests_check_raycast_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_raycast_CFLAGS = $(TEST_CFLAGS)
tests_check_raycast_LDADD = $(TEST_LIBS)
tests_check_world_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_world_CFLAGS = $(TEST_CFLAGS)
tests_check_world_LDADD = $(TEST_LIBS)
endif
