/*
 * LasmapAutomap: automatic mapping (the original's future work). While
 * it is active, each live scan taken after the robot has moved far
 * enough by its odometry is aligned, on a worker thread, to the last
 * scan added, from the odometry's motion; when the alignment's score is
 * good it joins the session's map at the pose found. Photoscans and
 * manual alignment go on as usual beside it.
 *
 * Until the library's incremental mapper (lasmap/mapper.h) lands this is
 * the align-and-accept path of the photoscans, run by itself.
 */
#ifndef LASMAP_AUTOMAP_H
#define LASMAP_AUTOMAP_H

#include "lasmap-session.h"

G_BEGIN_DECLS

#define LASMAP_TYPE_AUTOMAP (lasmap_automap_get_type())
G_DECLARE_FINAL_TYPE(LasmapAutomap, lasmap_automap, LASMAP, AUTOMAP, GObject)

/* Motion that triggers a new scan, and the least score accepted. */
#define LASMAP_AUTOMAP_STEP_M 0.5
#define LASMAP_AUTOMAP_STEP_DEG 20.0
#define LASMAP_AUTOMAP_MIN_SCORE 0.5

LasmapAutomap *lasmap_automap_new(LasmapSession *session);
/* Change the step (m; degrees are 40 times it: 20° for 0.5 m) and the
 * least score accepted (0..1). */
void lasmap_automap_set_limits(LasmapAutomap *self, double step_m, double min_score);
void lasmap_automap_set_active(LasmapAutomap *self, gboolean active);
gboolean lasmap_automap_get_active(LasmapAutomap *self);
/* A live scan (sensor frame) and the odometry it was taken at. */
void lasmap_automap_feed(LasmapAutomap *self, const lm_scan *scan, const lm_pose *odometry);
/* Scans added and refused (low score) since it was activated. */
guint lasmap_automap_added(LasmapAutomap *self);
guint lasmap_automap_refused(LasmapAutomap *self);

/* Signals: "step" (gboolean added, double score) after each alignment. */

G_END_DECLS

#endif
