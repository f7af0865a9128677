## The views' per-point loop (scan/scan-view.c) in a convenience library
## of its own: the flags that let it vectorize (no value changes) apply
## to that file alone.
noinst_LTLIBRARIES += lib/liblasmap/liblasmap-view.la
lib_liblasmap_liblasmap_view_la_SOURCES = \
	lib/liblasmap/scan/scan-view.c \
	lib/liblasmap/scan/scan-view.h
lib_liblasmap_liblasmap_view_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden \
	-fno-trapping-math -fno-math-errno
lib_liblasmap_liblasmap_core_la_LIBADD += lib/liblasmap/liblasmap-view.la
