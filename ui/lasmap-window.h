/* LasmapWindow: the main window (template lasmap-window.ui).
 *
 * It owns the connection to lasmapd, the drawing area, the robot control
 * (pad, speed, Stop, arrow keys and Space) and the menus' and toolbars'
 * actions. The map-building workflow (session model, align, PCA, save and
 * open, automatic mapping) lives in its own files and plugs in through the
 * hooks below.
 *
 * Window actions ("win." prefix), by menu:
 *   File      save-map, open-map                       (workflow's)
 *   Grid      grid-show (bool), grid-spacing (int32 1/2/5/10; GSettings)
 *   Position  position-subscribe (bool), position-kind ("stage"|"real")
 *   Laser     laser-subscribe (bool), show-live-scan (bool; GSettings)
 *   PCA       pca-compute, pca-open, pca-localize       (workflow's)
 *   Help      show-help-overlay (GTK's); app.manual, app.about
 *   toolbars  zoom-100, zoom-fit, zoom-in, zoom-out, centre, stop;
 *             photoscan, delete-last, align, delete-map  (workflow's)
 * The workflow's actions exist from the start, disabled and with no
 * handler: look one up with lasmap_window_lookup_action(), connect its
 * "activate" and set "enabled" from your preconditions (laser active,
 * two photoscans, a PCA loaded...). Everything else is wired here.
 */
#ifndef LASMAP_WINDOW_H
#define LASMAP_WINDOW_H

#include <gtk/gtk.h>
#include <lasmap.h>

#include "lasmap-canvas.h"

G_BEGIN_DECLS

#define LASMAP_TYPE_WINDOW (lasmap_window_get_type())
G_DECLARE_FINAL_TYPE(LasmapWindow, lasmap_window, LASMAP, WINDOW, GtkApplicationWindow)

/* @server: "HOST:PORT" to connect to at once, or NULL to stay offline. */
LasmapWindow *lasmap_window_new(GtkApplication *app, const char *server);

/* Connect to (another) server; NULL disconnects. */
void lasmap_window_set_server(LasmapWindow *self, const char *server);

/* ---------------------------------------------------------------- hooks */

LasmapCanvas *lasmap_window_get_canvas(LasmapWindow *self);
GSimpleAction *lasmap_window_lookup_action(LasmapWindow *self, const char *name);

/* The latest scan from the laser (sensor frame, its pose the odometry
 * when the server sends it), or NULL: none yet, or the laser is not
 * subscribed. Valid until the next "live-scan" signal; copy it
 * (lm_scan_copy()) to keep it. */
const lm_scan *lasmap_window_get_live_scan(LasmapWindow *self);
/* Whether scans are arriving (the laser is subscribed and connected);
 * also the "laser-active" property, with notify. */
gboolean lasmap_window_get_laser_active(LasmapWindow *self);
/* The last odometry pose of the robot (FALSE: none yet). */
gboolean lasmap_window_get_odometry(LasmapWindow *self, lm_pose *out);

/* Where the live scan is drawn: @fn returns the sensor's pose in the map
 * frame for a scan (whose pose is the odometry), or FALSE to draw it at
 * the origin as the original did. NULL restores the default. */
typedef gboolean (*LasmapLivePoseFunc)(const lm_scan *scan, lm_pose *out, gpointer data);
void lasmap_window_set_live_pose_func(LasmapWindow *self, LasmapLivePoseFunc fn,
				      gpointer data);

/* Asked before the window closes (Quit, the close button): return TRUE
 * when the map has unsaved changes; the user is then asked to confirm. */
typedef gboolean (*LasmapUnsavedFunc)(gpointer data);
void lasmap_window_set_unsaved_func(LasmapWindow *self, LasmapUnsavedFunc fn, gpointer data);

/* Containers for the workflow's widgets: under the map building buttons
 * (e.g. the automatic mapping toggle); a side panel right of the drawing
 * area (e.g. the histogram panel), shown while it has a visible child;
 * the status bar's progress area (e.g. a progress bar and Cancel). */
GtkBox *lasmap_window_get_workflow_box(LasmapWindow *self);
GtkBox *lasmap_window_get_panel_box(LasmapWindow *self);
GtkBox *lasmap_window_get_progress_box(LasmapWindow *self);

/* A message in the status bar (replaces the previous one). */
void lasmap_window_status(LasmapWindow *self, const char *format, ...) G_GNUC_PRINTF(2, 3);
/* The original's information and error dialogs (annex 3 §4.2), modal. */
void lasmap_window_info(LasmapWindow *self, const char *primary, const char *secondary);
void lasmap_window_error(LasmapWindow *self, const char *primary, const char *secondary);

/* Signals:
 *   "live-scan" (gpointer scan)  each scan received, after it is drawn;
 *                                 scan is a const lm_scan *
 *   "odometry"  (gpointer pose)  each position state, a const lm_pose * */

G_END_DECLS

#endif
