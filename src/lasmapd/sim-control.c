/* --sim-control: fault injection and inspection of the simulated robot,
 * one command a line on standard input, for the test suite. Answers go to
 * standard output, one line each. */
#include "config.h"

#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "log.h"
#include "server.h"

static int nums(char **argv, int argc, double *v)
{
	int i;

	for (i = 0; i < argc; i++)
		if (cli_parse_double(argv[i], &v[i]) < 0)
			return -1;
	return 0;
}

static int md22_fault(const char *name, lm_md22_sim_fault *out)
{
	static const struct { const char *name; lm_md22_sim_fault f; } t[] = {
		{ "absent", LM_MD22_SIM_FAULT_ABSENT }, { "nak", LM_MD22_SIM_FAULT_NAK },
		{ "bus", LM_MD22_SIM_FAULT_BUS },       { "drop", LM_MD22_SIM_FAULT_DROP },
	};
	size_t i;

	for (i = 0; i < sizeof(t) / sizeof(t[0]); i++)
		if (strcmp(name, t[i].name) == 0) {
			*out = t[i].f;
			return 0;
		}
	return -1;
}

void lmd_sim_control_line(lmd_server *s, char *line)
{
	char *argv[6], *save = NULL, *p;
	int argc = 0;
	double v[4];

	for (p = line; argc < 6 && (argv[argc] = strtok_r(p, " \t\r", &save)); p = NULL)
		argc++;
	if (argc == 0 || !s->sim)
		return;
	if (strcmp(argv[0], "lms") == 0 && argc >= 2) {
		lm_sick_emu *e = lmd_sim_emu(s->sim);

		if (strcmp(argv[1], "faults") == 0 && argc == 4 && nums(argv + 2, 2, v) == 0 &&
		    v[0] >= 0 && v[0] <= 1 && v[1] >= 0 && v[1] <= 1) {
			lm_sick_emu_faults f = LM_SICK_EMU_FAULTS_INIT;

			f.corrupt = v[0];
			f.drop = v[1];
			f.seed = s->cfg->seed;
			lm_sick_emu_set_faults(e, &f);
		} else if (strcmp(argv[1], "stall") == 0 && argc == 3 && nums(argv + 2, 1, v) == 0 &&
			   v[0] >= 0) {
			lm_sick_emu_stall(e, v[0]);
		} else if (strcmp(argv[1], "unplug") == 0 && argc == 2) {
			lm_sick_emu_disappear(e);
		} else if (strcmp(argv[1], "plug") == 0 && argc == 2) {
			if (lm_sick_emu_reappear(e) < 0)
				lmd_warn("sim-control: cannot plug the LMS back: %s", lm_error_detail());
		} else {
			goto unknown;
		}
	} else if (strcmp(argv[0], "i2c") == 0 && argc >= 2) {
		lm_md22_sim_fault f;

		if (strcmp(argv[1], "ok") == 0 && argc == 2) {
			lm_md22_sim_set_fault(lmd_sim_md22(s->sim), LM_MD22_SIM_FAULT_NONE, 0, 0);
		} else if (strcmp(argv[1], "fault") == 0 && (argc == 3 || argc == 4) &&
			   md22_fault(argv[2], &f) == 0 &&
			   (argc == 3 || (nums(argv + 3, 1, v) == 0 && v[0] >= -1 && v[0] < 1e9))) {
			lm_md22_sim_set_fault(lmd_sim_md22(s->sim), f, 0, argc == 4 ? (int)v[0] : -1);
		} else {
			goto unknown;
		}
	} else if (strcmp(argv[0], "teleport") == 0 && argc == 4 && nums(argv + 1, 3, v) == 0) {
		lm_pose pose = { v[0], v[1], LM_DEG2RAD(v[2]) };

		lmd_sim_teleport(s->sim, &pose);
	} else if (strcmp(argv[0], "state") == 0 && argc == 1) {
		lmd_sim_state st;

		lmd_sim_state_get(s->sim, &st);
		cli_printf_c("truth %.4f %.4f %.3f odom %.4f %.4f %.3f v %.4f w %.4f "
			     "blocked %d collisions %lu\n",
			     st.truth.x, st.truth.y, LM_RAD2DEG(st.truth.theta), st.odom.x, st.odom.y,
			     LM_RAD2DEG(st.odom.theta), st.v_mps, st.w_radps, st.blocked,
			     st.collisions);
	} else if (strcmp(argv[0], "stats") == 0 && argc == 1) {
		lmd_laser_status ls;
		lm_drive_status ds;

		lmd_laser_status_get(s->laser, &ls);
		lmd_motors_status(s->motors, &ds);
		cli_printf_c("laser %s scans %llu bad_frames %llu dropped_telegrams %llu "
			     "reconnects %llu clients %d motors_fault %d deadman_stops %lu\n",
			     lmd_laser_state_name(ls.state), (unsigned long long)ls.stats.scans,
			     (unsigned long long)ls.stats.bad_frames,
			     (unsigned long long)ls.stats.dropped_telegrams,
			     (unsigned long long)ls.stats.reconnects, s->nconns, ds.fault,
			     ds.deadman_stops);
	} else {
		goto unknown;
	}
	fflush(stdout);
	lmd_info("sim-control: %s done", argv[0]);
	return;
unknown:
	lmd_warn("sim-control: unknown command '%s'", argv[0]);
	cli_printf_c("error unknown command\n");
	fflush(stdout);
}
