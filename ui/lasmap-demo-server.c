/* LasmapDemoServer: lasmapd --sim as a child; see lasmap-demo-server.h. */
#include "config.h"

#include <errno.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <glib/gi18n.h>

#include "lasmap-demo-server.h"

struct LasmapDemoServer {
	GSubprocess *proc;
	char *address;
};

/* Whether this program runs from the build tree (libtool puts the real
 * binary in ui/.libs/). */
static gboolean uninstalled(void)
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

	if (uninstalled())
		for (i = 0; i < G_N_ELEMENTS(built); i++) {
			char *p = g_build_filename(LASMAP_BUILDDIR, built[i], NULL);

			if (g_file_test(p, G_FILE_TEST_IS_REGULAR | G_FILE_TEST_IS_EXECUTABLE))
				return p;
			g_free(p);
		}
	return g_build_filename(BINDIR, "lasmapd", NULL);
}

char *lasmap_locate_data(const char *name)
{
	if (uninstalled())
		return g_build_filename(LASMAP_SRCDIR, "data", name, NULL);
	return g_build_filename(PKGDATADIR, name, NULL);
}

/* A loopback port free now (the kernel's choice); lasmapd binds it right
 * after, and the client retries until it does. */
static int free_port(GError **error)
{
	struct sockaddr_in a = { 0 };
	socklen_t len = sizeof(a);
	int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0), port = -1;

	a.sin_family = AF_INET;
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	if (fd >= 0 && bind(fd, (struct sockaddr *)&a, sizeof(a)) == 0 &&
	    getsockname(fd, (struct sockaddr *)&a, &len) == 0)
		port = ntohs(a.sin_port);
	else
		g_set_error(error, G_IO_ERROR, g_io_error_from_errno(errno),
			    _("no free loopback port: %s"), g_strerror(errno));
	if (fd >= 0)
		close(fd);
	return port;
}

static void child_setup(gpointer data)
{
	(void)data;
	prctl(PR_SET_PDEATHSIG, SIGTERM);
}

LasmapDemoServer *lasmap_demo_server_start(const char *lasmapd, const char *world,
					   GError **error)
{
	GSubprocessLauncher *launcher;
	LasmapDemoServer *self;
	char *prog = lasmapd ? g_strdup(lasmapd) : lasmap_locate_lasmapd();
	char *file = world ? g_strdup(world) : lasmap_locate_data("office.yaml");
	char *listen = NULL;
	int port = free_port(error);

	if (port < 0)
		goto fail;
	if (!g_file_test(file, G_FILE_TEST_IS_REGULAR)) {
		g_set_error(error, G_IO_ERROR, G_IO_ERROR_NOT_FOUND, _("no world file %s"), file);
		goto fail;
	}
	listen = g_strdup_printf("127.0.0.1:%d", port);
	launcher = g_subprocess_launcher_new(G_SUBPROCESS_FLAGS_NONE);
	g_subprocess_launcher_set_child_setup(launcher, child_setup, NULL, NULL);
	self = g_new0(LasmapDemoServer, 1);
	self->proc = g_subprocess_launcher_spawn(launcher, error, prog, "--sim", file,
						 "--listen", listen, NULL);
	g_object_unref(launcher);
	if (!self->proc) {
		g_free(self);
		goto fail;
	}
	self->address = listen;
	g_free(prog);
	g_free(file);
	return self;
fail:
	g_free(listen);
	g_free(prog);
	g_free(file);
	return NULL;
}

const char *lasmap_demo_server_address(LasmapDemoServer *self)
{
	return self->address;
}

void lasmap_demo_server_stop(LasmapDemoServer *self)
{
	int i;

	if (!self)
		return;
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
	g_free(self->address);
	g_free(self);
}
