/*
 * LasmapPcaDialog: Compute PCA…: where the scans come from: a scan set
 * file (the original's simulated scans, RF-23), or a simulation over a
 * world map on a grid (the original's Stage client, built in).
 */
#ifndef LASMAP_PCA_DIALOG_H
#define LASMAP_PCA_DIALOG_H

#include <gtk/gtk.h>

#include "lasmap-pca-job.h"

G_BEGIN_DECLS

#define LASMAP_TYPE_PCA_DIALOG (lasmap_pca_dialog_get_type())
G_DECLARE_FINAL_TYPE(LasmapPcaDialog, lasmap_pca_dialog, LASMAP, PCA_DIALOG, GtkDialog)

/* @world: the world map offered for simulation (may be NULL). */
GtkWidget *lasmap_pca_dialog_new(GtkWindow *parent, const char *world);
/* Fill @job (lasmap_pca_job_init()ed) from the dialog; FALSE, with the
 * reason shown, when a file is missing. */
gboolean lasmap_pca_dialog_get_job(LasmapPcaDialog *self, LasmapPcaJob *job);

G_END_DECLS

#endif
