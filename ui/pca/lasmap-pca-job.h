/*
 * The PCA computations the GUI runs on a worker thread: simulating a
 * scan set over a world map (the grid the original made with Stage:
 * every STEP metres on free ground clear of obstacles, a full turn of
 * headings at each), and building a PCA from a set, with progress and
 * cancellation. No GTK here.
 */
#ifndef LASMAP_PCA_JOB_H
#define LASMAP_PCA_JOB_H

#include <gio/gio.h>
#include <lasmap/pca.h>

G_BEGIN_DECLS

/* @fraction in [0, 1] of the whole job; @phase names the step. Called
 * on the worker thread. */
typedef void (*LasmapPcaProgressFunc)(double fraction, const char *phase, gpointer data);

typedef struct {
	char *set_path;         /* the scan set to read; NULL: simulate */
	char *world_path;       /* the world to simulate in (and to record) */
	double step_m;          /* grid spacing (0.5) */
	double angle_step_deg;  /* heading step, divides 360 (1) */
	double margin_m;        /* clearance from obstacles (0.3) */
	size_t beams;           /* 361 or 181 */
} LasmapPcaJob;

/* The original's grid: 0.5 m, 1°, 361 beams; 0.3 m from obstacles. */
void lasmap_pca_job_init(LasmapPcaJob *job);
void lasmap_pca_job_clear(LasmapPcaJob *job);

/* Run @job: simulate into a temporary set if asked (removed after),
 * then build. NULL with @error set on failure or G_IO_ERROR_CANCELLED
 * (checked between scan positions and between the build's phases). */
lm_pca *lasmap_pca_job_run(const LasmapPcaJob *job, GCancellable *cancellable,
			   LasmapPcaProgressFunc progress, gpointer data, GError **error);

G_END_DECLS

#endif
