/* Where outputs go (regular files replaced, others written), batches of
 * outputs committed together, and the table of temporaries a signal
 * handler may unlink. */
#include "config.h"

#include <errno.h>
#include <limits.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lasmap/errors.h"
#include "lasmap/output.h"
#include "lm-io.h"

/* ------------------------------------------------------------ temporaries */

/* Fixed storage, so that a signal handler reads names without locks or
 * memory that may be freed under it: a slot is FREE, being FILLED (or
 * emptied) by its owner, or READY to be unlinked. */
enum { TEMP_SLOTS = 32, TEMP_FREE = 0, TEMP_FILLED = 1, TEMP_READY = 2 };

static struct {
	atomic_int state;
	char path[PATH_MAX];
} temps[TEMP_SLOTS];

int lm__temp_register(const char *path)
{
	size_t len = strlen(path);
	int i;

	if (len >= PATH_MAX)
		return 0;
	for (i = 0; i < TEMP_SLOTS; i++) {
		int expect = TEMP_FREE;

		if (atomic_compare_exchange_strong(&temps[i].state, &expect,
						   TEMP_FILLED)) {
			memcpy(temps[i].path, path, len + 1);
			atomic_store(&temps[i].state, TEMP_READY);
			return i + 1;
		}
	}
	return 0;
}

void lm__temp_unregister(int id)
{
	if (id < 1 || id > TEMP_SLOTS)
		return;
	atomic_store(&temps[id - 1].state, TEMP_FILLED);
	temps[id - 1].path[0] = '\0';
	atomic_store(&temps[id - 1].state, TEMP_FREE);
}

void lm_output_remove_temporaries(void)
{
	int i, saved = errno;

	for (i = 0; i < TEMP_SLOTS; i++)
		if (atomic_load(&temps[i].state) == TEMP_READY)
			unlink(temps[i].path);
	errno = saved;
}

/* ------------------------------------------------------------ destinations */

static int starts_with(const char *s, const char *prefix)
{
	return strncmp(s, prefix, strlen(prefix)) == 0;
}

/* A copy of the directory part of p ("." if none). */
static char *dir_of(const char *p)
{
	const char *slash = strrchr(p, '/');
	size_t n = slash ? (size_t)(slash - p) : 1;
	char *d = malloc(n + 1);

	if (!d)
		return NULL;
	if (!slash)
		memcpy(d, ".", 1);
	else if (n == 0)
		memcpy(d, "/", n = 1);
	else
		memcpy(d, p, n);
	d[n] = '\0';
	return d;
}

/* Follow symbolic links by hand: a link to a regular file means that
 * file; a link that lives in /proc (/dev/stdout leads to
 * /proc/self/fd/1) is a descriptor, to be written, not replaced. */
int lm__output_resolve(char **target, const char *path)
{
	char *p = strdup(path);
	int hops;

	if (!p)
		return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
	for (hops = 0; hops < 40; hops++) {
		char link[PATH_MAX], *dir, *real, *next;
		struct stat st;
		ssize_t n;
		int proc;

		if (lstat(p, &st) != 0 || S_ISREG(st.st_mode)) {
			/* Missing (or unreachable: creating it will say why). */
			*target = p;
			return 1;
		}
		if (!S_ISLNK(st.st_mode))
			break;
		if (!(dir = dir_of(p))) {
			free(p);
			return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
		}
		real = realpath(dir, NULL);
		proc = real && starts_with(real, "/proc/");
		free(real);
		n = proc ? -1 : readlink(p, link, sizeof(link) - 1);
		if (n < 0) {
			free(dir);
			break;
		}
		link[n] = '\0';
		next = malloc(strlen(dir) + (size_t)n + 2);
		if (next) {
			if (link[0] == '/')
				strcpy(next, link);
			else
				sprintf(next, "%s/%s", dir, link);
		}
		free(dir);
		free(p);
		if (!(p = next))
			return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
	}
	free(p);
	return 0;
}

static int copy_into(const char *tmp, const char *path)
{
	char buf[65536];
	FILE *in = fopen(tmp, "rb"), *out;
	size_t got;
	int e = 0;

	if (!in)
		return errno;
	if (!(out = fopen(path, "w"))) {
		e = errno;
		fclose(in);
		return e;
	}
	while (!e && (got = fread(buf, 1, sizeof(buf), in)) > 0)
		if (fwrite(buf, 1, got, out) != got)
			e = errno ? errno : EIO;
	if (!e && ferror(in))
		e = errno ? errno : EIO;
	fclose(in);
	if (fclose(out) != 0 && !e)
		e = errno ? errno : EIO;
	return e;
}

int lm__wfile_install(const char *tmp, const char *target, const char *path,
		      int slot)
{
	int e = 0;

	if (target ? rename(tmp, target) != 0 : (e = copy_into(tmp, path)) != 0) {
		if (!e)
			e = errno;
		unlink(tmp);
		lm__temp_unregister(slot);
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(e));
	}
	if (!target)
		unlink(tmp);
	lm__temp_unregister(slot);
	return 0;
}

int lm_output_check(const char *path)
{
	char *target = NULL;
	int rc;

	if (!path || !*path)
		return lm_error_set(LM_EINVAL, "no output file given");
	if ((rc = lm__output_resolve(&target, path)) < 0)
		return rc;
	if (rc == 0) {
		struct stat st;

		if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
			return lm_error_set(LM_EIO, "%s: %s", path, strerror(EISDIR));
		if (access(path, W_OK) != 0)
			return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
		return 0;
	}
	{
		/* The one sure test that the file can be made: make one. */
		size_t len = strlen(target);
		char *probe = malloc(len + 16);
		int fd;

		if (!probe) {
			free(target);
			return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
		}
		memcpy(probe, target, len);
		memcpy(probe + len, ".tmp-XXXXXX", 12);
		fd = mkstemp(probe);
		rc = fd < 0 ? lm_error_set(LM_EIO, "%s: %s", path, strerror(errno)) : 0;
		if (fd >= 0) {
			close(fd);
			unlink(probe);
		}
		free(probe);
		free(target);
	}
	return rc;
}

/* ------------------------------------------------------------ batches */

typedef struct held {
	char *tmp, *target, *path;
	int slot;
} held;

struct lm_output_batch {
	held *files;
	size_t n, cap;
};

static _Thread_local lm_output_batch *current;

int lm_output_batch_new(lm_output_batch **out)
{
	lm_output_batch *b;

	if (!out)
		return lm_error_set(LM_EINVAL, "output batch: no output");
	if (current)
		return lm_error_set(LM_EINVAL, "output batch: one is already open");
	if (!(b = calloc(1, sizeof(*b))))
		return lm_error_set(LM_ENOMEM, "output batch: out of memory");
	current = b;
	*out = b;
	return 0;
}

int lm__output_batch_active(void)
{
	return current != NULL;
}

int lm__output_batch_take(lm__wfile *w)
{
	lm_output_batch *b = current;
	held *h;

	if (!b)
		return 0;
	if (b->n == b->cap) {
		size_t cap = b->cap ? 2 * b->cap : 4;
		held *nf = realloc(b->files, cap * sizeof(*nf));

		if (!nf)
			return LM_ENOMEM;
		b->files = nf;
		b->cap = cap;
	}
	h = &b->files[b->n++];
	h->tmp = w->tmp;
	h->target = w->target;
	h->path = w->path;
	h->slot = w->slot;
	memset(w, 0, sizeof(*w));
	return 1;
}

static void held_free(held *h)
{
	free(h->tmp);
	free(h->target);
	free(h->path);
	memset(h, 0, sizeof(*h));
}

int lm_output_batch_commit(lm_output_batch *b)
{
	size_t i;
	int rc = 0;

	if (!b)
		return lm_error_set(LM_EINVAL, "output batch: none");
	if (current == b)
		current = NULL;
	for (i = 0; i < b->n; i++) {
		held *h = &b->files[i];

		if (rc == 0) {
			rc = lm__wfile_install(h->tmp, h->target, h->path, h->slot);
		} else {
			unlink(h->tmp);
			lm__temp_unregister(h->slot);
		}
		held_free(h);
	}
	b->n = 0;
	return rc;
}

void lm_output_batch_free(lm_output_batch *b)
{
	size_t i;

	if (!b)
		return;
	if (current == b)
		current = NULL;
	for (i = 0; i < b->n; i++) {
		unlink(b->files[i].tmp);
		lm__temp_unregister(b->files[i].slot);
		held_free(&b->files[i]);
	}
	free(b->files);
	free(b);
}
