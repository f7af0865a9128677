/* LasmapDrive: what the pad, the slider, Stop and the arrow keys ask of
 * the robot, turned into the commands of the selected kind: velocities
 * (v, w) for a simulated robot ("Stage"), pad commands at a percentage of
 * the motors' maximum for the real robot's MD22 (annex 4 motors.cc). A
 * motion lasts while it is held; the client re-sends it under the deadman
 * time (lasmap-connection.c) and a release sends Stop. */
#ifndef LASMAP_DRIVE_H
#define LASMAP_DRIVE_H

#include "lasmap-connection.h"

G_BEGIN_DECLS

typedef enum {
	LASMAP_DRIVE_STAGE = 0, /* velocity commands */
	LASMAP_DRIVE_REAL = 1   /* pad commands: motor percentages */
} LasmapDriveKind;

#define LASMAP_TYPE_DRIVE (lasmap_drive_get_type())
G_DECLARE_FINAL_TYPE(LasmapDrive, lasmap_drive, LASMAP, DRIVE, GObject)

LasmapDrive *lasmap_drive_new(void);
/* The connection commands go to (NULL: none; nothing is sent). */
void lasmap_drive_set_connection(LasmapDrive *self, LasmapConnection *conn);
void lasmap_drive_set_kind(LasmapDrive *self, LasmapDriveKind kind);
/* Speed in percent of the maximum (0..100); a motion in force follows. */
void lasmap_drive_set_speed(LasmapDrive *self, double percent);
/* Drive: @linear 1 forward, -1 back, 0; @turn 1 left, -1 right, 0.
 * (0, 0) stops. Returns 0 or the client's error (LM_ENODEV...). */
int lasmap_drive_set_motion(LasmapDrive *self, int linear, int turn);
int lasmap_drive_stop(LasmapDrive *self);
gboolean lasmap_drive_is_moving(LasmapDrive *self);

/* The wheel fractions (-1..1, left and right) of a pad motion whose
 * slower side turns at @curve of the faster one in curves. */
void lasmap_drive_wheels(int linear, int turn, double curve, double *left, double *right);

G_END_DECLS

#endif
