/* LasmapConnection: lm_client in a GSource; see lasmap-connection.h. */
#include "config.h"

#include <poll.h>

#include <gio/gio.h>
#include <glib/gi18n.h>

#include "lasmap-connection.h"

struct _LasmapConnection {
	GObject parent_instance;
	char *server;
	lm_client *client;
	GSource *source;
	lm_client_state state;
	char last_error[256];
	int retry_ms;
	guint64 dropped;
};

G_DEFINE_TYPE(LasmapConnection, lasmap_connection, G_TYPE_OBJECT)

enum { SIG_STATE, SIG_SCAN, SIG_POSITION, SIG_LASER, SIG_DEVICE, SIG_SERVER_ERROR, N_SIGNALS };
static guint signals[N_SIGNALS];

/* ------------------------------------------------------------ the source */

typedef struct client_source {
	GSource source;
	LasmapConnection *conn; /* borrowed: the connection owns the source */
	int fd;
	gpointer tag;
	gint64 deadline_us; /* monotonic, -1 none */
} client_source;

static GIOCondition condition_of(short events)
{
	GIOCondition c = G_IO_ERR | G_IO_HUP;

	if (events & POLLIN)
		c |= G_IO_IN;
	if (events & POLLOUT)
		c |= G_IO_OUT;
	return c;
}

/* Follow the client's fd, poll events and next timed work. */
static void source_sync(client_source *cs)
{
	lm_client *c = cs->conn->client;
	int fd = lm_client_fd(c);
	int ms = lm_client_timeout_ms(c);

	if (fd != cs->fd) {
		if (cs->tag)
			g_source_remove_unix_fd(&cs->source, cs->tag);
		cs->tag = fd >= 0 ? g_source_add_unix_fd(&cs->source, fd,
							 condition_of(lm_client_poll_events(c)))
				  : NULL;
		cs->fd = fd;
	} else if (cs->tag) {
		g_source_modify_unix_fd(&cs->source, cs->tag,
					condition_of(lm_client_poll_events(c)));
	}
	cs->deadline_us = ms >= 0 ? g_source_get_time(&cs->source) + (gint64)ms * 1000 : -1;
}

static gboolean source_prepare(GSource *source, gint *timeout)
{
	client_source *cs = (client_source *)source;
	gint64 now;

	source_sync(cs);
	if (lm_client_pending_events(cs->conn->client) > 0) {
		*timeout = 0;
		return TRUE;
	}
	if (cs->deadline_us < 0) {
		*timeout = -1;
		return FALSE;
	}
	now = g_source_get_time(source);
	if (now >= cs->deadline_us) {
		*timeout = 0;
		return TRUE;
	}
	*timeout = (gint)((cs->deadline_us - now + 999) / 1000);
	return FALSE;
}

static gboolean source_check(GSource *source)
{
	client_source *cs = (client_source *)source;

	if (cs->tag && g_source_query_unix_fd(source, cs->tag))
		return TRUE;
	return cs->deadline_us >= 0 && g_source_get_time(source) >= cs->deadline_us;
}

static void dispatch_events(LasmapConnection *self);

static gboolean source_dispatch(GSource *source, GSourceFunc cb, gpointer data)
{
	client_source *cs = (client_source *)source;
	LasmapConnection *self = cs->conn;

	(void)cb, (void)data;
	g_object_ref(self);
	if (lm_client_process(self->client) != 0)
		g_warning("lm_client_process: %s", lm_strerror(LM_ENOMEM));
	dispatch_events(self);
	g_object_unref(self);
	return G_SOURCE_CONTINUE;
}

static GSourceFuncs client_source_funcs = {
	source_prepare, source_check, source_dispatch, NULL, NULL, NULL
};

/* ------------------------------------------------------------ events */

static void set_state(LasmapConnection *self)
{
	lm_client_state st = lm_client_get_state(self->client);

	self->state = st;
	g_signal_emit(self, signals[SIG_STATE], 0);
}

/* At most this many events per dispatch, so that a flood of scans cannot
 * starve the drawing (the rest wait for the next iteration). */
#define EVENTS_PER_DISPATCH 64

static void dispatch_events(LasmapConnection *self)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	int n = 0;

	while (n++ < EVENTS_PER_DISPATCH && self->client &&
	       lm_client_next_event(self->client, &ev) == 1) {
		switch (ev.type) {
		case LM_CLIENT_EV_CONNECTED:
			self->last_error[0] = '\0';
			self->retry_ms = -1;
			self->dropped = 0;
			set_state(self);
			break;
		case LM_CLIENT_EV_DISCONNECTED:
			g_strlcpy(self->last_error, ev.text[0] ? ev.text : lm_strerror(ev.status),
				  sizeof(self->last_error));
			self->retry_ms = ev.reconnect_ms;
			set_state(self);
			break;
		case LM_CLIENT_EV_SCAN:
			g_signal_emit(self, signals[SIG_SCAN], 0, &ev);
			break;
		case LM_CLIENT_EV_POSITION:
			g_signal_emit(self, signals[SIG_POSITION], 0, &ev.position);
			break;
		case LM_CLIENT_EV_LASER:
			g_signal_emit(self, signals[SIG_LASER], 0, &ev.laser);
			break;
		case LM_CLIENT_EV_DEVICE:
			g_signal_emit(self, signals[SIG_DEVICE], 0, ev.device, ev.available,
				      ev.text);
			break;
		case LM_CLIENT_EV_ERROR:
			g_signal_emit(self, signals[SIG_SERVER_ERROR], 0, ev.error, ev.status,
				      ev.text, (guint)ev.request);
			break;
		case LM_CLIENT_EV_DROPPED:
			self->dropped = ev.dropped_total;
			break;
		default:
			break;
		}
	}
	lm_client_event_clear(&ev);
	if (self->client && lm_client_get_state(self->client) != self->state)
		set_state(self);
}

/* ------------------------------------------------------------ object */

static void lasmap_connection_dispose(GObject *object)
{
	LasmapConnection *self = LASMAP_CONNECTION(object);

	if (self->source) {
		g_source_destroy(self->source);
		g_source_unref(self->source);
		self->source = NULL;
	}
	if (self->client) {
		lm_client_free(self->client); /* best effort Stop and Bye */
		self->client = NULL;
	}
	G_OBJECT_CLASS(lasmap_connection_parent_class)->dispose(object);
}

static void lasmap_connection_finalize(GObject *object)
{
	LasmapConnection *self = LASMAP_CONNECTION(object);

	g_free(self->server);
	G_OBJECT_CLASS(lasmap_connection_parent_class)->finalize(object);
}

static void lasmap_connection_class_init(LasmapConnectionClass *klass)
{
	GObjectClass *object_class = G_OBJECT_CLASS(klass);
	GType t = G_TYPE_FROM_CLASS(klass);

	object_class->dispose = lasmap_connection_dispose;
	object_class->finalize = lasmap_connection_finalize;
	signals[SIG_STATE] = g_signal_new("state-changed", t, G_SIGNAL_RUN_LAST, 0, NULL, NULL,
					  NULL, G_TYPE_NONE, 0);
	signals[SIG_SCAN] = g_signal_new("scan", t, G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
					 G_TYPE_NONE, 1, G_TYPE_POINTER);
	signals[SIG_POSITION] = g_signal_new("position", t, G_SIGNAL_RUN_LAST, 0, NULL, NULL,
					     NULL, G_TYPE_NONE, 1, G_TYPE_POINTER);
	signals[SIG_LASER] = g_signal_new("laser", t, G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
					  G_TYPE_NONE, 1, G_TYPE_POINTER);
	signals[SIG_DEVICE] = g_signal_new("device", t, G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
					   G_TYPE_NONE, 3, G_TYPE_INT, G_TYPE_BOOLEAN,
					   G_TYPE_STRING);
	signals[SIG_SERVER_ERROR] = g_signal_new("server-error", t, G_SIGNAL_RUN_LAST, 0, NULL,
						 NULL, NULL, G_TYPE_NONE, 4, G_TYPE_INT,
						 G_TYPE_INT, G_TYPE_STRING, G_TYPE_UINT);
}

static void lasmap_connection_init(LasmapConnection *self)
{
	self->retry_ms = -1;
}

LasmapConnection *lasmap_connection_new(const char *server, GError **error)
{
	lm_client_options opt = LM_CLIENT_OPTIONS_INIT;
	LasmapConnection *self;
	client_source *cs;
	lm_client *c;
	int rc;

	g_return_val_if_fail(server != NULL, NULL);
	opt.client_name = "lasmap";
	opt.reconnect = 1;
	/* The client re-sends the motion command in force every 200 ms, well
	 * inside the server's 500 ms deadman, while a pad button or an arrow
	 * key is held; releasing sends a Stop. */
	opt.motion_refresh_ms = 200;
	rc = lm_client_new(&c, server, &opt);
	if (rc != 0) {
		g_set_error(error, G_IO_ERROR, G_IO_ERROR_INVALID_ARGUMENT, "%s: %s", server,
			    lm_error_detail()[0] ? lm_error_detail() : lm_strerror(rc));
		return NULL;
	}
	self = g_object_new(LASMAP_TYPE_CONNECTION, NULL);
	self->server = g_strdup(server);
	self->client = c;
	rc = lm_client_connect_start(c);
	if (rc != 0) {
		/* An immediate failure (e.g. the name did not resolve): the
		 * automatic retry still applies once started again. */
		g_strlcpy(self->last_error,
			  lm_error_detail()[0] ? lm_error_detail() : lm_strerror(rc),
			  sizeof(self->last_error));
		lm_client_reconnect(c);
	}
	self->state = lm_client_get_state(c);
	self->source = g_source_new(&client_source_funcs, sizeof(client_source));
	cs = (client_source *)self->source;
	cs->conn = self;
	cs->fd = -1;
	cs->tag = NULL;
	cs->deadline_us = -1;
	g_source_set_name(self->source, "lasmap client");
	g_source_attach(self->source, NULL);
	return self;
}

const char *lasmap_connection_get_server(LasmapConnection *self)
{
	g_return_val_if_fail(LASMAP_IS_CONNECTION(self), NULL);
	return self->server;
}

lm_client *lasmap_connection_get_client(LasmapConnection *self)
{
	g_return_val_if_fail(LASMAP_IS_CONNECTION(self), NULL);
	return self->client;
}

lm_client_state lasmap_connection_get_state(LasmapConnection *self)
{
	g_return_val_if_fail(LASMAP_IS_CONNECTION(self), LM_CLIENT_IDLE);
	return self->state;
}

gboolean lasmap_connection_get_info(LasmapConnection *self, lm_client_server_info *out)
{
	g_return_val_if_fail(LASMAP_IS_CONNECTION(self) && out, FALSE);
	return self->client && lm_client_get_server_info(out, self->client) == 0;
}

const char *lasmap_connection_get_last_error(LasmapConnection *self)
{
	g_return_val_if_fail(LASMAP_IS_CONNECTION(self), "");
	return self->last_error;
}

int lasmap_connection_get_retry_ms(LasmapConnection *self)
{
	g_return_val_if_fail(LASMAP_IS_CONNECTION(self), -1);
	return self->retry_ms;
}

guint64 lasmap_connection_get_dropped(LasmapConnection *self)
{
	g_return_val_if_fail(LASMAP_IS_CONNECTION(self), 0);
	return self->dropped;
}
