## liblasmap: the C core. The objects live in a convenience library that
## the tests link statically (they reach the lm__ internals); the installed
## shared library exports only the public lm_ API.

lasmap_public_headers = \
	lib/liblasmap/lasmap/align.h \
	lib/liblasmap/lasmap/carmen.h \
	lib/liblasmap/lasmap/common.h \
	lib/liblasmap/lasmap/errors.h \
	lib/liblasmap/lasmap/export.h \
	lib/liblasmap/lasmap/graph.h \
	lib/liblasmap/lasmap/histogram.h \
	lib/liblasmap/lasmap/map.h \
	lib/liblasmap/lasmap/pose.h \
	lib/liblasmap/lasmap/scan.h \
	lib/liblasmap/lasmap/trajectory.h \
	lib/liblasmap/lasmap/xcorr.h

lasmap_public_headers += \
	lib/liblasmap/lasmap/lms-model.h \
	lib/liblasmap/lasmap/raycast.h \
	lib/liblasmap/lasmap/scanset.h \
	lib/liblasmap/lasmap/world.h

lasmap_public_headers += \
	lib/liblasmap/lasmap/pca.h

lasmap_public_headers += \
	lib/liblasmap/lasmap/mapper.h

EXTRA_DIST += lib/liblasmap/README.md

lasmapincludedir = $(includedir)/lasmap
lasmapinclude_HEADERS = $(lasmap_public_headers)
include_HEADERS = lib/liblasmap/lasmap.h

noinst_LTLIBRARIES += lib/liblasmap/liblasmap-core.la
lib_liblasmap_liblasmap_core_la_SOURCES = \
	lib/liblasmap/align/align-curves.c \
	lib/liblasmap/align/align-made.c \
	lib/liblasmap/align/align-private.h \
	lib/liblasmap/align/align-refine.c \
	lib/liblasmap/align/align-surface.c \
	lib/liblasmap/align/align-view.c \
	lib/liblasmap/align/align.c \
	lib/liblasmap/align/select-kth.c \
	lib/liblasmap/scan/carmen.c \
	lib/liblasmap/base/errors.c \
	lib/liblasmap/base/lazy-blas.c \
	lib/liblasmap/base/lazy-blas.h \
	lib/liblasmap/base/lazy-lib.c \
	lib/liblasmap/base/lazy-lib.h \
	lib/liblasmap/base/grow.h \
	lib/liblasmap/base/sym3.h \
	lib/liblasmap/base/fast-math.h \
	lib/liblasmap/export/eps.c \
	lib/liblasmap/export/export-private.h \
	lib/liblasmap/export/export.c \
	lib/liblasmap/mapping/graph.c \
	lib/liblasmap/mapping/lazy-cholmod.c \
	lib/liblasmap/mapping/lazy-cholmod.h \
	lib/liblasmap/export/gs.c \
	lib/liblasmap/export/occupancy.c \
	lib/liblasmap/align/histogram-private.h \
	lib/liblasmap/align/histogram.c \
	lib/liblasmap/base/lm-io.c \
	lib/liblasmap/base/lm-io.h \
	lib/liblasmap/mapping/map-io.c \
	lib/liblasmap/mapping/map.c \
	lib/liblasmap/scan/pose.c \
	lib/liblasmap/export/ros-yaml.c \
	lib/liblasmap/scan/scan-io.c \
	lib/liblasmap/scan/scan-private.h \
	lib/liblasmap/scan/scan.c \
	lib/liblasmap/mapping/trajectory.c \
	lib/liblasmap/align/xcorr.c
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/pca/edt.c \
	lib/liblasmap/pca/edt.h \
	lib/liblasmap/sim/lms-model.c \
	lib/liblasmap/sim/lms-private.h \
	lib/liblasmap/sim/lms-turn.c \
	lib/liblasmap/base/parallel.c \
	lib/liblasmap/base/parallel.h \
	lib/liblasmap/sim/raycast-private.h \
	lib/liblasmap/sim/raycast-trace.c \
	lib/liblasmap/sim/raycast.c \
	lib/liblasmap/scan/scanset-bin.c \
	lib/liblasmap/scan/scanset-private.h \
	lib/liblasmap/scan/scanset-text.c \
	lib/liblasmap/scan/scanset-world.c \
	lib/liblasmap/scan/scanset.c \
	lib/liblasmap/sim/world-pgm.c \
	lib/liblasmap/sim/world-private.h \
	lib/liblasmap/sim/world-yaml.c \
	lib/liblasmap/sim/world-grid.c \
	lib/liblasmap/sim/world.c
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/base/lm-le.h \
	lib/liblasmap/base/lm-hot.h \
	lib/liblasmap/base/bigmem.c \
	lib/liblasmap/base/bigmem.h \
	lib/liblasmap/base/slab.c \
	lib/liblasmap/base/slab.h \
	lib/liblasmap/pca/pca-build.c \
	lib/liblasmap/pca/pca-build-private.h \
	lib/liblasmap/pca/pca-lanes.c \
	lib/liblasmap/pca/pca-io.c \
	lib/liblasmap/pca/pca-field.c \
	lib/liblasmap/pca/pca-field.h \
	lib/liblasmap/pca/pca-grid.c \
	lib/liblasmap/pca/pca-grid.h \
	lib/liblasmap/pca/pca-locate.c \
	lib/liblasmap/pca/pca-private.h \
	lib/liblasmap/pca/pca-records.c \
	lib/liblasmap/pca/pca-records.h \
	lib/liblasmap/pca/pca-search.c \
	lib/liblasmap/pca/pca.c
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/mapping/mapper-index.c \
	lib/liblasmap/mapping/mapper-loops.c \
	lib/liblasmap/mapping/mapper-private.h \
	lib/liblasmap/mapping/mapper-worker.c \
	lib/liblasmap/mapping/mapper.c
lib_liblasmap_liblasmap_core_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden \
	$(PTHREAD_CFLAGS) $(BLAS_CFLAGS) $(LAPACKE_CFLAGS) $(ZLIB_CFLAGS) \
	$(YAML_CFLAGS)
# No BLAS, LAPACKE or CHOLMOD: opened on first use (base/lazy-lib.h).
lib_liblasmap_liblasmap_core_la_LIBADD = \
	$(ZLIB_LIBS) $(PTHREAD_LIBS) -lm \
	$(YAML_LIBS) $(DL_LIBS)

lib_LTLIBRARIES += lib/liblasmap/liblasmap.la
lib_liblasmap_liblasmap_la_SOURCES =
lib_liblasmap_liblasmap_la_LIBADD = lib/liblasmap/liblasmap-core.la
lib_liblasmap_liblasmap_la_LDFLAGS = -version-info $(LASMAP_LT_VERSION) \
	-no-undefined

pkgconfig_DATA += lib/liblasmap/lasmap.pc
# No sources of its own: link with the C linker.
nodist_EXTRA_lib_liblasmap_liblasmap_la_SOURCES = dummy.c
