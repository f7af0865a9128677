/* lasmap: the desktop application. */
#include "config.h"

#include <locale.h>
#include <stdlib.h>

#include <glib/gi18n.h>

#include "lasmap/pca.h"
#include "lasmap-application.h"
#include "lasmap-demo-server.h"

/* Run from the build tree, the schema compiled there (ui/) comes first,
 * through the documented GSETTINGS_SCHEMA_DIR (set before GSettings reads
 * it). */
static void find_schema(void)
{
	const char *old = g_getenv("GSETTINGS_SCHEMA_DIR");
	char *dir, *path;

	if (!lasmap_running_uninstalled())
		return;
	dir = g_build_filename(LASMAP_BUILDDIR, "ui", NULL);
	path = old && *old ? g_strconcat(dir, G_SEARCHPATH_SEPARATOR_S, old, NULL) : g_strdup(dir);
	g_setenv("GSETTINGS_SCHEMA_DIR", path, TRUE);
	g_free(path);
	g_free(dir);
}

int main(int argc, char **argv)
{
	LasmapApplication *app;
	const char *dir;
	int status;

	setlocale(LC_ALL, "");
	/* LASMAP_LOCALEDIR: a catalogue not installed yet (the tests'). */
	dir = g_getenv("LASMAP_LOCALEDIR");
	bindtextdomain(GETTEXT_PACKAGE, dir && *dir ? dir : LOCALEDIR);
	bind_textdomain_codeset(GETTEXT_PACKAGE, "UTF-8");
	textdomain(GETTEXT_PACKAGE);
	g_set_prgname("lasmap");
	g_set_application_name("LasMap");
	find_schema();
	/* The PCA build's threads and the localization's small calls each
	 * run BLAS on their own thread: a pool of BLAS's own beside them
	 * only competes for the cores. */
	lm_pca_blas_threads(1);

	app = lasmap_application_new();
	status = g_application_run(G_APPLICATION(app), argc, argv);
	g_object_unref(app);
	return status;
}
