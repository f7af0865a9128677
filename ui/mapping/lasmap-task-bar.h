/*
 * LasmapTaskBar: a long computation in the status bar: what it is doing,
 * a progress bar and Cancel (which cancels the GCancellable it was
 * started with). Hidden while idle.
 */
#ifndef LASMAP_TASK_BAR_H
#define LASMAP_TASK_BAR_H

#include <gtk/gtk.h>

G_BEGIN_DECLS

#define LASMAP_TYPE_TASK_BAR (lasmap_task_bar_get_type())
G_DECLARE_FINAL_TYPE(LasmapTaskBar, lasmap_task_bar, LASMAP, TASK_BAR, GtkBox)

GtkWidget *lasmap_task_bar_new(void);
/* Show @what with an empty bar; Cancel cancels @cancellable. */
void lasmap_task_bar_start(LasmapTaskBar *self, const char *what, GCancellable *cancellable);
/* The bar at @fraction (0..1) with @text in it (may be NULL). */
void lasmap_task_bar_progress(LasmapTaskBar *self, double fraction, const char *text);
/* Done: hide. */
void lasmap_task_bar_finish(LasmapTaskBar *self);
gboolean lasmap_task_bar_busy(LasmapTaskBar *self);

G_END_DECLS

#endif
