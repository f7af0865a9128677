/* The suites' small protocol server as a program, for the command-line
 * tests: proto-serve PORT_FILE STATS_FILE [SCAN_HZ [TOKEN]]. It writes
 * its port to PORT_FILE, serves until SIGTERM or SIGINT, then writes its
 * counters to STATS_FILE. */
#include "config.h"

#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>

#include "proto-server.h"

int main(int argc, char **argv)
{
	ps_options o = PS_OPTIONS_INIT;
	sigset_t set;
	ps_stats st;
	FILE *f;
	ps *s;
	int sig;

	if (argc < 3 || argc > 5) {
		fprintf(stderr, "usage: proto-serve PORT_FILE STATS_FILE [SCAN_HZ [TOKEN]]\n");
		return 2;
	}
	o.scan_hz = argc > 3 ? atoi(argv[3]) : 0;
	o.token = argc > 4 ? argv[4] : NULL;
	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	pthread_sigmask(SIG_BLOCK, &set, NULL); /* before the server's thread */
	s = ps_start(&o);
	f = fopen(argv[1], "w");
	if (!f || fprintf(f, "%d\n", ps_port(s)) < 0 || fclose(f) != 0)
		return 1;
	sigwait(&set, &sig);
	ps_stats_get(s, &st);
	ps_stop(s);
	f = fopen(argv[2], "w");
	if (!f)
		return 1;
	fprintf(f, "hellos %d\nvelocities %d\npads %d\nstops %d\nlast_pad %d\n"
		   "last_pad_speed %g\nholder %d\nbyes %d\n",
		st.hellos, st.velocities, st.pads, st.stops, st.last_pad,
		st.last_pad_speed, st.holder_conn, st.byes);
	return fclose(f) != 0;
}
