## PCA localization (issue 5): lasmap-pca, its tests, the evaluation
## and the benchmark.

PCA_BENCH_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests \
	-DTOP_SRCDIR=\"$(abs_top_srcdir)\"
PCA_BENCH_LIBS = lib/liblasmap/liblasmap-core.la $(CHECK_LIBS) -lm

## bench/pca-sim writes the scan sets of bench/pca-eval.sh.
EXTRA_PROGRAMS += bench/pca-sim
CLEANFILES += bench/pca-sim
bench_pca_sim_SOURCES = bench/pca-sim.c tests/pca-sim.c tests/pca-sim.h \
	tests/test-util.c tests/test-util.h
bench_pca_sim_CPPFLAGS = $(PCA_BENCH_CPPFLAGS)
bench_pca_sim_CFLAGS = $(AM_CFLAGS) $(CHECK_CFLAGS)
bench_pca_sim_LDADD = $(PCA_BENCH_LIBS)

bin_PROGRAMS += src/lasmap-pca
src_lasmap_pca_SOURCES = src/lasmap-pca.c src/pca-cli.h src/pca-locate-cli.c
src_lasmap_pca_CPPFLAGS = $(CLI_CPPFLAGS) $(ZLIB_CFLAGS)
src_lasmap_pca_LDADD = $(CLI_LIBS) $(ZLIB_LIBS)

PCA_SHELL_TESTS = tests/pca-cli.sh
EXTRA_DIST += $(PCA_SHELL_TESTS)

if HAVE_CHECK
check_PROGRAMS += tests/check_pca
TESTS += tests/check_pca
tests_check_pca_SOURCES = tests/check_pca.c tests/pca-sim.c tests/pca-sim.h
tests_check_pca_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_pca_CFLAGS = $(TEST_CFLAGS) $(ZLIB_CFLAGS)
tests_check_pca_LDADD = $(TEST_LIBS) $(ZLIB_LIBS)
endif
