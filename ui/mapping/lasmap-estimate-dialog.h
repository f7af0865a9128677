/*
 * LasmapEstimateDialog: the original's figure 3.3, "Enter the
 * displacement estimates": x and y (m) and the angle (degrees) in the
 * original's conventions (lasmap-estimate.h), an empty field being 0,
 * numbers in the user's locale; and the alignment method.
 */
#ifndef LASMAP_ESTIMATE_DIALOG_H
#define LASMAP_ESTIMATE_DIALOG_H

#include <gtk/gtk.h>
#include <lasmap/align.h>

G_BEGIN_DECLS

#define LASMAP_TYPE_ESTIMATE_DIALOG (lasmap_estimate_dialog_get_type())
G_DECLARE_FINAL_TYPE(LasmapEstimateDialog, lasmap_estimate_dialog, LASMAP,
		     ESTIMATE_DIALOG, GtkDialog)

/* @odometry: the motion odometry measured between the photoscans (library
 * frame), offered by a button; NULL when unknown. */
GtkWidget *lasmap_estimate_dialog_new(GtkWindow *parent, const lm_pose *odometry);

/* Preselect the alignment method (the last one used). */
void lasmap_estimate_dialog_set_method(LasmapEstimateDialog *self, lm_align_method method);

/* The estimate as a library pose and the chosen method. FALSE, with the
 * offending field named in the dialog, when a field is not a number. */
gboolean lasmap_estimate_dialog_get(LasmapEstimateDialog *self, lm_pose *estimate,
				    lm_align_method *method);

G_END_DECLS

#endif
