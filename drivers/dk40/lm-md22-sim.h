/**
 * @file lm-md22-sim.h
 * @brief A simulated Devantech MD22 and the simulated I2C bus it sits on,
 *        for tests and for the simulated robot.
 *
 * Part of drivers/dk40 (not installed). The model follows the MD22's
 * documented behaviour:
 * - registers 0 mode, 1 speed1, 2 speed2/turn, 3 acceleration, 4-6 read
 *   as 0 (writes ignored), 7 software revision (read only); registers 8
 *   and up behave as 4-6. The register pointer auto-increments.
 * - modes 0 (unsigned, 128 = stop), 1 (signed, 0 = stop), 2 and 3 (as 0
 *   and 1, register 1 the common speed, register 2 the turn). A mode
 *   value above 3 is ignored (modes 4 and 5 are not documented well
 *   enough to model).
 * - each channel's output level (-128 full reverse .. 0 stop .. +127 full
 *   forward) steps one unit at a time toward its target, one step per
 *   acceleration register value x 64 us, in real time (the clock is
 *   injectable); acceleration 0 changes the output at once.
 *
 * Assumptions where the documents are silent: in modes 2/3 the targets
 * are speed - turn (channel 1) and speed + turn (channel 2), clipped to
 * -128..127, as the MD25 does; power-up state is mode 0, speeds at stop,
 * acceleration 0.
 *
 * Every function is thread-safe: the simulated robot reads the outputs
 * from its own thread while a driver writes registers from another.
 */
#ifndef LM_MD22_SIM_H
#define LM_MD22_SIM_H

#include <stdint.h>

#include "lasmap/common.h"
#include "lm-i2c.h"

LM_BEGIN_DECL

/** A time source: monotonic nanoseconds. */
typedef int64_t (*lm_md22_sim_clock)(void *ctx);

/** Options of a simulated MD22; start from LM_MD22_SIM_OPTIONS_INIT. */
typedef struct lm_md22_sim_options {
	/** Value of register 7 (0..255); default 9. */
	unsigned revision;
	/** Time source; NULL (the default) is CLOCK_MONOTONIC. */
	lm_md22_sim_clock clock;
	/** Passed to @c clock. */
	void *clock_ctx;
} lm_md22_sim_options;

/** Defaults: revision 9, the system's monotonic clock. */
#define LM_MD22_SIM_OPTIONS_INIT { 9, NULL, NULL }

/** Faults a simulated MD22 can be told to show. */
typedef enum lm_md22_sim_fault {
	LM_MD22_SIM_FAULT_NONE = 0,  /**< behave */
	LM_MD22_SIM_FAULT_ABSENT = 1,/**< ignore its address (unplugged): LM_ENODEV */
	LM_MD22_SIM_FAULT_NAK = 2,   /**< acknowledge the address, not the data: LM_EPROTO */
	LM_MD22_SIM_FAULT_BUS = 3,   /**< bus error / arbitration lost: LM_EIO */
	LM_MD22_SIM_FAULT_DROP = 4   /**< acknowledge writes but ignore them (a
					  command lost after power-up) */
} lm_md22_sim_fault;

/** Opaque simulated MD22. */
typedef struct lm_md22_sim lm_md22_sim;

/** What a simulated MD22 is doing at one instant. */
typedef struct lm_md22_sim_state {
	uint8_t reg[8];         /**< registers 0-7 as a read returns them */
	int target[2];          /**< where each channel's output is heading (-128..127) */
	int level[2];           /**< each channel's output now (-128..127) */
	double output[2];       /**< level / 128: effective speed as a fraction of
				     full speed (-1..~0.992) */
	unsigned long writes;   /**< register writes accepted so far */
	unsigned long reads;    /**< register reads answered so far */
	int64_t last_write_ns;  /**< clock time of the last accepted write; -1 if none */
	int64_t now_ns;         /**< clock time of this state */
} lm_md22_sim_state;

/**
 * A simulated MD22 at power-up.
 * @param out receives it (free with lm_md22_sim_free() after every bus it
 *        is attached to)
 * @param opt options, or NULL for the defaults
 * @return 0, LM_EINVAL (revision > 255) or LM_ENOMEM
 */
LM_EXTERN(int) lm_md22_sim_new(lm_md22_sim **out,
			       const lm_md22_sim_options *opt);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_md22_sim_free(lm_md22_sim *sim);

/**
 * Show @p fault on the transfers that follow: the next @p skip transfers
 * succeed, then @p count transfers fail (a negative @p count: all of
 * them, until the fault is changed). LM_MD22_SIM_FAULT_NONE clears it.
 */
LM_EXTERN(void) lm_md22_sim_set_fault(lm_md22_sim *sim,
				      lm_md22_sim_fault fault,
				      unsigned skip, int count);

/** Number of transfers that have failed because of an injected fault. */
LM_EXTERN(unsigned long) lm_md22_sim_faults_shown(lm_md22_sim *sim);

/** The device's state now (the ramp advanced to the clock's time). */
LM_EXTERN(void) lm_md22_sim_state_get(lm_md22_sim *sim,
				      lm_md22_sim_state *out);

/**
 * Effective speed of each channel now, as a fraction of full speed
 * (level / 128), what the simulated robot's wheels turn at.
 */
LM_EXTERN(void) lm_md22_sim_output(lm_md22_sim *sim, double *channel1,
				   double *channel2);

/**
 * The device side of a register write, as the simulated bus delivers it
 * (faults applied). Returns 0 or the fault's code.
 */
LM_EXTERN(int) lm_md22_sim_write(lm_md22_sim *sim, unsigned reg,
				 const uint8_t *data, size_t n);

/** The device side of a register read (faults applied). */
LM_EXTERN(int) lm_md22_sim_read(lm_md22_sim *sim, unsigned reg,
				uint8_t *data, size_t n);

/**
 * An empty simulated bus. Transfers to an address with no device attached
 * fail with LM_ENODEV, like a real bus where nobody acknowledges.
 * @param out receives the bus (free with lm_i2c_free())
 * @param name shown in error details, e.g. "sim"
 */
LM_EXTERN(int) lm_i2c_open_sim(lm_i2c_bus **out, const char *name);

/**
 * Put @p sim on a simulated bus at 7-bit address @p addr. The bus borrows
 * @p sim: free the bus first. Attach every device before the bus is used
 * from more than one thread.
 * @return 0, LM_EINVAL (not a simulated bus, bad address: 8-bit forms
 *         are refused as by lm_i2c_check_address()), LM_EBUSY (address
 *         taken) or LM_ENOMEM
 */
LM_EXTERN(int) lm_i2c_sim_attach(lm_i2c_bus *bus, unsigned addr,
				 lm_md22_sim *sim);

LM_END_DECL

#endif
