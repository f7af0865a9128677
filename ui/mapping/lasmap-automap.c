/* LasmapAutomap: live scans mapped by the library's incremental mapper,
 * keyframes into the session's map, moved when loops close. */
#include "config.h"

#include <math.h>

#include <gio/gio.h>

#include <lasmap/errors.h>
#include <lasmap/mapper.h>
#include <lasmap/pose.h>

#include "lasmap-automap.h"

/* A scan the mapper is given once the robot moved this far from the
 * last one (m, deg): a robot standing still adds nothing, and steps this
 * short keep the chain's alignments easy. */
#define FEED_M 0.1
#define FEED_DEG 5.0

/* The mapper, shared by the automap and the job running on it: whoever
 * lets go last frees it (a job may outlive Delete map). */
typedef struct {
	gint refs;
	lm_mapper *m;
	gboolean moved; /* loop closing moved the trajectory (progress callback) */
} Mapping;

/* A keyframe: the mapper's scan and where it went in the session's map. */
typedef struct {
	guint scan;
	guint map_index;
} Key;

struct _LasmapAutomap {
	GObject parent_instance;
	LasmapSession *session;
	gulong changed_id;
	gboolean active;
	gboolean busy;          /* a scan is being mapped */
	gboolean finish_due;    /* stopped while busy: finish after it */
	guint generation;       /* bumped when the mapping is dropped */
	Mapping *mapping;       /* NULL until the first scan */
	guint epoch;            /* the session map's, when the mapping started */
	lm_pose origin;         /* the mapper's first scan in the map frame */
	lm_pose fed_odometry;   /* the odometry of the last scan mapped */
	lm_pose key_odometry;   /* ... and of the last keyframe */
	GArray *keys;           /* Key */
	guint added, refused, loops;
	double step_m, min_score;
};

G_DEFINE_TYPE(LasmapAutomap, lasmap_automap, G_TYPE_OBJECT)

enum { SIGNAL_STEP, N_SIGNALS };
static guint signals[N_SIGNALS];

static void on_mapper_progress(lm_mapper_stage stage, const lm_mapper_stats *st, void *payload)
{
	Mapping *mp = payload;

	(void)st;
	if (stage == LM_MAPPER_STAGE_LOOPS)
		mp->moved = TRUE;
}

static Mapping *mapping_new(double min_score)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	Mapping *mp = g_new0(Mapping, 1);

	mp->refs = 1;
	o.min_score = min_score;
	o.progress = on_mapper_progress;
	o.payload = mp;
	if (lm_mapper_new(&mp->m, &o) < 0) {
		g_free(mp);
		return NULL;
	}
	return mp;
}

static Mapping *mapping_ref(Mapping *mp)
{
	g_atomic_int_inc(&mp->refs);
	return mp;
}

static void mapping_unref(Mapping *mp)
{
	if (mp && g_atomic_int_dec_and_test(&mp->refs)) {
		lm_mapper_free(mp->m);
		g_free(mp);
	}
}

/* One scan for the mapper, on a worker thread: the mapper is the job's
 * alone while it runs (busy). */
typedef struct {
	Mapping *mapping;
	lm_scan *ref;         /* the session's reference, first of a mapping, or NULL */
	lm_pose ref_odometry;
	lm_scan *scan;
	lm_pose odometry;
	gboolean key;         /* a keyframe if it aligns */
	gboolean finish;      /* no scan: apply the loop closings still pending */
	guint generation;
	/* Out: */
	int rc;
	gboolean aligned, moved;
	guint index;          /* the scan's in the mapper */
	lm_pose pose;         /* its pose in the mapper's frame */
} Job;

static void job_free(gpointer p)
{
	Job *j = p;

	lm_scan_free(j->ref);
	lm_scan_free(j->scan);
	mapping_unref(j->mapping);
	g_free(j);
}

static void drop_mapping(LasmapAutomap *self)
{
	mapping_unref(self->mapping);
	self->mapping = NULL;
	g_array_set_size(self->keys, 0);
	self->finish_due = FALSE;
	self->generation++;
}

static void on_session_changed(LasmapSession *s, guint what, gpointer data)
{
	LasmapAutomap *self = data;

	/* Delete map or Open map: start again from the next scan. */
	if ((what & LASMAP_SESSION_MAP) && self->mapping &&
	    lasmap_session_map_epoch(s) != self->epoch)
		drop_mapping(self);
}

static void lasmap_automap_dispose(GObject *obj)
{
	LasmapAutomap *self = LASMAP_AUTOMAP(obj);

	if (self->session) {
		g_signal_handler_disconnect(self->session, self->changed_id);
		g_clear_object(&self->session);
	}
	if (self->keys)
		drop_mapping(self);
	G_OBJECT_CLASS(lasmap_automap_parent_class)->dispose(obj);
}

static void lasmap_automap_finalize(GObject *obj)
{
	g_array_unref(LASMAP_AUTOMAP(obj)->keys);
	G_OBJECT_CLASS(lasmap_automap_parent_class)->finalize(obj);
}

static void lasmap_automap_class_init(LasmapAutomapClass *klass)
{
	G_OBJECT_CLASS(klass)->dispose = lasmap_automap_dispose;
	G_OBJECT_CLASS(klass)->finalize = lasmap_automap_finalize;
	signals[SIGNAL_STEP] = g_signal_new("step", G_TYPE_FROM_CLASS(klass), G_SIGNAL_RUN_LAST,
					    0, NULL, NULL, NULL, G_TYPE_NONE, 1, G_TYPE_BOOLEAN);
}

static void lasmap_automap_init(LasmapAutomap *self)
{
	self->step_m = LASMAP_AUTOMAP_STEP_M;
	self->min_score = LASMAP_AUTOMAP_MIN_SCORE;
	self->keys = g_array_new(FALSE, FALSE, sizeof(Key));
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

static void start_finish(LasmapAutomap *self);

void lasmap_automap_set_active(LasmapAutomap *self, gboolean active)
{
	if (active && !self->active) {
		self->added = self->refused = self->loops = 0;
		/* Carry on from the session's reference when it is known. */
		drop_mapping(self);
	}
	if (!active && self->active && self->mapping) {
		if (self->busy)
			self->finish_due = TRUE;
		else
			start_finish(self);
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

guint lasmap_automap_loops(LasmapAutomap *self)
{
	return self->loops;
}

gboolean lasmap_automap_busy(LasmapAutomap *self)
{
	return self->busy;
}

static void map_thread(GTask *task, gpointer src, gpointer data, GCancellable *c)
{
	Job *j = data;
	lm_mapper *m = j->mapping->m;
	lm_mapper_stats before, after;

	(void)src;
	(void)c;
	j->rc = 0;
	if (j->finish) {
		j->rc = lm_mapper_finish(m);
		j->moved = TRUE;
		g_task_return_boolean(task, TRUE);
		return;
	}
	if (j->ref)
		j->rc = lm_mapper_add(m, j->ref, &j->ref_odometry);
	lm_mapper_get_stats(&before, m);
	if (j->rc == 0)
		j->rc = lm_mapper_add(m, j->scan, &j->odometry);
	lm_mapper_get_stats(&after, m);
	/* The first scan is the frame's origin: aligned by definition. */
	j->aligned = j->rc == 0 && (after.scans == 1 || after.aligned > before.aligned);
	j->moved = j->mapping->moved;
	j->mapping->moved = FALSE;
	if (j->rc == 0) {
		j->index = (guint)(after.scans - 1);
		(void)lm_mapper_pose(&j->pose, m, j->index);
	}
	g_task_return_boolean(task, TRUE);
}

/* The keyframes to where the mapper now puts them. */
static void move_keys(LasmapAutomap *self)
{
	lm_mapper *m = self->mapping->m;
	g_autofree guint *index = g_new(guint, self->keys->len + 1);
	g_autofree lm_pose *pose = g_new(lm_pose, self->keys->len + 1);
	guint k, n = 0;

	for (k = 0; k < self->keys->len; k++) {
		Key *key = &g_array_index(self->keys, Key, k);
		lm_pose p;

		if (lm_mapper_pose(&p, m, key->scan) < 0)
			continue;
		index[n] = key->map_index;
		pose[n++] = lm_pose_compose(&self->origin, &p);
	}
	/* Only our own scans are named, and the map only grows until its
	 * epoch changes: the indices hold. */
	(void)lasmap_session_move_scans(self->session, index, pose, n, NULL);
}

/* After loop closing moved the trajectory. */
static void move_loops(LasmapAutomap *self)
{
	lm_mapper_stats st;

	lm_mapper_get_stats(&st, self->mapping->m);
	self->loops = (guint)st.loops;
	move_keys(self);
}

static void run_job(LasmapAutomap *self, Job *j);

/* Stopped: the loop closings still pending applied, on the worker. */
static void start_finish(LasmapAutomap *self)
{
	Job *j = g_new0(Job, 1);

	j->finish = TRUE;
	run_job(self, j);
}

/* What a scan's job found, taken in. */
static void job_done(LasmapAutomap *self, Job *j)
{
	gboolean added = FALSE;

	if (j->generation != self->generation || !self->session)
		return;
	if (j->finish) {
		if (j->rc == 0)
			move_loops(self);
		return;
	}
	if (j->rc < 0) {
		/* No memory, or a scan the mapper refuses: this mapping is
		 * over; the next scan starts another. */
		drop_mapping(self);
		return;
	}
	self->fed_odometry = j->odometry;
	if (j->moved)
		move_loops(self);
	if (!j->key || !self->active)
		return;
	if (j->aligned) {
		lm_pose global = lm_pose_compose(&self->origin, &j->pose);
		Key key = { j->index, (guint)lm_map_count(lasmap_session_map(self->session)) };

		if (lasmap_session_add_scan(self->session, j->scan, &global, &j->odometry, NULL)) {
			g_array_append_val(self->keys, key);
			self->key_odometry = j->odometry;
			self->added++;
			added = TRUE;
		}
	} else {
		self->refused++;
	}
	g_signal_emit(self, signals[SIGNAL_STEP], 0, added);
}

static void map_done(GObject *src, GAsyncResult *res, gpointer data)
{
	LasmapAutomap *self = LASMAP_AUTOMAP(src);

	(void)data;
	self->busy = FALSE;
	job_done(self, g_task_get_task_data(G_TASK(res)));
	/* Stopped while that scan was mapped. */
	if (self->finish_due && self->mapping) {
		self->finish_due = FALSE;
		start_finish(self);
	}
}

static gboolean moved_from(const lm_pose *from, const lm_pose *to, double m, double deg)
{
	lm_pose d = lm_pose_between(from, to);

	return hypot(d.x, d.y) >= m || fabs(LM_RAD2DEG(d.theta)) >= deg;
}

/* Whether the odometry moved a step (a keyframe) from @from to @to. */
static gboolean stepped(const LasmapAutomap *self, const lm_pose *from, const lm_pose *to)
{
	return moved_from(from, to, self->step_m,
			  self->step_m * (LASMAP_AUTOMAP_STEP_DEG / LASMAP_AUTOMAP_STEP_M));
}

/* A new mapping: from the session's reference if it has one (the robot
 * is taken not to have moved since when its odometry is unknown), else
 * from this scan, which joins the map at its origin. The job's scan is
 * then the reference's next, or the first. */
static gboolean start_mapping(LasmapAutomap *self, Job *j)
{
	const lm_scan *ref = lasmap_session_photoscan(self->session, 0);

	if (!(self->mapping = mapping_new(self->min_score)))
		return FALSE;
	self->epoch = lasmap_session_map_epoch(self->session);
	self->origin = (lm_pose){ 0, 0, 0 };
	j->key = TRUE;
	if (ref) {
		self->origin = lasmap_session_photoscan_pose(self->session, 0);
		if (!lasmap_session_photoscan_odometry(self->session, 0, &j->ref_odometry))
			j->ref_odometry = j->odometry;
		if (lm_scan_copy(&j->ref, ref) < 0)
			return FALSE;
		lm_scan_reset_points(j->ref);
		j->key = stepped(self, &j->ref_odometry, &j->odometry);
		self->key_odometry = j->ref_odometry;
	}
	return TRUE;
}

void lasmap_automap_feed(LasmapAutomap *self, const lm_scan *scan, const lm_pose *odometry)
{
	Job *j;

	if (!self->active || self->busy || !scan || !odometry || lm_scan_valid_count(scan) == 0 ||
	    !isfinite(odometry->x) || !isfinite(odometry->y) || !isfinite(odometry->theta))
		return;
	if (self->mapping && !moved_from(&self->fed_odometry, odometry, FEED_M, FEED_DEG))
		return;
	j = g_new0(Job, 1);
	j->odometry = *odometry;
	if (lm_scan_copy(&j->scan, scan) < 0) {
		job_free(j);
		return;
	}
	lm_scan_reset_points(j->scan);
	if (!self->mapping) {
		if (!start_mapping(self, j)) {
			job_free(j);
			drop_mapping(self);
			return;
		}
	} else {
		j->key = stepped(self, &self->key_odometry, odometry);
	}
	run_job(self, j);
}

/* j on the worker thread, with the mapping it is for. */
static void run_job(LasmapAutomap *self, Job *j)
{
	g_autoptr(GTask) task = NULL;

	j->mapping = mapping_ref(self->mapping);
	j->generation = self->generation;
	self->busy = TRUE;
	task = g_task_new(self, NULL, map_done, NULL);
	g_task_set_task_data(task, j, job_free);
	g_task_run_in_thread(task, map_thread);
}
