/* Export geometry and the EPS writer: one filled circle per map point on
 * a filled background (the original's write_eps_file_header and
 * write_scan_to_eps_file), plus the free-space polygons of the ROS
 * convention. One EPS unit is one pixel. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "export-private.h"
#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lm-io.h"
#include "scan-private.h"

/* Point scans have no ray order; their free polygon follows the
 * bearings, and a wider angular gap than this is not claimed as free. */
#define POINT_SCAN_MAX_GAP_RAD LM_DEG2RAD(5.0)

enum { GREY_OCCUPIED = LM__GREY_OCCUPIED, GREY_UNKNOWN = 205, GREY_FREE = 254,
       GREY_BLACK = 0, GREY_WHITE = 255 };

static int check_options(const lm_export_options *o)
{
	if (!o || o->version != LM_EXPORT_OPTIONS_VERSION)
		return lm_error_set(LM_EINVAL, "export options missing or of another "
				    "version (use LM_EXPORT_OPTIONS_INIT)");
	if (o->convention != LM_MAP_CONVENTION_STAGE &&
	    o->convention != LM_MAP_CONVENTION_ROS)
		return lm_error_set(LM_EINVAL, "unknown map convention %d",
				    (int)o->convention);
	if (!(o->resolution_m >= 0.0) || !isfinite(o->resolution_m) ||
	    !(o->margin_m >= 0.0) || !isfinite(o->margin_m) ||
	    !(o->point_radius_m >= 0.0) || !isfinite(o->point_radius_m) ||
	    !(o->free_range_max_m >= 0.0) || !isfinite(o->free_range_max_m))
		return lm_error_set(LM_EINVAL, "resolution, margin, point radius and "
				    "free range must be finite and not negative");
	if (o->occupancy_walls && o->convention != LM_MAP_CONVENTION_ROS)
		return lm_error_set(LM_EINVAL, "occupancy walls need the ROS convention");
	if (o->occupancy_walls && o->eps_path)
		return lm_error_set(LM_EINVAL, "occupancy walls are painted into the "
				    "PGM only: no EPS can show them");
	return 0;
}

/* The end of the free space along ray i, in the sensor frame: the point
 * of a valid ray, or the capped reach of a ray that saw nothing within
 * range. Other rays (no echo, dazzle, filtered) tell nothing. */
int lm__export_free_end(const lm_scan *s, size_t i, double cap, lm_point *out)
{
	double a, d;

	if (s->status[i] == LM_RAY_VALID) {
		*out = s->point[i];
		return 1;
	}
	if (s->status[i] != LM_RAY_OUT_OF_RANGE || !s->polar || cap <= 0.0)
		return 0;
	a = s->start_angle + (double)i * s->step;
	d = fmin(cap, s->max_range);
	out->x = d * cos(a);
	out->y = d * sin(a);
	return 1;
}

static void grow(lm_bbox *b, lm_point p)
{
	b->xmin = fmin(b->xmin, p.x);
	b->xmax = fmax(b->xmax, p.x);
	b->ymin = fmin(b->ymin, p.y);
	b->ymax = fmax(b->ymax, p.y);
}

int lm__export_layout(lm__layout *out, const lm_map *m,
		      const lm_export_options *o)
{
	lm_bbox b = { INFINITY, INFINITY, -INFINITY, -INFINITY };
	lm__layout l;
	double res, w, h;
	size_t i, j;
	int rc;

	if ((rc = check_options(o)) < 0)
		return rc;
	if (!out || !m)
		return lm_error_set(LM_EINVAL, "no map given");
	if (lm_map_count(m) == 0)
		return lm_error_set(LM_EEMPTY, "the map has no scan to export");
	memset(&l, 0, sizeof(l));
	l.convention = o->convention;
	l.occupancy = o->occupancy_walls != 0;
	l.free_cap_m = o->convention == LM_MAP_CONVENTION_ROS ? o->free_range_max_m : 0.0;
	res = o->resolution_m > 0.0 ? o->resolution_m :
	      o->convention == LM_MAP_CONVENTION_ROS ? LM_EXPORT_ROS_RESOLUTION :
	      LM_EXPORT_STAGE_RESOLUTION;
	for (i = 0; i < lm_map_count(m); i++) {
		const lm_scan *s = lm_map_scan(m, i);
		lm_pose p = lm_map_pose(m, i);
		lm_point origin = { p.x, p.y };
		int polygon = 0;

		grow(&b, origin);
		for (j = 0; j < s->n; j++) {
			lm_point q;

			if (s->status[j] == LM_RAY_VALID)
				l.info.points++;
			if (lm__export_free_end(s, j, l.free_cap_m, &q)) {
				grow(&b, lm_pose_apply(&p, q));
				polygon = 1;
			}
		}
		if (polygon && o->convention == LM_MAP_CONVENTION_ROS)
			l.info.free_polygons++;
	}
	l.info.resolution_m = res;
	l.info.origin.x = floor((b.xmin - o->margin_m) / res) * res;
	l.info.origin.y = floor((b.ymin - o->margin_m) / res) * res;
	l.info.origin.theta = 0.0;
	w = ceil((b.xmax + o->margin_m - l.info.origin.x) / res);
	h = ceil((b.ymax + o->margin_m - l.info.origin.y) / res);
	w = fmax(w, 1.0);
	h = fmax(h, 1.0);
	if (!(w * h <= LM_EXPORT_MAX_PIXELS))
		return lm_error_set(LM_ERANGE, "a %.0f x %.0f pixel image at %g m per "
				    "pixel is too large: choose a coarser resolution",
				    w, h, res);
	l.info.width_px = (int)w;
	l.info.height_px = (int)h;
	l.radius_px = o->point_radius_m > 0.0 ? o->point_radius_m / res :
		      fmax(0.5, LM_EXPORT_MIN_POINT_RADIUS / res);
	*out = l;
	return 0;
}

int lm_export_layout(lm_export_info *out, const lm_map *m,
		     const lm_export_options *opts)
{
	lm__layout l;
	int rc;

	if (!out)
		return lm_error_set(LM_EINVAL, "no output given");
	if ((rc = lm__export_layout(&l, m, opts)) < 0)
		return rc;
	*out = l.info;
	return 0;
}

/* ------------------------------------------------------------ writer */

/* A number with three decimals, built from integers so that no locale
 * can change the separator (and much faster than printf for 10^5
 * points). */
static char *fixed3(char *p, double v)
{
	long long k = llround(v * 1000.0);
	char digits[24];
	int n = 0;

	if (k < 0) {
		*p++ = '-';
		k = -k;
	}
	do {
		digits[n++] = (char)('0' + k % 10);
		k /= 10;
	} while (k > 0 || n < 4);
	while (n > 3)
		*p++ = digits[--n];
	*p++ = '.';
	while (n > 0)
		*p++ = digits[--n];
	return p;
}

/* "X Y op\n" with the point mapped from metres to pixels. */
static int put_xy(FILE *f, const lm__layout *l, lm_point q, const char *op)
{
	char buf[96], *p = buf;
	size_t len = strlen(op);

	p = fixed3(p, (q.x - l->info.origin.x) / l->info.resolution_m);
	*p++ = ' ';
	p = fixed3(p, (q.y - l->info.origin.y) / l->info.resolution_m);
	*p++ = ' ';
	memcpy(p, op, len);
	p += len;
	*p++ = '\n';
	return fwrite(buf, 1, (size_t)(p - buf), f) == (size_t)(p - buf) ? 0 : LM_EIO;
}

static int put_header(FILE *f, const lm__layout *l)
{
	const lm_export_info *in = &l->info;
	int ros = l->convention == LM_MAP_CONVENTION_ROS;
	int bad = 0;

	bad |= lm__fprintf(f,
		"%%!PS-Adobe-3.0 EPSF-3.0\n"
		"%%%%BoundingBox: 0 0 %d %d\n"
		"%%%%Creator: %s\n"
		"%%%%Title: LasMap map, %s convention\n"
		"%%%%LanguageLevel: 2\n"
		"%%%%EndComments\n"
		"%% One unit is one pixel of %.10g m; the lower-left corner lies at\n"
		"%% (%.10g, %.10g) m in the map frame. Rasterize at 72 dpi for one\n"
		"%% pixel per unit.\n",
		in->width_px, in->height_px, PACKAGE_NAME,
		ros ? "ROS map_server" : "Stage 1.3", in->resolution_m,
		in->origin.x, in->origin.y) < 0;
	bad |= lm__fprintf(f,
		"%%%%BeginProlog\n"
		"%% v g: grey level v of 255. Ghostscript truncates to 8 bits, so\n"
		"%% aim at the middle of the level.\n"
		"/g { 0.5 add 255 div setgray } bind def\n"
		"/r %.4f def\n"
		"/c { newpath r 0 360 arc fill } bind def\n"
		"/m { moveto } bind def\n"
		"/l { lineto } bind def\n"
		"/f { closepath fill } bind def\n"
		"%%%%EndProlog\n"
		"%% PostScript's rule, a pixel is painted if the shape touches it,\n"
		"%% stated for Ghostscript; fine curves keep circles round.\n"
		"/.setfilladjust2 where { pop 0.5 0.5 .setfilladjust2 } if\n"
		"0.2 setflat\n"
		"%d g 0 0 %d %d rectfill\n",
		l->radius_px, ros ? GREY_UNKNOWN : GREY_BLACK,
		in->width_px, in->height_px) < 0;
	return bad ? LM_EIO : 0;
}

typedef struct bearing_pt {
	double a;
	lm_point p;
} bearing_pt;

static int by_bearing(const void *x, const void *y)
{
	double a = ((const bearing_pt *)x)->a, b = ((const bearing_pt *)y)->a;

	return (a > b) - (a < b);
}

/* The scan's free polygon: the sensor, the ends of the rays in angular
 * order, and the sensor again across every gap (rays that tell nothing),
 * so that the polygon stays star-shaped around the sensor. A point scan
 * is ordered by bearing, starting after its widest gap, which may lie
 * across ±180°. */
static int put_free_polygon(FILE *f, const lm__layout *l, const lm_scan *s,
			    const lm_pose *pose, bearing_pt *tmp)
{
	lm_point origin = { pose->x, pose->y };
	double gap_limit = s->polar ? 1.5 * s->step : POINT_SCAN_MAX_GAP_RAD;
	size_t i, n = 0, start = 0;
	int rc;

	for (i = 0; i < s->n; i++) {
		lm_point q;

		if (!lm__export_free_end(s, i, l->free_cap_m, &q))
			continue;
		tmp[n].a = s->polar ? s->start_angle + (double)i * s->step :
			   atan2(q.y, q.x);
		tmp[n].p = q;
		n++;
	}
	if (n == 0)
		return 0;
	if (!s->polar) {
		double widest;

		qsort(tmp, n, sizeof(*tmp), by_bearing);
		widest = tmp[0].a + 2.0 * M_PI - tmp[n - 1].a;
		for (i = 1; i < n; i++)
			if (tmp[i].a - tmp[i - 1].a > widest) {
				widest = tmp[i].a - tmp[i - 1].a;
				start = i;
			}
	}
	rc = put_xy(f, l, origin, "m");
	for (i = 0; i < n && rc == 0; i++) {
		const bearing_pt *b = &tmp[(start + i) % n];
		const bearing_pt *prev = &tmp[(start + i + n - 1) % n];
		double step = b->a - prev->a;

		if (step < 0.0)
			step += 2.0 * M_PI;
		if (i > 0 && step > gap_limit)
			rc = put_xy(f, l, origin, "l");
		if (rc == 0)
			rc = put_xy(f, l, lm_pose_apply(pose, b->p), "l");
	}
	if (rc == 0 && fputs("f\n", f) == EOF)
		rc = LM_EIO;
	return rc;
}

int lm__export_write_eps(FILE *f, const lm_map *m, const lm__layout *l)
{
	bearing_pt *tmp = NULL;
	size_t i, j;
	int rc;

	if ((rc = put_header(f, l)) < 0)
		return rc;
	if (l->convention == LM_MAP_CONVENTION_ROS) {
		tmp = malloc(LM_SCAN_MAX_RAYS * sizeof(*tmp));
		if (!tmp)
			return lm_error_set(LM_ENOMEM, "out of memory");
		if (lm__fprintf(f, "%% Free space: what each scan saw through.\n"
				"%d g\n", GREY_FREE) < 0)
			rc = LM_EIO;
		for (i = 0; i < lm_map_count(m) && rc == 0; i++) {
			lm_pose p = lm_map_pose(m, i);

			rc = put_free_polygon(f, l, lm_map_scan(m, i), &p, tmp);
		}
		free(tmp);
	}
	if (rc == 0 && lm__fprintf(f, "%% Obstacles: one circle per map point.\n"
				   "%d g\n", l->convention == LM_MAP_CONVENTION_ROS ?
				   GREY_OCCUPIED : GREY_WHITE) < 0)
		rc = LM_EIO;
	for (i = 0; i < lm_map_count(m) && rc == 0 && !l->occupancy; i++) {
		const lm_scan *s = lm_map_scan(m, i);
		lm_pose p = lm_map_pose(m, i);

		for (j = 0; j < s->n && rc == 0; j++)
			if (s->status[j] == LM_RAY_VALID)
				rc = put_xy(f, l, lm_pose_apply(&p, s->point[j]), "c");
	}
	if (rc == 0 && fputs("showpage\n%%EOF\n", f) == EOF)
		rc = LM_EIO;
	return rc;
}

int lm_export_eps(lm_export_info *out, const lm_map *m,
		  const lm_export_options *opts, const char *eps_path)
{
	lm__layout l;
	lm__wfile w;
	int rc;

	if (!eps_path)
		return lm_error_set(LM_EINVAL, "no EPS file given");
	if (opts && opts->occupancy_walls)
		return lm_error_set(LM_EINVAL, "occupancy walls are painted into the "
				    "PGM only: no EPS can show them");
	if ((rc = lm__export_layout(&l, m, opts)) < 0)
		return rc;
	if ((rc = lm__wfile_open(&w, eps_path)) < 0)
		return rc;
	if ((rc = lm__export_write_eps(w.f, m, &l)) < 0) {
		if (rc == LM_EIO)
			rc = lm_error_set(LM_EIO, "%s: %s", eps_path,
					  strerror(errno ? errno : EIO));
		lm__wfile_abort(&w);
		return rc;
	}
	if ((rc = lm__wfile_commit(&w)) < 0)
		return rc;
	if (out)
		*out = l.info;
	return 0;
}
