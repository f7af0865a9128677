## The aligner's helper threads (issue 13): a team of persistent threads
## for the hypothesis search's refinements and the sweeps' starts.
lib_liblasmap_liblasmap_core_la_SOURCES += \
	lib/liblasmap/base/team.c \
	lib/liblasmap/base/team.h
