/* How late the deadman stops the motors: the time from the last command
 * to the stop landing in a simulated MD22, minus the deadman's timeout,
 * over repeated trials; and the cost of one command on the simulated bus.
 * Usage: dk40-deadman [TRIALS] [DEADMAN_MS] */
#include "config.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <lasmap.h>

#include "lm-drive.h"
#include "lm-md22-sim.h"
#include "bench-clock.h"

int main(int argc, char **argv)
{
	int trials = argc > 1 ? atoi(argv[1]) : 20;
	unsigned deadman = argc > 2 ? (unsigned)atoi(argv[2]) : 100;
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	struct timespec poll = { 0, 200000 };
	double sum = 0, worst = 0, best = 1e9, t0, cmd_s;
	lm_md22_sim_state st;
	lm_md22_sim *sim;
	lm_i2c_bus *bus;
	lm_md22 *m;
	lm_drive *d;
	int i, n_cmd = 2000;

	o.deadman_ms = deadman;
	if (trials < 1 || lm_md22_sim_new(&sim, NULL) < 0 || lm_i2c_open_sim(&bus, "sim") < 0 ||
	    lm_i2c_sim_attach(bus, 0x58, sim) < 0 || lm_md22_new(&m, bus, 0x58) < 0 ||
	    lm_drive_new(&d, m, &o) < 0) {
		fprintf(stderr, "dk40-deadman: set-up failed: %s\n", lm_error_detail());
		return 1;
	}
	for (i = 0; i < trials; i++) {
		double late;

		lm_drive_pad(d, LM_DRIVE_PAD_FORWARD, 50.0);
		t0 = bench_wall_s();
		do {
			nanosleep(&poll, NULL);
			lm_md22_sim_state_get(sim, &st);
		} while (st.target[0] != 0);
		late = (double)(st.last_write_ns) * 1e-9 - t0 - deadman / 1000.0;
		sum += late;
		worst = late > worst ? late : worst;
		best = late < best ? late : best;
	}
	t0 = bench_wall_s();
	for (i = 0; i < n_cmd; i++)
		lm_drive_velocity(d, 0.1 + 1e-4 * (i % 100), 0.0);
	cmd_s = (bench_wall_s() - t0) / n_cmd;
	printf("deadman %u ms, %d trials: stop landed %.2f ms after the timeout on average "
	       "(min %.2f, max %.2f)\n", deadman, trials, 1e3 * sum / trials, 1e3 * best, 1e3 * worst);
	printf("one velocity command on the simulated bus (write + read-back): %.2f us\n", 1e6 * cmd_s);
	lm_drive_free(d);
	lm_md22_free(m);
	lm_i2c_free(bus);
	lm_md22_sim_free(sim);
	return 0;
}
