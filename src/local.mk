## Command-line tools.

CLI_CPPFLAGS = $(AM_CPPFLAGS) -DLOCALEDIR=\"$(localedir)\"
CLI_LIBS = src/libcli.la lib/liblasmap/liblasmap.la $(LTLIBINTL) -lm

noinst_LTLIBRARIES += src/libcli.la
src_libcli_la_SOURCES = src/cli.c src/cli.h
src_libcli_la_CPPFLAGS = $(CLI_CPPFLAGS)
