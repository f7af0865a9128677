/**
 * @file lm-sick-serial.h
 * @brief The serial port under the LMS driver: termios raw 8N1 at the
 *        LMS rates, exclusive open, paced writes. Semi-private (lm__),
 *        part of drivers/sick.
 */
#ifndef LM_SICK_SERIAL_H
#define LM_SICK_SERIAL_H

#include <stddef.h>
#include <stdint.h>
#include <termios.h>

#include "lasmap/common.h"

LM_BEGIN_DECL

/**
 * Open @p path for the driver: non-blocking, no controlling terminal,
 * an exclusive lock (flock, which also holds against root) and TIOCEXCL,
 * raw 8N1 without flow control at 9600 baud, input flushed.
 * @param fd receives the descriptor
 * @param saved receives the port's previous settings, for
 *        lm__sick_serial_close()
 * @return 0, LM_EBUSY ("port busy": another program holds it),
 *         LM_ENODEV (no such device), LM_EIO
 */
LM_EXTERN(int) lm__sick_serial_open(int *fd, const char *path,
				    struct termios *saved);

/** Restore @p saved (if not NULL), unlock and close. */
LM_EXTERN(void) lm__sick_serial_close(int fd, const struct termios *saved);

/** Set the rate: 9600, 19200, 38400 or 500000 (B500000) baud.
 *  @return 0, LM_EINVAL or LM_EIO */
LM_EXTERN(int) lm__sick_serial_set_baud(int fd, long baud);

/** The output rate a tty's termios carries (on a pty master: the rate the
 *  host set on the slave); 0 if it is not one of the LMS rates. */
LM_EXTERN(long) lm__sick_serial_baud_of(int fd);

/**
 * Write all of @p buf within @p timeout_ms. Above 38400 baud the bytes go
 * one by one at least 60 µs apart, as the LMS needs a 55 µs gap.
 * @return 0, LM_ETIMEOUT, LM_ENODEV (hung up) or LM_EIO
 */
LM_EXTERN(int) lm__sick_serial_write(int fd, const uint8_t *buf, size_t n,
				     long baud, int timeout_ms);

/** Monotonic clock (s), for timeouts and pacing. */
LM_EXTERN(double) lm__sick_mono(void);
/** Wall clock (s since the epoch, CLOCK_REALTIME), for timestamps. */
LM_EXTERN(double) lm__sick_wall(void);

LM_END_DECL

#endif
