/* Internals shared by the export modules (EPS, Ghostscript, YAML). Not
 * installed. */
#ifndef LM_EXPORT_PRIVATE_H
#define LM_EXPORT_PRIVATE_H

#include <stdio.h>

#include "lasmap/export.h"

/* The raster geometry plus what the EPS writer needs to draw it. */
typedef struct lm__layout {
	lm_export_info info;
	lm_map_convention convention;
	double radius_px;  /* circle radius (pixels) */
	double free_cap_m; /* ROS: reach of rays without a return (m) */
	int occupancy;     /* ROS: obstacles from hits against passes */
} lm__layout;

/* The ROS grey of an obstacle. */
#define LM__GREY_OCCUPIED 0

int lm__export_layout(lm__layout *out, const lm_map *m,
		      const lm_export_options *opts);
int lm__export_write_eps(FILE *f, const lm_map *m, const lm__layout *l);
/* Where ray i's free space ends in the sensor frame: 1 with *out set for
 * a valid ray (its point) or a ray without a return (capped at cap m),
 * 0 for a ray that tells nothing. */
int lm__export_free_end(const lm_scan *s, size_t i, double cap, lm_point *out);
/* Paint the occupancy walls of m into the rendered PGM at pgm_tmp (the
 * free space already in it); errors name the file `name`. */
int lm__occupancy_paint(const char *pgm_tmp, const lm_map *m,
			const lm__layout *l, const char *name);

/* Load Ghostscript (library file or NULL for the default search): 0 or
 * LM_EEXTERNAL, so that an export fails before it writes anything. */
int lm__gs_check(const char *library);

/* Rasterize eps_path into out_path (a file the caller owns and renames)
 * and check that a whole w × h PGM P5 came out. Errors name the file
 * the user asked for (name), not the temporaries. */
int lm__gs_render(const char *out_path, const char *eps_path, int w, int h,
		  const char *library, const char *name);

/* The PGM's name with its extension replaced by ".yaml" (malloc'd). */
char *lm__yaml_path_for(const char *pgm_path);

/* Write the YAML text to an open file; image_path as it must appear. */
int lm__yaml_write(FILE *f, const char *image_field,
		   const lm_export_info *info, int negate);
/* The `image` value for a YAML at yaml_path describing pgm_path
 * (malloc'd). */
int lm__yaml_image_field(char **out, const char *yaml_path,
			 const char *pgm_path);

#endif
