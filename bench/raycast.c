/*
 * bench/raycast: rays per second of the ray caster on a large map, the
 * plain cell-by-cell traversal and the accelerated one on 1 and N threads
 * side by side in one run (the machine is shared: only ratios measured
 * together mean much). The demo world is tiled until the map has at least
 * 2000 x 2000 cells; poses are random free cells, each casting an LMS
 * fan. Exits 1 if the accelerated results differ from the plain ones.
 *
 *   bench/raycast [--poses N] [--rays N] [--max-range M] [--threads N]
 *                 [--repeat N] [--min-cells N] [WORLD]
 */
#include "config.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <lasmap.h>
#include "bench-clock.h"

static void die(const char *what)
{
	fprintf(stderr, "bench/raycast: %s: %s\n", what, lm_error_detail());
	exit(1);
}

/* The world repeated tx x ty times. */
static lm_world *tile(const lm_world *w, size_t tx, size_t ty)
{
	size_t W = lm_world_width(w), H = lm_world_height(w), x, y;
	lm_pose o = lm_world_origin(w);
	lm_world *big;

	if (lm_world_new(&big, W * tx, H * ty, lm_world_resolution(w), &o) < 0)
		die("tiling");
	for (y = 0; y < H * ty; y++)
		for (x = 0; x < W * tx; x++)
			lm_world_set_cell(big, (long)x, (long)y,
					  lm_world_cell(w, (long)(x % W), (long)(y % H)));
	return big;
}

static unsigned long long rng = 0x2545F4914F6CDD1DULL;

static double uniform(double lo, double hi)
{
	rng ^= rng >> 12;
	rng ^= rng << 25;
	rng ^= rng >> 27;
	return lo + (hi - lo) * (double)((rng * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

/* Best wall-clock time of `repeat` runs of the fans, and the processor
 * time (all threads) of that run: on a shared machine the wall clock
 * counts the time other programs had the cores, the processor time does
 * not. */
typedef struct timing {
	double wall, cpu;
} timing;

static timing best_time(const lm_raycaster *rc, const lm_pose *poses, size_t n,
			size_t rays, double maxr, float *out, int repeat)
{
	timing best = { INFINITY, INFINITY };
	int k;

	for (k = 0; k < repeat; k++) {
		double w0 = bench_wall_s(), c0 = bench_cpu_s();

		if (lm_raycast_fans(rc, poses, n, rays, -M_PI / 2, M_PI / (double)(rays - 1),
				    maxr, out) < 0)
			die("casting");
		w0 = bench_wall_s() - w0;
		c0 = bench_cpu_s() - c0;
		if (w0 < best.wall) {
			best.wall = w0;
			best.cpu = c0;
		}
	}
	return best;
}

static void report(const char *what, size_t total, timing t, timing base,
		   timing one)
{
	printf("  %-26s %6.2f M rays/s  (%5.2f x plain", what,
	       (double)total / t.wall / 1e6, base.wall / t.wall);
	if (one.wall > 0.0)
		printf(", %.2f x 1 thread", one.wall / t.wall);
	printf(");  %6.2f M rays per CPU second\n", (double)total / t.cpu / 1e6);
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "poses", required_argument, NULL, 'p' },
		{ "rays", required_argument, NULL, 'r' },
		{ "max-range", required_argument, NULL, 'm' },
		{ "threads", required_argument, NULL, 't' },
		{ "repeat", required_argument, NULL, 'n' },
		{ "min-cells", required_argument, NULL, 'c' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	const char *path = LASMAP_SRCDIR "/data/office.yaml";
	size_t npose = 20000, rays = 361, min_cells = 2000, tx, ty, k, total, i;
	unsigned threads = (unsigned)sysconf(_SC_NPROCESSORS_ONLN);
	double maxr = 8.191, t_build;
	timing t_plain, t_one, t_many, none = { 0.0, 0.0 };
	char label[64];
	lm_raycast_options opt = LM_RAYCAST_OPTIONS_INIT;
	lm_raycaster *plain, *one, *many;
	int repeat = 3, c, same = 1;
	float *a, *b;
	lm_pose *poses;
	lm_world *w, *big;

	while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
		switch (c) {
		case 'p': npose = strtoul(optarg, NULL, 10); break;
		case 'r': rays = strtoul(optarg, NULL, 10); break;
		case 'm': maxr = strtod(optarg, NULL); break;
		case 't': threads = (unsigned)strtoul(optarg, NULL, 10); break;
		case 'n': repeat = atoi(optarg); break;
		case 'c': min_cells = strtoul(optarg, NULL, 10); break;
		default:
			printf("usage: %s [--poses N (20000)] [--rays N (361)] "
			       "[--max-range M (8.191)] [--threads N (online CPUs)] "
			       "[--repeat N (3)] [--min-cells N (2000)] [WORLD (%s)]\n",
			       argv[0], path);
			return c == 'h' ? 0 : 2;
		}
	}
	if (optind < argc)
		path = argv[optind];
	if (npose < 1 || rays < 2 || rays > LM_SCAN_MAX_RAYS || repeat < 1 || threads < 1) {
		fprintf(stderr, "bench/raycast: bad arguments\n");
		return 2;
	}
	if (lm_world_load(&w, path, NULL) < 0)
		die(path);
	tx = (min_cells + lm_world_width(w) - 1) / lm_world_width(w);
	ty = (min_cells + lm_world_height(w) - 1) / lm_world_height(w);
	big = tile(w, tx, ty);

	poses = malloc(npose * sizeof(*poses));
	total = npose * rays;
	a = malloc(total * sizeof(float));
	b = malloc(total * sizeof(float));
	if (!poses || !a || !b) {
		fprintf(stderr, "bench/raycast: out of memory\n");
		return 1;
	}
	{
		lm_bbox box = lm_world_bbox(big);

		for (k = 0; k < npose;) {
			long ix, iy;

			poses[k].x = uniform(box.xmin, box.xmax);
			poses[k].y = uniform(box.ymin, box.ymax);
			poses[k].theta = uniform(-M_PI, M_PI);
			if (lm_world_locate(big, poses[k].x, poses[k].y, &ix, &iy) == 0 &&
			    lm_world_cell(big, ix, iy) == LM_CELL_FREE)
				k++;
		}
	}
	opt.threads = 1;
	opt.accelerate = 0;
	if (lm_raycaster_new(&plain, big, &opt) < 0)
		die("caster");
	opt.accelerate = 1;
	t_build = bench_wall_s();
	if (lm_raycaster_new(&one, big, &opt) < 0)
		die("caster");
	t_build = bench_wall_s() - t_build;
	opt.threads = threads;
	if (lm_raycaster_new(&many, big, &opt) < 0)
		die("caster");

	printf("bench/raycast: map %zu x %zu cells at %g m (%s tiled %zu x %zu), "
	       "%zu poses x %zu rays, max range %g m, best of %d; caster built in %.3f s\n",
	       lm_world_width(big), lm_world_height(big), lm_world_resolution(big),
	       path, tx, ty, npose, rays, maxr, repeat, t_build);
	t_plain = best_time(plain, poses, npose, rays, maxr, a, repeat);
	t_one = best_time(one, poses, npose, rays, maxr, b, repeat);
	for (i = 0; i < total; i++)
		same &= a[i] == b[i] || (isinf(a[i]) && isinf(b[i]));
	t_many = best_time(many, poses, npose, rays, maxr, b, repeat);
	for (i = 0; i < total; i++)
		same &= a[i] == b[i] || (isinf(a[i]) && isinf(b[i]));
	report("plain traversal, 1 thread", total, t_plain, t_plain, none);
	report("accelerated, 1 thread", total, t_one, t_plain, none);
	snprintf(label, sizeof(label), "accelerated, %u threads", threads);
	report(label, total, t_many, t_plain, t_one);
	printf("  results identical to the plain traversal: %s\n", same ? "yes" : "NO");
	lm_raycaster_free(plain);
	lm_raycaster_free(one);
	lm_raycaster_free(many);
	lm_world_free(w);
	lm_world_free(big);
	free(poses);
	free(a);
	free(b);
	return same ? 0 : 1;
}
