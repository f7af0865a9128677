/*
 * LasmapAutomap: automatic mapping (the original's future work). While
 * it is active, the live scans go to liblasmap's incremental mapper
 * (lasmap/mapper.h), one each time the robot's odometry moved 0.1 m or
 * 5°, on a worker thread: each is aligned to the one before, and places
 * seen before close loops. Each time the robot moved a step (0.5 m or
 * 20°) the scan joins the session's map at the mapper's pose, if its
 * alignment was accepted; when loop closing corrects the trajectory, the
 * scans it added move with it (also when it is stopped: the pending
 * loop closings are applied then). Photoscans and manual alignment go
 * on as usual beside it; Delete map or Open map start it afresh.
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
/* Scans added and refused (alignment rejected) since it was activated,
 * and the loop edges the mapper keeps. */
guint lasmap_automap_added(LasmapAutomap *self);
guint lasmap_automap_refused(LasmapAutomap *self);
guint lasmap_automap_loops(LasmapAutomap *self);
/* Whether a scan (or the closing after Stop) is being mapped: the next
 * live scan is skipped until it is done. */
gboolean lasmap_automap_busy(LasmapAutomap *self);

/* Signals: "step" (gboolean added) after each step's scan was mapped. */

G_END_DECLS

#endif
