/*
 * The estimate of figure 3.3 in the original's conventions, and its
 * conversion to the library's frame. The original's user typed how the
 * laser moved between the photoscans: x positive to the right, y positive
 * forward (both before the turn, i.e. in the first photoscan's frame) and
 * the angle positive clockwise, in degrees. The library wants the second
 * scan's pose in the first's frame, REP-103: x forward, y left, radians
 * counter-clockwise.
 */
#ifndef LASMAP_ESTIMATE_H
#define LASMAP_ESTIMATE_H

#include <glib.h>
#include <lasmap/common.h>

G_BEGIN_DECLS

/* A number as the user typed it: empty (or blanks) is 0; '.' always
 * works, and so does the locale's decimal separator ("0,5" under es_ES).
 * FALSE for anything else, or a value that is not finite. */
gboolean lasmap_estimate_parse(const char *text, double *out);

/* (x right m, y forward m, angle clockwise deg) -> library pose. */
lm_pose lasmap_estimate_to_pose(double x_right_m, double y_forward_m,
				double angle_cw_deg);

/* The reverse, to show a library pose in the original's terms. */
void lasmap_estimate_from_pose(const lm_pose *pose, double *x_right_m,
			       double *y_forward_m, double *angle_cw_deg);

G_END_DECLS

#endif
