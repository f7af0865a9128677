/* Output files: a temporary renamed over a regular destination, or the
 * destination itself when it is a device, a FIFO or a descriptor. */
#include "config.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lasmap/errors.h"
#include "lm-io.h"

static void wfile_clear(lm__wfile *w)
{
	lm__temp_unregister(w->slot);
	free(w->tmp);
	free(w->path);
	free(w->target);
	memset(w, 0, sizeof(*w));
}

static int wfile_fail(lm__wfile *w, int e)
{
	int rc = lm_error_set(e == ENOMEM ? LM_ENOMEM : LM_EIO, "%s: %s", w->path,
			      strerror(e));

	if (w->f)
		fclose(w->f);
	if (w->tmp)
		unlink(w->tmp);
	wfile_clear(w);
	return rc;
}

/* mkstemp() on "<base>.tmp-XXXXXX" (beside the target) or
 * "$TMPDIR/lasmap-XXXXXX" (base NULL). */
static int make_temp(lm__wfile *w, const char *base)
{
	const char *dir = getenv("TMPDIR");
	size_t len;
	mode_t mask;
	int fd;

	if (!base)
		dir = dir && *dir ? dir : "/tmp";
	len = base ? strlen(base) : strlen(dir);
	if (!(w->tmp = malloc(len + 16)))
		return ENOMEM;
	memcpy(w->tmp, base ? base : dir, len);
	memcpy(w->tmp + len, base ? ".tmp-XXXXXX" : "/lasmap-XXXXXX",
	       base ? 12 : 15);
	fd = mkstemp(w->tmp);
	if (fd < 0) {
		free(w->tmp);
		w->tmp = NULL;
		return errno;
	}
	w->slot = lm__temp_register(w->tmp);
	/* mkstemp makes 0600; a map or scan file is ordinary user data. */
	mask = umask(0);
	umask(mask);
	if (fchmod(fd, 0666 & ~mask) != 0) {
		/* not fatal: the data is still written */
	}
	if (!(w->f = fdopen(fd, "w"))) {
		int e = errno;

		close(fd);
		return e;
	}
	return 0;
}

static int wfile_open(lm__wfile *w, const char *path, int staged)
{
	int rc, e;

	memset(w, 0, sizeof(*w));
	if (!(w->path = strdup(path)))
		return wfile_fail(w, ENOMEM);
	if ((rc = lm__output_resolve(&w->target, path)) < 0) {
		wfile_clear(w);
		return rc;
	}
	if (rc == 0 && !staged) {
		/* Never replaced: written as it is (O_TRUNC is a no-op on a
		 * device or FIFO). */
		if (!(w->f = fopen(path, "w")))
			return wfile_fail(w, errno);
		return 0;
	}
	if ((e = make_temp(w, w->target)) != 0)
		return wfile_fail(w, e);
	return 0;
}

int lm__wfile_open(lm__wfile *w, const char *path)
{
	return wfile_open(w, path, 0);
}

int lm__wfile_open_staged(lm__wfile *w, const char *path)
{
	return wfile_open(w, path, 1);
}

int lm__wfile_commit(lm__wfile *w)
{
	int e = 0, rc;

	if (!w->f)
		return lm_error_set(LM_EINVAL, "file not open");
	errno = 0;
	if (ferror(w->f) || fflush(w->f) != 0)
		e = errno ? errno : EIO;
	/* A FIFO or a terminal cannot be synced (EINVAL); a full disk shows
	 * here or at close at the latest. */
	if (!e && fsync(fileno(w->f)) != 0 && errno != EINVAL && errno != EROFS)
		e = errno;
	if (fclose(w->f) != 0 && !e)
		e = errno ? errno : EIO;
	w->f = NULL;
	if (e)
		return wfile_fail(w, e);
	if (!w->tmp) {
		wfile_clear(w);
		return 0;
	}
	if ((rc = lm__output_batch_take(w)) != 0)
		return rc < 0 ? wfile_fail(w, ENOMEM) : 0;
	rc = lm__wfile_install(w->tmp, w->target, w->path, w->slot);
	w->slot = 0; /* lm__wfile_install unregistered it */
	wfile_clear(w);
	return rc;
}

void lm__wfile_abort(lm__wfile *w)
{
	if (w->f)
		fclose(w->f);
	if (w->tmp)
		unlink(w->tmp);
	wfile_clear(w);
}
