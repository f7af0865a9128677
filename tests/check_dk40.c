/* drivers/dk40 on the simulated bus: addresses, the MD22 registers and
 * modes, the acceleration ramp, pad and velocity commands, the deadman,
 * stop on error and on close; and the Linux backend's refusals. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lasmap.h>

#include "lm-drive.h"
#include "lm-i2c.h"
#include "lm-md22-sim.h"
#include "lm-md22.h"
#include "test-util.h"

/* ------------------------------------------------------------ fixtures */

/* A clock the ramp tests move by hand. */
static int64_t fake_now;

static int64_t fake_clock(void *ctx)
{
	(void)ctx;
	return fake_now;
}

typedef struct rig {
	lm_i2c_bus *bus;
	lm_md22_sim *sim;
	lm_md22 *md22;
	lm_drive *drive;
} rig;

/* A simulated MD22 at 0x58 on a simulated bus; @p fake selects the hand
 * clock. */
static void rig_open(rig *r, int fake)
{
	lm_md22_sim_options so = LM_MD22_SIM_OPTIONS_INIT;

	memset(r, 0, sizeof(*r));
	if (fake) {
		fake_now = 1000000000;
		so.clock = fake_clock;
	}
	ck_assert_int_eq(lm_md22_sim_new(&r->sim, &so), 0);
	ck_assert_int_eq(lm_i2c_open_sim(&r->bus, "sim"), 0);
	ck_assert_int_eq(lm_i2c_sim_attach(r->bus, 0x58, r->sim), 0);
	ck_assert_int_eq(lm_md22_new(&r->md22, r->bus, 0x58), 0);
}

static void rig_drive(rig *r, const lm_drive_options *opt)
{
	int rc = lm_drive_new(&r->drive, r->md22, opt);

	ck_assert_msg(rc == 0, "lm_drive_new: %s", lm_error_detail());
}

static void rig_close(rig *r)
{
	lm_drive_free(r->drive);
	lm_md22_free(r->md22);
	lm_i2c_free(r->bus);
	lm_md22_sim_free(r->sim);
}

static lm_md22_sim_state sim_state(rig *r)
{
	lm_md22_sim_state st;

	lm_md22_sim_state_get(r->sim, &st);
	return st;
}

static double mono_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_ms(int ms)
{
	struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000L };

	nanosleep(&ts, NULL);
}

/* ------------------------------------------------------------ i2c */

START_TEST(test_address_forms)
{
	ck_assert_int_eq(lm_i2c_check_address(0x58), 0);
	ck_assert_int_eq(lm_i2c_check_address(0x5F), 0);
	/* Devantech's 8-bit form: refused, with the 7-bit value to use. */
	ck_assert_int_eq(lm_i2c_check_address(0xB0), LM_EINVAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "8-bit"));
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "0x58"));
	ck_assert_int_eq(lm_i2c_check_address(0xBE), LM_EINVAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "0x5F"));
	ck_assert_int_eq(lm_i2c_check_address(0x03), LM_EINVAL);
	ck_assert_int_eq(lm_i2c_check_address(0x78), LM_EINVAL);
	ck_assert_int_eq(lm_i2c_check_address(0x1B0), LM_EINVAL);
}
END_TEST

START_TEST(test_md22_address_range)
{
	lm_i2c_bus *bus;
	lm_md22 *m = (lm_md22 *)0x1;

	ck_assert_int_eq(lm_i2c_open_sim(&bus, "sim"), 0);
	ck_assert_int_eq(lm_md22_new(&m, bus, 0xB0), LM_EINVAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "use the 7-bit form 0x58"));
	ck_assert_int_eq(lm_md22_new(&m, bus, 0x50), LM_EINVAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "0x58-0x5F"));
	ck_assert_int_eq(lm_md22_check_address(0x60), LM_EINVAL);
	ck_assert_int_eq(lm_md22_check_address(0xBC), LM_EINVAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "0x5E"));
	ck_assert_int_eq(lm_md22_check_address(0x5C), 0);
	ck_assert_ptr_eq(m, (lm_md22 *)0x1);
	ck_assert_int_eq(lm_md22_new(&m, bus, 0x5F), 0);
	ck_assert_uint_eq(lm_md22_address(m), 0x5F);
	lm_md22_free(m);
	lm_i2c_free(bus);
}
END_TEST

START_TEST(test_sim_bus_transfers)
{
	rig r;
	uint8_t buf[LM_I2C_MAX_XFER + 1] = { 0 }, b = 0xEE;
	lm_md22_sim *other;

	rig_open(&r, 0);
	/* Nobody at 0x59: no acknowledge, and the buffer is untouched. */
	ck_assert_int_eq(lm_i2c_read_byte(r.bus, 0x59, 7, &b), LM_ENODEV);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "0x59"));
	ck_assert_uint_eq(b, 0xEE);
	ck_assert_int_eq(lm_i2c_write(r.bus, 0x58, 1, buf, 0), LM_EINVAL);
	ck_assert_int_eq(lm_i2c_write(r.bus, 0x58, 1, buf, LM_I2C_MAX_XFER + 1), LM_EINVAL);
	ck_assert_int_eq(lm_i2c_write(r.bus, 0x58, 256, buf, 1), LM_EINVAL);
	ck_assert_int_eq(lm_i2c_read(r.bus, 0xB0, 0, buf, 1), LM_EINVAL);
	/* Attaching: the address must be 7-bit and free. */
	ck_assert_int_eq(lm_md22_sim_new(&other, NULL), 0);
	ck_assert_int_eq(lm_i2c_sim_attach(r.bus, 0x58, other), LM_EBUSY);
	ck_assert_int_eq(lm_i2c_sim_attach(r.bus, 0xB2, other), LM_EINVAL);
	ck_assert_int_eq(lm_i2c_sim_attach(r.bus, 0x59, other), 0);
	ck_assert_int_eq(lm_i2c_read_byte(r.bus, 0x59, 7, &b), 0);
	ck_assert_uint_eq(b, 9);
	ck_assert_str_eq(lm_i2c_name(r.bus), "sim");
	rig_close(&r);
	lm_md22_sim_free(other);
}
END_TEST

/* ------------------------------------------------------------ md22 */

START_TEST(test_encode_decode)
{
	int lv;

	ck_assert_uint_eq(lm_md22_encode(LM_MD22_MODE_UNSIGNED, 0), 128);
	ck_assert_uint_eq(lm_md22_encode(LM_MD22_MODE_UNSIGNED, -128), 0);
	ck_assert_uint_eq(lm_md22_encode(LM_MD22_MODE_UNSIGNED, 127), 255);
	ck_assert_uint_eq(lm_md22_encode(LM_MD22_MODE_SIGNED, 0), 0);
	ck_assert_uint_eq(lm_md22_encode(LM_MD22_MODE_SIGNED, -1), 0xFF);
	ck_assert_uint_eq(lm_md22_encode(LM_MD22_MODE_SIGNED, -128), 0x80);
	ck_assert_uint_eq(lm_md22_encode(LM_MD22_MODE_SIGNED_TURN, 5), 5);
	ck_assert_uint_eq(lm_md22_encode(LM_MD22_MODE_UNSIGNED, 400), 255);
	for (lv = -128; lv <= 127; lv++) {
		ck_assert_int_eq(lm_md22_decode(LM_MD22_MODE_UNSIGNED,
						lm_md22_encode(LM_MD22_MODE_UNSIGNED, lv)), lv);
		ck_assert_int_eq(lm_md22_decode(LM_MD22_MODE_SIGNED,
						lm_md22_encode(LM_MD22_MODE_SIGNED, lv)), lv);
	}
}
END_TEST

START_TEST(test_probe_and_registers)
{
	rig r;
	unsigned rev = 0;
	uint8_t regs[LM_MD22_NREGS], junk[3] = { 1, 2, 3 }, seven = 0x55;
	lm_md22_sim_state st;

	rig_open(&r, 0);
	ck_assert_int_eq(lm_md22_probe(r.md22, &rev), 0);
	ck_assert_uint_eq(rev, 9);
	/* Power-up: mode 0, both speeds at stop (128), acceleration 0. */
	ck_assert_int_eq(lm_md22_read_regs(r.md22, regs), 0);
	ck_assert_uint_eq(regs[0], 0);
	ck_assert_uint_eq(regs[1], 128);
	ck_assert_uint_eq(regs[2], 128);
	ck_assert_uint_eq(regs[3], 0);
	/* 4-6 read 0 and ignore writes; 7 is read only. */
	ck_assert_int_eq(lm_i2c_write(r.bus, 0x58, 4, junk, 3), 0);
	ck_assert_int_eq(lm_i2c_write(r.bus, 0x58, 7, &seven, 1), 0);
	ck_assert_int_eq(lm_md22_read_regs(r.md22, regs), 0);
	ck_assert_uint_eq(regs[4] | regs[5] | regs[6], 0);
	ck_assert_uint_eq(regs[7], 9);
	/* One transfer writes both speeds (auto-increment). */
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 64, -64), 0);
	st = sim_state(&r);
	ck_assert_uint_eq(st.reg[1], 192);
	ck_assert_uint_eq(st.reg[2], 64);
	ck_assert_int_eq(lm_md22_stop(r.md22), 0);
	st = sim_state(&r);
	ck_assert_uint_eq(st.reg[1], 128);
	ck_assert_uint_eq(st.reg[2], 128);
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 128, 0), LM_ERANGE);
	ck_assert_int_eq(lm_md22_set_accel(r.md22, 256), LM_ERANGE);
	ck_assert_int_eq(lm_md22_set_accel(r.md22, 200), 0);
	ck_assert_uint_eq(sim_state(&r).reg[3], 200);
	rig_close(&r);
}
END_TEST

START_TEST(test_modes)
{
	rig r;
	lm_md22_sim_state st;
	int l1 = 99, l2 = 99;

	rig_open(&r, 0);
	/* Mode 1: signed bytes, 0 is stop. */
	ck_assert_int_eq(lm_md22_set_mode(r.md22, LM_MD22_MODE_SIGNED), 0);
	ck_assert_int_eq(lm_md22_get_mode(r.md22), LM_MD22_MODE_SIGNED);
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 100, -100), 0);
	st = sim_state(&r);
	ck_assert_uint_eq(st.reg[0], 1);
	ck_assert_uint_eq(st.reg[1], 100);
	ck_assert_uint_eq(st.reg[2], 156); /* -100 as a byte */
	ck_assert_int_eq(st.target[0], 100);
	ck_assert_int_eq(st.target[1], -100);
	ck_assert_int_eq(lm_md22_read_speeds(r.md22, &l1, &l2), 0);
	ck_assert_int_eq(l1, 100);
	ck_assert_int_eq(l2, -100);
	ck_assert_int_eq(lm_md22_stop(r.md22), 0);
	st = sim_state(&r);
	ck_assert_uint_eq(st.reg[1], 0);
	ck_assert_uint_eq(st.reg[2], 0);
	/* Mode 2: speed and turn, unsigned; channel 1 = speed - turn. */
	ck_assert_int_eq(lm_md22_set_mode(r.md22, LM_MD22_MODE_UNSIGNED_TURN), 0);
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 60, 20), 0);
	st = sim_state(&r);
	ck_assert_uint_eq(st.reg[1], 188);
	ck_assert_uint_eq(st.reg[2], 148);
	ck_assert_int_eq(st.target[0], 40);
	ck_assert_int_eq(st.target[1], 80);
	/* Mode 3: signed; the mix is clipped to the output range. */
	ck_assert_int_eq(lm_md22_set_mode(r.md22, LM_MD22_MODE_SIGNED_TURN), 0);
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 100, 60), 0);
	st = sim_state(&r);
	ck_assert_int_eq(st.target[0], 40);
	ck_assert_int_eq(st.target[1], 127);
	ck_assert_int_eq(lm_md22_stop(r.md22), 0);
	st = sim_state(&r);
	ck_assert_int_eq(st.target[0], 0);
	ck_assert_int_eq(st.target[1], 0);
	ck_assert_int_eq(lm_md22_set_mode(r.md22, (lm_md22_mode)4), LM_EINVAL);
	/* A mode byte the device ignores is caught by the read-back. */
	ck_assert_int_eq(lm_i2c_write_byte(r.bus, 0x58, 0, 9), 0);
	ck_assert_uint_eq(sim_state(&r).reg[0], 3);
	rig_close(&r);
}
END_TEST

START_TEST(test_write_checked)
{
	rig r;
	unsigned long before;

	rig_open(&r, 0);
	/* The first write is dropped (the MD22's power-up quirk): the
	 * read-back sees it and the retry lands. */
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_DROP, 0, 1);
	ck_assert_int_eq(lm_md22_set_mode(r.md22, LM_MD22_MODE_SIGNED), 0);
	ck_assert_uint_eq(sim_state(&r).reg[0], 1);
	ck_assert_uint_eq(lm_md22_sim_faults_shown(r.sim), 1);
	/* Every write dropped: reported, not ignored. */
	before = lm_md22_sim_faults_shown(r.sim);
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_DROP, 0, -1);
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 10, 20), LM_EPROTO);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "reads 0x80 after writing 0x0A"));
	ck_assert_uint_gt(lm_md22_sim_faults_shown(r.sim), before);
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_NONE, 0, 0);
	rig_close(&r);
}
END_TEST

START_TEST(test_error_paths)
{
	rig r;
	unsigned rev = 77;
	uint8_t regs[LM_MD22_NREGS];
	lm_i2c_bus *empty;
	lm_md22 *ghost;

	rig_open(&r, 0);
	/* NAK of a data byte. */
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_NAK, 0, 1);
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 10, 10), LM_EPROTO);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "NAK"));
	/* A bus error on the read-back half of a checked write. */
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_BUS, 1, 1);
	ck_assert_int_eq(lm_md22_set_accel(r.md22, 5), LM_EIO);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "bus error"));
	/* The device goes away. */
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_ABSENT, 0, -1);
	ck_assert_int_eq(lm_md22_probe(r.md22, &rev), LM_ENODEV);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "no MD22 answers at 0x58"));
	ck_assert_uint_eq(rev, 77);
	ck_assert_int_eq(lm_md22_read_regs(r.md22, regs), LM_ENODEV);
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_NONE, 0, 0);
	ck_assert_int_eq(lm_md22_probe(r.md22, &rev), 0);
	/* Nothing on the bus at all. */
	ck_assert_int_eq(lm_i2c_open_sim(&empty, "empty"), 0);
	ck_assert_int_eq(lm_md22_new(&ghost, empty, 0x5A), 0);
	ck_assert_int_eq(lm_md22_probe(ghost, NULL), LM_ENODEV);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "empty"));
	ck_assert_int_eq(lm_md22_stop(ghost), LM_ENODEV);
	lm_md22_free(ghost);
	lm_i2c_free(empty);
	rig_close(&r);
}
END_TEST

/* ------------------------------------------------------------ ramp */

START_TEST(test_ramp_timing)
{
	rig r;
	lm_md22_sim_state st;
	const int64_t step = 10 * 64000; /* accel 10: 640 us per step */

	rig_open(&r, 1);
	ck_assert_int_eq(lm_md22_set_accel(r.md22, 10), 0);
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 64, -32), 0);
	st = sim_state(&r);
	ck_assert_int_eq(st.level[0], 0);
	ck_assert_int_eq(st.target[0], 64);
	fake_now += step - 1;              /* not yet one step */
	ck_assert_int_eq(sim_state(&r).level[0], 0);
	fake_now += 1;
	ck_assert_int_eq(sim_state(&r).level[0], 1);
	ck_assert_int_eq(sim_state(&r).level[1], -1);
	fake_now += 31 * step;             /* 32 steps in all */
	st = sim_state(&r);
	ck_assert_int_eq(st.level[0], 32);
	ck_assert_int_eq(st.level[1], -32); /* channel 2 arrived, stays */
	ck_assert_double_eq_tol(st.output[0], 0.25, 1e-12);
	fake_now += 100 * step;
	ck_assert_int_eq(sim_state(&r).level[0], 64);
	/* Reverse mid-way: 64 -> -64 is 128 steps at the new rate. */
	ck_assert_int_eq(lm_md22_set_accel(r.md22, 255), 0);
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, -64, -32), 0);
	fake_now += 64 * (int64_t)255 * 64000;
	ck_assert_int_eq(sim_state(&r).level[0], 0);
	fake_now += 64 * (int64_t)255 * 64000;
	ck_assert_int_eq(sim_state(&r).level[0], -64);
	/* Full swing at 255: 255 steps of 16.32 ms, about 4.16 s. */
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, -128, -128), 0);
	fake_now += 64 * (int64_t)255 * 64000;
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 127, 127), 0);
	fake_now += 254 * (int64_t)255 * 64000;
	ck_assert_int_eq(sim_state(&r).level[0], 126);
	fake_now += (int64_t)255 * 64000;
	ck_assert_int_eq(sim_state(&r).level[0], 127);
	/* Acceleration 0: at once. */
	ck_assert_int_eq(lm_md22_set_accel(r.md22, 0), 0);
	ck_assert_int_eq(lm_md22_stop(r.md22), 0);
	ck_assert_int_eq(sim_state(&r).level[0], 0);
	rig_close(&r);
}
END_TEST

START_TEST(test_ramp_real_time)
{
	rig r;
	double t0, el, c1;
	int lv, most;

	rig_open(&r, 0);
	ck_assert_int_eq(lm_md22_set_accel(r.md22, 255), 0);
	t0 = mono_s();
	ck_assert_int_eq(lm_md22_set_speeds(r.md22, 127, 0), 0);
	sleep_ms(100);
	lm_md22_sim_output(r.sim, &c1, NULL);
	el = mono_s() - t0;
	lv = (int)lround(c1 * 128);
	/* Never faster than one step per 16.32 ms; a loaded machine may
	 * only make it look slower, never faster. */
	most = (int)(el / 0.01632) + 1;
	ck_assert_int_ge(lv, 4);
	ck_assert_int_le(lv, most);
	rig_close(&r);
}
END_TEST

/* ------------------------------------------------------------ drive */

/* Expected levels of each pad command at 50 %: p = 64, c p = 32. */
static const struct {
	lm_drive_pad_cmd cmd;
	int left, right;
} pad_table[] = {
	{ LM_DRIVE_PAD_STOP, 0, 0 },
	{ LM_DRIVE_PAD_FORWARD, 64, 64 },
	{ LM_DRIVE_PAD_BACK, -64, -64 },
	{ LM_DRIVE_PAD_FORWARD_LEFT, 32, 64 },
	{ LM_DRIVE_PAD_FORWARD_RIGHT, 64, 32 },
	{ LM_DRIVE_PAD_BACK_LEFT, -32, -64 },
	{ LM_DRIVE_PAD_BACK_RIGHT, -64, -32 },
	{ LM_DRIVE_PAD_SPIN_LEFT, -64, 64 },
	{ LM_DRIVE_PAD_SPIN_RIGHT, 64, -64 },
};

START_TEST(test_pad_commands)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	lm_drive_status ds;
	lm_md22_sim_state st;
	rig r;
	int el, er;

	/* Loop over both modes the drive runs in, and both wirings. */
	o.mode = (_i & 1) ? LM_MD22_MODE_SIGNED : LM_MD22_MODE_UNSIGNED;
	o.left_channel = (_i & 2) ? 2 : 1;
	rig_open(&r, 0);
	rig_drive(&r, &o);
	for (size_t k = 0; k < sizeof(pad_table) / sizeof(pad_table[0]); k++) {
		ck_assert_int_eq(lm_drive_pad(r.drive, pad_table[k].cmd, 50.0), 0);
		st = sim_state(&r);
		el = pad_table[k].left;
		er = pad_table[k].right;
		ck_assert_uint_eq(st.reg[0], (unsigned)o.mode);
		ck_assert_uint_eq(st.reg[o.left_channel], lm_md22_encode(o.mode, el));
		ck_assert_uint_eq(st.reg[3 - o.left_channel], lm_md22_encode(o.mode, er));
		ck_assert_uint_eq(st.reg[3], 20);
		lm_drive_get_status(r.drive, &ds);
		ck_assert_int_eq(ds.level_left, el);
		ck_assert_int_eq(ds.level_right, er);
		ck_assert_int_eq(ds.moving, el != 0 || er != 0);
	}
	/* Mode 0 bytes for the record: forward-left is 160 / 192. */
	if (_i == 0) {
		ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD_LEFT, 50.0), 0);
		ck_assert_uint_eq(sim_state(&r).reg[1], 160);
		ck_assert_uint_eq(sim_state(&r).reg[2], 192);
	}
	rig_close(&r);
}
END_TEST

START_TEST(test_pad_speed_scale)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	lm_drive_status ds;
	rig r;

	rig_open(&r, 0);
	rig_drive(&r, NULL);
	/* 100 % is maxmotorspeed 128, which the byte caps at 127. */
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD, 100.0), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 255);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_BACK, 100.0), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 0);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD, 250.0), 0);
	ck_assert_uint_eq(sim_state(&r).reg[2], 255);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD, 0.0), 0);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_int_eq(ds.moving, 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 128);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD, NAN), LM_EINVAL);
	ck_assert_int_eq(lm_drive_pad(r.drive, (lm_drive_pad_cmd)42, 10), LM_EINVAL);
	rig_close(&r);

	/* A speed limit of 0.5 caps every command; a curve keeps its shape. */
	o.speed_limit = 0.5;
	o.invert_right = 1;
	rig_open(&r, 0);
	rig_drive(&r, &o);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD_RIGHT, 100.0), 0);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_int_eq(ds.clamped, 1);
	ck_assert_double_eq_tol(ds.left, 0.5, 1e-12);
	ck_assert_double_eq_tol(ds.right, 0.25, 1e-12);
	ck_assert_uint_eq(sim_state(&r).reg[1], 192);
	ck_assert_uint_eq(sim_state(&r).reg[2], 96);  /* inverted side */
	ck_assert_int_eq(ds.level_right, -32);
	rig_close(&r);
}
END_TEST

START_TEST(test_velocity_commands)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT; /* b 0.40 m, vmax 0.50 m/s */
	lm_drive_status ds;
	rig r;

	rig_open(&r, 0);
	rig_drive(&r, &o);
	/* Straight at half the maximum: 0.5 x 128 = 64 on both sides. */
	ck_assert_int_eq(lm_drive_velocity(r.drive, 0.25, 0.0), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 192);
	ck_assert_uint_eq(sim_state(&r).reg[2], 192);
	/* Turning in place at 1 rad/s: wheels at -/+0.2 m/s = 0.4 -> 51. */
	ck_assert_int_eq(lm_drive_velocity(r.drive, 0.0, 1.0), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 128 - 51);
	ck_assert_uint_eq(sim_state(&r).reg[2], 128 + 51);
	/* An arc: left 0.15 m/s (38.4 -> 38), right 0.35 m/s (89.6 -> 90). */
	ck_assert_int_eq(lm_drive_velocity(r.drive, 0.25, 0.5), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 128 + 38);
	ck_assert_uint_eq(sim_state(&r).reg[2], 128 + 90);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_int_eq(ds.clamped, 0);
	ck_assert_double_eq_tol(ds.v_mps, 0.25, 1e-12);
	ck_assert_double_eq_tol(ds.w_radps, 0.5, 1e-12);
	/* Too fast: both wheels scaled down together, curvature kept. */
	ck_assert_int_eq(lm_drive_velocity(r.drive, 0.5, 2.5), 0);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_int_eq(ds.clamped, 1);
	ck_assert_double_eq_tol(ds.left, 0.0, 1e-12);
	ck_assert_double_eq_tol(ds.right, 1.0, 1e-12);
	ck_assert_double_eq_tol(ds.v_mps / ds.w_radps, 0.5 / 2.5, 1e-12);
	ck_assert_uint_eq(sim_state(&r).reg[2], 255);
	ck_assert_int_eq(lm_drive_velocity(r.drive, -2.0, 0.0), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 0);
	ck_assert_int_eq(lm_drive_velocity(r.drive, INFINITY, 0.0), LM_EINVAL);
	ck_assert_int_eq(lm_drive_stop(r.drive), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 128);
	rig_close(&r);
}
END_TEST

START_TEST(test_kinematics_roundtrip)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	double v, w, l, r, v2, w2;
	int clamped, i, n_clamped = 0;

	tu_seed(7);
	o.wheel_base_m = 0.55;
	o.max_wheel_speed_mps = 0.8;
	for (i = 0; i < 1000; i++) {
		v = tu_uniform(-1.0, 1.0);
		w = tu_uniform(-3.0, 3.0);
		ck_assert_int_eq(lm_drive_velocity_wheels(&o, v, w, &l, &r, &clamped), 0);
		ck_assert(fabs(l) <= 1.0 + 1e-12 && fabs(r) <= 1.0 + 1e-12);
		lm_drive_wheels_velocity(&o, l, r, &v2, &w2);
		if (!clamped) {
			ck_assert_double_eq_tol(v2, v, 1e-12);
			ck_assert_double_eq_tol(w2, w, 1e-12);
		} else {
			/* Same direction of travel and of turn, slower. */
			n_clamped++;
			ck_assert(fabs(v2 * w - w2 * v) < 1e-9);
			ck_assert(fabs(v2) <= fabs(v) + 1e-12);
		}
	}
	ck_assert_int_gt(n_clamped, 0);
	ck_assert_int_lt(n_clamped, 1000);
	ck_assert_int_eq(lm_drive_level(0.5), 64);
	ck_assert_int_eq(lm_drive_level(1.0), 127);
	ck_assert_int_eq(lm_drive_level(-1.0), -128);
	ck_assert_int_eq(lm_drive_level(-0.25), -32);
}
END_TEST

START_TEST(test_pad_names)
{
	lm_drive_pad_cmd c = LM_DRIVE_PAD_STOP;
	int i;

	for (i = 0; i < LM_DRIVE_PAD_COUNT; i++) {
		ck_assert_int_eq(lm_drive_pad_parse(lm_drive_pad_name((lm_drive_pad_cmd)i), &c), 0);
		ck_assert_int_eq(c, i);
	}
	ck_assert_int_eq(lm_drive_pad_parse("palante", &c), 0);
	ck_assert_int_eq(c, LM_DRIVE_PAD_FORWARD);
	ck_assert_int_eq(lm_drive_pad_parse("turnover_right", &c), 0);
	ck_assert_int_eq(c, LM_DRIVE_PAD_SPIN_RIGHT);
	ck_assert_int_eq(lm_drive_pad_parse("quieto_parao", &c), 0);
	ck_assert_int_eq(c, LM_DRIVE_PAD_STOP);
	ck_assert_int_eq(lm_drive_pad_parse("sideways", &c), LM_EINVAL);
	ck_assert_int_eq(c, LM_DRIVE_PAD_STOP);
}
END_TEST

START_TEST(test_options)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	rig r;
	lm_drive *d = (lm_drive *)0x1;

	ck_assert_int_eq(lm_drive_options_check(&o), 0);
	ck_assert_double_eq(o.wheel_base_m, 0.40);
	ck_assert_uint_eq(o.deadman_ms, 500);
	ck_assert_double_eq(o.curve_percent, 0.50);
	o.wheel_base_m = 0;
	ck_assert_int_eq(lm_drive_options_check(&o), LM_EINVAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "wheel_base_m"));
	o = (lm_drive_options)LM_DRIVE_OPTIONS_INIT;
	o.deadman_ms = 0;
	ck_assert_int_eq(lm_drive_options_check(&o), LM_EINVAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "deadman_ms"));
	o = (lm_drive_options)LM_DRIVE_OPTIONS_INIT;
	o.mode = LM_MD22_MODE_SIGNED_TURN;
	ck_assert_int_eq(lm_drive_options_check(&o), LM_EINVAL);
	o = (lm_drive_options)LM_DRIVE_OPTIONS_INIT;
	o.speed_limit = 1.5;
	rig_open(&r, 0);
	ck_assert_int_eq(lm_drive_new(&d, r.md22, &o), LM_EINVAL);
	ck_assert_ptr_eq(d, (lm_drive *)0x1);
	rig_close(&r);
}
END_TEST

/* ------------------------------------------------------------ safety */

/* Wait (real time) until the simulated MD22 holds the stop command;
 * returns the seconds waited, or -1 after @p limit_s. */
static double wait_for_stop(rig *r, double limit_s)
{
	double t0 = mono_s();

	while (mono_s() - t0 < limit_s) {
		lm_md22_sim_state st = sim_state(r);

		if (st.target[0] == 0 && st.target[1] == 0)
			return mono_s() - t0;
		sleep_ms(2);
	}
	return -1.0;
}

START_TEST(test_deadman_stops)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	lm_drive_status ds;
	lm_md22_sim_state st;
	double t0, waited;
	rig r;

	o.deadman_ms = 100;
	o.accel = 0;
	rig_open(&r, 0);
	rig_drive(&r, &o);
	t0 = mono_s();
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD, 40.0), 0);
	waited = wait_for_stop(&r, 2.0);
	ck_assert_msg(waited >= 0, "the deadman did not stop the motors");
	st = sim_state(&r);
	/* Not before the timeout; soon after it (slack for a busy machine). */
	ck_assert_double_ge(mono_s() - t0, 0.100);
	ck_assert_double_le(waited, 0.100 + 0.150);
	ck_assert_double_eq(st.output[0], 0.0);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_uint_eq(ds.deadman_stops, 1);
	ck_assert_int_eq(ds.moving, 0);
	rig_close(&r);
}
END_TEST

START_TEST(test_deadman_refreshed)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	lm_drive_status ds;
	double t0;
	rig r;
	int i;

	o.deadman_ms = 200;
	rig_open(&r, 0);
	rig_drive(&r, &o);
	/* Refreshed every 20 ms for 0.4 s: two timeouts' worth, no stop (the
	 * margin is wide so that a loaded machine's late wake-ups pass). */
	ck_assert_int_eq(lm_drive_velocity(r.drive, 0.1, 0.0), 0);
	for (i = 0; i < 20; i++) {
		sleep_ms(20);
		if (i % 2)
			ck_assert_int_eq(lm_drive_refresh(r.drive), 0);
		else
			ck_assert_int_eq(lm_drive_velocity(r.drive, 0.1, 0.0), 0);
		ck_assert_int_eq(sim_state(&r).target[0], 26);
	}
	lm_drive_get_status(r.drive, &ds);
	ck_assert_uint_eq(ds.deadman_stops, 0);
	/* Then the caller goes quiet. */
	t0 = mono_s();
	ck_assert_double_ge(wait_for_stop(&r, 2.0), 0.0);
	ck_assert_double_ge(mono_s() - t0, 0.180);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_uint_eq(ds.deadman_stops, 1);
	/* A stopped robot needs no deadman: nothing more happens. */
	sleep_ms(150);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_uint_eq(ds.deadman_stops, 1);
	rig_close(&r);
}
END_TEST

START_TEST(test_deadman_default)
{
	lm_drive_status ds;
	double waited, t0;
	rig r;

	rig_open(&r, 0);
	rig_drive(&r, NULL);
	t0 = mono_s();
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_SPIN_LEFT, 30.0), 0);
	sleep_ms(300);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_int_eq(ds.moving, 1);
	ck_assert_int_ne(sim_state(&r).target[0], 0);
	waited = wait_for_stop(&r, 2.0);
	ck_assert_double_ge(waited, 0.0);
	ck_assert_double_le(waited, 0.200 + 0.150);
	ck_assert_double_ge(mono_s() - t0, 0.500);
	rig_close(&r);
}
END_TEST

START_TEST(test_stop_on_bus_error)
{
	lm_drive_status ds;
	rig r;

	rig_open(&r, 0);
	rig_drive(&r, NULL);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD, 50.0), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 192);
	/* One transfer fails: the command is reported, the motors stopped. */
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_BUS, 0, 1);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD_LEFT, 50.0), LM_EIO);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "bus error"));
	ck_assert_uint_eq(sim_state(&r).reg[1], 128);
	ck_assert_uint_eq(sim_state(&r).reg[2], 128);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_int_eq(ds.fault, LM_EIO);
	ck_assert_int_eq(ds.moving, 0);
	ck_assert_ptr_nonnull(strstr(ds.fault_detail, "bus error"));
	/* Latched: no motion until reset; stop is still allowed. */
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD, 50.0), LM_EIO);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "lm_drive_reset"));
	ck_assert_uint_eq(sim_state(&r).reg[1], 128);
	ck_assert_int_eq(lm_drive_velocity(r.drive, 0.1, 0.0), LM_EIO);
	ck_assert_int_eq(lm_drive_stop(r.drive), 0);
	ck_assert_int_eq(lm_drive_reset(r.drive), 0);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_FORWARD, 50.0), 0);
	ck_assert_uint_eq(sim_state(&r).reg[1], 192);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_int_eq(ds.fault, 0);
	rig_close(&r);
}
END_TEST

START_TEST(test_stop_retried)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	lm_drive_status ds;
	rig r;

	o.deadman_ms = 2000;
	rig_open(&r, 0);
	rig_drive(&r, &o);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_BACK, 50.0), 0);
	/* The device vanishes for four transfers: the command and the first
	 * stops fail; the monitor thread keeps trying until one lands. */
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_ABSENT, 0, 4);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_BACK, 60.0), LM_ENODEV);
	ck_assert_uint_eq(sim_state(&r).reg[1], 64);
	ck_assert_double_ge(wait_for_stop(&r, 1.5), 0.0);
	lm_drive_get_status(r.drive, &ds);
	ck_assert_int_eq(ds.fault, LM_ENODEV);
	ck_assert_int_eq(ds.moving, 0);
	ck_assert_uint_eq(lm_md22_sim_faults_shown(r.sim), 4);
	rig_close(&r);
}
END_TEST

START_TEST(test_stop_on_close)
{
	rig r;
	lm_md22_sim_state st;

	rig_open(&r, 0);
	rig_drive(&r, NULL);
	ck_assert_int_eq(lm_drive_pad(r.drive, LM_DRIVE_PAD_SPIN_RIGHT, 80.0), 0);
	st = sim_state(&r);
	ck_assert_int_ne(st.target[0], 0);
	lm_drive_free(r.drive);
	r.drive = NULL;
	st = sim_state(&r);
	ck_assert_int_eq(st.target[0], 0);
	ck_assert_int_eq(st.target[1], 0);
	rig_close(&r);
}
END_TEST

START_TEST(test_drive_needs_device)
{
	rig r;
	lm_drive *d = (lm_drive *)0x1;

	rig_open(&r, 0);
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_ABSENT, 0, -1);
	ck_assert_int_eq(lm_drive_new(&d, r.md22, NULL), LM_ENODEV);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "switches"));
	ck_assert_ptr_eq(d, (lm_drive *)0x1);
	/* Set-up is checked too: a setting that does not stick is an error. */
	lm_md22_sim_set_fault(r.sim, LM_MD22_SIM_FAULT_DROP, 1, -1);
	ck_assert_int_eq(lm_drive_new(&d, r.md22, NULL), LM_EPROTO);
	rig_close(&r);
}
END_TEST

/* ------------------------------------------------------------ linux */

START_TEST(test_linux_refusals)
{
	lm_i2c_bus *bus = (lm_i2c_bus *)0x1;
	const char *plain = tu_tmp("not-an-adapter");

	ck_assert_int_eq(lm_i2c_open_linux(&bus, "/dev/i2c-nonexistent-250"), LM_ENODEV);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "i2c-dev"));
	tu_write(plain, "x");
	ck_assert_int_eq(lm_i2c_open_linux(&bus, plain), LM_EUNSUPPORTED);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "not an I2C adapter"));
	ck_assert_int_eq(lm_i2c_open_linux(&bus, "/dev/null"), LM_EUNSUPPORTED);
	ck_assert_int_eq(lm_i2c_open_linux(&bus, ""), LM_EINVAL);
	ck_assert_ptr_eq(bus, (lm_i2c_bus *)0x1);
	ck_assert_int_eq(lm_i2c_status_from_errno(ENXIO), LM_ENODEV);
	ck_assert_int_eq(lm_i2c_status_from_errno(EREMOTEIO), LM_EPROTO);
	ck_assert_int_eq(lm_i2c_status_from_errno(ETIMEDOUT), LM_ETIMEOUT);
	ck_assert_int_eq(lm_i2c_status_from_errno(EAGAIN), LM_EIO);
}
END_TEST

static Suite *dk40_suite(void)
{
	Suite *s = suite_create("dk40");
	TCase *bus = tcase_create("i2c"), *md = tcase_create("md22"),
	      *ramp = tcase_create("ramp"), *drv = tcase_create("drive"),
	      *safe = tcase_create("safety");

	tcase_add_test(bus, test_address_forms);
	tcase_add_test(bus, test_md22_address_range);
	tcase_add_test(bus, test_sim_bus_transfers);
	tcase_add_test(bus, test_linux_refusals);
	suite_add_tcase(s, bus);
	tcase_add_test(md, test_encode_decode);
	tcase_add_test(md, test_probe_and_registers);
	tcase_add_test(md, test_modes);
	tcase_add_test(md, test_write_checked);
	tcase_add_test(md, test_error_paths);
	suite_add_tcase(s, md);
	tcase_add_test(ramp, test_ramp_timing);
	tcase_add_test(ramp, test_ramp_real_time);
	suite_add_tcase(s, ramp);
	tcase_add_loop_test(drv, test_pad_commands, 0, 4);
	tcase_add_test(drv, test_pad_speed_scale);
	tcase_add_test(drv, test_velocity_commands);
	tcase_add_test(drv, test_kinematics_roundtrip);
	tcase_add_test(drv, test_pad_names);
	tcase_add_test(drv, test_options);
	suite_add_tcase(s, drv);
	tcase_add_test(safe, test_deadman_stops);
	tcase_add_test(safe, test_deadman_refreshed);
	tcase_add_test(safe, test_deadman_default);
	tcase_add_test(safe, test_stop_on_bus_error);
	tcase_add_test(safe, test_stop_retried);
	tcase_add_test(safe, test_stop_on_close);
	tcase_add_test(safe, test_drive_needs_device);
	suite_add_tcase(s, safe);
	return s;
}

int main(void)
{
	return tu_run(dk40_suite());
}
