/* LasmapSession: photoscans, alignment, map and trajectory (no drawing). */
#include "config.h"

#include <math.h>
#include <string.h>

#include <glib/gi18n.h>
#include <lasmap/errors.h>
#include <lasmap/export.h>
#include <lasmap/pose.h>

#include "lasmap-session.h"

typedef struct {
	lm_scan *scan;     /* sensor frame */
	lm_pose odometry;  /* NaN x when unknown */
} Photoscan;

struct _LasmapSession {
	GObject parent_instance;
	Photoscan shot[2];
	guint shots;
	lm_pose ref_pose;          /* the reference's pose in the map frame */
	guint epoch;               /* bumped when the map is emptied or replaced */
	lm_map *map;
	GArray *trajectory;        /* lm_pose */
	lm_aligner *aligner;       /* of the last alignment */
	lm_align_method aligner_method;
	gboolean aligned;          /* result is pending */
	lm_align_result result;
	gboolean unsaved;
};

G_DEFINE_TYPE(LasmapSession, lasmap_session, G_TYPE_OBJECT)
G_DEFINE_QUARK(lasmap-session-error-quark, lasmap_session_error)

enum { SIGNAL_CHANGED, N_SIGNALS };
static guint signals[N_SIGNALS];

static void emit(LasmapSession *self, guint what)
{
	g_signal_emit(self, signals[SIGNAL_CHANGED], 0, what);
}

void lasmap_set_lm_error(GError **error, int code, const char *what)
{
	const char *detail = lm_error_detail();

	g_set_error(error, LASMAP_SESSION_ERROR, LASMAP_SESSION_ERROR_LIBRARY,
		    "%s: %s", what, *detail ? detail : lm_strerror(code));
}

static gboolean state_error(GError **error, const char *msg)
{
	g_set_error_literal(error, LASMAP_SESSION_ERROR, LASMAP_SESSION_ERROR_STATE, msg);
	return FALSE;
}

static void photoscan_clear(Photoscan *p)
{
	lm_scan_free(p->scan);
	p->scan = NULL;
	p->odometry.x = NAN;
}

static void drop_alignment(LasmapSession *self)
{
	self->aligned = FALSE;
}

static void lasmap_session_finalize(GObject *obj)
{
	LasmapSession *self = LASMAP_SESSION(obj);

	photoscan_clear(&self->shot[0]);
	photoscan_clear(&self->shot[1]);
	lm_map_free(self->map);
	lm_aligner_free(self->aligner);
	g_array_unref(self->trajectory);
	G_OBJECT_CLASS(lasmap_session_parent_class)->finalize(obj);
}

static void lasmap_session_class_init(LasmapSessionClass *klass)
{
	G_OBJECT_CLASS(klass)->finalize = lasmap_session_finalize;
	/* changed(what): LasmapSessionChange flags. */
	signals[SIGNAL_CHANGED] = g_signal_new("changed", G_TYPE_FROM_CLASS(klass),
					       G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
					       G_TYPE_NONE, 1, G_TYPE_UINT);
}

static void lasmap_session_init(LasmapSession *self)
{
	self->shot[0].odometry.x = NAN;
	self->shot[1].odometry.x = NAN;
	self->trajectory = g_array_new(FALSE, FALSE, sizeof(lm_pose));
	if (lm_map_new(&self->map) < 0)
		g_error("out of memory");
}

LasmapSession *lasmap_session_new(void)
{
	return g_object_new(LASMAP_TYPE_SESSION, NULL);
}

/* ---------------------------------------------------------- photoscans */

guint lasmap_session_photoscan_count(LasmapSession *self)
{
	return self->shots;
}

const lm_scan *lasmap_session_photoscan(LasmapSession *self, guint i)
{
	return i < self->shots ? self->shot[i].scan : NULL;
}

gboolean lasmap_session_map_pose_at(LasmapSession *self, const lm_pose *odometry,
				    lm_pose *out)
{
	lm_pose motion;

	if (self->shots == 0 || isnan(self->shot[0].odometry.x))
		return FALSE;
	motion = lm_pose_between(&self->shot[0].odometry, odometry);
	*out = lm_pose_compose(&self->ref_pose, &motion);
	return TRUE;
}

gboolean lasmap_session_photoscan_odometry(LasmapSession *self, guint i, lm_pose *out)
{
	if (i >= self->shots || isnan(self->shot[i].odometry.x))
		return FALSE;
	*out = self->shot[i].odometry;
	return TRUE;
}

gboolean lasmap_session_odometry_motion(LasmapSession *self, lm_pose *out)
{
	if (self->shots < 2 || isnan(self->shot[0].odometry.x) ||
	    isnan(self->shot[1].odometry.x))
		return FALSE;
	*out = lm_pose_between(&self->shot[0].odometry, &self->shot[1].odometry);
	return TRUE;
}

lm_pose lasmap_session_photoscan_pose(LasmapSession *self, guint i)
{
	lm_pose motion;

	if (i == 0 || self->shots < 2)
		return self->ref_pose;
	if (self->aligned)
		return lm_pose_compose(&self->ref_pose, &self->result.pose);
	if (lasmap_session_odometry_motion(self, &motion))
		return lm_pose_compose(&self->ref_pose, &motion);
	return self->ref_pose;
}

gboolean lasmap_session_take_photoscan(LasmapSession *self, const lm_scan *live,
				       const lm_pose *odometry, GError **error)
{
	Photoscan *p;
	int rc;

	if (self->shots == 2)
		return state_error(error, _("There are two photoscans already: align them or delete the last one."));
	if (lm_scan_valid_count(live) == 0)
		return state_error(error, _("The laser sees nothing: no photoscan taken."));
	p = &self->shot[self->shots];
	if ((rc = lm_scan_copy(&p->scan, live)) < 0) {
		lasmap_set_lm_error(error, rc, _("Cannot copy the scan"));
		return FALSE;
	}
	lm_scan_reset_points(p->scan);
	p->odometry = odometry ? *odometry : (lm_pose){ NAN, NAN, NAN };
	self->shots++;
	emit(self, LASMAP_SESSION_PHOTOSCANS);
	return TRUE;
}

gboolean lasmap_session_delete_last(LasmapSession *self, GError **error)
{
	if (self->shots < 2)
		return state_error(error, _("There is no second photoscan to delete."));
	photoscan_clear(&self->shot[1]);
	self->shots = 1;
	drop_alignment(self);
	emit(self, LASMAP_SESSION_PHOTOSCANS | LASMAP_SESSION_ALIGNMENT);
	return TRUE;
}

void lasmap_session_clear(LasmapSession *self)
{
	gboolean had = lm_map_count(self->map) > 0;

	photoscan_clear(&self->shot[0]);
	photoscan_clear(&self->shot[1]);
	self->shots = 0;
	self->ref_pose = (lm_pose){ 0, 0, 0 };
	drop_alignment(self);
	lm_map_clear(self->map);
	g_array_set_size(self->trajectory, 0);
	self->epoch++;
	/* Nothing is left to lose. */
	self->unsaved = FALSE;
	emit(self, LASMAP_SESSION_PHOTOSCANS | LASMAP_SESSION_ALIGNMENT |
		   LASMAP_SESSION_ROBOT | LASMAP_SESSION_SAVED |
		   (had ? LASMAP_SESSION_MAP : 0));
}

/* ----------------------------------------------------------- alignment */

gboolean lasmap_session_align(LasmapSession *self, const lm_pose *estimate,
			      lm_align_method method, GError **error)
{
	lm_align_result r;
	int rc;

	if (self->shots < 2)
		return state_error(error, _("Aligning needs two photoscans."));
	if (!self->aligner || self->aligner_method != method) {
		lm_align_options o = LM_ALIGN_OPTIONS_INIT;

		lm_aligner_free(self->aligner);
		self->aligner = NULL;
		o.method = method;
		if ((rc = lm_aligner_new(&self->aligner, &o)) < 0) {
			lasmap_set_lm_error(error, rc, _("Cannot align"));
			return FALSE;
		}
		self->aligner_method = method;
	}
	rc = lm_aligner_run(self->aligner, &r, self->shot[0].scan, self->shot[1].scan,
			    estimate);
	if (rc < 0) {
		lasmap_set_lm_error(error, rc, _("The photoscans could not be aligned"));
		return FALSE;
	}
	self->result = r;
	self->aligned = TRUE;
	emit(self, LASMAP_SESSION_PHOTOSCANS | LASMAP_SESSION_ALIGNMENT);
	return TRUE;
}

const lm_align_result *lasmap_session_alignment(LasmapSession *self)
{
	return self->aligned ? &self->result : NULL;
}

const lm_aligner *lasmap_session_aligner(LasmapSession *self)
{
	return self->aligned ? self->aligner : NULL;
}

/* Append a scan to the map and the trajectory. */
static gboolean map_append(LasmapSession *self, const lm_scan *s, const lm_pose *pose,
			   GError **error)
{
	int rc = lm_map_add(self->map, s, pose);

	if (rc < 0) {
		lasmap_set_lm_error(error, rc, _("Cannot add the scan to the map"));
		return FALSE;
	}
	g_array_append_val(self->trajectory, *pose);
	return TRUE;
}

gboolean lasmap_session_accept(LasmapSession *self, GError **error)
{
	lm_pose global;

	if (!self->aligned)
		return state_error(error, _("There is no alignment to accept."));
	global = lm_pose_compose(&self->ref_pose, &self->result.pose);
	if (lm_map_count(self->map) == 0 &&
	    !map_append(self, self->shot[0].scan, &self->ref_pose, error))
		return FALSE;
	if (!map_append(self, self->shot[1].scan, &global, error))
		return FALSE;
	/* The accepted scan is the next reference. */
	photoscan_clear(&self->shot[0]);
	self->shot[0] = self->shot[1];
	self->shot[1].scan = NULL;
	self->shot[1].odometry.x = NAN;
	self->shots = 1;
	self->ref_pose = global;
	drop_alignment(self);
	self->unsaved = TRUE;
	emit(self, LASMAP_SESSION_PHOTOSCANS | LASMAP_SESSION_ALIGNMENT |
		   LASMAP_SESSION_MAP | LASMAP_SESSION_ROBOT | LASMAP_SESSION_SAVED);
	return TRUE;
}

gboolean lasmap_session_reject(LasmapSession *self, GError **error)
{
	if (!self->aligned)
		return state_error(error, _("There is no alignment to reject."));
	return lasmap_session_delete_last(self, error);
}

gboolean lasmap_session_add_scan(LasmapSession *self, const lm_scan *scan,
				 const lm_pose *global_pose, const lm_pose *odometry,
				 GError **error)
{
	guint what = LASMAP_SESSION_MAP | LASMAP_SESSION_ROBOT | LASMAP_SESSION_SAVED;

	if (!map_append(self, scan, global_pose, error))
		return FALSE;
	if (self->shots < 2) {
		lm_scan *copy;

		if (lm_scan_copy(&copy, scan) == 0) {
			lm_scan_reset_points(copy);
			photoscan_clear(&self->shot[0]);
			self->shot[0].scan = copy;
			self->shot[0].odometry = odometry ? *odometry
							  : (lm_pose){ NAN, NAN, NAN };
			self->shots = 1;
			self->ref_pose = *global_pose;
			what |= LASMAP_SESSION_PHOTOSCANS;
		}
	}
	self->unsaved = TRUE;
	emit(self, what);
	return TRUE;
}

/* ----------------------------------------------------------------- map */

const lm_map *lasmap_session_map(LasmapSession *self)
{
	return self->map;
}

guint lasmap_session_map_epoch(LasmapSession *self)
{
	return self->epoch;
}

gboolean lasmap_session_move_scans(LasmapSession *self, const guint *index, const lm_pose *pose,
				   guint n, GError **error)
{
	guint k, last = (guint)lm_map_count(self->map);
	lm_pose last_pose = last ? lm_map_pose(self->map, last - 1) : self->ref_pose;
	/* The reference is the last scan accepted: it moves with it. */
	gboolean ref_is_last = last > 0 && self->shots > 0 &&
			       memcmp(&last_pose, &self->ref_pose, sizeof(last_pose)) == 0;

	for (k = 0; k < n; k++)
		if (index[k] >= last || !isfinite(pose[k].x) || !isfinite(pose[k].y) ||
		    !isfinite(pose[k].theta))
			return state_error(error, _("There is no such scan in the map to move."));
	for (k = 0; k < n; k++) {
		(void)lm_map_set_pose(self->map, index[k], &pose[k]);
		g_array_index(self->trajectory, lm_pose, index[k]) = pose[k];
		if (ref_is_last && index[k] == last - 1)
			self->ref_pose = pose[k];
	}
	if (n == 0)
		return TRUE;
	self->unsaved = TRUE;
	emit(self, LASMAP_SESSION_MAP | LASMAP_SESSION_ROBOT | LASMAP_SESSION_SAVED |
			   (ref_is_last ? LASMAP_SESSION_PHOTOSCANS : 0));
	return TRUE;
}

const lm_pose *lasmap_session_trajectory(LasmapSession *self, gsize *n)
{
	*n = self->trajectory->len;
	return (const lm_pose *)(void *)self->trajectory->data;
}

gboolean lasmap_session_robot_pose(LasmapSession *self, lm_pose *out)
{
	if (self->trajectory->len == 0)
		return FALSE;
	*out = g_array_index(self->trajectory, lm_pose, self->trajectory->len - 1);
	return TRUE;
}

gboolean lasmap_session_unsaved(LasmapSession *self)
{
	return self->unsaved;
}

LasmapMapFormat lasmap_map_format_for_path(const char *path)
{
	if (g_str_has_suffix(path, ".lmap") || g_str_has_suffix(path, ".lmap.gz"))
		return LASMAP_MAP_FORMAT_LMAP;
	if (g_str_has_suffix(path, ".yaml"))
		return LASMAP_MAP_FORMAT_ROS;
	return LASMAP_MAP_FORMAT_STAGE;
}

static int export_map(const lm_map *map, const char *path, LasmapMapFormat format)
{
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	g_autofree char *pgm = NULL, *yaml = NULL;

	if (format == LASMAP_MAP_FORMAT_STAGE) {
		o.convention = LM_MAP_CONVENTION_STAGE;
		if (g_str_has_suffix(path, ".eps")) {
			/* The original's mapa.eps + mapa.eps.pnm. */
			o.eps_path = path;
			pgm = g_strconcat(path, ".pnm", NULL);
		} else {
			pgm = g_strdup(path);
		}
	} else {
		o.convention = LM_MAP_CONVENTION_ROS;
		if (g_str_has_suffix(path, ".yaml")) {
			g_autofree char *stem = g_strndup(path, strlen(path) - 5);

			yaml = g_strdup(path);
			pgm = g_strconcat(stem, ".pgm", NULL);
		} else {
			pgm = g_strdup(path);
		}
		o.yaml_path = yaml;
	}
	o.pgm_path = pgm;
	return lm_map_export(NULL, map, &o);
}

gboolean lasmap_session_save(LasmapSession *self, const char *path,
			     LasmapMapFormat format, GError **error)
{
	int rc;

	if (lm_map_count(self->map) == 0)
		return state_error(error, _("The map is empty: accept an alignment first."));
	if (format == LASMAP_MAP_FORMAT_LMAP)
		rc = lm_map_save(self->map, path);
	else
		rc = export_map(self->map, path, format);
	if (rc < 0) {
		g_autofree char *what = g_strdup_printf(_("Cannot save the map as %s"), path);

		lasmap_set_lm_error(error, rc, what);
		return FALSE;
	}
	self->unsaved = FALSE;
	emit(self, LASMAP_SESSION_SAVED);
	return TRUE;
}

gboolean lasmap_session_open(LasmapSession *self, const char *path, GError **error)
{
	lm_map *m;
	lm_scan *last;
	size_t i, n;
	int rc;

	if ((rc = lm_map_load(&m, path)) < 0) {
		g_autofree char *what = g_strdup_printf(_("Cannot open the map %s"), path);

		lasmap_set_lm_error(error, rc, what);
		return FALSE;
	}
	n = lm_map_count(m);
	last = NULL;
	if (n > 0 && (rc = lm_scan_copy(&last, lm_map_scan(m, n - 1))) < 0) {
		lm_map_free(m);
		lasmap_set_lm_error(error, rc, _("Cannot open the map"));
		return FALSE;
	}
	photoscan_clear(&self->shot[0]);
	photoscan_clear(&self->shot[1]);
	drop_alignment(self);
	lm_map_free(self->map);
	self->map = m;
	self->epoch++;
	g_array_set_size(self->trajectory, 0);
	for (i = 0; i < n; i++) {
		lm_pose p = lm_map_pose(m, i);

		g_array_append_val(self->trajectory, p);
	}
	self->shots = last ? 1 : 0;
	self->shot[0].scan = last;
	self->ref_pose = n ? lm_map_pose(m, n - 1) : (lm_pose){ 0, 0, 0 };
	self->unsaved = FALSE;
	emit(self, LASMAP_SESSION_PHOTOSCANS | LASMAP_SESSION_ALIGNMENT |
		   LASMAP_SESSION_MAP | LASMAP_SESSION_ROBOT | LASMAP_SESSION_SAVED);
	return TRUE;
}
