/* bench/gui: the cost of one live-scan update on the drawing area with a
 * map of photoscans on it, at the LMS's fastest rate.
 *
 * 100 photoscans (361 rays, ray cast in data/office.yaml from poses on
 * a grid of free places) are drawn as layers, then live scans (181 rays
 * at 1°, cast from a robot driving a loop) arrive every 1/75 s from a
 * timer, as lasmapd delivers them at 500 kbaud. For each update the
 * program measures the call that updates the canvas and, per frame, the
 * drawing that follows (the canvas's "draw" handler, which GooCanvas clips
 * to what was invalidated), in this thread's processor time and in wall
 * time. Every scan due is handled, as the window handles the client's
 * queued scans; a backlog beyond the client's queue (256) is dropped and
 * counted. --mode recreate is the baseline: the live
 * scan's item is destroyed and created again per scan, as the original
 * program redrew its real-time scan, instead of changing its geometry in
 * place; --mode nocache changes it in place but paints the map's points
 * at every redraw instead of from the layers' image of the view.
 *
 * Usage: bench/gui [--mode inplace|nocache|recreate] [--scans N] [--photoscans N]
 *                  [--rate HZ] [WORLD.yaml]      (needs a display)
 */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gtk/gtk.h>

#include "bench/bench-clock.h"
#include "lasmap-canvas.h"
#include "lasmap-points-item.h"

typedef struct bench {
	LasmapCanvas *canvas;
	lm_raycaster *rc;
	lm_world *world;
	gboolean recreate;
	int total, done, dropped, max_backlog, frames;
	double rate_hz;
	double t_start;        /* when the first scan was due */
	double *set_cpu_ms;    /* per scan: the canvas call (thread CPU) */
	double *set_wall_ms;
	double *draw_cpu_ms;   /* per frame: the canvas's draw (thread CPU) */
	double *draw_wall_ms;
	double draw_t0, draw_c0;
	lm_scan *scan;
	GMainLoop *loop;
} bench;

/* As the client's queue of events: beyond it the oldest scans go. */
#define QUEUE 256

static double now_s(void)
{
	return bench_wall_s();
}

static double cpu_s(void)
{
	return bench_clock_s(CLOCK_THREAD_CPUTIME_ID);
}

/* A scan of @rays over 180° cast from @pose. */
static lm_scan *cast(const lm_raycaster *rc, const lm_pose *pose, size_t rays)
{
	double step = G_PI / (double)(rays - 1), max = 8.0;
	lm_scan *s;
	size_t i;

	if (lm_scan_new(&s, rays, -G_PI / 2, step, max) != 0)
		return NULL;
	for (i = 0; i < rays; i++) {
		double r = lm_raycast(rc, pose->x, pose->y,
				      pose->theta - G_PI / 2 + (double)i * step, max);

		if (isfinite(r) && r < max)
			lm_scan_set_range(s, i, r);
	}
	return s;
}

/* The robot's pose at time @t (s): a loop round the middle of the floor. */
static lm_pose robot_at(const lm_world *w, double t)
{
	lm_bbox b = lm_world_bbox(w);
	double cx = (b.xmin + b.xmax) / 2, cy = (b.ymin + b.ymax) / 2;
	double a = 0.2 * t;
	lm_pose p = { cx + 3.0 * cos(a), cy + 1.5 * sin(a), a + G_PI / 2 };

	return p;
}

static gboolean on_draw_before(GtkWidget *w, cairo_t *cr, bench *b)
{
	(void)w, (void)cr;
	b->draw_t0 = now_s(), b->draw_c0 = cpu_s();
	return FALSE;
}

static gboolean on_draw_after(GtkWidget *w, cairo_t *cr, bench *b)
{
	(void)w, (void)cr;
	if (b->frames < b->total) {
		b->draw_wall_ms[b->frames] = (now_s() - b->draw_t0) * 1000.0;
		b->draw_cpu_ms[b->frames] = (cpu_s() - b->draw_c0) * 1000.0;
		b->frames++;
	}
	return FALSE;
}

static void update(bench *b, int i)
{
	double due = b->t_start + i / b->rate_hz, t0, c0;
	lm_pose pose = robot_at(b->world, due - b->t_start);

	lm_scan_free(b->scan);
	b->scan = cast(b->rc, &pose, 181);
	t0 = now_s(), c0 = cpu_s();
	if (b->recreate) {
		/* The baseline: a new item per scan, the old one destroyed. */
		lasmap_canvas_remove_layer(b->canvas, "live");
		lasmap_canvas_set_layer_scan(b->canvas, "live", b->scan, NULL,
					     LASMAP_COLOUR_LIVE_SCAN);
	} else {
		lasmap_canvas_set_live_scan(b->canvas, b->scan, NULL);
	}
	lasmap_canvas_set_robot_pose(b->canvas, &pose);
	b->set_wall_ms[i] = (now_s() - t0) * 1000.0;
	b->set_cpu_ms[i] = (cpu_s() - c0) * 1000.0;
}

/* Every scan due by now is handled, as the window handles the client's
 * queued events; a backlog beyond the queue's size is dropped. */
static gboolean tick(gpointer data)
{
	bench *b = data;
	int due = (int)((now_s() - b->t_start) * b->rate_hz) + 1, backlog;

	if (due > b->total)
		due = b->total;
	backlog = due - b->done;
	b->max_backlog = MAX(b->max_backlog, backlog);
	if (backlog > QUEUE) {
		b->dropped += backlog - QUEUE;
		b->done += backlog - QUEUE;
	}
	while (b->done < due)
		update(b, b->done++);
	if (b->done >= b->total) {
		g_main_loop_quit(b->loop);
		return G_SOURCE_REMOVE;
	}
	return G_SOURCE_CONTINUE;
}

static double pct(double *v, int n, int p)
{
	return n > 0 ? v[(n - 1) * p / 100] : 0.0;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
	const char *mode = "inplace", *world_path = TOP_SRCDIR "/data/office.yaml";
	int photoscans = 100, n = 0, i;
	lm_world_options wopt = LM_WORLD_OPTIONS_INIT;
	bench b = { 0 };
	GtkWidget *win, *scroller;
	lm_bbox box;
	double elapsed;
	long ix, iy;

	b.total = 750;
	b.rate_hz = 75.0;
	gtk_init(&argc, &argv);
	for (i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--mode") == 0 && i + 1 < argc)
			mode = argv[++i];
		else if (strcmp(argv[i], "--scans") == 0 && i + 1 < argc)
			b.total = atoi(argv[++i]);
		else if (strcmp(argv[i], "--photoscans") == 0 && i + 1 < argc)
			photoscans = atoi(argv[++i]);
		else if (strcmp(argv[i], "--rate") == 0 && i + 1 < argc)
			b.rate_hz = atof(argv[++i]);
		else if (argv[i][0] != '-')
			world_path = argv[i];
		else {
			fprintf(stderr, "usage: %s [--mode inplace|nocache|recreate] [--scans N] "
					"[--photoscans N] [--rate HZ] [WORLD]\n", argv[0]);
			return 2;
		}
	}
	b.recreate = strcmp(mode, "recreate") == 0;
	if ((!b.recreate && strcmp(mode, "inplace") != 0 && strcmp(mode, "nocache") != 0) ||
	    b.total < 1 || photoscans < 0 || !(b.rate_hz > 0)) {
		fprintf(stderr, "%s: bad arguments\n", argv[0]);
		return 2;
	}
	if (lm_world_load(&b.world, world_path, &wopt) != 0 ||
	    lm_raycaster_new(&b.rc, b.world, NULL) != 0) {
		fprintf(stderr, "%s: %s: %s\n", argv[0], world_path, lm_error_detail());
		return 1;
	}
	b.set_cpu_ms = g_new0(double, b.total);
	b.set_wall_ms = g_new0(double, b.total);
	b.draw_cpu_ms = g_new0(double, b.total);
	b.draw_wall_ms = g_new0(double, b.total);

	win = gtk_window_new(GTK_WINDOW_TOPLEVEL);
	gtk_window_set_default_size(GTK_WINDOW(win), 1024, 720);
	scroller = gtk_scrolled_window_new(NULL, NULL);
	b.canvas = LASMAP_CANVAS(lasmap_canvas_new());
	lasmap_canvas_set_layer_cache(b.canvas, strcmp(mode, "nocache") != 0);
	gtk_container_add(GTK_CONTAINER(scroller), GTK_WIDGET(b.canvas));
	gtk_container_add(GTK_CONTAINER(win), scroller);
	gtk_widget_show_all(win);

	/* The map: photoscans from free places on a grid over the world. */
	box = lm_world_bbox(b.world);
	for (iy = 0; n < photoscans && iy < 20; iy++)
		for (ix = 0; n < photoscans && ix < 24; ix++) {
			lm_pose p = { box.xmin + (box.xmax - box.xmin) * (ix + 0.5) / 24.0,
				      box.ymin + (box.ymax - box.ymin) * (iy + 0.5) / 20.0,
				      0.3 * (double)(ix + iy) };
			lm_scan *s;
			char id[32];

			if ((ix + iy) % 2 || lm_world_clearance(b.world, p.x, p.y, 1.0) < 0.3)
				continue;
			s = cast(b.rc, &p, 361);
			snprintf(id, sizeof(id), "photoscan-%d", n);
			lasmap_canvas_set_layer_scan(b.canvas, id, s, &p, LASMAP_COLOUR_GLOBAL_MAP);
			lm_scan_free(s);
			n++;
		}
	if (n < photoscans) {
		fprintf(stderr, "%s: only %d free places for %d photoscans\n", argv[0], n, photoscans);
		return 1;
	}
	lasmap_canvas_zoom_to_fit(b.canvas);
	while (gtk_events_pending())
		gtk_main_iteration();

	g_signal_connect(b.canvas, "draw", G_CALLBACK(on_draw_before), &b);
	g_signal_connect_after(b.canvas, "draw", G_CALLBACK(on_draw_after), &b);
	b.loop = g_main_loop_new(NULL, FALSE);
	b.t_start = now_s();
	g_timeout_add_full(G_PRIORITY_DEFAULT, (guint)(1000.0 / b.rate_hz), tick, &b, NULL);
	g_main_loop_run(b.loop);

	elapsed = now_s() - b.t_start;
	{
		double *v[4] = { b.set_cpu_ms, b.draw_cpu_ms, b.set_wall_ms, b.draw_wall_ms };
		int cnt[4] = { b.total - b.dropped, b.frames, b.total - b.dropped, b.frames };
		const char *name[4] = { "canvas call, CPU", "draw, CPU", "canvas call, wall",
					"draw, wall" };

		printf("mode %s  photoscans %d (%d points)  zoom %.0f %%\n", mode, n, n * 361,
		       lasmap_canvas_get_zoom(b.canvas));
		printf("scans %d due at %.1f Hz over %.2f s: handled %d, dropped %d, "
		       "largest backlog %d; frames drawn %d\n",
		       b.total, b.rate_hz, elapsed, b.total - b.dropped, b.dropped,
		       b.max_backlog, b.frames);
		for (i = 0; i < 4; i++) {
			double *sorted = g_memdup2(v[i], sizeof(double) * (size_t)MAX(cnt[i], 1));

			qsort(sorted, (size_t)cnt[i], sizeof(double), cmp_double);
			printf("  %-18s ms: median %.3f  p90 %.3f  p99 %.3f  max %.3f\n", name[i],
			       pct(sorted, cnt[i], 50), pct(sorted, cnt[i], 90),
			       pct(sorted, cnt[i], 99), pct(sorted, cnt[i], 100));
			g_free(sorted);
		}
	}
	g_free(b.set_cpu_ms);
	g_free(b.set_wall_ms);
	g_free(b.draw_cpu_ms);
	g_free(b.draw_wall_ms);
	lm_scan_free(b.scan);
	lm_raycaster_free(b.rc);
	lm_world_free(b.world);
	gtk_widget_destroy(win);
	return 0;
}
