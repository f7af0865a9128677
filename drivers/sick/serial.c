/* termios serial port for the LMS: raw 8N1, LMS rates, exclusive use. */
#include "config.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <string.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "lasmap/errors.h"
#include "lm-sick-serial.h"

static speed_t speed_of(long baud)
{
	switch (baud) {
	case 9600: return B9600;
	case 19200: return B19200;
	case 38400: return B38400;
	case 500000: return B500000;
	default: return 0;
	}
}

long lm__sick_serial_baud_of(int fd)
{
	struct termios t;

	if (tcgetattr(fd, &t) < 0)
		return 0;
	switch (cfgetospeed(&t)) {
	case B9600: return 9600;
	case B19200: return 19200;
	case B38400: return 38400;
	case B500000: return 500000;
	default: return 0;
	}
}

int lm__sick_serial_set_baud(int fd, long baud)
{
	speed_t sp = speed_of(baud);
	struct termios t;

	if (!sp)
		return lm_error_set(LM_EINVAL, "%ld baud is not an LMS rate", baud);
	if (tcgetattr(fd, &t) < 0 || cfsetispeed(&t, sp) < 0 ||
	    cfsetospeed(&t, sp) < 0 || tcsetattr(fd, TCSANOW, &t) < 0)
		return lm_error_set(LM_EIO, "cannot set %ld baud: %s", baud,
				    strerror(errno));
	return 0;
}

int lm__sick_serial_open(int *out, const char *path, struct termios *saved)
{
	struct termios t;
	int fd, e;

	fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0) {
		e = errno;
		if (e == EBUSY)
			return lm_error_set(LM_EBUSY, "%s: port busy (another program has it open)",
					    path);
		if (e == ENOENT || e == ENODEV || e == ENXIO)
			return lm_error_set(LM_ENODEV, "%s: no such device", path);
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(e));
	}
	if (flock(fd, LOCK_EX | LOCK_NB) < 0) {
		e = errno;
		close(fd);
		if (e == EWOULDBLOCK)
			return lm_error_set(LM_EBUSY, "%s: port busy (another program has it open)",
					    path);
		return lm_error_set(LM_EIO, "%s: lock: %s", path, strerror(e));
	}
	if (tcgetattr(fd, &t) < 0) {
		e = errno;
		close(fd);
		return lm_error_set(LM_EIO, "%s: not a serial port: %s", path, strerror(e));
	}
	*saved = t;
	/* Raw 8N1, no flow control, reads return what is there. */
	cfmakeraw(&t);
	t.c_cflag &= ~(tcflag_t)(CSTOPB | PARENB | CRTSCTS | CSIZE);
	t.c_cflag |= CS8 | CLOCAL | CREAD;
	t.c_iflag &= ~(tcflag_t)(IXON | IXOFF | IXANY);
	t.c_cc[VMIN] = 0;
	t.c_cc[VTIME] = 0;
	cfsetispeed(&t, B9600);
	cfsetospeed(&t, B9600);
	if (tcsetattr(fd, TCSANOW, &t) < 0) {
		e = errno;
		close(fd);
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(e));
	}
	/* Other opens now fail with EBUSY (root passes TIOCEXCL; the flock
	 * above still keeps a second driver out). */
	ioctl(fd, TIOCEXCL);
	tcflush(fd, TCIOFLUSH);
	*out = fd;
	return 0;
}

void lm__sick_serial_close(int fd, const struct termios *saved)
{
	if (fd < 0)
		return;
	if (saved)
		tcsetattr(fd, TCSANOW, saved);
	ioctl(fd, TIOCNXCL);
	flock(fd, LOCK_UN);
	close(fd);
}

static double clock_s(clockid_t id)
{
	struct timespec ts;

	clock_gettime(id, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double lm__sick_mono(void)
{
	return clock_s(CLOCK_MONOTONIC);
}

double lm__sick_wall(void)
{
	return clock_s(CLOCK_REALTIME);
}

int lm__sick_serial_write(int fd, const uint8_t *buf, size_t n, long baud,
			  int timeout_ms)
{
	double deadline = lm__sick_mono() + timeout_ms / 1000.0;
	int one_by_one = baud > 38400;
	size_t off = 0;

	while (off < n) {
		size_t want = one_by_one ? 1 : n - off;
		ssize_t w = write(fd, buf + off, want);

		if (w > 0) {
			off += (size_t)w;
			if (one_by_one && off < n) {
				struct timespec gap = { 0, 60000 };

				nanosleep(&gap, NULL);
			}
			continue;
		}
		if (w < 0 && errno == EINTR)
			continue;
		if (w < 0 && (errno == EIO || errno == ENXIO || errno == ENODEV))
			return lm_error_set(LM_ENODEV, "device unplugged (write: %s)",
					    strerror(errno));
		if (w < 0 && errno != EAGAIN)
			return lm_error_set(LM_EIO, "write: %s", strerror(errno));
		{
			struct pollfd p = { fd, POLLOUT, 0 };
			int left = (int)((deadline - lm__sick_mono()) * 1000.0);

			if (left <= 0)
				return lm_error_set(LM_ETIMEOUT, "write timed out");
			if (poll(&p, 1, left) > 0 && (p.revents & (POLLHUP | POLLERR)))
				return lm_error_set(LM_ENODEV, "device unplugged (hang-up)");
		}
	}
	return 0;
}
