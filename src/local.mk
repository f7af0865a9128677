## Command-line tools.

CLI_CPPFLAGS = $(AM_CPPFLAGS) -DLOCALEDIR=\"$(localedir)\"
CLI_LIBS = src/libcli.la lib/liblasmap/liblasmap.la $(LTLIBINTL) -lm

noinst_LTLIBRARIES += src/libcli.la
src_libcli_la_SOURCES = src/cli.c src/cli.h
src_libcli_la_CPPFLAGS = $(CLI_CPPFLAGS)

bin_PROGRAMS += src/lasmap-align
src_lasmap_align_SOURCES = src/lasmap-align.c
src_lasmap_align_CPPFLAGS = $(CLI_CPPFLAGS)
src_lasmap_align_LDADD = $(CLI_LIBS)
