/* The harness of lasmapd's integration tests: a real `lasmapd --sim` on
 * a free loopback port (port 0, read back from --port-file), its
 * --sim-control commands on a pipe, and clients of the real client
 * library. The server dies with the test process (PR_SET_PDEATHSIG), so a
 * failing test never leaves it running. */
#ifndef LASMAPD_TU_H
#define LASMAPD_TU_H

#include <sys/types.h>

#include <lasmap.h>
#include <lasmap/client.h>

typedef struct ltu_server {
	pid_t pid;
	int ctl;           /* its standard input: --sim-control commands */
	int out;           /* its standard output: their answers */
	char addr[64];     /* "127.0.0.1:PORT" */
	char dir[256];     /* temporaries */
	char log[300];     /* its standard error */
} ltu_server;

/* Start lasmapd --sim (office world, room B, unless @p args say
 * otherwise) with the NULL-terminated extra @p args; waits for it to
 * listen (up to 60 s on a loaded machine). Fails the test if it cannot. */
void ltu_start(ltu_server *s, const char *const *args);

/* SIGTERM, then wait (SIGKILL after 15 s). Returns its exit status, or
 * -1 if it had to be killed or died of a signal. */
int ltu_stop(ltu_server *s);

/* Send one --sim-control command line. */
void ltu_control(ltu_server *s, const char *cmd);

/* The simulation's true pose, odometry and true speed ("state"). */
void ltu_truth(ltu_server *s, lm_pose *truth, lm_pose *odom, double *v_mps);

/* Scan telegrams the emulated LMS has sent so far ("stats"). */
unsigned long long ltu_emulated_scans(ltu_server *s);

/* A welcomed client named @p name (token may be NULL). Fails the test if
 * it cannot connect within 20 s. */
lm_client *ltu_connect(ltu_server *s, const char *name, const char *token);

/* Process @p c until an event of @p type comes (other events are
 * dropped, or given to @p each if not NULL) or @p timeout_s passes.
 * Returns 1 (@p ev holds it) or 0. */
int ltu_wait_event(lm_client *c, lm_client_event *ev, int type, double timeout_s,
		   void (*each)(const lm_client_event *ev, void *arg), void *arg);

/* A request's answer: 0 (Ok) or the status lm_client_request_wait()
 * gives. */
int ltu_request(lm_client *c, int rc_of_call, int timeout_ms);

/* The last lines of the server's log, for a failure message. */
const char *ltu_log_tail(ltu_server *s);

double ltu_now(void);

#endif
