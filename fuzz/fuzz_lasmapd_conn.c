/*
 * libFuzzer target for lasmapd's connection handling: arbitrary bytes
 * from a client, fed in chunks whose sizes come from the input itself,
 * through the frame reader, the decoder and the session (Hello with or
 * without a required token, subscriptions, the motors' hold and commands
 * on a simulated MD22, laser settings, keep-alives, Bye), with a second,
 * well-behaved connection receiving what is broadcast. The connection is
 * closed and the server torn down after each input, so leaks show.
 * Build with `make fuzz` (clang); `make check` replays the corpus
 * (fuzz/corpus-lasmapd) through the same function.
 */
#include "config.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lm-md22-sim.h"
#include "log.h"
#include "server.h"
#include "settings.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The token a fuzzed Hello must give when the first byte's low bit is set
 * (the seeds carry it). */
#define FUZZ_TOKEN "fuzz-token-0123456789"

static lmd_config cfg;
static lmd_motors *motors;

static void init_once(void)
{
	static lm_md22_sim *md22;
	static lm_i2c_bus *bus;

	lmd_config_init(&cfg);
	free(cfg.listen);
	cfg.listen = NULL; /* no socket, no loop: connections fed by hand */
	cfg.max_rate = 1e5;
	lmd_log_set_level(-1);
	if (lm_md22_sim_new(&md22, NULL) < 0 || lm_i2c_open_sim(&bus, "fuzz") < 0 ||
	    lm_i2c_sim_attach(bus, 0x58, md22) < 0 || lmd_motors_open(&motors, bus, 0x58, NULL) < 0)
		abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static int ready;
	lmd_server s;
	lmd_conn *c, *other;
	char err[256];
	size_t off = 2;

	if (!ready) {
		init_once();
		ready = 1;
	}
	if (size < 2)
		return 0;
	if (lmd_server_init(&s, &cfg, err, sizeof(err)) < 0)
		abort();
	if (data[0] & 1) {
		strcpy(s.token, FUZZ_TOKEN);
		s.need_token = 1;
	}
	s.motors = motors;
	other = lmd_conn_add(&s, -1, "observer");
	c = lmd_conn_add(&s, -1, "fuzz");
	if (!c || !other)
		abort();
	other->welcomed = 1;
	other->subs = LM_DEVICE_LASER | LM_DEVICE_POSITION;
	while (off < size) {
		/* Chunk sizes 1..256 from the second byte, varied by position. */
		size_t n = 1 + (size_t)((data[1] + off * 7) & 0xFF);

		if (n > size - off)
			n = size - off;
		if (lmd_conn_feed(&s, c, data + off, n) < 0)
			break;
		off += n;
		lmd_broadcast_state(&s);
	}
	lmd_motors_tick(motors, 0.0);
	lmd_server_fini(&s);
	return 0;
}
