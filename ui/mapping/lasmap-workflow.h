/*
 * LasmapWorkflow: the map-building workflow plugged into a LasmapWindow
 * through its hooks: the session model and its view on the canvas, the
 * window's Photoscan, Delete last, Align, Delete map, Save map… and Open
 * map… actions, the alignment panel with Accept and Reject, the
 * automatic mapping toggle and the PCA menu. One call attaches it; it
 * lives as long as the window.
 */
#ifndef LASMAP_WORKFLOW_H
#define LASMAP_WORKFLOW_H

#include "lasmap-session.h"
#include "lasmap-window.h"

G_BEGIN_DECLS

#define LASMAP_TYPE_WORKFLOW (lasmap_workflow_get_type())
G_DECLARE_FINAL_TYPE(LasmapWorkflow, lasmap_workflow, LASMAP, WORKFLOW, GObject)

/* Attach the workflow to @window (owned by it from then on). */
LasmapWorkflow *lasmap_workflow_attach(LasmapWindow *window);
LasmapSession *lasmap_workflow_get_session(LasmapWorkflow *self);

G_END_DECLS

#endif
