## lasmap-client (issue 11): the robot server from a shell.

bin_PROGRAMS += src/lasmap-client
src_lasmap_client_SOURCES = src/lasmap-client.c
src_lasmap_client_CPPFLAGS = $(CLI_CPPFLAGS)
src_lasmap_client_LDADD = $(CLI_LIBS)

EXTRA_DIST += tests/client-cli.sh tests/client-python.sh tests/client-python.py \
	tests/client-lasmapd.sh tests/lasmapd-sim.sh
# Against the real server (skipped, 77, when lasmapd is not built): a
# Python client from the schema alone, and lasmap-client.
TESTS += tests/client-python.sh tests/client-lasmapd.sh
if HAVE_CHECK
# The suites' protocol server as a program, for the command-line tests.
check_PROGRAMS += tests/proto-serve
tests_proto_serve_SOURCES = tests/proto-serve.c $(PROTO_TEST_SOURCES)
tests_proto_serve_CPPFLAGS = $(TEST_CPPFLAGS) $(PROTO_CPPFLAGS)
tests_proto_serve_CFLAGS = $(TEST_CFLAGS) $(PTHREAD_CFLAGS)
tests_proto_serve_LDADD = $(TEST_LIBS) $(PROTOBUF_C_LIBS) $(PTHREAD_LIBS)
TESTS += tests/client-cli.sh
endif
