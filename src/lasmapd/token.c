/* The access token. */
#include "config.h"

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "token.h"

int lmd_token_load(char *out, size_t outlen, const char *path, char *err, size_t errlen,
		   int *world_readable)
{
	char buf[LMD_TOKEN_MAX + 2];
	struct stat st;
	ssize_t n;
	size_t len;
	int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY);

	if (fd < 0) {
		snprintf(err, errlen, _("cannot open the token file %s: %s"), path, strerror(errno));
		return -1;
	}
	if (fstat(fd, &st) < 0 || !S_ISREG(st.st_mode)) {
		snprintf(err, errlen, _("the token file %s is not a regular file"), path);
		close(fd);
		return -1;
	}
	if (world_readable)
		*world_readable = (st.st_mode & S_IROTH) != 0;
	n = read(fd, buf, sizeof(buf) - 1);
	close(fd);
	if (n < 0) {
		snprintf(err, errlen, _("cannot read the token file %s: %s"), path, strerror(errno));
		return -1;
	}
	buf[n] = '\0';
	len = strcspn(buf, "\r\n");
	if (len == (size_t)n && (size_t)n > LMD_TOKEN_MAX) {
		snprintf(err, errlen, _("the token in %s is longer than %d bytes"), path, LMD_TOKEN_MAX);
		return -1;
	}
	if (len < 16) {
		snprintf(err, errlen, _("the token in %s is shorter than 16 bytes"), path);
		return -1;
	}
	if (len + 1 > outlen) {
		snprintf(err, errlen, _("the token in %s is too long"), path);
		return -1;
	}
	memcpy(out, buf, len);
	out[len] = '\0';
	memset(buf, 0, sizeof(buf));
	return 0;
}

int lmd_token_equal(const char *token, const void *given, size_t n)
{
	const volatile unsigned char *a = (const unsigned char *)token;
	const unsigned char *b = given;
	size_t tlen = strlen(token), i;
	unsigned diff = (unsigned)(tlen ^ n);

	/* Walk the given bytes whatever the token's length; index the token
	 * modulo its length so that nothing branches on a mismatch. */
	for (i = 0; i < n; i++)
		diff |= (unsigned)(a[tlen ? i % tlen : 0] ^ b[i]);
	return diff == 0 && tlen > 0;
}
