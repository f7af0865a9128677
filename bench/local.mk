## Benchmarks: `make bench` builds and runs every program of
## LM_BENCHES; each prints its figures and ratios against a baseline
## measured in the same run (docs/BENCHMARKS.md).

LM_BENCHES = bench/align bench/raycast
EXTRA_PROGRAMS = $(LM_BENCHES)
CLEANFILES += $(LM_BENCHES)

bench_align_SOURCES = bench/align.c tests/scene.c tests/scene.h \
	tests/test-util.c tests/test-util.h
bench_align_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/tests \
	-DTOP_SRCDIR=\"$(abs_top_srcdir)\"
bench_align_CFLAGS = $(AM_CFLAGS) $(CHECK_CFLAGS)
bench_align_LDADD = lib/liblasmap/liblasmap-core.la $(CHECK_LIBS) -lm

bench_raycast_SOURCES = bench/raycast.c
bench_raycast_CPPFLAGS = $(AM_CPPFLAGS) -DLASMAP_SRCDIR=\"$(abs_top_srcdir)\"
bench_raycast_LDADD = lib/liblasmap/liblasmap.la -lm

# The CARMEN reader alone (bench/carmen-read.c), to time against another
# build's; not one of LM_BENCHES (it has no baseline of its own).
EXTRA_PROGRAMS += bench/carmen-read
CLEANFILES += bench/carmen-read
bench_carmen_read_SOURCES = bench/carmen-read.c
bench_carmen_read_LDADD = lib/liblasmap/liblasmap.la -lm

LM_BENCHSH = bench/map.sh
EXTRA_DIST += $(LM_BENCHSH) bench/paired.sh bench/peer-icp.sh bench/peer-icp.cpp bench/bench-clock.h

bench: $(LM_BENCHES) $(bin_PROGRAMS)
	@for b in $(LM_BENCHES); do ./$$b || exit 1; done
	@for s in $(LM_BENCHSH); do sh $(srcdir)/$$s . $(srcdir) || exit 1; done
.PHONY: bench

# The peer the mapping issue compares with (MRPT's ICP), side by side;
# opt-in: it needs libmrpt-slam-dev, which CI does not install.
bench-peer: $(bin_PROGRAMS) lib/liblasmap/liblasmap-core.la
	@sh $(srcdir)/bench/peer-icp.sh . $(srcdir)
.PHONY: bench-peer
EXTRA_DIST += bench/gt-world.sh
EXTRA_DIST += bench/peer-sim.sh bench/peer-sim.cpp bench/pca-numpy.py
