/* LasmapWorkflow: photoscans, alignment, map files, automatic mapping and
 * PCA, hooked into the window's actions and containers. */
#include "config.h"

#include <math.h>

#include <glib/gi18n.h>
#include <lasmap/pose.h>

#include "lasmap-align-panel.h"
#include "lasmap-automap.h"
#include "lasmap-estimate-dialog.h"
#include "lasmap-map-chooser.h"
#include "lasmap-pca-controller.h"
#include "lasmap-session-view.h"
#include "lasmap-task-bar.h"
#include "lasmap-workflow.h"

struct _LasmapWorkflow {
	GObject parent_instance;
	LasmapWindow *window;        /* weak: it owns us */
	LasmapSession *session;
	LasmapSessionView *view;
	LasmapAutomap *automap;
	LasmapPcaController *pca;
	GtkWidget *panel;
	GtkWidget *auto_toggle;
	GtkWidget *estimate;         /* the open estimate dialog, if any */
	GSettings *settings;         /* NULL when the schema is not installed */
	GSimpleAction *photoscan, *delete_last, *align, *delete_map;
	GSimpleAction *save_map, *open_map, *accept, *reject;
};

G_DEFINE_TYPE(LasmapWorkflow, lasmap_workflow, G_TYPE_OBJECT)

static void lasmap_workflow_dispose(GObject *obj)
{
	LasmapWorkflow *self = LASMAP_WORKFLOW(obj);

	g_clear_object(&self->view);
	g_clear_object(&self->automap);
	g_clear_object(&self->pca);
	g_clear_object(&self->session);
	g_clear_object(&self->settings);
	G_OBJECT_CLASS(lasmap_workflow_parent_class)->dispose(obj);
}

static void lasmap_workflow_class_init(LasmapWorkflowClass *klass)
{
	G_OBJECT_CLASS(klass)->dispose = lasmap_workflow_dispose;
}

static void lasmap_workflow_init(LasmapWorkflow *self)
{
	(void)self;
}

LasmapSession *lasmap_workflow_get_session(LasmapWorkflow *self)
{
	return self->session;
}

/* Every action's precondition (annex 5 §3.2.2): a laser to photograph,
 * two photoscans to align or delete, an alignment to accept. */
static void update_actions(LasmapWorkflow *self)
{
	guint n = lasmap_session_photoscan_count(self->session);
	gboolean laser = lasmap_window_get_laser_active(self->window);
	gboolean aligned = lasmap_session_alignment(self->session) != NULL;
	size_t scans = lm_map_count(lasmap_session_map(self->session));

	g_simple_action_set_enabled(self->photoscan, laser && n < 2);
	g_simple_action_set_enabled(self->delete_last, n == 2);
	g_simple_action_set_enabled(self->align, n == 2);
	g_simple_action_set_enabled(self->delete_map, n > 0 || scans > 0);
	g_simple_action_set_enabled(self->save_map, scans > 0);
	g_simple_action_set_enabled(self->open_map, TRUE);
	g_simple_action_set_enabled(self->accept, aligned);
	g_simple_action_set_enabled(self->reject, aligned);
	gtk_widget_set_sensitive(self->auto_toggle, laser);
	gtk_widget_set_visible(self->panel, aligned);
	lasmap_pca_controller_update(self->pca);
}

static void on_session_changed(LasmapSession *s, guint what, gpointer data)
{
	(void)s;
	(void)what;
	update_actions(data);
}

/* A key of ours in the application's schema, if it has it. */
static gboolean has_key(LasmapWorkflow *self, const char *key)
{
	g_autoptr(GSettingsSchema) schema = NULL;

	if (!self->settings)
		return FALSE;
	g_object_get(self->settings, "settings-schema", &schema, NULL);
	return schema && g_settings_schema_has_key(schema, key);
}

static void load_settings(LasmapWorkflow *self)
{
	GSettingsSchemaSource *src = g_settings_schema_source_get_default();
	g_autoptr(GSettingsSchema) schema = src ? g_settings_schema_source_lookup(src, LASMAP_APP_ID, TRUE)
						: NULL;

	if (schema)
		self->settings = g_settings_new(LASMAP_APP_ID);
	if (has_key(self, "automap-step") && has_key(self, "automap-min-score"))
		lasmap_automap_set_limits(self->automap,
					  g_settings_get_double(self->settings, "automap-step"),
					  g_settings_get_double(self->settings, "automap-min-score"));
}

static void error_dialog(LasmapWorkflow *self, const char *primary, const GError *e)
{
	lasmap_window_error(self->window, primary, e ? e->message : NULL);
}

/* ---------------------------------------------------------- photoscans */

static void on_photoscan(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWorkflow *self = data;
	const lm_scan *live = lasmap_window_get_live_scan(self->window);
	g_autoptr(GError) e = NULL;
	lm_pose odom, *po = NULL;

	(void)a;
	(void)v;
	if (!live)
		return;
	if (lasmap_window_get_odometry(self->window, &odom)) {
		/* The scan's own pose is the odometry it was taken at. */
		odom = lm_scan_pose(live);
		po = &odom;
	}
	if (!lasmap_session_take_photoscan(self->session, live, po, &e))
		error_dialog(self, _("No photoscan taken"), e);
	else
		lasmap_window_status(self->window, _("Photoscan %u taken"),
				     lasmap_session_photoscan_count(self->session));
}

static void on_delete_last(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWorkflow *self = data;
	g_autoptr(GError) e = NULL;

	(void)a;
	(void)v;
	if (!lasmap_session_delete_last(self->session, &e))
		error_dialog(self, _("Nothing deleted"), e);
}

static void delete_map_now(LasmapWorkflow *self)
{
	lasmap_session_clear(self->session);
	lasmap_canvas_clear_markers(lasmap_window_get_canvas(self->window));
	lasmap_window_status(self->window, _("Map deleted"));
}

static void on_delete_confirmed(GtkDialog *d, int response, gpointer data)
{
	gtk_widget_destroy(GTK_WIDGET(d));
	if (response == GTK_RESPONSE_ACCEPT)
		delete_map_now(data);
}

/* A question before losing unsaved work; @then runs on "yes". */
static void confirm(LasmapWorkflow *self, const char *primary, const char *button,
		    GCallback then)
{
	GtkWidget *d = gtk_message_dialog_new(GTK_WINDOW(self->window), GTK_DIALOG_MODAL,
					      GTK_MESSAGE_QUESTION, GTK_BUTTONS_NONE, "%s", primary);

	gtk_message_dialog_format_secondary_text(GTK_MESSAGE_DIALOG(d), "%s",
						 _("The map has changes that were not saved."));
	gtk_dialog_add_buttons(GTK_DIALOG(d), _("_Cancel"), GTK_RESPONSE_CANCEL, button,
			       GTK_RESPONSE_ACCEPT, NULL);
	g_signal_connect(d, "response", then, self);
	gtk_widget_show(d);
}

static void on_delete_map(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWorkflow *self = data;

	(void)a;
	(void)v;
	if (lasmap_session_unsaved(self->session))
		confirm(self, _("Delete the map?"), _("_Delete"), G_CALLBACK(on_delete_confirmed));
	else
		delete_map_now(self);
}

/* ----------------------------------------------------------- alignment */

static void on_estimate_response(GtkDialog *d, int response, gpointer data)
{
	LasmapWorkflow *self = data;
	g_autoptr(GError) e = NULL;
	lm_align_method method;
	lm_pose est;

	if (response == GTK_RESPONSE_OK &&
	    !lasmap_estimate_dialog_get(LASMAP_ESTIMATE_DIALOG(d), &est, &method))
		return; /* the dialog names the bad field and stays */
	gtk_widget_destroy(GTK_WIDGET(d));
	self->estimate = NULL;
	if (response != GTK_RESPONSE_OK)
		return;
	if (has_key(self, "align-method"))
		g_settings_set_string(self->settings, "align-method",
				      method == LM_ALIGN_HISTOGRAM ? "histogram" : "refined");
	if (!lasmap_session_align(self->session, &est, method, &e)) {
		error_dialog(self, _("The photoscans were not aligned"), e);
		return;
	}
	lasmap_window_status(self->window, _("Aligned (score %.0f %%): accept or reject the alignment"),
			     100.0 * lasmap_session_alignment(self->session)->score);
}

static void on_align(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWorkflow *self = data;
	lm_pose motion;
	gboolean odo;

	(void)a;
	(void)v;
	if (self->estimate) {
		gtk_window_present(GTK_WINDOW(self->estimate));
		return;
	}
	odo = lasmap_session_odometry_motion(self->session, &motion);
	self->estimate = lasmap_estimate_dialog_new(GTK_WINDOW(self->window), odo ? &motion : NULL);
	if (has_key(self, "align-method")) {
		g_autofree char *m = g_settings_get_string(self->settings, "align-method");

		lasmap_estimate_dialog_set_method(LASMAP_ESTIMATE_DIALOG(self->estimate),
						  g_str_equal(m, "histogram") ? LM_ALIGN_HISTOGRAM
									     : LM_ALIGN_REFINED);
	}
	g_signal_connect(self->estimate, "response", G_CALLBACK(on_estimate_response), self);
	gtk_widget_show(self->estimate);
}

static void on_accept(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWorkflow *self = data;
	g_autoptr(GError) e = NULL;

	(void)a;
	(void)v;
	if (!lasmap_session_accept(self->session, &e))
		error_dialog(self, _("The alignment was not accepted"), e);
	else
		lasmap_window_status(self->window, _("The map has %zu scans"),
				     lm_map_count(lasmap_session_map(self->session)));
}

static void on_reject(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWorkflow *self = data;
	g_autoptr(GError) e = NULL;

	(void)a;
	(void)v;
	if (!lasmap_session_reject(self->session, &e))
		error_dialog(self, _("Nothing rejected"), e);
	else
		lasmap_window_status(self->window, _("Alignment rejected: the second photoscan was removed"));
}

/* ----------------------------------------------------------- map files */

static void on_save_map(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWorkflow *self = data;

	(void)a;
	(void)v;
	lasmap_map_chooser_save(self->window, self->session);
}

static void open_now(GtkDialog *d, int response, gpointer data)
{
	LasmapWorkflow *self = data;

	if (d)
		gtk_widget_destroy(GTK_WIDGET(d));
	if (response == GTK_RESPONSE_ACCEPT)
		lasmap_map_chooser_open(self->window, self->session);
}

static void on_open_map(GSimpleAction *a, GVariant *v, gpointer data)
{
	LasmapWorkflow *self = data;

	(void)a;
	(void)v;
	if (lasmap_session_unsaved(self->session))
		confirm(self, _("Open another map?"), _("_Open"), G_CALLBACK(open_now));
	else
		open_now(NULL, GTK_RESPONSE_ACCEPT, self);
}

/* ----------------------------------------------------- live scan hooks */

/* The live scan drawn where the odometry says the robot went since the
 * reference photoscan, so that it stays on the map. */
static gboolean live_pose(const lm_scan *scan, lm_pose *out, gpointer data)
{
	LasmapWorkflow *self = data;
	lm_pose now = lm_scan_pose(scan);

	return lasmap_session_map_pose_at(self->session, &now, out);
}

static gboolean unsaved(gpointer data)
{
	LasmapWorkflow *self = data;

	return self->session && lasmap_session_unsaved(self->session);
}

static void on_live_scan(LasmapWindow *w, gpointer scan, gpointer data)
{
	LasmapWorkflow *self = data;
	lm_pose odom;

	if (lasmap_window_get_odometry(w, &odom)) {
		odom = lm_scan_pose(scan);
		lasmap_automap_feed(self->automap, scan, &odom);
	}
	/* Photoscan becomes possible with the first scan. */
	if (!g_action_get_enabled(G_ACTION(self->photoscan)) &&
	    lasmap_session_photoscan_count(self->session) < 2)
		update_actions(self);
}

static void on_laser_active(GObject *w, GParamSpec *p, gpointer data)
{
	(void)w;
	(void)p;
	update_actions(data);
}

/* ----------------------------------------------------- automatic mapping */

static void on_auto_toggled(GtkToggleButton *b, gpointer data)
{
	LasmapWorkflow *self = data;
	gboolean on = gtk_toggle_button_get_active(b);

	lasmap_automap_set_active(self->automap, on);
	lasmap_window_status(self->window, on ? _("Automatic mapping: drive the robot")
					     : _("Automatic mapping stopped"));
}

static void on_auto_step(LasmapAutomap *am, gboolean added, gpointer data)
{
	LasmapWorkflow *self = data;

	lasmap_window_status(self->window,
			     added ? _("Automatic mapping: scan added; %u added, %u refused, %u loops closed")
				   : _("Automatic mapping: scan refused; %u added, %u refused, %u loops closed"),
			     lasmap_automap_added(am), lasmap_automap_refused(am),
			     lasmap_automap_loops(am));
}

/* ----------------------------------------------------------------- new */

static GSimpleAction *hook(LasmapWorkflow *self, const char *name, GCallback cb)
{
	GSimpleAction *a = lasmap_window_lookup_action(self->window, name);

	g_signal_connect_object(a, "activate", cb, self, 0);
	return a;
}

/* Accept and Reject are the panel's: window actions of our own. */
static GSimpleAction *add_action(LasmapWorkflow *self, const char *name, GCallback cb)
{
	GSimpleAction *a = g_simple_action_new(name, NULL);

	g_signal_connect_object(a, "activate", cb, self, 0);
	g_action_map_add_action(G_ACTION_MAP(self->window), G_ACTION(a));
	g_object_unref(a); /* the window holds it */
	return a;
}

LasmapWorkflow *lasmap_workflow_attach(LasmapWindow *window)
{
	LasmapWorkflow *self = g_object_new(LASMAP_TYPE_WORKFLOW, NULL);
	LasmapCanvas *canvas = lasmap_window_get_canvas(window);
	GtkWidget *bar;

	self->window = window;
	g_object_set_data_full(G_OBJECT(window), "lasmap-workflow", self, g_object_unref);
	self->session = lasmap_session_new();
	self->view = lasmap_session_view_new(self->session, canvas);
	self->automap = lasmap_automap_new(self->session);
	load_settings(self);

	self->photoscan = hook(self, "photoscan", G_CALLBACK(on_photoscan));
	self->delete_last = hook(self, "delete-last", G_CALLBACK(on_delete_last));
	self->align = hook(self, "align", G_CALLBACK(on_align));
	self->delete_map = hook(self, "delete-map", G_CALLBACK(on_delete_map));
	self->save_map = hook(self, "save-map", G_CALLBACK(on_save_map));
	self->open_map = hook(self, "open-map", G_CALLBACK(on_open_map));
	self->accept = add_action(self, "accept-alignment", G_CALLBACK(on_accept));
	self->reject = add_action(self, "reject-alignment", G_CALLBACK(on_reject));

	self->panel = lasmap_align_panel_new();
	lasmap_align_panel_set_session(LASMAP_ALIGN_PANEL(self->panel), self->session);
	gtk_widget_set_no_show_all(self->panel, TRUE);
	/* gtk_container_add(): the window follows the panel box's "add". */
	gtk_container_add(GTK_CONTAINER(lasmap_window_get_panel_box(window)), self->panel);
	gtk_container_child_set(GTK_CONTAINER(lasmap_window_get_panel_box(window)), self->panel,
				"expand", TRUE, "fill", TRUE, NULL);

	self->auto_toggle = gtk_check_button_new_with_mnemonic(_("A_utomatic mapping"));
	gtk_widget_set_tooltip_text(self->auto_toggle,
				    _("Add scans to the map by themselves while the robot drives"));
	gtk_box_pack_start(lasmap_window_get_workflow_box(window), self->auto_toggle, FALSE, FALSE, 0);
	gtk_widget_show(self->auto_toggle);
	g_signal_connect(self->auto_toggle, "toggled", G_CALLBACK(on_auto_toggled), self);
	g_signal_connect_object(self->automap, "step", G_CALLBACK(on_auto_step), self, 0);

	bar = lasmap_task_bar_new();
	gtk_box_pack_start(lasmap_window_get_progress_box(window), bar, FALSE, FALSE, 0);
	self->pca = lasmap_pca_controller_new(window, self->session, LASMAP_TASK_BAR(bar));

	lasmap_window_set_live_pose_func(window, live_pose, self);
	lasmap_window_set_unsaved_func(window, unsaved, self);
	g_signal_connect_object(window, "live-scan", G_CALLBACK(on_live_scan), self, 0);
	g_signal_connect_object(window, "notify::laser-active", G_CALLBACK(on_laser_active), self, 0);
	g_signal_connect_object(self->session, "changed", G_CALLBACK(on_session_changed), self, 0);
	update_actions(self);
	return self;
}
