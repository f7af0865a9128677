/**
 * @file lm-i2c.h
 * @brief An I2C bus seen as register reads and writes, with two
 *        backends: Linux i2c-dev (`/dev/i2c-N`) and a simulated bus that
 *        hosts simulated devices (lm-md22-sim.h).
 *
 * Part of drivers/dk40 (not installed). The bus does the job the Beck
 * DK-40 board did in the original robot: carry register transfers to the
 * MD22 motor controller.
 *
 * Addresses are always the 7-bit form the Linux kernel uses (0x08-0x77;
 * an MD22 is 0x58-0x5F). The 8-bit form of Devantech's documents (0xB0 for
 * 0x58) is rejected with a message giving the 7-bit value.
 *
 * A transfer is "write register @p reg then @p n data bytes" or "write
 * register @p reg, then read @p n bytes" (the 24C04-style protocol of the
 * MD22, whose register pointer auto-increments). Each call is serialised
 * by a mutex, so several threads may share a bus.
 *
 * Errors: LM_ENODEV (no device answers at the address, the adapter is
 * gone), LM_EPROTO (the device did not acknowledge a byte), LM_EIO (bus
 * error, arbitration lost, other system error), LM_ETIMEOUT, LM_EBUSY (a
 * kernel driver owns the address), LM_EUNSUPPORTED (the adapter cannot do
 * the transfer), LM_EINVAL (bad address or length). The detail names the
 * bus, the address and the register.
 */
#ifndef LM_I2C_H
#define LM_I2C_H

#include <stddef.h>
#include <stdint.h>

#include "lasmap/common.h"

LM_BEGIN_DECL

/** Most data bytes in one transfer (the SMBus I2C-block limit). */
#define LM_I2C_MAX_XFER 32

/** Opaque bus object. */
typedef struct lm_i2c_bus lm_i2c_bus;

/**
 * A backend: the operations behind a bus. Each returns 0 or a negative
 * LM_E* code after recording a detail with lm_error_set(). The bus checks
 * addresses and lengths before calling them.
 */
typedef struct lm_i2c_ops {
	/** Write @p n (1..LM_I2C_MAX_XFER) bytes starting at register @p reg. */
	int (*write)(void *ctx, unsigned addr, unsigned reg,
		     const uint8_t *data, size_t n);
	/** Read @p n (1..LM_I2C_MAX_XFER) bytes starting at register @p reg. */
	int (*read)(void *ctx, unsigned addr, unsigned reg, uint8_t *data,
		    size_t n);
	/** Release @p ctx; may be NULL. */
	void (*close)(void *ctx);
} lm_i2c_ops;

/**
 * A bus over a backend of the caller's.
 * @param out receives the bus (free with lm_i2c_free(), which calls
 *        ops->close(ctx))
 * @param ops the operations; must outlive the bus
 * @param ctx passed to every operation
 * @param name shown in error details, e.g. "/dev/i2c-1" (copied)
 * @return 0, LM_EINVAL or LM_ENOMEM
 */
LM_EXTERN(int) lm_i2c_new(lm_i2c_bus **out, const lm_i2c_ops *ops,
			  void *ctx, const char *name);

/**
 * Open a Linux I2C adapter through i2c-dev. Transfers use the SMBus
 * byte-data and I2C-block calls of libi2c, which are exactly the MD22's
 * transactions and also work on SMBus-only adapters such as i2c-stub.
 * @param out receives the bus
 * @param path the device node, e.g. "/dev/i2c-1"
 * @return 0; LM_ENODEV (no such node: the detail suggests loading
 *         i2c-dev), LM_EIO (permission denied: the detail names the i2c
 *         group), LM_EUNSUPPORTED (not an I2C adapter, or one without
 *         SMBus byte-data transfers)
 */
LM_EXTERN(int) lm_i2c_open_linux(lm_i2c_bus **out, const char *path);

/** Close the bus and free it; NULL is ignored. */
LM_EXTERN(void) lm_i2c_free(lm_i2c_bus *bus);

/** The name given when the bus was made. */
LM_EXTERN(const char *) lm_i2c_name(const lm_i2c_bus *bus);

/**
 * Check a 7-bit device address. 0x80-0xFF is taken for the 8-bit form of
 * datasheets and refused with the 7-bit value in the detail ("0xB0 is an
 * 8-bit address; use the 7-bit form 0x58"); 0x00-0x07 and 0x78-0x7F are
 * reserved by the I2C specification.
 * @return 0 or LM_EINVAL
 */
LM_EXTERN(int) lm_i2c_check_address(unsigned addr);

/**
 * Write @p n bytes to consecutive registers from @p reg (0..255).
 * @return 0 or a negative code (see the file comment)
 */
LM_EXTERN(int) lm_i2c_write(lm_i2c_bus *bus, unsigned addr, unsigned reg,
			    const uint8_t *data, size_t n);

/** Write one register. */
LM_EXTERN(int) lm_i2c_write_byte(lm_i2c_bus *bus, unsigned addr,
				 unsigned reg, uint8_t value);

/**
 * Read @p n bytes from consecutive registers from @p reg. @p data is
 * written only on success.
 */
LM_EXTERN(int) lm_i2c_read(lm_i2c_bus *bus, unsigned addr, unsigned reg,
			   uint8_t *data, size_t n);

/** Read one register into @p out (written only on success). */
LM_EXTERN(int) lm_i2c_read_byte(lm_i2c_bus *bus, unsigned addr,
				unsigned reg, uint8_t *out);

/**
 * The status code for a failed i2c-dev call's errno: ENXIO and ENODEV are
 * LM_ENODEV (nobody acknowledged the address), EREMOTEIO LM_EPROTO (a
 * byte was not acknowledged), ETIMEDOUT LM_ETIMEOUT, EBUSY LM_EBUSY,
 * EOPNOTSUPP LM_EUNSUPPORTED, anything else LM_EIO.
 */
LM_EXTERN(int) lm_i2c_status_from_errno(int err);

LM_END_DECL

#endif
