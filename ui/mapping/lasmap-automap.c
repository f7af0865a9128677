/* LasmapAutomap: align-and-accept of live scans as the robot drives. */
#include "config.h"

#include <math.h>

#include <gio/gio.h>

#include <lasmap/errors.h>
#include <lasmap/pose.h>

#include "lasmap-automap.h"

struct _LasmapAutomap {
	GObject parent_instance;
	LasmapSession *session;
	gulong changed_id;
	gboolean active;
	gboolean busy;          /* an alignment is running */
	guint generation;       /* bumped when the keyframe is dropped */
	lm_scan *key;           /* the last scan added (sensor frame) */
	lm_pose key_global;     /* its pose in the map frame */
	lm_pose key_odometry;   /* the odometry it was taken at */
	guint added, refused;
	double step_m, min_score;
};

G_DEFINE_TYPE(LasmapAutomap, lasmap_automap, G_TYPE_OBJECT)

enum { SIGNAL_STEP, N_SIGNALS };
static guint signals[N_SIGNALS];

typedef struct {
	lm_scan *ref, *cur;
	lm_pose estimate;
	lm_pose odometry;
	lm_pose ref_global;
	guint generation;
	lm_align_result result;
	int rc;
} Job;

static void job_free(gpointer p)
{
	Job *j = p;

	lm_scan_free(j->ref);
	lm_scan_free(j->cur);
	g_free(j);
}

static void drop_key(LasmapAutomap *self)
{
	lm_scan_free(self->key);
	self->key = NULL;
	self->generation++;
}

static void set_key(LasmapAutomap *self, const lm_scan *s, const lm_pose *global,
		    const lm_pose *odometry)
{
	lm_scan *copy;

	if (lm_scan_copy(&copy, s) < 0)
		return;
	lm_scan_reset_points(copy);
	drop_key(self);
	self->key = copy;
	self->key_global = *global;
	self->key_odometry = *odometry;
}

static void on_session_changed(LasmapSession *s, guint what, gpointer data)
{
	LasmapAutomap *self = data;

	/* Delete map or Open map: start again from the next scan. */
	if ((what & LASMAP_SESSION_MAP) && lm_map_count(lasmap_session_map(s)) == 0)
		drop_key(self);
}

static void lasmap_automap_dispose(GObject *obj)
{
	LasmapAutomap *self = LASMAP_AUTOMAP(obj);

	if (self->session) {
		g_signal_handler_disconnect(self->session, self->changed_id);
		g_clear_object(&self->session);
	}
	drop_key(self);
	G_OBJECT_CLASS(lasmap_automap_parent_class)->dispose(obj);
}

static void lasmap_automap_class_init(LasmapAutomapClass *klass)
{
	G_OBJECT_CLASS(klass)->dispose = lasmap_automap_dispose;
	signals[SIGNAL_STEP] = g_signal_new("step", G_TYPE_FROM_CLASS(klass), G_SIGNAL_RUN_LAST,
					    0, NULL, NULL, NULL, G_TYPE_NONE, 2,
					    G_TYPE_BOOLEAN, G_TYPE_DOUBLE);
}

static void lasmap_automap_init(LasmapAutomap *self)
{
	self->step_m = LASMAP_AUTOMAP_STEP_M;
	self->min_score = LASMAP_AUTOMAP_MIN_SCORE;
}

void lasmap_automap_set_limits(LasmapAutomap *self, double step_m, double min_score)
{
	if (step_m > 0)
		self->step_m = step_m;
	if (min_score >= 0 && min_score <= 1)
		self->min_score = min_score;
}

LasmapAutomap *lasmap_automap_new(LasmapSession *session)
{
	LasmapAutomap *self = g_object_new(LASMAP_TYPE_AUTOMAP, NULL);

	self->session = g_object_ref(session);
	self->changed_id = g_signal_connect(session, "changed",
					    G_CALLBACK(on_session_changed), self);
	return self;
}

void lasmap_automap_set_active(LasmapAutomap *self, gboolean active)
{
	if (active && !self->active) {
		self->added = self->refused = 0;
		/* Carry on from the session's reference when it is known. */
		drop_key(self);
	}
	self->active = active;
}

gboolean lasmap_automap_get_active(LasmapAutomap *self)
{
	return self->active;
}

guint lasmap_automap_added(LasmapAutomap *self)
{
	return self->added;
}

guint lasmap_automap_refused(LasmapAutomap *self)
{
	return self->refused;
}

static void align_thread(GTask *task, gpointer src, gpointer data, GCancellable *c)
{
	Job *j = data;
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;

	(void)src;
	(void)c;
	j->rc = lm_align(&j->result, j->ref, j->cur, &j->estimate, &o);
	g_task_return_boolean(task, TRUE);
}

static void align_done(GObject *src, GAsyncResult *res, gpointer data)
{
	LasmapAutomap *self = LASMAP_AUTOMAP(src);
	Job *j = g_task_get_task_data(G_TASK(res));
	gboolean added = FALSE;
	lm_pose global;

	(void)data;
	self->busy = FALSE;
	if (!self->active || j->generation != self->generation || !self->session)
		return;
	if (j->rc == 0 && j->result.score >= self->min_score) {
		global = lm_pose_compose(&j->ref_global, &j->result.pose);
		if (lasmap_session_add_scan(self->session, j->cur, &global, &j->odometry, NULL)) {
			set_key(self, j->cur, &global, &j->odometry);
			self->added++;
			added = TRUE;
		}
	} else {
		self->refused++;
	}
	g_signal_emit(self, signals[SIGNAL_STEP], 0, added, j->rc == 0 ? j->result.score : 0.0);
}

/* The first scan: the session's reference if it has one (the robot is
 * taken not to have moved since when its odometry is unknown), else the
 * map's origin. */
static void start_key(LasmapAutomap *self, const lm_scan *scan, const lm_pose *odometry)
{
	const lm_scan *ref = lasmap_session_photoscan(self->session, 0);
	lm_pose g = { 0, 0, 0 }, o;

	if (ref) {
		g = lasmap_session_photoscan_pose(self->session, 0);
		if (!lasmap_session_photoscan_odometry(self->session, 0, &o))
			o = *odometry;
		set_key(self, ref, &g, &o);
		return;
	}
	if (lasmap_session_add_scan(self->session, scan, &g, odometry, NULL)) {
		set_key(self, scan, &g, odometry);
		self->added++;
		g_signal_emit(self, signals[SIGNAL_STEP], 0, TRUE, 1.0);
	}
}

void lasmap_automap_feed(LasmapAutomap *self, const lm_scan *scan, const lm_pose *odometry)
{
	g_autoptr(GTask) task = NULL;
	lm_pose motion;
	Job *j;

	if (!self->active || self->busy || !scan || !odometry || lm_scan_valid_count(scan) == 0)
		return;
	if (!self->key) {
		start_key(self, scan, odometry);
		return;
	}
	motion = lm_pose_between(&self->key_odometry, odometry);
	if (hypot(motion.x, motion.y) < self->step_m &&
	    fabs(LM_RAD2DEG(motion.theta)) < self->step_m * (LASMAP_AUTOMAP_STEP_DEG / LASMAP_AUTOMAP_STEP_M))
		return;
	j = g_new0(Job, 1);
	if (lm_scan_copy(&j->ref, self->key) < 0 || lm_scan_copy(&j->cur, scan) < 0) {
		job_free(j);
		return;
	}
	lm_scan_reset_points(j->cur);
	j->estimate = motion;
	j->odometry = *odometry;
	j->ref_global = self->key_global;
	j->generation = self->generation;
	self->busy = TRUE;
	task = g_task_new(self, NULL, align_done, NULL);
	g_task_set_task_data(task, j, job_free);
	g_task_run_in_thread(task, align_thread);
}
