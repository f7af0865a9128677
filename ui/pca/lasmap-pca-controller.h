/*
 * LasmapPcaController: the PCA menu (annex 5 §3.2.4). Compute PCA… asks
 * where the scans come from, computes on a worker thread with progress
 * and Cancel in the status bar, then offers to save the result; Open PCA
 * file… loads one; Localize places the live scan (or, without a laser,
 * the last photoscan): the best candidates drawn as markers, the best as
 * the robot symbol, its pose in a dialog. A PCA that records its world
 * map is localized by the verified method and the world drawn in grey.
 */
#ifndef LASMAP_PCA_CONTROLLER_H
#define LASMAP_PCA_CONTROLLER_H

#include "lasmap-session.h"
#include "lasmap-task-bar.h"
#include "lasmap-window.h"

G_BEGIN_DECLS

#define LASMAP_TYPE_PCA_CONTROLLER (lasmap_pca_controller_get_type())
G_DECLARE_FINAL_TYPE(LasmapPcaController, lasmap_pca_controller, LASMAP, PCA_CONTROLLER,
		     GObject)

/* Candidates shown by Localize. */
#define LASMAP_PCA_CANDIDATES 5
/* The world map's layer on the canvas. */
#define LASMAP_LAYER_PCA_WORLD "pca-world"

LasmapPcaController *lasmap_pca_controller_new(LasmapWindow *window, LasmapSession *session,
					       LasmapTaskBar *bar);
/* Enable the actions from what is there (a PCA, a scan to localize). */
void lasmap_pca_controller_update(LasmapPcaController *self);
/* Load a PCA file now (Open PCA file… without the chooser). */
gboolean lasmap_pca_controller_load(LasmapPcaController *self, const char *path, GError **error);

G_END_DECLS

#endif
