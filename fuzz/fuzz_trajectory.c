/* libFuzzer target: trajectories and relations files, read as both and
 * evaluated against each other (what lasmap-eval does). The input may be
 * a trajectory, FUZZ_SEP, and relations; a trajectory that passes
 * lm_trajectory_check() is also looked up at every relation's times
 * (what lasmap-map --poses does with the scans' times). */
#include "config.h"

#include <stdlib.h>

#include "lasmap/trajectory.h"
#include "fuzz.h"

FUZZ_ENTRY(trajectory)
{
	lm_stamped_pose *poses = NULL;
	lm_relation *rel = NULL;
	size_t np = 0, nr = 0, na, nb;
	const uint8_t *b;
	char path[32];
	int fd;

	na = fuzz_split(data, size, &b, &nb);
	if (!b) {
		b = data;
		nb = size;
	}
	if ((fd = fuzz_file(path, data, na)) >= 0) {
		if (lm_trajectory_load(&poses, &np, path) < 0)
			poses = NULL, np = 0;
		fuzz_file_close(fd);
	}
	if ((fd = fuzz_file(path, b, nb)) >= 0) {
		if (lm_relations_load(&rel, &nr, path) < 0)
			rel = NULL, nr = 0;
		fuzz_file_close(fd);
	}
	{
		lm_relation_stats st;

		lm_relations_evaluate(&st, poses, np, rel, nr, 0.5);
		lm_relations_evaluate(&st, poses, np, rel, nr, 1e300);
	}
	if (lm_trajectory_check(poses, np) == 0) {
		lm_trajectory_at_options o = LM_TRAJECTORY_AT_OPTIONS_INIT;
		size_t i;

		o.max_gap_s = 1e300;
		for (i = 0; i < nr; i++) {
			lm_pose q;

			lm_trajectory_pose_at(&q, NULL, poses, np, rel[i].t1, NULL);
			lm_trajectory_pose_at(&q, NULL, poses, np, rel[i].t2, &o);
		}
	}
	free(poses);
	free(rel);
	return 0;
}
