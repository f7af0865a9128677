/* The world struct and the PGM reader, shared by world.c, world-pgm.c,
 * world-yaml.c and the ray caster. Not installed. */
#ifndef LM_WORLD_PRIVATE_H
#define LM_WORLD_PRIVATE_H

#include "lasmap/world.h"

struct lm_world {
	size_t width, height;
	double resolution;     /* (m per cell) */
	lm_pose origin;
	double cos_o, sin_o;   /* of origin.theta */
	unsigned char *cell;   /* lm_cell values, row iy = 0 (bottom) first */
};

/* How pixel values become cells (map_server's rule). */
typedef struct lm__pgm_rule {
	int negate;
	double occupied_thresh;
	double free_thresh;
} lm__pgm_rule;

/* Read a PGM (P2 or P5) into a new world with the given geometry.
 * file is what to open, path the name messages give (lm__input). */
int lm__world_load_pgm(lm_world **out, const char *file, const char *path,
		       const lm__pgm_rule *rule, size_t max_cells,
		       double resolution, const lm_pose *origin);

/* Read a map_server YAML file and the image it names (relative to the
 * directory of path). */
int lm__world_load_yaml(lm_world **out, const char *file, const char *path,
			size_t max_cells);

/* World point -> grid frame in cell units (not floored). */
void lm__world_to_grid(const lm_world *w, double x, double y, double *gx,
		       double *gy);

#endif
