/**
 * @file lasmap/map.h
 * @brief The global map: a list of scans, each with the global pose of
 *        its sensor (the original's list of aligned scans, annex 4
 *        `add_scan_to_list`, with `map_dim_t` bounds).
 *
 * The map owns copies of its scans. A scan is stored in its sensor frame:
 * a polar scan's points are rebuilt from its readings when it is added, a
 * point scan's current points are taken as sensor-frame points. A point
 * in the global frame is the scan's pose ⊕ the sensor-frame point.
 *
 * A map is saved as a versioned text file (docs/formats.md, "LasMap map
 * file") that keeps every reading, ray status, pose and timestamp, so
 * that a loaded map is as good as the original and mapping can carry on.
 */
#ifndef LASMAP_MAP_H
#define LASMAP_MAP_H

#include "lasmap/common.h"
#include "lasmap/scan.h"

LM_BEGIN_DECL

/** Opaque map object. */
typedef struct lm_map lm_map;

/** Version of the map file format that lm_map_save() writes. */
#define LM_MAP_FILE_VERSION 1

/**
 * An empty map.
 * @param out receives the map (caller frees with lm_map_free())
 * @return 0 or LM_ENOMEM
 */
LM_EXTERN(int) lm_map_new(lm_map **out);

/** Free a map and its scans; NULL is ignored. */
LM_EXTERN(void) lm_map_free(lm_map *m);

/**
 * Append a copy of @p s, taken by a sensor at @p global_pose.
 * @param global_pose pose of the scan's sensor frame in the map frame
 *        (m, m, rad); must be finite
 * @return 0, LM_EINVAL or LM_ENOMEM (the map is unchanged on failure)
 */
LM_EXTERN(int) lm_map_add(lm_map *m, const lm_scan *s,
			  const lm_pose *global_pose);

/**
 * Remove the scan added last (the original's "delete last scan").
 * @return 0, or LM_EEMPTY for an empty map
 */
LM_EXTERN(int) lm_map_remove_last(lm_map *m);

/** Remove every scan (the original's RF-12 "delete map"). */
LM_EXTERN(void) lm_map_clear(lm_map *m);

/** Number of scans. */
LM_EXTERN(size_t) lm_map_count(const lm_map *m);

/**
 * Scan @p i (0 = first added), in its sensor frame; borrowed, valid until
 * that scan is removed.
 * @return NULL when @p i >= lm_map_count()
 */
LM_EXTERN(const lm_scan *) lm_map_scan(const lm_map *m, size_t i);

/** Global pose of scan @p i; NaN fields when @p i is out of range. */
LM_EXTERN(lm_pose) lm_map_pose(const lm_map *m, size_t i);

/**
 * Move scan @p i to another global pose (e.g. after a correction).
 * @return 0, or LM_EINVAL (bad index, pose not finite)
 */
LM_EXTERN(int) lm_map_set_pose(lm_map *m, size_t i, const lm_pose *p);

/**
 * Bounding box of every valid point in the global frame (`map_dim_t`).
 * @return 0, or LM_EEMPTY when the map has no valid point (out untouched)
 */
LM_EXTERN(int) lm_map_bbox(lm_bbox *out, const lm_map *m);

/** Number of valid points over all scans. */
LM_EXTERN(size_t) lm_map_point_count(const lm_map *m);

/**
 * Every valid point in the global frame, scan by scan in the order they
 * were added, rays in order.
 * @param out room for @p max points
 * @param max capacity of @p out
 * @param n receives the number of points written
 * @return 0, or LM_ERANGE when @p max < lm_map_point_count() (nothing
 *         written)
 */
LM_EXTERN(int) lm_map_points(lm_point *out, size_t max, size_t *n,
			     const lm_map *m);

/**
 * Write the map to @p path (format version LM_MAP_FILE_VERSION, '.'
 * decimals in every locale), replacing it atomically: on failure the
 * previous file is left as it was.
 * @return 0, LM_EINVAL or LM_EIO
 */
LM_EXTERN(int) lm_map_save(const lm_map *m, const char *path);

/**
 * Read a map written by lm_map_save() (plain or gzip). Every field is
 * checked; malformed input is LM_EFORMAT and a newer format version
 * LM_EUNSUPPORTED, with "file:line: what" in lm_error_detail().
 * @param out receives the new map
 */
LM_EXTERN(int) lm_map_load(lm_map **out, const char *path);

LM_END_DECL

#endif
