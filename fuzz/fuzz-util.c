/* Helpers of the fuzz targets (fuzz.h). */
#include "config.h"

#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "fuzz.h"

int fuzz_file(char path[static 32], const void *data, size_t size)
{
	const char *p = data;
	int fd = memfd_create("fuzz-input", MFD_CLOEXEC);

	if (fd < 0)
		return -1;
	while (size > 0) {
		ssize_t k = write(fd, p, size);

		if (k <= 0) {
			close(fd);
			return -1;
		}
		p += k;
		size -= (size_t)k;
	}
	snprintf(path, 32, "/proc/self/fd/%d", fd);
	return fd;
}

void fuzz_file_close(int fd)
{
	if (fd >= 0)
		close(fd);
}

size_t fuzz_split(const uint8_t *data, size_t size, const uint8_t **rest,
		  size_t *nrest)
{
	const size_t k = sizeof(FUZZ_SEP) - 1;
	const uint8_t *s = size >= k ? memmem(data, size, FUZZ_SEP, k) : NULL;

	if (!s) {
		*rest = NULL;
		*nrest = 0;
		return size;
	}
	*rest = s + k;
	*nrest = size - (size_t)(s - data) - k;
	return (size_t)(s - data);
}
