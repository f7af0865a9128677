/*
 * Save map… and Open map…: the file choosers (annex 3 §4.2) in front of
 * lasmap_session_save() and lasmap_session_open(). The file type filter
 * picks the format for a name that does not say it: Stage (the
 * original's NAME.eps + NAME.eps.pnm, or a bare .pgm), ROS (.pgm +
 * .yaml) or the resumable LasMap map file (.lmap). Failures are shown in
 * the window's error dialog; nothing is written then.
 */
#ifndef LASMAP_MAP_CHOOSER_H
#define LASMAP_MAP_CHOOSER_H

#include "lasmap-session.h"
#include "lasmap-window.h"

G_BEGIN_DECLS

void lasmap_map_chooser_save(LasmapWindow *window, LasmapSession *session);
void lasmap_map_chooser_open(LasmapWindow *window, LasmapSession *session);

/* The file a save writes for @name typed with filter @format: adds the
 * format's extension when @name has none of the ones it knows, and says
 * which format a known extension asks for. */
char *lasmap_map_chooser_target(const char *name, LasmapMapFormat filter,
				LasmapMapFormat *format);

/* A file chooser's "response": the file chosen (free it) or NULL, the
 * dialog destroyed either way. */
char *lasmap_chooser_take_path(GtkDialog *chooser, int response);

G_END_DECLS

#endif
