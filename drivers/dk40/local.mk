## drivers/dk40: MD22 motor control over I2C (the DK-40 board's job in the
## original), with a simulated bus. A convenience library, not installed;
## link it together with lib/liblasmap/liblasmap-core.la (tests) or
## lib/liblasmap/liblasmap.la (programs).

DK40_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/drivers/dk40
DK40_LIBS = drivers/dk40/libdk40.la $(I2C_LIBS) $(PTHREAD_LIBS)

noinst_LTLIBRARIES += drivers/dk40/libdk40.la
drivers_dk40_libdk40_la_SOURCES = \
	drivers/dk40/drive-map.c \
	drivers/dk40/drive.c \
	drivers/dk40/i2c-linux.c \
	drivers/dk40/i2c-private.h \
	drivers/dk40/i2c.c \
	drivers/dk40/lm-drive.h \
	drivers/dk40/lm-i2c.h \
	drivers/dk40/lm-md22-sim.h \
	drivers/dk40/lm-md22.h \
	drivers/dk40/md22-sim.c \
	drivers/dk40/md22.c
drivers_dk40_libdk40_la_CPPFLAGS = $(DK40_CPPFLAGS)
drivers_dk40_libdk40_la_CFLAGS = $(AM_CFLAGS) $(PTHREAD_CFLAGS)

## Tests of drivers/dk40 (sources in tests/).
DK40_TEST_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/dk40
DK40_TEST_LIBS = tests/libtestutil.la $(DK40_LIBS) \
	lib/liblasmap/liblasmap-core.la $(CHECK_LIBS) -lm

if HAVE_CHECK
check_PROGRAMS += tests/check_dk40 tests/check_i2c_stub
TESTS += tests/check_dk40 tests/i2c-stub.sh
tests_check_dk40_CPPFLAGS = $(DK40_TEST_CPPFLAGS)
tests_check_dk40_CFLAGS = $(TEST_CFLAGS) $(PTHREAD_CFLAGS)
tests_check_dk40_LDADD = $(DK40_TEST_LIBS)
tests_check_i2c_stub_CPPFLAGS = $(DK40_TEST_CPPFLAGS)
tests_check_i2c_stub_CFLAGS = $(TEST_CFLAGS) $(PTHREAD_CFLAGS)
tests_check_i2c_stub_LDADD = $(DK40_TEST_LIBS)
endif
TESTS += tests/dk40-headers.sh
EXTRA_DIST += tests/i2c-stub.sh tests/i2c-stub-qemu.sh tests/dk40-headers.sh

## lasmap-motors: probe and drive an MD22 by hand (or the simulated one).
bin_PROGRAMS += src/lasmap-motors
src_lasmap_motors_SOURCES = src/lasmap-motors.c
src_lasmap_motors_CPPFLAGS = $(CLI_CPPFLAGS) -I$(top_srcdir)/drivers/dk40
src_lasmap_motors_LDADD = src/libcli.la $(DK40_LIBS) lib/liblasmap/liblasmap.la \
	$(LTLIBINTL) -lm
TESTS += tests/motors-cli.sh
EXTRA_DIST += tests/motors-cli.sh

## bench/dk40-deadman: how late the deadman's stop lands (docs/BENCHMARKS.md).
noinst_PROGRAMS += bench/dk40-deadman
bench_dk40_deadman_SOURCES = bench/dk40-deadman.c
bench_dk40_deadman_CPPFLAGS = $(DK40_CPPFLAGS)
bench_dk40_deadman_LDADD = $(DK40_LIBS) lib/liblasmap/liblasmap-core.la -lm
