## The aligner's helper threads (issue 13): a team of persistent threads
## for the hypothesis search's refinements and the sweeps' starts.
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/base/team.c \
	lib/liblasmap/base/team.h

if HAVE_CHECK
check_PROGRAMS += tests/check_team
TESTS += tests/check_team
tests_check_team_CPPFLAGS = $(TEST_CPPFLAGS)
tests_check_team_CFLAGS = $(TEST_CFLAGS)
tests_check_team_LDADD = $(TEST_LIBS)
endif
