/* Internals of the incremental mapper: its state, the ways of aligning
 * one step (mapper.c) and loop closing (mapper-loops.c). Not installed. */
#ifndef LM_MAPPER_PRIVATE_H
#define LM_MAPPER_PRIVATE_H

#include <pthread.h>

#include "lasmap/graph.h"
#include "lasmap/mapper.h"

/* An alignment's least-squares information counts each point as an
 * independent measurement; neighbouring points of a scan are anything but
 * (same surface, same calibration), so it is discounted before it meets
 * the odometry's. */
#define LM__INFO_DISCOUNT 1.0
/* With no estimate, an alignment scoring below this is tried again from
 * the previous step's motion and with a wider shift window. */
#define LM__RETRY_SCORE 0.5
#define LM__RETRY_WINDOW_M 2.0
/* A motion drove when it moved more than this (m): more than a turn in
 * place shifts the scanner. */
#define LM__DRIVE_M 0.1
/* Loop closing: a scan is compared with scans at least LOOP_GAP steps
 * older that the trajectory puts within the loop radius (grown by
 * LOOP_SIGMAS of the drift since the map last held it, up to
 * LOOP_RADIUS_GROWTH times the radius), against a local map of LOOP_SPAN
 * scans either side, with wide windows (drift); a match scoring
 * LOOP_SCORE or more becomes a robust edge of the pose graph. */
#define LM__LOOP_GAP 30
#define LM__LOOP_SPAN 2
#define LM__LOOP_SCORE 0.7
/* ... or, where even consecutive scans agree less (coarse ranges, open
 * spaces), LOOP_SCORE_REL of the steps' mean score. */
#define LM__LOOP_SCORE_REL 0.9
#define LM__LOOP_WINDOW_M 2.0
#define LM__LOOP_WINDOW_DEG 45.0
#define LM__LOOP_SIGMAS 3.0
#define LM__LOOP_RADIUS_GROWTH 3.0
#define LM__LOOP_MAX_TRIES 8
/* A loop alignment is least squares from the predicted pose; while the
 * drift's standard deviation is beyond these (farther than least squares
 * reach: the point-to-line pairing's), one that does not make a loop edge
 * is followed by the whole hypothesis search around the prediction.
 * Measured on Intel: after a seeded try that scored too low under a small
 * drift, the search found 6 loops in 356 tries; least squares alone from
 * any drift lost 0.004 m (and most loops without odometry). */
#define LM__LOOP_SEED_M 0.5
#define LM__LOOP_SEED_DEG 10.0
/* That search tries at most LOOP_ROTATIONS rotation peaks and
 * LOOP_SHIFTS shift peaks along each axis (the chain's take 6 and 3): a
 * loop edge needs a match scoring LOOP_SCORE, which the weaker peaks'
 * hypotheses rarely reach. Measured against main 5a16ab8: Intel 180
 * loop closures as before (187 for 181 from no estimate), 0.0509 m for
 * 0.0508 (0.0546 m for 0.0541 from no estimate), about 1 % fewer
 * instructions; Freiburg 3 for 2 (4 for 5), the same errors; the sim and
 * office 4,000 the same trajectories, office 16,000 0.0064 m as before. */
#define LM__LOOP_ROTATIONS 3
#define LM__LOOP_SHIFTS 2
/* No whole search either where least squares from the prediction found
 * nothing to pair (fewer than three of the scan's points within reach of
 * the view, none within the match distance): the views hardly overlap
 * where the chain puts the scan, and the search's window about that pose
 * seldom holds the match. Measured on main 7eafbbc (every kit with both
 * estimates, the sim, office 4,000): 70 such searches made 2 loop edges
 * (Freiburg's scan 1234, whose neighbours 1233 and 1235 tie the same
 * place, and Intel's last scan from no estimate), the other 241 made 46;
 * on Intel they were 21 of its 87 searches, about a quarter of their
 * cost. */
/* No whole search, though, where the drift between the candidate and
 * the scan (the chain's between them, or since the anchor when the
 * candidate is in the solved map) is beyond the largest search radius,
 * LOOP_RADIUS_GROWTH loop radii: the search's window (2 m) about the
 * prediction then holds a few percent of where the scan may be, and the
 * candidates came from a disc the drift outgrew (mapper-loops.c). */
/* A loop try with no whole search behind it gives its least squares up
 * at iteration LOOP_FIT_AT when fewer than LOOP_FIT_SHARE of the scan's
 * points have a pair within reach then: such a fit has not found the
 * view's surfaces and will not score LOOP_SCORE. Measured on main
 * 7eafbbc (every kit with both estimates, the sim, office 4,000): of the
 * local-only tries the rule gives up (sim 642, office 4,000 621, Intel
 * 69, Freiburg 90), none made a loop edge or scored within 0.1 of the
 * least; at iteration 6 one of the sim's came within 0.1. */
#define LM__LOOP_FIT_AT 8
#define LM__LOOP_FIT_SHARE 0.4
/* The search for scan i's loops is made when it is added and its answer
 * applied LOOP_LAG scans later, whoever computed it: the result does not
 * depend on how fast the worker thread was. */
#define LM__LOOP_LAG 16
/* With no fixed loop_every, the graph is solved when new loop edges came
 * and at least max(LOOP_MIN_EVERY, scans / LOOP_SOLVES) scans were added
 * since the last solve: a solve costs time linear in the scans, and so
 * do all of them together. */
#define LM__LOOP_MIN_EVERY 25
/* While the chain is held by the map (a loop edge came in the last
 * LOOP_HELD scans) a search every LOOP_HELD_STRIDE scans keeps it so;
 * once it is not, every scan searches. */
#define LM__LOOP_HELD (2 * LM__LOOP_LAG)
#define LM__LOOP_HELD_STRIDE 4
#define LM__LOOP_SOLVES 20
/* A solve is made on a copy of the graph, by a thread of its own beside
 * the chain (the chain thread's second largest cost on long runs), and
 * its answer applied SOLVE_LAG scans later or half the scans between
 * solves if more (mapper-loops.c), the scans added since moved with the
 * newest solved one, whoever computed it: the result does not depend on
 * how fast that thread was. */
#define LM__SOLVE_LAG 16
/* A solve moves the whole graph once it grew by this factor since the
 * last that did; those between move only the nodes since the last solve,
 * the older held (lm_graph_options.fixed_nodes). */
#define LM__FULL_SOLVE_GROWTH 1.25
/* The solves stop when no pose moves more than this (m and rad). */
#define LM__LOOP_SOLVE_TOLERANCE 1e-3
/* Or once a step lowered the cost by less than this share of it.
 * Measured on the last full solve of 16,000 office scans: the cost fell
 * 12 % at the third step, 2.4e-4 of it at the fourth, then by less and
 * less (1e-6 of it by the twelfth) while the largest step, on a reused
 * factorization, shrank from 6e-3 to 1.2e-3 and grew again: the solve
 * ran to its 20-iteration limit. 1e-4 stopped it at the fifth but left
 * Intel 2 % and office 16,000 6 % worse; 1e-6 keeps both within 2 %
 * and the last solve 15 % cheaper (1.30 -> 1.10 G instructions). */
#define LM__LOOP_SOLVE_COST_TOLERANCE 1e-6
/* Keyframes: a scan searches for loops only when it moved LOOP_KEY_SHARE
 * of the loop radius or turned LOOP_KEY_DEG from the last that did. */
#define LM__LOOP_KEY_SHARE 0.3
#define LM__LOOP_KEY_DEG 20.0

/* A loop search whose drift calls for the whole hypothesis search
 * (LOOP_SEED_*) predicts a candidate from a strong loop edge into the same
 * visit (within LOOP_GAP scans of it) made from at most LOOP_JOINED scans
 * back instead: the graph knows where that place is from the scan, to
 * within the chain's few steps since, and least squares from there is
 * enough. The RECENT newest strong edges are kept for it. */
#define LM__LOOP_JOINED (3 * LM__LOOP_LAG)
#define LM__LOOP_RECENT 16

typedef struct lm__loop_edge {
	size_t i, j;
	lm_pose z;      /* i's pose in j's frame */
} lm__loop_edge;

/* Grid hash over the poses (mapper-index.c). */
typedef struct lm__pindex_entry {
	double x, y;
	size_t id;
} lm__pindex_entry;

typedef struct lm__pindex_cell {
	long cx, cy;
	lm__pindex_entry *e; /* its nodes, where they are, in the order of
			      * their numbers */
	size_t n, cap;
	int used;
} lm__pindex_cell;

typedef struct lm__pindex_node {
	size_t slot, at; /* its cell's slot, and its place in the cell */
} lm__pindex_node;

typedef struct lm__pindex {
	double cell_m;
	lm__pindex_cell *slot; /* open addressing, a power of two of them */
	size_t nslot, ncells;
	lm__pindex_node *node;
	size_t n, cap;
	void *scratch;         /* lm__pindex_oldest()'s cursors */
	size_t scratch_cap;
} lm__pindex;

void lm__pindex_init(lm__pindex *ix, double cell_m);
void lm__pindex_free(lm__pindex *ix);
/* Node n (the next index) at (x, y). 0 or LM_ENOMEM. */
int lm__pindex_add(lm__pindex *ix, double x, double y);
/* Node i is now at (x, y). 0 or LM_ENOMEM. */
int lm__pindex_move(lm__pindex *ix, size_t i, double x, double y);
/* The nodes below limit within r of (x, y) handed to visit(ctx, id) in
 * the order of their numbers, oldest first, until it returns 0: a
 * search that wants the oldest visits of a place looks at those, not at
 * every visit since. 0 or LM_ENOMEM. */
int lm__pindex_oldest(lm__pindex *ix, double x, double y, double r, size_t limit,
		      int (*visit)(void *ctx, size_t id), void *ctx);

/* One loop alignment to try: scan i against the map around scan j. */
typedef struct lm__loop_try {
	size_t j;
	lm_pose tj;     /* j's pose when the search was made */
	/* The scans around j and their poses then, of which the worker
	 * builds the view: the map's copies, which never move. */
	const lm_scan *src[2 * LM__LOOP_SPAN + 1];
	lm_pose src_pose[2 * LM__LOOP_SPAN + 1];
	size_t nsrc;
	lm_pose ti;     /* i's pose predicted in j's frame */
	int search;     /* 1: the whole search when least squares fail */
	lm_scan *view;  /* the map around j as seen from ti */
	int rc;         /* the alignment's answer */
	double score;
	lm_pose pose;   /* the correction of i's pose */
	/* Its information, made by the worker when the answer scores the
	 * job's least (most tries score less and are refused): info_made. */
	double info[9];
	int info_made;
} lm__loop_try;

enum { LM__JOB_FREE, LM__JOB_QUEUED, LM__JOB_RUNNING, LM__JOB_DONE };

/* The loop search of one scan, made when the scan was added. */
typedef struct lm__loop_job {
	size_t i;
	lm_pose ti;          /* i's pose as the chain had it */
	size_t solved;       /* the mapper's solves when it was made */
	double least;        /* a seeded alignment scoring this is kept */
	double info_least;   /* the worker makes the information from this on */
	int search;          /* 1: the drift is too large to seed from ti */
	const lm_scan *scan; /* the map's copy, which never moves */
	unsigned long long key; /* its lm__scan_key() */
	/* The scan's view, shared by the chain's aligner (lm__aligner_share()),
	 * lent to the runs of the job (let go once they ran); NULL: they
	 * build it. */
	struct lm__made_view *cur;
	size_t ntries;
	lm__loop_try t[LM__LOOP_MAX_TRIES];
	int state;           /* LM__JOB_*, under the worker's lock */
} lm__loop_job;

/* Loop jobs in order of scan, computed by a worker thread or by the
 * caller's when it needs an answer first (mapper-worker.c). */
typedef struct lm__loop_queue {
	lm__loop_job ring[LM__LOOP_LAG + 1];
	size_t head, count;
	lm_aligner *al;      /* the worker's own */
	pthread_t tid;
	pthread_mutex_t mu;
	pthread_cond_t cv;
	int threaded, stop;
	int open_cholmod;    /* asked: the worker opens CHOLMOD when idle */
} lm__loop_queue;

/* Start the queue, with a worker thread when threaded (and when one can
 * be started: without, the caller's thread does the work, to the same
 * result). 0, LM_ENOMEM or LM_EINVAL (bad aligner options). */
int lm__loop_queue_init(lm__loop_queue *q, const lm_align_options *loop, int threaded);
void lm__loop_queue_free(lm__loop_queue *q);
/* A queued job nobody started, computed now on the caller's thread with
 * al (the chain thread's loop aligner): 1, or 0 when none was queued. */
int lm__loop_queue_help(lm__loop_queue *q, lm_aligner *al);
/* The job to fill at the tail, or NULL when the ring is full. */
lm__loop_job *lm__loop_queue_tail(lm__loop_queue *q);
/* Hand the tail job (filled) over. */
void lm__loop_queue_push(lm__loop_queue *q);
/* The scan of the head job, or SIZE_MAX - LOOP_LAG when empty. */
size_t lm__loop_queue_next(const lm__loop_queue *q);
/* The head job, computed (by the caller's thread with al if nobody had
 * started it), or NULL when empty. */
lm__loop_job *lm__loop_queue_head(lm__loop_queue *q, lm_aligner *al);
/* Drop the head job (after using it). */
void lm__loop_queue_pop(lm__loop_queue *q);
/* Solves will come: the worker opens CHOLMOD (lazy-cholmod.h) when it has
 * no job, off the caller's thread. Nothing without a worker. */
void lm__loop_queue_open_cholmod(lm__loop_queue *q);

/* One way of aligning scan i: its motion from scan i-1, with the score
 * and the information of the alignment (in the frame the motion is
 * corrected in: scan i-1's for chain, the predicted pose's for map). */
typedef struct lm__attempt {
	int rc;
	double score;
	lm_pose motion;     /* from scan i-1 */
	lm_pose correction; /* est⁻¹ ⊕ motion: what the alignment changed */
	lm_pose est;        /* the estimate it started from */
	double info[9];     /* over the correction's parameters */
} lm__attempt;

/* A step aligned ahead (lm_mapper_ahead_view()): the scans' keys, the
 * estimate, the answer. */
typedef struct lm__step_ahead {
	unsigned long long kprev, kcur;
	lm_pose est;
	lm_align_result r;
} lm__step_ahead;

/* A solve's work on the graph's shape alone: the unknowns' order, the
 * system's pattern and the factor's analysis (graph.c). */
typedef struct lm__graph_plan lm__graph_plan;

struct lm_mapper {
	lm_mapper_options o;
	const lm__step_ahead *ahead; /* this step's, during lm_mapper_add_with_view() */
	size_t ahead_taken;     /* steps whose answer came aligned ahead */
	lm_aligner *al, *wide, *loop;
	lm_map *map;            /* the scans (sensor frame) at their poses */
	size_t n, cap;
	/* key[i]: lm__scan_key() of the map's copy of scan i, made once (the
	 * copies never change): what the aligners would hash at every run. */
	unsigned long long *key;
	lm_stamped_pose *traj;
	lm_pose *odom;          /* the odometry given with each scan */
	unsigned char *has_odom;
	size_t *good, ngood;    /* accepted scans: the map mode's local map */
	lm_pose *step;          /* step[i]: the motion from scan i-1 to i */
	double (*step_info)[9]; /* its information, over its parameters */
	lm_pose last_motion;
	lm_pose prev_motion;    /* the accepted motion before last_motion */
	lm_pose last_drive;     /* the last accepted motion that drove */
	double step_scores;     /* the accepted steps' scores, summed */
	size_t since_loops;     /* scans added since the graph was last solved */
	lm_mapper_stats st;
	/* Loop closing (when on). */
	lm_graph *graph;        /* the chain's edges and the loops' */
	lm__pindex index;       /* the poses, for loop candidates */
	lm__loop_queue queue;
	int queue_up;
	double (*cov)[9];       /* cov[i]: the chain's drift since the anchor */
	size_t cov_from;        /* the scan cov[] last started from (zero) */
	size_t anchor;          /* the newest scan tied to the map by a solve */
	/* Since the last solve: where the newest loop edge into the solved
	 * map puts the chain (fix ⊕ a chain pose = where the map has it),
	 * so that later loop searches predict from the map, not from the
	 * drifted chain; the drift then counts from that edge's scan. Kept
	 * across a partial solve's answer when the edge went into the nodes
	 * that solve held (they did not move). */
	lm_pose fix;
	int fixed;
	size_t fix_i, fix_j;    /* the fix's scan, and its edge's map scan */
	size_t carried;         /* fixes kept across a solve's answer */
	size_t refixes;         /* fixes made */
	size_t solves;          /* graph solves made */
	size_t wide_searches;   /* searches made with a large drift */
	size_t late_infos;      /* loop edges whose information apply() made */
	size_t lent;            /* loop jobs lent the chain's view of their scan */
	int no_lend;            /* tests: the jobs build their scan's view */
	int infos_late;         /* tests: the worker makes none, apply() all */
	size_t newest_loop;     /* the newest scan with a loop edge */
	size_t last_search;     /* the newest scan searched for loops */
	size_t searches;        /* loop searches made (keyframes) */
	size_t new_edges;       /* loop edges not yet solved */
	size_t loop_edges;      /* loop edges in the graph */
	lm__loop_edge recent[LM__LOOP_RECENT]; /* strong loop edges, a ring */
	size_t nrecent;         /* how many ever made */
	/* The solve in flight (mapper-loops.c). */
	lm_graph *pending;      /* the copy being solved, or NULL */
	lm_graph *spare;        /* the last solved copy, its weights taken
				 * back: the next one (lm__graph_refresh()) */
	lm__graph_plan *plan;   /* the last solve's, made while the solve in
				 * flight ends (lm__loops_finish()) */
	size_t pending_fixed;   /* the nodes its solve holds (1: a full solve) */
	size_t last_at;         /* the newest node the last solve moved */
	size_t full_n;          /* the nodes the last full solve moved, or 0 */
	size_t pending_at;      /* its newest node */
	size_t pending_anchor;  /* the newest loop's scan when it was taken */
	size_t pending_edges;   /* the loop edges it holds */
	int pending_threaded;   /* 1: the solver thread has it (wait for it) */
	int pending_rc;         /* lm_graph_optimize()'s answer */
	lm_graph_report pending_rep;
	/* The solver thread, started by the first solve it takes and kept
	 * to the end: a thread a solve would start, and its heap, faults
	 * every page it touches in afresh; this one's heap keeps what the
	 * last solve freed for the next. */
	struct {
		pthread_t tid;
		pthread_mutex_t mu;
		pthread_cond_t cv;
		int started, quit, busy; /* busy: a solve given, not yet done */
		lm__graph_plan *plan;    /* the solve's plan, or NULL */
	} solver;
};

/* A copy of g's nodes and edges, to solve apart while g grows (graph.c).
 * 0 or LM_ENOMEM. */
int lm__graph_copy(lm_graph **out, const lm_graph *g);
/* copy, made from g by lm__graph_copy() or by this, and since left as
 * it was but for its weights taken back into g, while g only grew: made
 * g's copy again, as lm__graph_copy() would, by taking g's poses and
 * the edges added since, not all of them again. 0 or LM_ENOMEM (copy
 * then as it was). */
int lm__graph_refresh(lm_graph *copy, const lm_graph *g);
/* The plan of a solve of g holding its first fixed nodes (node 0 at
 * least), as its nodes and edges are now. 0, LM_EINVAL (no edge, or
 * nothing to move), LM_ENOTFOUND (nodes not connected to the held
 * ones), LM_ENOMEM, LM_EEXTERNAL. */
int lm__graph_plan_new(lm__graph_plan **out, const lm_graph *g, size_t fixed);
void lm__graph_plan_free(lm__graph_plan *p);
/* lm_graph_optimize() with plan, made for g's nodes and edges as they
 * are and options' fixed nodes, or NULL; plan is taken (and freed),
 * and one of another shape ignored. The answer is the same bit for bit:
 * only when the work on the shape is done differs. report_chi2 0 leaves
 * the report's χ² before and after out (NAN), a pass over the edges, for
 * a caller that reads only its iterations and outliers. */
int lm__graph_optimize_planned(lm_graph *g, lm_graph_report *report,
			       const lm_graph_options *options, lm__graph_plan *plan,
			       int report_chi2);
/* The robust edges' weights of solved, a copy of g made earlier, into
 * g's first edges: a solve that holds some nodes leaves the weights of
 * the edges between them as the last solve that moved them made them,
 * so that its outliers are still counted. */
void lm__graph_take_weights(lm_graph *g, const lm_graph *solved);
/* The choice of up to tries of the candidates for a loop search from
 * pose ti, made as they come, by number (traj[j] is scan j's): each from
 * a different visit of the place (at least LOOP_GAP scans from the
 * others chosen), the oldest visits first and, within a visit, the pose
 * nearest ti, ties to the older. take() each candidate, in increasing
 * numbers, while it returns 1 (0: the choice is made); end() says how
 * many, in chosen[]. */
typedef struct lm__loop_chooser {
	size_t *chosen, tries, n;
	size_t from, first, best; /* the open visit's first and nearest */
	double bd;
	int open;
	const lm_pose *ti;
	const lm_stamped_pose *traj;
} lm__loop_chooser;

void lm__loop_chooser_start(lm__loop_chooser *c, size_t *chosen, size_t tries,
			    const lm_pose *ti, const lm_stamped_pose *traj);
int lm__loop_chooser_take(lm__loop_chooser *c, size_t j);
size_t lm__loop_chooser_end(lm__loop_chooser *c);

/* Information over parameters p given over parameters q, where
 * δq = D δp, D = diag(R(angle), 1): Dᵀ Ω D. */
void lm__reframe_info(double out[9], const double in[9], double angle);

/* A view from pose at of the map's scans idx[0..n-1]. */
int lm__local_view(lm_scan **out, const lm_map *map, const size_t *idx,
		   size_t nidx, const lm_pose *at, double max_range);
/* The same of scans[0..n_scans-1] at poses[]. */
int lm__view_of(lm_scan **out, const lm_scan *const *scans, const lm_pose *poses,
		size_t n_scans, const lm_pose *at, double max_range);

/* Whether a loop try whose least squares from the prediction answered
 * local (rc, its result) is followed by the whole search, the drift
 * calling for one: when it failed, or scored below least having found
 * something to pair (mapper-worker.c). */
int lm__loop_search_after(int rc, const lm_align_result *local, double least);

/* Loop closing (mapper-loops.c). Start and stop its state. */
/* The loop searches' aligner options, from the chain's: their own
 * windows, one thread (both the worker's and the chain's loop aligner). */
void lm__loop_align_options(lm_align_options *out, const lm_align_options *chain);
int lm__loops_init(lm_mapper *m);
void lm__loops_free(lm_mapper *m);
/* Scan i was placed: its chain edge, its drift, its loop search, and
 * what searches LOOP_LAG scans old found. 0 or LM_ENOMEM. */
int lm__loops_added(lm_mapper *m, size_t i);
/* Every search applied and the graph solved if anything is new. */
int lm__loops_finish(lm_mapper *m);
/* Scan i's pose in the solved map's frame as the loop searches predict
 * it: the chain's, carried by the fix when there is one. */
lm_pose lm__loop_predicted(const lm_mapper *m, size_t i);
/* The chain's drift from scan j to scan i into out, when cov[] holds
 * both from one start (1), else 0. */
int lm__loop_drift_between(double out[9], const lm_mapper *m, size_t j, size_t i);
/* The newest loop edge into the solved map puts scan i at g_i there:
 * the fix follows, and the drift counts from scan i. */
void lm__loop_refix(lm_mapper *m, size_t i, const lm_pose *g_i);

#endif
