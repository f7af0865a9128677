/* The GUI's model without a display: the estimate's conventions and
 * numbers, the photoscan / align / accept session on the room scans, map
 * files (Stage pair, ROS, .lmap and back), and the PCA job. */
#include "config.h"

#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <glib/gstdio.h>
#include <lasmap.h>

#include "test-util.h"
#include "lasmap-estimate.h"
#include "lasmap-pca-job.h"
#include "lasmap-session.h"

static lm_scan *room(const char *name)
{
	g_autofree char *path = g_build_filename(TOP_SRCDIR, "data", name, NULL);
	lm_scan *s = NULL;

	ck_assert_int_eq(lm_scan_load(&s, path, LM_SCAN_FORMAT_AUTO), 0);
	return s;
}

/* The next header number of a PGM, past blanks and '#' comments. */
static int pgm_number(const char *buf, size_t len, size_t *at)
{
	int v = 0;

	for (;;) {
		while (*at < len && g_ascii_isspace(buf[*at]))
			(*at)++;
		if (*at < len && buf[*at] == '#') {
			while (*at < len && buf[*at] != '\n')
				(*at)++;
			continue;
		}
		break;
	}
	ck_assert_msg(*at < len && g_ascii_isdigit(buf[*at]), "bad PGM header");
	while (*at < len && g_ascii_isdigit(buf[*at]))
		v = 10 * v + (buf[(*at)++] - '0');
	return v;
}

/* Pixels of a binary PGM (P5, maxval 255) that are @value. */
static size_t pgm_count(const char *path, int value, int *w, int *h)
{
	size_t len, i, at = 2, n = 0;
	char *buf = tu_read(path, &len);

	ck_assert_msg(len > 2 && buf[0] == 'P' && buf[1] == '5', "%s is not a P5 PGM", path);
	*w = pgm_number(buf, len, &at);
	*h = pgm_number(buf, len, &at);
	ck_assert_int_eq(pgm_number(buf, len, &at), 255);
	at++; /* the single blank after maxval */
	ck_assert_uint_eq(len - at, (size_t)*w * (size_t)*h);
	for (i = at; i < len; i++)
		n += (unsigned char)buf[i] == value;
	free(buf);
	return n;
}

/* ------------------------------------------------------------ estimate */

START_TEST(estimate_conventions)
{
	/* room-cur.scan: 0.45 m forward, 0.20 m right, 15° counter-clockwise:
	 * in the original's terms x = 0.2, y = 0.45, angle = -15. */
	lm_pose p = lasmap_estimate_to_pose(0.2, 0.45, -15.0);
	double x, y, a;

	ck_assert_double_eq_tol(p.x, 0.45, 1e-12);
	ck_assert_double_eq_tol(p.y, -0.20, 1e-12);
	ck_assert_double_eq_tol(p.theta, LM_DEG2RAD(15.0), 1e-12);
	lasmap_estimate_from_pose(&p, &x, &y, &a);
	ck_assert_double_eq_tol(x, 0.2, 1e-12);
	ck_assert_double_eq_tol(y, 0.45, 1e-12);
	ck_assert_double_eq_tol(a, -15.0, 1e-12);
}
END_TEST

START_TEST(estimate_numbers)
{
	double v = 7;

	ck_assert(lasmap_estimate_parse("", &v) && v == 0.0);
	ck_assert(lasmap_estimate_parse("   ", &v) && v == 0.0);
	ck_assert(lasmap_estimate_parse(NULL, &v) && v == 0.0);
	ck_assert(lasmap_estimate_parse(" -1.25 ", &v) && v == -1.25);
	ck_assert(!lasmap_estimate_parse("abc", &v));
	ck_assert(!lasmap_estimate_parse("1.5m", &v));
	ck_assert(!lasmap_estimate_parse("inf", &v));
	ck_assert(!lasmap_estimate_parse("nan", &v));
	ck_assert(!lasmap_estimate_parse("1e999", &v));
	if (setlocale(LC_NUMERIC, "es_ES.UTF-8")) {
		/* Typed as a Spanish user would, and the C way still works. */
		ck_assert(lasmap_estimate_parse("0,5", &v) && v == 0.5);
		ck_assert(lasmap_estimate_parse("-12,75", &v) && v == -12.75);
		ck_assert(lasmap_estimate_parse("0.5", &v) && v == 0.5);
		ck_assert(!lasmap_estimate_parse("0,5,1", &v));
		setlocale(LC_NUMERIC, "C");
	}
}
END_TEST

/* ------------------------------------------------------------- session */

static guint changes;
static guint last_change;

static void on_changed(LasmapSession *s, guint what, gpointer data)
{
	(void)s;
	(void)data;
	changes++;
	last_change = what;
}

/* Two photoscans, aligned from the dialog's estimate and accepted. */
static LasmapSession *aligned_session(void)
{
	LasmapSession *s = lasmap_session_new();
	lm_scan *ref = room("room-ref.scan"), *cur = room("room-cur.scan");
	lm_pose est = lasmap_estimate_to_pose(0.2, 0.4, -10.0);
	GError *e = NULL;

	ck_assert(lasmap_session_take_photoscan(s, ref, NULL, &e));
	ck_assert(lasmap_session_take_photoscan(s, cur, NULL, &e));
	ck_assert(lasmap_session_align(s, &est, LM_ALIGN_REFINED, &e));
	ck_assert(lasmap_session_accept(s, &e));
	lm_scan_free(ref);
	lm_scan_free(cur);
	return s;
}

START_TEST(session_align_accept)
{
	LasmapSession *s = lasmap_session_new();
	lm_scan *ref = room("room-ref.scan"), *cur = room("room-cur.scan");
	lm_pose o1 = { 1, 2, 0.1 }, o2, est, p, robot;
	const lm_align_result *r;
	lm_curve c;
	GError *e = NULL;
	gsize n;

	g_signal_connect(s, "changed", G_CALLBACK(on_changed), NULL);
	ck_assert_uint_eq(lasmap_session_photoscan_count(s), 0);
	ck_assert(!lasmap_session_align(s, NULL, LM_ALIGN_REFINED, &e));
	ck_assert(g_error_matches(e, LASMAP_SESSION_ERROR, LASMAP_SESSION_ERROR_STATE));
	g_clear_error(&e);
	ck_assert(!lasmap_session_delete_last(s, &e));
	g_clear_error(&e);

	/* Odometry says 0.4 m forward, 0.15 m right, 12° to the left. */
	est = lasmap_estimate_to_pose(0.15, 0.4, -12);
	o2 = lm_pose_compose(&o1, &est);
	ck_assert(lasmap_session_take_photoscan(s, ref, &o1, &e));
	ck_assert(lasmap_session_take_photoscan(s, cur, &o2, &e));
	ck_assert_uint_eq(last_change, LASMAP_SESSION_PHOTOSCANS);
	ck_assert(!lasmap_session_take_photoscan(s, cur, NULL, &e));
	g_clear_error(&e);
	/* Before aligning, the second is drawn where the odometry puts it. */
	p = lasmap_session_photoscan_pose(s, 1);
	ck_assert_double_eq_tol(p.x, est.x, 1e-9);
	ck_assert(lasmap_session_odometry_motion(s, &p));
	ck_assert_double_eq_tol(p.theta, est.theta, 1e-9);

	ck_assert(lasmap_session_align(s, &est, LM_ALIGN_HISTOGRAM, &e));
	r = lasmap_session_alignment(s);
	ck_assert_ptr_nonnull(r);
	ck_assert_double_eq_tol(r->pose.x, 0.45, 0.05);
	ck_assert_double_eq_tol(r->pose.y, -0.20, 0.05);
	ck_assert_double_eq_tol(LM_RAD2DEG(r->pose.theta), 15.0, 1.5);
	ck_assert_int_eq(lm_aligner_curve(&c, lasmap_session_aligner(s), LM_CURVE_ANGLE_XCORR), 0);
	ck_assert_uint_gt(c.n, 0);
	/* The refined method, from the empty dialog's zero estimate. */
	ck_assert(lasmap_session_align(s, NULL, LM_ALIGN_REFINED, &e));
	r = lasmap_session_alignment(s);
	ck_assert_double_eq_tol(r->pose.x, 0.45, 0.02);
	ck_assert_double_eq_tol(r->pose.y, -0.20, 0.02);
	ck_assert_double_eq_tol(LM_RAD2DEG(r->pose.theta), 15.0, 0.5);
	ck_assert_double_gt(r->score, 0.8);
	p = lasmap_session_photoscan_pose(s, 1);
	ck_assert_double_eq_tol(p.x, r->pose.x, 1e-12);
	ck_assert(!lasmap_session_unsaved(s));

	ck_assert(lasmap_session_accept(s, &e));
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), 2);
	ck_assert_uint_eq(lasmap_session_photoscan_count(s), 1);
	ck_assert_ptr_null(lasmap_session_alignment(s));
	ck_assert(lasmap_session_unsaved(s));
	ck_assert(lasmap_session_robot_pose(s, &robot));
	ck_assert_double_eq_tol(robot.x, 0.45, 0.02);
	ck_assert(lasmap_session_trajectory(s, &n) != NULL);
	ck_assert_uint_eq(n, 2);
	/* The accepted scan is the next reference, with its odometry. */
	p = lasmap_session_photoscan_pose(s, 0);
	ck_assert_double_eq_tol(p.theta, robot.theta, 1e-12);
	ck_assert(lasmap_session_photoscan_odometry(s, 0, &p));
	ck_assert_double_eq_tol(p.x, o2.x, 1e-12);

	/* A third photoscan aligned to the second: the map grows by one. */
	ck_assert(lasmap_session_take_photoscan(s, ref, NULL, &e));
	est = lm_pose_inverse(&robot);
	ck_assert(lasmap_session_align(s, &est, LM_ALIGN_REFINED, &e));
	ck_assert(lasmap_session_reject(s, &e));
	ck_assert_uint_eq(lasmap_session_photoscan_count(s), 1);
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), 2);
	ck_assert(lasmap_session_take_photoscan(s, ref, NULL, &e));
	ck_assert(lasmap_session_align(s, &est, LM_ALIGN_REFINED, &e));
	ck_assert(lasmap_session_accept(s, &e));
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), 3);
	/* Back where the first was taken. */
	ck_assert(lasmap_session_robot_pose(s, &p));
	ck_assert_double_lt(hypot(p.x, p.y), 0.03);

	changes = 0;
	lasmap_session_clear(s);
	ck_assert_uint_eq(changes, 1);
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), 0);
	ck_assert_uint_eq(lasmap_session_photoscan_count(s), 0);
	ck_assert(!lasmap_session_robot_pose(s, &p));
	ck_assert(!lasmap_session_unsaved(s));
	lm_scan_free(ref);
	lm_scan_free(cur);
	g_object_unref(s);
}
END_TEST

START_TEST(session_save_stage)
{
	LasmapSession *s = aligned_session();
	g_autofree char *eps = g_strdup(tu_tmp("mapa.eps"));
	g_autofree char *pnm = g_strconcat(eps, ".pnm", NULL);
	GError *e = NULL;
	int w, h;
	size_t white, black, points = lm_map_point_count(lasmap_session_map(s));

	ck_assert(lasmap_session_save(s, eps, LASMAP_MAP_FORMAT_STAGE, &e));
	ck_assert(!lasmap_session_unsaved(s));
	ck_assert(g_file_test(eps, G_FILE_TEST_IS_REGULAR));
	white = pgm_count(pnm, 255, &w, &h);
	black = pgm_count(pnm, 0, &w, &h);
	/* Black background, white walls: every pixel one or the other, and
	 * at least a pixel per map point's worth of wall (circles overlap). */
	ck_assert_uint_eq(white + black, (size_t)w * (size_t)h);
	ck_assert_uint_gt(white, points / 2);
	ck_assert_uint_gt(black, white);
	/* The 7 m × 5 m room fits, 1 cm per pixel. */
	ck_assert_int_gt(w, 500);
	ck_assert_int_lt(w, 1200);
	g_object_unref(s);
}
END_TEST

START_TEST(session_save_ros_and_lmap)
{
	LasmapSession *s = aligned_session(), *t = lasmap_session_new();
	g_autofree char *yaml = g_strdup(tu_tmp("ros.yaml"));
	g_autofree char *pgm = g_strdup(tu_tmp("ros.pgm"));
	g_autofree char *lmap = g_strdup(tu_tmp("room.lmap"));
	g_autofree char *text = NULL;
	lm_pose a, b;
	GError *e = NULL;
	int w, h;

	ck_assert(lasmap_session_save(s, yaml, LASMAP_MAP_FORMAT_ROS, &e));
	text = tu_read(yaml, NULL);
	ck_assert_ptr_nonnull(strstr(text, "image: ros.pgm"));
	ck_assert_uint_gt(pgm_count(pgm, 0, &w, &h), 100);
	ck_assert_uint_gt(pgm_count(pgm, 254, &w, &h), 1000);

	ck_assert(lasmap_session_save(s, lmap, LASMAP_MAP_FORMAT_LMAP, &e));
	ck_assert(lasmap_session_open(t, lmap, &e));
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(t)), 2);
	ck_assert_uint_eq(lasmap_session_photoscan_count(t), 1);
	ck_assert(!lasmap_session_unsaved(t));
	ck_assert(lasmap_session_robot_pose(s, &a));
	ck_assert(lasmap_session_robot_pose(t, &b));
	ck_assert_double_eq_tol(a.x, b.x, 1e-6);
	ck_assert_double_eq_tol(a.theta, b.theta, 1e-6);
	b = lasmap_session_photoscan_pose(t, 0);
	ck_assert_double_eq_tol(a.y, b.y, 1e-6);
	g_object_unref(s);
	g_object_unref(t);
}
END_TEST

START_TEST(session_errors)
{
	LasmapSession *s = aligned_session(), *empty = lasmap_session_new();
	g_autofree char *bad = g_strdup(tu_tmp("garbage.lmap"));
	GError *e = NULL;

	/* Nothing to save; a directory that is not there; not a map file. */
	ck_assert(!lasmap_session_save(empty, tu_tmp("x.lmap"), LASMAP_MAP_FORMAT_LMAP, &e));
	g_clear_error(&e);
	ck_assert(!lasmap_session_save(s, "/nonexistent-dir/mapa.eps", LASMAP_MAP_FORMAT_STAGE, &e));
	ck_assert_ptr_nonnull(e);
	ck_assert_ptr_nonnull(strstr(e->message, "/nonexistent-dir/mapa.eps"));
	g_clear_error(&e);
	ck_assert(lasmap_session_unsaved(s));
	tu_write(bad, "LASMAP-MAP 1\nscans 3\nnonsense\n");
	ck_assert(!lasmap_session_open(s, bad, &e));
	ck_assert(g_error_matches(e, LASMAP_SESSION_ERROR, LASMAP_SESSION_ERROR_LIBRARY));
	g_clear_error(&e);
	/* The map is left as it was. */
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), 2);
	ck_assert(!lasmap_session_open(s, "/nonexistent-dir/x.lmap", &e));
	g_clear_error(&e);
	ck_assert_int_eq(lasmap_map_format_for_path("a.lmap"), LASMAP_MAP_FORMAT_LMAP);
	ck_assert_int_eq(lasmap_map_format_for_path("a.yaml"), LASMAP_MAP_FORMAT_ROS);
	ck_assert_int_eq(lasmap_map_format_for_path("a.eps"), LASMAP_MAP_FORMAT_STAGE);
	g_object_unref(s);
	g_object_unref(empty);
}
END_TEST

START_TEST(session_add_scan)
{
	LasmapSession *s = lasmap_session_new();
	lm_scan *ref = room("room-ref.scan");
	lm_pose g = { 1, 1, 0.5 }, o = { 3, 4, 0 }, p;
	GError *e = NULL;

	ck_assert(lasmap_session_add_scan(s, ref, &g, &o, &e));
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), 1);
	ck_assert_uint_eq(lasmap_session_photoscan_count(s), 1);
	p = lasmap_session_photoscan_pose(s, 0);
	ck_assert_double_eq_tol(p.theta, 0.5, 1e-12);
	ck_assert(lasmap_session_photoscan_odometry(s, 0, &p));
	ck_assert_double_eq_tol(p.y, 4, 1e-12);
	ck_assert(lasmap_session_unsaved(s));
	lm_scan_free(ref);
	g_object_unref(s);
}
END_TEST

/* The session's side: moving scans, and the epoch that names a map. */
START_TEST(session_move_scans_and_epoch)
{
	LasmapSession *s = lasmap_session_new();
	lm_scan *a = room("room-ref.scan"), *b = room("room-cur.scan");
	lm_pose g0 = { 0, 0, 0 }, g1 = { 1, 0, 0.1 }, to = { 1.2, 0.1, 0.2 }, bad = { NAN, 0, 0 };
	lm_pose r;
	guint idx = 1, wrong = 2, epoch;
	GError *e = NULL;

	ck_assert(lasmap_session_add_scan(s, a, &g0, NULL, NULL));
	ck_assert(lasmap_session_add_scan(s, b, &g1, NULL, NULL));
	epoch = lasmap_session_map_epoch(s);
	ck_assert(!lasmap_session_move_scans(s, &wrong, &to, 1, &e));
	ck_assert_ptr_nonnull(e);
	g_clear_error(&e);
	ck_assert(!lasmap_session_move_scans(s, &idx, &bad, 1, NULL));
	ck_assert_double_eq_tol(lm_map_pose(lasmap_session_map(s), 1).x, 1.0, 1e-12);
	ck_assert(lasmap_session_move_scans(s, &idx, &to, 1, &e));
	ck_assert_double_eq_tol(lm_map_pose(lasmap_session_map(s), 1).x, 1.2, 1e-12);
	ck_assert_double_eq_tol(lasmap_session_trajectory(s, &(gsize){ 0 })[1].theta, 0.2, 1e-12);
	/* add_scan made the second the reference: it moved along. */
	r = lasmap_session_photoscan_pose(s, 0);
	ck_assert_double_eq_tol(r.y, 0.1, 1e-12);
	ck_assert_uint_eq(lasmap_session_map_epoch(s), epoch);
	lasmap_session_clear(s);
	ck_assert_uint_ne(lasmap_session_map_epoch(s), epoch);
	lm_scan_free(a);
	lm_scan_free(b);
	g_object_unref(s);
}
END_TEST

/* ----------------------------------------------------------------- PCA */

static void count_progress(double f, const char *phase, gpointer data)
{
	double *last = data;

	ck_assert_ptr_nonnull(phase);
	ck_assert_double_ge(f, *last - 1e-9);
	ck_assert_double_le(f, 1.0 + 1e-9);
	*last = f;
}

START_TEST(pca_job_simulated)
{
	LasmapPcaJob job;
	double last = 0.0;
	GError *e = NULL;
	lm_pca *pca;
	const char *w;

	lasmap_pca_job_init(&job);
	job.world_path = g_build_filename(TOP_SRCDIR, "data", "office.yaml", NULL);
	job.step_m = 2.0;
	job.angle_step_deg = 30.0;
	job.beams = 181;
	pca = lasmap_pca_job_run(&job, NULL, count_progress, &last, &e);
	ck_assert_msg(pca != NULL, "%s", e ? e->message : "");
	ck_assert_double_gt(last, 0.99);
	ck_assert_uint_eq(lm_pca_dim(pca), 181);
	ck_assert_uint_eq(lm_pca_count(pca) % 12, 0);
	ck_assert_int_eq(lm_pca_world(pca, &w, NULL), 0);
	ck_assert_str_eq(w, job.world_path);
	lm_pca_free(pca);
	lasmap_pca_job_clear(&job);
}
END_TEST

START_TEST(pca_job_cancel_and_errors)
{
	g_autoptr(GCancellable) c = g_cancellable_new();
	LasmapPcaJob job;
	GError *e = NULL;

	lasmap_pca_job_init(&job);
	job.world_path = g_build_filename(TOP_SRCDIR, "data", "office.yaml", NULL);
	g_cancellable_cancel(c);
	ck_assert_ptr_null(lasmap_pca_job_run(&job, c, NULL, NULL, &e));
	ck_assert(g_error_matches(e, G_IO_ERROR, G_IO_ERROR_CANCELLED));
	g_clear_error(&e);
	job.angle_step_deg = 7.0; /* does not divide 360 */
	ck_assert_ptr_null(lasmap_pca_job_run(&job, NULL, NULL, NULL, &e));
	g_clear_error(&e);
	g_free(job.world_path);
	job.world_path = g_strdup("/nonexistent.yaml");
	job.angle_step_deg = 10.0;
	ck_assert_ptr_null(lasmap_pca_job_run(&job, NULL, NULL, NULL, &e));
	ck_assert_ptr_nonnull(e);
	g_clear_error(&e);
	lasmap_pca_job_clear(&job);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("session");
	TCase *t = tcase_create("core");

	tcase_add_test(t, estimate_conventions);
	tcase_add_test(t, estimate_numbers);
	tcase_add_test(t, session_align_accept);
	tcase_add_test(t, session_save_stage);
	tcase_add_test(t, session_save_ros_and_lmap);
	tcase_add_test(t, session_errors);
	tcase_add_test(t, session_add_scan);
	tcase_add_test(t, session_move_scans_and_epoch);
	tcase_add_test(t, pca_job_simulated);
	tcase_add_test(t, pca_job_cancel_and_errors);
	suite_add_tcase(s, t);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
