/* The MD22 driver: register encoding, checked writes, probe and stop. */
#include "config.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lasmap/errors.h"
#include "lm-md22.h"

/* A write that does not read back is tried this many times in all, with
 * a pause between: the MD22 is reported to miss the first command after
 * power-up and, now and then, a mode change. */
enum { WRITE_TRIES = 3, RETRY_PAUSE_MS = 10 };

struct lm_md22 {
	lm_i2c_bus *bus;
	unsigned addr;
	lm_md22_mode mode;
};

int lm_md22_check_address(unsigned addr)
{
	int rc;

	if ((rc = lm_i2c_check_address(addr)) < 0)
		return rc;
	if (addr < LM_MD22_ADDR_MIN || addr > LM_MD22_ADDR_MAX)
		return lm_error_set(LM_EINVAL, "md22: 0x%02X is not an MD22 address (0x%02X-0x%02X, "
				    "set by switches 1-3)", addr, LM_MD22_ADDR_MIN, LM_MD22_ADDR_MAX);
	return 0;
}

int lm_md22_new(lm_md22 **out, lm_i2c_bus *bus, unsigned addr)
{
	lm_md22 *m;
	int rc;

	if (!out || !bus)
		return lm_error_set(LM_EINVAL, "md22: no bus");
	if ((rc = lm_md22_check_address(addr)) < 0)
		return rc;
	m = calloc(1, sizeof(*m));
	if (!m)
		return lm_error_set(LM_ENOMEM, "out of memory");
	m->bus = bus;
	m->addr = addr;
	m->mode = LM_MD22_MODE_UNSIGNED;
	*out = m;
	return 0;
}

void lm_md22_free(lm_md22 *m)
{
	free(m);
}

unsigned lm_md22_address(const lm_md22 *m)
{
	return m->addr;
}

lm_md22_mode lm_md22_get_mode(const lm_md22 *m)
{
	return m->mode;
}

static int is_signed(lm_md22_mode mode)
{
	return mode == LM_MD22_MODE_SIGNED || mode == LM_MD22_MODE_SIGNED_TURN;
}

uint8_t lm_md22_encode(lm_md22_mode mode, int level)
{
	if (level < -128)
		level = -128;
	if (level > 127)
		level = 127;
	return is_signed(mode) ? (uint8_t)(int8_t)level : (uint8_t)(level + 128);
}

int lm_md22_decode(lm_md22_mode mode, uint8_t value)
{
	return is_signed(mode) ? (int)(int8_t)value : (int)value - 128;
}

int lm_md22_probe(lm_md22 *m, unsigned *revision)
{
	uint8_t rev;
	int rc;

	rc = lm_i2c_read_byte(m->bus, m->addr, LM_MD22_REG_REVISION, &rev);
	if (rc == LM_ENODEV)
		return lm_error_set(rc, "%s: no MD22 answers at 0x%02X (check power, wiring, "
				    "and that switches 1-3 select this address)",
				    lm_i2c_name(m->bus), m->addr);
	if (rc < 0)
		return rc;
	if (revision)
		*revision = rev;
	return 0;
}

static void pause_ms(int ms)
{
	struct timespec ts = { 0, ms * 1000000L };

	nanosleep(&ts, NULL);
}

/* Write registers from @p reg and read them back until they agree. */
static int checked_write(lm_md22 *m, unsigned reg, const uint8_t *v, size_t n)
{
	uint8_t back[4];
	int rc, i;

	for (i = 0; i < WRITE_TRIES; i++) {
		if (i > 0)
			pause_ms(RETRY_PAUSE_MS);
		if ((rc = lm_i2c_write(m->bus, m->addr, reg, v, n)) < 0)
			return rc;
		if ((rc = lm_i2c_read(m->bus, m->addr, reg, back, n)) < 0)
			return rc;
		if (memcmp(back, v, n) == 0)
			return 0;
	}
	return lm_error_set(LM_EPROTO, "%s: MD22 0x%02X: register %u reads 0x%02X after writing "
			    "0x%02X (%d tries)", lm_i2c_name(m->bus), m->addr,
			    reg + (back[0] == v[0] ? 1u : 0u),
			    back[0] == v[0] ? back[1] : back[0],
			    back[0] == v[0] ? v[1] : v[0], WRITE_TRIES);
}

int lm_md22_set_mode(lm_md22 *m, lm_md22_mode mode)
{
	uint8_t v = (uint8_t)mode;
	int rc;

	if ((unsigned)mode > LM_MD22_MODE_SIGNED_TURN)
		return lm_error_set(LM_EINVAL, "md22: mode %d is not 0-3", (int)mode);
	if ((rc = checked_write(m, LM_MD22_REG_MODE, &v, 1)) < 0)
		return rc;
	m->mode = mode;
	return 0;
}

int lm_md22_set_accel(lm_md22 *m, unsigned accel)
{
	uint8_t v = (uint8_t)accel;

	if (accel > 255)
		return lm_error_set(LM_ERANGE, "md22: acceleration %u is beyond 255", accel);
	return checked_write(m, LM_MD22_REG_ACCEL, &v, 1);
}

int lm_md22_set_speeds(lm_md22 *m, int level1, int level2)
{
	uint8_t v[2];

	if (level1 < -128 || level1 > 127 || level2 < -128 || level2 > 127)
		return lm_error_set(LM_ERANGE, "md22: speed levels are -128..127, not %d and %d",
				    level1, level2);
	v[0] = lm_md22_encode(m->mode, level1);
	v[1] = lm_md22_encode(m->mode, level2);
	return checked_write(m, LM_MD22_REG_SPEED1, v, 2);
}

int lm_md22_stop(lm_md22 *m)
{
	return lm_md22_set_speeds(m, 0, 0);
}

int lm_md22_read_regs(lm_md22 *m, uint8_t regs[LM_MD22_NREGS])
{
	int rc;

	if ((rc = lm_i2c_read(m->bus, m->addr, 0, regs, LM_MD22_NREGS)) < 0)
		return rc;
	if (regs[LM_MD22_REG_MODE] <= LM_MD22_MODE_SIGNED_TURN)
		m->mode = (lm_md22_mode)regs[LM_MD22_REG_MODE];
	return 0;
}

int lm_md22_read_speeds(lm_md22 *m, int *level1, int *level2)
{
	uint8_t v[2];
	int rc;

	if ((rc = lm_i2c_read(m->bus, m->addr, LM_MD22_REG_SPEED1, v, 2)) < 0)
		return rc;
	*level1 = lm_md22_decode(m->mode, v[0]);
	*level2 = lm_md22_decode(m->mode, v[1]);
	return 0;
}
