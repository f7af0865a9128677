/* LasmapConnection: an lm_client driven by the GLib main loop.
 *
 * The client's socket is watched by a GSource (its fd and poll events
 * change as it connects, reconnects and buffers output) that also wakes
 * at lm_client_timeout_ms(); lm_client_process() runs only when there is
 * something to do and never blocks, so the main thread never waits on the
 * network. Connection attempts are non-blocking (lm_client_connect_start);
 * a lost server is retried by the client (reconnect option) and reported
 * through "state-changed". Events come out as signals. */
#ifndef LASMAP_CONNECTION_H
#define LASMAP_CONNECTION_H

#include <glib-object.h>
#include <lasmap.h>
#include <lasmap/client.h>

G_BEGIN_DECLS

#define LASMAP_TYPE_CONNECTION (lasmap_connection_get_type())
G_DECLARE_FINAL_TYPE(LasmapConnection, lasmap_connection, LASMAP, CONNECTION, GObject)

/* A connection to @server ("HOST:PORT"), started at once; NULL and
 * @error set when the address is bad. */
LasmapConnection *lasmap_connection_new(const char *server, GError **error);

const char *lasmap_connection_get_server(LasmapConnection *self);
lm_client *lasmap_connection_get_client(LasmapConnection *self);
lm_client_state lasmap_connection_get_state(LasmapConnection *self);
/* The server's Welcome; FALSE when not connected. */
gboolean lasmap_connection_get_info(LasmapConnection *self, lm_client_server_info *out);
/* Why the last connection ended or the last attempt failed ("" none),
 * and the delay before the next attempt (ms, -1 none). */
const char *lasmap_connection_get_last_error(LasmapConnection *self);
int lasmap_connection_get_retry_ms(LasmapConnection *self);
/* Scans lost on the way (server and client queues) since connecting. */
guint64 lasmap_connection_get_dropped(LasmapConnection *self);

/* Signals:
 *   "state-changed" ()                   connected, lost, retrying...
 *   "scan"     (gpointer event)          an LM_CLIENT_EV_SCAN lm_client_event *;
 *                                        a handler may take ev->scan (set NULL)
 *   "position" (gpointer position)       a const lm_client_position *
 *   "laser"    (gpointer laser)          a const lm_client_laser *
 *   "device"   (int device, gboolean available, const char *text)
 *   "server-error" (int proto_error, int status, const char *text, guint request) */

G_END_DECLS

#endif
