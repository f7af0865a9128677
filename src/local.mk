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

bin_PROGRAMS += src/lasmap-map src/lasmap-eval
src_lasmap_map_SOURCES = src/lasmap-map.c src/read-ahead.c src/read-ahead.h
src_lasmap_map_CPPFLAGS = $(CLI_CPPFLAGS)
src_lasmap_map_CFLAGS = $(AM_CFLAGS) $(PTHREAD_CFLAGS)
src_lasmap_map_LDADD = $(CLI_LIBS) $(PTHREAD_LIBS)
src_lasmap_eval_SOURCES = src/lasmap-eval.c
src_lasmap_eval_CPPFLAGS = $(CLI_CPPFLAGS)
src_lasmap_eval_LDADD = $(CLI_LIBS)
