/* A simulated MD22 (registers, modes, acceleration ramp, faults) and the
 * simulated bus that carries transfers to it. */
#include "config.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lasmap/errors.h"
#include "i2c-private.h"
#include "lm-md22-sim.h"

struct lm_md22_sim {
	pthread_mutex_t lock;
	lm_md22_sim_clock clock;
	void *clock_ctx;
	uint8_t mode, speed1, speed2, accel, revision;
	int level[2];
	int64_t step_from[2];   /* when the current step of each channel began */
	lm_md22_sim_fault fault;
	unsigned fault_skip;
	int fault_count;
	unsigned long faults_shown, writes, reads;
	int64_t last_write_ns;
};

static int64_t monotonic_ns(void *ctx)
{
	struct timespec ts;

	(void)ctx;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static int clip_level(int v)
{
	return v < -128 ? -128 : v > 127 ? 127 : v;
}

static int as_level(int is_signed, uint8_t v)
{
	return is_signed ? (int)(int8_t)v : (int)v - 128;
}

static void targets(const lm_md22_sim *s, int t[2])
{
	int sgn = s->mode == 1 || s->mode == 3;
	int a = as_level(sgn, s->speed1), b = as_level(sgn, s->speed2);

	if (s->mode <= 1) {
		t[0] = a;
		t[1] = b;
	} else {
		t[0] = clip_level(a - b);
		t[1] = clip_level(a + b);
	}
}

/* Move each output toward its target by the whole steps due since its
 * current step began; the fraction of a step already elapsed carries on. */
static void advance(lm_md22_sim *s, int64_t now)
{
	int64_t step_ns = (int64_t)s->accel * 64000;
	int t[2], c;

	targets(s, t);
	for (c = 0; c < 2; c++) {
		int64_t due;
		int gap = t[c] - s->level[c], mag = gap < 0 ? -gap : gap;

		if (mag == 0 || step_ns == 0) {
			s->level[c] = t[c];
			s->step_from[c] = now;
			continue;
		}
		due = (now - s->step_from[c]) / step_ns;
		if (due >= mag) {
			s->level[c] = t[c];
			s->step_from[c] = now;
		} else {
			s->level[c] += gap < 0 ? -(int)due : (int)due;
			s->step_from[c] += due * step_ns;
		}
	}
}

int lm_md22_sim_new(lm_md22_sim **out, const lm_md22_sim_options *opt)
{
	lm_md22_sim_options o = LM_MD22_SIM_OPTIONS_INIT;
	lm_md22_sim *s;

	if (!out)
		return lm_error_set(LM_EINVAL, "md22-sim: no output");
	if (opt)
		o = *opt;
	if (o.revision > 255)
		return lm_error_set(LM_EINVAL, "md22-sim: revision %u is beyond 255", o.revision);
	s = calloc(1, sizeof(*s));
	if (!s)
		return lm_error_set(LM_ENOMEM, "out of memory");
	pthread_mutex_init(&s->lock, NULL);
	s->clock = o.clock ? o.clock : monotonic_ns;
	s->clock_ctx = o.clock_ctx;
	s->speed1 = s->speed2 = 128;
	s->revision = (uint8_t)o.revision;
	s->last_write_ns = -1;
	s->step_from[0] = s->step_from[1] = s->clock(s->clock_ctx);
	*out = s;
	return 0;
}

void lm_md22_sim_free(lm_md22_sim *sim)
{
	if (!sim)
		return;
	pthread_mutex_destroy(&sim->lock);
	free(sim);
}

void lm_md22_sim_set_fault(lm_md22_sim *sim, lm_md22_sim_fault fault,
			   unsigned skip, int count)
{
	pthread_mutex_lock(&sim->lock);
	sim->fault = fault;
	sim->fault_skip = skip;
	sim->fault_count = count;
	pthread_mutex_unlock(&sim->lock);
}

unsigned long lm_md22_sim_faults_shown(lm_md22_sim *sim)
{
	unsigned long n;

	pthread_mutex_lock(&sim->lock);
	n = sim->faults_shown;
	pthread_mutex_unlock(&sim->lock);
	return n;
}

/* The fault this transfer shows, if any (called with the lock held). A
 * dropped write is a write fault only: reads pass it by. */
static lm_md22_sim_fault take_fault(lm_md22_sim *s, int is_write)
{
	if (s->fault == LM_MD22_SIM_FAULT_NONE ||
	    (s->fault == LM_MD22_SIM_FAULT_DROP && !is_write))
		return LM_MD22_SIM_FAULT_NONE;
	if (s->fault_skip > 0) {
		s->fault_skip--;
		return LM_MD22_SIM_FAULT_NONE;
	}
	if (s->fault_count == 0)
		return LM_MD22_SIM_FAULT_NONE;
	if (s->fault_count > 0)
		s->fault_count--;
	s->faults_shown++;
	return s->fault;
}

static int fault_status(lm_md22_sim_fault f, unsigned reg)
{
	switch (f) {
	case LM_MD22_SIM_FAULT_ABSENT:
		return lm_error_set(LM_ENODEV, "md22-sim: no acknowledge of the address (device absent)");
	case LM_MD22_SIM_FAULT_NAK:
		return lm_error_set(LM_EPROTO, "md22-sim: register %u not acknowledged (NAK)", reg);
	case LM_MD22_SIM_FAULT_BUS:
		return lm_error_set(LM_EIO, "md22-sim: bus error (arbitration lost) at register %u", reg);
	default:
		return 0;
	}
}

static void store(lm_md22_sim *s, unsigned reg, uint8_t v)
{
	switch (reg) {
	case 0:
		if (v <= 3)
			s->mode = v;
		break;
	case 1: s->speed1 = v; break;
	case 2: s->speed2 = v; break;
	case 3: s->accel = v; break;
	default: break; /* 4-6 unused, 7 read only */
	}
}

static uint8_t fetch(const lm_md22_sim *s, unsigned reg)
{
	switch (reg) {
	case 0: return s->mode;
	case 1: return s->speed1;
	case 2: return s->speed2;
	case 3: return s->accel;
	case 7: return s->revision;
	default: return 0;
	}
}

int lm_md22_sim_write(lm_md22_sim *sim, unsigned reg, const uint8_t *data,
		      size_t n)
{
	lm_md22_sim_fault f;
	int64_t now;
	size_t i;

	pthread_mutex_lock(&sim->lock);
	f = take_fault(sim, 1);
	if (f != LM_MD22_SIM_FAULT_NONE && f != LM_MD22_SIM_FAULT_DROP) {
		pthread_mutex_unlock(&sim->lock);
		return fault_status(f, reg);
	}
	if (f == LM_MD22_SIM_FAULT_NONE) {
		now = sim->clock(sim->clock_ctx);
		/* Settle the ramp under the old registers before they change. */
		advance(sim, now);
		for (i = 0; i < n; i++)
			store(sim, reg + (unsigned)i, data[i]);
		advance(sim, now);
		sim->writes += n;
		sim->last_write_ns = now;
	}
	pthread_mutex_unlock(&sim->lock);
	return 0;
}

int lm_md22_sim_read(lm_md22_sim *sim, unsigned reg, uint8_t *data, size_t n)
{
	lm_md22_sim_fault f;
	size_t i;

	pthread_mutex_lock(&sim->lock);
	f = take_fault(sim, 0);
	if (f != LM_MD22_SIM_FAULT_NONE) {
		pthread_mutex_unlock(&sim->lock);
		return fault_status(f, reg);
	}
	for (i = 0; i < n; i++)
		data[i] = fetch(sim, reg + (unsigned)i);
	sim->reads += n;
	pthread_mutex_unlock(&sim->lock);
	return 0;
}

void lm_md22_sim_state_get(lm_md22_sim *sim, lm_md22_sim_state *out)
{
	unsigned r;
	int c;

	pthread_mutex_lock(&sim->lock);
	out->now_ns = sim->clock(sim->clock_ctx);
	advance(sim, out->now_ns);
	for (r = 0; r < 8; r++)
		out->reg[r] = fetch(sim, r);
	targets(sim, out->target);
	for (c = 0; c < 2; c++) {
		out->level[c] = sim->level[c];
		out->output[c] = sim->level[c] / 128.0;
	}
	out->writes = sim->writes;
	out->reads = sim->reads;
	out->last_write_ns = sim->last_write_ns;
	pthread_mutex_unlock(&sim->lock);
}

void lm_md22_sim_output(lm_md22_sim *sim, double *channel1, double *channel2)
{
	lm_md22_sim_state st;

	lm_md22_sim_state_get(sim, &st);
	if (channel1)
		*channel1 = st.output[0];
	if (channel2)
		*channel2 = st.output[1];
}

/* ------------------------------------------------------------ the bus */

enum { SIM_SLOTS = 16 };

typedef struct sim_bus {
	unsigned addr[SIM_SLOTS];
	lm_md22_sim *dev[SIM_SLOTS];
	size_t n;
} sim_bus;

static lm_md22_sim *find(const sim_bus *b, unsigned addr)
{
	size_t i;

	for (i = 0; i < b->n; i++)
		if (b->addr[i] == addr)
			return b->dev[i];
	return NULL;
}

static int absent(unsigned addr)
{
	return lm_error_set(LM_ENODEV, "sim: no device acknowledges address 0x%02X", addr);
}

/* Put the address in front of a device's failure detail. */
static int at_address(int rc, unsigned addr)
{
	char detail[256];

	if (rc >= 0)
		return rc;
	snprintf(detail, sizeof(detail), "%s", lm_error_detail());
	return lm_error_set(rc, "sim: address 0x%02X: %s", addr, detail);
}

static int bus_write(void *ctx, unsigned addr, unsigned reg,
		     const uint8_t *data, size_t n)
{
	lm_md22_sim *d = find(ctx, addr);

	return d ? at_address(lm_md22_sim_write(d, reg, data, n), addr) : absent(addr);
}

static int bus_read(void *ctx, unsigned addr, unsigned reg, uint8_t *data,
		    size_t n)
{
	lm_md22_sim *d = find(ctx, addr);

	return d ? at_address(lm_md22_sim_read(d, reg, data, n), addr) : absent(addr);
}

static const lm_i2c_ops sim_ops = { bus_write, bus_read, free };

int lm_i2c_open_sim(lm_i2c_bus **out, const char *name)
{
	sim_bus *b;
	int rc;

	if (!out)
		return lm_error_set(LM_EINVAL, "sim: no output");
	b = calloc(1, sizeof(*b));
	if (!b)
		return lm_error_set(LM_ENOMEM, "out of memory");
	if ((rc = lm_i2c_new(out, &sim_ops, b, name ? name : "sim")) < 0)
		free(b);
	return rc;
}

int lm_i2c_sim_attach(lm_i2c_bus *bus, unsigned addr, lm_md22_sim *sim)
{
	sim_bus *b = lm__i2c_ctx(bus, &sim_ops);
	int rc;

	if (!b || !sim)
		return lm_error_set(LM_EINVAL, "sim: not a simulated bus, or no device");
	if ((rc = lm_i2c_check_address(addr)) < 0)
		return rc;
	if (find(b, addr))
		return lm_error_set(LM_EBUSY, "%s: address 0x%02X is already taken", lm_i2c_name(bus), addr);
	if (b->n == SIM_SLOTS)
		return lm_error_set(LM_ENOMEM, "%s: at most %d simulated devices", lm_i2c_name(bus), SIM_SLOTS);
	b->addr[b->n] = addr;
	b->dev[b->n] = sim;
	b->n++;
	return 0;
}
