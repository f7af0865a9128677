/* LasmapWindow: the main window; see lasmap-window.h. */
#include "config.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

#include <glib/gi18n.h>

#include "lasmap-connection.h"
#include "lasmap-drive.h"
#include "lasmap-nav-pad.h"
#include "lasmap-window.h"

struct _LasmapWindow {
	GtkApplicationWindow parent_instance;

	/* template children */
	LasmapCanvas *canvas;
	GtkAdjustment *zoom_adjustment;
	GtkAdjustment *speed_adjustment;
	GtkWidget *nav_frame;
	GtkWidget *nav_pad;
	GtkWidget *map_frame;
	GtkBox *workflow_box;
	GtkBox *panel_box;
	GtkBox *progress_box;
	GtkStatusbar *statusbar;
	GtkLabel *connection_label;
	GtkLabel *pointer_label;

	GSettings *settings;
	LasmapConnection *conn;
	LasmapDrive *drive;
	guint status_ctx;

	lm_scan *live;           /* latest scan, owned */
	gboolean laser_active;
	gboolean have_odometry;
	lm_pose odometry;
	gboolean keys[4];        /* up, down, left, right held */

	LasmapLivePoseFunc live_pose_fn;
	gpointer live_pose_data;
	LasmapUnsavedFunc unsaved_fn;
	gpointer unsaved_data;
	gboolean closing_confirmed;
};

G_DEFINE_TYPE(LasmapWindow, lasmap_window, GTK_TYPE_APPLICATION_WINDOW)

enum { PROP_0, PROP_LASER_ACTIVE, N_PROPS };
static GParamSpec *props[N_PROPS];
enum { SIG_LIVE_SCAN, SIG_ODOMETRY, N_SIGNALS };
static guint signals[N_SIGNALS];

/* The workflow's actions: created disabled, handled by the workflow. */
static const char *const workflow_actions[] = {
	"save-map", "open-map", "pca-compute", "pca-open", "pca-localize",
	"photoscan", "delete-last", "align", "delete-map",
};

/* ------------------------------------------------------------ helpers */

GSimpleAction *lasmap_window_lookup_action(LasmapWindow *self, const char *name)
{
	GAction *a;

	g_return_val_if_fail(LASMAP_IS_WINDOW(self), NULL);
	a = g_action_map_lookup_action(G_ACTION_MAP(self), name);
	return G_IS_SIMPLE_ACTION(a) ? G_SIMPLE_ACTION(a) : NULL;
}

static void set_enabled(LasmapWindow *self, const char *name, gboolean enabled)
{
	GSimpleAction *a = lasmap_window_lookup_action(self, name);

	if (a)
		g_simple_action_set_enabled(a, enabled);
}

static void set_bool_state(LasmapWindow *self, const char *name, gboolean on)
{
	GSimpleAction *a = lasmap_window_lookup_action(self, name);

	if (a)
		g_simple_action_set_state(a, g_variant_new_boolean(on));
}

static gboolean bool_state(LasmapWindow *self, const char *name)
{
	GVariant *v = g_action_group_get_action_state(G_ACTION_GROUP(self), name);
	gboolean on = v && g_variant_get_boolean(v);

	if (v)
		g_variant_unref(v);
	return on;
}

void lasmap_window_status(LasmapWindow *self, const char *format, ...)
{
	va_list ap;
	char *msg;

	g_return_if_fail(LASMAP_IS_WINDOW(self));
	va_start(ap, format);
	msg = g_strdup_vprintf(format, ap);
	va_end(ap);
	gtk_statusbar_remove_all(self->statusbar, self->status_ctx);
	gtk_statusbar_push(self->statusbar, self->status_ctx, msg);
	g_free(msg);
}

static void message(LasmapWindow *self, GtkMessageType type, const char *primary,
		    const char *secondary)
{
	GtkWidget *d = gtk_message_dialog_new(GTK_WINDOW(self), GTK_DIALOG_MODAL |
							      GTK_DIALOG_DESTROY_WITH_PARENT,
					      type, GTK_BUTTONS_OK, "%s", primary);

	if (secondary && *secondary)
		gtk_message_dialog_format_secondary_text(GTK_MESSAGE_DIALOG(d), "%s", secondary);
	gtk_dialog_run(GTK_DIALOG(d));
	gtk_widget_destroy(d);
}

void lasmap_window_info(LasmapWindow *self, const char *primary, const char *secondary)
{
	g_return_if_fail(LASMAP_IS_WINDOW(self));
	message(self, GTK_MESSAGE_INFO, primary, secondary);
}

void lasmap_window_error(LasmapWindow *self, const char *primary, const char *secondary)
{
	g_return_if_fail(LASMAP_IS_WINDOW(self));
	message(self, GTK_MESSAGE_ERROR, primary, secondary);
}

/* ------------------------------------------------------------ state */

static gboolean connected(LasmapWindow *self)
{
	return self->conn && lasmap_connection_get_state(self->conn) == LM_CLIENT_READY;
}

static gboolean holds_motors(LasmapWindow *self)
{
	lm_client *c = self->conn ? lasmap_connection_get_client(self->conn) : NULL;

	return connected(self) && c && lm_client_holds_motors(c) &&
	       bool_state(self, "position-subscribe");
}

static void set_laser_active(LasmapWindow *self, gboolean on)
{
	on = !!on;
	if (self->laser_active == on)
		return;
	self->laser_active = on;
	if (!on) {
		g_clear_pointer(&self->live, lm_scan_free);
		lasmap_canvas_set_live_scan(self->canvas, NULL, NULL);
	}
	g_object_notify_by_pspec(G_OBJECT(self), props[PROP_LASER_ACTIVE]);
}

/* Sensitivity from what is there: the subscriptions need a server, the
 * pad and Stop need the motors. */
static void update_sensitivity(LasmapWindow *self)
{
	gboolean ready = connected(self);
	gboolean motors = holds_motors(self);

	set_enabled(self, "laser-subscribe", ready);
	set_enabled(self, "position-subscribe", ready);
	set_enabled(self, "stop", motors);
	gtk_widget_set_sensitive(self->nav_pad, motors);
}

static void update_connection_label(LasmapWindow *self)
{
	GtkStyleContext *sc = gtk_widget_get_style_context(GTK_WIDGET(self->connection_label));
	lm_client_server_info info;
	const char *server;
	char *text = NULL;
	gboolean lost = FALSE;

	if (!self->conn) {
		gtk_label_set_text(self->connection_label, _("Not connected"));
		gtk_style_context_remove_class(sc, "connection-lost");
		return;
	}
	server = lasmap_connection_get_server(self->conn);
	switch (lasmap_connection_get_state(self->conn)) {
	case LM_CLIENT_READY:
		if (lasmap_connection_get_info(self->conn, &info) &&
		    info.robot == LM_ROBOT_SIMULATED)
			text = g_strdup_printf(_("Connected to %s (simulated robot)"), server);
		else
			text = g_strdup_printf(_("Connected to %s"), server);
		break;
	case LM_CLIENT_CONNECTING:
		text = g_strdup_printf(_("Connecting to %s…"), server);
		break;
	case LM_CLIENT_WAITING: {
		int ms = lasmap_connection_get_retry_ms(self->conn);
		const char *why = lasmap_connection_get_last_error(self->conn);

		text = g_strdup_printf(_("Server %s lost (%s); retrying in %.1f s"), server,
				       *why ? why : _("no answer"), ms > 0 ? ms / 1000.0 : 0.0);
		lost = TRUE;
		break;
	}
	default:
		text = g_strdup_printf(_("Disconnected from %s"), server);
		lost = TRUE;
		break;
	}
	gtk_label_set_text(self->connection_label, text);
	if (lost)
		gtk_style_context_add_class(sc, "connection-lost");
	else
		gtk_style_context_remove_class(sc, "connection-lost");
	g_free(text);
}

/* ------------------------------------------------------------ network */

static void on_state_changed(LasmapConnection *conn, LasmapWindow *self)
{
	lm_client *c = lasmap_connection_get_client(conn);

	update_connection_label(self);
	if (lasmap_connection_get_state(conn) == LM_CLIENT_READY) {
		/* The client restores subscriptions itself, not the motors. */
		if (bool_state(self, "position-subscribe") && !lm_client_holds_motors(c))
			lm_client_acquire_motors(c);
	} else {
		set_laser_active(self, FALSE);
		lasmap_drive_stop(self->drive);
	}
	update_sensitivity(self);
}

static void on_scan(LasmapConnection *conn, lm_client_event *ev, LasmapWindow *self)
{
	lm_pose pose;
	gboolean placed;

	(void)conn;
	if (!ev->scan)
		return;
	g_clear_pointer(&self->live, lm_scan_free);
	self->live = ev->scan; /* taken from the event */
	ev->scan = NULL;
	set_laser_active(self, TRUE);
	placed = self->live_pose_fn && self->live_pose_fn(self->live, &pose, self->live_pose_data);
	lasmap_canvas_set_live_scan(self->canvas, self->live, placed ? &pose : NULL);
	g_signal_emit(self, signals[SIG_LIVE_SCAN], 0, self->live);
}

static void on_position(LasmapConnection *conn, const lm_client_position *p, LasmapWindow *self)
{
	(void)conn;
	self->odometry = p->odometry;
	self->have_odometry = TRUE;
	update_sensitivity(self);
	g_signal_emit(self, signals[SIG_ODOMETRY], 0, &self->odometry);
}

static void on_server_error(LasmapConnection *conn, int error, int status, const char *text,
			    guint request, LasmapWindow *self)
{
	(void)conn, (void)status, (void)request;
	if (error == LM_PROTO_ERR_MOTORS_HELD) {
		set_bool_state(self, "position-subscribe", FALSE);
		lasmap_window_status(self, _("The motors are held by another client: %s"), text);
	} else {
		lasmap_window_status(self, _("Server error: %s"), text);
	}
	update_sensitivity(self);
}

void lasmap_window_set_server(LasmapWindow *self, const char *server)
{
	GError *error = NULL;

	g_return_if_fail(LASMAP_IS_WINDOW(self));
	lasmap_drive_set_connection(self->drive, NULL);
	if (self->conn) {
		g_signal_handlers_disconnect_by_data(self->conn, self);
		g_clear_object(&self->conn);
	}
	set_laser_active(self, FALSE);
	set_bool_state(self, "laser-subscribe", FALSE);
	set_bool_state(self, "position-subscribe", FALSE);
	if (server) {
		self->conn = lasmap_connection_new(server, &error);
		if (!self->conn) {
			lasmap_window_status(self, _("Cannot connect: %s"), error->message);
			g_error_free(error);
		} else {
			g_signal_connect(self->conn, "state-changed", G_CALLBACK(on_state_changed), self);
			g_signal_connect(self->conn, "scan", G_CALLBACK(on_scan), self);
			g_signal_connect(self->conn, "position", G_CALLBACK(on_position), self);
			g_signal_connect(self->conn, "server-error", G_CALLBACK(on_server_error), self);
			lasmap_drive_set_connection(self->drive, self->conn);
		}
	}
	update_connection_label(self);
	update_sensitivity(self);
}

/* ------------------------------------------------------------ actions */

static void subscribe(LasmapWindow *self, GSimpleAction *action, GVariant *value,
		      unsigned device)
{
	lm_client *c = self->conn ? lasmap_connection_get_client(self->conn) : NULL;
	gboolean on = g_variant_get_boolean(value);
	int rc;

	if (!c || !connected(self)) {
		lasmap_window_status(self, _("Not connected to a robot server"));
		return;
	}
	if (on) {
		rc = lm_client_subscribe(c, device);
		if (rc == 0 && device == LM_DEVICE_POSITION)
			rc = lm_client_acquire_motors(c);
	} else {
		if (device == LM_DEVICE_POSITION) {
			lasmap_drive_stop(self->drive);
			lm_client_release_motors(c);
		}
		rc = lm_client_unsubscribe(c, device);
		if (device == LM_DEVICE_LASER)
			set_laser_active(self, FALSE);
	}
	if (rc != 0) {
		lasmap_window_status(self, "%s", lm_strerror(rc));
		return;
	}
	g_simple_action_set_state(action, value);
	update_sensitivity(self);
}

static void laser_subscribe_changed(GSimpleAction *a, GVariant *v, gpointer data)
{
	subscribe(LASMAP_WINDOW(data), a, v, LM_DEVICE_LASER);
}

static void position_subscribe_changed(GSimpleAction *a, GVariant *v, gpointer data)
{
	subscribe(LASMAP_WINDOW(data), a, v, LM_DEVICE_POSITION);
}

static void zoom_100(GSimpleAction *a, GVariant *v, gpointer data)
{
	(void)a, (void)v;
	lasmap_canvas_set_zoom(LASMAP_WINDOW(data)->canvas, 100.0);
}

static void zoom_fit(GSimpleAction *a, GVariant *v, gpointer data)
{
	(void)a, (void)v;
	lasmap_canvas_zoom_to_fit(LASMAP_WINDOW(data)->canvas);
}

static void zoom_in(GSimpleAction *a, GVariant *v, gpointer data)
{
	(void)a, (void)v;
	lasmap_canvas_zoom_by(LASMAP_WINDOW(data)->canvas, 1.25);
}

static void zoom_out(GSimpleAction *a, GVariant *v, gpointer data)
{
	(void)a, (void)v;
	lasmap_canvas_zoom_by(LASMAP_WINDOW(data)->canvas, 1 / 1.25);
}

static void centre(GSimpleAction *a, GVariant *v, gpointer data)
{
	(void)a, (void)v;
	lasmap_canvas_centre(LASMAP_WINDOW(data)->canvas);
}

static void stop(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWindow *self = LASMAP_WINDOW(data);

	(void)a, (void)v;
	memset(self->keys, 0, sizeof(self->keys));
	lasmap_drive_stop(self->drive);
}

static const GActionEntry win_entries[] = {
	{ "laser-subscribe", NULL, NULL, "false", laser_subscribe_changed },
	{ "position-subscribe", NULL, NULL, "false", position_subscribe_changed },
	{ "zoom-100", zoom_100 },
	{ "zoom-fit", zoom_fit },
	{ "zoom-in", zoom_in },
	{ "zoom-out", zoom_out },
	{ "centre", centre },
	{ "stop", stop },
};

static void on_kind_changed(GSettings *settings, const char *key, LasmapWindow *self)
{
	lasmap_drive_set_kind(self->drive, g_settings_get_enum(settings, key) == 1
						   ? LASMAP_DRIVE_REAL
						   : LASMAP_DRIVE_STAGE);
}

static void on_speed_changed(GtkAdjustment *adj, LasmapWindow *self)
{
	lasmap_drive_set_speed(self->drive, gtk_adjustment_get_value(adj));
}

/* ------------------------------------------------------------ input */

static void on_pad_drive(LasmapNavPad *pad, int linear, int turn, LasmapWindow *self)
{
	int rc;

	(void)pad;
	rc = lasmap_drive_set_motion(self->drive, linear, turn);
	if (rc != 0)
		lasmap_window_status(self, _("Cannot drive: %s"), lm_strerror(rc));
}

static void on_pad_release(LasmapNavPad *pad, LasmapWindow *self)
{
	(void)pad;
	lasmap_drive_stop(self->drive);
}

/* Keys go to a text field when one has the focus. */
static gboolean focus_is_editable(LasmapWindow *self)
{
	GtkWidget *focus = gtk_window_get_focus(GTK_WINDOW(self));

	return focus && GTK_IS_EDITABLE(focus);
}

static int key_index(guint keyval)
{
	switch (keyval) {
	case GDK_KEY_Up: case GDK_KEY_KP_Up: return 0;
	case GDK_KEY_Down: case GDK_KEY_KP_Down: return 1;
	case GDK_KEY_Left: case GDK_KEY_KP_Left: return 2;
	case GDK_KEY_Right: case GDK_KEY_KP_Right: return 3;
	default: return -1;
	}
}

static void drive_from_keys(LasmapWindow *self)
{
	int linear = (int)self->keys[0] - (int)self->keys[1];
	int turn = (int)self->keys[2] - (int)self->keys[3];

	if (linear == 0 && turn == 0)
		lasmap_drive_stop(self->drive);
	else
		on_pad_drive(NULL, linear, turn, self);
}

gboolean lasmap_window_key_press(GtkWidget *widget, GdkEventKey *ev);
gboolean lasmap_window_key_press(GtkWidget *widget, GdkEventKey *ev)
{
	LasmapWindow *self = LASMAP_WINDOW(widget);
	int k = key_index(ev->keyval);

	if (focus_is_editable(self) || (ev->state & (GDK_CONTROL_MASK | GDK_MOD1_MASK)))
		return GDK_EVENT_PROPAGATE;
	if (ev->keyval == GDK_KEY_space) {
		if (!holds_motors(self))
			return GDK_EVENT_PROPAGATE;
		stop(NULL, NULL, self);
		return GDK_EVENT_STOP;
	}
	if (k < 0 || !holds_motors(self))
		return GDK_EVENT_PROPAGATE;
	if (!self->keys[k]) { /* auto-repeat changes nothing */
		self->keys[k] = TRUE;
		drive_from_keys(self);
	}
	return GDK_EVENT_STOP;
}

gboolean lasmap_window_key_release(GtkWidget *widget, GdkEventKey *ev);
gboolean lasmap_window_key_release(GtkWidget *widget, GdkEventKey *ev)
{
	LasmapWindow *self = LASMAP_WINDOW(widget);
	int k = key_index(ev->keyval);

	if (k < 0 || !self->keys[k])
		return GDK_EVENT_PROPAGATE;
	self->keys[k] = FALSE;
	drive_from_keys(self);
	return GDK_EVENT_STOP;
}

/* Losing the focus loses the key releases: stop rather than run on. */
static gboolean on_focus_out(GtkWidget *widget, GdkEventFocus *ev, LasmapWindow *self)
{
	(void)widget, (void)ev;
	if (self->keys[0] || self->keys[1] || self->keys[2] || self->keys[3]) {
		memset(self->keys, 0, sizeof(self->keys));
		lasmap_drive_stop(self->drive);
	}
	return GDK_EVENT_PROPAGATE;
}

static void on_pointer_moved(LasmapCanvas *canvas, double x, double y, LasmapWindow *self)
{
	char *text;

	(void)canvas;
	/* Translators: the pointer's position on the map, in metres. */
	text = g_strdup_printf(_("x %.2f m, y %.2f m"), x, y);
	gtk_label_set_text(self->pointer_label, text);
	g_free(text);
}

static void on_pointer_left(LasmapCanvas *canvas, LasmapWindow *self)
{
	(void)canvas;
	gtk_label_set_text(self->pointer_label, "");
}

/* ------------------------------------------------------------ closing */

static void on_close_response(GtkDialog *dialog, int response, LasmapWindow *self)
{
	gtk_widget_destroy(GTK_WIDGET(dialog));
	if (response == GTK_RESPONSE_ACCEPT) {
		self->closing_confirmed = TRUE;
		gtk_window_close(GTK_WINDOW(self));
	} else if (response == GTK_RESPONSE_APPLY) {
		g_action_group_activate_action(G_ACTION_GROUP(self), "save-map", NULL);
	}
}

gboolean lasmap_window_delete(GtkWidget *widget, GdkEventAny *ev);
gboolean lasmap_window_delete(GtkWidget *widget, GdkEventAny *ev)
{
	LasmapWindow *self = LASMAP_WINDOW(widget);
	GtkWidget *d;

	(void)ev;
	if (self->closing_confirmed || !self->unsaved_fn || !self->unsaved_fn(self->unsaved_data))
		return GDK_EVENT_PROPAGATE;
	d = gtk_message_dialog_new(GTK_WINDOW(self), GTK_DIALOG_MODAL | GTK_DIALOG_DESTROY_WITH_PARENT,
				   GTK_MESSAGE_QUESTION, GTK_BUTTONS_NONE, "%s",
				   _("The map has not been saved"));
	gtk_message_dialog_format_secondary_text(GTK_MESSAGE_DIALOG(d), "%s",
						 _("Quitting now loses the photoscans and the map built since it was last saved."));
	gtk_dialog_add_buttons(GTK_DIALOG(d), _("_Cancel"), GTK_RESPONSE_CANCEL,
			       _("_Save Map…"), GTK_RESPONSE_APPLY,
			       _("_Quit without saving"), GTK_RESPONSE_ACCEPT, NULL);
	gtk_dialog_set_default_response(GTK_DIALOG(d), GTK_RESPONSE_CANCEL);
	if (!g_action_group_get_action_enabled(G_ACTION_GROUP(self), "save-map"))
		gtk_dialog_set_response_sensitive(GTK_DIALOG(d), GTK_RESPONSE_APPLY, FALSE);
	g_signal_connect(d, "response", G_CALLBACK(on_close_response), self);
	gtk_widget_show(d);
	return GDK_EVENT_STOP;
}

/* ------------------------------------------------------------ hooks */

LasmapCanvas *lasmap_window_get_canvas(LasmapWindow *self)
{
	g_return_val_if_fail(LASMAP_IS_WINDOW(self), NULL);
	return self->canvas;
}

const lm_scan *lasmap_window_get_live_scan(LasmapWindow *self)
{
	g_return_val_if_fail(LASMAP_IS_WINDOW(self), NULL);
	return self->live;
}

gboolean lasmap_window_get_laser_active(LasmapWindow *self)
{
	g_return_val_if_fail(LASMAP_IS_WINDOW(self), FALSE);
	return self->laser_active;
}

gboolean lasmap_window_get_odometry(LasmapWindow *self, lm_pose *out)
{
	g_return_val_if_fail(LASMAP_IS_WINDOW(self) && out, FALSE);
	if (!self->have_odometry)
		return FALSE;
	*out = self->odometry;
	return TRUE;
}

void lasmap_window_set_live_pose_func(LasmapWindow *self, LasmapLivePoseFunc fn, gpointer data)
{
	g_return_if_fail(LASMAP_IS_WINDOW(self));
	self->live_pose_fn = fn;
	self->live_pose_data = data;
}

void lasmap_window_set_unsaved_func(LasmapWindow *self, LasmapUnsavedFunc fn, gpointer data)
{
	g_return_if_fail(LASMAP_IS_WINDOW(self));
	self->unsaved_fn = fn;
	self->unsaved_data = data;
}

GtkBox *lasmap_window_get_workflow_box(LasmapWindow *self)
{
	g_return_val_if_fail(LASMAP_IS_WINDOW(self), NULL);
	return self->workflow_box;
}

GtkBox *lasmap_window_get_panel_box(LasmapWindow *self)
{
	g_return_val_if_fail(LASMAP_IS_WINDOW(self), NULL);
	return self->panel_box;
}

GtkBox *lasmap_window_get_progress_box(LasmapWindow *self)
{
	g_return_val_if_fail(LASMAP_IS_WINDOW(self), NULL);
	return self->progress_box;
}

/* The side panel is shown while it has a visible child. */
static void update_panel(LasmapWindow *self)
{
	GList *children = gtk_container_get_children(GTK_CONTAINER(self->panel_box)), *l;
	gboolean any = FALSE;

	for (l = children; l; l = l->next)
		any = any || gtk_widget_get_visible(l->data);
	g_list_free(children);
	gtk_widget_set_visible(GTK_WIDGET(self->panel_box), any);
}

static void on_panel_child_visible(GObject *child, GParamSpec *pspec, LasmapWindow *self)
{
	(void)child, (void)pspec;
	update_panel(self);
}

static void on_panel_add(GtkContainer *box, GtkWidget *child, LasmapWindow *self)
{
	(void)box;
	g_signal_connect_object(child, "notify::visible", G_CALLBACK(on_panel_child_visible),
				self, 0);
	update_panel(self);
}

static void on_panel_remove(GtkContainer *box, GtkWidget *child, LasmapWindow *self)
{
	(void)box;
	g_signal_handlers_disconnect_by_data(child, self);
	update_panel(self);
}

/* ------------------------------------------------------------ GObject */

static void save_window_state(LasmapWindow *self)
{
	int w, h;

	if (gtk_window_is_maximized(GTK_WINDOW(self))) {
		g_settings_set_boolean(self->settings, "window-maximized", TRUE);
		return;
	}
	gtk_window_get_size(GTK_WINDOW(self), &w, &h);
	g_settings_set(self->settings, "window-size", "(ii)", w, h);
	g_settings_set_boolean(self->settings, "window-maximized", FALSE);
}

static void lasmap_window_dispose(GObject *object)
{
	LasmapWindow *self = LASMAP_WINDOW(object);

	if (self->settings && self->canvas)
		save_window_state(self);
	if (self->conn) {
		g_signal_handlers_disconnect_by_data(self->conn, self);
		g_clear_object(&self->conn);
	}
	g_clear_object(&self->drive);
	g_clear_object(&self->settings);
	g_clear_pointer(&self->live, lm_scan_free);
	G_OBJECT_CLASS(lasmap_window_parent_class)->dispose(object);
}

static void lasmap_window_get_property(GObject *object, guint id, GValue *value,
				       GParamSpec *pspec)
{
	switch (id) {
	case PROP_LASER_ACTIVE:
		g_value_set_boolean(value, LASMAP_WINDOW(object)->laser_active);
		break;
	default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
	}
}

static void lasmap_window_class_init(LasmapWindowClass *klass)
{
	GObjectClass *object_class = G_OBJECT_CLASS(klass);
	GtkWidgetClass *widget_class = GTK_WIDGET_CLASS(klass);

	object_class->dispose = lasmap_window_dispose;
	object_class->get_property = lasmap_window_get_property;
	props[PROP_LASER_ACTIVE] = g_param_spec_boolean(
		"laser-active", "Laser active", "Whether scans are arriving", FALSE,
		G_PARAM_READABLE | G_PARAM_EXPLICIT_NOTIFY | G_PARAM_STATIC_STRINGS);
	g_object_class_install_properties(object_class, N_PROPS, props);
	signals[SIG_LIVE_SCAN] = g_signal_new("live-scan", G_TYPE_FROM_CLASS(klass),
					      G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
					      G_TYPE_NONE, 1, G_TYPE_POINTER);
	signals[SIG_ODOMETRY] = g_signal_new("odometry", G_TYPE_FROM_CLASS(klass),
					     G_SIGNAL_RUN_LAST, 0, NULL, NULL, NULL,
					     G_TYPE_NONE, 1, G_TYPE_POINTER);

	g_type_ensure(LASMAP_TYPE_CANVAS);
	g_type_ensure(LASMAP_TYPE_NAV_PAD);
	gtk_widget_class_set_template_from_resource(widget_class,
						    "/org/lasmap/LasMap/lasmap-window.ui");
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, canvas);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, zoom_adjustment);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, speed_adjustment);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, nav_frame);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, nav_pad);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, map_frame);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, workflow_box);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, panel_box);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, progress_box);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, statusbar);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, connection_label);
	gtk_widget_class_bind_template_child(widget_class, LasmapWindow, pointer_label);
	gtk_widget_class_bind_template_callback(widget_class, lasmap_window_key_press);
	gtk_widget_class_bind_template_callback(widget_class, lasmap_window_key_release);
	gtk_widget_class_bind_template_callback(widget_class, lasmap_window_delete);
}

static void add_settings_action(LasmapWindow *self, const char *key)
{
	GAction *a = g_settings_create_action(self->settings, key);

	g_action_map_add_action(G_ACTION_MAP(self), a);
	g_object_unref(a);
}

static void lasmap_window_init(LasmapWindow *self)
{
	size_t i;
	int w, h;

	gtk_widget_init_template(GTK_WIDGET(self));
	self->settings = g_settings_new(LASMAP_APP_ID);
	self->drive = lasmap_drive_new();
	self->status_ctx = gtk_statusbar_get_context_id(self->statusbar, "lasmap");

	g_action_map_add_action_entries(G_ACTION_MAP(self), win_entries,
					G_N_ELEMENTS(win_entries), self);
	for (i = 0; i < G_N_ELEMENTS(workflow_actions); i++) {
		GSimpleAction *a = g_simple_action_new(workflow_actions[i], NULL);

		g_simple_action_set_enabled(a, FALSE);
		g_action_map_add_action(G_ACTION_MAP(self), G_ACTION(a));
		g_object_unref(a);
	}
	add_settings_action(self, "grid-show");
	add_settings_action(self, "grid-spacing");
	add_settings_action(self, "show-live-scan");
	add_settings_action(self, "position-kind");

	g_settings_bind(self->settings, "grid-show", self->canvas, "grid-visible",
			G_SETTINGS_BIND_GET);
	g_settings_bind(self->settings, "grid-spacing", self->canvas, "grid-spacing",
			G_SETTINGS_BIND_GET);
	g_settings_bind(self->settings, "show-live-scan", self->canvas, "live-scan-visible",
			G_SETTINGS_BIND_GET);
	g_settings_bind(self->settings, "robot-speed", self->speed_adjustment, "value",
			G_SETTINGS_BIND_DEFAULT);
	g_settings_bind(self->settings, "zoom", self->canvas, "zoom", G_SETTINGS_BIND_DEFAULT);
	g_object_bind_property(self->canvas, "zoom", self->zoom_adjustment, "value",
			       G_BINDING_BIDIRECTIONAL | G_BINDING_SYNC_CREATE);
	g_signal_connect(self->settings, "changed::position-kind", G_CALLBACK(on_kind_changed),
			 self);
	on_kind_changed(self->settings, "position-kind", self);
	g_signal_connect(self->speed_adjustment, "value-changed", G_CALLBACK(on_speed_changed),
			 self);
	on_speed_changed(self->speed_adjustment, self);

	g_signal_connect(self->nav_pad, "drive", G_CALLBACK(on_pad_drive), self);
	g_signal_connect(self->nav_pad, "release", G_CALLBACK(on_pad_release), self);
	g_signal_connect(self->canvas, "pointer-moved", G_CALLBACK(on_pointer_moved), self);
	g_signal_connect(self->canvas, "pointer-left", G_CALLBACK(on_pointer_left), self);
	g_signal_connect(self, "focus-out-event", G_CALLBACK(on_focus_out), self);
	g_signal_connect(self->panel_box, "add", G_CALLBACK(on_panel_add), self);
	g_signal_connect(self->panel_box, "remove", G_CALLBACK(on_panel_remove), self);

	g_settings_get(self->settings, "window-size", "(ii)", &w, &h);
	gtk_window_set_default_size(GTK_WINDOW(self), w, h);
	if (g_settings_get_boolean(self->settings, "window-maximized"))
		gtk_window_maximize(GTK_WINDOW(self));

	update_connection_label(self);
	update_sensitivity(self);
	lasmap_window_status(self, _("Choose Laser ▸ Subscribe to see the live scan, "
				     "Position ▸ Subscribe to drive the robot."));

	/* The keys drive the robot: the focus starts on the drawing area,
	 * not in the zoom field. */
	gtk_widget_grab_focus(GTK_WIDGET(self->canvas));

	/* Workflow hooks attach here (gui-workflow). */
}

LasmapWindow *lasmap_window_new(GtkApplication *app, const char *server)
{
	LasmapWindow *self = g_object_new(LASMAP_TYPE_WINDOW, "application", app, NULL);

	if (server)
		lasmap_window_set_server(self, server);
	return self;
}
