/* LasmapDemoServer: the lasmapd that `lasmap --demo` runs for itself, a
 * simulated robot in a world file, on a free loopback port. It is stopped
 * (SIGTERM, then SIGKILL after 2 s) when the application ends, and dies
 * with it if the application is killed (PR_SET_PDEATHSIG). */
#ifndef LASMAP_DEMO_SERVER_H
#define LASMAP_DEMO_SERVER_H

#include <gio/gio.h>

G_BEGIN_DECLS

typedef struct LasmapDemoServer LasmapDemoServer;

/* Start @lasmapd (NULL: the built or installed one) on @world (NULL: the
 * shipped office.yaml); NULL and @error set on failure. */
LasmapDemoServer *lasmap_demo_server_start(const char *lasmapd, const char *world,
					   GError **error);
/* "127.0.0.1:PORT" it listens on. */
const char *lasmap_demo_server_address(LasmapDemoServer *self);
/* Stop it and free; NULL is ignored. */
void lasmap_demo_server_stop(LasmapDemoServer *self);

/* The lasmapd program and a data file for this lasmap: the build tree's
 * when this program runs from it, else the installed ones. */
char *lasmap_locate_lasmapd(void);
char *lasmap_locate_data(const char *name);

G_END_DECLS

#endif
