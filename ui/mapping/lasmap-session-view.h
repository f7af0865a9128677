/*
 * LasmapSessionView: keeps the canvas showing a LasmapSession: the first
 * photoscan black, the second magenta where the alignment (or the
 * odometry) puts it, the global map blue (only new scans drawn as they
 * join), the trajectory and the robot symbol at the last accepted pose.
 * It only draws; the session is the model.
 */
#ifndef LASMAP_SESSION_VIEW_H
#define LASMAP_SESSION_VIEW_H

#include "lasmap-canvas.h"
#include "lasmap-session.h"

G_BEGIN_DECLS

#define LASMAP_TYPE_SESSION_VIEW (lasmap_session_view_get_type())
G_DECLARE_FINAL_TYPE(LasmapSessionView, lasmap_session_view, LASMAP, SESSION_VIEW, GObject)

LasmapSessionView *lasmap_session_view_new(LasmapSession *session, LasmapCanvas *canvas);

/* Layer ids, for tests and the other components. */
#define LASMAP_LAYER_MAP "map"
#define LASMAP_LAYER_PHOTOSCAN_1 "photoscan-1"
#define LASMAP_LAYER_PHOTOSCAN_2 "photoscan-2"

G_END_DECLS

#endif
