/* LasmapDemoServer: lasmapd --sim as a child; see lasmap-demo-server.h. */
#include "config.h"

#include <signal.h>
#include <sys/prctl.h>

#include <glib/gi18n.h>
#include <glib/gstdio.h>

#include "lasmap-demo-server.h"

struct LasmapDemoServer {
	GSubprocess *proc;
	char *dir;        /* temporary, holds the port file */
	char *port_file;
	guint watch;      /* the port file's timer */
	GCancellable *cancel;
	gboolean ready;
	LasmapDemoServerFunc fn;
	gpointer data;
};

/* Whether this program runs from the build tree (libtool puts the real
 * binary in ui/.libs/). */
gboolean lasmap_running_uninstalled(void)
{
	char *exe = g_file_read_link("/proc/self/exe", NULL);
	gboolean in_tree = exe && g_str_has_prefix(exe, LASMAP_BUILDDIR "/");

	g_free(exe);
	return in_tree;
}

char *lasmap_locate_lasmapd(void)
{
	static const char *const built[] = { "src/lasmapd", "src/lasmapd/lasmapd" };
	size_t i;

	if (lasmap_running_uninstalled())
		for (i = 0; i < G_N_ELEMENTS(built); i++) {
			char *p = g_build_filename(LASMAP_BUILDDIR, built[i], NULL);

			/* (g_file_test is true when any one test is.) */
			if (g_file_test(p, G_FILE_TEST_IS_REGULAR) &&
			    g_file_test(p, G_FILE_TEST_IS_EXECUTABLE))
				return p;
			g_free(p);
		}
	return g_build_filename(BINDIR, "lasmapd", NULL);
}

char *lasmap_locate_data(const char *name)
{
	if (lasmap_running_uninstalled())
		return g_build_filename(LASMAP_SRCDIR, "data", name, NULL);
	return g_build_filename(PKGDATADIR, name, NULL);
}

static void child_setup(gpointer data)
{
	(void)data;
	prctl(PR_SET_PDEATHSIG, SIGTERM);
}

static gboolean watch_port_file(gpointer data)
{
	LasmapDemoServer *self = data;
	char *text = NULL, *end = NULL, *address;
	guint64 port;

	if (!g_file_get_contents(self->port_file, &text, NULL, NULL))
		return G_SOURCE_CONTINUE;
	port = g_ascii_strtoull(text, &end, 10);
	if (end == text || port == 0 || port > 65535) {
		g_free(text); /* (being written) */
		return G_SOURCE_CONTINUE;
	}
	g_free(text);
	self->watch = 0;
	self->ready = TRUE;
	address = g_strdup_printf("127.0.0.1:%u", (unsigned)port);
	self->fn(address, NULL, self->data);
	g_free(address);
	return G_SOURCE_REMOVE;
}

static void on_child_exit(GObject *proc, GAsyncResult *res, gpointer data)
{
	LasmapDemoServer *self;
	char *why;

	if (!g_subprocess_wait_finish(G_SUBPROCESS(proc), res, NULL))
		return; /* cancelled: being stopped */
	self = data;
	if (self->watch) {
		g_source_remove(self->watch);
		self->watch = 0;
	}
	if (g_subprocess_get_if_exited(G_SUBPROCESS(proc)))
		why = g_strdup_printf(_("lasmapd exited with status %d"),
				      g_subprocess_get_exit_status(G_SUBPROCESS(proc)));
	else
		why = g_strdup_printf(_("lasmapd was killed by signal %d"),
				      g_subprocess_get_term_sig(G_SUBPROCESS(proc)));
	self->fn(NULL, why, self->data);
	g_free(why);
}

LasmapDemoServer *lasmap_demo_server_start(const char *lasmapd, const char *world,
					   LasmapDemoServerFunc fn, gpointer data,
					   GError **error)
{
	GSubprocessLauncher *launcher;
	LasmapDemoServer *self;
	char *prog = lasmapd ? g_strdup(lasmapd) : lasmap_locate_lasmapd();
	char *file = world ? g_strdup(world) : lasmap_locate_data("office.yaml");
	char *dir = NULL;

	g_return_val_if_fail(fn != NULL, NULL);
	if (!g_file_test(file, G_FILE_TEST_IS_REGULAR)) {
		g_set_error(error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND, _("no world file %s"), file);
		goto fail;
	}
	dir = g_dir_make_tmp("lasmap-demo-XXXXXX", error);
	if (!dir)
		goto fail;
	self = g_new0(LasmapDemoServer, 1);
	self->dir = dir;
	self->port_file = g_build_filename(dir, "port", NULL);
	self->fn = fn;
	self->data = data;
	launcher = g_subprocess_launcher_new(G_SUBPROCESS_FLAGS_NONE);
	g_subprocess_launcher_set_child_setup(launcher, child_setup, NULL, NULL);
	self->proc = g_subprocess_launcher_spawn(launcher, error, prog, "--sim", file,
						 "--listen", "127.0.0.1:0",
						 "--port-file", self->port_file, NULL);
	g_object_unref(launcher);
	if (!self->proc) {
		g_rmdir(dir);
		g_free(self->port_file);
		g_free(self);
		goto fail;
	}
	self->cancel = g_cancellable_new();
	g_subprocess_wait_async(self->proc, self->cancel, on_child_exit, self);
	self->watch = g_timeout_add(50, watch_port_file, self);
	g_free(prog);
	g_free(file);
	return self;
fail:
	g_free(dir);
	g_free(prog);
	g_free(file);
	return NULL;
}

void lasmap_demo_server_stop(LasmapDemoServer *self)
{
	int i;

	if (!self)
		return;
	if (self->watch)
		g_source_remove(self->watch);
	g_cancellable_cancel(self->cancel);
	g_subprocess_send_signal(self->proc, SIGTERM);
	/* GLib reaps the child in its worker thread: the identifier goes
	 * away then. */
	for (i = 0; i < 40 && g_subprocess_get_identifier(self->proc); i++)
		g_usleep(50 * 1000);
	if (g_subprocess_get_identifier(self->proc)) {
		g_subprocess_force_exit(self->proc);
		g_subprocess_wait(self->proc, NULL, NULL);
	}
	g_object_unref(self->proc);
	g_object_unref(self->cancel);
	g_unlink(self->port_file);
	g_rmdir(self->dir);
	g_free(self->port_file);
	g_free(self->dir);
	g_free(self);
}
