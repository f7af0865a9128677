/**
 * @file lasmap/export.h
 * @brief Map export: EPS (one filled circle per map point, the original's
 *        `write_eps_file_header`/`write_scan_to_eps_file`), Ghostscript
 *        EPS → PGM P5 (the original's `eps2pnm`), and the ROS map YAML.
 *
 * Geometry: the image covers the map's points and sensor positions plus
 * a margin; its lower-left corner is snapped down to a multiple of the
 * resolution. One EPS unit is one pixel, so rasterizing at 72 dpi gives
 * one pixel per unit: a point (x, y) (m) is drawn at
 * ((x - origin.x) / resolution, (y - origin.y) / resolution).
 *
 * Two pixel conventions (docs/formats.md):
 * - LM_MAP_CONVENTION_STAGE, the original's Stage 1.3 bitmap (RI-02,
 *   RF-13): black background (free), white points (obstacles).
 * - LM_MAP_CONVENTION_ROS, ROS map_server / Nav2 / Stage 4: unknown grey
 *   205, free 254 where the laser saw through (each scan's polygon: its
 *   sensor position and ray ends), obstacles 0 drawn last.
 *
 * Ghostscript (libgs) is loaded at run time: the library file is
 * lm_export_options.ghostscript_library, else the environment variable
 * LASMAP_LIBGS, else libgs.so.10, then libgs.so. A missing library is
 * LM_EEXTERNAL, not a link failure; so is an interpreter error, with
 * Ghostscript's own message in lm_error_detail(). Every file is written
 * under a temporary name and renamed on success, so a failure leaves no
 * half-written output and keeps the previous file.
 */
#ifndef LASMAP_EXPORT_H
#define LASMAP_EXPORT_H

#include "lasmap/common.h"
#include "lasmap/map.h"

LM_BEGIN_DECL

/** How pixels encode the map. */
typedef enum lm_map_convention {
	/** Stage 1.3: black (0) = free, white (255) = obstacle. */
	LM_MAP_CONVENTION_STAGE = 0,
	/** ROS map_server: 0 = occupied, 254 = free, 205 = unknown. */
	LM_MAP_CONVENTION_ROS = 1
} lm_map_convention;

/** Default resolution of the Stage convention: the original's canvas (m/pixel). */
#define LM_EXPORT_STAGE_RESOLUTION 0.01
/** Default resolution of the ROS convention (m/pixel). */
#define LM_EXPORT_ROS_RESOLUTION 0.05
/** Smallest default circle radius (m): at fine resolutions a point is
 *  drawn at least this big, so that walls come out solid rather than as
 *  scattered dots (a simulator's laser would pass between them). */
#define LM_EXPORT_MIN_POINT_RADIUS 0.01
/** Largest image lm_map_export() agrees to make (pixels). */
#define LM_EXPORT_MAX_PIXELS 1000000000.0

/** Version of lm_export_options understood by this library. */
#define LM_EXPORT_OPTIONS_VERSION 1

/** What to export and how; start from LM_EXPORT_OPTIONS_INIT. */
typedef struct lm_export_options {
	unsigned int version;          /**< LM_EXPORT_OPTIONS_VERSION */
	lm_map_convention convention;  /**< pixel convention (default Stage) */
	/** Size of a pixel (m); 0 = the convention's default, 0.01 for Stage,
	 *  0.05 for ROS. */
	double resolution_m;
	/** Border around the map's points and poses (m, default 0.5). */
	double margin_m;
	/** Radius of each point's circle (m); 0 = half a pixel, and at least
	 *  LM_EXPORT_MIN_POINT_RADIUS (default). */
	double point_radius_m;
	/** ROS: a ray with no return clears free space up to this distance or
	 *  the scanner's maximum range, whichever is shorter (m, default 5;
	 *  0 = such rays clear nothing). */
	double free_range_max_m;
	/** PGM P5 raster to write; NULL = none (then only the EPS). */
	const char *pgm_path;
	/** EPS file to keep; NULL = the EPS is only a temporary file. */
	const char *eps_path;
	/** YAML sidecar; NULL = the PGM's name with ".yaml" for ROS, none for
	 *  Stage. */
	const char *yaml_path;
	/** Ghostscript library file to dlopen; NULL = $LASMAP_LIBGS, else
	 *  libgs.so.10 then libgs.so. */
	const char *ghostscript_library;
	/** ROS: draw obstacles from occupancy evidence instead of one circle
	 *  per point: a cell is occupied when more rays ended in it than
	 *  passed through it (rays traced cell by cell from the scan's
	 *  sensor), so that points scattered in front of a wall, which other
	 *  rays cross, are dropped and walls are one cell thick. PGM only: an
	 *  EPS cannot show them (LM_EINVAL). Default 0 (circles). */
	int occupancy_walls;
} lm_export_options;

/** Default export options. */
#define LM_EXPORT_OPTIONS_INIT \
	{ LM_EXPORT_OPTIONS_VERSION, LM_MAP_CONVENTION_STAGE, 0.0, 0.5, 0.0, \
	  5.0, NULL, NULL, NULL, NULL, 0 }

/** The raster an export makes. */
typedef struct lm_export_info {
	int width_px;          /**< image width (pixels) */
	int height_px;         /**< image height (pixels) */
	double resolution_m;   /**< size of a pixel (m) */
	/** Pose of the lower-left corner of the image in the map frame (m, m,
	 *  rad; theta is 0): the ROS YAML `origin`. */
	lm_pose origin;
	size_t points;         /**< circles drawn (the map's valid points) */
	size_t free_polygons;  /**< free-space polygons drawn (ROS) */
} lm_export_info;

/**
 * The raster geometry an export of @p m with @p opts makes, without
 * writing anything (points and free_polygons are filled in too).
 * @return 0, LM_EINVAL (bad options), LM_EEMPTY (no scan) or LM_ERANGE
 *         (image larger than LM_EXPORT_MAX_PIXELS)
 */
LM_EXTERN(int) lm_export_layout(lm_export_info *out, const lm_map *m,
				const lm_export_options *opts);

/**
 * Write the map as EPS to @p eps_path: `%%BoundingBox: 0 0 W H`, a
 * background filled rectangle, (ROS) the free-space polygons, and one
 * filled circle per point; numbers with '.' decimals in every locale.
 * @param out receives the geometry (may be NULL)
 * @return as lm_export_layout(), or LM_EIO
 */
LM_EXTERN(int) lm_export_eps(lm_export_info *out, const lm_map *m,
			     const lm_export_options *opts,
			     const char *eps_path);

/**
 * Rasterize an EPS file with Ghostscript into a binary PGM (P5) of
 * @p width_px × @p height_px pixels at 72 dpi, without anti-aliasing (the
 * original's `eps2pnm`).
 * @param pgm_path the image to write (replaced atomically)
 * @param eps_path the EPS to read
 * @param ghostscript_library library file to dlopen, or NULL (see above)
 * @return 0, LM_EINVAL, LM_EIO or LM_EEXTERNAL (library missing,
 *         interpreter error, no page produced)
 */
LM_EXTERN(int) lm_eps_to_pgm(const char *pgm_path, const char *eps_path,
			     int width_px, int height_px,
			     const char *ghostscript_library);

/**
 * Write a ROS map_server YAML file describing @p image_path: `image`
 * (relative to the YAML's directory when the image lies under it,
 * absolute otherwise), `mode: trinary`, `resolution`, `origin`, `negate`,
 * `occupied_thresh: 0.65`, `free_thresh: 0.196`.
 * @param negate 0 for the ROS convention, 1 for a Stage 1.3 image
 * @return 0, LM_EINVAL, LM_EIO or LM_EEXTERNAL (libyaml failed)
 */
LM_EXTERN(int) lm_ros_yaml_save(const char *yaml_path,
				const char *image_path,
				const lm_export_info *info, int negate);

/**
 * Check, before any work, that lm_map_export() with @p opts could write
 * its files: each output (the PGM, the EPS, the YAML it would write)
 * can be made (lm_output_check()) and, for a PGM, Ghostscript loads.
 * @return 0, LM_EINVAL, LM_EIO or LM_EEXTERNAL
 */
LM_EXTERN(int) lm_export_check(const lm_export_options *opts);

/**
 * The whole export in one call: map → EPS → PGM (+ YAML), as the
 * options ask. Every output is made under a temporary name first and
 * renamed only when all of them are ready, so a failure (no Ghostscript,
 * an interpreter error, a full disk) creates or changes none of them.
 * @param out receives the geometry (may be NULL)
 * @return 0, or a code of the functions above
 */
LM_EXTERN(int) lm_map_export(lm_export_info *out, const lm_map *m,
			     const lm_export_options *opts);

LM_END_DECL

#endif
