/**
 * @file lasmap/scanset.h
 * @brief Scan sets: many polar scans of N rays each, every one with the
 *        pose it was taken from, streamed to and from a file.
 *
 * A scan set is what the PCA localization learns from (the original's
 * "simulated scans", annex 3 §3.3 of the thesis): the number of scans,
 * the rays per scan, the polar data and the poses. Sets may be larger
 * than memory: the writer appends one scan at a time and the reader hands
 * them back one at a time (or in blocks), in order.
 *
 * Every scan shares one geometry: ray i points at `start_angle + i * step`
 * (rad) in the sensor frame (x forward, y left; for a SICK LMS beam 0 is
 * on the right). A range is in metres as float32; a ray without echo is
 * +infinity. A stored range is never NaN, never negative and never above
 * the maximum range; the writer refuses such values and the reader reports
 * them as LM_ECORRUPT naming the scan.
 *
 * Two formats, told apart by their first bytes (docs/formats.md has the
 * byte-level description):
 *
 * - **binary** (LM_SCANSET_BINARY), little-endian whatever the host:
 *   a 64-byte header
 *
 *       offset size  field
 *            0    8  magic "LMSCNSET"
 *            8    4  uint32 version (1)
 *           12    4  uint32 header size (64)
 *           16    4  uint32 rays per scan N (1..LM_SCAN_MAX_RAYS)
 *           20    4  uint32 flags (0, or 1: a world follows the scans)
 *           24    8  uint64 number of scans
 *           32    8  float64 start angle (rad)
 *           40    8  float64 angular step (rad, > 0)
 *           48    8  float64 maximum range (m, > 0)
 *           56    8  reserved (0)
 *
 *   then per scan the pose as 3 float64 (x m, y m, theta rad) and the N
 *   ranges as float32 (24 + 4 N bytes per scan), then, with flag 1, the
 *   world block (docs/formats.md): its geometry and its cells compressed
 *   with zlib.
 *
 * - **text** (LM_SCANSET_TEXT), '.' decimals in any locale, '#' comments:
 *
 *       LASMAP-SCANSET 1
 *       scans COUNT
 *       rays N
 *       start_rad START
 *       step_rad STEP
 *       max_range_m MAX
 *       world W H RES X Y THETA optional: the world, then H lines of W
 *       .X?...                  cells (. free, X occupied, ? unknown),
 *       ...                     the top row first
 *       ranges
 *       r0 r1 ... rN-1          one line per scan (m, "inf" = no echo)
 *       ...
 *       poses
 *       x y theta               one line per scan, same order (m m rad)
 *       ...
 *
 *   One scan per line, as the original's text files; the poses follow
 *   the ranges so that the writer can stream. A gzip-compressed text
 *   file is read as well.
 *
 * A set may carry the world map it was simulated in
 * (lm_scanset_writer_set_world(), lm_scanset_reader_world()): the cells
 * themselves, not a file name, so that the set still works once moved to
 * another machine. lm_world_load() reads a set's world too.
 *
 * Both writers write to a temporary file that replaces the destination
 * only when lm_scanset_writer_close() succeeds.
 */
#ifndef LASMAP_SCANSET_H
#define LASMAP_SCANSET_H

#include <stdint.h>

#include "lasmap/common.h"
#include "lasmap/scan.h"
#include "lasmap/world.h"

LM_BEGIN_DECL

/** The geometry shared by the scans of a set, and how many there are. */
typedef struct lm_scanset_info {
	size_t rays;        /**< rays per scan, 1..LM_SCAN_MAX_RAYS */
	uint64_t count;     /**< number of scans (ignored by the writer) */
	double start_angle; /**< angle of ray 0 in the sensor frame (rad) */
	double step;        /**< angle between consecutive rays (rad, > 0) */
	double max_range;   /**< maximum range (m, > 0) */
} lm_scanset_info;

/** File formats of a scan set. */
typedef enum lm_scanset_format {
	LM_SCANSET_BINARY = 1, /**< little-endian binary */
	LM_SCANSET_TEXT = 2    /**< one scan per line, then the poses */
} lm_scanset_format;

/** Opaque streaming writer. */
typedef struct lm_scanset_writer lm_scanset_writer;
/** Opaque streaming reader. */
typedef struct lm_scanset_reader lm_scanset_reader;

/**
 * Start writing a scan set to a temporary file beside @p path.
 * @param out receives the writer (finish with lm_scanset_writer_close()
 *        or lm_scanset_writer_abort())
 * @param path the file to create or replace
 * @param info geometry of every scan; its count is not used
 * @param format LM_SCANSET_BINARY or LM_SCANSET_TEXT
 * @return 0, LM_EINVAL (bad geometry or format) or LM_EIO
 */
LM_EXTERN(int) lm_scanset_writer_open(lm_scanset_writer **out,
				      const char *path,
				      const lm_scanset_info *info,
				      lm_scanset_format format);

/**
 * Record the world the scans are simulated in (copied; its cells are
 * stored in the set). Before the first scan; again replaces it.
 * @return 0, LM_EINVAL (after a scan, or a world above
 *         LM_WORLD_MAX_CELLS_DEFAULT cells) or LM_ENOMEM
 */
LM_EXTERN(int) lm_scanset_writer_set_world(lm_scanset_writer *w,
					   const lm_world *world);

/**
 * Append one scan.
 * @param w the writer
 * @param pose where the scan was taken (m, m, rad; finite)
 * @param ranges info->rays ranges (m; +inf for no echo)
 * @return 0, LM_EINVAL for a bad pose or range (the detail names the ray),
 *         or LM_EIO; after an error the writer can only be closed, which
 *         then fails and leaves @p path untouched
 */
LM_EXTERN(int) lm_scanset_writer_add(lm_scanset_writer *w,
				     const lm_pose *pose, const float *ranges);

/**
 * Append a polar scan of the set's size: valid rays give their range,
 * every other ray is written as no echo (+inf). The pose written is
 * lm_scan_pose().
 * @return as lm_scanset_writer_add(), or LM_EMISMATCH if the scan does
 *         not have info->rays rays
 */
LM_EXTERN(int) lm_scanset_writer_add_scan(lm_scanset_writer *w,
					  const lm_scan *scan);

/** Number of scans added so far. */
LM_EXTERN(uint64_t) lm_scanset_writer_count(const lm_scanset_writer *w);

/**
 * Commit: write the final count, flush, and rename the temporary file
 * over the destination. The writer is freed whatever the result; on any
 * error the destination is left as it was.
 * @return 0 or a negative status (also after an earlier failed add)
 */
LM_EXTERN(int) lm_scanset_writer_close(lm_scanset_writer *w);

/** Give up: remove the temporary file and free the writer; NULL is ignored. */
LM_EXTERN(void) lm_scanset_writer_abort(lm_scanset_writer *w);

/**
 * Open a scan set of either format (detected from its first bytes) and
 * check its header: rays 1..LM_SCAN_MAX_RAYS, finite positive step and
 * maximum range, a finite start angle, and a count that agrees with the
 * size of the file (binary, when the file is a regular one) or with its
 * lines (text).
 * @param out receives the reader (free with lm_scanset_reader_close())
 * @param path the file
 * @return 0, LM_EIO, LM_EFORMAT (not a scan set, bad header; the detail
 *         names the file and line or field) or LM_ECORRUPT (count and
 *         size disagree)
 */
LM_EXTERN(int) lm_scanset_reader_open(lm_scanset_reader **out,
				      const char *path);

/** Geometry and count of the set (valid until the reader is closed). */
LM_EXTERN(const lm_scanset_info *)
lm_scanset_reader_info(const lm_scanset_reader *r);

/** The format the file was found to be in. */
LM_EXTERN(lm_scanset_format)
lm_scanset_reader_format(const lm_scanset_reader *r);

/** 1 if the set records a world, else 0. */
LM_EXTERN(int) lm_scanset_reader_has_world(const lm_scanset_reader *r);

/**
 * The world the set records. Its block was checked when the set was
 * opened (lengths against the file); the cells are read here.
 * @param out receives a new world (free with lm_world_free())
 * @return 0; LM_ENOTFOUND when the set records none; LM_EFORMAT or
 *         LM_ECORRUPT (damaged cells), LM_ENOMEM, LM_EIO
 */
LM_EXTERN(int) lm_scanset_reader_world(lm_world **out, lm_scanset_reader *r);

/**
 * Record the world of @p r, if it has one, in @p w (before w's first
 * scan): what a program that copies or filters a set does.
 * @return 0 (also when r has no world) or a negative status
 */
LM_EXTERN(int) lm_scanset_copy_world(lm_scanset_writer *w, lm_scanset_reader *r);

/**
 * The next scan.
 * @param r the reader
 * @param pose receives its pose (m, m, rad)
 * @param ranges receives info->rays ranges (m; +inf for no echo)
 * @return 1 for a scan, 0 at the end of the set, or a negative status:
 *         LM_EFORMAT / LM_ECORRUPT for a truncated file or a bad value,
 *         with a detail that names the file and the scan (and line)
 */
LM_EXTERN(int) lm_scanset_reader_next(lm_scanset_reader *r, lm_pose *pose,
				      float *ranges);

/**
 * The next scan as a polar lm_scan with its pose set: a finite range
 * below the maximum is valid, +inf is LM_RAY_OUT_OF_RANGE.
 * @return 1 and *out set, 0 at the end, or a negative status
 */
LM_EXTERN(int) lm_scanset_reader_next_scan(lm_scanset_reader *r,
					   lm_scan **out);

/**
 * Up to @p max consecutive scans at once, for consumers that work on
 * blocks of rows (BLAS).
 * @param r the reader
 * @param poses room for @p max poses (may be NULL to skip them)
 * @param ranges room for @p max × info->rays floats, row after row
 * @param max block size (> 0)
 * @param got receives how many scans were read, 0 at the end
 * @return 0 or a negative status as lm_scanset_reader_next(); the rows
 *         before a bad scan are filled but *got is not written
 */
LM_EXTERN(int) lm_scanset_reader_read_block(lm_scanset_reader *r,
					    lm_pose *poses, float *ranges,
					    size_t max, size_t *got);

/** Start again from the first scan. @return 0 or a negative status */
LM_EXTERN(int) lm_scanset_reader_rewind(lm_scanset_reader *r);

/** Close the reader; NULL is ignored. */
LM_EXTERN(void) lm_scanset_reader_close(lm_scanset_reader *r);

/**
 * Copy a scan set into another file in @p format (the original's
 * `datafile2binaryfile`, and its reverse), with its world. The output replaces @p out_path
 * only if every scan was read and written.
 * @return 0 or the first failure's status
 */
LM_EXTERN(int) lm_scanset_convert(const char *in_path, const char *out_path,
				  lm_scanset_format format);

LM_END_DECL

#endif
