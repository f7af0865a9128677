## Output files (lasmap/output.h): regular files replaced atomically,
## devices and FIFOs written, batches committed together, temporaries a
## signal handler can remove; inputs that are pipes read once.
lasmap_public_headers += lib/liblasmap/lasmap/input.h \
	lib/liblasmap/lasmap/output.h
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/input.c \
	lib/liblasmap/output.c \
	lib/liblasmap/wfile.c

TESTS += tests/files-cli.sh
EXTRA_DIST += tests/files-cli.sh
