## drivers/sick: the SICK LMS 2xx driver and emulator (a convenience
## library the robot server links), the lms-emulator and lasmap-lms
## programs, their tests and the telegram fuzz target.

SICK_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/drivers/sick

noinst_LTLIBRARIES += drivers/sick/libsick.la
drivers_sick_libsick_la_SOURCES = \
	drivers/sick/b0.c \
	drivers/sick/emu-proto.c \
	drivers/sick/emu-room.c \
	drivers/sick/emu-sources.c \
	drivers/sick/emu.c \
	drivers/sick/lm-sick-b0.h \
	drivers/sick/lm-sick-emu-proto.h \
	drivers/sick/lm-sick-emu.h \
	drivers/sick/lm-sick-serial.h \
	drivers/sick/lm-sick-telegram.h \
	drivers/sick/lm-sick.h \
	drivers/sick/serial.c \
	drivers/sick/sick.c \
	drivers/sick/telegram.c
drivers_sick_libsick_la_CPPFLAGS = $(SICK_CPPFLAGS)
drivers_sick_libsick_la_CFLAGS = $(AM_CFLAGS) $(PTHREAD_CFLAGS)
drivers_sick_libsick_la_LIBADD = $(PTHREAD_LIBS) -lm

SICK_TEST_LIBS = drivers/sick/libsick.la $(TEST_LIBS) $(PTHREAD_LIBS)

if HAVE_CHECK
SICK_CHECKS = tests/check_sick_telegram tests/check_sick_lms
check_PROGRAMS += $(SICK_CHECKS)
TESTS += $(SICK_CHECKS)
tests_check_sick_lms_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_lms_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_lms_LDADD = $(SICK_TEST_LIBS)

tests_check_sick_telegram_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_telegram_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_telegram_LDADD = $(SICK_TEST_LIBS)
endif

if HAVE_CHECK
check_LTLIBRARIES += tests/libsicktu.la
tests_libsicktu_la_SOURCES = tests/sick-tu.c tests/sick-tu.h
tests_libsicktu_la_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_libsicktu_la_CFLAGS = $(TEST_CFLAGS)

SICK_PTY_CHECKS = tests/check_sick tests/check_sick_stream tests/check_sick_faults \
	tests/check_sick_world
check_PROGRAMS += $(SICK_PTY_CHECKS)
TESTS += $(SICK_PTY_CHECKS)
tests_check_sick_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_LDADD = tests/libsicktu.la $(SICK_TEST_LIBS)
tests_check_sick_stream_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_stream_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_stream_LDADD = tests/libsicktu.la $(SICK_TEST_LIBS)
tests_check_sick_faults_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_faults_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_faults_LDADD = tests/libsicktu.la $(SICK_TEST_LIBS)
tests_check_sick_world_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_world_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_world_LDADD = tests/libsicktu.la $(SICK_TEST_LIBS)
endif

bin_PROGRAMS += drivers/sick/lms-emulator drivers/sick/lasmap-lms
drivers_sick_lms_emulator_SOURCES = drivers/sick/lms-emulator.c
drivers_sick_lms_emulator_CPPFLAGS = $(CLI_CPPFLAGS) -I$(top_srcdir)/drivers/sick -I$(top_srcdir)/src
drivers_sick_lms_emulator_LDADD = drivers/sick/libsick.la $(CLI_LIBS) $(PTHREAD_LIBS)
drivers_sick_lasmap_lms_SOURCES = drivers/sick/lasmap-lms.c
drivers_sick_lasmap_lms_CPPFLAGS = $(CLI_CPPFLAGS) -I$(top_srcdir)/drivers/sick -I$(top_srcdir)/src
drivers_sick_lasmap_lms_LDADD = drivers/sick/libsick.la $(CLI_LIBS) $(PTHREAD_LIBS)

TESTS += tests/sick-cli.sh tests/sick-headers.sh
EXTRA_DIST += tests/sick-cli.sh tests/sick-headers.sh

## Benchmark (docs/BENCHMARKS.md): ./drivers/sick/sick-bench [SECONDS]
noinst_PROGRAMS += drivers/sick/sick-bench
drivers_sick_sick_bench_SOURCES = drivers/sick/sick-bench.c
drivers_sick_sick_bench_CPPFLAGS = $(SICK_CPPFLAGS)
drivers_sick_sick_bench_LDADD = drivers/sick/libsick.la lib/liblasmap/liblasmap-core.la \
	$(PTHREAD_LIBS) -lm
