## The tracker (issue 14, item 2): the library object, `lasmap-pca
## track`, its tests and its benchmark.

lasmap_public_headers += lib/liblasmap/lasmap/tracker.h
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/track-model.c \
	lib/liblasmap/track-model.h \
	lib/liblasmap/tracker.c
src_lasmap_pca_SOURCES += src/pca-track-cli.c
