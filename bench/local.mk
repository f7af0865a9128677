## Benchmarks: `make bench` builds and runs every program listed in
## BENCHMARKS (append yours: BENCHMARKS += bench/x). The list cannot be
## called BENCH_PROGRAMS: automake would take a name ending in _PROGRAMS
## for programs to install into $(BENCHdir). They are built by
## `make check` too, so that they keep compiling, but run only here.

BENCHMARKS = bench/raycast
BENCH_CPPFLAGS = $(AM_CPPFLAGS) -DLASMAP_SRCDIR=\"$(abs_top_srcdir)\"

bench_raycast_SOURCES = bench/raycast.c
bench_raycast_CPPFLAGS = $(BENCH_CPPFLAGS)
bench_raycast_LDADD = lib/liblasmap/liblasmap.la -lm

check_PROGRAMS += $(BENCHMARKS)

bench: $(BENCHMARKS)
	@for p in $(BENCHMARKS); do \
		echo "== $$p"; ./$$p || exit 1; \
	done
.PHONY: bench
