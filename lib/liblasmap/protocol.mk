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
	lib/liblasmap/protocol.c \
	lib/liblasmap/protocol-names.c \
	lib/liblasmap/protocol-reader.c \
	lib/liblasmap/protocol-scan.c
