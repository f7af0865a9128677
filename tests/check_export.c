/* Map export: EPS, Ghostscript PGM (really run) compared pixel by pixel
 * with a raster computed here, both conventions, the ROS YAML, locales
 * and the failure paths. */
#include "config.h"

#include <dirent.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <yaml.h>

#include <lasmap.h>

#include "test-util.h"

/* Pixels closer than this to a shape's edge (pixels) may go either way:
 * PostScript paints a pixel the shape touches, and Ghostscript's curves
 * and our 3-decimal coordinates are exact only to a few hundredths. */
#define EDGE_TOL 0.05

/* ------------------------------------------------------ the known map */

/* An 8 × 5 m room centred on the origin, with a 1 m doorway in its east
 * wall (y in [0.5, 1.5]) through which the laser sees nothing. */
#define ROOM_X 4.0
#define ROOM_Y 2.5
#define MAX_RANGE 8.0

static double room_range(double px, double py, double a)
{
	double c = cos(a), s = sin(a), t = INFINITY, hy;

	if (c > 1e-12)
		t = fmin(t, (ROOM_X - px) / c);
	else if (c < -1e-12)
		t = fmin(t, (-ROOM_X - px) / c);
	if (s > 1e-12)
		t = fmin(t, (ROOM_Y - py) / s);
	else if (s < -1e-12)
		t = fmin(t, (-ROOM_Y - py) / s);
	hy = py + t * s;
	if (fabs(px + t * c - ROOM_X) < 1e-9 && hy > 0.5 && hy < 1.5)
		return INFINITY; /* through the doorway */
	return t;
}

static const lm_pose room_poses[3] = {
	{ -2.0, -1.0, 0.3 }, { 1.5, 0.5, 0.1 }, { 0.0, 0.0, -1.2 }
};
static const lm_pose point_scan_pose = { -3.0, 1.5, 0.0 };

static lm_map *room_map(void)
{
	lm_map *m = NULL;
	lm_point pts[90];
	lm_scan *s;
	size_t i, k;

	tu_seed(42);
	ck_assert_int_eq(lm_map_new(&m), 0);
	for (k = 0; k < 3; k++) {
		const lm_pose *p = &room_poses[k];

		ck_assert_int_eq(lm_scan_new(&s, 181, LM_DEG2RAD(-90), LM_DEG2RAD(1),
					     MAX_RANGE), 0);
		for (i = 0; i < 181; i++) {
			double a = p->theta + LM_DEG2RAD(-90.0 + (double)i);

			lm_scan_set_range(s, i, room_range(p->x, p->y, a) + tu_gauss(0.005));
		}
		lm_scan_set_range(s, 20 + k, 0.0);           /* no echo */
		lm_scan_invalidate(s, 60, LM_RAY_DAZZLE);
		ck_assert_int_eq(lm_map_add(m, s, p), 0);
		lm_scan_free(s);
	}
	/* A point scan of the west and north walls, its points in no
	 * particular order. */
	for (i = 0; i < 90; i++) {
		double a = LM_DEG2RAD(95.0 + (double)i);
		double r = room_range(point_scan_pose.x, point_scan_pose.y, a);

		pts[i].x = r * cos(a);
		pts[i].y = r * sin(a);
	}
	for (i = 89; i > 0; i--) {
		size_t j = (size_t)tu_uniform(0, (double)i + 1);
		lm_point t = pts[i];

		pts[i] = pts[j];
		pts[j] = t;
	}
	ck_assert_int_eq(lm_scan_new_points(&s, pts, 90), 0);
	ck_assert_int_eq(lm_map_add(m, s, &point_scan_pose), 0);
	lm_scan_free(s);
	return m;
}

/* ------------------------------------------------ independent raster */

typedef struct ref_poly {
	double *x, *y; /* vertices (pixels) */
	size_t n;
} ref_poly;

typedef struct reference {
	int w, h;
	double ox, oy, res, radius_px;
	double *cx, *cy; /* circle centres (pixels) */
	size_t ncircles;
	ref_poly poly[8];
	size_t npoly;
} reference;

static void grow(double *lo_x, double *lo_y, double *hi_x, double *hi_y,
		 double x, double y)
{
	*lo_x = fmin(*lo_x, x);
	*lo_y = fmin(*lo_y, y);
	*hi_x = fmax(*hi_x, x);
	*hi_y = fmax(*hi_y, y);
}

static int by_angle(const void *a, const void *b)
{
	const double *u = a, *v = b;

	return (u[0] > v[0]) - (u[0] < v[0]);
}

/* What the image must show, from the scans' readings, written out here
 * without the library's geometry code. */
static void make_reference(reference *r, const lm_map *m, double res,
			   double margin, double radius_m, int ros, double cap)
{
	double lo_x = INFINITY, lo_y = INFINITY, hi_x = -INFINITY, hi_y = -INFINITY;
	double *wx, *wy, *vx, *vy;
	size_t i, j, n = 0, cap_pts = lm_map_point_count(m);

	memset(r, 0, sizeof(*r));
	wx = malloc(cap_pts * sizeof(*wx));
	wy = malloc(cap_pts * sizeof(*wy));
	for (i = 0; i < lm_map_count(m); i++) {
		const lm_scan *s = lm_map_scan(m, i);
		lm_pose p = lm_map_pose(m, i);
		double (*ang)[3] = malloc(lm_scan_size(s) * sizeof(*ang));
		size_t nv = 0;

		grow(&lo_x, &lo_y, &hi_x, &hi_y, p.x, p.y);
		for (j = 0; j < lm_scan_size(s); j++) {
			lm_ray_status st = lm_scan_status(s, j);
			double a, d, gx, gy, mid = 0.0;

			if (lm_scan_is_polar(s)) {
				a = lm_scan_start_angle(s) + (double)j * lm_scan_step(s);
				d = st == LM_RAY_VALID ? lm_scan_range(s, j) :
				    st == LM_RAY_OUT_OF_RANGE && ros ? fmin(cap, MAX_RANGE) : 0.0;
			} else {
				lm_point q = lm_scan_point(s, j);

				/* Bearing measured from the scan's middle (140°), so
				 * that sorting needs no wrap-around. */
				a = atan2(q.y, q.x);
				d = hypot(q.x, q.y);
				mid = atan2(sin(a - LM_DEG2RAD(140.0)),
					    cos(a - LM_DEG2RAD(140.0)));
			}
			gx = p.x + d * cos(p.theta + a);
			gy = p.y + d * sin(p.theta + a);
			if (st == LM_RAY_VALID) {
				wx[n] = gx;
				wy[n] = gy;
				n++;
			}
			if (ros) {
				ang[nv][0] = lm_scan_is_polar(s) ? a : mid;
				ang[nv][1] = gx; /* the sensor itself when d = 0 */
				ang[nv][2] = gy;
				nv++;
			}
			if (d > 0.0)
				grow(&lo_x, &lo_y, &hi_x, &hi_y, gx, gy);
		}
		if (ros) {
			ref_poly *pg = &r->poly[r->npoly++];

			if (!lm_scan_is_polar(s))
				qsort(ang, nv, sizeof(*ang), by_angle);
			pg->x = malloc((nv + 1) * sizeof(double));
			pg->y = malloc((nv + 1) * sizeof(double));
			pg->x[0] = p.x;
			pg->y[0] = p.y;
			for (j = 0; j < nv; j++) {
				pg->x[j + 1] = ang[j][1];
				pg->y[j + 1] = ang[j][2];
			}
			pg->n = nv + 1;
		}
		free(ang);
	}
	r->res = res;
	r->ox = floor((lo_x - margin) / res) * res;
	r->oy = floor((lo_y - margin) / res) * res;
	r->w = (int)ceil((hi_x + margin - r->ox) / res);
	r->h = (int)ceil((hi_y + margin - r->oy) / res);
	r->radius_px = radius_m > 0 ? radius_m / res : fmax(0.5, 0.01 / res);
	r->cx = malloc(n * sizeof(double));
	r->cy = malloc(n * sizeof(double));
	for (i = 0; i < n; i++) {
		r->cx[i] = (wx[i] - r->ox) / res;
		r->cy[i] = (wy[i] - r->oy) / res;
	}
	r->ncircles = n;
	for (i = 0; i < r->npoly; i++) {
		vx = r->poly[i].x;
		vy = r->poly[i].y;
		for (j = 0; j < r->poly[i].n; j++) {
			vx[j] = (vx[j] - r->ox) / res;
			vy[j] = (vy[j] - r->oy) / res;
		}
	}
	free(wx);
	free(wy);
}

static void free_reference(reference *r)
{
	size_t i;

	free(r->cx);
	free(r->cy);
	for (i = 0; i < r->npoly; i++) {
		free(r->poly[i].x);
		free(r->poly[i].y);
	}
}

/* Distance from a point to the unit pixel square with lower-left corner
 * (x0, y0). */
static double point_box(double px, double py, double x0, double y0)
{
	double dx = fmax(fmax(x0 - px, 0.0), px - (x0 + 1.0));
	double dy = fmax(fmax(y0 - py, 0.0), py - (y0 + 1.0));

	return hypot(dx, dy);
}

static double point_segment(double px, double py, double ax, double ay,
			    double bx, double by)
{
	double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy, t;

	t = l2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / l2 : 0.0;
	t = fmin(fmax(t, 0.0), 1.0);
	return hypot(px - (ax + t * dx), py - (ay + t * dy));
}

/* Liang–Barsky: does segment ab meet the square? */
static int segment_hits_box(double ax, double ay, double bx, double by,
			    double x0, double y0)
{
	double t0 = 0.0, t1 = 1.0, dx = bx - ax, dy = by - ay;
	double p[4] = { -dx, dx, -dy, dy };
	double q[4] = { ax - x0, x0 + 1.0 - ax, ay - y0, y0 + 1.0 - ay };
	int k;

	for (k = 0; k < 4; k++) {
		if (p[k] == 0.0) {
			if (q[k] < 0.0)
				return 0;
			continue;
		}
		if (p[k] < 0.0)
			t0 = fmax(t0, q[k] / p[k]);
		else
			t1 = fmin(t1, q[k] / p[k]);
		if (t0 > t1)
			return 0;
	}
	return 1;
}

static double segment_box(double ax, double ay, double bx, double by,
			  double x0, double y0)
{
	double d;

	if (segment_hits_box(ax, ay, bx, by, x0, y0))
		return 0.0;
	d = fmin(point_box(ax, ay, x0, y0), point_box(bx, by, x0, y0));
	d = fmin(d, point_segment(x0, y0, ax, ay, bx, by));
	d = fmin(d, point_segment(x0 + 1, y0, ax, ay, bx, by));
	d = fmin(d, point_segment(x0, y0 + 1, ax, ay, bx, by));
	return fmin(d, point_segment(x0 + 1, y0 + 1, ax, ay, bx, by));
}

static int point_in_poly(const ref_poly *pg, double px, double py)
{
	size_t i, j;
	int in = 0;

	for (i = 0, j = pg->n - 1; i < pg->n; j = i++) {
		double xi = pg->x[i], yi = pg->y[i], xj = pg->x[j], yj = pg->y[j];

		if ((yi > py) != (yj > py) &&
		    px < (xj - xi) * (py - yi) / (yj - yi) + xi)
			in = !in;
	}
	return in;
}

/* Pixel (col, row) has row 0 at the top; its square in EPS units has
 * lower-left corner (col, h - 1 - row). */
enum { MUST_NOT = 0, MAYBE = 1, MUST = 2 };

/* circle[k]: whether pixel k must, may or must not be inside a circle. */
static unsigned char *circle_classes(const reference *r)
{
	size_t np = (size_t)r->w * (size_t)r->h, i;
	unsigned char *cls = malloc(np);
	double *dmin = malloc(np * sizeof(*dmin));
	int reach = (int)ceil(r->radius_px) + 2;

	for (i = 0; i < np; i++)
		dmin[i] = INFINITY;
	for (i = 0; i < r->ncircles; i++) {
		int c0 = (int)floor(r->cx[i]) - reach, c1 = (int)floor(r->cx[i]) + reach;
		int y0 = (int)floor(r->cy[i]) - reach, y1 = (int)floor(r->cy[i]) + reach;
		int c, y;

		for (y = y0; y <= y1; y++)
			for (c = c0; c <= c1; c++) {
				size_t k;
				double d;

				if (c < 0 || c >= r->w || y < 0 || y >= r->h)
					continue;
				k = (size_t)(r->h - 1 - y) * (size_t)r->w + (size_t)c;
				d = point_box(r->cx[i], r->cy[i], c, y);
				if (d < dmin[k])
					dmin[k] = d;
			}
	}
	for (i = 0; i < np; i++)
		cls[i] = dmin[i] < r->radius_px - EDGE_TOL ? MUST :
			 dmin[i] > r->radius_px + EDGE_TOL ? MUST_NOT : MAYBE;
	free(dmin);
	return cls;
}

/* free[k]: whether pixel k must, may or must not be free space. */
static unsigned char *free_classes(const reference *r)
{
	size_t np = (size_t)r->w * (size_t)r->h, i, e;
	unsigned char *cls = calloc(np, 1), *near = malloc(np);

	for (i = 0; i < r->npoly; i++) {
		const ref_poly *pg = &r->poly[i];
		int y, c;

		memset(near, 0, np);
		for (e = 0; e < pg->n; e++) {
			size_t f = (e + 1) % pg->n;
			double ax = pg->x[e], ay = pg->y[e], bx = pg->x[f], by = pg->y[f];

			for (y = (int)floor(fmin(ay, by)) - 1; y <= (int)floor(fmax(ay, by)) + 1; y++)
				for (c = (int)floor(fmin(ax, bx)) - 1;
				     c <= (int)floor(fmax(ax, bx)) + 1; c++) {
					if (c < 0 || c >= r->w || y < 0 || y >= r->h)
						continue;
					if (segment_box(ax, ay, bx, by, c, y) <= EDGE_TOL)
						near[(size_t)(r->h - 1 - y) * (size_t)r->w +
						     (size_t)c] = 1;
				}
		}
		for (y = 0; y < r->h; y++)
			for (c = 0; c < r->w; c++) {
				size_t k = (size_t)(r->h - 1 - y) * (size_t)r->w + (size_t)c;

				if (near[k]) {
					if (cls[k] == MUST_NOT)
						cls[k] = MAYBE;
				} else if (point_in_poly(pg, c + 0.5, y + 0.5)) {
					cls[k] = MUST;
				}
			}
	}
	free(near);
	return cls;
}

static unsigned char *read_pgm(const char *path, int *w, int *h)
{
	size_t len, at = 2;
	char *d = tu_read(path, &len);
	long v[3];
	int k;
	unsigned char *px;

	ck_assert_msg(len > 2 && d[0] == 'P' && d[1] == '5', "%s is not a PGM P5", path);
	for (k = 0; k < 3; k++) {
		for (;;) {
			if (d[at] == '#')
				while (at < len && d[at] != '\n')
					at++;
			else if (d[at] == ' ' || d[at] == '\n' || d[at] == '\r' || d[at] == '\t')
				at++;
			else
				break;
		}
		v[k] = strtol(d + at, NULL, 10);
		while (at < len && d[at] >= '0' && d[at] <= '9')
			at++;
	}
	at++;
	ck_assert_int_eq(v[2], 255);
	ck_assert_uint_eq(len - at, (size_t)(v[0] * v[1]));
	*w = (int)v[0];
	*h = (int)v[1];
	px = malloc(len - at);
	memcpy(px, d + at, len - at);
	free(d);
	return px;
}

typedef struct tally {
	size_t must[256];   /* pixels whose value was forced, by value */
	size_t either;      /* pixels on an edge */
} tally;

/* Compare the image with the reference: each pixel's value must be one
 * the reference allows. */
static void compare(const unsigned char *px, const reference *r, int ros,
		    tally *t)
{
	unsigned char *circ = circle_classes(r);
	unsigned char *fr = ros ? free_classes(r) : NULL;
	size_t k, np = (size_t)r->w * (size_t)r->h;

	memset(t, 0, sizeof(*t));
	for (k = 0; k < np; k++) {
		int v = px[k], ok;
		int obstacle = ros ? 0 : 255;
		int ground_must = ros ? (fr[k] == MUST ? 254 : fr[k] == MUST_NOT ? 205 : -1) : 0;

		if (circ[k] == MUST) {
			ok = v == obstacle;
			t->must[obstacle] += ok;
		} else if (ground_must >= 0 && circ[k] == MUST_NOT) {
			ok = v == ground_must;
			t->must[ground_must] += ok;
		} else {
			ok = (circ[k] == MAYBE && v == obstacle) ||
			     (ground_must >= 0 ? v == ground_must : v == 254 || v == 205);
			t->either++;
		}
		ck_assert_msg(ok, "pixel (%zu, %zu) is %d: circle class %d, free class %d",
			      k % (size_t)r->w, k / (size_t)r->w, v, circ[k],
			      fr ? fr[k] : -1);
	}
	free(circ);
	free(fr);
}

/* ------------------------------------------------------------- tests */

static void export_and_compare(int ros, double res, double radius_m,
			       double cap, tally *t)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_export_info in;
	lm_map *m = room_map();
	reference ref;
	unsigned char *px;
	char pgm[4096];
	int w, h;

	snprintf(pgm, sizeof(pgm), "%s", tu_tmp(ros ? "cmp-ros.pgm" : "cmp-stage.pgm"));
	o.convention = ros ? LM_MAP_CONVENTION_ROS : LM_MAP_CONVENTION_STAGE;
	o.resolution_m = res;
	o.point_radius_m = radius_m;
	o.free_range_max_m = cap;
	o.pgm_path = pgm;
	ck_assert_msg(lm_map_export(&in, m, &o) == 0, "%s", lm_error_detail());
	make_reference(&ref, m, res > 0 ? res : ros ? 0.05 : 0.01, o.margin_m,
		       radius_m, ros, cap);
	ck_assert_int_eq(in.width_px, ref.w);
	ck_assert_int_eq(in.height_px, ref.h);
	ck_assert_double_eq_tol(in.origin.x, ref.ox, 1e-9);
	ck_assert_double_eq_tol(in.origin.y, ref.oy, 1e-9);
	ck_assert_uint_eq(in.points, ref.ncircles);
	px = read_pgm(pgm, &w, &h);
	ck_assert_int_eq(w, ref.w);
	ck_assert_int_eq(h, ref.h);
	compare(px, &ref, ros, t);
	free(px);
	free_reference(&ref);
	lm_map_free(m);
}

START_TEST(test_stage_pixels)
{
	tally t;

	/* Circles of 2.5 pixels at 2 cm. */
	export_and_compare(0, 0.02, 0.05, 0, &t);
	ck_assert_uint_gt(t.must[255], 5000);
	ck_assert_uint_gt(t.must[0], 100000);
	ck_assert_uint_lt(t.either, t.must[255]);
	/* The defaults: 1 cm, circles of 1 cm. */
	export_and_compare(0, 0, 0, 0, &t);
	ck_assert_uint_gt(t.must[0], 400000);
}
END_TEST

START_TEST(test_ros_pixels)
{
	tally t;

	/* Rays through the doorway clear 3 m beyond the sensor. */
	export_and_compare(1, 0.05, 0.06, 3.0, &t);
	ck_assert_uint_gt(t.must[254], 10000); /* free inside the room */
	ck_assert_uint_gt(t.must[205], 3000);  /* unknown around it */
	ck_assert_uint_gt(t.must[0], 100);     /* walls */
	/* Default radius; no free space from rays without a return. */
	export_and_compare(1, 0.05, 0, 0.0, &t);
	ck_assert_uint_gt(t.must[254], 10000);
}
END_TEST

/* The YAML as key → scalar, with the origin's three numbers. */
typedef struct yaml_doc {
	char key[16][32];
	char val[16][256];
	double origin[3];
	int norigin;
	int n;
	int image_quoted;
} yaml_doc;

static void read_yaml(yaml_doc *d, const char *path)
{
	FILE *f = fopen(path, "rb");
	yaml_parser_t p;
	yaml_event_t ev;
	int done = 0, want_key = 1, in_seq = 0;

	memset(d, 0, sizeof(*d));
	ck_assert_ptr_nonnull(f);
	ck_assert(yaml_parser_initialize(&p));
	yaml_parser_set_input_file(&p, f);
	while (!done) {
		ck_assert_msg(yaml_parser_parse(&p, &ev), "%s: YAML error: %s", path,
			      p.problem);
		switch (ev.type) {
		case YAML_SCALAR_EVENT: {
			const char *v = (const char *)ev.data.scalar.value;

			if (in_seq) {
				ck_assert_int_lt(d->norigin, 3);
				d->origin[d->norigin++] = strtod(v, NULL);
			} else if (want_key) {
				snprintf(d->key[d->n], sizeof(d->key[0]), "%s", v);
				want_key = 0;
			} else {
				snprintf(d->val[d->n], sizeof(d->val[0]), "%s", v);
				if (strcmp(d->key[d->n], "image") == 0)
					d->image_quoted = ev.data.scalar.style !=
							  YAML_PLAIN_SCALAR_STYLE;
				d->n++;
				want_key = 1;
			}
			break;
		}
		case YAML_SEQUENCE_START_EVENT:
			in_seq = 1;
			break;
		case YAML_SEQUENCE_END_EVENT:
			in_seq = 0;
			snprintf(d->val[d->n++], sizeof(d->val[0]), "[sequence]");
			want_key = 1;
			break;
		case YAML_STREAM_END_EVENT:
			done = 1;
			break;
		default:
			break;
		}
		yaml_event_delete(&ev);
	}
	yaml_parser_delete(&p);
	fclose(f);
}

static const char *yaml_get(const yaml_doc *d, const char *key)
{
	int i;

	for (i = 0; i < d->n; i++)
		if (strcmp(d->key[i], key) == 0)
			return d->val[i];
	return NULL;
}

START_TEST(test_ros_yaml)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_export_info in;
	lm_map *m = room_map();
	char pgm[4096], yml[4096];
	lm_point *pts;
	unsigned char *px;
	yaml_doc d;
	size_t n, i;
	int w, h;

	snprintf(pgm, sizeof(pgm), "%s", tu_tmp("yaml-ros.pgm"));
	snprintf(yml, sizeof(yml), "%s", tu_tmp("yaml-ros.yaml"));
	o.convention = LM_MAP_CONVENTION_ROS;
	o.pgm_path = pgm; /* the YAML path comes from the PGM's */
	ck_assert_msg(lm_map_export(&in, m, &o) == 0, "%s", lm_error_detail());
	read_yaml(&d, yml);
	ck_assert_int_eq(d.n, 7);
	ck_assert_str_eq(d.key[0], "image");
	ck_assert_str_eq(yaml_get(&d, "image"), "yaml-ros.pgm");
	ck_assert_int_eq(d.image_quoted, 0);
	ck_assert_str_eq(yaml_get(&d, "mode"), "trinary");
	ck_assert_double_eq(strtod(yaml_get(&d, "resolution"), NULL), 0.05);
	ck_assert_int_eq(d.norigin, 3);
	ck_assert_double_eq_tol(d.origin[0], in.origin.x, 1e-9);
	ck_assert_double_eq_tol(d.origin[1], in.origin.y, 1e-9);
	ck_assert_double_eq(d.origin[2], 0.0);
	ck_assert_str_eq(yaml_get(&d, "negate"), "0");
	ck_assert_str_eq(yaml_get(&d, "occupied_thresh"), "0.65");
	ck_assert_str_eq(yaml_get(&d, "free_thresh"), "0.196");
	/* Read the way map_server does (origin = lower-left corner of the
	 * bottom row), every map point falls on an occupied pixel. */
	px = read_pgm(pgm, &w, &h);
	n = lm_map_point_count(m);
	pts = malloc(n * sizeof(*pts));
	ck_assert_int_eq(lm_map_points(pts, n, &n, m), 0);
	for (i = 0; i < n; i++) {
		int col = (int)floor((pts[i].x - d.origin[0]) / 0.05);
		int row = h - 1 - (int)floor((pts[i].y - d.origin[1]) / 0.05);

		ck_assert(col >= 0 && col < w && row >= 0 && row < h);
		ck_assert_int_eq(px[(size_t)row * (size_t)w + (size_t)col], 0);
	}
	/* And each pixel value means what the thresholds say. */
	ck_assert_double_lt((255 - 254) / 255.0, 0.196);
	ck_assert_double_gt((255 - 205) / 255.0, 0.196);
	ck_assert_double_lt((255 - 205) / 255.0, 0.65);
	free(pts);
	free(px);
	lm_map_free(m);
}
END_TEST

START_TEST(test_stage_yaml_negated)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_map *m = room_map();
	char pgm[4096], yml[4096];
	yaml_doc d;

	snprintf(pgm, sizeof(pgm), "%s", tu_tmp("stage-y.pgm"));
	snprintf(yml, sizeof(yml), "%s", tu_tmp("stage-y.yaml"));
	o.pgm_path = pgm;
	o.resolution_m = 0.04;
	ck_assert_int_eq(lm_map_export(NULL, m, &o), 0);
	ck_assert_int_eq(access(yml, F_OK), -1); /* Stage: no YAML unless asked */
	o.yaml_path = yml;
	ck_assert_int_eq(lm_map_export(NULL, m, &o), 0);
	read_yaml(&d, yml);
	/* map_server reads the Stage 1.3 image right with negate: 1. */
	ck_assert_str_eq(yaml_get(&d, "negate"), "1");
	ck_assert_double_eq(strtod(yaml_get(&d, "resolution"), NULL), 0.04);
	lm_map_free(m);
}
END_TEST

START_TEST(test_yaml_image_paths)
{
	lm_export_info in = { 10, 10, 0.05, { -1.5, 2.25, 0 }, 0, 0 };
	char dir[2048], sub[4096], yml[4096], img[4096], other[4096], want[PATH_MAX + 16];
	char *real;
	yaml_doc d;
	char *text;

	snprintf(dir, sizeof(dir), "%s", tu_tmp("yamldir"));
	mkdir(dir, 0755);
	snprintf(sub, sizeof(sub), "%s/maps", dir);
	mkdir(sub, 0755);
	snprintf(yml, sizeof(yml), "%s/a.yaml", dir);
	snprintf(img, sizeof(img), "%s/maps/x.pgm", dir);
	ck_assert_int_eq(lm_ros_yaml_save(yml, img, &in, 0), 0);
	read_yaml(&d, yml);
	ck_assert_str_eq(yaml_get(&d, "image"), "maps/x.pgm");
	ck_assert_double_eq(d.origin[0], -1.5);
	ck_assert_double_eq(d.origin[1], 2.25);
	/* Outside the YAML's directory: absolute. */
	snprintf(yml, sizeof(yml), "%s/maps/b.yaml", dir);
	snprintf(other, sizeof(other), "%s/y.pgm", dir);
	ck_assert_int_eq(lm_ros_yaml_save(yml, other, &in, 0), 0);
	read_yaml(&d, yml);
	real = realpath(dir, NULL);
	snprintf(want, sizeof(want), "%s/y.pgm", real);
	free(real);
	ck_assert_str_eq(yaml_get(&d, "image"), want);
	/* Names YAML would misread, or that need escaping, are quoted. */
	snprintf(img, sizeof(img), "%s/on", dir);
	snprintf(yml, sizeof(yml), "%s/c.yaml", dir);
	ck_assert_int_eq(lm_ros_yaml_save(yml, img, &in, 0), 0);
	text = tu_read(yml, NULL);
	ck_assert_ptr_nonnull(strstr(text, "image: \"on\"\n"));
	free(text);
	read_yaml(&d, yml);
	ck_assert_str_eq(yaml_get(&d, "image"), "on");
	snprintf(img, sizeof(img), "%s/my map: #1 \"x\".pgm", dir);
	ck_assert_int_eq(lm_ros_yaml_save(yml, img, &in, 0), 0);
	read_yaml(&d, yml);
	ck_assert_str_eq(yaml_get(&d, "image"), "my map: #1 \"x\".pgm");
	ck_assert_int_eq(d.image_quoted, 1);
	ck_assert_int_eq(lm_ros_yaml_save(yml, img, NULL, 0), LM_EINVAL);
	in.origin.theta = NAN;
	ck_assert_int_eq(lm_ros_yaml_save(yml, img, &in, 0), LM_EINVAL);
	read_yaml(&d, yml); /* the previous file is still there, whole */
	ck_assert_str_eq(yaml_get(&d, "image"), "my map: #1 \"x\".pgm");
}
END_TEST

START_TEST(test_eps_structure)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_export_info in;
	lm_map *m = room_map();
	char eps[4096], want[64];
	char *text, *line;
	size_t circles = 0, polygons = 0;

	snprintf(eps, sizeof(eps), "%s", tu_tmp("structure.eps"));
	o.convention = LM_MAP_CONVENTION_ROS;
	o.ghostscript_library = "/nonexistent/libgs.so"; /* EPS alone needs none */
	o.eps_path = eps;
	ck_assert_msg(lm_map_export(&in, m, &o) == 0, "%s", lm_error_detail());
	text = tu_read(eps, NULL);
	ck_assert(strncmp(text, "%!PS-Adobe-3.0 EPSF-3.0\n", 24) == 0);
	snprintf(want, sizeof(want), "\n%%%%BoundingBox: 0 0 %d %d\n", in.width_px,
		 in.height_px);
	ck_assert_ptr_nonnull(strstr(text, want));
	ck_assert_ptr_nonnull(strstr(text, "\n205 g 0 0 "));
	for (line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
		size_t len = strlen(line);

		circles += len > 2 && strcmp(line + len - 2, " c") == 0;
		polygons += len > 2 && strcmp(line + len - 2, " m") == 0;
	}
	ck_assert_uint_eq(circles, lm_map_point_count(m));
	ck_assert_uint_eq(circles, in.points);
	ck_assert_uint_eq(polygons, 4);
	ck_assert_uint_eq(in.free_polygons, 4);
	free(text);
	text = tu_read(eps, NULL);
	ck_assert_str_eq(text + strlen(text) - 15, "showpage\n%%EOF\n");
	free(text);
	lm_map_free(m);
}
END_TEST

START_TEST(test_layout)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_export_info in, keep = { 7, 7, 1, { 0, 0, 0 }, 0, 0 };
	lm_map *m = room_map(), *empty = NULL;
	lm_bbox b;

	ck_assert_int_eq(lm_export_layout(&in, m, &o), 0);
	ck_assert_double_eq(in.resolution_m, LM_EXPORT_STAGE_RESOLUTION);
	o.convention = LM_MAP_CONVENTION_ROS;
	ck_assert_int_eq(lm_export_layout(&in, m, &o), 0);
	ck_assert_double_eq(in.resolution_m, LM_EXPORT_ROS_RESOLUTION);
	/* The corner lies on the pixel grid, the margin is kept on all sides
	 * and the image is no larger than that. */
	ck_assert_int_eq(lm_map_bbox(&b, m), 0);
	ck_assert_double_eq_tol(remainder(in.origin.x, 0.05), 0.0, 1e-9);
	ck_assert_double_eq_tol(remainder(in.origin.y, 0.05), 0.0, 1e-9);
	ck_assert(b.xmin - in.origin.x >= 0.5);
	ck_assert(b.ymin - in.origin.y >= 0.5);
	ck_assert(in.origin.x + in.width_px * 0.05 - b.xmax >= 0.5);
	ck_assert(in.origin.y + in.height_px * 0.05 - b.ymax >= 0.5);
	ck_assert(b.ymin - in.origin.y < 0.55);
	/* Bad options leave the output alone. */
	o.resolution_m = -1;
	ck_assert_int_eq(lm_export_layout(&keep, m, &o), LM_EINVAL);
	o.resolution_m = 1e-7;
	ck_assert_int_eq(lm_export_layout(&keep, m, &o), LM_ERANGE);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "too large"));
	o.resolution_m = 0;
	o.margin_m = NAN;
	ck_assert_int_eq(lm_export_layout(&keep, m, &o), LM_EINVAL);
	o.margin_m = 0.5;
	o.convention = (lm_map_convention)7;
	ck_assert_int_eq(lm_export_layout(&keep, m, &o), LM_EINVAL);
	o.convention = LM_MAP_CONVENTION_STAGE;
	o.version = 0;
	ck_assert_int_eq(lm_export_layout(&keep, m, &o), LM_EINVAL);
	o.version = LM_EXPORT_OPTIONS_VERSION;
	ck_assert_int_eq(lm_map_new(&empty), 0);
	ck_assert_int_eq(lm_export_layout(&keep, empty, &o), LM_EEMPTY);
	ck_assert_int_eq(keep.width_px, 7);
	/* Nothing to write is a mistake too. */
	ck_assert_int_eq(lm_map_export(NULL, m, &o), LM_EINVAL);
	lm_map_free(empty);
	lm_map_free(m);
}
END_TEST

/* Export ROS and Stage into @dir (pgm, eps, yaml each). */
static void export_all(const char *dir, const lm_map *m)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	char pgm[4096], eps[4096], yml[4096];
	int ros;

	for (ros = 0; ros <= 1; ros++) {
		const char *tag = ros ? "ros" : "stage";

		snprintf(pgm, sizeof(pgm), "%s/%s.pgm", dir, tag);
		snprintf(eps, sizeof(eps), "%s/%s.eps", dir, tag);
		snprintf(yml, sizeof(yml), "%s/%s.yaml", dir, tag);
		o.convention = ros ? LM_MAP_CONVENTION_ROS : LM_MAP_CONVENTION_STAGE;
		o.resolution_m = ros ? 0.05 : 0.025;
		o.point_radius_m = 0.0125;
		o.pgm_path = pgm;
		o.eps_path = eps;
		o.yaml_path = yml;
		ck_assert_msg(lm_map_export(NULL, m, &o) == 0, "%s", lm_error_detail());
	}
}

static void assert_same_file(const char *a, const char *b)
{
	size_t la, lb;
	char *ta = tu_read(a, &la), *tb = tu_read(b, &lb);

	ck_assert_msg(la == lb && memcmp(ta, tb, la) == 0, "%s and %s differ", a, b);
	free(ta);
	free(tb);
}

START_TEST(test_locale_independent)
{
	static const char *const files[] = {
		"ros.pgm", "ros.eps", "ros.yaml", "stage.pgm", "stage.eps", "stage.yaml"
	};
	char c_dir[4096], es_dir[4096], a[4200], b[4200];
	lm_map *m = room_map();
	size_t i;

	snprintf(c_dir, sizeof(c_dir), "%s", tu_tmp("locale-c"));
	snprintf(es_dir, sizeof(es_dir), "%s", tu_tmp("locale-es"));
	ck_assert_int_eq(mkdir(c_dir, 0755), 0);
	ck_assert_int_eq(mkdir(es_dir, 0755), 0);
	export_all(c_dir, m);
	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	export_all(es_dir, m);
	setlocale(LC_ALL, "C");
	for (i = 0; i < sizeof(files) / sizeof(files[0]); i++) {
		snprintf(a, sizeof(a), "%s/%s", c_dir, files[i]);
		snprintf(b, sizeof(b), "%s/%s", es_dir, files[i]);
		assert_same_file(a, b);
	}
	lm_map_free(m);
}
END_TEST

static void assert_no_temporaries(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;

	ck_assert_ptr_nonnull(d);
	while ((e = readdir(d)) != NULL)
		ck_assert_msg(strstr(e->d_name, ".tmp-") == NULL,
			      "temporary file left: %s", e->d_name);
	closedir(d);
}

static void assert_text(const char *path, const char *want)
{
	char *t = tu_read(path, NULL);

	ck_assert_str_eq(t, want);
	free(t);
}

START_TEST(test_missing_libgs)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	char dir[4096], pgm[4200], eps[4200], yml[4200], fresh[4200];
	lm_map *m = room_map();
	int rc;

	snprintf(dir, sizeof(dir), "%s", tu_tmp("nogs"));
	ck_assert_int_eq(mkdir(dir, 0755), 0);
	snprintf(pgm, sizeof(pgm), "%s/map.pgm", dir);
	snprintf(eps, sizeof(eps), "%s/map.eps", dir);
	snprintf(yml, sizeof(yml), "%s/map.yaml", dir);
	snprintf(fresh, sizeof(fresh), "%s/fresh.pgm", dir);
	tu_write(pgm, "previous pgm");
	tu_write(eps, "previous eps");
	tu_write(yml, "previous yaml");
	o.convention = LM_MAP_CONVENTION_ROS;
	o.pgm_path = pgm;
	o.eps_path = eps;
	o.ghostscript_library = "libgs-missing.so.99";
	rc = lm_map_export(NULL, m, &o);
	ck_assert_int_eq(rc, LM_EEXTERNAL);
	ck_assert_str_eq(lm_error_detail(),
			 "Ghostscript library libgs-missing.so.99 not found: install libgs10");
	/* The same through the environment, onto a file that did not exist. */
	o.ghostscript_library = NULL;
	o.pgm_path = fresh;
	o.eps_path = NULL;
	ck_assert_int_eq(setenv("LASMAP_LIBGS", "/nowhere/libgs.so.10", 1), 0);
	ck_assert_int_eq(lm_map_export(NULL, m, &o), LM_EEXTERNAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "/nowhere/libgs.so.10 not found"));
	ck_assert_int_eq(lm_eps_to_pgm(fresh, eps, 10, 10, NULL), LM_EEXTERNAL);
	unsetenv("LASMAP_LIBGS");
	/* A library that is not Ghostscript. */
	o.ghostscript_library = "libz.so.1";
	ck_assert_int_eq(lm_map_export(NULL, m, &o), LM_EEXTERNAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "not a Ghostscript library"));
	assert_text(pgm, "previous pgm");
	assert_text(eps, "previous eps");
	assert_text(yml, "previous yaml");
	ck_assert_int_eq(access(fresh, F_OK), -1);
	assert_no_temporaries(dir);
	lm_map_free(m);
}
END_TEST

START_TEST(test_interpreter_error)
{
	char dir[4096], pgm[4200], bad[4200], blank[4200], good[4200];
	unsigned char *px;
	int w, h;

	snprintf(dir, sizeof(dir), "%s", tu_tmp("gserr"));
	ck_assert_int_eq(mkdir(dir, 0755), 0);
	snprintf(pgm, sizeof(pgm), "%s/out.pgm", dir);
	snprintf(bad, sizeof(bad), "%s/bad.eps", dir);
	snprintf(blank, sizeof(blank), "%s/nopage.eps", dir);
	snprintf(good, sizeof(good), "%s/good.eps", dir);
	tu_write(pgm, "previous pgm");
	tu_write(bad, "%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 8 8\n"
		 "0 0 moveto 8 8 lineto nosuchoperator stroke showpage\n");
	/* Plain PostScript that never shows its page (Ghostscript adds the
	 * showpage an EPS may lack, so this one is not marked EPSF). */
	tu_write(blank, "%!PS-Adobe-3.0\n0 0 moveto 8 8 lineto stroke\n");
	ck_assert_int_eq(lm_eps_to_pgm(pgm, bad, 8, 8, NULL), LM_EEXTERNAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "undefined"));
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "nosuchoperator"));
	ck_assert_int_eq(lm_eps_to_pgm(pgm, blank, 8, 8, NULL), LM_EEXTERNAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "did not produce"));
	ck_assert_int_eq(lm_eps_to_pgm(pgm, good, 8, 8, NULL), LM_EEXTERNAL);
	assert_text(pgm, "previous pgm");
	assert_no_temporaries(dir);
	/* And a good one goes through: a white 3 × 2 box in a black page. */
	tu_write(good, "%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 8 8\n"
		 "0 setgray 0 0 8 8 rectfill 1 setgray 2 1 3 2 rectfill showpage\n");
	ck_assert_msg(lm_eps_to_pgm(pgm, good, 8, 8, NULL) == 0, "%s", lm_error_detail());
	px = read_pgm(pgm, &w, &h);
	ck_assert_int_eq(w, 8);
	ck_assert_int_eq(h, 8);
	for (h = 0; h < 8; h++)
		for (w = 0; w < 8; w++)
			ck_assert_int_eq(px[h * 8 + w],
					 w >= 2 && w < 5 && h >= 5 && h < 7 ? 255 : 0);
	free(px);
	assert_no_temporaries(dir);
}
END_TEST

/* ------------------------------------------------ occupancy walls */

/* A 7 × 4 m room split by a wall along y = WALL_Y (the middle of a row
 * of 5 cm cells) with a doorway for x in [0.5, 1.5]; scanners on both
 * sides look at it, one of them while the door was shut. */
#define WALL_Y 0.025
#define DOOR_X0 0.5
#define DOOR_X1 1.5

static double split_range(double px, double py, double a, int door_shut)
{
	double c = cos(a), s = sin(a), t = INFINITY;

	if (c > 1e-12)
		t = fmin(t, (3.5 - px) / c);
	else if (c < -1e-12)
		t = fmin(t, (-3.5 - px) / c);
	if (s > 1e-12)
		t = fmin(t, (2.0 - py) / s);
	else if (s < -1e-12)
		t = fmin(t, (-2.0 - py) / s);
	if (fabs(s) > 1e-12 && (WALL_Y - py) / s > 0.0) {
		double tw = (WALL_Y - py) / s, hx = px + tw * c;

		if (tw < t && (door_shut || hx < DOOR_X0 || hx > DOOR_X1))
			t = tw;
	}
	return t;
}

/* 12 scans from each side, 3 cm range noise: the points scatter over
 * three rows of cells. */
static lm_map *split_map(void)
{
	lm_map *m = NULL;
	lm_scan *s;
	int k;
	size_t i;

	tu_seed(7);
	ck_assert_int_eq(lm_map_new(&m), 0);
	for (k = 0; k < 24; k++) {
		int below = k % 2 == 0;
		lm_pose p = { -1.5 + 0.25 * (double)(k / 2), below ? -1.2 : 1.3,
			      below ? M_PI / 2 : -M_PI / 2 };

		ck_assert_int_eq(lm_scan_new(&s, 181, LM_DEG2RAD(-90), LM_DEG2RAD(1),
					     MAX_RANGE), 0);
		for (i = 0; i < 181; i++)
			lm_scan_set_range(s, i, split_range(p.x, p.y,
					  p.theta + LM_DEG2RAD(-90.0 + (double)i),
					  k == 4) + tu_gauss(0.03));
		ck_assert_int_eq(lm_map_add(m, s, &p), 0);
		lm_scan_free(s);
	}
	return m;
}

/* Occupied cells of column x within 0.4 m of the wall; *y_m gets the
 * last one's y (m). */
static int wall_cells(const unsigned char *px, const lm_export_info *in,
		      double x, double *y_m)
{
	int col = (int)floor((x - in->origin.x) / in->resolution_m), r, n = 0;

	for (r = 0; r < in->height_px; r++) {
		double y = in->origin.y + ((double)(in->height_px - 1 - r) + 0.5) *
			   in->resolution_m;

		if (fabs(y - WALL_Y) < 0.4 && px[(size_t)r * (size_t)in->width_px +
						  (size_t)col] == 0) {
			n++;
			*y_m = y;
		}
	}
	return n;
}

static void export_split(unsigned char **px, lm_export_info *in, int occupancy)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_map *m = split_map();
	int w, h;

	o.convention = LM_MAP_CONVENTION_ROS;
	o.occupancy_walls = occupancy;
	o.pgm_path = tu_tmp(occupancy ? "occupancy.pgm" : "points.pgm");
	ck_assert_int_eq(lm_map_export(in, m, &o), 0);
	*px = read_pgm(o.pgm_path, &w, &h);
	ck_assert_int_eq(w, in->width_px);
	ck_assert_int_eq(h, in->height_px);
	lm_map_free(m);
}

START_TEST(test_occupancy_walls)
{
	unsigned char *occ, *pts;
	lm_export_info in;
	int thick = 0, shut = 0, n;
	double x, y = 0.0;

	export_split(&pts, &in, 0);
	export_split(&occ, &in, 1);
	for (x = -1.0; x <= 2.5; x += in.resolution_m) {
		int door = x > DOOR_X0 + 0.1 && x < DOOR_X1 - 0.1;

		if ((x > DOOR_X0 - 0.1 && x < DOOR_X0 + 0.1) ||
		    (x > DOOR_X1 - 0.1 && x < DOOR_X1 + 0.1))
			continue; /* the door frame: either way */
		n = wall_cells(occ, &in, x, &y);
		if (door) {
			/* Seen through by 23 scans, shut in one: open. */
			ck_assert_msg(n == 0, "x %.3f: %d wall cells in the doorway", x, n);
			shut += wall_cells(pts, &in, x, &y) > 0;
			continue;
		}
		/* Seen from both sides: exactly one cell, the wall's. */
		ck_assert_msg(n == 1, "x %.3f: wall %d cells thick", x, n);
		ck_assert_double_eq_tol(y, WALL_Y, 1e-9);
		thick += wall_cells(pts, &in, x, &y) > 1;
	}
	/* The circles of the same points: a thick wall and a shut door. */
	ck_assert_int_gt(thick, 40);
	ck_assert_int_gt(shut, 10);
	free(occ);
	free(pts);
}
END_TEST

START_TEST(test_occupancy_refused)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_export_info in;
	lm_map *m = split_map();
	char *pgm = strdup(tu_tmp("refused.pgm")), *eps = strdup(tu_tmp("refused.eps"));

	o.occupancy_walls = 1;
	o.pgm_path = pgm;
	ck_assert_int_eq(lm_map_export(&in, m, &o), LM_EINVAL); /* Stage */
	o.convention = LM_MAP_CONVENTION_ROS;
	o.eps_path = eps;
	ck_assert_int_eq(lm_map_export(&in, m, &o), LM_EINVAL);
	ck_assert_int_eq(lm_export_eps(&in, m, &o, eps), LM_EINVAL);
	ck_assert_int_eq(access(pgm, F_OK), -1);
	ck_assert_int_eq(access(eps, F_OK), -1);
	free(pgm);
	free(eps);
	lm_map_free(m);
}
END_TEST

static Suite *export_suite(void)
{
	Suite *s = suite_create("export");
	TCase *raster = tcase_create("raster"), *files = tcase_create("files");

	tcase_add_test(raster, test_stage_pixels);
	tcase_add_test(raster, test_ros_pixels);
	tcase_add_test(raster, test_occupancy_walls);
	tcase_add_test(raster, test_occupancy_refused);
	suite_add_tcase(s, raster);
	tcase_add_test(files, test_ros_yaml);
	tcase_add_test(files, test_stage_yaml_negated);
	tcase_add_test(files, test_yaml_image_paths);
	tcase_add_test(files, test_eps_structure);
	tcase_add_test(files, test_layout);
	tcase_add_test(files, test_locale_independent);
	tcase_add_test(files, test_missing_libgs);
	tcase_add_test(files, test_interpreter_error);
	suite_add_tcase(s, files);
	return s;
}

int main(void)
{
	return tu_run(export_suite());
}
