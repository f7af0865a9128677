## The robot protocol (issue 11): the schema compiled with protoc-c at
## build time, the frame codec and the client, all in liblasmap.
## In-tree programs that build messages themselves (lasmapd) add
## $(PROTO_CPPFLAGS) and link lib/liblasmap/liblasmap-core.la, because the
## generated lm__lasmap__* symbols are hidden in the shared library.

PROTO_SCHEMA = lib/liblasmap/protocol/lasmap.proto
PROTO_GEN = lib/liblasmap/protocol/lasmap.pb-c.c \
	lib/liblasmap/protocol/lasmap.pb-c.h
PROTO_CPPFLAGS = -I$(top_builddir)/lib/liblasmap/protocol $(PROTOBUF_C_CFLAGS)

BUILT_SOURCES += $(PROTO_GEN)
CLEANFILES += $(PROTO_GEN)
EXTRA_DIST += $(PROTO_SCHEMA)

# One rule makes both files; the header depends on the source so that a
# parallel make runs protoc-c once.
lib/liblasmap/protocol/lasmap.pb-c.c: $(srcdir)/$(PROTO_SCHEMA)
	$(AM_V_GEN)$(MKDIR_P) lib/liblasmap/protocol && \
	$(PROTOC_C) --proto_path=$(srcdir)/lib/liblasmap/protocol \
		--c_out=lib/liblasmap/protocol $(srcdir)/$(PROTO_SCHEMA)
lib/liblasmap/protocol/lasmap.pb-c.h: lib/liblasmap/protocol/lasmap.pb-c.c
	@test -f $@ || { rm -f $<; $(MAKE) $(AM_MAKEFLAGS) $<; }

protodir = $(pkgdatadir)
proto_DATA = $(PROTO_SCHEMA)

lasmap_public_headers += \
	lib/liblasmap/lasmap/protocol.h \
	lib/liblasmap/lasmap/client.h

nodist_lib_liblasmap_liblasmap_core_la_SOURCES = $(PROTO_GEN)
lib_liblasmap_liblasmap_core_la_CPPFLAGS = $(AM_CPPFLAGS) $(PROTO_CPPFLAGS)
lib_liblasmap_liblasmap_core_la_LIBADD += $(PROTOBUF_C_LIBS)

lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/protocol/protocol.c \
	lib/liblasmap/protocol/protocol-names.c \
	lib/liblasmap/protocol/protocol-reader.c \
	lib/liblasmap/protocol/protocol-scan.c
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/client/client-private.h \
	lib/liblasmap/client/client.c \
	lib/liblasmap/client/client-conn.c \
	lib/liblasmap/client/client-msg.c

if HAVE_CHECK
PROTO_TEST_SOURCES = tests/proto-server.c tests/proto-server.h
check_PROGRAMS += tests/check_protocol tests/check_client
TESTS += tests/check_protocol tests/check_client
tests_check_protocol_SOURCES = tests/check_protocol.c $(PROTO_TEST_SOURCES)
tests_check_protocol_CPPFLAGS = $(TEST_CPPFLAGS) $(PROTO_CPPFLAGS)
tests_check_protocol_CFLAGS = $(TEST_CFLAGS) $(PTHREAD_CFLAGS)
tests_check_protocol_LDADD = $(TEST_LIBS) $(PROTOBUF_C_LIBS) $(PTHREAD_LIBS)
tests_check_client_SOURCES = tests/check_client.c $(PROTO_TEST_SOURCES)
tests_check_client_CPPFLAGS = $(TEST_CPPFLAGS) $(PROTO_CPPFLAGS)
tests_check_client_CFLAGS = $(TEST_CFLAGS) $(PTHREAD_CFLAGS)
tests_check_client_LDADD = $(TEST_LIBS) $(PROTOBUF_C_LIBS) $(PTHREAD_LIBS)
endif

## The codec's and the client handler's fuzz target (fuzz/fuzz_protocol.c).
## make check replays its corpus with the ordinary compiler (and under
## ASan/UBSan in the sanitizer build), through
## fuzz/replay.c built for this one target (FUZZ_ONE_TARGET, FUZZ_CORPUS).
check_PROGRAMS += tests/check_protocol_fuzz
tests_check_protocol_fuzz_SOURCES = fuzz/replay.c fuzz/fuzz_protocol.c
tests_check_protocol_fuzz_CPPFLAGS = $(TEST_CPPFLAGS) $(PROTO_CPPFLAGS) \
	-I$(top_srcdir)/lib/liblasmap $(LIBLASMAP_DIRS_CPPFLAGS) \
	-DFUZZ_CORPUS=\"$(abs_top_srcdir)/fuzz/corpus/protocol\" \
	-DFUZZ_ONE_TARGET=\"protocol\" -I$(top_srcdir)/fuzz
tests_check_protocol_fuzz_LDADD = lib/liblasmap/liblasmap-core.la \
	$(PROTOBUF_C_LIBS) $(PTHREAD_LIBS) -lm
TESTS += tests/check_protocol_fuzz
EXTRA_DIST += fuzz/make-protocol-seeds.py fuzz/corpus/protocol

## `make fuzz`: the libFuzzer binary (clang; the generated code and our
## sources instrumented, the protobuf-c runtime not), then e.g.
##   nice -n 19 ./fuzz/fuzz_protocol -max_total_time=600 NEW $(srcdir)/fuzz/corpus/protocol
PROTO_FUZZ_CC = clang
PROTO_FUZZ_CFLAGS = -g -O1 -fsanitize=fuzzer,address,undefined
fuzz_protocol_sources = fuzz/fuzz_protocol.c lib/liblasmap/protocol/protocol.c \
	lib/liblasmap/protocol/protocol-names.c lib/liblasmap/protocol/protocol-reader.c \
	lib/liblasmap/protocol/protocol-scan.c lib/liblasmap/client/client.c \
	lib/liblasmap/client/client-conn.c lib/liblasmap/client/client-msg.c \
	lib/liblasmap/scan/scan.c lib/liblasmap/scan/pose.c lib/liblasmap/base/errors.c
fuzz: fuzz/fuzz_protocol
fuzz/fuzz_protocol: $(fuzz_protocol_sources:%=$(srcdir)/%) $(PROTO_GEN)
	@mkdir -p fuzz
	$(AM_V_CCLD)$(PROTO_FUZZ_CC) $(PROTO_FUZZ_CFLAGS) -I$(top_builddir) \
		-I$(top_srcdir)/lib/liblasmap $(LIBLASMAP_DIRS_CPPFLAGS) $(PROTO_CPPFLAGS) -o $@ \
		$(fuzz_protocol_sources:%=$(srcdir)/%) \
		lib/liblasmap/protocol/lasmap.pb-c.c $(PROTOBUF_C_LIBS) -lm
CLEANFILES += fuzz/fuzz_protocol
