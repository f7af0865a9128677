/* Save map… and Open map…: file choosers over the session. */
#include "config.h"

#include <glib/gi18n.h>

#include "lasmap-map-chooser.h"

char *lasmap_map_chooser_target(const char *name, LasmapMapFormat filter,
				LasmapMapFormat *format)
{
	static const char *const ext[] = { ".eps", ".yaml", ".lmap" };

	if (g_str_has_suffix(name, ".pgm") || g_str_has_suffix(name, ".pnm")) {
		/* A bare image: the filter says which convention. */
		*format = filter == LASMAP_MAP_FORMAT_ROS ? LASMAP_MAP_FORMAT_ROS
							  : LASMAP_MAP_FORMAT_STAGE;
		return g_strdup(name);
	}
	if (g_str_has_suffix(name, ".eps") || g_str_has_suffix(name, ".yaml") ||
	    g_str_has_suffix(name, ".lmap")) {
		*format = lasmap_map_format_for_path(name);
		return g_strdup(name);
	}
	*format = filter;
	return g_strconcat(name, ext[filter], NULL);
}

char *lasmap_chooser_take_path(GtkDialog *chooser, int response)
{
	char *path = NULL;

	if (response == GTK_RESPONSE_ACCEPT)
		path = gtk_file_chooser_get_filename(GTK_FILE_CHOOSER(chooser));
	gtk_widget_destroy(GTK_WIDGET(chooser));
	return path;
}

static GtkFileFilter *add_filter(GtkFileChooser *fc, const char *name,
				 const char *const *patterns, LasmapMapFormat format)
{
	GtkFileFilter *f = gtk_file_filter_new();

	gtk_file_filter_set_name(f, name);
	for (; *patterns; patterns++)
		gtk_file_filter_add_pattern(f, *patterns);
	g_object_set_data(G_OBJECT(f), "lasmap-format", GINT_TO_POINTER(format));
	gtk_file_chooser_add_filter(fc, f);
	return f;
}

static void add_filters(GtkFileChooser *fc, gboolean saving)
{
	static const char *const stage[] = { "*.eps", "*.pgm", "*.pnm", NULL };
	static const char *const ros[] = { "*.yaml", "*.pgm", NULL };
	static const char *const lmap[] = { "*.lmap", "*.lmap.gz", NULL };

	if (!saving) {
		add_filter(fc, _("LasMap map (*.lmap)"), lmap, LASMAP_MAP_FORMAT_LMAP);
		return;
	}
	add_filter(fc, _("Stage map: EPS and PGM, black background (*.eps, *.pgm)"), stage,
		   LASMAP_MAP_FORMAT_STAGE);
	add_filter(fc, _("ROS map_server map: PGM and YAML (*.yaml)"), ros,
		   LASMAP_MAP_FORMAT_ROS);
	add_filter(fc, _("LasMap map, can be opened again (*.lmap)"), lmap,
		   LASMAP_MAP_FORMAT_LMAP);
}

typedef struct {
	LasmapWindow *window;
	LasmapSession *session;
} Ctx;

static void ctx_free(gpointer p, GClosure *closure)
{
	Ctx *c = p;

	(void)closure;
	g_object_unref(c->session);
	g_object_unref(c->window);
	g_free(c);
}

static void on_save_response(GtkDialog *d, int response, gpointer data)
{
	Ctx *c = data;
	GtkFileFilter *f = gtk_file_chooser_get_filter(GTK_FILE_CHOOSER(d));
	LasmapMapFormat filter = f ? GPOINTER_TO_INT(g_object_get_data(G_OBJECT(f), "lasmap-format"))
				   : LASMAP_MAP_FORMAT_STAGE;
	g_autofree char *name = NULL, *path = NULL;
	g_autoptr(GError) error = NULL;
	LasmapMapFormat format;

	if (response != GTK_RESPONSE_ACCEPT) {
		gtk_widget_destroy(GTK_WIDGET(d));
		return;
	}
	name = gtk_file_chooser_get_filename(GTK_FILE_CHOOSER(d));
	gtk_widget_destroy(GTK_WIDGET(d));
	if (!name)
		return;
	path = lasmap_map_chooser_target(name, filter, &format);
	if (!lasmap_session_save(c->session, path, format, &error)) {
		lasmap_window_error(c->window, _("The map was not saved"), error->message);
		return;
	}
	if (format == LASMAP_MAP_FORMAT_STAGE && g_str_has_suffix(path, ".eps"))
		lasmap_window_status(c->window, _("Map saved as %s and %s.pnm"), path, path);
	else
		lasmap_window_status(c->window, _("Map saved as %s"), path);
}

static GtkWidget *chooser(LasmapWindow *window, gboolean saving)
{
	GtkWidget *d = gtk_file_chooser_dialog_new(saving ? _("Save map") : _("Open map"),
						   GTK_WINDOW(window),
						   saving ? GTK_FILE_CHOOSER_ACTION_SAVE
							  : GTK_FILE_CHOOSER_ACTION_OPEN,
						   _("_Cancel"), GTK_RESPONSE_CANCEL,
						   saving ? _("_Save") : _("_Open"),
						   GTK_RESPONSE_ACCEPT, NULL);

	gtk_window_set_modal(GTK_WINDOW(d), TRUE);
	gtk_dialog_set_default_response(GTK_DIALOG(d), GTK_RESPONSE_ACCEPT);
	add_filters(GTK_FILE_CHOOSER(d), saving);
	return d;
}

static Ctx *ctx_new(LasmapWindow *window, LasmapSession *session)
{
	Ctx *c = g_new(Ctx, 1);

	c->window = g_object_ref(window);
	c->session = g_object_ref(session);
	return c;
}

void lasmap_map_chooser_save(LasmapWindow *window, LasmapSession *session)
{
	GtkWidget *d = chooser(window, TRUE);

	gtk_file_chooser_set_do_overwrite_confirmation(GTK_FILE_CHOOSER(d), TRUE);
	/* The original's advice: a name ending in .eps. */
	gtk_file_chooser_set_current_name(GTK_FILE_CHOOSER(d), "mapa.eps");
	g_signal_connect_data(d, "response", G_CALLBACK(on_save_response),
			      ctx_new(window, session), ctx_free, 0);
	gtk_widget_show(d);
}

static void on_open_response(GtkDialog *d, int response, gpointer data)
{
	Ctx *c = data;
	g_autofree char *path = lasmap_chooser_take_path(d, response);
	g_autoptr(GError) error = NULL;

	if (!path)
		return;
	if (!lasmap_session_open(c->session, path, &error)) {
		lasmap_window_error(c->window, _("The map was not opened"), error->message);
		return;
	}
	lasmap_window_status(c->window,
			     g_dngettext(GETTEXT_PACKAGE, "Opened %s: %zu scan",
					 "Opened %s: %zu scans",
					 lm_map_count(lasmap_session_map(c->session))),
			     path, lm_map_count(lasmap_session_map(c->session)));
}

void lasmap_map_chooser_open(LasmapWindow *window, LasmapSession *session)
{
	GtkWidget *d = chooser(window, FALSE);

	g_signal_connect_data(d, "response", G_CALLBACK(on_open_response),
			      ctx_new(window, session), ctx_free, 0);
	gtk_widget_show(d);
}
