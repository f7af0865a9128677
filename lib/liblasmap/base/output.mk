## Output files (lasmap/output.h): regular files replaced atomically,
## devices and FIFOs written, batches committed together, temporaries a
## signal handler can remove; inputs that are pipes read once.
lasmap_public_headers += lib/liblasmap/lasmap/input.h \
	lib/liblasmap/lasmap/output.h
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/base/input.c \
	lib/liblasmap/base/output.c \
	lib/liblasmap/base/wfile.c

TESTS += tests/files-cli.sh
EXTRA_DIST += tests/files-cli.sh

if HAVE_CHECK
check_PROGRAMS += tests/check_output
TESTS += tests/check_output
tests_check_output_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_output_CFLAGS = $(TEST_CFLAGS)
tests_check_output_LDADD = $(TEST_LIBS)
endif
