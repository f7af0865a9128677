/* LasmapDemoServer: the lasmapd that `lasmap --demo` runs for itself, a
 * simulated robot in a world file, on a loopback port the kernel picks
 * (--listen 127.0.0.1:0); lasmapd writes that port to a file once it
 * listens, which a 50 ms timer watches: nothing blocks the main loop. It
 * is stopped (SIGTERM, then SIGKILL after 2 s) when the application ends,
 * and dies with it if the application is killed (PR_SET_PDEATHSIG). */
#ifndef LASMAP_DEMO_SERVER_H
#define LASMAP_DEMO_SERVER_H

#include <gio/gio.h>

G_BEGIN_DECLS

typedef struct LasmapDemoServer LasmapDemoServer;

/* @address "127.0.0.1:PORT" once it listens, or NULL and @why when it
 * ended first (or later: then @address is NULL too). */
typedef void (*LasmapDemoServerFunc)(const char *address, const char *why, gpointer data);

/* Start @lasmapd (NULL: the built or installed one) on @world (NULL: the
 * shipped office.yaml); @fn is called from the main loop when it listens
 * and if it exits. NULL and @error set on failure. */
LasmapDemoServer *lasmap_demo_server_start(const char *lasmapd, const char *world,
					   LasmapDemoServerFunc fn, gpointer data,
					   GError **error);
/* Stop it and free; NULL is ignored. */
void lasmap_demo_server_stop(LasmapDemoServer *self);

/* The lasmapd program and a data file for this lasmap: the build tree's
 * when this program runs from it, else the installed ones. */
gboolean lasmap_running_uninstalled(void);
char *lasmap_locate_lasmapd(void);
char *lasmap_locate_data(const char *name);

G_END_DECLS

#endif
