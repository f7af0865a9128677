/* The simulated robot of `lasmapd --sim`: a differential-drive robot in a
 * world map, with an emulated LMS on a pseudo-terminal (drivers/sick's
 * emulator) ray casting from the robot's true pose, and a simulated MD22
 * on a simulated I2C bus whose outputs turn its wheels. The server drives
 * both through the same driver code as the real robot's devices.
 *
 * A thread integrates the motion at 200 Hz from the MD22's output levels:
 * the wheels' ground speeds are the outputs times the maximum wheel speed,
 * less the slip; the odometry counts the wheels' turning (no slip) with
 * noise growing with the square root of the distance, so it runs long and
 * drifts like a real robot's. A move that would bring the robot closer
 * than its radius to an obstacle is not made (the robot stops against the
 * wall, its wheels stalled: the odometry does not advance either). */
#ifndef LMD_SIM_ROBOT_H
#define LMD_SIM_ROBOT_H

#include <stdint.h>

#include <lasmap.h>

#include "lm-drive.h"
#include "lm-i2c.h"
#include "lm-md22-sim.h"
#include "lm-sick-emu.h"

typedef struct lmd_sim_options {
	const char *world;        /* map_server YAML or PGM */
	lm_pose start;            /* (m, m, rad) */
	int have_start;           /* 0: a free place near the world's centre */
	uint64_t seed;            /* odometry noise */
	double slip;              /* fraction of the wheels' turning lost on the floor */
	double noise;             /* odometry noise (m per sqrt(m)) */
	double radius_m;          /* the robot's radius for collisions */
	lm_drive_options drive;   /* wheel base, wheel speed, channels */
	unsigned md22_address;    /* where the MD22 sits on the simulated bus */
} lmd_sim_options;

/* What the robot is doing. */
typedef struct lmd_sim_state {
	lm_pose truth;            /* true pose (m, m, rad) */
	lm_pose odom;             /* odometry pose, from the start pose */
	double v_mps, w_radps;    /* true speeds */
	double distance_m;        /* travelled (true) */
	unsigned long collisions; /* moves refused by an obstacle */
	int blocked;              /* the last move was refused */
} lmd_sim_state;

typedef struct lmd_sim lmd_sim;

/* Load the world, start the LMS emulator (its pty linked from a private
 * directory so that the device keeps its name across unplug/plug), the
 * simulated bus with the MD22, and the motion thread. Returns 0 or a
 * status with lm_error_detail(). */
int lmd_sim_start(lmd_sim **out, const lmd_sim_options *o);

/* Stop everything; free the motors' drive (which uses the bus) first.
 * NULL is ignored. */
void lmd_sim_free(lmd_sim *s);

/* The emulated LMS's device (a stable symbolic link). */
const char *lmd_sim_lms_path(const lmd_sim *s);
/* The simulated I2C bus (owned by the simulation). */
lm_i2c_bus *lmd_sim_bus(lmd_sim *s);
/* The emulator and the MD22, for fault injection. */
lm_sick_emu *lmd_sim_emu(lmd_sim *s);
lm_md22_sim *lmd_sim_md22(lmd_sim *s);

void lmd_sim_state_get(lmd_sim *s, lmd_sim_state *out);

/* Put the robot (and its odometry) at @p pose. */
void lmd_sim_teleport(lmd_sim *s, const lm_pose *pose);

#endif
