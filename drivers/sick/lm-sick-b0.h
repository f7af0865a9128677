/**
 * @file lm-sick-b0.h
 * @brief The LMS 2xx measured-value telegram (reply code 0xB0): variants,
 *        value words, conversion to and from lm_scan, and the assembly of
 *        interlaced partial scans. Part of drivers/sick (not installed).
 *
 * LMS angles run counter-clockwise from the scanner's right (0°) to its
 * left (180°); the 100° field covers 40°..140°. In the sensor frame of
 * lm_scan (REP-103, x forward) the bearing is the LMS angle minus 90°, so
 * beam 0 of a 180° scan lies at -pi/2.
 */
#ifndef LM_SICK_B0_H
#define LM_SICK_B0_H

#include <stddef.h>
#include <stdint.h>

#include "lasmap/common.h"
#include "lasmap/scan.h"
#include "lm-sick-telegram.h"

LM_BEGIN_DECL

/** Most values in one telegram (100° at 0.25°). */
#define LM_SICK_MAX_VALUES 401

/** Distance unit of the value words (count word bits 14-15). */
typedef enum lm_sick_unit {
	LM_SICK_UNIT_CM = 0, /**< 1 cm per count (80 m range) */
	LM_SICK_UNIT_MM = 1  /**< 1 mm per count (8 m range) */
} lm_sick_unit;

/** How the scanner is set up to measure: what decoding needs. */
typedef struct lm_sick_format {
	int fov_deg;      /**< field of view: 180 or 100 (deg) */
	int res_cdeg;     /**< angular step: 100, 50 or 25 (1/100 deg) */
	lm_sick_unit unit;/**< distance unit */
	int meas_mode;    /**< configuration block D: 0x00..0x06 (distance
			       bits and flags of each word) */
} lm_sick_format;

/** The 180°/0.5° mm format (the scanner's power-on variant). */
#define LM_SICK_FORMAT_INIT { 180, 50, LM_SICK_UNIT_MM, 0 }

/**
 * Values per complete scan of a variant: 181, 361, 101, 201 or 401; 0 for
 * a variant the LMS 2xx refuses (180° at 0.25°, or an unknown one).
 */
LM_EXTERN(size_t) lm_sick_variant_values(int fov_deg, int res_cdeg);

/** Mask of the distance bits of measuring mode @p meas_mode (0x1FFF,
 *  0x3FFF or 0x7FFF); 0 for a mode this driver does not decode. */
LM_EXTERN(uint16_t) lm_sick_distance_mask(int meas_mode);

/** Maximum usable range of a format: the first reserved code times the
 *  unit (m), e.g. 8.183 m for 13 bits in mm. */
LM_EXTERN(double) lm_sick_max_range(const lm_sick_format *f);

/** A parsed measured-value telegram. */
typedef struct lm_sick_b0 {
	size_t n;          /**< values in this telegram (count bits 0-9) */
	int partial;       /**< count bit 13: one revolution of an interlaced scan */
	int quarter;       /**< count bits 11-12: offset of value 0 in 1/4 deg */
	lm_sick_unit unit; /**< count bits 14-15 */
	int has_indices;   /**< real-time indices present */
	uint8_t scan_index;     /**< real-time scan index (if present) */
	uint8_t telegram_index; /**< telegram index (if present) */
	uint8_t status;    /**< status byte */
	uint16_t values[LM_SICK_MAX_VALUES]; /**< raw value words */
} lm_sick_b0;

/**
 * Parse a B0 telegram: the count word, the value words, the optional
 * real-time indices and the status byte. Checks that LEN agrees with the
 * count and that the unit bits are not reserved.
 * @return 0, or LM_EFORMAT (the detail says what is wrong)
 */
LM_EXTERN(int) lm_sick_b0_parse(lm_sick_b0 *out, const lm_sick_telegram *t);

/**
 * Encode a B0 telegram (scanner side).
 * @param out telegram bytes; @p cap its size
 * @param len receives the length (bytes)
 * @param b the count fields, values, indices and status to send
 * @return 0 or LM_ERANGE
 */
LM_EXTERN(int) lm_sick_b0_encode(uint8_t *out, size_t cap, size_t *len,
				 const lm_sick_b0 *b);

/**
 * The scan that the value words @p values of a complete scan describe:
 * beam i at the bearing of LMS value i, ranges in metres, and the
 * reserved codes as invalid rays (no valid measurement and the other
 * error codes: LM_RAY_NO_ECHO; dazzled or the dazzle bit:
 * LM_RAY_DAZZLE; beyond the maximum range: LM_RAY_OUT_OF_RANGE).
 * @param out receives the scan
 * @param values lm_sick_variant_values() words
 * @param n their count; must match the format's variant
 * @param f the scanner's format
 * @param t_s receive timestamp stored in the scan (s)
 * @return 0, LM_EMISMATCH (count and variant disagree), LM_EINVAL or
 *         LM_ENOMEM
 */
LM_EXTERN(int) lm_sick_values_to_scan(lm_scan **out, const uint16_t *values,
				      size_t n, const lm_sick_format *f,
				      double t_s);

/**
 * The value words that encode ray @p i of @p s for format @p f: a valid
 * range is rounded to the unit (and becomes the out-of-range code if it
 * rounds to the reserved codes), invalid rays get the reserved codes that
 * lm_sick_values_to_scan() reads back as the same status.
 * @param out lm_scan_size(s) words
 * @return 0 or LM_EINVAL (no decodable measuring mode)
 */
LM_EXTERN(int) lm_sick_scan_to_values(uint16_t *out, const lm_scan *s,
				      const lm_sick_format *f);

/** Collects the partial telegrams of interlaced scans (mode 0x2A). */
typedef struct lm_sick_interlace {
	uint16_t values[LM_SICK_MAX_VALUES]; /**< the scan being assembled */
	int next_part;     /**< part expected next (0 = a new scan) */
	uint64_t incomplete; /**< scans abandoned because a part was missing */
} lm_sick_interlace;

/**
 * Add one telegram (partial or complete) of format @p f.
 * At 0.5° a scan comes as two revolutions, offsets 0° and 0.5°
 * (181 and 180 values at 1° spacing); at 0.25° as four, offsets
 * 0, 0.25, 0.5 and 0.75°. A part out of order abandons the scan.
 * @return 1 when il->values holds a complete scan, 0 when more parts are
 *         needed, LM_EMISMATCH when the telegram does not fit the format
 */
LM_EXTERN(int) lm_sick_interlace_add(lm_sick_interlace *il,
				     const lm_sick_b0 *b,
				     const lm_sick_format *f);

/**
 * Split the complete scan @p values into the partial telegrams of mode
 * 0x2A (scanner side): part @p part of lm_sick_interlace_parts().
 * @param out receives the part's count fields and values
 */
LM_EXTERN(int) lm_sick_interlace_part(lm_sick_b0 *out, const uint16_t *values,
				      const lm_sick_format *f, int part);

/** Number of revolutions of one scan of format @p f: 1, 2 or 4. */
LM_EXTERN(int) lm_sick_interlace_parts(const lm_sick_format *f);

LM_END_DECL

#endif
