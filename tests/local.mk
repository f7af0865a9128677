## Tests: one Check program per module, plus shell tests (headers,
## symbols, command-line golden output).

TEST_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests \
	-DTOP_SRCDIR=\"$(abs_top_srcdir)\" -DTOP_BUILDDIR=\"$(abs_top_builddir)\"
TEST_CFLAGS = $(AM_CFLAGS) $(CHECK_CFLAGS)
TEST_LIBS = tests/libtestutil.la lib/liblasmap/liblasmap-core.la $(CHECK_LIBS) -lm

AM_TESTS_ENVIRONMENT = \
	top_srcdir='$(abs_top_srcdir)'; export top_srcdir; \
	top_builddir='$(abs_top_builddir)'; export top_builddir; \
	CC='$(CC)'; export CC; CXX='$(CXX)'; export CXX; \
	CK_DEFAULT_TIMEOUT=120; export CK_DEFAULT_TIMEOUT; \
	LASMAP_LOCALEDIR=/nonexistent-lasmap-locale; export LASMAP_LOCALEDIR; \
	LANGUAGE=; export LANGUAGE;

CHECK_SUITES = \
	tests/check_align \
	tests/check_carmen \
	tests/check_graph \
	tests/check_histogram \
	tests/check_io \
	tests/check_mapper \
	tests/check_pose \
	tests/check_read_ahead \
	tests/check_scan \
	tests/check_trajectory \
	tests/check_xcorr

SHELL_TESTS = \
	tests/align-cli.sh \
	tests/map-cli.sh \
	tests/po.sh \
	tests/sim-drive.sh \
	tests/headers.sh \
	tests/symbols.sh

EXTRA_DIST += $(SHELL_TESTS) tests/data tests/cli-check.sh

if HAVE_CHECK
check_LTLIBRARIES = tests/libtestutil.la
tests_libtestutil_la_SOURCES = tests/test-util.c tests/test-util.h \
	tests/scene.c tests/scene.h
tests_libtestutil_la_CPPFLAGS = $(TEST_CPPFLAGS)
tests_libtestutil_la_CFLAGS = $(TEST_CFLAGS)

check_PROGRAMS += $(CHECK_SUITES)
TESTS += $(CHECK_SUITES)

tests_check_align_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_align_CFLAGS = $(TEST_CFLAGS)
tests_check_align_LDADD = $(TEST_LIBS)
tests_check_carmen_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_carmen_CFLAGS = $(TEST_CFLAGS)
tests_check_carmen_LDADD = $(TEST_LIBS)
tests_check_graph_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_graph_CFLAGS = $(TEST_CFLAGS)
tests_check_graph_LDADD = $(TEST_LIBS)
tests_check_trajectory_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_trajectory_CFLAGS = $(TEST_CFLAGS)
tests_check_trajectory_LDADD = $(TEST_LIBS)
tests_check_histogram_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_histogram_CFLAGS = $(TEST_CFLAGS)
tests_check_histogram_LDADD = $(TEST_LIBS)
tests_check_io_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_io_CFLAGS = $(TEST_CFLAGS)
tests_check_io_LDADD = $(TEST_LIBS)
tests_check_mapper_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_mapper_CFLAGS = $(TEST_CFLAGS)
tests_check_mapper_LDADD = $(TEST_LIBS)
tests_check_pose_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_pose_CFLAGS = $(TEST_CFLAGS)
tests_check_pose_LDADD = $(TEST_LIBS)
## lasmap-map's reader thread (src/read-ahead.c), against a reader on
## the test's own thread.
tests_check_read_ahead_SOURCES = tests/check_read_ahead.c src/read-ahead.c src/read-ahead.h
tests_check_read_ahead_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_read_ahead_CFLAGS = $(TEST_CFLAGS) $(PTHREAD_CFLAGS)
tests_check_read_ahead_LDADD = $(TEST_LIBS) $(PTHREAD_LIBS)
tests_check_scan_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_scan_CFLAGS = $(TEST_CFLAGS)
tests_check_scan_LDADD = $(TEST_LIBS)
tests_check_xcorr_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_xcorr_CFLAGS = $(TEST_CFLAGS)
tests_check_xcorr_LDADD = $(TEST_LIBS)
else
TESTS += tests/no-check.sh
EXTRA_DIST += tests/no-check.sh
endif

TESTS += $(SHELL_TESTS)
