/*
 * LasmapAlignPanel: what the alignment of two photoscans computed, so
 * that the user can judge it before accepting (the seed's figures
 * 4.4-4.8): both angle histograms, their cross-correlation against the
 * rotation with the chosen peak marked, the x and y correlations against
 * the shift with theirs, the pose found and its score; Accept and Reject
 * (the win.accept-alignment and win.reject-alignment actions).
 */
#ifndef LASMAP_ALIGN_PANEL_H
#define LASMAP_ALIGN_PANEL_H

#include <gtk/gtk.h>

#include "lasmap-session.h"

G_BEGIN_DECLS

#define LASMAP_TYPE_ALIGN_PANEL (lasmap_align_panel_get_type())
G_DECLARE_FINAL_TYPE(LasmapAlignPanel, lasmap_align_panel, LASMAP, ALIGN_PANEL, GtkBox)

GtkWidget *lasmap_align_panel_new(void);
/* Show @session's pending alignment (hidden when there is none); the
 * panel follows the session's "changed" signal from then on. */
void lasmap_align_panel_set_session(LasmapAlignPanel *self, LasmapSession *session);

G_END_DECLS

#endif
