/* LasmapCanvas: the drawing area of the main window (annex 3 §4.4).
 *
 * A GooCanvas with a white background, the axes through the origin, the
 * grid (1/2/5/10 m), 1 pixel = 1 cm at zoom 100 %, zoom with the wheel
 * (around the pointer) and pan by dragging with any button. Its items only
 * draw: the data stay in liblasmap objects, and every call below copies
 * the coordinates it needs. Each call changes the geometry of an existing
 * item in place, so GooCanvas redraws only what changed; nothing here
 * clears the canvas.
 *
 * Frames. Every pose and point passed in is in liblasmap's map frame
 * (REP-103: metres, x forward, y left, radians counter-clockwise). The
 * canvas shows it as the original program did: x (forward) points up the
 * screen and y to the left, so a robot at pose (0, 0, 0) looks up and its
 * 180° scan opens upwards. The pointer position ("pointer-moved") is
 * reported in the same map frame, in metres. lasmap_canvas_map_to_units()
 * gives the canvas units (cm, GooCanvas y down) of a map point.
 *
 * The API, for the window and the workflow components:
 *
 *   Live scan (drawn in LASMAP_COLOUR_LIVE_SCAN, above every layer):
 *     lasmap_canvas_set_live_scan(c, scan, pose)   scan NULL: none
 *     property "live-scan-visible" (the Laser ▸ Show live scan action)
 *
 *   Point layers, by a string id of the caller's ("photoscan-1",
 *   "photoscan-2", "map", "scan-17"...), drawn in the order first added,
 *   each in one colour (0xRRGGBBAA, LASMAP_COLOUR_*):
 *     lasmap_canvas_set_layer_scan(c, id, scan, pose, rgba)   add or replace
 *     lasmap_canvas_append_layer_scan(c, id, scan, pose, rgba) add points
 *         (the global map growing: only the new points are drawn)
 *     lasmap_canvas_set_layer_points(c, id, points, n, rgba)
 *     lasmap_canvas_set_layer_map(c, id, map, rgba)  every scan of an lm_map
 *     lasmap_canvas_set_layer_colour / _visible / _raise, remove_layer,
 *     clear_layers, has_layer, get_layer_count
 *   A scan's points are its current points (lm_scan_point()), placed by
 *   @pose (NULL: as they are, i.e. in the map frame already).
 *
 *   Robot symbol (red dot with an arrow, fixed size on screen):
 *     lasmap_canvas_set_robot_pose(c, pose)        pose NULL hides it
 *   Trajectory (a polyline through poses):
 *     lasmap_canvas_set_trajectory(c, poses, n)    n 0 hides it
 *     lasmap_canvas_append_trajectory(c, pose)
 *   Markers (e.g. PCA candidates: a dot, an arrow and a label):
 *     lasmap_canvas_add_marker(c, pose, rgba, label)  returns an id > 0
 *     lasmap_canvas_remove_marker(c, id), lasmap_canvas_clear_markers(c)
 *
 *   View: properties "zoom" (percent, 1–2000), "grid-visible",
 *   "grid-spacing" (metres: 1, 2, 5, 10); lasmap_canvas_zoom_to_fit()
 *   (everything drawn), lasmap_canvas_centre() (origin in the middle),
 *   lasmap_canvas_zoom_by(c, factor).
 *
 *   Signals: "pointer-moved" (double x_m, double y_m) in the map frame;
 *   "pointer-left" () when the pointer leaves the drawing area.
 */
#ifndef LASMAP_CANVAS_H
#define LASMAP_CANVAS_H

#include "lasmap-goo.h"
#include <lasmap.h>

G_BEGIN_DECLS

/* The original's colours (annex 4 canvas.c, annex 5 §3.2.2). */
#define LASMAP_COLOUR_LIVE_SCAN 0x00a000ffu
#define LASMAP_COLOUR_FIRST_PHOTOSCAN 0x000000ffu
#define LASMAP_COLOUR_SECOND_PHOTOSCAN 0xff00ffffu
#define LASMAP_COLOUR_GLOBAL_MAP 0x0000ffffu
#define LASMAP_COLOUR_ROBOT 0xff0000ffu
#define LASMAP_COLOUR_TRAJECTORY 0xff8000ffu
#define LASMAP_COLOUR_CANDIDATE 0xc06000ffu

#define LASMAP_CANVAS_ZOOM_MIN 1.0
#define LASMAP_CANVAS_ZOOM_MAX 2000.0

#define LASMAP_TYPE_CANVAS (lasmap_canvas_get_type())
G_DECLARE_FINAL_TYPE(LasmapCanvas, lasmap_canvas, LASMAP, CANVAS, GooCanvas)

GtkWidget *lasmap_canvas_new(void);

/* Live scan. */
void lasmap_canvas_set_live_scan(LasmapCanvas *self, const lm_scan *scan,
				 const lm_pose *pose);
void lasmap_canvas_set_live_scan_visible(LasmapCanvas *self, gboolean visible);
gboolean lasmap_canvas_get_live_scan_visible(LasmapCanvas *self);

/* Point layers. */
void lasmap_canvas_set_layer_scan(LasmapCanvas *self, const char *id,
				  const lm_scan *scan, const lm_pose *pose,
				  guint32 rgba);
void lasmap_canvas_append_layer_scan(LasmapCanvas *self, const char *id,
				     const lm_scan *scan, const lm_pose *pose,
				     guint32 rgba);
void lasmap_canvas_set_layer_points(LasmapCanvas *self, const char *id,
				    const lm_point *points, size_t n,
				    guint32 rgba);
void lasmap_canvas_set_layer_map(LasmapCanvas *self, const char *id,
				 const lm_map *map, guint32 rgba);
void lasmap_canvas_set_layer_colour(LasmapCanvas *self, const char *id,
				    guint32 rgba);
void lasmap_canvas_set_layer_visible(LasmapCanvas *self, const char *id,
				     gboolean visible);
/* Draw layer @id above every other layer (still below the live scan). */
void lasmap_canvas_raise_layer(LasmapCanvas *self, const char *id);
gboolean lasmap_canvas_has_layer(LasmapCanvas *self, const char *id);
/* Number of points drawn in layer @id (0 when it does not exist). */
size_t lasmap_canvas_get_layer_size(LasmapCanvas *self, const char *id);
guint lasmap_canvas_get_layer_count(LasmapCanvas *self);
void lasmap_canvas_remove_layer(LasmapCanvas *self, const char *id);
void lasmap_canvas_clear_layers(LasmapCanvas *self);

/* Robot, trajectory, markers. */
void lasmap_canvas_set_robot_pose(LasmapCanvas *self, const lm_pose *pose);
void lasmap_canvas_set_trajectory(LasmapCanvas *self, const lm_pose *poses,
				  size_t n);
void lasmap_canvas_append_trajectory(LasmapCanvas *self, const lm_pose *pose);
guint lasmap_canvas_add_marker(LasmapCanvas *self, const lm_pose *pose,
			       guint32 rgba, const char *label);
void lasmap_canvas_remove_marker(LasmapCanvas *self, guint id);
void lasmap_canvas_clear_markers(LasmapCanvas *self);

/* View. */
void lasmap_canvas_set_zoom(LasmapCanvas *self, double percent);
double lasmap_canvas_get_zoom(LasmapCanvas *self);
void lasmap_canvas_zoom_by(LasmapCanvas *self, double factor);
void lasmap_canvas_zoom_to_fit(LasmapCanvas *self);
void lasmap_canvas_centre(LasmapCanvas *self);
void lasmap_canvas_set_grid_visible(LasmapCanvas *self, gboolean visible);
gboolean lasmap_canvas_get_grid_visible(LasmapCanvas *self);
void lasmap_canvas_set_grid_spacing(LasmapCanvas *self, int metres);
int lasmap_canvas_get_grid_spacing(LasmapCanvas *self);

/* Whether the layers are painted from an image of the view (default
 * TRUE); FALSE paints every point at every redraw (bench/gui's baseline). */
void lasmap_canvas_set_layer_cache(LasmapCanvas *self, gboolean enabled);

/* Canvas units (cm; GooCanvas x right, y down) of map point (@x_m, @y_m),
 * and back. */
void lasmap_canvas_map_to_units(double x_m, double y_m, double *u, double *v);
void lasmap_canvas_units_to_map(double u, double v, double *x_m, double *y_m);

G_END_DECLS

#endif
