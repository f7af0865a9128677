/* LasmapPcaController: Compute PCA…, Open PCA file…, Localize. */
#include "config.h"

#include <math.h>

#include <glib/gi18n.h>
#include <lasmap/errors.h>
#include <lasmap/pca.h>
#include <lasmap/pose.h>

#include "lasmap-map-chooser.h"
#include "lasmap-pca-controller.h"
#include "lasmap-pca-dialog.h"
#include "lasmap-pca-job.h"

struct _LasmapPcaController {
	GObject parent_instance;
	LasmapWindow *window;       /* weak */
	LasmapSession *session;
	LasmapTaskBar *bar;
	lm_pca *pca;
	lm_world *world;            /* the PCA's, for the verified method */
	lm_pca_locator *locator;
	gboolean computing, localizing;
	/* World frame to map frame: where the world is drawn, from the last
	 * localization of a scan whose place on the map is known. */
	lm_pose world_to_map;
	GSimpleAction *compute, *open, *localize;
};

G_DEFINE_TYPE(LasmapPcaController, lasmap_pca_controller, G_TYPE_OBJECT)

static void drop_pca(LasmapPcaController *self)
{
	lm_pca_locator_free(self->locator);
	self->locator = NULL;
	lm_world_free(self->world);
	self->world = NULL;
	lm_pca_free(self->pca);
	self->pca = NULL;
}

static void lasmap_pca_controller_dispose(GObject *obj)
{
	LasmapPcaController *self = LASMAP_PCA_CONTROLLER(obj);

	if (self->window)
		g_object_remove_weak_pointer(G_OBJECT(self->window), (gpointer *)&self->window);
	self->window = NULL;
	g_clear_object(&self->session);
	g_clear_object(&self->bar);
	G_OBJECT_CLASS(lasmap_pca_controller_parent_class)->dispose(obj);
}

static void lasmap_pca_controller_finalize(GObject *obj)
{
	drop_pca(LASMAP_PCA_CONTROLLER(obj));
	G_OBJECT_CLASS(lasmap_pca_controller_parent_class)->finalize(obj);
}

static void lasmap_pca_controller_class_init(LasmapPcaControllerClass *klass)
{
	G_OBJECT_CLASS(klass)->dispose = lasmap_pca_controller_dispose;
	G_OBJECT_CLASS(klass)->finalize = lasmap_pca_controller_finalize;
}

static void lasmap_pca_controller_init(LasmapPcaController *self)
{
	self->world_to_map = (lm_pose){ 0, 0, 0 };
}

/* The scan Localize uses: the live one, else the last photoscan; and,
 * when known, where it is on the map (@at may be NULL). */
static const lm_scan *scan_to_localize(LasmapPcaController *self, lm_pose *at,
				       gboolean *placed)
{
	const lm_scan *s = NULL;
	guint n = lasmap_session_photoscan_count(self->session);
	lm_pose odo;

	if (self->window && lasmap_window_get_laser_active(self->window))
		s = lasmap_window_get_live_scan(self->window);
	if (s) {
		odo = lm_scan_pose(s);
		if (at)
			*placed = lasmap_session_map_pose_at(self->session, &odo, at);
	} else if (n > 0) {
		s = lasmap_session_photoscan(self->session, n - 1);
		if (at) {
			*at = lasmap_session_photoscan_pose(self->session, n - 1);
			*placed = TRUE;
		}
	}
	return s;
}

void lasmap_pca_controller_update(LasmapPcaController *self)
{
	if (!self->window)
		return;
	g_simple_action_set_enabled(self->compute, !self->computing);
	g_simple_action_set_enabled(self->open, !self->computing);
	g_simple_action_set_enabled(self->localize, self->pca && !self->localizing &&
						   scan_to_localize(self, NULL, NULL) != NULL);
}

/* The occupied cells of the world, drawn in grey where the last
 * localization puts the world on the map. */
static void draw_world(LasmapPcaController *self)
{
	LasmapCanvas *canvas = lasmap_window_get_canvas(self->window);
	g_autoptr(GArray) pts = NULL;
	long w, h, ix, iy;

	if (!self->world) {
		lasmap_canvas_remove_layer(canvas, LASMAP_LAYER_PCA_WORLD);
		return;
	}
	w = (long)lm_world_width(self->world);
	h = (long)lm_world_height(self->world);
	pts = g_array_new(FALSE, FALSE, sizeof(lm_point));
	for (iy = 0; iy < h; iy++)
		for (ix = 0; ix < w; ix++)
			if (lm_world_cell(self->world, ix, iy) == LM_CELL_OCCUPIED) {
				lm_point p = lm_world_cell_center(self->world, ix, iy);

				p = lm_pose_apply(&self->world_to_map, p);
				g_array_append_val(pts, p);
			}
	lasmap_canvas_set_layer_points(canvas, LASMAP_LAYER_PCA_WORLD,
				       (const lm_point *)(void *)pts->data, pts->len, 0xa0a0a0ffu);
}

/* Take @pca (owned): its world, when it records one that loads, makes the
 * localization the verified one. */
static void set_pca(LasmapPcaController *self, lm_pca *pca)
{
	lm_pca_locate_options o = LM_PCA_LOCATE_OPTIONS_INIT;
	const char *wpath;

	drop_pca(self);
	self->pca = pca;
	self->world_to_map = (lm_pose){ 0, 0, 0 };
	if (lm_pca_world(pca, &wpath, NULL) == 0 && lm_world_load(&self->world, wpath, NULL) < 0) {
		lasmap_window_status(self->window, _("The PCA's world map %s cannot be read: "
						     "localizing by the plain method"), wpath);
		self->world = NULL;
	}
	o.method = self->world ? LM_PCA_VERIFIED : LM_PCA_PLAIN;
	if (lm_pca_locator_new(&self->locator, pca, self->world, &o) < 0) {
		/* A world that is not the PCA's: the plain method still works. */
		lm_world_free(self->world);
		self->world = NULL;
		o.method = LM_PCA_PLAIN;
		if (lm_pca_locator_new(&self->locator, pca, NULL, &o) < 0)
			self->locator = NULL;
	}
	draw_world(self);
	lasmap_pca_controller_update(self);
}

gboolean lasmap_pca_controller_load(LasmapPcaController *self, const char *path, GError **error)
{
	lm_pca *pca;
	int rc;

	if ((rc = lm_pca_load(&pca, path)) < 0) {
		g_autofree char *what = g_strdup_printf(_("Cannot read the PCA file %s"), path);

		lasmap_set_lm_error(error, rc, what);
		return FALSE;
	}
	set_pca(self, pca);
	lasmap_window_status(self->window, _("PCA %s: %zu eigenvectors of %zu, %zu scans"), path,
			     lm_pca_eigens(pca), lm_pca_dim(pca), lm_pca_count(pca));
	return TRUE;
}

/* ------------------------------------------------------------- compute */

typedef struct {
	LasmapPcaJob job;
	LasmapPcaController *self;
	double fraction;
	char *phase;
	GMutex lock;
	guint idle;
} Compute;

static void compute_free(gpointer p)
{
	Compute *c = p;

	if (c->idle)
		g_source_remove(c->idle);
	lasmap_pca_job_clear(&c->job);
	g_free(c->phase);
	g_mutex_clear(&c->lock);
	g_object_unref(c->self);
	g_free(c);
}

static gboolean show_progress(gpointer data)
{
	Compute *c = data;
	g_autofree char *text = NULL;

	g_mutex_lock(&c->lock);
	c->idle = 0;
	text = g_strdup_printf("%s %.0f %%", c->phase ? c->phase : "", 100.0 * c->fraction);
	g_mutex_unlock(&c->lock);
	if (c->self->bar)
		lasmap_task_bar_progress(c->self->bar, c->fraction, text);
	return G_SOURCE_REMOVE;
}

/* Worker thread: hand the numbers to the main loop, one update pending
 * at a time. */
static void on_progress(double fraction, const char *phase, gpointer data)
{
	Compute *c = data;

	g_mutex_lock(&c->lock);
	c->fraction = fraction;
	g_free(c->phase);
	c->phase = g_strdup(phase);
	if (!c->idle)
		c->idle = g_idle_add(show_progress, c);
	g_mutex_unlock(&c->lock);
}

static void compute_thread(GTask *task, gpointer src, gpointer data, GCancellable *cancel)
{
	Compute *c = data;
	GError *error = NULL;
	lm_pca *pca;

	(void)src;
	pca = lasmap_pca_job_run(&c->job, cancel, on_progress, c, &error);
	if (pca)
		g_task_return_pointer(task, pca, (GDestroyNotify)lm_pca_free);
	else
		g_task_return_error(task, error);
}

static void on_save_pca(GtkDialog *d, int response, gpointer data)
{
	LasmapPcaController *self = data;
	g_autofree char *path = lasmap_chooser_take_path(d, response);
	int rc;

	if (path && self->pca && self->window) {
		if ((rc = lm_pca_save(self->pca, path)) < 0) {
			g_autoptr(GError) e = NULL;

			lasmap_set_lm_error(&e, rc, path);
			lasmap_window_error(self->window, _("The PCA was not saved"), e->message);
		} else {
			lasmap_window_status(self->window, _("PCA saved as %s"), path);
		}
	}
	g_object_unref(self);
}

/* The original asked whether to keep the analysis: a save dialog the
 * user may cancel. */
static void offer_save(LasmapPcaController *self)
{
	GtkWidget *d = gtk_file_chooser_dialog_new(_("Save the PCA"), GTK_WINDOW(self->window),
						   GTK_FILE_CHOOSER_ACTION_SAVE,
						   _("_Don't save"), GTK_RESPONSE_CANCEL,
						   _("_Save"), GTK_RESPONSE_ACCEPT, NULL);

	gtk_window_set_modal(GTK_WINDOW(d), TRUE);
	gtk_file_chooser_set_do_overwrite_confirmation(GTK_FILE_CHOOSER(d), TRUE);
	gtk_file_chooser_set_current_name(GTK_FILE_CHOOSER(d), "entorno.pca");
	g_signal_connect(d, "response", G_CALLBACK(on_save_pca), g_object_ref(self));
	gtk_widget_show(d);
}

static void compute_done(GObject *src, GAsyncResult *res, gpointer data)
{
	LasmapPcaController *self = LASMAP_PCA_CONTROLLER(src);
	g_autoptr(GError) error = NULL;
	lm_pca *pca = g_task_propagate_pointer(G_TASK(res), &error);

	(void)data;
	self->computing = FALSE;
	if (self->bar)
		lasmap_task_bar_finish(self->bar);
	if (!self->window) {
		lm_pca_free(pca);
		return;
	}
	if (!pca) {
		if (g_error_matches(error, G_IO_ERROR, G_IO_ERROR_CANCELLED))
			lasmap_window_status(self->window, _("PCA cancelled"));
		else
			lasmap_window_error(self->window, _("The PCA was not computed"), error->message);
		lasmap_pca_controller_update(self);
		return;
	}
	set_pca(self, pca);
	lasmap_window_status(self->window,
			     _("PCA computed: %zu eigenvectors hold %.2f %% of the variance of %zu scans"),
			     lm_pca_eigens(pca), 100.0 * lm_pca_variance_held(pca), lm_pca_count(pca));
	offer_save(self);
}

static void on_compute_response(GtkDialog *d, int response, gpointer data)
{
	LasmapPcaController *self = data;
	g_autoptr(GCancellable) cancel = NULL;
	g_autoptr(GTask) task = NULL;
	Compute *c;

	if (response != GTK_RESPONSE_OK) {
		gtk_widget_destroy(GTK_WIDGET(d));
		return;
	}
	c = g_new0(Compute, 1);
	lasmap_pca_job_init(&c->job);
	if (!lasmap_pca_dialog_get_job(LASMAP_PCA_DIALOG(d), &c->job)) {
		lasmap_pca_job_clear(&c->job);
		g_free(c);
		return; /* the dialog says what is missing */
	}
	gtk_widget_destroy(GTK_WIDGET(d));
	g_mutex_init(&c->lock);
	c->self = g_object_ref(self);
	cancel = g_cancellable_new();
	self->computing = TRUE;
	lasmap_task_bar_start(self->bar, _("Computing the PCA"), cancel);
	task = g_task_new(self, cancel, compute_done, NULL);
	g_task_set_task_data(task, c, compute_free);
	g_task_run_in_thread(task, compute_thread);
	lasmap_pca_controller_update(self);
}

/* The demo world, offered first when it can be found. */
static char *default_world(void)
{
	const char *const dirs[] = { LASMAP_SRCDIR "/data", PKGDATADIR };
	guint i;

	for (i = 0; i < G_N_ELEMENTS(dirs); i++) {
		char *p = g_build_filename(dirs[i], "office.yaml", NULL);

		if (g_file_test(p, G_FILE_TEST_EXISTS))
			return p;
		g_free(p);
	}
	return NULL;
}

static void on_compute(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapPcaController *self = data;
	g_autofree char *world = default_world();
	GtkWidget *d;

	(void)a;
	(void)v;
	d = lasmap_pca_dialog_new(GTK_WINDOW(self->window), world);
	g_signal_connect(d, "response", G_CALLBACK(on_compute_response), self);
	gtk_widget_show(d);
}

/* ---------------------------------------------------------------- open */

static void on_open_response(GtkDialog *d, int response, gpointer data)
{
	LasmapPcaController *self = data;
	g_autofree char *path = lasmap_chooser_take_path(d, response);
	g_autoptr(GError) error = NULL;

	if (path && !lasmap_pca_controller_load(self, path, &error))
		lasmap_window_error(self->window, _("The PCA file was not read"), error->message);
}

static void on_open(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapPcaController *self = data;
	GtkWidget *d = gtk_file_chooser_dialog_new(_("Open PCA file"), GTK_WINDOW(self->window),
						   GTK_FILE_CHOOSER_ACTION_OPEN,
						   _("_Cancel"), GTK_RESPONSE_CANCEL,
						   _("_Open"), GTK_RESPONSE_ACCEPT, NULL);
	GtkFileFilter *f = gtk_file_filter_new();

	(void)a;
	(void)v;
	gtk_file_filter_set_name(f, _("PCA files (*.pca)"));
	gtk_file_filter_add_pattern(f, "*.pca");
	gtk_file_chooser_add_filter(GTK_FILE_CHOOSER(d), f);
	gtk_window_set_modal(GTK_WINDOW(d), TRUE);
	g_signal_connect(d, "response", G_CALLBACK(on_open_response), self);
	gtk_widget_show(d);
}

/* ------------------------------------------------------------ localize */

typedef struct {
	float *ranges;
	lm_pca_candidate cand[LASMAP_PCA_CANDIDATES];
	int n;
	gboolean placed;    /* the scan's map pose is known */
	lm_pose at;         /* and is this */
} Locate;

static void locate_free(gpointer p)
{
	Locate *l = p;

	g_free(l->ranges);
	g_free(l);
}

static void locate_thread(GTask *task, gpointer src, gpointer data, GCancellable *c)
{
	LasmapPcaController *self = src;
	Locate *l = data;

	(void)c;
	l->n = lm_pca_locate(self->locator, l->cand, LASMAP_PCA_CANDIDATES, l->ranges);
	if (l->n < 0) {
		GError *e = NULL;

		lasmap_set_lm_error(&e, l->n, _("Cannot localize"));
		g_task_return_error(task, e);
		return;
	}
	g_task_return_boolean(task, TRUE);
}

static void locate_done(GObject *src, GAsyncResult *res, gpointer data)
{
	LasmapPcaController *self = LASMAP_PCA_CONTROLLER(src);
	Locate *l = g_task_get_task_data(G_TASK(res));
	g_autoptr(GError) error = NULL;
	g_autofree char *text = NULL;
	LasmapCanvas *canvas;
	GString *others;
	int i;

	(void)data;
	self->localizing = FALSE;
	if (!self->window)
		return;
	lasmap_pca_controller_update(self);
	if (!g_task_propagate_boolean(G_TASK(res), &error)) {
		lasmap_window_error(self->window, _("The scan was not localized"), error->message);
		return;
	}
	canvas = lasmap_window_get_canvas(self->window);
	lasmap_canvas_clear_markers(canvas);
	/* Candidates are world poses: the world goes where the best one puts
	 * the scan on the map (or stays as it is without a map). */
	if (l->placed) {
		lm_pose inv = lm_pose_inverse(&l->cand[0].pose);

		self->world_to_map = lm_pose_compose(&l->at, &inv);
	} else {
		self->world_to_map = (lm_pose){ 0, 0, 0 };
	}
	draw_world(self);
	others = g_string_new(NULL);
	for (i = 0; i < l->n; i++) {
		g_autofree char *label = NULL;
		const lm_pca_candidate *c = &l->cand[i];
		lm_pose on_map = lm_pose_compose(&self->world_to_map, &c->pose);

		if (c->score >= 0)
			label = g_strdup_printf("%d (%.0f %%)", i + 1, 100.0 * c->score);
		else
			label = g_strdup_printf("%d", i + 1);
		lasmap_canvas_add_marker(canvas, &on_map, LASMAP_COLOUR_CANDIDATE, label);
		if (i > 0)
			g_string_append_printf(others, "\n%d: x %.2f m, y %.2f m, %.1f°", i + 1,
					       c->pose.x, c->pose.y, LM_RAD2DEG(c->pose.theta));
	}
	/* The best is where the robot is. */
	{
		lm_pose best = lm_pose_compose(&self->world_to_map, &l->cand[0].pose);

		lasmap_canvas_set_robot_pose(canvas, &best);
	}
	lasmap_window_status(self->window, _("Localized: x = %.2f m, y = %.2f m, heading %.1f°"),
			     l->cand[0].pose.x, l->cand[0].pose.y, LM_RAD2DEG(l->cand[0].pose.theta));
	if (l->cand[0].score >= 0)
		text = g_strdup_printf(_("x = %.2f m, y = %.2f m, heading %.1f° (score %.0f %%)\n\n"
					 "Other candidates:%s"),
				       l->cand[0].pose.x, l->cand[0].pose.y,
				       LM_RAD2DEG(l->cand[0].pose.theta), 100.0 * l->cand[0].score,
				       others->str);
	else
		text = g_strdup_printf(_("x = %.2f m, y = %.2f m, heading %.1f° "
					 "(eigenspace distance %.3f)\n\nOther candidates:%s"),
				       l->cand[0].pose.x, l->cand[0].pose.y,
				       LM_RAD2DEG(l->cand[0].pose.theta), l->cand[0].distance,
				       others->str);
	g_string_free(others, TRUE);
	lasmap_window_info(self->window, _("The most likely pose of the laser"), text);
}

static void on_localize(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapPcaController *self = data;
	g_autoptr(GTask) task = NULL;
	lm_pose at = { 0, 0, 0 };
	gboolean placed = FALSE;
	const lm_scan *s = scan_to_localize(self, &at, &placed);
	Locate *l;
	int rc;

	(void)a;
	(void)v;
	if (!self->pca || !self->locator || !s)
		return;
	l = g_new0(Locate, 1);
	l->at = at;
	l->placed = placed;
	l->ranges = g_new(float, lm_pca_dim(self->pca));
	if ((rc = lm_pca_scan_ranges(l->ranges, self->pca, s)) < 0) {
		g_autoptr(GError) e = NULL;

		locate_free(l);
		lasmap_set_lm_error(&e, rc, _("The scan does not fit the PCA"));
		lasmap_window_error(self->window, _("The scan was not localized"), e->message);
		return;
	}
	self->localizing = TRUE;
	lasmap_pca_controller_update(self);
	lasmap_window_status(self->window, _("Localizing…"));
	task = g_task_new(self, NULL, locate_done, NULL);
	g_task_set_task_data(task, l, locate_free);
	g_task_run_in_thread(task, locate_thread);
}

/* ----------------------------------------------------------------- new */

static GSimpleAction *hook(LasmapPcaController *self, const char *name, GCallback cb)
{
	GSimpleAction *a = lasmap_window_lookup_action(self->window, name);

	g_signal_connect_object(a, "activate", cb, self, 0);
	return a;
}

LasmapPcaController *lasmap_pca_controller_new(LasmapWindow *window, LasmapSession *session,
					       LasmapTaskBar *bar)
{
	LasmapPcaController *self = g_object_new(LASMAP_TYPE_PCA_CONTROLLER, NULL);

	self->window = window;
	g_object_add_weak_pointer(G_OBJECT(window), (gpointer *)&self->window);
	self->session = g_object_ref(session);
	self->bar = g_object_ref(bar);
	self->compute = hook(self, "pca-compute", G_CALLBACK(on_compute));
	self->open = hook(self, "pca-open", G_CALLBACK(on_open));
	self->localize = hook(self, "pca-localize", G_CALLBACK(on_localize));
	lasmap_pca_controller_update(self);
	return self;
}
