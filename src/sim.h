/* What the lasmap-sim subcommands share. */
#ifndef LM_SIM_H
#define LM_SIM_H

#include <lasmap.h>

/* Options shared by the subcommands, with their defaults. */
typedef struct sim_opts {
	lm_lms_model model;
	lm_world_options world;
	unsigned threads;
	double step_m, angle_step_deg, margin_m;
	int fill_gaps; /* grid: lm_world_grid_options.fill_gaps */
	const char *output;
	int format; /* 0 = by the output's name */
	lm_pose pose;
	int have_pose;
	/* drive */
	size_t steps;
	const char *relations, *truth;
	double odo_scale, odo_drift_deg, odo_sigma_m, odo_sigma_deg;
} sim_opts;

/* Load WORLD and prepare its ray caster; exits with a message on error. */
lm_raycaster *sim_load_world(const sim_opts *o, const char *path, lm_world **world);

/* lasmap-sim drive WORLD -o LOG ... */
int sim_cmd_drive(const sim_opts *o, int argc, char **argv);

#endif
