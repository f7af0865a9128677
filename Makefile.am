## Non-recursive build: each directory owns a fragment (local.mk) included
## here, so parallel make sees the whole dependency graph.
ACLOCAL_AMFLAGS = -I m4
SUBDIRS = po .

## liblasmap keeps one folder a concept; its internal headers by name.
LIBLASMAP_DIRS_CPPFLAGS = -I$(top_srcdir)/lib/liblasmap/align -I$(top_srcdir)/lib/liblasmap/mapping -I$(top_srcdir)/lib/liblasmap/export \
	-I$(top_srcdir)/lib/liblasmap/sim -I$(top_srcdir)/lib/liblasmap/scan -I$(top_srcdir)/lib/liblasmap/protocol \
	-I$(top_srcdir)/lib/liblasmap/client -I$(top_srcdir)/lib/liblasmap/base -I$(top_srcdir)/lib/liblasmap/pca
AM_CPPFLAGS = -I$(top_srcdir)/lib/liblasmap $(LIBLASMAP_DIRS_CPPFLAGS) -I$(top_builddir)
AM_CFLAGS = $(WARN_CFLAGS)

lib_LTLIBRARIES =
bin_PROGRAMS =
noinst_PROGRAMS =
noinst_LTLIBRARIES =
check_PROGRAMS =
TESTS =
EXTRA_DIST = autogen.sh bootstrap.sh README.md docs .ci/run
CLEANFILES =
DISTCLEANFILES =
BUILT_SOURCES =
pkgconfig_DATA =
pkgconfigdir = $(libdir)/pkgconfig

include $(srcdir)/lib/liblasmap/local.mk
include $(srcdir)/lib/liblasmap/lanes.mk
include $(srcdir)/lib/liblasmap/base/output.mk
include $(srcdir)/lib/liblasmap/base/decimal.mk
include $(srcdir)/lib/liblasmap/protocol/protocol.mk
include $(srcdir)/drivers/dk40/local.mk
include $(srcdir)/src/local.mk
include $(srcdir)/src/sim.mk
include $(srcdir)/data/local.mk
include $(srcdir)/tests/local.mk
include $(srcdir)/bench/local.mk
include $(srcdir)/src/export.mk
include $(srcdir)/tests/raycast.mk
include $(srcdir)/tests/ux.mk
include $(srcdir)/drivers/sick/local.mk
include $(srcdir)/src/pca.mk
include $(srcdir)/fuzz/local.mk
include $(srcdir)/ui/local.mk
include $(srcdir)/src/client.mk
include $(srcdir)/src/lasmapd.mk
include $(srcdir)/ui/workflow.mk
include $(srcdir)/src/track.mk
include $(srcdir)/lib/liblasmap/align/threads.mk
