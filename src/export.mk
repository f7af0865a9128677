## Map export (issue 3): the lasmap-export tool and the tests of the map
## object and of the export (EPS, Ghostscript, YAML).

bin_PROGRAMS += src/lasmap-export
src_lasmap_export_SOURCES = src/lasmap-export.c
src_lasmap_export_CPPFLAGS = $(CLI_CPPFLAGS)
src_lasmap_export_LDADD = $(CLI_LIBS)

EXPORT_SHELL_TESTS = tests/export-cli.sh
EXTRA_DIST += $(EXPORT_SHELL_TESTS)

if HAVE_CHECK
EXPORT_SUITES = tests/check_map tests/check_export
check_PROGRAMS += $(EXPORT_SUITES)
TESTS += $(EXPORT_SUITES)

tests_check_map_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_map_CFLAGS = $(TEST_CFLAGS)
tests_check_map_LDADD = $(TEST_LIBS)
tests_check_export_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_export_CFLAGS = $(TEST_CFLAGS) $(YAML_CFLAGS)
tests_check_export_LDADD = $(TEST_LIBS) $(YAML_LIBS)
endif

TESTS += $(EXPORT_SHELL_TESTS)

## `make bench-export`: time the export of a 100,000-point map
## (docs/BENCHMARKS.md). Built with the tests so that it keeps compiling.
check_PROGRAMS += bench/bench-export
bench_bench_export_SOURCES = bench/bench-export.c
bench_bench_export_CPPFLAGS = $(CLI_CPPFLAGS) -I$(top_srcdir)/src
bench_bench_export_LDADD = $(CLI_LIBS)

.PHONY: bench-export
bench-export: bench/bench-export
	./bench/bench-export $(BENCH_MAP)
