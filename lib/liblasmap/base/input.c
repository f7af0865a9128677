/* Inputs that are not regular files (a pipe, /dev/stdin, a FIFO) are
 * read once, into an unlinked temporary file, because the readers look
 * at a file's first bytes, read some formats in two places at once and
 * rewind others. */
#include "config.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lasmap/errors.h"
#include "lasmap/input.h"
#include "lm-io.h"

static int copy_fd(int to, int from)
{
	char buf[65536];

	for (;;) {
		ssize_t got = read(from, buf, sizeof(buf)), put = 0;

		if (got == 0)
			return 0;
		if (got < 0) {
			if (errno == EINTR)
				continue;
			return errno;
		}
		while (put < got) {
			ssize_t n = write(to, buf + put, (size_t)(got - put));

			if (n < 0) {
				if (errno == EINTR)
					continue;
				return errno;
			}
			put += n;
		}
	}
}

int lm__input_open(lm__input *in, const char *path)
{
	const char *dir = getenv("TMPDIR");
	struct stat st;
	int src, e;

	in->fd = -1;
	in->path = path;
	if (stat(path, &st) != 0)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
	if (S_ISDIR(st.st_mode))
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(EISDIR));
	if (S_ISREG(st.st_mode))
		return 0;
	if ((src = open(path, O_RDONLY)) < 0)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
	in->fd = open(dir && *dir ? dir : "/tmp", O_TMPFILE | O_RDWR, 0600);
	if (in->fd < 0) {
		e = errno;
		close(src);
		return lm_error_set(LM_EIO, "%s: cannot keep a copy in %s: %s", path,
				    dir && *dir ? dir : "/tmp", strerror(e));
	}
	e = copy_fd(in->fd, src);
	close(src);
	if (e) {
		lm__input_close(in);
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(e));
	}
	/* Opening the descriptor's /proc name gives each reader its own
	 * offset in the copy. */
	snprintf(in->name, sizeof(in->name), "/proc/self/fd/%d", in->fd);
	in->path = in->name;
	return 0;
}

void lm__input_close(lm__input *in)
{
	if (in->fd >= 0)
		close(in->fd);
	in->fd = -1;
}

struct lm_input {
	lm__input in;
	char *path;
};

int lm_input_open(lm_input **out, const char *path)
{
	lm_input *in;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "no input file given");
	if (!(in = calloc(1, sizeof(*in))) || !(in->path = strdup(path))) {
		free(in);
		return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
	}
	if ((rc = lm__input_open(&in->in, in->path)) < 0) {
		free(in->path);
		free(in);
		return rc;
	}
	*out = in;
	return 0;
}

const char *lm_input_path(const lm_input *in)
{
	return in->in.fd >= 0 ? in->in.path : in->path;
}

void lm_input_free(lm_input *in)
{
	if (!in)
		return;
	lm__input_close(&in->in);
	free(in->path);
	free(in);
}
