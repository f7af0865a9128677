/*
 * The Linux i2c-dev backend. Transfers are SMBus byte-data and I2C-block
 * calls through libi2c: they are the MD22's own transactions (register,
 * then data; register, repeated start, read), and unlike plain
 * read()/write() or I2C_RDWR they also work on SMBus-only adapters, the
 * i2c-stub test module among them. Multi-byte transfers fall back to one
 * byte-data transfer per register when the adapter has no I2C-block
 * support.
 */
#include "config.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <i2c/smbus.h>

#include "lasmap/errors.h"
#include "lm-i2c.h"

typedef struct linux_bus {
	int fd;
	unsigned long funcs;
	int addr;            /* address last given to I2C_SLAVE, -1 if none */
	char path[200];
} linux_bus;

static int fail_errno(const linux_bus *b, int err, unsigned addr,
		      unsigned reg, const char *what)
{
	int code = lm_i2c_status_from_errno(err);
	const char *hint = "";

	if (code == LM_ENODEV)
		hint = " (no device acknowledged: check wiring, power and address switches)";
	return lm_error_set(code, "%s: %s register %u at 0x%02X: %s%s", b->path,
			    what, reg, addr, strerror(err), hint);
}

static int select_addr(linux_bus *b, unsigned addr)
{
	if (b->addr == (int)addr)
		return 0;
	if (ioctl(b->fd, I2C_SLAVE, (unsigned long)addr) < 0) {
		int err = errno;

		if (err == EBUSY)
			return lm_error_set(LM_EBUSY, "%s: address 0x%02X is claimed by a kernel driver",
					    b->path, addr);
		return lm_error_set(lm_i2c_status_from_errno(err), "%s: cannot select address 0x%02X: %s",
				    b->path, addr, strerror(err));
	}
	b->addr = (int)addr;
	return 0;
}

static int linux_write(void *ctx, unsigned addr, unsigned reg,
		       const uint8_t *data, size_t n)
{
	linux_bus *b = ctx;
	size_t i;
	int rc;

	if ((rc = select_addr(b, addr)) < 0)
		return rc;
	if (n > 1 && (b->funcs & I2C_FUNC_SMBUS_WRITE_I2C_BLOCK)) {
		rc = i2c_smbus_write_i2c_block_data(b->fd, (uint8_t)reg, (uint8_t)n, data);
		return rc < 0 ? fail_errno(b, -rc, addr, reg, "writing") : 0;
	}
	for (i = 0; i < n; i++) {
		rc = i2c_smbus_write_byte_data(b->fd, (uint8_t)(reg + i), data[i]);
		if (rc < 0)
			return fail_errno(b, -rc, addr, (unsigned)(reg + i), "writing");
	}
	return 0;
}

static int linux_read(void *ctx, unsigned addr, unsigned reg, uint8_t *data,
		      size_t n)
{
	linux_bus *b = ctx;
	size_t i;
	int rc;

	if ((rc = select_addr(b, addr)) < 0)
		return rc;
	if (n > 1 && (b->funcs & I2C_FUNC_SMBUS_READ_I2C_BLOCK)) {
		rc = i2c_smbus_read_i2c_block_data(b->fd, (uint8_t)reg, (uint8_t)n, data);
		if (rc < 0)
			return fail_errno(b, -rc, addr, reg, "reading");
		if ((size_t)rc != n)
			return lm_error_set(LM_EPROTO, "%s: reading register %u at 0x%02X: %d bytes instead of %zu",
					    b->path, reg, addr, rc, n);
		return 0;
	}
	for (i = 0; i < n; i++) {
		rc = i2c_smbus_read_byte_data(b->fd, (uint8_t)(reg + i));
		if (rc < 0)
			return fail_errno(b, -rc, addr, (unsigned)(reg + i), "reading");
		data[i] = (uint8_t)rc;
	}
	return 0;
}

static void linux_close(void *ctx)
{
	linux_bus *b = ctx;

	close(b->fd);
	free(b);
}

static const lm_i2c_ops linux_ops = { linux_write, linux_read, linux_close };

static int open_error(const char *path, int err)
{
	if (err == ENOENT || err == ENODEV || err == ENXIO)
		return lm_error_set(LM_ENODEV, "%s: %s (is the i2c-dev module loaded? "
				    "'modprobe i2c-dev'; 'ls /dev/i2c-*' lists the adapters)",
				    path, strerror(err));
	if (err == EACCES || err == EPERM)
		return lm_error_set(LM_EIO, "%s: %s (add the user to the 'i2c' group, "
				    "see docs/hardware.md)", path, strerror(err));
	return lm_error_set(LM_EIO, "%s: %s", path, strerror(err));
}

int lm_i2c_open_linux(lm_i2c_bus **out, const char *path)
{
	linux_bus *b;
	int rc;

	if (!out || !path || !*path)
		return lm_error_set(LM_EINVAL, "i2c: no device path");
	if (strlen(path) >= sizeof(b->path))
		return lm_error_set(LM_EINVAL, "i2c: device path too long");
	b = calloc(1, sizeof(*b));
	if (!b)
		return lm_error_set(LM_ENOMEM, "out of memory");
	strcpy(b->path, path);
	b->addr = -1;
	b->fd = open(path, O_RDWR | O_CLOEXEC);
	if (b->fd < 0) {
		rc = open_error(path, errno);
		free(b);
		return rc;
	}
	if (ioctl(b->fd, I2C_FUNCS, &b->funcs) < 0) {
		rc = lm_error_set(LM_EUNSUPPORTED, "%s: not an I2C adapter (I2C_FUNCS: %s)",
				  path, strerror(errno));
		linux_close(b);
		return rc;
	}
	if ((b->funcs & I2C_FUNC_SMBUS_BYTE_DATA) != I2C_FUNC_SMBUS_BYTE_DATA) {
		rc = lm_error_set(LM_EUNSUPPORTED, "%s: the adapter cannot do SMBus byte-data transfers",
				  path);
		linux_close(b);
		return rc;
	}
	if ((rc = lm_i2c_new(out, &linux_ops, b, path)) < 0)
		linux_close(b);
	return rc;
}
