## lasmapd: the robot server (issue 11). It builds protocol messages
## itself, so it links liblasmap's convenience library (the generated
## protobuf-c symbols are hidden in the shared one).

LASMAPD_CPPFLAGS = $(CLI_CPPFLAGS) $(PROTO_CPPFLAGS) \
	-I$(top_srcdir)/src -I$(top_srcdir)/drivers/sick -I$(top_srcdir)/drivers/dk40 \
	-DLMD_SRCDATADIR=\"$(abs_top_srcdir)/data\" -DLMD_BUILDDIR=\"$(abs_top_builddir)\" \
	-DLMD_PKGDATADIR=\"$(pkgdatadir)\"
LASMAPD_LIBS = src/lasmapd/liblasmapd.la src/libcli.la drivers/sick/libsick.la $(DK40_LIBS) \
	lib/liblasmap/liblasmap-core.la $(PROTOBUF_C_LIBS) $(LTLIBINTL) $(PTHREAD_LIBS) -lm

## Everything but main(), so that the tests and the fuzz target link the
## same server.
noinst_LTLIBRARIES += src/lasmapd/liblasmapd.la
src_lasmapd_liblasmapd_la_SOURCES = \
	src/lasmapd/broadcast.c \
	src/lasmapd/clock.h \
	src/lasmapd/laser.c \
	src/lasmapd/laser.h \
	src/lasmapd/log.c \
	src/lasmapd/log.h \
	src/lasmapd/motors.c \
	src/lasmapd/motors.h \
	src/lasmapd/outq.c \
	src/lasmapd/outq.h \
	src/lasmapd/server.c \
	src/lasmapd/server.h \
	src/lasmapd/session.c \
	src/lasmapd/settings.c \
	src/lasmapd/settings.h \
	src/lasmapd/sim-control.c \
	src/lasmapd/sim-robot.c \
	src/lasmapd/sim-robot.h \
	src/lasmapd/token.c \
	src/lasmapd/token.h
src_lasmapd_liblasmapd_la_CPPFLAGS = $(LASMAPD_CPPFLAGS)
src_lasmapd_liblasmapd_la_CFLAGS = $(AM_CFLAGS) $(PTHREAD_CFLAGS)
# The convenience libraries' objects need the generated header first.
$(src_lasmapd_liblasmapd_la_OBJECTS): lib/liblasmap/protocol/lasmap.pb-c.h

bin_PROGRAMS += src/lasmapd/lasmapd
src_lasmapd_lasmapd_SOURCES = src/lasmapd/main.c
src_lasmapd_lasmapd_CPPFLAGS = $(LASMAPD_CPPFLAGS)
src_lasmapd_lasmapd_CFLAGS = $(AM_CFLAGS) $(PTHREAD_CFLAGS)
src_lasmapd_lasmapd_LDADD = $(LASMAPD_LIBS)

## The systemd unit and the example configuration (README, "Running on
## the robot"). The unit goes under $(prefix)/lib/systemd/system, which is
## systemd's directory for a /usr prefix.
lasmapdconfdir = $(sysconfdir)/lasmap
dist_lasmapdconf_DATA = data/lasmapd/lasmapd.conf.example
systemdunitdir = $(prefix)/lib/systemd/system
nodist_systemdunit_DATA = data/lasmapd/lasmapd.service
EXTRA_DIST += data/lasmapd/lasmapd.service.in
CLEANFILES += data/lasmapd/lasmapd.service
data/lasmapd/lasmapd.service: $(srcdir)/data/lasmapd/lasmapd.service.in Makefile
	$(AM_V_GEN)$(MKDIR_P) data/lasmapd && \
	sed -e 's|@bindir[@]|$(bindir)|g' -e 's|@sysconfdir[@]|$(sysconfdir)|g' \
		$(srcdir)/data/lasmapd/lasmapd.service.in > $@.tmp && mv $@.tmp $@

## Tests (tests/): the command line and configuration.
TESTS += tests/lasmapd-cli.sh
EXTRA_DIST += tests/lasmapd-cli.sh

## The fuzz target of the server's connection handling. `make check`
## replays its corpus (fuzz/corpus-lasmapd) under the normal compiler (and
## ASan/UBSan in the sanitizer build); `make fuzz-lasmapd` builds the
## libFuzzer binary with clang, to run e.g.
##   ./fuzz/fuzz_lasmapd_conn -max_total_time=600 work fuzz/corpus-lasmapd
check_PROGRAMS += tests/check_lasmapd_fuzz
tests_check_lasmapd_fuzz_SOURCES = fuzz/replay.c fuzz/fuzz_lasmapd_conn.c
tests_check_lasmapd_fuzz_CPPFLAGS = $(LASMAPD_CPPFLAGS) -I$(top_srcdir)/src/lasmapd -DTOP_SRCDIR=\"$(abs_top_srcdir)\" \
	-DFUZZ_CORPUS=\"$(abs_top_srcdir)/fuzz/corpus-lasmapd\" -DFUZZ_ONE_TARGET=\"lasmapd_conn\" -I$(top_srcdir)/fuzz
tests_check_lasmapd_fuzz_CFLAGS = $(AM_CFLAGS) $(PTHREAD_CFLAGS)
tests_check_lasmapd_fuzz_LDADD = $(LASMAPD_LIBS)
TESTS += tests/check_lasmapd_fuzz
EXTRA_DIST += fuzz/corpus-lasmapd fuzz/make-lasmapd-seeds.c

fuzz_lasmapd_sources = fuzz/fuzz_lasmapd_conn.c src/lasmapd/server.c src/lasmapd/session.c \
	src/lasmapd/broadcast.c src/lasmapd/outq.c src/lasmapd/token.c \
	lib/liblasmap/protocol/protocol.c lib/liblasmap/protocol/protocol-reader.c lib/liblasmap/protocol/protocol-scan.c \
	lib/liblasmap/protocol/protocol-names.c
fuzz-lasmapd: fuzz/fuzz_lasmapd_conn
fuzz/fuzz_lasmapd_conn: $(fuzz_lasmapd_sources:%=$(srcdir)/%) src/lasmapd/liblasmapd.la \
		lib/liblasmap/liblasmap-core.la
	@mkdir -p fuzz
	$(AM_V_CCLD)$(FUZZ_CC) $(FUZZ_CFLAGS) -I$(top_builddir) -I$(top_builddir)/lib/liblasmap/protocol \
		-I$(top_srcdir)/lib/liblasmap $(LIBLASMAP_DIRS_CPPFLAGS) -I$(top_srcdir)/src -I$(top_srcdir)/src/lasmapd \
		-I$(top_srcdir)/drivers/sick -I$(top_srcdir)/drivers/dk40 $(PROTOBUF_C_CFLAGS) \
		-DLOCALEDIR=\"$(localedir)\" -o $@ $(fuzz_lasmapd_sources:%=$(srcdir)/%) \
		lib/liblasmap/protocol/lasmap.pb-c.c \
		src/lasmapd/.libs/liblasmapd.a src/.libs/libcli.a drivers/sick/.libs/libsick.a \
		drivers/dk40/.libs/libdk40.a lib/liblasmap/.libs/liblasmap-core.a \
		$(PROTOBUF_C_LIBS) $(I2C_LIBS) $(BLAS_LIBS) $(LAPACKE_LIBS) $(ZLIB_LIBS) \
		$(YAML_LIBS) $(DL_LIBS) $(LIBINTL) -pthread -lm
## The seeds: sessions a client could send (fuzz/make-lasmapd-seeds.c).
fuzz-lasmapd-seeds: lib/liblasmap/liblasmap-core.la
	$(AM_V_CCLD)$(CC) -I$(top_builddir) -I$(top_builddir)/lib/liblasmap/protocol \
		-I$(top_srcdir)/lib/liblasmap $(LIBLASMAP_DIRS_CPPFLAGS) $(PROTOBUF_C_CFLAGS) -o fuzz/make-lasmapd-seeds \
		$(srcdir)/fuzz/make-lasmapd-seeds.c lib/liblasmap/.libs/liblasmap-core.a \
		$(PROTOBUF_C_LIBS) $(BLAS_LIBS) $(LAPACKE_LIBS) $(ZLIB_LIBS) $(YAML_LIBS) \
		$(DL_LIBS) -pthread -lm
	./fuzz/make-lasmapd-seeds $(srcdir)/fuzz/corpus-lasmapd
CLEANFILES += fuzz/fuzz_lasmapd_conn fuzz/make-lasmapd-seeds
.PHONY: fuzz-lasmapd fuzz-lasmapd-seeds

## Integration tests: the real lasmapd --sim over TCP, with the client
## library (tests/lasmapd-tu.c starts and stops the server).
if HAVE_CHECK
LASMAPD_CHECKS = tests/check_lasmapd tests/check_lasmapd_faults
check_PROGRAMS += $(LASMAPD_CHECKS)
TESTS += $(LASMAPD_CHECKS)
LASMAPD_TEST_SOURCES = tests/lasmapd-tu.c tests/lasmapd-tu.h
tests_check_lasmapd_SOURCES = tests/check_lasmapd.c $(LASMAPD_TEST_SOURCES)
tests_check_lasmapd_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_lasmapd_CFLAGS = $(TEST_CFLAGS)
tests_check_lasmapd_LDADD = $(TEST_LIBS) $(PROTOBUF_C_LIBS)
tests_check_lasmapd_faults_SOURCES = tests/check_lasmapd_faults.c $(LASMAPD_TEST_SOURCES)
tests_check_lasmapd_faults_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_lasmapd_faults_CFLAGS = $(TEST_CFLAGS)
tests_check_lasmapd_faults_LDADD = $(TEST_LIBS) $(PROTOBUF_C_LIBS)
# They run the server: build it first.
$(tests_check_lasmapd_OBJECTS) $(tests_check_lasmapd_faults_OBJECTS): src/lasmapd/lasmapd$(EXEEXT)
endif

## bench/lasmapd: 50 clients at the LMS's fastest rate, one reading
## nothing (docs/BENCHMARKS.md); `make bench` runs it for 60 s.
LM_BENCHES += bench/lasmapd
bench_lasmapd_SOURCES = bench/lasmapd.c
bench_lasmapd_CPPFLAGS = $(AM_CPPFLAGS) $(PROTO_CPPFLAGS) -I$(top_srcdir)/drivers/sick \
	-DLASMAPD_PATH=\"$(abs_top_builddir)/src/lasmapd/lasmapd\"
bench_lasmapd_CFLAGS = $(AM_CFLAGS) $(PTHREAD_CFLAGS)
bench_lasmapd_LDADD = drivers/sick/libsick.la lib/liblasmap/liblasmap-core.la \
	$(PROTOBUF_C_LIBS) $(PTHREAD_LIBS) -lm
