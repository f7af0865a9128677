## The per-point loops written to vectorize (align/align-place.c, the
## pairings' placement; scan/scan-view.c, the views'), in a convenience
## library of their own: the flags that let GCC vectorize them (no value
## changes: no traps, no errno from sqrt) apply to those files alone.
noinst_LTLIBRARIES += lib/liblasmap/liblasmap-lanes.la
lib_liblasmap_liblasmap_lanes_la_SOURCES = \
	lib/liblasmap/align/align-place.c \
	lib/liblasmap/scan/scan-view.c \
	lib/liblasmap/scan/scan-view.h
lib_liblasmap_liblasmap_lanes_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden \
	-fno-trapping-math -fno-math-errno
lib_liblasmap_liblasmap_core_la_LIBADD += lib/liblasmap/liblasmap-lanes.la
## The projective pairing's lanes (align/align-pair.c): AVX2 intrinsics,
## exact only without contraction into FMA.
lib_liblasmap_liblasmap_lanes_la_SOURCES += lib/liblasmap/align/align-pair.c \
	lib/liblasmap/align/lanes-avx2.h
lib_liblasmap_liblasmap_lanes_la_CFLAGS += -ffp-contract=off
## The view check's points four at a time (AVX2 intrinsics, chosen at run
## time; no FMA, so the same doubles as its scalar code).
lib_liblasmap_liblasmap_lanes_la_SOURCES += \
	lib/liblasmap/align/align-view-lanes.c
## The surface's range quantum and normals (align/surface-lanes.c).
lib_liblasmap_liblasmap_lanes_la_SOURCES += \
	lib/liblasmap/align/surface-lanes.c \
	lib/liblasmap/align/surface-lanes.h
