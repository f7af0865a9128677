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
