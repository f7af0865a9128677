/* World maps: PGM (P2, P5, 16-bit), map_server YAML, negate, origin,
 * the export conventions, and broken files. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <lasmap.h>

#include "test-util.h"

/* Write bytes (which may hold NULs) to a file. */
static void write_bytes(const char *path, const void *data, size_t len)
{
	FILE *f = fopen(path, "wb");

	ck_assert(f != NULL);
	ck_assert_uint_eq(fwrite(data, 1, len, f), len);
	ck_assert_int_eq(fclose(f), 0);
}

static lm_world *load_ok(const char *path, const lm_world_options *opt)
{
	lm_world *w = NULL;

	ck_assert_msg(lm_world_load(&w, path, opt) == 0, "%s: %s", path,
		      lm_error_detail());
	return w;
}

/* The cells of the image's rows, top row first, as letters: # occupied,
 * . free, ? unknown. */
static void expect_rows(const lm_world *w, const char *const *rows)
{
	size_t h = lm_world_height(w), r, c;

	for (r = 0; r < h; r++)
		for (c = 0; c < lm_world_width(w); c++) {
			lm_cell cell = lm_world_cell(w, (long)c, (long)(h - 1 - r));
			char got = cell == LM_CELL_OCCUPIED ? '#'
				   : cell == LM_CELL_FREE ? '.' : '?';

			ck_assert_msg(got == rows[r][c], "row %zu col %zu: %c, expected %c",
				      r, c, got, rows[r][c]);
		}
}

/* Load a file and compare its cells with the rows. */
static void expect_file(const char *path, const lm_world_options *opt,
			const char *const *rows)
{
	lm_world *w = load_ok(path, opt);

	expect_rows(w, rows);
	lm_world_free(w);
}

START_TEST(test_p5_ros_convention)
{
	/* 0 occupied, 254 free, 205 unknown: what map_saver (and the export
	 * issue) writes. Image row 0 is the top of the map. */
	static const unsigned char px[] = {
		0, 254, 205,
		254, 254, 0
	};
	static const char *const rows[] = { "#.?", "..#" };
	const char *path = tu_tmp("ros.pgm");
	char buf[256];
	size_t n = (size_t)snprintf(buf, sizeof(buf),
				    "P5\n# a comment\n3 # width\n2\n# before maxval\n255\n");
	lm_world *w;

	memcpy(buf + n, px, sizeof(px));
	write_bytes(path, buf, n + sizeof(px));
	w = load_ok(path, NULL);
	ck_assert_uint_eq(lm_world_width(w), 3);
	ck_assert_uint_eq(lm_world_height(w), 2);
	ck_assert_double_eq(lm_world_resolution(w), 0.05);
	expect_rows(w, rows);
	ck_assert_uint_eq(lm_world_count(w, LM_CELL_OCCUPIED), 2);
	ck_assert_uint_eq(lm_world_count(w, LM_CELL_UNKNOWN), 1);
	lm_world_free(w);
}
END_TEST

START_TEST(test_p2_and_thresholds)
{
	static const char *const rows[] = { "#..", "?#.", "??." };
	lm_world_options opt = LM_WORLD_OPTIONS_INIT;
	const char *path = tu_tmp("p2.pgm");
	lm_world *w;

	/* maxval 10: p = (10 - v) / 10, occupied above 0.65, free below 0.196 */
	tu_write(path, "P2\n# text image\n3 3\n10\n"
		 "0 9 10\n"
		 "5 3 # comment in the data\n 9\n"
		 "7 4 10\n");
	w = load_ok(path, NULL);
	expect_rows(w, rows);
	lm_world_free(w);
	/* Custom thresholds and resolution for a bare image. */
	opt.resolution = 0.25;
	opt.occupied_thresh = 0.45;
	opt.free_thresh = 0.45;
	w = load_ok(path, &opt);
	ck_assert_double_eq(lm_world_resolution(w), 0.25);
	ck_assert_int_eq(lm_world_cell(w, 0, 1), LM_CELL_OCCUPIED); /* v = 5: 0.5 */
	ck_assert_int_eq(lm_world_cell(w, 0, 0), LM_CELL_FREE);     /* v = 7: 0.3 */
	ck_assert_int_eq(lm_world_cell(w, 1, 0), LM_CELL_OCCUPIED); /* v = 4: 0.6 */
	lm_world_free(w);
}
END_TEST

START_TEST(test_16bit_big_endian)
{
	/* Samples are big-endian: 00 FF is 255 (dark, occupied); read the
	 * wrong way round it would be 65280 (light, free). */
	static const unsigned char data[] = {
		'P', '5', ' ', '3', ' ', '1', ' ', '6', '5', '5', '3', '5', '\n',
		0x00, 0xFF,  0xFF, 0x00,  0x80, 0x00
	};
	static const char *const rows[] = { "#.?" };
	const char *path = tu_tmp("deep.pgm");
	lm_world *w;

	write_bytes(path, data, sizeof(data));
	w = load_ok(path, NULL);
	expect_rows(w, rows);
	lm_world_free(w);
}
END_TEST

/* The original's Stage 1.3 convention: white obstacles on black. */
START_TEST(test_negate_stage)
{
	static const unsigned char data[] = {
		'P', '5', '\n', '2', ' ', '2', '\n', '2', '5', '5', '\n',
		255, 0,
		0, 255
	};
	static const char *const stage[] = { "#.", ".#" };
	static const char *const plain[] = { ".#", "#." };
	lm_world_options opt = LM_WORLD_OPTIONS_INIT;
	char pgm[4096], yaml[4096];

	snprintf(pgm, sizeof(pgm), "%s", tu_tmp("stage.pgm"));
	snprintf(yaml, sizeof(yaml), "%s", tu_tmp("stage.yaml"));
	write_bytes(pgm, data, sizeof(data));
	expect_file(pgm, NULL, plain);
	opt.negate = 1;
	expect_file(pgm, &opt, stage);
	tu_write(yaml, "image: stage.pgm\nresolution: 0.01\norigin: [0, 0, 0]\n"
		 "negate: true\n");
	expect_file(yaml, NULL, stage);
	tu_write(yaml, "image: stage.pgm\nresolution: 0.01\norigin: [0, 0, 0]\n"
		 "negate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
	expect_file(yaml, NULL, stage);
	tu_write(yaml, "image: stage.pgm\nresolution: 0.01\norigin: [0, 0, 0]\n"
		 "negate: false\n");
	expect_file(yaml, NULL, plain);
}
END_TEST

START_TEST(test_yaml_origin_and_dir)
{
	static const unsigned char data[] = {
		'P', '5', ' ', '4', ' ', '2', ' ', '2', '5', '5', '\n',
		254, 254, 254, 0,
		0, 254, 254, 254
	};
	char dir[4096], path[4200];
	lm_world *w;
	lm_point c;
	lm_bbox b;
	long ix, iy;

	snprintf(dir, sizeof(dir), "%s", tu_tmp("maps"));
	ck_assert_int_eq(mkdir(dir, 0777), 0);
	snprintf(path, sizeof(path), "%s/room.pgm", dir);
	write_bytes(path, data, sizeof(data));
	/* The image is found next to the YAML, whatever the current
	 * directory; flow and block sequences both work for the origin. */
	snprintf(path, sizeof(path), "%s/room.yaml", dir);
	tu_write(path, "# a room\nimage: room.pgm\nresolution: 0.5\n"
		 "origin: [-1.5, 2.0, 0.0]\nnegate: 0\n"
		 "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n"
		 "extra_key: ignored by us\n");
	w = load_ok(path, NULL);
	ck_assert_double_eq(lm_world_resolution(w), 0.5);
	ck_assert_double_eq(lm_world_origin(w).x, -1.5);
	ck_assert_double_eq(lm_world_origin(w).y, 2.0);
	/* The lower-left pixel (bottom row, first column) is occupied and
	 * sits at the origin. */
	ck_assert_int_eq(lm_world_cell(w, 0, 0), LM_CELL_OCCUPIED);
	ck_assert_int_eq(lm_world_cell(w, 3, 1), LM_CELL_OCCUPIED);
	c = lm_world_cell_center(w, 0, 0);
	ck_assert_double_eq_tol(c.x, -1.25, 1e-12);
	ck_assert_double_eq_tol(c.y, 2.25, 1e-12);
	ck_assert_int_eq(lm_world_locate(w, -1.4, 2.1, &ix, &iy), 0);
	ck_assert_int_eq(ix, 0);
	ck_assert_int_eq(iy, 0);
	ck_assert_int_eq(lm_world_locate(w, 0.4, 2.9, &ix, &iy), 0);
	ck_assert_int_eq(ix, 3);
	ck_assert_int_eq(iy, 1);
	ck_assert_int_eq(lm_world_locate(w, -1.6, 2.1, &ix, &iy), LM_ERANGE);
	ck_assert_int_eq(lm_world_locate(w, 0.6, 2.1, &ix, &iy), LM_ERANGE);
	b = lm_world_bbox(w);
	ck_assert_double_eq_tol(b.xmin, -1.5, 1e-12);
	ck_assert_double_eq_tol(b.xmax, 0.5, 1e-12);
	ck_assert_double_eq_tol(b.ymax, 3.0, 1e-12);
	lm_world_free(w);

	tu_write(path, "image: room.pgm\nresolution: 0.5\norigin:\n  - 1\n  - 2\n"
		 "  - 1.5707963267948966\nmode: scale\n");
	w = load_ok(path, NULL);
	/* Turned a quarter: the grid's x axis points along the world's y. */
	c = lm_world_cell_center(w, 1, 0);
	ck_assert_double_eq_tol(c.x, 1.0 - 0.25, 1e-12);
	ck_assert_double_eq_tol(c.y, 2.0 + 0.75, 1e-12);
	ck_assert_int_eq(lm_world_locate(w, 0.9, 3.9, &ix, &iy), 0);
	ck_assert_int_eq(ix, 3);
	ck_assert_int_eq(iy, 0);
	lm_world_free(w);
}
END_TEST

/* The map exporter's two outputs, as that issue specifies them, load. */
START_TEST(test_export_conventions)
{
	unsigned char ros[11 + 6 * 4], stage[11 + 6 * 4];
	char a[4096], b[4096], y[4096];
	lm_world_options opt = LM_WORLD_OPTIONS_INIT;
	lm_world *wr, *ws;
	int i;

	memcpy(ros, "P5 6 4 255\n", 11);
	memcpy(stage, "P5 6 4 255\n", 11);
	tu_seed(7);
	for (i = 0; i < 24; i++) {
		int k = (int)tu_uniform(0, 3);

		ros[11 + i] = k == 0 ? 0 : k == 1 ? 254 : 205;
		stage[11 + i] = k == 0 ? 255 : 0; /* no unknown in Stage */
	}
	snprintf(a, sizeof(a), "%s", tu_tmp("export-ros.pgm"));
	snprintf(b, sizeof(b), "%s", tu_tmp("export-stage.pgm"));
	snprintf(y, sizeof(y), "%s", tu_tmp("export-ros.yaml"));
	write_bytes(a, ros, sizeof(ros));
	write_bytes(b, stage, sizeof(stage));
	tu_write(y, "image: export-ros.pgm\nresolution: 0.010000\n"
		 "origin: [-3.000000, -2.000000, 0.000000]\nnegate: 0\n"
		 "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
	wr = load_ok(y, NULL);
	opt.negate = 1;
	opt.resolution = 0.01;
	ws = load_ok(b, &opt);
	for (i = 0; i < 24; i++) {
		long ix = i % 6, iy = 3 - i / 6;
		int k = ros[11 + i] == 0 ? 0 : ros[11 + i] == 254 ? 1 : 2;

		ck_assert_int_eq(lm_world_cell(wr, ix, iy),
				 k == 0 ? LM_CELL_OCCUPIED : k == 1 ? LM_CELL_FREE
								    : LM_CELL_UNKNOWN);
		ck_assert_int_eq(lm_world_cell(ws, ix, iy),
				 k == 0 ? LM_CELL_OCCUPIED : LM_CELL_FREE);
	}
	ck_assert_double_eq(lm_world_origin(wr).x, -3.0);
	lm_world_free(wr);
	lm_world_free(ws);
}
END_TEST

/* The export issue's committed outputs of one room map: the ROS image
 * with its YAML, and the Stage 1.3 image (bare, white obstacles at
 * 0.04 m). Both load, and both show the same room: the walls of the
 * 8 m x 5 m rectangle the map's points span. */
START_TEST(test_export_goldens)
{
	lm_world_options stage_opt = LM_WORLD_OPTIONS_INIT;
	char src[4096], yaml[4096];
	lm_world *ros, *stage;
	lm_raycaster *rr, *rs;
	char *img;
	size_t len;
	int k;

	snprintf(src, sizeof(src), "%s/tests/data/export/room-ros.pgm", TOP_SRCDIR);
	img = tu_read(src, &len);
	write_bytes(tu_tmp("room.pgm"), img, len);
	free(img);
	snprintf(src, sizeof(src), "%s/tests/data/export/room-ros.yaml", TOP_SRCDIR);
	img = tu_read(src, &len);
	snprintf(yaml, sizeof(yaml), "%s", tu_tmp("room.yaml"));
	write_bytes(yaml, img, len);
	free(img);
	ros = load_ok(yaml, NULL);
	ck_assert_uint_eq(lm_world_width(ros), 231);
	ck_assert_double_eq(lm_world_origin(ros).x, -4.55);
	ck_assert_uint_gt(lm_world_count(ros, LM_CELL_UNKNOWN), 0);
	stage_opt.negate = 1;
	stage_opt.resolution = 0.04;
	stage_opt.origin.x = -4.52;
	stage_opt.origin.y = -3.04;
	snprintf(src, sizeof(src), "%s/tests/data/export/room-stage.pgm", TOP_SRCDIR);
	stage = load_ok(src, &stage_opt);
	ck_assert_uint_eq(lm_world_width(stage), 226);
	ck_assert_uint_eq(lm_world_count(stage, LM_CELL_UNKNOWN), 0);
	ck_assert_int_eq(lm_raycaster_new(&rr, ros, NULL), 0);
	ck_assert_int_eq(lm_raycaster_new(&rs, stage, NULL), 0);
	for (k = 0; k < 4; k++) {
		/* From (0, -1.8), clear of the doorways: east and west walls at
		 * x = +-4, the north wall at y = 2.5, the south one at -2.5. */
		static const double want_d[4] = { 4.0, 4.3, 4.0, 0.7 };
		double a = k * M_PI / 2, want = want_d[k];
		double dr = lm_raycast(rr, 0.0, -1.8, a, 10.0);
		double ds = lm_raycast(rs, 0.0, -1.8, a, 10.0);

		ck_assert_double_eq_tol(dr, want, 0.15);
		ck_assert_double_eq_tol(ds, want, 0.15);
		ck_assert_double_eq_tol(dr, ds, 0.1);
	}
	lm_raycaster_free(rr);
	lm_raycaster_free(rs);
	lm_world_free(ros);
	lm_world_free(stage);
}
END_TEST

START_TEST(test_demo_world)
{
	char path[4096];
	lm_world *w;
	lm_bbox b;

	snprintf(path, sizeof(path), "%s/data/office.yaml", TOP_SRCDIR);
	w = load_ok(path, NULL);
	b = lm_world_bbox(w);
	/* About 20 m x 15 m at 5 cm, with all three kinds of cells. */
	ck_assert_uint_eq(lm_world_width(w), 400);
	ck_assert_uint_eq(lm_world_height(w), 300);
	ck_assert_double_eq_tol(b.xmax - b.xmin, 20.0, 1e-9);
	ck_assert_double_eq_tol(b.ymax - b.ymin, 15.0, 1e-9);
	ck_assert_uint_gt(lm_world_count(w, LM_CELL_OCCUPIED), 5000);
	ck_assert_uint_gt(lm_world_count(w, LM_CELL_FREE), 80000);
	ck_assert_uint_gt(lm_world_count(w, LM_CELL_UNKNOWN), 1000);
	lm_world_free(w);
}
END_TEST

START_TEST(test_new_cells_clearance)
{
	const lm_pose o = { 0, 0, 0 };
	lm_world *w = (lm_world *)0x1, *c;

	ck_assert_int_eq(lm_world_new(&w, 0, 5, 0.1, &o), LM_EINVAL);
	ck_assert_int_eq(lm_world_new(&w, 5, 5, 0.0, &o), LM_EINVAL);
	ck_assert_int_eq(lm_world_new(&w, 5, 5, NAN, &o), LM_EINVAL);
	ck_assert_ptr_eq(w, (lm_world *)0x1);
	ck_assert_int_eq(lm_world_new(&w, 10, 10, 0.1, &o), 0);
	ck_assert_uint_eq(lm_world_count(w, LM_CELL_FREE), 100);
	ck_assert_int_eq(lm_world_set_cell(w, 5, 5, LM_CELL_OCCUPIED), 0);
	ck_assert_int_eq(lm_world_set_cell(w, 10, 5, LM_CELL_OCCUPIED), LM_ERANGE);
	ck_assert_int_eq(lm_world_set_cell(w, -1, 5, LM_CELL_OCCUPIED), LM_ERANGE);
	ck_assert_int_eq(lm_world_cell(w, 10, 0), LM_CELL_UNKNOWN);
	/* Cell (5,5) covers [0.5, 0.6)^2. */
	ck_assert_double_eq_tol(lm_world_clearance(w, 0.3, 0.55, 1.0), 0.2, 1e-12);
	ck_assert_double_eq_tol(lm_world_clearance(w, 0.3, 0.3, 1.0),
				sqrt(0.08), 1e-12);
	ck_assert_double_eq(lm_world_clearance(w, 0.55, 0.55, 1.0), 0.0);
	ck_assert(isinf(lm_world_clearance(w, 0.3, 0.55, 0.15)));
	ck_assert(isinf(lm_world_clearance(w, 0.05, 0.05, 0.5)));
	ck_assert_int_eq(lm_world_copy(&c, w), 0);
	ck_assert_int_eq(lm_world_cell(c, 5, 5), LM_CELL_OCCUPIED);
	lm_world_free(c);
	lm_world_free(w);
}
END_TEST

static void fails(const char *path, int code, const char *part,
		  const lm_world_options *opt)
{
	lm_world *w = (lm_world *)0x1;

	ck_assert_int_eq(lm_world_load(&w, path, opt), code);
	ck_assert_ptr_eq(w, (lm_world *)0x1);
	ck_assert_msg(strstr(lm_error_detail(), part) != NULL,
		      "detail \"%s\" lacks \"%s\"", lm_error_detail(), part);
}

START_TEST(test_broken_pgm)
{
	lm_world_options small = LM_WORLD_OPTIONS_INIT;
	const char *path = tu_tmp("bad.pgm");
	unsigned char data[64];

	fails(tu_tmp("missing.pgm"), LM_EIO, "No such file", NULL);
	tu_write(path, "P6 2 2 255\n");
	fails(path, LM_EUNSUPPORTED, ":1: \"P6\" is not a grey-level PGM", NULL);
	tu_write(path, "P9 2 2 255\n");
	fails(path, LM_EFORMAT, "not a grey-level PGM", NULL);
	tu_write(path, "P5 2 2 0\n\1\1\1\1");
	fails(path, LM_EFORMAT, ":1: maxval 0", NULL);
	tu_write(path, "P5 2 2 65536\n");
	fails(path, LM_EFORMAT, "maxval larger than 65535", NULL);
	tu_write(path, "P5 0 2 255\n");
	fails(path, LM_EFORMAT, "empty image", NULL);
	tu_write(path, "P5 2x 2 255\n");
	fails(path, LM_EFORMAT, "bad character after the width", NULL);
	tu_write(path, "P5\n# only a comment\n");
	fails(path, LM_EFORMAT, ":3: truncated (width missing)", NULL);
	tu_write(path, "P5 3 3 255\n\1\1\1\1");
	fails(path, LM_EFORMAT, "truncated: 3 x 3 samples need 9 bytes, 4 present", NULL);
	tu_write(path, "P5 2 2 255");
	fails(path, LM_EFORMAT, "truncated (no data)", NULL);
	/* Absurd sizes are refused before anything is allocated. */
	tu_write(path, "P5 1000000 1000000 255\n");
	fails(path, LM_ERANGE, "larger than the 268435456 cells allowed", NULL);
	small.max_cells = 100;
	tu_write(path, "P2 11 10 255\n");
	fails(path, LM_ERANGE, "a 11 x 10 image", &small);
	tu_write(path, "P5 10000000 2 255\n");
	fails(path, LM_EFORMAT, "width larger than 1000000", NULL);
	/* Samples above maxval, in text and binary. */
	tu_write(path, "P2 2 2 100\n1 2\n3 101\n");
	fails(path, LM_EFORMAT, ":3: sample 101 above maxval 100", NULL);
	tu_write(path, "P2 2 2 100\n1 2\n3\n");
	fails(path, LM_EFORMAT, "truncated (sample missing)", NULL);
	memcpy(data, "P5 2 1 100\n", 11);
	data[11] = 5;
	data[12] = 200;
	write_bytes(path, data, 13);
	fails(path, LM_EFORMAT, "image row 0, column 1: sample 200 above maxval 100", NULL);
	small = (lm_world_options)LM_WORLD_OPTIONS_INIT;
	small.free_thresh = 0.9;
	tu_write(path, "P2 1 1 255 0\n");
	fails(path, LM_EINVAL, "free_thresh <= occupied_thresh", &small);
}
END_TEST

START_TEST(test_broken_yaml)
{
	static const unsigned char px[] = { 'P', '5', ' ', '1', ' ', '1', ' ',
					    '2', '5', '5', '\n', 0 };
	char yaml[4096];

	write_bytes(tu_tmp("one.pgm"), px, sizeof(px));
	snprintf(yaml, sizeof(yaml), "%s", tu_tmp("bad.yaml"));
	tu_write(yaml, "image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
	fails(yaml, LM_EIO, "bad.yaml:1: image: ", NULL);
	ck_assert(strstr(lm_error_detail(), "nowhere.pgm: No such file") != NULL);
	tu_write(yaml, "resolution: 0.05\norigin: [0, 0, 0]\n");
	fails(yaml, LM_EFORMAT, "(image missing)", NULL);
	tu_write(yaml, "image: one.pgm\norigin: [0, 0, 0]\n");
	fails(yaml, LM_EFORMAT, "(resolution missing)", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\n");
	fails(yaml, LM_EFORMAT, "(origin missing)", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: -0.05\norigin: [0, 0, 0]\n");
	fails(yaml, LM_EFORMAT, ":2: resolution must be positive", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: fine\norigin: [0, 0, 0]\n");
	fails(yaml, LM_EFORMAT, ":2: resolution must be a number", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, 0]\n");
	fails(yaml, LM_EFORMAT, ":3: origin needs 3 numbers, has 2", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0, 1]\n");
	fails(yaml, LM_EFORMAT, "origin has more than 3 numbers", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: 0\n");
	fails(yaml, LM_EFORMAT, "origin must be [x, y, yaw]", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, x, 0]\n");
	fails(yaml, LM_EFORMAT, "origin must be a number", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 2\n");
	fails(yaml, LM_EFORMAT, ":4: negate must be 0, 1, true or false", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
		 "occupied_thresh: 1.5\n");
	fails(yaml, LM_EFORMAT, "occupied_thresh must be in 0..1", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
		 "occupied_thresh: 0.1\nfree_thresh: 0.3\n");
	fails(yaml, LM_EFORMAT, "free_thresh is above occupied_thresh", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nmode: raw\n");
	fails(yaml, LM_EUNSUPPORTED, ":4: mode raw is not supported", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nmode: fancy\n");
	fails(yaml, LM_EFORMAT, "mode must be trinary, scale or raw", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\nresolution: 0.1\norigin: [0, 0, 0]\n");
	fails(yaml, LM_EFORMAT, ":3: resolution given twice", NULL);
	tu_write(yaml, "image: [a, b]\nresolution: 0.05\norigin: [0, 0, 0]\n");
	fails(yaml, LM_EFORMAT, "image must be a file name", NULL);
	tu_write(yaml, "image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0\n");
	fails(yaml, LM_EFORMAT, "bad.yaml:4:", NULL);
	tu_write(yaml, "just some text\n");
	fails(yaml, LM_EFORMAT, "not a map_server YAML mapping", NULL);
	tu_write(yaml, "");
	fails(yaml, LM_EFORMAT, "not a map_server YAML mapping", NULL);
	/* A YAML pointing at a broken image says both. */
	tu_write(tu_tmp("trunc.pgm"), "P5 4 4 255\n");
	tu_write(yaml, "image: trunc.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
	fails(yaml, LM_EFORMAT, "bad.yaml:1: image: ", NULL);
	ck_assert(strstr(lm_error_detail(), "trunc.pgm: truncated") != NULL);
}
END_TEST

/* Issue 15: 300,000 nested '[' under a key nobody reads kept libyaml busy
 * for minutes; depth and size are now bounded, with the file and line. */
START_TEST(test_yaml_bounds)
{
	static const unsigned char px[] = { 'P', '5', ' ', '1', ' ', '1', ' ',
					    '2', '5', '5', '\n', 0 };
	const char *head = "image: one.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n";
	size_t n = 300000, h = strlen(head), i;
	char *big = malloc(h + n + 32), yaml[4096];
	lm_world *w;

	ck_assert_ptr_nonnull(big);
	write_bytes(tu_tmp("one.pgm"), px, sizeof(px));
	snprintf(yaml, sizeof(yaml), "%s", tu_tmp("deep.yaml"));
	memcpy(big, head, h);
	memcpy(big + h, "unused: ", 8);
	memset(big + h + 8, '[', n);
	strcpy(big + h + 8 + n, "\n");
	tu_write(yaml, big);
	fails(yaml, LM_EFORMAT, "deep.yaml:4: nested deeper than 16 levels", NULL);
	/* The limit itself: 15 levels under the top mapping load. */
	memset(big + h + 8, '[', 15);
	memset(big + h + 8 + 15, ']', 15);
	strcpy(big + h + 8 + 30, "\n");
	tu_write(yaml, big);
	ck_assert_int_eq(lm_world_load(&w, yaml, NULL), 0);
	lm_world_free(w);
	memcpy(big + h + 8, "[{a: ", 5);
	memset(big + h + 13, '[', 15);
	strcpy(big + h + 28, "\n");
	tu_write(yaml, big);
	fails(yaml, LM_EFORMAT, "deep.yaml:4: nested deeper than 16 levels", NULL);
	/* Size: a long comment is as refused as a long document. */
	memcpy(big + h, "# ", 2);
	for (i = h + 2; i < h + 70000; i++)
		big[i] = 'x';
	strcpy(big + i, "\n");
	tu_write(yaml, big);
	fails(yaml, LM_EFORMAT, "deep.yaml: larger than 65536 bytes", NULL);
	free(big);
}
END_TEST

/* Two rooms, 4 m x 3 m each, joined by a doorway 0.8 m wide whose middle
 * (y = 1.75) lies between the 0.5 m lattice's rows: no lattice point is
 * 0.3 m clear in it, and the doorway's 1 m long passage is farther than
 * a step from every lattice point. The gaps filled, every free place
 * clear by the margin is within a step of a position. */
START_TEST(test_grid_fills_gaps)
{
	lm_world_grid_options o = LM_WORLD_GRID_OPTIONS_INIT, bad;
	lm_pose origin = { 0.0, 0.0, 0.0 };
	lm_world *w = NULL;
	lm_point *lat = NULL, *all = NULL, *keep;
	size_t nlat = 0, nall = 99, ix, iy, i, j, in_door = 0;
	long cx, cy;

	ck_assert_int_eq(lm_world_new(&w, 180, 60, 0.05, &origin), 0);
	for (iy = 0; iy < 60; iy++)
		for (ix = 0; ix < 180; ix++) {
			double x = (ix + 0.5) * 0.05, y = (iy + 0.5) * 0.05;
			int wall = x < 0.1 || y < 0.1 || x > 8.9 || y > 2.9 ||
				   (x > 4.0 && x < 5.0 && !(y > 1.35 && y < 2.15));

			lm_world_set_cell(w, (long)ix, (long)iy,
					  wall ? LM_CELL_OCCUPIED : LM_CELL_FREE);
		}
	o.fill_gaps = 0;
	ck_assert_int_eq(lm_world_grid(&lat, &nlat, w, &o), 0);
	ck_assert_uint_gt(nlat, 50);
	for (i = 0; i < nlat; i++)
		ck_assert(!(lat[i].x > 4.0 && lat[i].x < 5.0));
	o.fill_gaps = 1;
	ck_assert_int_eq(lm_world_grid(&all, &nall, w, &o), 0);
	ck_assert_uint_gt(nall, nlat);
	for (i = 0; i < nlat; i++) /* the lattice first, unchanged */
		ck_assert(all[i].x == lat[i].x && all[i].y == lat[i].y);
	for (i = nlat; i < nall; i++) {
		in_door += all[i].x > 4.0 && all[i].x < 5.0;
		ck_assert_double_ge(lm_world_clearance(w, all[i].x, all[i].y, 1.0), 0.3);
		for (j = 0; j < i; j++)
			ck_assert_double_gt(hypot(all[i].x - all[j].x, all[i].y - all[j].y), 0.5);
	}
	ck_assert_uint_ge(in_door, 1);
	for (cy = 0; cy < 60; cy++)
		for (cx = 0; cx < 180; cx++) {
			lm_point c = lm_world_cell_center(w, cx, cy);
			double best = INFINITY;

			if (lm_world_cell(w, cx, cy) != LM_CELL_FREE ||
			    lm_world_clearance(w, c.x, c.y, 0.3) < 0.3)
				continue;
			for (i = 0; i < nall; i++)
				best = fmin(best, hypot(all[i].x - c.x, all[i].y - c.y));
			ck_assert_msg(best <= 0.5, "(%g, %g) is %g m from every position", c.x, c.y,
				      best);
		}
	/* Bad options: nothing written. */
	keep = all;
	bad = o;
	bad.version = 99;
	ck_assert_int_eq(lm_world_grid(&all, &nall, w, &bad), LM_EINVAL);
	bad = o;
	bad.step_m = 0.0;
	ck_assert_int_eq(lm_world_grid(&all, &nall, w, &bad), LM_EINVAL);
	bad = o;
	bad.margin_m = -1.0;
	ck_assert_int_eq(lm_world_grid(&all, &nall, w, &bad), LM_EINVAL);
	bad = o;
	bad.step_m = 1e-6;
	ck_assert_int_eq(lm_world_grid(&all, &nall, w, &bad), LM_EINVAL);
	ck_assert_ptr_eq(all, keep);
	/* Nowhere clear: no positions, not an error. */
	bad = o;
	bad.margin_m = 5.0;
	ck_assert_int_eq(lm_world_grid(&all, &nall, w, &bad), 0);
	ck_assert_uint_eq(nall, 0);
	ck_assert_ptr_null(all);
	free(keep);
	free(lat);
	lm_world_free(w);
}
END_TEST

static Suite *world_suite(void)
{
	Suite *s = suite_create("world");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_p5_ros_convention);
	tcase_add_test(tc, test_p2_and_thresholds);
	tcase_add_test(tc, test_16bit_big_endian);
	tcase_add_test(tc, test_negate_stage);
	tcase_add_test(tc, test_yaml_origin_and_dir);
	tcase_add_test(tc, test_export_conventions);
	tcase_add_test(tc, test_export_goldens);
	tcase_add_test(tc, test_demo_world);
	tcase_add_test(tc, test_new_cells_clearance);
	tcase_add_test(tc, test_broken_pgm);
	tcase_add_test(tc, test_broken_yaml);
	tcase_add_test(tc, test_yaml_bounds);
	tcase_add_test(tc, test_grid_fills_gaps);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(world_suite());
}
