## PCA localization (issue 5): lasmap-pca, its tests, the evaluation
## and the benchmark.

bin_PROGRAMS += src/lasmap-pca
src_lasmap_pca_SOURCES = src/lasmap-pca.c src/pca-cli.h src/pca-locate-cli.c
src_lasmap_pca_CPPFLAGS = $(CLI_CPPFLAGS) $(ZLIB_CFLAGS)
src_lasmap_pca_LDADD = $(CLI_LIBS) $(ZLIB_LIBS)

PCA_BENCH_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests \
	-DTOP_SRCDIR=\"$(abs_top_srcdir)\"
PCA_BENCH_LIBS = lib/liblasmap/liblasmap-core.la $(CHECK_LIBS) -lm

PCA_SHELL_TESTS = tests/pca-cli.sh
EXTRA_DIST += $(PCA_SHELL_TESTS) bench/pca-eval.sh bench/pca-intel.sh

if HAVE_CHECK
check_PROGRAMS += tests/check_pca
TESTS += tests/check_pca
tests_check_pca_SOURCES = tests/check_pca.c tests/pca-sim.c tests/pca-sim.h
tests_check_pca_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_pca_CFLAGS = $(TEST_CFLAGS) $(ZLIB_CFLAGS)
tests_check_pca_LDADD = $(TEST_LIBS) $(ZLIB_LIBS)

## bench/pca-sim writes the scan sets of tests/pca-cli.sh and of
## bench/pca-eval.sh, so it is built with the tests.
check_PROGRAMS += bench/pca-sim
bench_pca_sim_SOURCES = bench/pca-sim.c tests/pca-sim.c tests/pca-sim.h \
	tests/test-util.c tests/test-util.h
bench_pca_sim_CPPFLAGS = $(PCA_BENCH_CPPFLAGS)
bench_pca_sim_CFLAGS = $(AM_CFLAGS) $(CHECK_CFLAGS)
bench_pca_sim_LDADD = $(PCA_BENCH_LIBS)

TESTS += $(PCA_SHELL_TESTS)
endif

## `make bench` runs bench/pca with the others (docs/BENCHMARKS.md).
LM_BENCHES += bench/pca
bench_pca_SOURCES = bench/pca.c tests/pca-sim.c tests/pca-sim.h \
	tests/test-util.c tests/test-util.h
bench_pca_CPPFLAGS = $(PCA_BENCH_CPPFLAGS)
bench_pca_CFLAGS = $(AM_CFLAGS) $(CHECK_CFLAGS) $(BLAS_CFLAGS)
bench_pca_LDADD = $(PCA_BENCH_LIBS) $(BLAS_LIBS)
