/* LasmapNavPad: the robot navigation pad of annex 5 §3.2.1, three rows of
 * four: forward-left, forward (two columns), forward-right; a blank
 * button, spin left, spin right, a blank button; back-left, back (two
 * columns), back-right. Pressing a button emits "drive" with the motion's
 * direction (linear: 1 forward, -1 back, 0 none; turn: 1 left, i.e.
 * counter-clockwise, -1 right); releasing it emits "release". The pad
 * sends nothing itself. */
#ifndef LASMAP_NAV_PAD_H
#define LASMAP_NAV_PAD_H

#include <gtk/gtk.h>

G_BEGIN_DECLS

#define LASMAP_TYPE_NAV_PAD (lasmap_nav_pad_get_type())
G_DECLARE_FINAL_TYPE(LasmapNavPad, lasmap_nav_pad, LASMAP, NAV_PAD, GtkGrid)

GtkWidget *lasmap_nav_pad_new(void);

G_END_DECLS

#endif
