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

/* What a map_server YAML file says. */
typedef struct lm__map_yaml {
	char *image;          /* as written (malloc'd) */
	size_t image_line;
	double resolution;
	lm_pose origin;
	lm__pgm_rule rule;
} lm__map_yaml;

/* Read a map_server YAML file, not the image (the fuzz target feeds its
 * own); lm__map_yaml_clear() frees what *out holds. */
int lm__map_yaml_read(lm__map_yaml *out, const char *file, const char *path);
void lm__map_yaml_clear(lm__map_yaml *m);

/* Read a map_server YAML file and the image it names (relative to the
 * directory of path). */
int lm__world_load_yaml(lm_world **out, const char *file, const char *path,
			size_t max_cells);

/* World point -> grid frame in cell units (not floored). */
void lm__world_to_grid(const lm_world *w, double x, double y, double *gx,
		       double *gy);

#endif
