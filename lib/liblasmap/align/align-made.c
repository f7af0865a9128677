/* A scan's view made before its run (lm__made_view): a chain's scan is
 * the current scan of one run and its view depends on the scan alone, so
 * it can be made on another thread, as the scan is read. */
#include "config.h"

#include <stdlib.h>
#include <string.h>

#include "align-private.h"

int lm__made_view_build(lm__made_view *mv, const lm_scan *scan)
{
	int rc;

	memset(mv, 0, sizeof(*mv));
	mv->key = lm__scan_key(scan);
	if ((rc = lm__view_build(&mv->view, scan, &mv->pool)) < 0) {
		lm__pool_free(&mv->pool);
		return rc;
	}
	/* Made now, shown when a run asks (lm__surface_normals()). */
	if (lm__surface_normals(&mv->view.surf) == 0) {
		mv->view.surf.normal_ahead = mv->view.surf.normal;
		mv->view.surf.normal = NULL;
	}
	return 0;
}

void lm__made_view_free(lm__made_view *mv)
{
	lm__view_free(&mv->view);
	lm__pool_free(&mv->pool);
}

void lm__made_view_give(lm__made_view *mv, const lm_scan *scan, lm__view *v, lm__pool *pool)
{
	lm__pool mine = *pool;

	*v = mv->view;
	v->scan = scan; /* the same content: the copy it was made of may go */
	*pool = mv->pool;
	mv->pool = mine;
	if (v->surf.pool)
		v->surf.pool = pool;
	memset(&mv->view, 0, sizeof(mv->view));
}

void lm__made_view_lend(lm__made_view *mv, const lm_scan *scan, lm__view *v)
{
	const lm__surface *s = &mv->view.surf;

	atomic_fetch_add_explicit(&mv->refs, 1, memory_order_relaxed);
	*v = mv->view;
	v->scan = scan;
	v->surf.normal = NULL;
	v->surf.normal_ahead = s->normal ? s->normal : s->normal_ahead;
}

void lm__made_view_release(lm__made_view *mv)
{
	if (!mv || atomic_fetch_sub_explicit(&mv->refs, 1, memory_order_acq_rel) != 1)
		return;
	lm__made_view_free(mv);
	free(mv);
}
