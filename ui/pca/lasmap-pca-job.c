/* Scan-set simulation and PCA build for the GUI's worker thread. */
#include "config.h"

#include <glib/gi18n.h>
#include <glib/gstdio.h>
#include <math.h>
#include <unistd.h>

#include <lasmap/errors.h>
#include <lasmap/lms-model.h>
#include <lasmap/raycast.h>
#include <lasmap/world.h>

#include "lasmap-pca-job.h"
#include "lasmap-session.h"

/* Shares of the job's progress: simulating, then the PCA's three passes. */
#define SIM_SHARE 0.5

void lasmap_pca_job_init(LasmapPcaJob *job)
{
	job->set_path = NULL;
	job->world_path = NULL;
	job->step_m = 0.5;
	job->angle_step_deg = 1.0;
	job->margin_m = 0.3;
	job->beams = 361;
}

void lasmap_pca_job_clear(LasmapPcaJob *job)
{
	g_clear_pointer(&job->set_path, g_free);
	g_clear_pointer(&job->world_path, g_free);
}

static gboolean simulate(const LasmapPcaJob *job, const char *set_path,
			 GCancellable *cancellable, LasmapPcaProgressFunc progress,
			 gpointer data, GError **error)
{
	lm_lms_model model = LM_LMS_MODEL_INIT;
	lm_world_grid_options grid = LM_WORLD_GRID_OPTIONS_INIT;
	g_autofree lm_point *pts = NULL;
	size_t npts = 0;
	g_autofree lm_pose *poses = NULL;
	g_autofree float *ranges = NULL;
	lm_scanset_writer *wr = NULL;
	lm_raycaster *rc = NULL;
	lm_world *world = NULL;
	lm_scanset_info info;
	size_t heads, i, k;
	gboolean ok = FALSE;
	int err;

	heads = (size_t)lround(360.0 / job->angle_step_deg);
	if (heads < 1 || fabs(360.0 / job->angle_step_deg - (double)heads) > 1e-9 ||
	    !(job->step_m > 0.0)) {
		g_set_error_literal(error, G_IO_ERROR, G_IO_ERROR_INVALID_ARGUMENT,
				    _("The heading step must divide 360° and the grid step be positive."));
		return FALSE;
	}
	model.beams = job->beams;
	if ((err = lm_world_load(&world, job->world_path, NULL)) < 0) {
		lasmap_set_lm_error(error, err, _("Cannot read the world map"));
		return FALSE;
	}
	if ((err = lm_raycaster_new(&rc, world, NULL)) < 0 ||
	    (err = lm_lms_model_geometry(&info, &model)) < 0) {
		lasmap_set_lm_error(error, err, _("Cannot simulate the laser"));
		goto out;
	}
	grid.step_m = job->step_m;
	grid.margin_m = job->margin_m;
	if ((err = lm_world_grid(&pts, &npts, world, &grid)) < 0) {
		lasmap_set_lm_error(error, err, _("Cannot lay out the grid"));
		goto out;
	}
	if (npts == 0) {
		g_set_error_literal(error, G_IO_ERROR, G_IO_ERROR_FAILED,
				    _("The world map has no free place for the laser."));
		goto out;
	}
	poses = g_new(lm_pose, heads);
	ranges = g_new(float, heads * info.rays);
	if ((err = lm_scanset_writer_open(&wr, set_path, &info, LM_SCANSET_BINARY)) < 0 ||
	    (err = lm_scanset_writer_set_world(wr, world)) < 0) {
		lasmap_set_lm_error(error, err, _("Cannot write the scan set"));
		goto out;
	}
	for (i = 0; i < npts; i++) {
		lm_point p = pts[i];

		if (g_cancellable_set_error_if_cancelled(cancellable, error))
			goto out;
		/* One turn on the spot: its scans share their rays. */
		err = lm_lms_simulate_turn(&model, rc, p.x, p.y, heads, (uint64_t)i * heads,
					   poses, ranges);
		for (k = 0; err == 0 && k < heads; k++)
			err = lm_scanset_writer_add(wr, &poses[k], ranges + k * info.rays);
		if (err < 0) {
			lasmap_set_lm_error(error, err, _("Cannot simulate the scan set"));
			goto out;
		}
		if (progress)
			progress(SIM_SHARE * (double)(i + 1) / (double)npts, _("simulating"), data);
	}
	err = lm_scanset_writer_close(wr);
	wr = NULL;
	if (err < 0) {
		lasmap_set_lm_error(error, err, _("Cannot write the scan set"));
		goto out;
	}
	ok = TRUE;
out:
	lm_scanset_writer_abort(wr);
	lm_raycaster_free(rc);
	lm_world_free(world);
	return ok;
}

typedef struct {
	LasmapPcaProgressFunc fn;
	gpointer data;
	double base, share;
} BuildProgress;

/* The build's phases, in order, as lm_pca_build() names them. */
static const char *const phases[] = { N_("covariance"), N_("eigenvectors"), N_("projection") };

static void build_progress(void *ctx, double fraction, const char *phase)
{
	BuildProgress *b = ctx;
	guint k;

	for (k = 0; k < G_N_ELEMENTS(phases) - 1 && !g_str_equal(phase, phases[k]); k++)
		;
	/* The three passes weigh alike. */
	if (b->fn)
		b->fn(b->base + b->share * (k + fraction) / 3.0, _(phases[k]), b->data);
}

lm_pca *lasmap_pca_job_run(const LasmapPcaJob *job, GCancellable *cancellable,
			   LasmapPcaProgressFunc progress, gpointer data, GError **error)
{
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	g_autofree char *tmp = NULL;
	BuildProgress bp = { progress, data, 0.0, 1.0 };
	const char *set = job->set_path;
	lm_pca *pca = NULL;
	int rc;

	if (!set) {
		int fd = g_file_open_tmp("lasmap-XXXXXX.set", &tmp, error);

		if (fd < 0)
			return NULL;
		close(fd);
		if (!simulate(job, tmp, cancellable, progress, data, error)) {
			g_unlink(tmp);
			return NULL;
		}
		set = tmp;
		bp.base = SIM_SHARE;
		bp.share = 1.0 - SIM_SHARE;
	}
	o.world_path = job->world_path;
	o.progress = build_progress;
	o.progress_ctx = &bp;
	rc = lm_pca_build(&pca, set, &o);
	if (tmp)
		g_unlink(tmp);
	if (rc < 0) {
		lasmap_set_lm_error(error, rc, _("Cannot compute the PCA"));
		return NULL;
	}
	if (g_cancellable_set_error_if_cancelled(cancellable, error)) {
		lm_pca_free(pca);
		return NULL;
	}
	return pca;
}
