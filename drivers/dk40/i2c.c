/* The bus object: address and length checks, locking, errno mapping.
 * The transfers themselves are the backends' (i2c-linux.c, md22-sim.c). */
#include "config.h"

#include <errno.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "i2c-private.h"

struct lm_i2c_bus {
	const lm_i2c_ops *ops;
	void *ctx;
	char *name;
	pthread_mutex_t lock;
};

int lm_i2c_new(lm_i2c_bus **out, const lm_i2c_ops *ops, void *ctx,
	       const char *name)
{
	lm_i2c_bus *bus;

	if (!out || !ops || !ops->write || !ops->read || !name)
		return lm_error_set(LM_EINVAL, "i2c: a bus needs read and write operations and a name");
	bus = calloc(1, sizeof(*bus));
	if (!bus || !(bus->name = strdup(name))) {
		free(bus);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	bus->ops = ops;
	bus->ctx = ctx;
	pthread_mutex_init(&bus->lock, NULL);
	*out = bus;
	return 0;
}

void lm_i2c_free(lm_i2c_bus *bus)
{
	if (!bus)
		return;
	if (bus->ops->close)
		bus->ops->close(bus->ctx);
	pthread_mutex_destroy(&bus->lock);
	free(bus->name);
	free(bus);
}

const char *lm_i2c_name(const lm_i2c_bus *bus)
{
	return bus->name;
}

void *lm__i2c_ctx(lm_i2c_bus *bus, const lm_i2c_ops *ops)
{
	return bus && bus->ops == ops ? bus->ctx : NULL;
}

int lm_i2c_check_address(unsigned addr)
{
	if (addr > 0xFF)
		return lm_error_set(LM_EINVAL, "i2c: address 0x%X is not an I2C address (7-bit, 0x08-0x77)",
				    addr);
	if (addr > 0x7F)
		return lm_error_set(LM_EINVAL,
				    "i2c: 0x%02X is an 8-bit address (as in Devantech's documents); "
				    "use the 7-bit form 0x%02X", addr, addr >> 1);
	if (addr < 0x08 || addr > 0x77)
		return lm_error_set(LM_EINVAL, "i2c: address 0x%02X is reserved by the I2C specification "
				    "(devices use 0x08-0x77)", addr);
	return 0;
}

static int check_xfer(const lm_i2c_bus *bus, unsigned addr, unsigned reg,
		      const void *data, size_t n)
{
	int rc;

	if (!bus || !data)
		return lm_error_set(LM_EINVAL, "i2c: no bus or no buffer");
	if ((rc = lm_i2c_check_address(addr)) < 0)
		return rc;
	if (reg > 0xFF)
		return lm_error_set(LM_EINVAL, "%s: register %u is beyond 255", bus->name, reg);
	if (n == 0 || n > LM_I2C_MAX_XFER)
		return lm_error_set(LM_EINVAL, "%s: a transfer carries 1 to %d bytes, not %zu",
				    bus->name, LM_I2C_MAX_XFER, n);
	return 0;
}

int lm_i2c_write(lm_i2c_bus *bus, unsigned addr, unsigned reg,
		 const uint8_t *data, size_t n)
{
	int rc;

	if ((rc = check_xfer(bus, addr, reg, data, n)) < 0)
		return rc;
	pthread_mutex_lock(&bus->lock);
	rc = bus->ops->write(bus->ctx, addr, reg, data, n);
	pthread_mutex_unlock(&bus->lock);
	return rc < 0 ? rc : 0;
}

int lm_i2c_write_byte(lm_i2c_bus *bus, unsigned addr, unsigned reg,
		      uint8_t value)
{
	return lm_i2c_write(bus, addr, reg, &value, 1);
}

int lm_i2c_read(lm_i2c_bus *bus, unsigned addr, unsigned reg, uint8_t *data,
		size_t n)
{
	uint8_t buf[LM_I2C_MAX_XFER];
	int rc;

	if ((rc = check_xfer(bus, addr, reg, data, n)) < 0)
		return rc;
	pthread_mutex_lock(&bus->lock);
	rc = bus->ops->read(bus->ctx, addr, reg, buf, n);
	pthread_mutex_unlock(&bus->lock);
	if (rc < 0)
		return rc;
	memcpy(data, buf, n);
	return 0;
}

int lm_i2c_read_byte(lm_i2c_bus *bus, unsigned addr, unsigned reg,
		     uint8_t *out)
{
	return lm_i2c_read(bus, addr, reg, out, 1);
}

int lm_i2c_status_from_errno(int err)
{
	switch (err) {
	case ENXIO:
	case ENODEV:
		return LM_ENODEV;
	case EREMOTEIO:
		return LM_EPROTO;
	case ETIMEDOUT:
		return LM_ETIMEOUT;
	case EBUSY:
		return LM_EBUSY;
	case EOPNOTSUPP:
		return LM_EUNSUPPORTED;
	default:
		return LM_EIO;
	}
}
