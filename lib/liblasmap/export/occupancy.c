/* ROS occupancy walls: instead of one circle per map point, a cell is an
 * obstacle when the rays that ended in it outnumber the rays that passed
 * through it. Points scattered in front of a wall (pose and range noise)
 * are crossed by other scans' rays and drop out, so walls come out one
 * cell thick and doorways the laser saw through stay open. The free
 * space is still the scans' polygons that Ghostscript filled; this pass
 * paints the obstacles into its raster. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "export-private.h"
#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "scan-private.h"

typedef struct counts {
	uint32_t *hit, *pass;
	int w, h;
} counts;

static void bump(uint32_t *c)
{
	if (*c < UINT32_MAX)
		(*c)++;
}

/* Fewest cells' worth of ray a hit keeps to itself at grazing incidence:
 * sin(incidence) is taken as at least this. */
#define MIN_SIN_INCIDENCE 0.1

/* Amanatides–Woo walk from a to b (pixel units, y up): every cell
 * entered before the last `spare` pixels of the ray gets a pass; b's cell
 * a hit when the ray ended on an obstacle. */
static void trace(counts *c, double ax, double ay, double bx, double by,
		  int hit, double spare)
{
	long cx = (long)floor(ax), cy = (long)floor(ay);
	long ex = (long)floor(bx), ey = (long)floor(by);
	double dx = bx - ax, dy = by - ay, len = hypot(dx, dy);
	double t_spare = len > 0.0 ? 1.0 - spare / len : 0.0, t_in = 0.0;
	int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
	double tdx = dx != 0.0 ? fabs(1.0 / dx) : INFINITY;
	double tdy = dy != 0.0 ? fabs(1.0 / dy) : INFINITY;
	double tx = dx != 0.0 ? ((sx > 0 ? (double)(cx + 1) - ax : ax - (double)cx) * tdx) : INFINITY;
	double ty = dy != 0.0 ? ((sy > 0 ? (double)(cy + 1) - ay : ay - (double)cy) * tdy) : INFINITY;
	long steps = labs(ex - cx) + labs(ey - cy);

	for (; steps >= 0; steps--) {
		int last = cx == ex && cy == ey;

		if (cx >= 0 && cy >= 0 && cx < c->w && cy < c->h) {
			size_t at = (size_t)cy * (size_t)c->w + (size_t)cx;

			if (last) {
				if (hit)
					bump(&c->hit[at]);
			} else if (t_in <= t_spare) {
				bump(&c->pass[at]);
			}
		}
		if (last)
			break;
		if (tx < ty) {
			t_in = tx;
			cx += sx;
			tx += tdx;
		} else {
			t_in = ty;
			cy += sy;
			ty += tdy;
		}
	}
}

/* How much of the end of valid ray i (pixels) passes nothing: one cell
 * across the surface it hit, i.e. 1 / sin(incidence) cells along the
 * ray, with the surface's direction from the neighbouring points. A ray
 * that meets a wall at a grazing angle runs inside the wall's row of
 * cells for a while before it ends; those cells are that wall. */
static double spare_px(const lm_scan *s, size_t i)
{
	const lm_point *q = &s->point[i];
	double r = hypot(q->x, q->y), tx, ty, tl, sn;

	if (i == 0 || i + 1 >= s->n || s->status[i - 1] != LM_RAY_VALID ||
	    s->status[i + 1] != LM_RAY_VALID || !(r > 0.0))
		return 1.0;
	tx = s->point[i + 1].x - s->point[i - 1].x;
	ty = s->point[i + 1].y - s->point[i - 1].y;
	tl = hypot(tx, ty);
	if (!(tl > 0.0) || tl > 0.5 * r) /* not one surface */
		return 1.0;
	sn = fabs(q->x * ty - q->y * tx) / (r * tl);
	return 1.0 / fmax(sn, MIN_SIN_INCIDENCE);
}

static void count_scan(counts *c, const lm__layout *l, const lm_scan *s,
		       const lm_pose *p)
{
	double res = l->info.resolution_m;
	double ox = l->info.origin.x, oy = l->info.origin.y;
	size_t i;

	for (i = 0; i < s->n; i++) {
		int valid = s->status[i] == LM_RAY_VALID;
		lm_point q, g;

		if (!lm__export_free_end(s, i, l->free_cap_m, &q))
			continue;
		g = lm_pose_apply(p, q);
		trace(c, (p->x - ox) / res, (p->y - oy) / res,
		      (g.x - ox) / res, (g.y - oy) / res, valid,
		      valid ? spare_px(s, i) : 0.0);
	}
}

int lm__occupancy_paint(const char *pgm_tmp, const lm_map *m,
			const lm__layout *l, const char *name)
{
	counts c = { NULL, NULL, l->info.width_px, l->info.height_px };
	size_t n = (size_t)c.w * (size_t)c.h, i;
	unsigned char *px = NULL;
	FILE *f = NULL;
	int rc = 0;

	c.hit = calloc(n, sizeof(*c.hit));
	c.pass = calloc(n, sizeof(*c.pass));
	px = malloc(n);
	if (!c.hit || !c.pass || !px) {
		rc = lm_error_set(LM_ENOMEM, "export: out of memory for a %d x %d "
				  "occupancy grid", c.w, c.h);
		goto out;
	}
	for (i = 0; i < lm_map_count(m); i++) {
		lm_pose p = lm_map_pose(m, i);

		count_scan(&c, l, lm_map_scan(m, i), &p);
	}
	/* lm__gs_render checked a whole w x h P5 came out: the pixels are
	 * the file's last w x h bytes, top row first. */
	f = fopen(pgm_tmp, "r+b");
	if (!f || fseek(f, -(long)n, SEEK_END) != 0 || fread(px, 1, n, f) != n) {
		rc = lm_error_set(LM_EIO, "%s: %s", name, strerror(errno ? errno : EIO));
		goto out;
	}
	for (i = 0; i < n; i++) {
		size_t row = (size_t)c.h - 1 - i / (size_t)c.w, col = i % (size_t)c.w;
		size_t at = row * (size_t)c.w + col;

		if (c.hit[i] > c.pass[i])
			px[at] = LM__GREY_OCCUPIED;
	}
	if (fseek(f, -(long)n, SEEK_END) != 0 || fwrite(px, 1, n, f) != n ||
	    fflush(f) != 0)
		rc = lm_error_set(LM_EIO, "%s: %s", name, strerror(errno ? errno : EIO));
out:
	if (f && fclose(f) != 0 && rc == 0)
		rc = lm_error_set(LM_EIO, "%s: %s", name, strerror(errno ? errno : EIO));
	free(c.hit);
	free(c.pass);
	free(px);
	return rc;
}
