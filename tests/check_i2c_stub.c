/* The Linux i2c-dev backend against the kernel's i2c-stub module, a plain
 * register file at 0x58 (not an MD22: no read-only registers, no ramp),
 * so every check writes what it reads back. Run by tests/i2c-stub.sh,
 * which finds or loads the module and passes the adapter's node in
 * LASMAP_I2C_STUB_DEV. */
#include "config.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lasmap.h>

#include "lm-drive.h"
#include "lm-i2c.h"
#include "lm-md22.h"
#include "test-util.h"

static const char *dev;

static lm_i2c_bus *open_bus(void)
{
	lm_i2c_bus *bus = NULL;
	int rc = lm_i2c_open_linux(&bus, dev);

	ck_assert_msg(rc == 0, "%s: %s", dev, lm_error_detail());
	return bus;
}

START_TEST(test_registers)
{
	lm_i2c_bus *bus = open_bus();
	uint8_t regs[4], b = 0;
	unsigned rev = 0;
	lm_md22 *m;

	ck_assert_int_eq(lm_md22_new(&m, bus, 0x58), 0);
	/* The stub's register 7 is writable: plant a revision and probe. */
	ck_assert_int_eq(lm_i2c_write_byte(bus, 0x58, LM_MD22_REG_REVISION, 11), 0);
	ck_assert_int_eq(lm_md22_probe(m, &rev), 0);
	ck_assert_uint_eq(rev, 11);
	ck_assert_int_eq(lm_md22_set_mode(m, LM_MD22_MODE_SIGNED), 0);
	ck_assert_int_eq(lm_i2c_read_byte(bus, 0x58, 0, &b), 0);
	ck_assert_uint_eq(b, 1);
	ck_assert_int_eq(lm_md22_set_accel(m, 33), 0);
	ck_assert_int_eq(lm_md22_set_speeds(m, 100, -100), 0);
	ck_assert_int_eq(lm_i2c_read(bus, 0x58, 0, regs, 4), 0);
	ck_assert_uint_eq(regs[0], 1);
	ck_assert_uint_eq(regs[1], 100);
	ck_assert_uint_eq(regs[2], 156);
	ck_assert_uint_eq(regs[3], 33);
	ck_assert_int_eq(lm_md22_stop(m), 0);
	ck_assert_int_eq(lm_i2c_read(bus, 0x58, 1, regs, 2), 0);
	ck_assert_uint_eq(regs[0], 0);
	ck_assert_uint_eq(regs[1], 0);
	ck_assert_int_eq(lm_md22_set_mode(m, LM_MD22_MODE_UNSIGNED), 0);
	ck_assert_int_eq(lm_md22_stop(m), 0);
	ck_assert_int_eq(lm_i2c_read(bus, 0x58, 1, regs, 2), 0);
	ck_assert_uint_eq(regs[0], 128);
	lm_md22_free(m);
	lm_i2c_free(bus);
}
END_TEST

START_TEST(test_absent_address)
{
	lm_i2c_bus *bus = open_bus();
	lm_md22 *m;
	uint8_t b = 0x77;

	/* Only 0x58 lives on the stub: 0x5B does not acknowledge. */
	ck_assert_int_eq(lm_md22_new(&m, bus, 0x5B), 0);
	ck_assert_int_eq(lm_md22_probe(m, NULL), LM_ENODEV);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), dev));
	ck_assert_int_eq(lm_i2c_read_byte(bus, 0x5B, 0, &b), LM_ENODEV);
	ck_assert_uint_eq(b, 0x77);
	ck_assert_int_eq(lm_i2c_read_byte(bus, 0xB0, 0, &b), LM_EINVAL);
	lm_md22_free(m);
	lm_i2c_free(bus);
}
END_TEST

START_TEST(test_drive_and_deadman)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	struct timespec pause = { 0, 300 * 1000000L };
	lm_i2c_bus *bus = open_bus();
	lm_drive_status ds;
	lm_drive *d;
	lm_md22 *m;
	uint8_t regs[2];

	o.deadman_ms = 100;
	ck_assert_int_eq(lm_i2c_write_byte(bus, 0x58, LM_MD22_REG_REVISION, 9), 0);
	ck_assert_int_eq(lm_md22_new(&m, bus, 0x58), 0);
	ck_assert_int_eq(lm_drive_new(&d, m, &o), 0);
	ck_assert_int_eq(lm_drive_pad(d, LM_DRIVE_PAD_FORWARD_RIGHT, 50.0), 0);
	ck_assert_int_eq(lm_i2c_read(bus, 0x58, 1, regs, 2), 0);
	ck_assert_uint_eq(regs[0], 192);
	ck_assert_uint_eq(regs[1], 160);
	nanosleep(&pause, NULL);
	ck_assert_int_eq(lm_i2c_read(bus, 0x58, 1, regs, 2), 0);
	ck_assert_uint_eq(regs[0], 128);
	ck_assert_uint_eq(regs[1], 128);
	lm_drive_get_status(d, &ds);
	ck_assert_uint_eq(ds.deadman_stops, 1);
	ck_assert_int_eq(lm_drive_velocity(d, -0.25, 0.0), 0);
	ck_assert_int_eq(lm_i2c_read(bus, 0x58, 1, regs, 2), 0);
	ck_assert_uint_eq(regs[0], 64);
	lm_drive_free(d);
	ck_assert_int_eq(lm_i2c_read(bus, 0x58, 1, regs, 2), 0);
	ck_assert_uint_eq(regs[0], 128);
	lm_md22_free(m);
	lm_i2c_free(bus);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("i2c_stub");
	TCase *tc = tcase_create("linux");

	dev = getenv("LASMAP_I2C_STUB_DEV");
	if (!dev || !*dev) {
		printf("linux-bus: skipped: LASMAP_I2C_STUB_DEV is not set "
		       "(run tests/i2c-stub.sh, which finds or loads i2c-stub)\n");
		return 77;
	}
	printf("linux-bus: testing the i2c-dev backend on %s\n", dev);
	tcase_add_test(tc, test_registers);
	tcase_add_test(tc, test_absent_address);
	tcase_add_test(tc, test_drive_and_deadman);
	suite_add_tcase(s, tc);
	return tu_run(s);
}
