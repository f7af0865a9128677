## The tracker (issue 14, item 2): the library object, `lasmap-pca
## track`, its tests and its benchmark.

lasmap_public_headers += lib/liblasmap/lasmap/tracker.h
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/pca/track-model.c \
	lib/liblasmap/pca/track-model.h \
	lib/liblasmap/pca/tracker.c
src_lasmap_pca_SOURCES += src/pca-track-cli.c

if HAVE_CHECK
check_PROGRAMS += tests/check_tracker
TESTS += tests/check_tracker
tests_check_tracker_SOURCES = tests/check_tracker.c tests/pca-sim.c tests/pca-sim.h
tests_check_tracker_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_tracker_CFLAGS = $(TEST_CFLAGS)
tests_check_tracker_LDADD = $(TEST_LIBS)
endif

## The uniform-cloud baseline (AMCL's way), run by bench/track.sh.
EXTRA_PROGRAMS += bench/track-uniform
CLEANFILES += bench/track-uniform
bench_track_uniform_SOURCES = bench/track-uniform.c
bench_track_uniform_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/lib/liblasmap $(LIBLASMAP_DIRS_CPPFLAGS)
bench_track_uniform_LDADD = lib/liblasmap/liblasmap-core.la -lm
EXTRA_DIST += bench/track.sh bench/track-score.awk

TESTS += tests/track-cli.sh
EXTRA_DIST += tests/track-cli.sh
