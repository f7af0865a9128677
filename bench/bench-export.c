/* bench-export: how long the map export takes (EPS write, Ghostscript
 * raster) on a map of about 100,000 points, at 1 cm (Stage) and 5 cm
 * (ROS). Without an argument the map is a synthetic 30 m × 20 m floor of
 * rooms off a corridor, scanned from random poses with exact readings;
 * with MAP.lmap, that map. Each figure is the median of three runs. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lasmap.h>

#include "cli.h"

#define TARGET_POINTS 100000
#define RUNS 3

typedef struct wall {
	double x0, y0, x1, y1;
} wall;

static wall walls[64];
static size_t nwalls;

static void add_wall(double x0, double y0, double x1, double y1)
{
	walls[nwalls].x0 = x0;
	walls[nwalls].y0 = y0;
	walls[nwalls].x1 = x1;
	walls[nwalls].y1 = y1;
	nwalls++;
}

/* Outer walls, a corridor along y = 9..11 with a 1 m door into every
 * 5 m room on each side. */
static void build_floor(void)
{
	int k;

	add_wall(0, 0, 30, 0);
	add_wall(30, 0, 30, 20);
	add_wall(30, 20, 0, 20);
	add_wall(0, 20, 0, 0);
	for (k = 0; k < 6; k++) {
		double x = 5.0 * k;

		add_wall(x, 9, x + 2, 9);
		add_wall(x + 3, 9, x + 5, 9);
		add_wall(x, 11, x + 2, 11);
		add_wall(x + 3, 11, x + 5, 11);
		if (k > 0) {
			add_wall(x, 0, x, 9);
			add_wall(x, 11, x, 20);
		}
	}
}

static double cast(double px, double py, double a)
{
	double dx = cos(a), dy = sin(a), best = INFINITY;
	size_t i;

	for (i = 0; i < nwalls; i++) {
		const wall *w = &walls[i];
		double ex = w->x1 - w->x0, ey = w->y1 - w->y0;
		double den = dx * ey - dy * ex, t, u;

		if (fabs(den) < 1e-12)
			continue;
		t = ((w->x0 - px) * ey - (w->y0 - py) * ex) / den;
		u = ((w->x0 - px) * dy - (w->y0 - py) * dx) / den;
		if (t > 1e-9 && u >= 0.0 && u <= 1.0 && t < best)
			best = t;
	}
	return best;
}

static unsigned long long rng = 0x9E3779B97F4A7C15ULL;

static double uniform(double lo, double hi)
{
	rng ^= rng >> 12;
	rng ^= rng << 25;
	rng ^= rng >> 27;
	return lo + (hi - lo) * (double)((rng * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

static lm_map *synthetic_map(void)
{
	lm_map *m;
	int rc;

	build_floor();
	if ((rc = lm_map_new(&m)) < 0)
		cli_fail(rc, "map");
	while (lm_map_point_count(m) < TARGET_POINTS) {
		lm_pose p;
		lm_scan *s;
		size_t i;

		/* Anywhere at least 0.3 m from a wall of the 5 m grid. */
		p.x = uniform(0.3, 29.7);
		p.y = uniform(0.3, 19.7);
		p.theta = uniform(-M_PI, M_PI);
		if (fmod(p.x, 5.0) < 0.3 || fmod(p.x, 5.0) > 4.7 ||
		    fabs(p.y - 9.0) < 0.3 || fabs(p.y - 11.0) < 0.3)
			continue;
		if ((rc = lm_scan_new(&s, 181, LM_DEG2RAD(-90), LM_DEG2RAD(1), 8.191)) < 0)
			cli_fail(rc, "scan");
		for (i = 0; i < 181; i++)
			lm_scan_set_range(s, i, cast(p.x, p.y, p.theta +
						     LM_DEG2RAD(-90.0 + (double)i)));
		if ((rc = lm_map_add(m, s, &p)) < 0)
			cli_fail(rc, "map");
		lm_scan_free(s);
	}
	return m;
}

static int by_value(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

static double median(double *v)
{
	qsort(v, RUNS, sizeof(*v), by_value);
	return v[RUNS / 2];
}

static long file_size(const char *path)
{
	struct stat st;

	return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

static void bench(const lm_map *m, lm_map_convention conv, double res,
		  const char *dir)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_export_info in;
	char eps[4096], pgm[4096];
	double t_eps[RUNS], t_all[RUNS], e, a;
	int run, rc;

	snprintf(eps, sizeof(eps), "%s/bench.eps", dir);
	snprintf(pgm, sizeof(pgm), "%s/bench.pgm", dir);
	o.convention = conv;
	o.resolution_m = res;
	for (run = 0; run < RUNS; run++) {
		double t0 = cli_now();

		if ((rc = lm_export_eps(&in, m, &o, eps)) < 0)
			cli_fail(rc, "EPS");
		t_eps[run] = cli_now() - t0;
		o.pgm_path = pgm;
		t0 = cli_now();
		if ((rc = lm_map_export(&in, m, &o)) < 0)
			cli_fail(rc, "export");
		t_all[run] = cli_now() - t0;
		o.pgm_path = NULL;
	}
	e = median(t_eps);
	a = median(t_all);
	printf("%-5s %.2f m: %5d x %5d px, EPS %5.1f MB in %.3f s, "
	       "Ghostscript raster %.3f s, whole export %.3f s\n",
	       conv == LM_MAP_CONVENTION_ROS ? "ros" : "stage", res, in.width_px,
	       in.height_px, (double)file_size(eps) / 1e6, e, a - e, a);
	unlink(eps);
	unlink(pgm);
	snprintf(pgm, sizeof(pgm), "%s/bench.yaml", dir);
	unlink(pgm);
}

int main(int argc, char **argv)
{
	char dir[] = "/tmp/lasmap-bench-XXXXXX";
	lm_map *m = NULL;
	lm_bbox b;
	int rc;

	cli_init("bench-export");
	if (argc > 2)
		cli_usage_error("usage: bench-export [MAP.lmap]");
	if (argc == 2 && (rc = lm_map_load(&m, argv[1])) < 0)
		cli_fail(rc, "%s", argv[1]);
	if (!m)
		m = synthetic_map();
	if ((rc = lm_map_bbox(&b, m)) < 0)
		cli_fail(rc, "map");
	if (!mkdtemp(dir))
		cli_fail(LM_EIO, "%s", dir);
	printf("map: %s, %zu scans, %zu points, %.1f x %.1f m\n",
	       argc == 2 ? argv[1] : "synthetic floor", lm_map_count(m),
	       lm_map_point_count(m), b.xmax - b.xmin, b.ymax - b.ymin);
	bench(m, LM_MAP_CONVENTION_STAGE, 0.01, dir);
	bench(m, LM_MAP_CONVENTION_ROS, 0.05, dir);
	bench(m, LM_MAP_CONVENTION_ROS, 0.01, dir);
	bench(m, LM_MAP_CONVENTION_STAGE, 0.05, dir);
	rmdir(dir);
	lm_map_free(m);
	return 0;
}
