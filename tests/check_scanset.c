/* Scan sets: both formats, conversion, byte layout and broken files. */
#include "config.h"

#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include <lasmap.h>

#include "test-util.h"

static const lm_scanset_info geom181 = {
	181, 0, -1.5707963267948966, 0.017453292519943295, 8.191
};

/* Scan k of a reproducible set: ranges quantised to 1 mm as the LMS
 * gives them, with a few rays without echo. */
static void make_scan(unsigned k, size_t n, lm_pose *pose, float *r)
{
	size_t i;

	tu_seed(1000 + k);
	pose->x = tu_uniform(-10, 10);
	pose->y = tu_uniform(-10, 10);
	pose->theta = tu_uniform(-M_PI, M_PI);
	for (i = 0; i < n; i++) {
		double v = tu_uniform(0.0, 9.0);

		r[i] = v > 8.191 ? INFINITY : (float)(floor(v * 1000.0) / 1000.0);
	}
}

static void write_set(const char *path, lm_scanset_format f, unsigned count)
{
	float r[LM_SCAN_MAX_RAYS];
	lm_scanset_writer *w = NULL;
	lm_pose p;
	unsigned k;

	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &geom181, f), 0);
	for (k = 0; k < count; k++) {
		make_scan(k, geom181.rays, &p, r);
		ck_assert_int_eq(lm_scanset_writer_add(w, &p, r), 0);
	}
	ck_assert_uint_eq(lm_scanset_writer_count(w), count);
	ck_assert_int_eq(lm_scanset_writer_close(w), 0);
}

static void check_set(const char *path, lm_scanset_format f, unsigned count)
{
	float r[LM_SCAN_MAX_RAYS], e[LM_SCAN_MAX_RAYS];
	lm_scanset_reader *rd = NULL;
	const lm_scanset_info *in;
	lm_pose p, q;
	unsigned k;
	int pass;

	ck_assert_msg(lm_scanset_reader_open(&rd, path) == 0, "%s",
		      lm_error_detail());
	ck_assert_int_eq(lm_scanset_reader_format(rd), f);
	in = lm_scanset_reader_info(rd);
	ck_assert_uint_eq(in->rays, 181);
	ck_assert_uint_eq(in->count, count);
	ck_assert_double_eq(in->start_angle, geom181.start_angle);
	ck_assert_double_eq(in->step, geom181.step);
	ck_assert_double_eq(in->max_range, geom181.max_range);
	for (pass = 0; pass < 2; pass++) {
		for (k = 0; k < count; k++) {
			ck_assert_msg(lm_scanset_reader_next(rd, &p, r) == 1, "%s",
				      lm_error_detail());
			make_scan(k, 181, &q, e);
			ck_assert_double_eq(p.x, q.x);
			ck_assert_double_eq(p.y, q.y);
			ck_assert_double_eq(p.theta, q.theta);
			ck_assert_mem_eq(r, e, sizeof(float) * 181);
		}
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 0);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 0);
		ck_assert_int_eq(lm_scanset_reader_rewind(rd), 0);
	}
	lm_scanset_reader_close(rd);
}

START_TEST(test_binary_round_trip)
{
	const char *path = tu_tmp("set.lss");

	write_set(path, LM_SCANSET_BINARY, 57);
	check_set(path, LM_SCANSET_BINARY, 57);
}
END_TEST

START_TEST(test_text_round_trip)
{
	const char *path = tu_tmp("set.txt");

	write_set(path, LM_SCANSET_TEXT, 23);
	check_set(path, LM_SCANSET_TEXT, 23);
}
END_TEST

START_TEST(test_empty_set)
{
	float r[LM_SCAN_MAX_RAYS];
	lm_scanset_reader *rd;
	lm_pose p;
	int f;

	for (f = LM_SCANSET_BINARY; f <= LM_SCANSET_TEXT; f++) {
		const char *path = tu_tmp(f == LM_SCANSET_TEXT ? "e.txt" : "e.lss");

		write_set(path, (lm_scanset_format)f, 0);
		ck_assert_int_eq(lm_scanset_reader_open(&rd, path), 0);
		ck_assert_uint_eq(lm_scanset_reader_info(rd)->count, 0);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 0);
		lm_scanset_reader_close(rd);
	}
}
END_TEST

/* The header and one record, byte by byte: little-endian on any host. */
START_TEST(test_binary_layout)
{
	static const unsigned char head[64] = {
		'L', 'M', 'S', 'C', 'N', 'S', 'E', 'T',
		1, 0, 0, 0,  64, 0, 0, 0,  3, 0, 0, 0,  0, 0, 0, 0,
		2, 0, 0, 0, 0, 0, 0, 0,
		0, 0, 0, 0, 0, 0, 0xf0, 0xbf,   /* -1.0 */
		0, 0, 0, 0, 0, 0, 0xe0, 0x3f,   /* 0.5 */
		0, 0, 0, 0, 0, 0, 0x20, 0x40,   /* 8.0 */
		0, 0, 0, 0, 0, 0, 0, 0
	};
	static const unsigned char rec0[36] = {
		0, 0, 0, 0, 0, 0, 0xf0, 0x3f,   /* x = 1.0 */
		0, 0, 0, 0, 0, 0, 0, 0xc0,      /* y = -2.0 */
		0, 0, 0, 0, 0, 0, 0xd0, 0x3f,   /* theta = 0.25 */
		0, 0, 0x80, 0x3f,               /* 1.0f */
		0, 0, 0x80, 0x7f,               /* +inf */
		0, 0, 0x20, 0x40                /* 2.5f */
	};
	const lm_scanset_info g = { 3, 99, -1.0, 0.5, 8.0 };
	const float r0[3] = { 1.0f, INFINITY, 2.5f }, r1[3] = { 0, 0, 8.0f };
	const lm_pose p0 = { 1.0, -2.0, 0.25 }, p1 = { 0, 0, 0 };
	const char *path = tu_tmp("layout.lss");
	lm_scanset_writer *w;
	unsigned char *b;
	size_t len;

	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &g, LM_SCANSET_BINARY), 0);
	ck_assert_int_eq(lm_scanset_writer_add(w, &p0, r0), 0);
	ck_assert_int_eq(lm_scanset_writer_add(w, &p1, r1), 0);
	ck_assert_int_eq(lm_scanset_writer_close(w), 0);
	b = (unsigned char *)tu_read(path, &len);
	ck_assert_uint_eq(len, 64 + 2 * 36);
	ck_assert_mem_eq(b, head, 64);
	ck_assert_mem_eq(b + 64, rec0, 36);
	free(b);
}
END_TEST

/* Text written under a ',' locale is the same bytes as in C. */
START_TEST(test_text_locale)
{
	char a[4096], b[4096];
	char *ta, *tb;

	snprintf(a, sizeof(a), "%s", tu_tmp("c.txt"));
	snprintf(b, sizeof(b), "%s", tu_tmp("es.txt"));
	write_set(a, LM_SCANSET_TEXT, 3);
	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	write_set(b, LM_SCANSET_TEXT, 3);
	check_set(b, LM_SCANSET_TEXT, 3);
	setlocale(LC_ALL, "C");
	ta = tu_read(a, NULL);
	tb = tu_read(b, NULL);
	ck_assert_str_eq(ta, tb);
	ck_assert(strchr(ta, ',') == NULL);
	/* Short forms: a 1 mm reading is written as it was measured. */
	ck_assert(strstr(ta, "\nrays 181\n") != NULL);
	ck_assert(strstr(ta, " inf") != NULL);
	free(ta);
	free(tb);
}
END_TEST

/* binary -> text -> binary gives the very same bytes (no loss). */
START_TEST(test_convert)
{
	char bin[4096], txt[4096], back[4096];
	char *x, *y;
	size_t lx, ly;

	snprintf(bin, sizeof(bin), "%s", tu_tmp("conv.lss"));
	snprintf(txt, sizeof(txt), "%s", tu_tmp("conv.txt"));
	snprintf(back, sizeof(back), "%s", tu_tmp("conv2.lss"));
	write_set(bin, LM_SCANSET_BINARY, 31);
	ck_assert_int_eq(lm_scanset_convert(bin, txt, LM_SCANSET_TEXT), 0);
	check_set(txt, LM_SCANSET_TEXT, 31);
	ck_assert_int_eq(lm_scanset_convert(txt, back, LM_SCANSET_BINARY), 0);
	x = tu_read(bin, &lx);
	y = tu_read(back, &ly);
	ck_assert_uint_eq(lx, ly);
	ck_assert_mem_eq(x, y, lx);
	free(x);
	free(y);
}
END_TEST

START_TEST(test_gzip_text)
{
	char txt[4096], gz[4096];
	char *t;
	size_t len;
	gzFile g;

	snprintf(txt, sizeof(txt), "%s", tu_tmp("z.txt"));
	snprintf(gz, sizeof(gz), "%s", tu_tmp("z.txt.gz"));
	write_set(txt, LM_SCANSET_TEXT, 9);
	t = tu_read(txt, &len);
	g = gzopen(gz, "wb");
	ck_assert(g != NULL);
	ck_assert_int_eq(gzwrite(g, t, (unsigned)len), (int)len);
	ck_assert_int_eq(gzclose(g), Z_OK);
	free(t);
	check_set(gz, LM_SCANSET_TEXT, 9);
}
END_TEST

START_TEST(test_block_and_scans)
{
	const char *path = tu_tmp("block.lss");
	float *rows = malloc(10 * 181 * sizeof(float));
	float e[LM_SCAN_MAX_RAYS];
	lm_scanset_reader *rd;
	lm_scanset_writer *w;
	lm_pose poses[10], q;
	lm_scan *s;
	size_t got, total = 0, i;
	unsigned k;

	write_set(path, LM_SCANSET_BINARY, 25);
	ck_assert_int_eq(lm_scanset_reader_open(&rd, path), 0);
	do {
		ck_assert_int_eq(lm_scanset_reader_read_block(rd, poses, rows, 10, &got), 0);
		for (i = 0; i < got; i++) {
			make_scan((unsigned)(total + i), 181, &q, e);
			ck_assert_double_eq(poses[i].y, q.y);
			ck_assert_mem_eq(rows + i * 181, e, sizeof(float) * 181);
		}
		total += got;
	} while (got > 0);
	ck_assert_uint_eq(total, 25);
	/* As lm_scan objects, and back through the writer. */
	ck_assert_int_eq(lm_scanset_reader_rewind(rd), 0);
	ck_assert_int_eq(lm_scanset_writer_open(&w, tu_tmp("scans.lss"), &geom181,
						LM_SCANSET_BINARY), 0);
	for (k = 0; k < 25; k++) {
		ck_assert_int_eq(lm_scanset_reader_next_scan(rd, &s), 1);
		make_scan(k, 181, &q, e);
		ck_assert_double_eq(lm_scan_pose(s).theta, q.theta);
		for (i = 0; i < 181; i++)
			ck_assert_int_eq(lm_scan_status(s, i),
					 isinf(e[i]) ? LM_RAY_OUT_OF_RANGE : LM_RAY_VALID);
		ck_assert_int_eq(lm_scanset_writer_add_scan(w, s), 0);
		lm_scan_free(s);
	}
	ck_assert_int_eq(lm_scanset_reader_next_scan(rd, &s), 0);
	ck_assert_int_eq(lm_scanset_writer_close(w), 0);
	lm_scanset_reader_close(rd);
	check_set(tu_tmp("scans.lss"), LM_SCANSET_BINARY, 25);
	free(rows);
}
END_TEST

START_TEST(test_writer_refuses)
{
	char path[4096];
	float r[LM_SCAN_MAX_RAYS];
	lm_scanset_writer *w = (lm_scanset_writer *)0x1;
	lm_scanset_info g = geom181;
	lm_pose p = { 0, 0, 0 };
	char *t;
	size_t i;

	snprintf(path, sizeof(path), "%s", tu_tmp("keep.lss"));
	g.rays = 0;
	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &g, LM_SCANSET_BINARY), LM_EINVAL);
	g.rays = LM_SCAN_MAX_RAYS + 1;
	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &g, LM_SCANSET_BINARY), LM_EINVAL);
	g = geom181;
	g.step = -0.1;
	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &g, LM_SCANSET_TEXT), LM_EINVAL);
	g = geom181;
	g.max_range = INFINITY;
	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &g, LM_SCANSET_TEXT), LM_EINVAL);
	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &geom181, 7), LM_EINVAL);
	ck_assert_ptr_eq(w, (lm_scanset_writer *)0x1);

	tu_write(path, "previous contents\n");
	for (i = 0; i < 181; i++)
		r[i] = 1.0f;
	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &geom181, LM_SCANSET_BINARY), 0);
	ck_assert_int_eq(lm_scanset_writer_add(w, &p, r), 0);
	r[17] = NAN;
	ck_assert_int_eq(lm_scanset_writer_add(w, &p, r), LM_EINVAL);
	ck_assert_str_eq(lm_error_detail() + strlen(path), ": scan 2: ray 17 is NaN");
	r[17] = 1.0f;
	ck_assert_int_eq(lm_scanset_writer_add(w, &p, r), LM_EINVAL); /* stays failed */
	ck_assert_int_lt(lm_scanset_writer_close(w), 0);
	t = tu_read(path, NULL);
	ck_assert_str_eq(t, "previous contents\n");
	free(t);

	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &geom181, LM_SCANSET_TEXT), 0);
	r[3] = -0.5f;
	ck_assert_int_eq(lm_scanset_writer_add(w, &p, r), LM_EINVAL);
	ck_assert(strstr(lm_error_detail(), "ray 3 is negative") != NULL);
	lm_scanset_writer_abort(w);
	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &geom181, LM_SCANSET_TEXT), 0);
	r[3] = 9.0f;
	ck_assert_int_eq(lm_scanset_writer_add(w, &p, r), LM_EINVAL);
	ck_assert(strstr(lm_error_detail(), "ray 3 exceeds the maximum range") != NULL);
	lm_scanset_writer_abort(w);
	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &geom181, LM_SCANSET_TEXT), 0);
	r[3] = 1.0f;
	p.theta = NAN;
	ck_assert_int_eq(lm_scanset_writer_add(w, &p, r), LM_EINVAL);
	ck_assert(strstr(lm_error_detail(), "scan 1: pose is not finite") != NULL);
	lm_scanset_writer_abort(w);
	t = tu_read(path, NULL);
	ck_assert_str_eq(t, "previous contents\n");
	free(t);
	ck_assert_int_eq(lm_scanset_writer_open(&w, "/nonexistent-dir/x.lss", &geom181,
						LM_SCANSET_BINARY), LM_EIO);
}
END_TEST

/* Overwrite @p len bytes at @p off of a file. */
static void patch(const char *path, long off, const void *bytes, size_t len)
{
	FILE *f = fopen(path, "r+b");

	ck_assert(f != NULL);
	ck_assert_int_eq(fseek(f, off, SEEK_SET), 0);
	ck_assert_uint_eq(fwrite(bytes, 1, len, f), len);
	ck_assert_int_eq(fclose(f), 0);
}

static int open_fails(const char *path, const char *detail_part)
{
	lm_scanset_reader *rd = (lm_scanset_reader *)0x1;
	int rc = lm_scanset_reader_open(&rd, path);

	ck_assert_int_lt(rc, 0);
	ck_assert_ptr_eq(rd, (lm_scanset_reader *)0x1);
	ck_assert_msg(strstr(lm_error_detail(), detail_part) != NULL,
		      "detail \"%s\" lacks \"%s\"", lm_error_detail(), detail_part);
	return rc;
}

/* Reading fails at scan @p nth (1-based) with a detail naming it. */
static int next_fails(const char *path, unsigned nth, const char *detail_part)
{
	float r[LM_SCAN_MAX_RAYS];
	lm_scanset_reader *rd;
	char want[64];
	lm_pose p;
	unsigned k;
	int rc;

	ck_assert_msg(lm_scanset_reader_open(&rd, path) == 0, "%s", lm_error_detail());
	for (k = 1; k < nth; k++)
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 1);
	rc = lm_scanset_reader_next(rd, &p, r);
	ck_assert_int_lt(rc, 0);
	snprintf(want, sizeof(want), "scan %u", nth);
	ck_assert_msg(strstr(lm_error_detail(), want) != NULL &&
		      strstr(lm_error_detail(), detail_part) != NULL,
		      "detail \"%s\"", lm_error_detail());
	lm_scanset_reader_close(rd);
	/* Read a block at a time, the same scan fails the same way. */
	{
		float *rows = malloc(64 * 181 * sizeof(float));
		lm_pose poses[64];
		size_t got = 0;

		ck_assert_ptr_nonnull(rows);
		ck_assert_int_eq(lm_scanset_reader_open(&rd, path), 0);
		ck_assert_int_eq(lm_scanset_reader_read_block(rd, poses, rows, 64, &got), rc);
		ck_assert_msg(strstr(lm_error_detail(), want) != NULL &&
			      strstr(lm_error_detail(), detail_part) != NULL,
			      "block detail \"%s\"", lm_error_detail());
		lm_scanset_reader_close(rd);
		free(rows);
	}
	return rc;
}

START_TEST(test_broken_binary)
{
	char path[4096];
	const size_t rec = 24 + 4 * 181;
	static const unsigned char nan_le[4] = { 0, 0, 0xc0, 0x7f };
	static const unsigned char neg_le[4] = { 0, 0, 0x80, 0xbf }; /* -1.0f */
	unsigned char b[8];
	uint32_t u;
	char *all;
	size_t len;
	FILE *f;

	snprintf(path, sizeof(path), "%s", tu_tmp("broken.lss"));
	tu_write(path, "");
	ck_assert_int_eq(open_fails(path, "empty file"), LM_EFORMAT);
	tu_write(path, "LMSCNSET\1\0\0");
	ck_assert_int_eq(open_fails(path, "truncated header"), LM_EFORMAT);
	tu_write(path, "P5 2 2 255\n");
	ck_assert_int_eq(open_fails(path, "not a scan set"), LM_EFORMAT);
	ck_assert_int_eq(open_fails(tu_tmp("missing.lss"), "No such file"), LM_EIO);

	write_set(path, LM_SCANSET_BINARY, 4);
	all = tu_read(path, &len);
	ck_assert_uint_eq(len, 64 + 4 * rec);
	/* Count and size disagree, both ways. */
	memset(b, 0, 8);
	b[0] = 5;
	patch(path, 24, b, 8);
	ck_assert_int_eq(open_fails(path, "gives 5 scans but the file holds 4"), LM_ECORRUPT);
	b[0] = 4;
	patch(path, 24, b, 8);
	f = fopen(path, "ab");
	fputc(0, f);
	fclose(f);
	ck_assert_int_eq(open_fails(path, "and a partial one"), LM_ECORRUPT);
	/* Bad header fields. */
	f = fopen(path, "wb");
	fwrite(all, 1, len, f);
	fclose(f);
	b[0] = 2, b[1] = b[2] = b[3] = 0;
	patch(path, 8, b, 4);
	ck_assert_int_eq(open_fails(path, "version 2"), LM_EFORMAT);
	b[0] = 1;
	patch(path, 8, b, 4);
	b[0] = 0;
	patch(path, 16, b, 4);
	ck_assert_int_eq(open_fails(path, "rays per scan must be"), LM_EFORMAT);
	u = 1082;
	b[0] = (unsigned char)u, b[1] = (unsigned char)(u >> 8);
	patch(path, 16, b, 4);
	ck_assert_int_eq(open_fails(path, "rays per scan must be"), LM_EFORMAT);
	b[0] = 181, b[1] = 0;
	patch(path, 16, b, 4);
	memset(b, 0xff, 8); /* a NaN step */
	patch(path, 40, b, 8);
	ck_assert_int_eq(open_fails(path, "angular step"), LM_EFORMAT);
	patch(path, 40, all + 40, 8);
	memset(b, 0, 8); /* a zero maximum range */
	patch(path, 48, b, 8);
	ck_assert_int_eq(open_fails(path, "maximum range"), LM_EFORMAT);
	patch(path, 48, all + 48, 8);
	/* Bad values: NaN and negative ranges, a non-finite pose. */
	patch(path, (long)(64 + 2 * rec + 24 + 4 * 7), nan_le, 4);
	ck_assert_int_eq(next_fails(path, 3, "ray 7 is NaN"), LM_ECORRUPT);
	patch(path, (long)(64 + 2 * rec + 24 + 4 * 7), all + 64 + 2 * rec + 24 + 4 * 7, 4);
	patch(path, (long)(64 + 0 * rec + 24 + 4 * 180), neg_le, 4);
	ck_assert_int_eq(next_fails(path, 1, "ray 180 is negative"), LM_ECORRUPT);
	patch(path, (long)(64 + 0 * rec + 24 + 4 * 180), all + 64 + 24 + 4 * 180, 4);
	memset(b, 0xff, 8);
	patch(path, (long)(64 + 3 * rec + 8), b, 8);
	ck_assert_int_eq(next_fails(path, 4, "pose is not finite"), LM_ECORRUPT);
	free(all);
}
END_TEST

/* A scan set read through a pipe is read once, whole, into a copy: its
 * size is then known, so truncation shows on opening. */
START_TEST(test_truncated_stream)
{
	char path[4096], fifo[4096], cmd[16800];
	const size_t rec = 24 + 4 * 181;

	snprintf(path, sizeof(path), "%s", tu_tmp("stream.lss"));
	snprintf(fifo, sizeof(fifo), "%s", tu_tmp("stream.fifo"));
	write_set(path, LM_SCANSET_BINARY, 6);
	snprintf(cmd, sizeof(cmd), "rm -f '%s' && mkfifo '%s' && "
		 "(head -c %zu '%s' > '%s' &)", fifo, fifo, 64 + 3 * rec + 100,
		 path, fifo);
	ck_assert_int_eq(system(cmd), 0);
	ck_assert_int_eq(open_fails(fifo, "stream.fifo: the header gives 6 scans but "
				    "the file holds 3 and a partial one"), LM_ECORRUPT);
}
END_TEST

#define HDR "LASMAP-SCANSET 1\nscans 2\nrays 3\nstart_rad -1\nstep_rad 0.5\n" \
	"max_range_m 8\n"

/* Broken text files: the failure on opening (nth = 0) or at scan nth. */
static const struct {
	const char *text;
	unsigned nth;
	const char *detail;
	int code;
} bad[] = {
	{ "LASMAP-SCANSET 2\n", 0, ":1: only version 1", LM_EFORMAT },
	{ HDR "color red\nranges\n", 0, ":7: unknown header line", LM_EFORMAT },
	{ HDR "rays 4\nranges\n", 0, ":7: \"rays\" given twice", LM_EFORMAT },
	{ "LASMAP-SCANSET 1\nscans 2\nrays 3\nranges\n", 0,
	  "header lacks \"start_rad\"", LM_EFORMAT },
	{ "LASMAP-SCANSET 1\nscans 1.5\nrays 3\nstart_rad 0\nstep_rad 1\n"
	  "max_range_m 8\nranges\n1 1 1\nposes\n0 0 0\n", 0,
	  "bad number of scans", LM_EFORMAT },
	{ HDR "ranges\n1 2 3\n", 0, "no \"poses\" line", LM_EFORMAT },
	{ HDR "ranges\n1 2 3\nposes\n0 0 0\n", 0, "gives 2 scans but 1 lines",
	  LM_ECORRUPT },
	{ HDR "ranges\n1 2 3\n1 2\nposes\n0 0 0\n0 0 0\n", 2,
	  ":9: scan 2: expected 3 ranges", LM_EFORMAT },
	{ HDR "ranges\n1 2 3\n1 2 x\nposes\n0 0 0\n0 0 0\n", 2, "not a number",
	  LM_EFORMAT },
	{ HDR "ranges\n1 2 3\n1 2 nan\nposes\n0 0 0\n0 0 0\n", 2, "ray 2 is NaN",
	  LM_ECORRUPT },
	{ HDR "ranges\n1 1e300 3\n1 2 3\nposes\n0 0 0\n0 0 0\n", 1,
	  "ray 1 exceeds", LM_ECORRUPT },
	{ HDR "ranges\n1 2 3\n1 -inf 3\nposes\n0 0 0\n0 0 0\n", 2,
	  "ray 1 is negative", LM_ECORRUPT },
	{ HDR "ranges\n1 2 3\n1 2 3\nposes\n0 0 0\n", 2, "no pose", LM_EFORMAT },
	{ HDR "ranges\n1 2 3\n1 2 3\nposes\n0 0 0\n0 0\n", 2,
	  ":12: scan 2: expected a pose", LM_EFORMAT },
	{ HDR "ranges\n1 2 3\n1 2 3\nposes\n0 0 0\n0 inf 0\n", 2,
	  "pose is not finite", LM_ECORRUPT },
};

START_TEST(test_broken_text)
{
	char path[4096];
	size_t i;

	snprintf(path, sizeof(path), "%s", tu_tmp("broken.txt"));
	/* A well-formed file with comments and blank lines, as a person
	 * might write one. */
	tu_write(path, "# two hand-written scans\n" HDR "ranges\n1 2 inf\n\n"
		  "0.5 0.25 8 # at the limit\nposes\n0 0 0\n1 2 3.14\n");
	{
		lm_scanset_reader *rd;
		float r[3];
		lm_pose p;

		ck_assert_msg(lm_scanset_reader_open(&rd, path) == 0, "%s",
			      lm_error_detail());
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 1);
		ck_assert(isinf(r[2]));
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 1);
		ck_assert_float_eq(r[2], 8.0f);
		ck_assert_double_eq(p.theta, 3.14);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 0);
		lm_scanset_reader_close(rd);
	}
	for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		tu_write(path, bad[i].text);
		if (bad[i].nth == 0)
			ck_assert_int_eq(open_fails(path, bad[i].detail), bad[i].code);
		else
			ck_assert_int_eq(next_fails(path, bad[i].nth, bad[i].detail),
					 bad[i].code);
	}
}
END_TEST

/* ------------------------------------------------------------ world */

/* A small world with cells of all three kinds, not symmetric, off the
 * origin and turned, so that a row or axis swapped shows. */
static lm_world *make_world(void)
{
	lm_pose o = { -1.25, 2.5, 0.125 };
	lm_world *w;
	long ix, iy;

	ck_assert_int_eq(lm_world_new(&w, 7, 5, 0.05, &o), 0);
	for (iy = 0; iy < 5; iy++)
		for (ix = 0; ix < 7; ix++)
			lm_world_set_cell(w, ix, iy, (lm_cell)((ix * 3 + iy * iy) % 3));
	lm_world_set_cell(w, 0, 0, LM_CELL_OCCUPIED);
	return w;
}

static void assert_same_world(const lm_world *a, const lm_world *b)
{
	long ix, iy;

	ck_assert_uint_eq(lm_world_width(a), lm_world_width(b));
	ck_assert_uint_eq(lm_world_height(a), lm_world_height(b));
	ck_assert_double_eq(lm_world_resolution(a), lm_world_resolution(b));
	ck_assert_double_eq(lm_world_origin(a).x, lm_world_origin(b).x);
	ck_assert_double_eq(lm_world_origin(a).y, lm_world_origin(b).y);
	ck_assert_double_eq(lm_world_origin(a).theta, lm_world_origin(b).theta);
	for (iy = 0; iy < (long)lm_world_height(a); iy++)
		for (ix = 0; ix < (long)lm_world_width(a); ix++)
			ck_assert_int_eq(lm_world_cell(a, ix, iy), lm_world_cell(b, ix, iy));
}

static void write_world_set(const char *path, lm_scanset_format f, unsigned count,
			    const lm_world *world)
{
	float r[LM_SCAN_MAX_RAYS];
	lm_scanset_writer *w = NULL;
	lm_pose p;
	unsigned k;

	ck_assert_int_eq(lm_scanset_writer_open(&w, path, &geom181, f), 0);
	ck_assert_int_eq(lm_scanset_writer_set_world(w, world), 0);
	for (k = 0; k < count; k++) {
		make_scan(k, geom181.rays, &p, r);
		ck_assert_int_eq(lm_scanset_writer_add(w, &p, r), 0);
	}
	/* Too late now: the text format holds it in the header. */
	ck_assert_int_eq(lm_scanset_writer_set_world(w, world), count ? LM_EINVAL : 0);
	ck_assert_int_eq(lm_scanset_writer_close(w), 0);
}

START_TEST(test_world_round_trip)
{
	static const lm_scanset_format fmt[2] = { LM_SCANSET_BINARY, LM_SCANSET_TEXT };
	lm_world *world = make_world(), *got, *loaded;
	float r[LM_SCAN_MAX_RAYS];
	lm_scanset_reader *rd;
	lm_pose p;
	char path[4096], conv[4096];
	int i;

	for (i = 0; i < 2; i++) {
		snprintf(path, sizeof(path), "%s", tu_tmp(i ? "world.txt" : "world.lss"));
		snprintf(conv, sizeof(conv), "%s", tu_tmp(i ? "world-c.lss" : "world-c.txt"));
		write_world_set(path, fmt[i], 4, world);
		/* The scans read as in a set without a world. */
		check_set(path, fmt[i], 4);
		ck_assert_int_eq(lm_scanset_reader_open(&rd, path), 0);
		ck_assert_int_eq(lm_scanset_reader_has_world(rd), 1);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 1);
		/* Asked between scans, the reader carries on where it was. */
		ck_assert_msg(lm_scanset_reader_world(&got, rd) == 0, "%s", lm_error_detail());
		assert_same_world(got, world);
		lm_world_free(got);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 1);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 1);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 1);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 0);
		ck_assert_int_eq(lm_scanset_reader_rewind(rd), 0);
		ck_assert_int_eq(lm_scanset_reader_next(rd, &p, r), 1);
		ck_assert_int_eq(lm_scanset_reader_world(&got, rd), 0);
		assert_same_world(got, world);
		lm_world_free(got);
		lm_scanset_reader_close(rd);
		/* lm_world_load() takes the set for its world. */
		ck_assert_msg(lm_world_load(&loaded, path, NULL) == 0, "%s", lm_error_detail());
		assert_same_world(loaded, world);
		lm_world_free(loaded);
		/* Conversion keeps it, both ways. */
		ck_assert_int_eq(lm_scanset_convert(path, conv, fmt[1 - i]), 0);
		check_set(conv, fmt[1 - i], 4);
		ck_assert_int_eq(lm_world_load(&loaded, conv, NULL), 0);
		assert_same_world(loaded, world);
		lm_world_free(loaded);
	}
	/* Binary -> text -> binary gives the same bytes, world included. */
	snprintf(path, sizeof(path), "%s", tu_tmp("world-c.txt"));
	snprintf(conv, sizeof(conv), "%s", tu_tmp("world-cc.lss"));
	ck_assert_int_eq(lm_scanset_convert(path, conv, LM_SCANSET_BINARY), 0);
	{
		size_t la, lb;
		char *a = tu_read(conv, &lb), *b;

		snprintf(path, sizeof(path), "%s", tu_tmp("world.lss"));
		b = tu_read(path, &la);

		ck_assert_uint_eq(la, lb);
		ck_assert_mem_eq(a, b, la);
		free(a);
		free(b);
	}
	/* A world and no scan. */
	write_world_set(path, LM_SCANSET_TEXT, 0, world);
	ck_assert_int_eq(lm_world_load(&loaded, path, NULL), 0);
	lm_world_free(loaded);
	write_world_set(path, LM_SCANSET_BINARY, 0, world);
	ck_assert_int_eq(lm_world_load(&loaded, path, NULL), 0);
	lm_world_free(loaded);
	lm_world_free(world);
}
END_TEST

START_TEST(test_world_absent)
{
	lm_world *got = (lm_world *)0x1;
	lm_scanset_reader *rd;
	const char *path = tu_tmp("noworld.lss");
	int i;

	for (i = 0; i < 2; i++) {
		write_set(path, i ? LM_SCANSET_TEXT : LM_SCANSET_BINARY, 2);
		ck_assert_int_eq(lm_scanset_reader_open(&rd, path), 0);
		ck_assert_int_eq(lm_scanset_reader_has_world(rd), 0);
		ck_assert_int_eq(lm_scanset_reader_world(&got, rd), LM_ENOTFOUND);
		ck_assert_ptr_eq(got, (lm_world *)0x1);
		lm_scanset_reader_close(rd);
		ck_assert_int_eq(lm_world_load(&got, path, NULL), LM_ENOTFOUND);
		ck_assert_msg(strstr(lm_error_detail(), "records no world") != NULL, "%s",
			      lm_error_detail());
	}
	ck_assert_int_eq(lm_scanset_writer_set_world(NULL, NULL), LM_EINVAL);
}
END_TEST

/* Reading the world of @p path fails with a detail holding @p part. */
static int world_fails(const char *path, const char *part)
{
	lm_scanset_reader *rd;
	lm_world *got = NULL;
	int rc = lm_scanset_reader_open(&rd, path);

	if (rc == 0) {
		rc = lm_scanset_reader_world(&got, rd);
		lm_scanset_reader_close(rd);
	}
	ck_assert_int_lt(rc, 0);
	ck_assert_ptr_null(got);
	ck_assert_msg(strstr(lm_error_detail(), part) != NULL, "detail \"%s\" lacks \"%s\"",
		      lm_error_detail(), part);
	return rc;
}

/* A text set of no scan whose header ends with @p rest fails to open. */
static void text_world_fails(const char *path, const char *rest, const char *part)
{
	char text[512];

	snprintf(text, sizeof(text), "LASMAP-SCANSET 1\nscans 0\nrays 1\nstart_rad 0\n"
		 "step_rad 1\nmax_range_m 8\n%s", rest);
	tu_write(path, text);
	ck_assert_int_eq(open_fails(path, part), LM_EFORMAT);
}

START_TEST(test_world_broken)
{
	const size_t rec = 24 + 4 * 181, at = 64 + 2 * rec;
	lm_world *world = make_world();
	char path[4096], text[4096], *all, *t;
	unsigned char b[8];
	size_t len;
	FILE *f;

	snprintf(path, sizeof(path), "%s", tu_tmp("wbroken.lss"));
	write_world_set(path, LM_SCANSET_BINARY, 2, world);
	all = tu_read(path, &len);
	ck_assert_mem_eq(all + at, "LMSSWRLD", 8);
	ck_assert_int_eq(all[20], 1);
	/* Cut anywhere: refused on opening. */
	f = fopen(path, "wb");
	fwrite(all, 1, len - 1, f);
	fclose(f);
	ck_assert_int_eq(open_fails(path, "compressed bytes announced"), LM_ECORRUPT);
	f = fopen(path, "wb");
	fwrite(all, 1, at + 20, f);
	fclose(f);
	ck_assert_int_eq(open_fails(path, "ends before it"), LM_EFORMAT);
	f = fopen(path, "wb");
	fwrite(all, 1, at, f);
	fclose(f);
	ck_assert_int_eq(open_fails(path, "ends before it"), LM_EFORMAT);
	/* The flag without a block, a block without the flag, unknown flags. */
	f = fopen(path, "wb");
	fwrite(all, 1, len, f);
	fclose(f);
	b[0] = 0;
	patch(path, 20, b, 1);
	ck_assert_int_eq(open_fails(path, "and a partial one"), LM_ECORRUPT);
	b[0] = 3;
	patch(path, 20, b, 1);
	ck_assert_int_eq(open_fails(path, "header flags 0x00000003"), LM_EFORMAT);
	b[0] = 1;
	patch(path, 20, b, 1);
	/* Bad geometry, checked before anything is allocated. */
	memset(b, 0xff, 4);
	patch(path, (long)(at + 8), b, 4);
	ck_assert_int_eq(open_fails(path, "cells (1 to"), LM_EFORMAT);
	memset(b, 0, 4);
	patch(path, (long)(at + 8), b, 4);
	ck_assert_int_eq(open_fails(path, "0 x 5 cells"), LM_EFORMAT);
	patch(path, (long)(at + 8), all + at + 8, 4);
	memset(b, 0xff, 8);
	patch(path, (long)(at + 16), b, 8);
	ck_assert_int_eq(open_fails(path, "resolution"), LM_EFORMAT);
	patch(path, (long)(at + 16), all + at + 16, 8);
	patch(path, (long)(at + 32), b, 8);
	ck_assert_int_eq(open_fails(path, "origin"), LM_EFORMAT);
	patch(path, (long)(at + 32), all + at + 32, 8);
	patch(path, (long)(at), "LMSSWRLX", 8);
	ck_assert_int_eq(open_fails(path, "no world block"), LM_EFORMAT);
	patch(path, (long)(at), all + at, 8);
	/* Damaged cells: the compressed stream's check, a cell of 3. */
	b[0] = (unsigned char)(all[len - 3] ^ 0x55);
	patch(path, (long)(len - 3), b, 1);
	ck_assert_int_eq(world_fails(path, "the compressed cells are damaged"), LM_ECORRUPT);
	free(all);
	{
		unsigned char cells[35], z[128];
		uLongf zl = sizeof(z);

		memset(cells, 0, sizeof(cells));
		cells[12] = 3;
		ck_assert_int_eq(compress2(z, &zl, cells, sizeof(cells), 6), Z_OK);
		write_world_set(path, LM_SCANSET_BINARY, 2, world);
		all = tu_read(path, &len);
		f = fopen(path, "wb");
		fwrite(all, 1, at + 48, f);
		memset(b, 0, 8);
		b[0] = (unsigned char)zl;
		fwrite(b, 1, 8, f);
		fwrite(z, 1, zl, f);
		fclose(f);
		free(all);
		ck_assert_int_eq(world_fails(path, "cell 12 holds 3"), LM_ECORRUPT);
	}
	/* Text: a bad cell, a short row, rows missing, twice, bad numbers. */
	snprintf(text, sizeof(text), "%s", tu_tmp("wbroken.txt"));
	write_world_set(text, LM_SCANSET_TEXT, 1, world);
	all = tu_read(text, NULL);
	t = strstr(all, "world ");
	ck_assert_ptr_nonnull(t);
	t = strchr(t, '\n') + 1;
	t[3] = '#';
	tu_write(text, all);
	ck_assert_int_eq(open_fails(text, "cell 4 is '#'"), LM_EFORMAT);
	t[3] = '.';
	t[6] = '\n';
	tu_write(text, all);
	ck_assert_int_eq(open_fails(text, "a row of 6 cells, not 7"), LM_EFORMAT);
	free(all);
	text_world_fails(text, "world 2 3 0.05 0 0 0\n..\n..\nranges\nposes\n",
			 "a row of 6 cells, not 2");
	text_world_fails(text, "world 2 3 0.05 0 0 0\n..\n..\n",
			 "world: 2 of 3 rows");
	text_world_fails(text, "world 1 1 0.05 0 0 0\n.\nworld 1 1 0.05 0 0 0\n.\nranges\nposes\n",
			 "\"world\" given twice");
	text_world_fails(text, "world 100000 100000 0.05 0 0 0\n",
			 "100000 x 100000 cells");
	text_world_fails(text, "world 1 1 nan 0 0 0\n.\nranges\nposes\n",
			 "resolution");
	text_world_fails(text, "world 1 1.5 0.05 0 0 0\n.\nranges\nposes\n",
			 "1 x 2 cells");
	text_world_fails(text, "world 1 1 0.05 0 0\n.\nranges\nposes\n",
			 "\"world\" needs width");
	lm_world_free(world);
}
END_TEST

static Suite *scanset_suite(void)
{
	Suite *s = suite_create("scanset");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_binary_round_trip);
	tcase_add_test(tc, test_text_round_trip);
	tcase_add_test(tc, test_empty_set);
	tcase_add_test(tc, test_binary_layout);
	tcase_add_test(tc, test_text_locale);
	tcase_add_test(tc, test_convert);
	tcase_add_test(tc, test_gzip_text);
	tcase_add_test(tc, test_block_and_scans);
	tcase_add_test(tc, test_writer_refuses);
	tcase_add_test(tc, test_broken_binary);
	tcase_add_test(tc, test_truncated_stream);
	tcase_add_test(tc, test_broken_text);
	tcase_add_test(tc, test_world_round_trip);
	tcase_add_test(tc, test_world_absent);
	tcase_add_test(tc, test_world_broken);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(scanset_suite());
}
