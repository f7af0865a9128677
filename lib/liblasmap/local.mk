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

lasmapincludedir = $(includedir)/lasmap
lasmapinclude_HEADERS = $(lasmap_public_headers)
include_HEADERS = lib/liblasmap/lasmap.h

noinst_LTLIBRARIES += lib/liblasmap/liblasmap-core.la
lib_liblasmap_liblasmap_core_la_SOURCES = \
	lib/liblasmap/align-curves.c \
	lib/liblasmap/align-private.h \
	lib/liblasmap/align-refine.c \
	lib/liblasmap/align-surface.c \
	lib/liblasmap/align-view.c \
	lib/liblasmap/align.c \
	lib/liblasmap/carmen.c \
	lib/liblasmap/errors.c \
	lib/liblasmap/eps.c \
	lib/liblasmap/export-private.h \
	lib/liblasmap/export.c \
	lib/liblasmap/graph.c \
	lib/liblasmap/gs.c \
	lib/liblasmap/histogram-private.h \
	lib/liblasmap/histogram.c \
	lib/liblasmap/lm-io.c \
	lib/liblasmap/lm-io.h \
	lib/liblasmap/map-io.c \
	lib/liblasmap/map.c \
	lib/liblasmap/pose.c \
	lib/liblasmap/ros-yaml.c \
	lib/liblasmap/scan-io.c \
	lib/liblasmap/scan-private.h \
	lib/liblasmap/scan.c \
	lib/liblasmap/trajectory.c \
	lib/liblasmap/xcorr.c
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/edt.c \
	lib/liblasmap/edt.h \
	lib/liblasmap/lms-model.c \
	lib/liblasmap/lms-private.h \
	lib/liblasmap/lms-turn.c \
	lib/liblasmap/parallel.c \
	lib/liblasmap/parallel.h \
	lib/liblasmap/raycast-private.h \
	lib/liblasmap/raycast-trace.c \
	lib/liblasmap/raycast.c \
	lib/liblasmap/scanset-bin.c \
	lib/liblasmap/scanset-private.h \
	lib/liblasmap/scanset-text.c \
	lib/liblasmap/scanset-world.c \
	lib/liblasmap/scanset.c \
	lib/liblasmap/world-pgm.c \
	lib/liblasmap/world-private.h \
	lib/liblasmap/world-yaml.c \
	lib/liblasmap/world.c
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/lm-le.h \
	lib/liblasmap/lm-hot.h \
	lib/liblasmap/pca-build.c \
	lib/liblasmap/pca-io.c \
	lib/liblasmap/pca-field.c \
	lib/liblasmap/pca-field.h \
	lib/liblasmap/pca-grid.c \
	lib/liblasmap/pca-grid.h \
	lib/liblasmap/pca-locate.c \
	lib/liblasmap/pca-private.h \
	lib/liblasmap/pca-search.c \
	lib/liblasmap/pca.c
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/mapper-index.c \
	lib/liblasmap/mapper-loops.c \
	lib/liblasmap/mapper-private.h \
	lib/liblasmap/mapper-worker.c \
	lib/liblasmap/mapper.c
lib_liblasmap_liblasmap_core_la_CFLAGS = $(AM_CFLAGS) -fvisibility=hidden \
	$(PTHREAD_CFLAGS) $(BLAS_CFLAGS) $(LAPACKE_CFLAGS) $(ZLIB_CFLAGS) \
	$(YAML_CFLAGS)
lib_liblasmap_liblasmap_core_la_LIBADD = $(BLAS_LIBS) $(LAPACKE_LIBS) \
	$(ZLIB_LIBS) $(PTHREAD_LIBS) -lm \
	$(YAML_LIBS) $(DL_LIBS) $(CHOLMOD_LIBS)

lib_LTLIBRARIES += lib/liblasmap/liblasmap.la
lib_liblasmap_liblasmap_la_SOURCES =
lib_liblasmap_liblasmap_la_LIBADD = lib/liblasmap/liblasmap-core.la
lib_liblasmap_liblasmap_la_LDFLAGS = -version-info $(LASMAP_LT_VERSION) \
	-no-undefined

pkgconfig_DATA += lib/liblasmap/lasmap.pc
# No sources of its own: link with the C linker.
nodist_EXTRA_lib_liblasmap_liblasmap_la_SOURCES = dummy.c
