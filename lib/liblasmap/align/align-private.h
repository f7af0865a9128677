/* Internals of the alignment: the reference surface (points, links,
 * normals, a nearest-neighbour grid) and its least-squares refinement.
 * Not installed. */
#ifndef LM_ALIGN_PRIVATE_H
#define LM_ALIGN_PRIVATE_H

#include <math.h>
#include <stdatomic.h>

#include "lasmap/align.h"
#include "fast-math.h"

/* The valid points of a scan in ray order, the segments joining
 * neighbours that lie on one surface, a unit normal per point (0, 0 when
 * no line fits), and a nearest-point map: a grid whose cells hold the
 * index of the point nearest their centre, out to LM__NEAR_REACH, so that
 * the tens of thousands of queries an alignment makes are lookups. */
/* Memory for nearest-point maps, kept by an aligner from one run to the
 * next: a far-reaching scan's map is megabytes, and fresh pages for it
 * each time cost more than filling it. */
typedef struct lm__pool {
	int *near;
	float *best;
	size_t cap;
} lm__pool;

typedef struct lm__surface {
	size_t n;
	lm_point *p;
	unsigned char *link; /* link[i]: p[i]–p[i+1] is a surface segment */
	long *ray_pt;        /* per ray of the scan: its point, or -1; also
			      * -1 on LM__RAY_PAD rays either side */
	lm_point *ray_xy;    /* per ray, padded alike: its point, or
			      * LM__FAR_M away on both axes where there is
			      * none, so that the pairing's loop needs no
			      * test of ray_pt[] */
	size_t nrays;
	/* How far a reading of this scan may stray from its surface: a
	 * floor from the range noise and quantum, and a share of the range
	 * from the beam's width (m, m per m of range). */
	double tol_m, tol_per_m;
	/* The beam spacing (rad; 0 for a point scan): neighbours at range r
	 * are r·spacing apart, which is how far from the nearest one a point
	 * of a sparse surface may land when all is right. */
	double spacing;
	/* The scan's first bearing and step (rad), and whether its points
	 * are its own readings (lm__view.polar): then a point is associated
	 * with what the scanner saw along its bearing, by ray index, with no
	 * map to build (projective association). */
	double start_angle, step;
	int projective;
	/* Built by lm__surface_normals(): */
	lm_point *normal;
	/* Built by lm__surface_prepare(), for point scans: */
	double x0, y0, cell;
	long nx, ny;
	int *near;           /* nx*ny point indices, -1 beyond reach */
	lm__pool *pool;      /* where near lives, or NULL: its own */
	/* normal made ahead (lm__made_view): lm__surface_normals() makes it
	 * the normal when asked, as if it made it then. */
	lm_point *normal_ahead;
} lm__surface;

/* Rays of -1 before and after ray_pt[]: the pairings look one or two
 * rays beyond the bracket of a bearing up to 1.5 rays outside the field
 * of view, without a bounds test per ray. */
#define LM__RAY_PAD 3

/* Where ray_xy[] puts the rays without a point (m): so far that no
 * distance to it, squared, is within any reach, and still finite. */
#define LM__FAR_M 1e150

/* How far the nearest-point map reaches from the points (m): the widest
 * query an alignment makes. */
#define LM__NEAR_REACH 0.4

/* How far from a point its surface can still be within reach of a
 * distance query (m): about half the longest gap two neighbours may leave
 * and still count as one surface. */
#define LM__GAP_REACH 0.3

/* The range noise of one reading of the LMS (m, 1σ). */
#define LM__RANGE_NOISE 0.01

/* The scan's range quantum (m): the coarsest of 10, 5, 2, 1, 0.5, 0.2 and
 * 0.1 cm that most of its readings are whole multiples of; 0 when none
 * (a simulated or a point scan). */
double lm__range_quantum(const lm_scan *scan);

/* Alignment errors are correlated along a surface over this length (m);
 * a point scan's points are taken LM__POINT_GAP_M apart. */
#define LM__CORRELATION_M 5.0
#define LM__POINT_GAP_M 0.05

/* Points, links and the ray index: cheap. pool: NULL, or the memory
 * the nearest-point map is to use. */
int lm__surface_build(lm__surface *s, const lm_scan *scan, lm__pool *pool);
void lm__pool_free(lm__pool *p);
/* Normals, once; 0 or LM_ENOMEM. */
int lm__surface_normals(lm__surface *s);
/* Normals and the nearest-point map, once; 0 or LM_ENOMEM. */
int lm__surface_prepare(lm__surface *s);
void lm__surface_free(lm__surface *s);

/* Index of the point nearest q (to within the map's cell) if it lies
 * within radius r (m, at most LM__NEAR_REACH), or -1; *d2 gets its
 * squared distance. Needs lm__surface_prepare(). */
long lm__surface_nearest(const lm__surface *s, lm_point q, double r,
			 double *d2);


/* Distance from q to the surface (nearest point and its linked segments),
 * or INFINITY beyond r. */
double lm__surface_distance(const lm__surface *s, lm_point q, double r);

/* Distance from q to the segment a–b, and its square. */
double lm__segment_distance(lm_point a, lm_point b, lm_point q);
static inline double lm__segment_distance2(lm_point a, lm_point b, lm_point q)
{
	double vx = b.x - a.x, vy = b.y - a.y, wx = q.x - a.x, wy = q.y - a.y;
	double l2 = vx * vx + vy * vy, dot = wx * vx + wy * vy, t;

	/* Beyond either end the nearest point is that end, with no division:
	 * dot / l2 would clamp to 0 or 1 there (the rounded quotient is
	 * monotonic and l2 / l2 is 1), so the value is the same. */
	if (!(l2 > 0) || dot <= 0)
		return wx * wx + wy * wy;
	if (dot >= l2) {
		wx -= vx;
		wy -= vy;
		return wx * wx + wy * wy;
	}
	t = dot / l2;
	wx -= t * vx;
	wy -= t * vy;
	return wx * wx + wy * wy;
}

/* lm__surface_ray()'s answer for a bearing out of the pairings' reach. */
#define LM__NO_RAY (-0x40000000L)

/* The ray at or before bearing a (rad from the first ray; one just across
 * the turn's wrap from it is taken to it), -2 .. nrays, or LM__NO_RAY
 * beyond: the rays bracketing it and one either side hold the points of
 * whatever surface the scanner saw there. */
static inline long lm__surface_ray(const lm__surface *s, double a)
{
	double u;

	if (a * s->step < 0.0 && fabs(a) > 0.5 * fabs(s->step))
		a += s->step > 0.0 ? 2.0 * M_PI : -2.0 * M_PI;
	u = a / s->step;
	if (!(u > -1.5 && u < (double)s->nrays + 0.5))
		return LM__NO_RAY;
	return lm__ifloor(u);
}

/* The nearest point to q of rays k - 1 .. k + 2 (k: the ray at or before
 * q's bearing, -2 .. nrays) within squared distance best, or -1; *d2
 * gets its squared distance. */
static inline __attribute__((always_inline)) long
lm__surface_pair_ray(const lm__surface *s, lm_point q, long k, double best, double *d2)
{
	double e[4];
	const lm_point *rp;
	long j, hit = -1;

	/* k - 1 .. k + 2 lie within the padding's reach: no bounds tests,
	 * and the rays without a point lie beyond any reach. */
	rp = s->ray_xy + k - 1;
	for (j = 0; j < 4; j++) {
		double dx = rp[j].x - q.x, dy = rp[j].y - q.y;

		e[j] = dx * dx + dy * dy;
	}
	/* Choices, not branches: which ray wins is anyone's guess. */
	for (j = 0; j < 4; j++) {
		int take = e[j] <= best;

		hit = take ? j : hit;
		best = take ? e[j] : best;
	}
	if (hit < 0)
		return -1;
	*d2 = best;
	return s->ray_pt[k - 1 + hit];
}

/* The pairing of a projective surface (lm__surface_pair()): the nearest
 * of the points on the rays about q's bearing, O(1). Always inline: every
 * point of every least-squares iteration takes one. */
static inline __attribute__((always_inline)) long
lm__surface_pair_projective(const lm__surface *s, lm_point q, double r, double *d2)
{
	long k = lm__surface_ray(s, lm__atan2(q.y, q.x) - s->start_angle);

	return k == LM__NO_RAY ? -1 : lm__surface_pair_ray(s, q, k, r * r, d2);
}

/* The point a least-squares step pairs q with: for a projective surface,
 * the nearest of the points on the rays about q's bearing (O(1), no map);
 * else the nearest point by the map. -1 when none lies within r (m). */
static inline long lm__surface_pair(const lm__surface *s, lm_point q, double r, double *d2)
{
	if (!s->projective)
		return lm__surface_nearest(s, q, r, d2);
	return lm__surface_pair_projective(s, q, r, d2);
}

/* A scan seen as an observer: its surface, and when its points are its
 * own sensor-frame readings, the readings, so that a point can be tested
 * against what the scanner saw along its bearing. */
typedef struct lm__view {
	const lm_scan *scan;
	lm__surface surf;
	int polar;          /* readings usable for visibility */
	lm_point *pts;      /* its valid points */
	size_t npts;
	/* Per point, how wide the object it lies on is (m): the span of its
	 * run of linked points; 0 for a point alone (a pole, a leg, a leaf). */
	float *width;
	/* polar: per ray, what the check reads of it (align-view.c) */
	struct lm__ray_rec *rays;
} lm__view;

int lm__view_build(lm__view *v, const lm_scan *scan, lm__pool *pool);
void lm__view_free(lm__view *v);

/* What a view is made of, hashed (align.c): equal keys, equal views. */
unsigned long long lm__scan_key(const lm_scan *s);

/* lm_aligner_run() told the scans' keys (lm__scan_key() of ref and cur,
 * or NULL: made here), for a caller that keeps each scan's key, made
 * once: the same answers. */
int lm__aligner_run_keyed(lm_aligner *a, lm_align_result *out, const lm_scan *ref,
			  const unsigned long long *kref, const lm_scan *cur,
			  const unsigned long long *kcur, const lm_pose *estimate);

/* A scan's view made before its run, on any thread (align-made.c): the
 * view lm__view_build() makes, with the normals lm__surface_normals()
 * would make kept aside, so that a run sees them only where it would
 * have made them (the shift curves weigh by the reference's normals when
 * it has them). */
typedef struct lm__made_view {
	unsigned long long key; /* lm__scan_key() of the scan */
	lm__view view;
	lm__pool pool;          /* the view's nearest-point map, if any */
	/* Shared (lm__aligner_share()): its holders, each with a copy of
	 * view's struct over the same arrays, which nobody writes once
	 * shared; the last to let go frees it. */
	atomic_int refs;
} lm__made_view;

int lm__made_view_build(lm__made_view *mv, const lm_scan *scan);
void lm__made_view_free(lm__made_view *mv);
/* Move mv's view (made of a scan with scan's content) into the empty *v,
 * and its pool's buffers into *pool (whose own go to mv, to be freed). */
void lm__made_view_give(lm__made_view *mv, const lm_scan *scan, lm__view *v, lm__pool *pool);
/* A holder's copy of shared mv's view into the empty *v (a reference
 * taken): its normals not yet shown, as in a view just built; v's
 * struct is the holder's own, the arrays are mv's. */
void lm__made_view_lend(lm__made_view *mv, const lm_scan *scan, lm__view *v);
/* Let go of a reference to a shared view (NULL: nothing). Any thread. */
void lm__made_view_release(lm__made_view *mv);

/* What a view's scanner makes of a set of points placed by a pose. */
typedef struct lm__check {
	size_t matched;    /* within d of its surface */
	size_t comparable; /* where it saw: on its surface or at its range */
	size_t conflicts;  /* where it saw free space (in front of a reading) */
	double closeness;  /* Σ (1 - e²/d²)², e = distance to surface */
} lm__check;

/* Check the points pts (in the frame `pose` places them in, relative to
 * the view's sensor) against the view. Points outside its field of view,
 * on rays that say nothing, or hidden behind its surfaces are not counted:
 * it could not have seen them; nor is seeing past a point whose object
 * (width[i], m; NULL = all wide) fits between the view's rays there. Closeness rewards a 1 cm landing over a
 * 10 cm one, which tells a corridor's true length from a slide. */
void lm__view_check(const lm__view *v, const lm_point *pts, const float *width,
		    size_t n, size_t stride, const lm_pose *pose, double d,
		    lm__check *out);

/* Consistency of cur at pose in ref's frame, both ways: the closeness of
 * the points landing on the other scan less three times the free-space
 * conflicts, over cur's points plus the ref points cur could have seen; at
 * most 1, negative for poses that contradict what the scanners saw.
 * *matched gets cur's points on ref within d. */
double lm__consistency(const lm__view *ref, const lm__view *cur,
		       const lm_pose *pose, double d, size_t stride,
		       size_t *matched);

/* As lm__consistency() without the conflicts' penalty (they still count
 * as points the scanners could have seen): how well the points land, in
 * 0..1, for choosing among poses that all contradict something (outdoors:
 * foliage seen through, the ground, things that moved). */
double lm__landing(const lm__view *ref, const lm__view *cur, const lm_pose *pose, double d);

/* Point-to-line least squares: refine *pose so that pts (moved by it)
 * lie on the surface; trimmed robust weights; at most max_iter
 * iterations. Returns the iterations run. */
unsigned int lm__refine(const lm__surface *s, const lm_point *pts, size_t n,
			lm_pose *pose, double max_dist, unsigned int max_iter);
/* As lm__refine(), but ends early (its pose then of no use) once *stop
 * is set: a speculative refinement on another thread whose answer the
 * search no longer needs. */
unsigned int lm__refine_unless(const lm__surface *s, const lm_point *pts, size_t n,
			       lm_pose *pose, double max_dist, unsigned int max_iter,
			       const atomic_int *stop);
/* As lm__refine(), but gives up at iteration at (from 0) when fewer than
 * min_pairs of the n points have a pair within reach then (on a coarse
 * level, its pairs times its stride): *gave_up is set, and the pose is of
 * no use. */
unsigned int lm__refine_floor(const lm__surface *s, const lm_point *pts, size_t n,
			      lm_pose *pose, double max_dist, unsigned int max_iter,
			      unsigned int at, double min_pairs, int *gave_up);

/* The k-th smallest of v[0..n-1], k < n, the values not NaN; v, s1 and
 * s2 (room for n each) are scratch. */
double lm__select_kth(double *v, size_t n, size_t k, double *s1, double *s2);
/* One pass of it: x's n values below p copied to lo (the count
 * returned), those above p to hi (*nhi of them), each in x's order; lo
 * and hi hold n values each and alias neither x nor each other. */
size_t lm__split(double *lo, double *hi, const double *x, size_t n, double p, size_t *nhi);
/* The same by the scalar loop (the reference of the lanes). */
size_t lm__split_scalar(double *lo, double *hi, const double *x, size_t n, double p,
			size_t *nhi);

/* The information of *pose (as lm_align_result.information) from the
 * point-to-line constraints of pts against the surface. */
void lm__information(double info[9], const lm__surface *s, const lm_point *pts,
		     size_t n, const lm_pose *pose);

/* The last resort when every hypothesis failed (clutter hides the wall
 * directions the rotation search relies on, and the estimate is too far
 * off for least squares to come back): least squares from the estimate
 * turned by every SWEEP_STEP_DEG within half_deg of it (at most the
 * rotation window), the best consistency kept. Refined method, no
 * projection filter; the result as lm_aligner_run()'s (its curves are not
 * kept). */
#define LM__SWEEP_STEP_DEG 2.5
int lm__aligner_sweep(lm_aligner *a, lm_align_result *out, const lm_scan *ref,
		      const lm_scan *cur, const lm_pose *estimate, double half_deg);

/* For a step nothing aligned: least squares from each of starts[n] turned
 * by every SWEEP_STEP_DEG within the rotation window, the answer whose
 * points land best (lm__landing()) among those within reach_m of their
 * start into *out, its landing into *landing (-1 and *out untouched when
 * none). 0, LM_EINVAL, LM_EEMPTY or LM_ENOMEM. */
int lm__aligner_land_sweep(lm_aligner *a, lm_pose *out, double *landing, const lm_scan *ref,
			   const lm_scan *cur, const lm_pose *starts, size_t n, double reach_m);

/* The consistency score of cur at pose in ref's frame, as an alignment
 * would score it (0 or below: the pose contradicts what they saw).
 * 0, LM_EEMPTY or LM_ENOMEM. */
int lm__aligner_score(double *out, lm_aligner *a, const lm_scan *ref,
		      const lm_scan *cur, const lm_pose *pose);

/* ---- the aligner's workspace (align.c, align-curves.c) ---- */

/* Bounds of the x/y histograms and their correlation lags: a few tens of
 * MB at most, and lags that fit an int with room to spare. Scans within
 * LM_SCAN_RANGE_LIMIT_M of their sensor stay far inside them. */
#define LM__MAX_HIST_BINS 4194304.0
#define LM__MAX_LAG 1e9

typedef struct buf {
	double *v;
	size_t n, cap;
} buf;

/* The x/y histograms and shift curves of one rotation, and the
 * reference's points turned for them: the aligner's own (what
 * lm_aligner_curve() shows), and one per helper thread for the search's
 * screening. The refined search leaves its histograms all zero. */
typedef struct lm__shifts {
	buf hx_ref, hx_cur, hy_ref, hy_cur, cx, cy;
	double hx_ref_x0, hx_cur_x0, hy_ref_x0, hy_cur_x0; /* (m) */
	double cx_x0, cy_x0;       /* shift of c*.v[0] (m) */
	lm_point *rr;              /* LM_SCAN_MAX_RAYS points */
	/* The current histogram's blocks of 8 bins that its votes went to,
	 * and where each run of them (or of empty ones) ends: what
	 * lm__xcorr_linear_listed() passes over. */
	unsigned char *blk;
	unsigned int *next;
	size_t blk_cap, next_cap;
} lm__shifts;

/* The views an aligner keeps (struct lm_aligner). */
#define LM__VIEW_SLOTS 3

struct lm_aligner {
	lm_align_options o;
	size_t nang;               /* angle bins over 180° */
	buf ang_ref, ang_cur;
	buf rot;                   /* correlation against rotation */
	double rot_x0;             /* rotation of rot.v[0] (deg) */
	lm__shifts sh;             /* its rr is tmp */
	lm_point *pr, *pc, *tmp;   /* valid points of ref, cur; scratch */
	size_t nr, nc;
	int have_curves;
	/* The views of the last scans run, kept for the next runs: in a
	 * chain of scans each is the current scan once and the reference
	 * next, and the scan before (a step that skips one) a third time. A
	 * view is reused when its scan's content hashes the same; the slot
	 * made first is made again. */
	lm__view view[LM__VIEW_SLOTS];
	unsigned long long key[LM__VIEW_SLOTS];
	int keyed[LM__VIEW_SLOTS];
	unsigned long used[LM__VIEW_SLOTS]; /* when made, by uses */
	unsigned long uses;        /* views made */
	size_t views_made;         /* by lm__view_build() (tests) */
	lm__pool pool[LM__VIEW_SLOTS]; /* the views' maps */
	/* Each view's angle histogram, kept with it: a chain's scan is
	 * histogrammed as the current scan and again as the reference, a
	 * loop's scan once for each of its tries. */
	buf view_hist[LM__VIEW_SLOTS];
	int view_hist_n[LM__VIEW_SLOTS]; /* its segment count; -1: not made */
	int vref, vcur;            /* the last run's slots */
	/* The shift curves of the last refined run's answer are drawn when
	 * asked for (lm_aligner_curve()): no alignment needs them. */
	int shifts_drawn;
	double win_th, win_mu;
	lm_pose win_est;
	int local_only;            /* lm__aligner_local_only() */
	/* Threads (the options' threads, 0 resolved); their helpers, started
	 * on first need. */
	unsigned int nthreads;
	struct lm__team *team;
	lm__shifts *team_sh;       /* per helper: nthreads - 1 */
	int team_failed;
	int searched_last;         /* the last trusted run searched */
	struct lm__shift_ref *shref; /* the search's reference side, made on first need */
	int lean;                  /* lm__aligner_lean() */
	int info_ready;            /* the run's answer has its information */
	/* lm__aligner_offer(): a view made ahead, for the first run whose
	 * current scan has its key (borrowed; NULL once taken). */
	lm__made_view *offer;
	/* Slot i's view is a holder's copy of held[i]'s (shared), or its own
	 * (NULL); lm__aligner_lend(): a shared view for the runs whose scan
	 * has its key (borrowed). */
	lm__made_view *held[LM__VIEW_SLOTS];
	lm__made_view *lend;
	double info_least;         /* lm__aligner_info_least() */
	unsigned int floor_at;     /* lm__aligner_fit_floor() */
	double floor_share;
	double bound_m, bound_deg; /* lm__aligner_bound() */
};

/* Offer the next runs a view made ahead (NULL: withdraw it). The
 * answers are the same whether a run takes it or builds its own. */
void lm__aligner_offer(lm_aligner *a, lm__made_view *mv);

/* The view of the scan of key k that a's last runs made, shared: *out
 * a reference to it (lm__made_view_release() it), for another aligner's
 * runs (lm__aligner_lend()), which then build no view of that scan. Its
 * normals are made now if they were not (kept aside: a's runs see them
 * as before). 0; LM_ENOTFOUND when a holds no such view or one it
 * cannot share (the histogram method's, one with a nearest-point map);
 * LM_ENOMEM. */
int lm__aligner_share(lm__made_view **out, lm_aligner *a, unsigned long long k);

/* Lend the next runs a shared view (NULL: withdraw it): a run whose
 * scan has its key holds it instead of building its own, to the same
 * answers. mv must outlive the runs. */
void lm__aligner_lend(lm_aligner *a, lm__made_view *mv);

/* Refined method: with on, a given estimate's least-squares refinement is
 * the answer whatever it scores (no hypothesis search): for a caller that
 * judges the score itself and has nothing to gain from a search, such as
 * a loop seeded from a small drift. */
void lm__aligner_local_only(lm_aligner *a, int on);

/* Refined method: with on, the caller reads neither main_direction nor
 * rotation_peak of an answer least squares from a given estimate made
 * (they are NaN then, and lm_aligner_curve() has nothing to show): the
 * angle histograms and their correlation are made only for a search,
 * which needs them. The mapper's aligners. */
void lm__aligner_lean(lm_aligner *a, int on);

/* Refined method: a run whose answer scores below least leaves its
 * information zero instead of computing it (-INFINITY, the default:
 * always computed), for a caller that keeps only answers scoring least
 * or more. lm__aligner_information() makes it afterwards, the same
 * doubles, should the caller want it after all. */
void lm__aligner_info_least(lm_aligner *a, double least);

/* Refined method, local-only runs: least squares from the estimate give
 * up at iteration at when fewer than share of the current points have a
 * pair within reach then, and the answer scores 0 (its consistency not
 * made), for a caller to whom a fit that far from the reference's
 * surfaces that late is of no use. share 0, the default: never. */
void lm__aligner_fit_floor(lm_aligner *a, unsigned int at, double share);

/* Refined method, runs with an estimate: the caller rejects answers
 * farther than max_m or max_deg from it, so the search leaves out the
 * hypotheses that far (but for least squares' reach: it may come back
 * from a little beyond). INFINITY, the default: none left out. */
void lm__aligner_bound(lm_aligner *a, double max_m, double max_deg);

/* The information lm_aligner_run(a, ., ref, cur, estimate) gives an
 * answer at pose (a run of a's options, estimate for the projection
 * filter), into out. 0 or a negative LM_E*. */
int lm__aligner_information(double out[9], lm_aligner *a, const lm_scan *ref,
			    const lm_scan *cur, const lm_pose *estimate, const lm_pose *pose);

typedef struct peak {
	double x;     /* position (deg or m), with sub-bin offset when refined */
	double value;
} peak;

int lm__buf_size(buf *b, size_t n);
/* The angle histogram of points into h (refined: line tolerance and
 * splatting); returns the segments counted. */
int lm__angle_hist(lm_aligner *a, buf *h, const lm_point *p, size_t n,
		   const lm__surface *surf);
/* Local maxima of c (abscissa x0 + i·dx), strongest first, at most max. */
size_t lm__local_maxima(peak *out, size_t max, const double *c, size_t n,
			double x0, double dx, int subbin);
/* a->rot over rotations within the window around est_deg. */
int lm__rotation_curve(lm_aligner *a, double est_deg);
/* The reference's main direction (deg, [-90, 90)). */
double lm__main_direction(const lm_aligner *a);
/* Both shift curves for rotation th and main direction mu (rad) into
 * sh (the aligner's own or a helper's); with normals, the points are
 * weighted per axis. Reads the aligner only. */
int lm__shift_curves(const lm_aligner *a, lm__shifts *sh, double th, double mu,
		     const lm_pose *est, const lm_point *nr, const lm_point *nc);
void lm__shifts_free(lm__shifts *sh);
/* The strongest shift peak (m) of a curve, or LM_ENOTFOUND. */
int lm__best_shift(const buf *cv, double x0, double w, double *t);
/* The pose of rotation th and shifts (tx, ty) in the main-direction frame. */
lm_pose lm__pose_from(double th, double mu, double tx, double ty);

/* ---- points placed a block at a time (align-place.c) ---- */

/* Points a block holds: the stack's share of a pairing loop. */
#define LM__PLACE_BLOCK 128

typedef struct lm__placed {
	double x[LM__PLACE_BLOCK], y[LM__PLACE_BLOCK]; /* placed by the pose */
	double rho[LM__PLACE_BLOCK];    /* sqrt(x² + y²) */
	double a[LM__PLACE_BLOCK];      /* lm__atan2(y, x) - start_angle */
} lm__placed;

/* pts[0], pts[stride], ... (n of them, at most LM__PLACE_BLOCK) placed by
 * pose (c, sn: its cosine and sine), and their bearings from the first
 * ray of s: the values of the scalar expressions of the pairings and the
 * views' checks, by the same operations. */
void lm__place(lm__placed *b, const lm__surface *s, const lm_point *pts, size_t n,
	       size_t stride, const lm_pose *pose, double c, double sn);

/* ---- the search's shift curves, the reference's side made once ---- */

/* lm_xcorr_linear(out, a, .., b, nb, shift_min, shift_max) from a's
 * non-zero bins, listed (ai ascending, av their values), passing over
 * b's empty blocks of 8 bins: blk[k] is 0 only when block k of b is all
 * zero, next[k] the first block after k whose blk differs (or the block
 * count). The same doubles as lm_xcorr_linear(). */
void lm__xcorr_linear_listed(double *out, const size_t *ai, const double *av, size_t na,
			     const double *b, size_t nb, const unsigned char *blk,
			     const unsigned int *next, int shift_min, int shift_max);

/* The reference's side of the refined search's shift curves, the same
 * for every rotation hypothesis (the reference does not turn): its
 * points turned into the main direction's frame, weighted per axis, and
 * their two histograms (clean buffers, as the search's: all zero again
 * after lm__shift_ref_clear()) with their non-zero bins listed. Read
 * only by the screening's threads. */
typedef struct lm__shift_ref {
	lm_point *rr;              /* LM_SCAN_MAX_RAYS */
	double *w;                 /* 2 × LM_SCAN_MAX_RAYS: x, y weights */
	int weighted;              /* normals given */
	size_t n;                  /* points */
	buf h[2];                  /* x, y */
	double x0[2];
	size_t *nz[2];             /* non-zero bins, ascending */
	double *nzv[2];
	size_t nnz[2], nz_cap[2];
	int rc[2];                 /* each axis's histogram: 0 or its error */
	char msg[2][200];
	int made[2];
	double w_m;                /* the bin width */
	unsigned char *blk;        /* scratch: blocks of 8 bins voted in */
	size_t blk_cap;
} lm__shift_ref;

/* The reference side of mu (rad) for a's reference points, weighted by
 * their normals nr (NULL: unweighted). 0 or LM_ENOMEM; an axis whose
 * histogram cannot be made keeps its error for lm__shift_curves_ref(). */
int lm__shift_ref_make(lm__shift_ref *r, const lm_aligner *a, double mu, const lm_point *nr);
/* Zero the histograms again (the next make needs them clean). */
void lm__shift_ref_clear(lm__shift_ref *r, const lm_aligner *a);
void lm__shift_ref_free(lm__shift_ref *r);
/* lm__shift_curves() of the search (clean buffers) from r, made for the
 * same mu: the same doubles. */
int lm__shift_curves_ref(const lm_aligner *a, lm__shifts *sh, const lm__shift_ref *r,
			 double th, double mu, const lm_pose *est, const lm_point *nc);

/* ---- the projective pairing a block at a time (align-pair.c) ---- */

/* Each placed point's pair: the point index (-1: none) and its squared
 * distance (meaningful only with a pair). */
typedef struct lm__paired {
	long j[LM__PLACE_BLOCK];
	double d2[LM__PLACE_BLOCK];
} lm__paired;

/* The pairs of b's first n points on projective surface s within
 * dmax + half_gap × ρ of each: for every point the answer of
 * lm__surface_ray() and lm__surface_pair_ray() (none when the first is
 * LM__NO_RAY), the same doubles. */
void lm__pair_rays(lm__paired *o, const lm__surface *s, const lm__placed *b, size_t n,
		   double dmax, double half_gap);

/* The refinement's pairs as arrays, in the order found: the point as
 * placed, its pair and the pair's normal ((0, 0): point to point), and
 * the residual |n·(p - q)| (with no normal |p - q|), m of them (the
 * arrays have room for 3 more); the residuals above small_max also into
 * res (big of them), those at or below it counted in small. */
typedef struct lm__pairs {
	double *px, *py, *qx, *qy, *nx, *ny, *r;
	double *res;
	size_t m, small, big;
	double small_max;
} lm__pairs;

/* o's 8 arrays (its 7 and res) in v, cap entries each; no pairs yet. */
static inline void lm__pairs_on(lm__pairs *o, double *v, size_t cap, double small_max)
{
	o->px = v;
	o->py = v + cap;
	o->qx = v + 2 * cap;
	o->qy = v + 3 * cap;
	o->nx = v + 4 * cap;
	o->ny = v + 5 * cap;
	o->r = v + 6 * cap;
	o->res = v + 7 * cap;
	o->m = o->small = o->big = 0;
	o->small_max = small_max;
}

/* Add p's pair q (normal nn; squared distance d2) to o. */
static inline void lm__pairs_add(lm__pairs *o, lm_point p, lm_point q, lm_point nn, double d2)
{
	double r;

	if (nn.x != 0.0 || nn.y != 0.0)
		r = fabs(nn.x * (p.x - q.x) + nn.y * (p.y - q.y));
	else
		r = sqrt(d2);
	o->px[o->m] = p.x;
	o->py[o->m] = p.y;
	o->qx[o->m] = q.x;
	o->qy[o->m] = q.y;
	o->nx[o->m] = nn.x;
	o->ny[o->m] = nn.y;
	o->r[o->m++] = r;
	if (r <= o->small_max)
		o->small++;
	else
		o->res[o->big++] = r;
}

/* The pairs of b's first n points (lm__pair_rays()) added to o, each
 * as lm__pairs_add() would add it, in order. Needs the normals. */
/* The lanes of a vector of four doubles that a 4-bit mask keeps,
 * moved to the front (as 8 × 32-bit indices for a permutation), and how
 * many (align-pair.c). */
extern const int lm__lanes_keep[16][8];
extern const unsigned char lm__lanes_kept[16];

void lm__pair_full(lm__pairs *o, const lm__surface *s, const lm__placed *b, size_t n,
		   double dmax, double half_gap);

/* The refinement's normal equations of o's pairs about the centroid
 * (cx, cy), each pair weighted 1 / (1 + r² ik2) (ik2 = 1 / keep², the
 * Cauchy kernel): A's six distinct entries (a00 a01 a02 a11 a12 a22) and
 * b (b0 b1 b2) into ab, the values of lm__refine_unless()'s serial sums. */
void lm__pairs_normal_equations(double ab[9], const lm__pairs *o, double ik2, double cx,
				double cy);
/* The same by the scalar expressions alone (the reference of the lanes). */
void lm__pairs_normal_equations_scalar(double ab[9], const lm__pairs *o, double ik2,
				       double cx, double cy);
/* The refinement's centroid sums of o's pairs, each pair weighted
 * 1 / (1 + (r / keep)²): Σ w px, Σ w py and Σ w into cw, serial sums in
 * pair order. */
void lm__pairs_centroid(double cw[3], const lm__pairs *o, double keep);
/* The same by the scalar expressions alone. */
void lm__pairs_centroid_scalar(double cw[3], const lm__pairs *o, double keep);

/* ---- the information's constraints (align-refine.c, in lanes in align-pair.c) ---- */

/* The information's constraints, a row each: the Jacobian's row
 * (j0 j1 j2), its weight w and its noise's variance v, and the pair's
 * surface point (qx, qy), which the weight is made of; n of them (the
 * arrays have room for 3 more). */
typedef struct lm__info_rows {
	double *j0, *j1, *j2, *w, *v, *qx, *qy;
	size_t n;
} lm__info_rows;

/* The residuals of o's point-to-line pairs into res, in order; their
 * count. */
size_t lm__info_line_residuals(double *res, const lm__pairs *o);
size_t lm__info_line_residuals_scalar(double *res, const lm__pairs *o);

/* From o's pair i on, the rows of its point-to-line pairs whose residual
 * is not above keep appended to r (j0 = nx, j1 = ny, j2 = -nx (py - y0)
 * + ny (px - x0), and qx, qy; w and v not set), until the first
 * point-to-point pair, the last pair or room rows: where it stopped. */
size_t lm__info_lines(lm__info_rows *r, const lm__pairs *o, size_t i, size_t room, double keep,
		      double x0, double y0);
size_t lm__info_lines_scalar(lm__info_rows *r, const lm__pairs *o, size_t i, size_t room,
			     double keep, double x0, double y0);

/* Each row's w J Jᵀ / v added to the 3 × 3 sums acc (row-major), entry
 * by entry ((w j_a) j_b / v as rounded in that order) and row after row:
 * each entry the same serial sum. */
void lm__info_rows_add(double acc[9], const lm__info_rows *r);
/* The same by the scalar expressions alone (the reference of the lanes). */
void lm__info_rows_add_scalar(double acc[9], const lm__info_rows *r);
/* ---- the view check's rays, and its points a block at a time ---- */

/* What lm__view_check() reads of a polar view's ray j, in one place: its
 * point (as ray_xy[j]), the surface segment from it to the next point
 * (b - a, and its squared length; vx = vy = NaN, l2 = 1 when it starts
 * none, so that its distance is NaN and never the nearest) and the
 * readings of rays j, j + 1 that bracket a bearing there (lo = -INFINITY,
 * hi = NaN when they say nothing: no test of them then holds). Padded by
 * LM__RAY_PAD rays either side, as ray_xy[]. */
typedef struct lm__ray_rec {
	double x, y, vx, vy, l2, lo, hi, unused;
} lm__ray_rec;

/* The points of block b (cnt of them; width[t * stride] the t-th's
 * object width, or width NULL) checked against a polar view's rays, as
 * lm__view_check() checks them: the counts added to out's, closeness
 * added to out->closeness point by point in order. lanes: 1 to take four
 * points at a time where the processor can (AVX2), 0 for the scalar
 * code; the same doubles either way. */
void lm__view_block(lm__check *out, const lm__ray_rec *rays, const lm__placed *b, size_t cnt,
		    const float *width, size_t stride, double d, double per_m, double top,
		    double step, int lanes);

/* lm__view_check() with the choice of lm__view_block()'s lanes (tests). */
void lm__view_check_lanes(const lm__view *v, const lm_point *pts, const float *width,
			  size_t n, size_t stride, const lm_pose *pose, double d,
			  lm__check *out, int lanes);

/* Whether lm__view_block() takes four points at a time here. */
int lm__view_block_lanes(void);

#endif
