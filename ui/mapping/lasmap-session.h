/*
 * LasmapSession: the map being built, with no drawing in it. Two
 * photoscans (frozen copies of the live scan: the reference, drawn
 * black, and the one to align, magenta), the global map (an lm_map),
 * the pending alignment, the poses accepted so far (the trajectory) and
 * whether there is something unsaved. The canvas listens to "changed".
 *
 * The reference photoscan is the last scan accepted into the map as soon
 * as the map has one, so that every photoscan after the first pair is
 * aligned to the previous one (the original's chain of photoscans).
 */
#ifndef LASMAP_SESSION_H
#define LASMAP_SESSION_H

#include <glib-object.h>
#include <lasmap/align.h>
#include <lasmap/map.h>
#include <lasmap/scan.h>

G_BEGIN_DECLS

#define LASMAP_TYPE_SESSION (lasmap_session_get_type())
G_DECLARE_FINAL_TYPE(LasmapSession, lasmap_session, LASMAP, SESSION, GObject)

/* What a "changed" signal is about (flags). */
typedef enum {
	LASMAP_SESSION_PHOTOSCANS = 1 << 0, /* photoscans added, moved or removed */
	LASMAP_SESSION_MAP = 1 << 1,        /* scans joined or left the map */
	LASMAP_SESSION_ROBOT = 1 << 2,      /* the last accepted pose moved */
	LASMAP_SESSION_ALIGNMENT = 1 << 3,  /* an alignment was made or dropped */
	LASMAP_SESSION_SAVED = 1 << 4       /* the unsaved state changed */
} LasmapSessionChange;

/* How Save map writes the map. */
typedef enum {
	LASMAP_MAP_FORMAT_STAGE = 0, /* Stage PGM: NAME.eps + NAME.eps.pnm, or a bare .pgm */
	LASMAP_MAP_FORMAT_ROS = 1,   /* ROS PGM + YAML sidecar */
	LASMAP_MAP_FORMAT_LMAP = 2   /* the LasMap map file: resumable */
} LasmapMapFormat;

#define LASMAP_SESSION_ERROR (lasmap_session_error_quark())
GQuark lasmap_session_error_quark(void);

/* Errors: the workflow step that is not possible now, or a liblasmap
 * failure (its code and detail in the message). */
typedef enum {
	LASMAP_SESSION_ERROR_STATE, /* e.g. aligning with one photoscan */
	LASMAP_SESSION_ERROR_LIBRARY
} LasmapSessionError;

LasmapSession *lasmap_session_new(void);

/* ---------------------------------------------------------- photoscans */

/* 0, 1 (the reference) or 2 (the reference and the one to align). */
guint lasmap_session_photoscan_count(LasmapSession *self);
/* Photoscan @i (0 = reference) in its sensor frame; NULL if absent. */
const lm_scan *lasmap_session_photoscan(LasmapSession *self, guint i);
/* Where photoscan @i is drawn in the map frame: the reference at its
 * pose; the second at the reference's pose composed with the alignment
 * when there is one, else with the odometry's motion, else on the
 * reference (the original drew it at the origin, on the first). */
lm_pose lasmap_session_photoscan_pose(LasmapSession *self, guint i);

/* Freeze @live (copied). @odometry: the robot's odometry when it was
 * taken, or NULL if unknown. Fails with two photoscans already. */
gboolean lasmap_session_take_photoscan(LasmapSession *self, const lm_scan *live,
				       const lm_pose *odometry, GError **error);
/* "Delete last": drop the second photoscan (never the reference). */
gboolean lasmap_session_delete_last(LasmapSession *self, GError **error);
/* "Delete map": every photoscan, the map and the trajectory. */
void lasmap_session_clear(LasmapSession *self);

/* The second photoscan's motion from the reference as odometry saw it
 * (in the reference frame); FALSE if either odometry is unknown. */
gboolean lasmap_session_odometry_motion(LasmapSession *self, lm_pose *out);

/* Where the robot is in the map frame when its odometry reads
 * @odometry: the reference's pose composed with the odometry's motion
 * since the reference; FALSE when the reference's odometry is unknown. */
gboolean lasmap_session_map_pose_at(LasmapSession *self, const lm_pose *odometry,
				    lm_pose *out);

/* The robot's odometry when photoscan @i was taken; FALSE if unknown. */
gboolean lasmap_session_photoscan_odometry(LasmapSession *self, guint i, lm_pose *out);

/* ----------------------------------------------------------- alignment */

/* Align the second photoscan to the reference from @estimate (its pose
 * in the reference frame, library convention; NULL = zero). The result
 * stays pending until accepted or rejected; the curves are those of
 * lasmap_session_aligner(). */
gboolean lasmap_session_align(LasmapSession *self, const lm_pose *estimate,
			      lm_align_method method, GError **error);
/* The pending alignment, or NULL. */
const lm_align_result *lasmap_session_alignment(LasmapSession *self);
/* The aligner of the last alignment (its curves), or NULL. */
const lm_aligner *lasmap_session_aligner(LasmapSession *self);
/* Accept: the second photoscan joins the map at its aligned pose (with
 * the reference first when the map is empty) and becomes the reference. */
gboolean lasmap_session_accept(LasmapSession *self, GError **error);
/* Reject: the second photoscan is removed. */
gboolean lasmap_session_reject(LasmapSession *self, GError **error);

/* Automatic mapping: add @scan at @global_pose (map frame) directly; it
 * becomes the reference unless a second photoscan is waiting.
 * @odometry: the robot's odometry then, or NULL. */
gboolean lasmap_session_add_scan(LasmapSession *self, const lm_scan *scan,
				 const lm_pose *global_pose, const lm_pose *odometry,
				 GError **error);

/* ----------------------------------------------------------------- map */

const lm_map *lasmap_session_map(LasmapSession *self);
/* Bumped each time the map is emptied or replaced (Delete map, Open
 * map): indices into it from before no longer name the same scans. */
guint lasmap_session_map_epoch(LasmapSession *self);
/* Move @n map scans, each @index[k] to @pose[k] (map frame): automatic
 * mapping's loop closing. The reference photoscan moves with the last
 * scan when it is that scan. FALSE, and nothing moved, for an index out
 * of range or a pose that is not finite. */
gboolean lasmap_session_move_scans(LasmapSession *self, const guint *index, const lm_pose *pose,
				   guint n, GError **error);
/* The accepted poses, oldest first (the map's scan poses). */
const lm_pose *lasmap_session_trajectory(LasmapSession *self, gsize *n);
/* The robot's last accepted pose; FALSE while the map is empty. */
gboolean lasmap_session_robot_pose(LasmapSession *self, lm_pose *out);
gboolean lasmap_session_unsaved(LasmapSession *self);

/* Save the map. Stage: @path ending in ".eps" writes the original's
 * pair PATH and PATH.pnm; any other name writes only the PGM. ROS: the
 * PGM and its YAML (PATH with .yaml). LMAP: lm_map_save(). */
gboolean lasmap_session_save(LasmapSession *self, const char *path,
			     LasmapMapFormat format, GError **error);
/* Open a .lmap file: the map replaces this one (which is left as it was
 * on failure) and its last scan becomes the reference photoscan. */
gboolean lasmap_session_open(LasmapSession *self, const char *path, GError **error);

/* The format a file name asks for: ".lmap" LMAP, ".yaml" ROS, else Stage. */
LasmapMapFormat lasmap_map_format_for_path(const char *path);

/* Set a GError from a liblasmap status: "@what: <detail or strerror>". */
void lasmap_set_lm_error(GError **error, int code, const char *what);

G_END_DECLS

#endif
