/* bench/pca-sim: the scan sets of the PCA evaluation and benchmark.
 *
 *   pca-sim grid WORLD OUT [--step M] [--heading DEG]
 *       noise-free LMS scans (361 beams, mm mode) on the grid of
 *       tests/pca-sim.h: every 0.5 m and every 1 degree by default
 *   pca-sim test WORLD OUT --count N [--seed S] [--occluded SHARE]
 *                [--noise M] [--step M] [--anywhere]
 *       N scans (500) at random poses between the points of the --step
 *       grid (anywhere in free space with --anywhere), any heading, seed
 *       1, with Gaussian range noise (0.01 m) and people near the robot:
 *       SHARE (0.1) of the beams replaced by ranges of 0.5 to 2 m
 *
 * --text writes the text format instead of the binary one.
 * Poses keep 0.2 m from obstacles. Prints what it wrote. */
#include "config.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "pca-sim.h"
#include "test-util.h"

#define CLEARANCE_M 0.2
#define CHUNK 4096

static void die(int rc, const char *what)
{
	fprintf(stderr, "pca-sim: %s: %s\n", what,
		*lm_error_detail() ? lm_error_detail() : lm_strerror(rc));
	exit(1);
}

static void usage(void)
{
	fprintf(stderr, "usage: pca-sim grid WORLD OUT [--step M] [--heading DEG]\n"
			"       pca-sim test WORLD OUT [--count N] [--seed S] [--occluded SHARE]\n"
			"                    [--noise M] [--step M] [--anywhere] [--text]\n");
	exit(2);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "step", required_argument, NULL, 's' },
		{ "heading", required_argument, NULL, 'h' },
		{ "count", required_argument, NULL, 'n' },
		{ "seed", required_argument, NULL, 'r' },
		{ "occluded", required_argument, NULL, 'o' },
		{ "noise", required_argument, NULL, 'e' },
		{ "anywhere", no_argument, NULL, 'a' },
		{ "text", no_argument, NULL, 't' },
		{ NULL, 0, NULL, 0 }
	};
	lm_lms_model m = LM_LMS_MODEL_INIT;
	lm_raycast_options ro = LM_RAYCAST_OPTIONS_INIT;
	lm_scanset_writer *w;
	lm_scanset_info g;
	lm_raycaster *rc;
	lm_world *world;
	lm_pose *poses;
	float *r;
	size_t n = 500, i, done, occluded = 0;
	double share = 0.1, step = 0.5, heading = 1.0, noise = 0.01;
	unsigned long long seed = 1;
	int grid, err, c, anywhere = 0;
	lm_scanset_format format = LM_SCANSET_BINARY;

	while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
		switch (c) {
		case 's': step = atof(optarg); break;
		case 'h': heading = atof(optarg); break;
		case 'n': n = (size_t)atol(optarg); break;
		case 'r': seed = strtoull(optarg, NULL, 10); break;
		case 'o': share = atof(optarg); break;
		case 'e': noise = atof(optarg); break;
		case 'a': anywhere = 1; break;
		case 't': format = LM_SCANSET_TEXT; break;
		default: usage();
		}
	}
	if (argc - optind != 3 || !(step > 0.0) || !(heading > 0.0))
		usage();
	grid = !strcmp(argv[optind], "grid");
	if (!grid && strcmp(argv[optind], "test"))
		usage();
	if ((err = lm_world_load(&world, argv[optind + 1], NULL)) < 0)
		die(err, argv[optind + 1]);
	if ((err = lm_raycaster_new(&rc, world, &ro)) < 0)
		die(err, "ray caster");
	if (grid) {
		m.noise_m = 0.0;
		n = tu_grid_poses(world, step, heading, CLEARANCE_M, &poses);
	} else {
		tu_seed(seed);
		m.noise_m = noise;
		m.seed = seed;
		poses = malloc((n ? n : 1) * sizeof(*poses));
		if (!poses)
			abort();
		for (i = 0; i < n; i++)
			poses[i] = anywhere ? tu_free_pose(world, CLEARANCE_M)
					    : tu_between_pose(world, step, CLEARANCE_M);
	}
	lm_lms_model_geometry(&g, &m);
	r = malloc(CHUNK * g.rays * sizeof(*r));
	if (!r)
		abort();
	if ((err = lm_scanset_writer_open(&w, argv[optind + 2], &g, format)) < 0)
		die(err, argv[optind + 2]);
	for (done = 0; done < n; done += CHUNK) {
		size_t take = n - done < CHUNK ? n - done : CHUNK;

		if ((err = lm_lms_simulate(&m, rc, poses + done, take, done, r)) < 0)
			die(err, "simulation");
		for (i = 0; i < take; i++) {
			if (!grid && share > 0.0)
				occluded += tu_occlude(r + i * g.rays, g.rays, share, 0.5, 2.0);
			if ((err = lm_scanset_writer_add(w, &poses[done + i], r + i * g.rays)) < 0)
				die(err, argv[optind + 2]);
		}
	}
	if ((err = lm_scanset_writer_close(w)) < 0)
		die(err, argv[optind + 2]);
	printf("pca-sim: %s: %zu scans of %zu beams%s", argv[optind + 2], n, g.rays,
	       grid ? "\n" : "");
	if (!grid)
		printf(", noise %g m, %.1f %% of the beams occluded\n", m.noise_m,
		       n ? 100.0 * (double)occluded / (double)(n * g.rays) : 0.0);
	free(r);
	free(poses);
	lm_raycaster_free(rc);
	lm_world_free(world);
	return 0;
}
