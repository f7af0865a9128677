## lasmap-sim: simulated scans in a world map (issue 4).

bin_PROGRAMS += src/lasmap-sim
src_lasmap_sim_SOURCES = src/lasmap-sim.c src/sim-drive.c src/sim.h
src_lasmap_sim_CPPFLAGS = $(CLI_CPPFLAGS)
src_lasmap_sim_LDADD = $(CLI_LIBS)
