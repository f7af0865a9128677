/**
 * @file lasmap/world.h
 * @brief World maps: occupancy grids loaded from PGM images and ROS
 *        map_server YAML files, for ray casting and simulation.
 *
 * A world is a grid of W × H square cells, each free, occupied or
 * unknown, with a resolution (m per cell) and an origin: the pose (m, m,
 * rad) of the lower-left corner of the lower-left cell in the world frame
 * (the ROS map_server convention). Cell (ix, iy) covers
 * [ix, ix + 1) × [iy, iy + 1) in cell units of the grid frame; iy = 0 is
 * the bottom row, which is the image's last row (image row 0 is the top).
 *
 * Pixels become cells as map_server does: with maxval M and a pixel value
 * v, the occupancy is p = (M - v) / M, or v / M when `negate` is set;
 * p > occupied_thresh is occupied, p < free_thresh is free, anything
 * between is unknown. The ROS convention (0 occupied, 254 free, 205
 * unknown) loads with the defaults; the original's Stage 1.3 convention
 * (white obstacles on black) loads with `negate` set.
 */
#ifndef LASMAP_WORLD_H
#define LASMAP_WORLD_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/** The state of one cell. */
typedef enum lm_cell {
	LM_CELL_FREE = 0,     /**< seen empty */
	LM_CELL_OCCUPIED = 1, /**< an obstacle: stops rays */
	LM_CELL_UNKNOWN = 2   /**< never seen: rays pass through */
} lm_cell;

/** Opaque occupancy grid. */
typedef struct lm_world lm_world;

/** Largest image accepted by default: 2^28 cells (e.g. 16384 × 16384). */
#define LM_WORLD_MAX_CELLS_DEFAULT ((size_t)1 << 28)

/**
 * How a map is read. The thresholds and `negate` apply to a bare PGM
 * (a YAML file gives its own, with the map_server defaults for the ones
 * it leaves out); resolution and origin apply only to a bare PGM.
 */
typedef struct lm_world_options {
	double resolution;      /**< bare PGM: cell size (m, > 0) */
	lm_pose origin;         /**< bare PGM: pose of the lower-left corner */
	int negate;             /**< bare PGM: 1 = white is occupied (Stage 1.3) */
	double occupied_thresh; /**< bare PGM: p above it is occupied (0..1) */
	double free_thresh;     /**< bare PGM: p below it is free (0..1) */
	size_t max_cells;       /**< refuse larger images before allocating */
} lm_world_options;

/** Defaults: 5 cm cells at the origin, ROS thresholds 0.65 / 0.196. */
#define LM_WORLD_OPTIONS_INIT \
	{ 0.05, { 0.0, 0.0, 0.0 }, 0, 0.65, 0.196, LM_WORLD_MAX_CELLS_DEFAULT }

/**
 * A world of @p width × @p height cells, all free.
 * @param out receives the world (free with lm_world_free())
 * @param width cells along x, >= 1
 * @param height cells along y, >= 1
 * @param resolution cell size (m, finite, > 0)
 * @param origin pose of the lower-left corner (finite)
 * @return 0, LM_EINVAL or LM_ENOMEM
 */
LM_EXTERN(int) lm_world_new(lm_world **out, size_t width, size_t height,
			    double resolution, const lm_pose *origin);

/** A map_server YAML file larger than this is refused (bytes): the ones
 *  map_server and map_saver write are a few hundred. */
#define LM_WORLD_YAML_MAX_BYTES 65536
/** ...and so is one nested deeper than this (sequences and mappings,
 *  counting the top-level mapping), even under a key LasMap ignores. */
#define LM_WORLD_YAML_MAX_DEPTH 16

/**
 * Load a map: a ROS map_server YAML file (`image`, `resolution`,
 * `origin`, `negate`, `occupied_thresh`, `free_thresh`, `mode`) or a bare
 * PGM (P2 or P5, maxval 1..65535), told apart by the file's first bytes.
 * The YAML's `image` is relative to the YAML's directory. `mode` may be
 * `trinary` (the default) or `scale` (classified with the same
 * thresholds); `raw` is refused. A YAML file above
 * LM_WORLD_YAML_MAX_BYTES or nested deeper than LM_WORLD_YAML_MAX_DEPTH
 * is LM_EFORMAT, refused as soon as the reader sees it.
 * A scan set that records the world it was simulated in
 * (lm_scanset_writer_set_world(), told by its first bytes) gives that
 * world; one that records none is LM_ENOTFOUND.
 * @param out receives the world
 * @param path the YAML or PGM file
 * @param opt options, or NULL for LM_WORLD_OPTIONS_INIT
 * @return 0, LM_EIO (missing file), LM_EFORMAT (bad content; the detail
 *         names the file and line), LM_EUNSUPPORTED (mode raw, PGM with
 *         another magic), LM_ERANGE (image above opt->max_cells) or
 *         LM_ENOMEM
 */
LM_EXTERN(int) lm_world_load(lm_world **out, const char *path,
			     const lm_world_options *opt);

/** A deep copy. */
LM_EXTERN(int) lm_world_copy(lm_world **out, const lm_world *w);

/** Free a world; NULL is ignored. */
LM_EXTERN(void) lm_world_free(lm_world *w);

/** Cells along x. */
LM_EXTERN(size_t) lm_world_width(const lm_world *w);
/** Cells along y. */
LM_EXTERN(size_t) lm_world_height(const lm_world *w);
/** Cell size (m). */
LM_EXTERN(double) lm_world_resolution(const lm_world *w);
/** Pose of the lower-left corner of cell (0, 0) in the world frame. */
LM_EXTERN(lm_pose) lm_world_origin(const lm_world *w);

/** The state of cell (@p ix, @p iy); LM_CELL_UNKNOWN outside the grid. */
LM_EXTERN(lm_cell) lm_world_cell(const lm_world *w, long ix, long iy);

/** Set cell (@p ix, @p iy). @return 0 or LM_ERANGE outside the grid */
LM_EXTERN(int) lm_world_set_cell(lm_world *w, long ix, long iy, lm_cell c);

/** Number of cells in state @p c. */
LM_EXTERN(size_t) lm_world_count(const lm_world *w, lm_cell c);

/**
 * The cell that holds the world point (@p x, @p y) (m).
 * @return 0 with *ix, *iy set, or LM_ERANGE if the point is off the grid
 */
LM_EXTERN(int) lm_world_locate(const lm_world *w, double x, double y,
			       long *ix, long *iy);

/** The world coordinates of the centre of cell (@p ix, @p iy) (m). */
LM_EXTERN(lm_point) lm_world_cell_center(const lm_world *w, long ix, long iy);

/** The world frame's bounding box of the grid (m). */
LM_EXTERN(lm_bbox) lm_world_bbox(const lm_world *w);

/**
 * Distance from the world point (@p x, @p y) to the nearest occupied cell
 * (the nearest point of its square), looking no farther than @p radius_m.
 * @return the distance (m), 0 inside an occupied cell, or +inf when no
 *         occupied cell lies within @p radius_m
 */
LM_EXTERN(double) lm_world_clearance(const lm_world *w, double x, double y,
				     double radius_m);

/**
 * Where a grid of scanner positions lies in a world (the PCA's grid,
 * `lasmap-sim grid`, the GUI's "Compute PCA").
 */
typedef struct lm_world_grid_options {
	unsigned int version; /**< LM_WORLD_GRID_OPTIONS_VERSION */
	double step_m;        /**< the lattice's spacing (m, > 0) */
	double margin_m;      /**< a position's clearance from obstacles (m, >= 0) */
	/** 1: where the lattice leaves a free place, clear by the margin,
	 * farther than a step from every position (a doorway, a passage
	 * narrower than the lattice), a position is added there, so that
	 * every such place lies within a step of one; 0: the lattice alone */
	int fill_gaps;
} lm_world_grid_options;

#define LM_WORLD_GRID_OPTIONS_VERSION 1
/** Defaults: 0.5 m, 0.3 m clear, gaps filled. */
#define LM_WORLD_GRID_OPTIONS_INIT { LM_WORLD_GRID_OPTIONS_VERSION, 0.5, 0.3, 1 }
/** Lattice points looked at, at most (a step far below the cells). */
#define LM_WORLD_GRID_MAX_LOOKED 1e8

/**
 * The grid's positions: the lattice points (multiples of the step in the
 * world frame, row by row from the lowest y) on free cells clear of
 * obstacles by the margin, then the positions that fill its gaps (cell
 * centres, row by row). No position lies within a step of another added
 * one.
 * @param out receives the positions (free()), NULL when there are none
 * @param count receives their number (0 is not an error)
 * @param options NULL for the defaults
 * @return 0, LM_EINVAL (options; a lattice of more than
 *         LM_WORLD_GRID_MAX_LOOKED points) or LM_ENOMEM
 */
LM_EXTERN(int) lm_world_grid(lm_point **out, size_t *count, const lm_world *w,
			     const lm_world_grid_options *options);

LM_END_DECL

#endif
