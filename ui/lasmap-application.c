/* LasmapApplication; see lasmap-application.h. */
#include "config.h"

#include <signal.h>

#include <glib-unix.h>
#include <glib/gi18n.h>

#include "lasmap-application.h"
#include "lasmap-demo-server.h"
#include "lasmap-workflow.h"
#include "lasmap-window.h"

struct _LasmapApplication {
	GtkApplication parent_instance;
	char *server;
	char *world;
	char *lasmapd;
	gboolean demo;
	LasmapDemoServer *demo_server;
};

G_DEFINE_TYPE(LasmapApplication, lasmap_application, GTK_TYPE_APPLICATION)

static const GOptionEntry options[] = {
	{ "server", 's', 0, G_OPTION_ARG_STRING, NULL,
	  N_("Connect to the robot server lasmapd at HOST:PORT"), N_("HOST:PORT") },
	{ "demo", 'd', 0, G_OPTION_ARG_NONE, NULL,
	  N_("Start a simulated robot (lasmapd --sim) and connect to it"), NULL },
	{ "world", 'w', 0, G_OPTION_ARG_FILENAME, NULL,
	  N_("World of the simulated robot with --demo (default: the office floor)"),
	  N_("FILE") },
	{ "lasmapd", 0, G_OPTION_FLAG_HIDDEN, G_OPTION_ARG_FILENAME, NULL,
	  "The lasmapd program --demo runs", "PATH" },
	{ "check-display", 0, G_OPTION_FLAG_HIDDEN, G_OPTION_ARG_NONE, NULL,
	  "Exit with status 0 if the display can be opened, 1 if not", NULL },
	{ "version", 'V', 0, G_OPTION_ARG_NONE, NULL, N_("Show the version and exit"), NULL },
	{ NULL }
};

static int handle_local_options(GApplication *app, GVariantDict *opts)
{
	LasmapApplication *self = LASMAP_APPLICATION(app);

	if (g_variant_dict_contains(opts, "version")) {
		g_print("lasmap %s\n", PACKAGE_VERSION);
		return 0;
	}
	/* (For bootstrap.sh: is there a display to show the window on?) */
	if (g_variant_dict_contains(opts, "check-display"))
		return gtk_init_check(NULL, NULL) ? 0 : 1;
	g_variant_dict_lookup(opts, "server", "s", &self->server);
	g_variant_dict_lookup(opts, "world", "^ay", &self->world);
	g_variant_dict_lookup(opts, "lasmapd", "^ay", &self->lasmapd);
	self->demo = g_variant_dict_contains(opts, "demo");
	if (self->demo && self->server) {
		g_printerr(_("%s: --demo and --server exclude each other\n"), g_get_prgname());
		return 2;
	}
	if (self->world && !self->demo) {
		g_printerr(_("%s: --world needs --demo\n"), g_get_prgname());
		return 2;
	}
	return -1;
}

static void quit_activated(GSimpleAction *a, GVariant *v, gpointer data)
{
	GList *windows, *l;

	(void)a, (void)v;
	/* Close each window as its close button would: they may ask first. */
	windows = g_list_copy(gtk_application_get_windows(GTK_APPLICATION(data)));
	for (l = windows; l; l = l->next)
		gtk_window_close(GTK_WINDOW(l->data));
	g_list_free(windows);
}

static void about_activated(GSimpleAction *a, GVariant *v, gpointer data)
{
	static const char *authors[] = { "The LasMap authors", NULL };
	GtkWindow *parent = gtk_application_get_active_window(GTK_APPLICATION(data));

	(void)a, (void)v;
	gtk_show_about_dialog(parent, "program-name", "LasMap", "version", PACKAGE_VERSION,
			      "logo-icon-name", LASMAP_APP_ID,
			      "comments", _("Laser-scan mapping and localization for a mobile robot "
					    "with a SICK LMS range finder: photoscans aligned by "
					    "histogram cross-correlation, maps as images, "
					    "localization by principal component analysis."),
			      "authors", authors, "license-type", GTK_LICENSE_GPL_3_0,
			      "translator-credits", _("translator-credits"), NULL);
}

/* The user manual (annex 5 §3.2 of the original), in one window. */
static void manual_activated(GSimpleAction *a, GVariant *v, gpointer data)
{
	GtkWindow *parent = gtk_application_get_active_window(GTK_APPLICATION(data));
	GtkWidget *d, *scroller, *label;
	char *text;

	(void)a, (void)v;
	text = g_strdup_printf(
		"<big><b>%s</b></big>\n\n<b>%s</b>\n%s\n\n<b>%s</b>\n%s\n\n<b>%s</b>\n%s\n\n<b>%s</b>\n%s\n\n<b>%s</b>\n%s",
		_("LasMap user manual"),
		_("Driving the robot"),
		_("Choose Position ▸ Subscribe: the navigation pad comes alive. Its buttons, left to "
		  "right and top to bottom: forward turning left, forward, forward turning right; "
		  "spin anticlockwise, spin clockwise (the two blank buttons do nothing); backward "
		  "turning left, backward, backward turning right. The robot moves while a button "
		  "or an arrow key is held and stops when it is released; Space or Stop stops it. "
		  "Robot speed sets the speed in percent of the maximum. Position ▸ Stage simulator "
		  "sends velocities, Position ▸ Real robot sends motor percentages."),
		_("Seeing the laser"),
		_("Choose Laser ▸ Subscribe: the live scan is drawn around the robot; Laser ▸ Show "
		  "live scan hides or shows it. The drawing area is at 1 pixel per centimetre at "
		  "zoom 100 %; the wheel zooms, dragging pans, Centre brings the origin back, the "
		  "status bar shows the pointer's position in metres. Grid sets the grid lines."),
		_("Building a map"),
		_("Photoscan freezes the live scan: the first is drawn in black, the second in "
		  "magenta. Align asks for an estimate of the motion between them (x to the right "
		  "and y forward in metres, the angle in degrees clockwise; empty means 0), finds "
		  "the rotation and translation by cross-correlating histograms, and redraws the "
		  "second photoscan where it belongs. Accept adds it to the global map (blue) and "
		  "moves the robot symbol (a red dot with an arrow); Reject removes it. Delete last "
		  "removes the second photoscan, Delete map everything."),
		_("Saving the map"),
		_("File ▸ Save Map writes the map as an image (black background and white "
		  "obstacles as Stage reads it, or the ROS convention with its YAML file) or as a "
		  "map file that File ▸ Open Map resumes."),
		_("Localization by PCA"),
		_("PCA ▸ Compute PCA builds the eigenscans of a set of simulated scans, PCA ▸ Open "
		  "PCA file reads a saved one, and PCA ▸ Localize shows the most likely poses of "
		  "the live scan on the map."));
	d = gtk_dialog_new_with_buttons(_("User Manual"), parent,
					GTK_DIALOG_DESTROY_WITH_PARENT | GTK_DIALOG_USE_HEADER_BAR,
					NULL, NULL);
	gtk_window_set_default_size(GTK_WINDOW(d), 560, 520);
	scroller = gtk_scrolled_window_new(NULL, NULL);
	gtk_widget_set_vexpand(scroller, TRUE);
	label = gtk_label_new(NULL);
	gtk_label_set_markup(GTK_LABEL(label), text);
	gtk_label_set_line_wrap(GTK_LABEL(label), TRUE);
	gtk_label_set_xalign(GTK_LABEL(label), 0);
	gtk_label_set_selectable(GTK_LABEL(label), TRUE);
	g_object_set(label, "margin", 12, NULL);
	gtk_container_add(GTK_CONTAINER(scroller), label);
	gtk_container_add(GTK_CONTAINER(gtk_dialog_get_content_area(GTK_DIALOG(d))), scroller);
	g_signal_connect(d, "response", G_CALLBACK(gtk_widget_destroy), NULL);
	gtk_widget_show_all(d);
	g_free(text);
}

static const GActionEntry app_entries[] = {
	{ "quit", quit_activated },
	{ "about", about_activated },
	{ "manual", manual_activated },
};

static const struct { const char *action; const char *accels[3]; } accels[] = {
	{ "app.quit", { "<Control>q", NULL } },
	{ "app.manual", { "F1", NULL } },
	{ "win.show-help-overlay", { "<Control>question", NULL } },
	{ "win.save-map", { "<Control>s", NULL } },
	{ "win.open-map", { "<Control>o", NULL } },
	{ "win.photoscan", { "<Control>p", NULL } },
	{ "win.align", { "<Control>l", NULL } },
	{ "win.zoom-100", { "<Control>0", NULL } },
	{ "win.zoom-fit", { "<Control>f", NULL } },
	{ "win.zoom-in", { "<Control>plus", "<Control>equal", NULL } },
	{ "win.zoom-out", { "<Control>minus", NULL } },
	{ "win.centre", { "Home", NULL } },
	{ "win.grid-show", { "<Control>g", NULL } },
};

/* SIGINT, SIGTERM: end as Quit does, so that the demo server stops too. */
static gboolean on_signal(gpointer data)
{
	g_application_quit(G_APPLICATION(data));
	return G_SOURCE_CONTINUE;
}

static void startup(GApplication *app)
{
	GtkCssProvider *css;
	size_t i;

	G_APPLICATION_CLASS(lasmap_application_parent_class)->startup(app);
	g_action_map_add_action_entries(G_ACTION_MAP(app), app_entries,
					G_N_ELEMENTS(app_entries), app);
	for (i = 0; i < G_N_ELEMENTS(accels); i++)
		gtk_application_set_accels_for_action(GTK_APPLICATION(app), accels[i].action,
						      accels[i].accels);
	css = gtk_css_provider_new();
	gtk_css_provider_load_from_resource(css, "/org/lasmap/LasMap/lasmap.css");
	gtk_style_context_add_provider_for_screen(gdk_screen_get_default(),
						  GTK_STYLE_PROVIDER(css),
						  GTK_STYLE_PROVIDER_PRIORITY_APPLICATION);
	g_object_unref(css);
	gtk_icon_theme_add_resource_path(gtk_icon_theme_get_default(), "/org/lasmap/LasMap/icons");
	gtk_window_set_default_icon_name(LASMAP_APP_ID);
	g_unix_signal_add(SIGINT, on_signal, app);
	g_unix_signal_add(SIGTERM, on_signal, app);
}

/* The demo's lasmapd listens (connect to it) or has ended (say so). */
static void on_demo_server(const char *address, const char *why, gpointer data)
{
	LasmapWindow *win = data;

	if (address) {
		lasmap_window_set_server(win, address);
		lasmap_window_status(win, _("Demo: a simulated robot. Choose Laser ▸ Subscribe and "
					    "Position ▸ Subscribe."));
	} else {
		lasmap_window_status(win, _("The simulated robot stopped: %s"), why);
	}
}

static void activate(GApplication *app)
{
	LasmapApplication *self = LASMAP_APPLICATION(app);
	GtkWindow *win = gtk_application_get_active_window(GTK_APPLICATION(app));
	const char *server = self->server;
	GError *error = NULL;
	GSettings *settings;
	char *saved = NULL;

	if (win) {
		gtk_window_present(win);
		return;
	}
	if (!server && !self->demo) {
		settings = g_settings_new(LASMAP_APP_ID);
		saved = g_settings_get_string(settings, "server");
		g_object_unref(settings);
		server = saved;
	}
	win = GTK_WINDOW(lasmap_window_new(GTK_APPLICATION(app), server));
	/* The map-building workflow plugs into the window's hooks. */
	lasmap_workflow_attach(LASMAP_WINDOW(win));
	if (self->demo) {
		self->demo_server = lasmap_demo_server_start(self->lasmapd, self->world,
							     on_demo_server, win, &error);
		if (!self->demo_server) {
			char *msg = g_strdup_printf(_("Cannot start the demo server: %s"),
						    error->message);

			g_printerr("%s: %s\n", g_get_prgname(), msg);
			lasmap_window_status(LASMAP_WINDOW(win), "%s", msg);
			g_free(msg);
			g_error_free(error);
		} else {
			lasmap_window_status(LASMAP_WINDOW(win), _("Starting the simulated robot…"));
		}
	}
	gtk_window_present(win);
	g_free(saved);
}

static void shutdown(GApplication *app)
{
	LasmapApplication *self = LASMAP_APPLICATION(app);

	G_APPLICATION_CLASS(lasmap_application_parent_class)->shutdown(app);
	lasmap_demo_server_stop(self->demo_server);
	self->demo_server = NULL;
}

static void finalize(GObject *object)
{
	LasmapApplication *self = LASMAP_APPLICATION(object);

	lasmap_demo_server_stop(self->demo_server);
	g_free(self->server);
	g_free(self->world);
	g_free(self->lasmapd);
	G_OBJECT_CLASS(lasmap_application_parent_class)->finalize(object);
}

static void lasmap_application_class_init(LasmapApplicationClass *klass)
{
	GApplicationClass *app_class = G_APPLICATION_CLASS(klass);

	G_OBJECT_CLASS(klass)->finalize = finalize;
	app_class->handle_local_options = handle_local_options;
	app_class->startup = startup;
	app_class->activate = activate;
	app_class->shutdown = shutdown;
}

static void lasmap_application_init(LasmapApplication *self)
{
	GOptionEntry *entries = g_memdup2(options, sizeof(options));
	size_t i;

	/* Translated here: N_() only marks them. */
	for (i = 0; entries[i].long_name; i++) {
		if (!(entries[i].flags & G_OPTION_FLAG_HIDDEN)) {
			entries[i].description = _(entries[i].description);
			if (entries[i].arg_description)
				entries[i].arg_description = _(entries[i].arg_description);
		}
	}
	g_application_add_main_option_entries(G_APPLICATION(self), entries);
	g_free(entries);
	g_application_set_option_context_summary(G_APPLICATION(self),
						 _("Build maps from laser scans and localize a robot in them."));
}

LasmapApplication *lasmap_application_new(void)
{
	return g_object_new(LASMAP_TYPE_APPLICATION, "application-id", LASMAP_APP_ID,
			    "flags", G_APPLICATION_NON_UNIQUE,
			    "resource-base-path", "/org/lasmap/LasMap", NULL);
}
