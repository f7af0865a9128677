/* Output files (lasmap/output.h, wfile.c, output.c) and inputs read
 * once (lasmap/input.h): what is replaced and what is written, batches,
 * the temporaries a signal handler removes. */
#include "config.h"

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lasmap.h>
#include "lm-io.h"

#include "test-util.h"

static void put(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");

	ck_assert(f != NULL);
	fputs(text, f);
	ck_assert_int_eq(fclose(f), 0);
}

static void is(const char *path, const char *text)
{
	char *t = tu_read(path, NULL);

	ck_assert_msg(t != NULL, "%s unreadable", path);
	ck_assert_str_eq(t, text);
	free(t);
}

/* Files in the directory of path whose name holds ".tmp-". */
static int temporaries(const char *path)
{
	char dir[4096], *slash;
	struct dirent *d;
	DIR *dp;
	int n = 0;

	snprintf(dir, sizeof(dir), "%s", path);
	slash = strrchr(dir, '/');
	ck_assert(slash != NULL);
	*slash = '\0';
	ck_assert((dp = opendir(dir)) != NULL);
	while ((d = readdir(dp)))
		n += strstr(d->d_name, ".tmp-") != NULL;
	closedir(dp);
	return n;
}

static void write_file(const char *path, const char *text, int staged)
{
	lm__wfile w;

	ck_assert_int_eq(staged ? lm__wfile_open_staged(&w, path)
				: lm__wfile_open(&w, path), 0);
	fputs(text, w.f);
	ck_assert_msg(lm__wfile_commit(&w) == 0, "%s", lm_error_detail());
}

START_TEST(test_fifo_written)
{
	char fifo[4096], got[4096], cmd[9000];
	struct stat st;
	int staged;

	for (staged = 0; staged < 2; staged++) {
		snprintf(fifo, sizeof(fifo), "%s", tu_tmp("out.fifo"));
		snprintf(got, sizeof(got), "%s", tu_tmp("fifo.got"));
		snprintf(cmd, sizeof(cmd), "rm -f '%s' && mkfifo '%s' && "
			 "(timeout 20 cat '%s' > '%s' &)", fifo, fifo, fifo, got);
		ck_assert_int_eq(system(cmd), 0);
		write_file(fifo, "through the pipe\n", staged);
		ck_assert_int_eq(lstat(fifo, &st), 0);
		ck_assert_msg(S_ISFIFO(st.st_mode), "the FIFO was replaced");
		/* The reader has the data once the writer closed. */
		for (int i = 0; i < 100 && (stat(got, &st) != 0 || st.st_size == 0); i++)
			usleep(20000);
		is(got, "through the pipe\n");
		ck_assert_int_eq(temporaries(fifo), 0);
	}
}
END_TEST

START_TEST(test_links)
{
	char target[4096], link[4096], fd1[4096];
	struct stat st;

	snprintf(target, sizeof(target), "%s", tu_tmp("target.txt"));
	snprintf(link, sizeof(link), "%s", tu_tmp("link.txt"));
	put(target, "old\n");
	ck_assert_int_eq(symlink(target, link), 0);
	write_file(link, "new\n", 0);
	ck_assert_int_eq(lstat(link, &st), 0);
	ck_assert_msg(S_ISLNK(st.st_mode), "the link was replaced");
	is(target, "new\n");
	/* A link to a device: the device is written, the link stays. */
	snprintf(fd1, sizeof(fd1), "%s", tu_tmp("fd"));
	ck_assert_int_eq(symlink("/dev/null", fd1), 0);
	write_file(fd1, "gone\n", 1);
	ck_assert_int_eq(lstat(fd1, &st), 0);
	ck_assert(S_ISLNK(st.st_mode));
	{
		char *t = NULL;

		/* /dev/stdout leads into /proc: a descriptor, written. */
		ck_assert_int_eq(lm__output_resolve(&t, "/dev/stdout"), 0);
		ck_assert_ptr_null(t);
		ck_assert_int_eq(lm__output_resolve(&t, link), 1);
		ck_assert_str_eq(t, target);
		free(t);
	}
}
END_TEST

START_TEST(test_check)
{
	char dir[4096];

	ck_assert_int_eq(lm_output_check(tu_tmp("new.txt")), 0);
	ck_assert_int_eq(access(tu_tmp("new.txt"), F_OK), -1);
	ck_assert_int_eq(temporaries(tu_tmp("new.txt")), 0);
	ck_assert_int_eq(lm_output_check("/nonexistent-dir/x"), LM_EIO);
	ck_assert_str_eq(lm_error_detail(), "/nonexistent-dir/x: No such file or directory");
	snprintf(dir, sizeof(dir), "%s", tu_tmp("adir"));
	ck_assert_int_eq(mkdir(dir, 0755), 0);
	ck_assert_int_eq(lm_output_check(dir), LM_EIO);
	ck_assert_msg(strstr(lm_error_detail(), "Is a directory") != NULL, "%s",
		      lm_error_detail());
	ck_assert_int_eq(lm_output_check("/dev/null"), 0);
	ck_assert_int_eq(lm_output_check(NULL), LM_EINVAL);
}
END_TEST

START_TEST(test_batch)
{
	char a[4096], b[4096];
	lm_output_batch *batch, *second;

	snprintf(a, sizeof(a), "%s", tu_tmp("a.txt"));
	snprintf(b, sizeof(b), "%s", tu_tmp("b.txt"));
	put(a, "old a\n");
	put(b, "old b\n");
	/* Freed without a commit: nothing changes, nothing is left. */
	ck_assert_int_eq(lm_output_batch_new(&batch), 0);
	ck_assert_int_eq(lm_output_batch_new(&second), LM_EINVAL);
	write_file(a, "new a\n", 0);
	write_file(b, "new b\n", 1);
	is(a, "old a\n");
	ck_assert_int_eq(temporaries(a), 2);
	lm_output_batch_free(batch);
	is(a, "old a\n");
	is(b, "old b\n");
	ck_assert_int_eq(temporaries(a), 0);
	/* Committed: both. */
	ck_assert_int_eq(lm_output_batch_new(&batch), 0);
	write_file(a, "new a\n", 0);
	write_file(b, "new b\n", 1);
	ck_assert_int_eq(lm_output_batch_commit(batch), 0);
	lm_output_batch_free(batch);
	is(a, "new a\n");
	is(b, "new b\n");
	ck_assert_int_eq(temporaries(a), 0);
	/* The batch is over: writes go straight in again. */
	write_file(a, "after\n", 0);
	is(a, "after\n");
}
END_TEST

START_TEST(test_remove_temporaries)
{
	lm__wfile w, v;
	lm_output_batch *batch;

	ck_assert_int_eq(lm__wfile_open(&w, tu_tmp("open.txt")), 0);
	ck_assert_int_eq(lm_output_batch_new(&batch), 0);
	write_file(tu_tmp("held.txt"), "held\n", 0);
	ck_assert_int_eq(temporaries(tu_tmp("x")), 2);
	/* What a SIGTERM handler does. */
	lm_output_remove_temporaries();
	ck_assert_int_eq(temporaries(tu_tmp("x")), 0);
	lm_output_batch_free(batch);
	lm__wfile_abort(&w);
	/* The table frees its slots: far more files than slots in turn. */
	for (int i = 0; i < 100; i++) {
		ck_assert_int_eq(lm__wfile_open(&v, tu_tmp("many.txt")), 0);
		ck_assert_int_gt(v.slot, 0);
		lm__wfile_abort(&v);
	}
}
END_TEST

START_TEST(test_input_pipe)
{
	int fds[2];
	lm_input *in;
	pid_t pid;

	ck_assert_int_eq(pipe(fds), 0);
	pid = fork();
	ck_assert_int_ge(pid, 0);
	if (pid == 0) {
		close(fds[0]);
		if (write(fds[1], "POLAR 3 -90 90 8\n1 2 3\n", 23) != 23)
			_exit(1);
		_exit(0);
	}
	close(fds[1]);
	{
		char name[64];
		lm_scan *s;

		snprintf(name, sizeof(name), "/proc/self/fd/%d", fds[0]);
		ck_assert_int_eq(lm_input_open(&in, name), 0);
		/* Opened twice, read whole twice. */
		for (int k = 0; k < 2; k++) {
			ck_assert_msg(lm_scan_load(&s, lm_input_path(in), LM_SCAN_FORMAT_AUTO) == 0,
				      "%s", lm_error_detail());
			ck_assert_uint_eq(lm_scan_size(s), 3);
			lm_scan_free(s);
		}
		lm_input_free(in);
	}
	close(fds[0]);
	ck_assert_int_eq(lm_input_open(&in, "/nonexistent-dir/x"), LM_EIO);
	ck_assert_int_eq(lm_input_open(&in, "/"), LM_EIO);
	ck_assert_str_eq(lm_error_detail(), "/: Is a directory");
	/* A regular file is itself. */
	put(tu_tmp("plain.txt"), "1 2\n");
	ck_assert_int_eq(lm_input_open(&in, tu_tmp("plain.txt")), 0);
	ck_assert_str_eq(lm_input_path(in), tu_tmp("plain.txt"));
	lm_input_free(in);
}
END_TEST

static Suite *output_suite(void)
{
	Suite *s = suite_create("output");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_fifo_written);
	tcase_add_test(tc, test_links);
	tcase_add_test(tc, test_check);
	tcase_add_test(tc, test_batch);
	tcase_add_test(tc, test_remove_temporaries);
	tcase_add_test(tc, test_input_pipe);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(output_suite());
}
