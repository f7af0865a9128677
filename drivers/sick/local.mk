## drivers/sick: the SICK LMS 2xx driver and emulator (a convenience
## library the robot server links), the lms-emulator and lasmap-lms
## programs, their tests and the telegram fuzz target.

SICK_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/drivers/sick

noinst_LTLIBRARIES += drivers/sick/libsick.la
drivers_sick_libsick_la_SOURCES = \
	drivers/sick/b0.c \
	drivers/sick/emu-proto.c \
	drivers/sick/emu-room.c \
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
SICK_CHECKS = tests/check_sick_telegram
check_PROGRAMS += $(SICK_CHECKS)
TESTS += $(SICK_CHECKS)

tests_check_sick_telegram_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_telegram_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_telegram_LDADD = $(SICK_TEST_LIBS)
endif

if HAVE_CHECK
check_LTLIBRARIES += tests/libsicktu.la
tests_libsicktu_la_SOURCES = tests/sick-tu.c tests/sick-tu.h
tests_libsicktu_la_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_libsicktu_la_CFLAGS = $(TEST_CFLAGS)

SICK_PTY_CHECKS = tests/check_sick tests/check_sick_stream
check_PROGRAMS += $(SICK_PTY_CHECKS)
TESTS += $(SICK_PTY_CHECKS)
tests_check_sick_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_LDADD = tests/libsicktu.la $(SICK_TEST_LIBS)
tests_check_sick_stream_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir)/drivers/sick
tests_check_sick_stream_CFLAGS = $(TEST_CFLAGS)
tests_check_sick_stream_LDADD = tests/libsicktu.la $(SICK_TEST_LIBS)
endif
