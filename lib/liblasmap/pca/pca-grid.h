/* Poses on a grid scored by the fit with negative information without
 * casting a ray per query: from each grid position the world is cast
 * once, in every direction a beam of the scans can point at from a
 * heading of the grid (the scans' angular step all round), so that the
 * expected range of beam i at heading h is a table look-up. The
 * exhaustive method scores every pose of such a grid; the verified one
 * re-ranks the PCA's proposals on the PCA's own grid with it. Not
 * installed. */
#ifndef LM_PCA_GRID_H
#define LM_PCA_GRID_H

#include <stdint.h>

#include "lasmap/pose.h"
#include "lasmap/raycast.h"
#include "lasmap/scanset.h"
#include "pca-field.h"

typedef struct lm__grid {
	size_t npos;      /* positions */
	double *x, *y;    /* npos, world frame (m) */
	float *gx, *gy;   /* npos, the field's frame (cells) */
	size_t dirs;      /* directions all round: 2π / step */
	float *table;     /* npos × dirs expected ranges, +inf for none */
	/* npos × dirs: where each of those rays, marching on from its
	 * obstacle, first reaches open space (lm__field_open_at(), up to
	 * the maximum range), +inf if it does not: the rays' term is then
	 * one comparison, no march per query. NULL when the rays' term is
	 * off. */
	float *open;
	float *cosd, *sind; /* dirs: direction j in the field's frame */
	double start, step, max_range; /* of the scans */
} lm__grid;

/* The number of directions all round for an angular step, or 0 when
 * the step does not divide the turn (within 1e-6 rad). */
size_t lm__grid_dirs(double step);

/* Cast the table for npos positions (copied) and, when with_open, march
 * its open distances (on `threads` threads). 0, LM_EINVAL (a step that
 * does not divide the turn) or LM_ENOMEM. */
int lm__grid_build(lm__grid *gr, const lm_raycaster *rc, const lm__field *f,
		   const lm_scanset_info *g, const double *x, const double *y,
		   size_t npos, unsigned threads, int with_open);
void lm__grid_free(lm__grid *gr);

/* The free positions of a world every step_m (multiples of it in the
 * world frame) at least clearance_m from an obstacle; *x and *y
 * malloc'd. Returns the count, or LM_ENOMEM. */
long lm__grid_free_positions(const lm__field *f, double step_m,
			     double clearance_m, double **x, double **y);

/* A query prepared once: its valid rays. */
typedef struct lm__grid_query {
	size_t n;                     /* valid rays */
	uint16_t beam[LM_SCAN_MAX_RAYS];
	float r[LM_SCAN_MAX_RAYS];    /* reading (m) */
	float cap[LM_SCAN_MAX_RAYS];  /* reading capped at the maximum range */
	size_t inside;                /* rays below the maximum range */
	double tol_m, penalty;
} lm__grid_query;

void lm__grid_query_init(lm__grid_query *q, const lm_scanset_info *g,
			 const float *ranges, double tol_m, double penalty);

/* Every `every`-th valid ray of q (at most `rays` of them; 0 = all) as
 * a query of its own: a cheap first look at many poses. */
void lm__grid_query_thin(lm__grid_query *out, const lm__grid_query *q, size_t rays,
			 double max_range);

/* The sweep: the poses (pos[j], dir[j]) of the scans j = 0, stride,
 * 2·stride, ... < m scored by lm__grid_fit() with q, on `threads`
 * threads; out (keep) receives the best j's, best first. Returns how
 * many, or LM_ENOMEM. */
long lm__grid_sweep(size_t *out, size_t keep, const lm__grid *gr, const lm__field *f,
		    const lm__grid_query *q, const uint32_t *pos, const uint16_t *dir,
		    size_t m, size_t stride, unsigned threads);

/* The fit (as lm__field_fit()) of the pose at position p, heading
 * direction h (the heading is h × step), from the table. */
double lm__grid_fit(const lm__grid *gr, const lm__field *f,
		    const lm__grid_query *q, size_t p, size_t h);

/* The pose of position p, heading direction h. */
lm_pose lm__grid_pose(const lm__grid *gr, size_t p, size_t h);

#endif
