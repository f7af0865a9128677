/* Every fuzz target, one FUZZ_TARGET(NAME) line each: fuzz/fuzz_NAME.c,
 * its corpus fuzz/corpus/NAME/. The replay program (replay.c) expands
 * the list into its table; add a line here when adding a target. */
FUZZ_TARGET(sick_telegram)
FUZZ_TARGET(scan)
FUZZ_TARGET(align)
FUZZ_TARGET(carmen)
FUZZ_TARGET(scanset)
FUZZ_TARGET(lmap)
FUZZ_TARGET(pca)
FUZZ_TARGET(world_pgm)
FUZZ_TARGET(world_yaml)
FUZZ_TARGET(trajectory)
