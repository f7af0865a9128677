/* lasmap: the desktop application. */
#include "config.h"

#include <locale.h>
#include <stdlib.h>

#include <glib/gi18n.h>

#include "lasmap-application.h"

/* Run from the build tree, the schema compiled there (ui/) is used when
 * none is installed, through the documented GSETTINGS_SCHEMA_DIR. */
static void find_schema(void)
{
	GSettingsSchemaSource *src = g_settings_schema_source_get_default();
	GSettingsSchema *schema = src ? g_settings_schema_source_lookup(src, LASMAP_APP_ID, TRUE)
				      : NULL;
	char *built;

	if (schema) {
		g_settings_schema_unref(schema);
		return;
	}
	built = g_build_filename(LASMAP_BUILDDIR, "ui", "gschemas.compiled", NULL);
	if (g_file_test(built, G_FILE_TEST_IS_REGULAR)) {
		char *dir = g_path_get_dirname(built);

		g_setenv("GSETTINGS_SCHEMA_DIR", dir, TRUE);
		g_free(dir);
	}
	g_free(built);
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

	app = lasmap_application_new();
	status = g_application_run(G_APPLICATION(app), argc, argv);
	g_object_unref(app);
	return status;
}
