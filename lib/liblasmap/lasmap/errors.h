/**
 * @file lasmap/errors.h
 * @brief Status codes, their descriptions, and the per-thread detail of
 *        the last failure.
 *
 * Every fallible liblasmap function returns 0 on success or one of the
 * negative codes below. The library never prints: a failing call also
 * records a one-line detail (file, line, value) that the caller may show
 * with lm_error_detail().
 */
#ifndef LASMAP_ERRORS_H
#define LASMAP_ERRORS_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/** Status codes returned by liblasmap functions. */
typedef enum lm_status {
	LM_OK = 0,            /**< success */
	LM_ERROR = -1,        /**< unspecified failure */
	LM_ENOMEM = -2,       /**< out of memory */
	LM_EINVAL = -3,       /**< invalid argument */
	LM_EIO = -4,          /**< system I/O error (the detail holds errno's text) */
	LM_EFORMAT = -5,      /**< malformed input (the detail names file and line) */
	LM_ERANGE = -6,       /**< value out of the allowed range */
	LM_EEMPTY = -7,       /**< not enough data (e.g. no valid points) */
	LM_ENOTFOUND = -8,    /**< no solution or item found */
	LM_ETIMEOUT = -9,     /**< timed out */
	LM_EBUSY = -10,       /**< resource busy (e.g. port in use) */
	LM_ENODEV = -11,      /**< device absent or gone away */
	LM_EPROTO = -12,      /**< protocol error (bad reply, NAK) */
	LM_EUNSUPPORTED = -13,/**< operation or format not supported */
	LM_ECORRUPT = -14,    /**< checksum or consistency check failed */
	LM_EEXTERNAL = -15,   /**< an external library failed (Ghostscript, LAPACK) */
	LM_EMISMATCH = -16    /**< inputs do not agree (sizes, geometry) */
} lm_status;

/**
 * A short, constant English description of a status code.
 * @param code a value returned by a liblasmap function
 * @return never NULL; "unknown error" for codes that are not lm_status
 */
LM_EXTERN(const char *) lm_strerror(int code);

/**
 * The detail of the last failure recorded in the calling thread, e.g.
 * "scan.txt:12: expected 2 numbers, found 1". Valid until the next
 * liblasmap call in this thread.
 * @return never NULL; "" when nothing was recorded
 */
LM_EXTERN(const char *) lm_error_detail(void);

/** Forget the calling thread's last failure detail. */
LM_EXTERN(void) lm_error_clear(void);

/**
 * Record a failure detail for the calling thread and return @p code, so
 * that `return lm_error_set(LM_EFORMAT, "...")` reads naturally. Meant for
 * liblasmap's own drivers and for callbacks that report into it.
 * @param code the status to return
 * @param fmt printf-style format (C locale is not forced here)
 * @return @p code
 */
LM_EXTERN(int) lm_error_set(int code, const char *fmt, ...) LM_PRINTF(2, 3);

LM_END_DECL

#endif
