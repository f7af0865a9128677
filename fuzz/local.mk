## Fuzz targets (fuzz/README.md). Each target fuzz/fuzz_NAME.c has a
## corpus fuzz/corpus/NAME/; fuzz/replay, which make check runs (normal
## and sanitizer builds), replays every corpus through its target;
## `make fuzz` builds the libFuzzer binaries with clang. To add a target:
## NAME in FUZZ_TARGETS, fuzz/fuzz_NAME.c in fuzz_replay_SOURCES, a
## line in fuzz/targets.h (fuzz/README.md).

FUZZ_TARGETS = sick_telegram scan align carmen scanset lmap pca world_pgm \
	world_yaml trajectory

## The replay program links every target (fuzz/replay.c).
check_PROGRAMS += fuzz/replay
fuzz_replay_SOURCES = fuzz/replay.c fuzz/fuzz-util.c fuzz/fuzz.h fuzz/targets.h \
	fuzz/fuzz_sick_telegram.c fuzz/fuzz_scan.c fuzz/fuzz_align.c \
	fuzz/fuzz_carmen.c fuzz/fuzz_scanset.c fuzz/fuzz_lmap.c fuzz/fuzz_pca.c \
	fuzz/fuzz_world_pgm.c fuzz/fuzz_world_yaml.c fuzz/fuzz_trajectory.c
fuzz_replay_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/fuzz \
	-I$(top_srcdir)/drivers/sick -DTOP_SRCDIR=\"$(abs_top_srcdir)\" -DFUZZ_REPLAY
fuzz_replay_LDADD = drivers/sick/libsick.la lib/liblasmap/liblasmap-core.la \
	$(PTHREAD_LIBS) -lm
TESTS += fuzz/replay
EXTRA_DIST += fuzz/corpus fuzz/make-seeds.py fuzz/README.md

## `make fuzz`: the library and the SICK driver compiled once with clang's
## fuzzer instrumentation into fuzz/libfuzz.a, then one libFuzzer binary
## per target, fuzz/fuzz_NAME. Run one (fuzz/README.md):
##   nice -n 19 ./fuzz/fuzz_scan -max_total_time=600 fuzz/corpus/scan
FUZZ_CC = clang
FUZZ_CFLAGS = -g -O1 -fsanitize=fuzzer-no-link,address,undefined \
	-fno-sanitize-recover=undefined
FUZZ_LINK_FLAGS = -fsanitize=fuzzer,address,undefined
FUZZ_INCLUDES = -I$(top_builddir) $(PROTO_CPPFLAGS) \
	-I$(top_srcdir)/lib/liblasmap $(LIBLASMAP_DIRS_CPPFLAGS) \
	-I$(top_srcdir)/drivers/sick -I$(top_srcdir)/fuzz
fuzz_lib_sources = $(lib_liblasmap_liblasmap_core_la_SOURCES) \
	drivers/sick/telegram.c drivers/sick/b0.c drivers/sick/emu-proto.c \
	fuzz/fuzz-util.c
FUZZ_LIBS = $(BLAS_LIBS) $(LAPACKE_LIBS) $(ZLIB_LIBS) $(YAML_LIBS) \
	$(DL_LIBS) $(PTHREAD_LIBS) -lm

fuzz/libfuzz.a: $(fuzz_lib_sources:%=$(srcdir)/%) $(PROTO_GEN)
	@rm -rf fuzz/obj && mkdir -p fuzz/obj
	$(AM_V_CC)for f in $(fuzz_lib_sources); do \
		case $$f in *.c) ;; *) continue ;; esac; \
		o=fuzz/obj/`echo $$f | tr / _`.o; \
		$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_INCLUDES) $(PTHREAD_CFLAGS) \
			$(BLAS_CFLAGS) $(LAPACKE_CFLAGS) $(ZLIB_CFLAGS) $(YAML_CFLAGS) \
			-c $(srcdir)/$$f -o $$o || exit 1; \
	done
	$(AM_V_AR)rm -f $@ && $(AR) rcs $@ fuzz/obj/*.o

fuzz: fuzz/libfuzz.a
	$(AM_V_CCLD)for t in $(FUZZ_TARGETS); do \
		$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_LINK_FLAGS) $(FUZZ_INCLUDES) \
			-o fuzz/fuzz_$$t $(srcdir)/fuzz/fuzz_$$t.c fuzz/libfuzz.a \
			$(FUZZ_LIBS) || exit 1; \
	done

clean-local: clean-fuzz
clean-fuzz:
	rm -rf fuzz/obj fuzz/libfuzz.a $(FUZZ_TARGETS:%=fuzz/fuzz_%)
.PHONY: fuzz clean-fuzz

## Issue 15's crash, UB and leak cases from the command line (items 1-3);
## the YAML bounds (item 4) are in tests/check_world.c.
TESTS += tests/crash-cli.sh
EXTRA_DIST += tests/crash-cli.sh
