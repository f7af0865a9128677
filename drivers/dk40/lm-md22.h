/**
 * @file lm-md22.h
 * @brief Driver of a Devantech MD22 dual H-bridge on an I2C bus: probe,
 *        mode, acceleration, speeds, read-back, stop.
 *
 * Part of drivers/dk40 (not installed). Speeds are given as output
 * levels, the same whatever the mode: -128 full reverse, 0 stop, +127
 * full forward; the driver encodes them for the mode (mode 0 adds 128,
 * mode 1 sends the two's complement byte). Every write is checked by
 * reading the registers back, because the MD22 is known to drop a
 * command now and then (just after power-up, and mode changes); a write
 * that does not read back is retried, then reported as LM_EPROTO. Bus
 * errors are returned, never ignored.
 *
 * The driver borrows its bus; several MD22s (addresses 0x58-0x5F) may
 * share one. Not thread-safe by itself: lm-drive.h serialises its use.
 */
#ifndef LM_MD22_H
#define LM_MD22_H

#include <stdint.h>

#include "lasmap/common.h"
#include "lm-i2c.h"

LM_BEGIN_DECL

/** Lowest MD22 address (switches 1-3 on), 7-bit form (0xB0 in 8 bits). */
#define LM_MD22_ADDR_MIN 0x58
/** Highest MD22 address (switches 1-3 off), 7-bit form (0xBE in 8 bits). */
#define LM_MD22_ADDR_MAX 0x5F

/** MD22 registers. */
enum {
	LM_MD22_REG_MODE = 0,     /**< mode (lm_md22_mode) */
	LM_MD22_REG_SPEED1 = 1,   /**< motor 1 speed, or common speed (modes 2/3) */
	LM_MD22_REG_SPEED2 = 2,   /**< motor 2 speed, or turn (modes 2/3) */
	LM_MD22_REG_ACCEL = 3,    /**< acceleration: one output step per value x 64 us */
	LM_MD22_REG_REVISION = 7, /**< software revision (read only) */
	LM_MD22_NREGS = 8
};

/** How registers 1 and 2 are read by the MD22. */
typedef enum lm_md22_mode {
	LM_MD22_MODE_UNSIGNED = 0,     /**< 0 reverse, 128 stop, 255 forward (power-up) */
	LM_MD22_MODE_SIGNED = 1,       /**< -128 reverse, 0 stop, 127 forward */
	LM_MD22_MODE_UNSIGNED_TURN = 2,/**< as 0; speed1 common speed, speed2 turn */
	LM_MD22_MODE_SIGNED_TURN = 3   /**< as 1; speed1 common speed, speed2 turn */
} lm_md22_mode;

/** Time one acceleration step takes for register value @p accel (us). */
#define LM_MD22_STEP_US(accel) ((accel) * 64.0)

/** Opaque driver object. */
typedef struct lm_md22 lm_md22;

/**
 * Check that @p addr is an MD22 address in the 7-bit form (0x58-0x5F).
 * The 8-bit forms 0xB0-0xBF are refused with the 7-bit value in the
 * detail.
 * @return 0 or LM_EINVAL
 */
LM_EXTERN(int) lm_md22_check_address(unsigned addr);

/**
 * A driver for the MD22 at @p addr on @p bus. No transfer is made.
 * @param out receives the driver (lm_md22_free())
 * @param bus borrowed; must outlive the driver
 * @param addr 7-bit address 0x58-0x5F (lm_md22_check_address())
 * @return 0, LM_EINVAL or LM_ENOMEM
 */
LM_EXTERN(int) lm_md22_new(lm_md22 **out, lm_i2c_bus *bus, unsigned addr);

/** Free; no transfer is made (call lm_md22_stop() first). NULL is ignored. */
LM_EXTERN(void) lm_md22_free(lm_md22 *m);

/** The 7-bit address. */
LM_EXTERN(unsigned) lm_md22_address(const lm_md22 *m);

/** The mode the driver last set or read (LM_MD22_MODE_UNSIGNED at first). */
LM_EXTERN(lm_md22_mode) lm_md22_get_mode(const lm_md22 *m);

/**
 * Read the software revision (register 7): the device is there.
 * @param revision receives it (written only on success); may be NULL
 * @return 0; LM_ENODEV when nothing answers (the detail says which bus
 *         and address, and to check the address switches)
 */
LM_EXTERN(int) lm_md22_probe(lm_md22 *m, unsigned *revision);

/**
 * Set the mode (register 0) and check it reads back. Also refreshes the
 * stop value the driver uses.
 */
LM_EXTERN(int) lm_md22_set_mode(lm_md22 *m, lm_md22_mode mode);

/** Set the acceleration register (0..255; LM_ERANGE beyond). */
LM_EXTERN(int) lm_md22_set_accel(lm_md22 *m, unsigned accel);

/**
 * Set both channels in one transfer (registers 1 and 2). In modes 0/1 the
 * levels are the two motors; in modes 2/3 @p level1 is the common speed
 * and @p level2 the turn.
 * @param level1 -128..127 (LM_ERANGE beyond)
 * @param level2 -128..127
 */
LM_EXTERN(int) lm_md22_set_speeds(lm_md22 *m, int level1, int level2);

/** Command stop on both channels in the current mode (128/128 or 0/0). */
LM_EXTERN(int) lm_md22_stop(lm_md22 *m);

/**
 * Read all eight registers in one transfer.
 * @param regs receives registers 0-7 (written only on success)
 */
LM_EXTERN(int) lm_md22_read_regs(lm_md22 *m, uint8_t regs[LM_MD22_NREGS]);

/**
 * Read the two speed registers back as levels in the current mode.
 * @param level1, level2 receive them (written only on success)
 */
LM_EXTERN(int) lm_md22_read_speeds(lm_md22 *m, int *level1, int *level2);

/** The register byte that means @p level (-128..127, clamped) in @p mode. */
LM_EXTERN(uint8_t) lm_md22_encode(lm_md22_mode mode, int level);

/** The level (-128..127) a register byte means in @p mode. */
LM_EXTERN(int) lm_md22_decode(lm_md22_mode mode, uint8_t value);

LM_END_DECL

#endif
