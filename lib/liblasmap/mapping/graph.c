/* Pose-graph optimization: Gauss–Newton, node 0 fixed, each step solved
 * by CHOLMOD's sparse Cholesky factorization (SuiteSparse, opened on the
 * first solve: lazy-cholmod.h). */
#include "config.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/graph.h"
#include "lasmap/pose.h"
#include "lazy-cholmod.h"
#include "mapper-private.h"

typedef struct edge {
	size_t a, b;
	lm_pose z;
	double info[9];
	int robust;
	double w;
} edge;

struct lm_graph {
	size_t n, ncap;
	lm_pose *x;
	edge *e;
	size_t ne, cap;
};

int lm_graph_new(lm_graph **out, size_t nodes)
{
	lm_graph *g;

	if (!out || nodes == 0)
		return lm_error_set(LM_EINVAL, "a graph needs nodes");
	g = calloc(1, sizeof(*g));
	if (!g || !(g->x = calloc(nodes, sizeof(*g->x)))) {
		free(g);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	g->n = g->ncap = nodes;
	*out = g;
	return 0;
}

void lm_graph_free(lm_graph *g)
{
	if (!g)
		return;
	free(g->x);
	free(g->e);
	free(g);
}

int lm__graph_copy(lm_graph **out, const lm_graph *g)
{
	lm_graph *c = calloc(1, sizeof(*c));

	if (!c)
		return lm_error_set(LM_ENOMEM, "out of memory");
	c->x = malloc(g->n * sizeof(*c->x));
	c->e = malloc((g->ne ? g->ne : 1) * sizeof(*c->e));
	if (!c->x || !c->e) {
		lm_graph_free(c);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	memcpy(c->x, g->x, g->n * sizeof(*c->x));
	memcpy(c->e, g->e, g->ne * sizeof(*c->e));
	c->n = c->ncap = g->n;
	c->ne = c->cap = g->ne;
	*out = c;
	return 0;
}

/* *p, an array of *cap items of size bytes, made room for need of them
 * (twice the room at least, as a graph grows by a few each time). */
static int room(void **p, size_t *cap, size_t need, size_t size)
{
	size_t c = 2 * *cap > need ? 2 * *cap : need;
	void *q;

	if (*cap >= need)
		return 0;
	if (!(q = realloc(*p, c * size)))
		return lm_error_set(LM_ENOMEM, "out of memory");
	*p = q;
	*cap = c;
	return 0;
}

int lm__graph_refresh(lm_graph *copy, const lm_graph *g)
{
	void *x = copy->x, *e = copy->e;
	int rc;

	rc = room(&x, &copy->ncap, g->n, sizeof(*copy->x));
	copy->x = x;
	if (rc < 0 || (rc = room(&e, &copy->cap, g->ne, sizeof(*copy->e))) < 0)
		return rc;
	copy->e = e;
	memcpy(copy->x, g->x, g->n * sizeof(*copy->x));
	memcpy(copy->e + copy->ne, g->e + copy->ne, (g->ne - copy->ne) * sizeof(*copy->e));
	copy->n = g->n;
	copy->ne = g->ne;
	return 0;
}

size_t lm_graph_size(const lm_graph *g) { return g->n; }

void lm__graph_take_weights(lm_graph *g, const lm_graph *solved)
{
	size_t k, n = g->ne < solved->ne ? g->ne : solved->ne;

	for (k = 0; k < n; k++)
		g->e[k].w = solved->e[k].w;
}

int lm_graph_add_node(lm_graph *g, const lm_pose *p)
{
	if (!g || !p || !isfinite(p->x) || !isfinite(p->y) || !isfinite(p->theta))
		return lm_error_set(LM_EINVAL, "no graph or a non-finite pose");
	if (g->n == g->ncap) {
		size_t cap = 2 * g->ncap;
		lm_pose *q = realloc(g->x, cap * sizeof(*q));

		if (!q)
			return lm_error_set(LM_ENOMEM, "out of memory");
		g->x = q;
		g->ncap = cap;
	}
	g->x[g->n++] = *p;
	return 0;
}
size_t lm_graph_edges(const lm_graph *g) { return g->ne; }

int lm_graph_set_pose(lm_graph *g, size_t i, const lm_pose *p)
{
	if (!g || !p || i >= g->n || !isfinite(p->x) || !isfinite(p->y) ||
	    !isfinite(p->theta))
		return lm_error_set(LM_EINVAL, "no node %zu or a non-finite pose", i);
	g->x[i] = *p;
	return 0;
}

lm_pose lm_graph_pose(const lm_graph *g, size_t i)
{
	lm_pose z = { NAN, NAN, NAN };

	return i < g->n ? g->x[i] : z;
}

int lm_graph_add_edge(lm_graph *g, size_t a, size_t b, const lm_pose *z,
		      const double info[9], int robust)
{
	edge *e;
	int k;

	if (!g || !z || !info || a >= g->n || b >= g->n || a == b)
		return lm_error_set(LM_EINVAL, "an edge joins two different nodes");
	if (!isfinite(z->x) || !isfinite(z->y) || !isfinite(z->theta))
		return lm_error_set(LM_EINVAL, "edge %zu-%zu: the motion is not finite", a, b);
	for (k = 0; k < 9; k++)
		if (!isfinite(info[k]))
			return lm_error_set(LM_EINVAL, "edge %zu-%zu: information not finite", a, b);
	if (g->ne == g->cap) {
		size_t cap = g->cap ? 2 * g->cap : 256;
		edge *ne = realloc(g->e, cap * sizeof(*ne));

		if (!ne)
			return lm_error_set(LM_ENOMEM, "out of memory");
		g->e = ne;
		g->cap = cap;
	}
	e = &g->e[g->ne++];
	e->a = a;
	e->b = b;
	e->z = *z;
	/* Keep it symmetric whatever rounding did to the caller's. */
	for (k = 0; k < 9; k++)
		e->info[k] = 0.5 * (info[k] + info[3 * (k % 3) + k / 3]);
	e->robust = robust;
	e->w = 1.0;
	return 0;
}

/* The error of an edge (b's pose in a's frame less z) and its Jacobians
 * over a's and b's parameters. */
static void residual(const lm_graph *g, const edge *e, double r[3], double Ja[3][3],
		     double Jb[3][3])
{
	const lm_pose *pa = &g->x[e->a], *pb = &g->x[e->b];
	double c = cos(pa->theta), s = sin(pa->theta);
	double dx = pb->x - pa->x, dy = pb->y - pa->y;

	r[0] = c * dx + s * dy - e->z.x;
	r[1] = -s * dx + c * dy - e->z.y;
	r[2] = lm_angle_wrap(pb->theta - pa->theta - e->z.theta);
	if (!Ja)
		return;
	Ja[0][0] = -c; Ja[0][1] = -s; Ja[0][2] = -s * dx + c * dy;
	Ja[1][0] = s;  Ja[1][1] = -c; Ja[1][2] = -c * dx - s * dy;
	Ja[2][0] = 0;  Ja[2][1] = 0;  Ja[2][2] = -1;
	Jb[0][0] = c;  Jb[0][1] = s;  Jb[0][2] = 0;
	Jb[1][0] = -s; Jb[1][1] = c;  Jb[1][2] = 0;
	Jb[2][0] = 0;  Jb[2][1] = 0;  Jb[2][2] = 1;
}

/* Which entries of residual()'s Jacobians (over a's parameters, then
 * b's: [which][row][column]) are not zero by their form. */
static const unsigned char NZ[2][3][3] = {
	{ { 1, 1, 1 }, { 1, 1, 1 }, { 0, 0, 1 } },
	{ { 1, 1, 0 }, { 1, 1, 0 }, { 0, 0, 1 } },
};

static double chi2(const edge *e, const double r[3])
{
	double v = 0.0;
	int i, j;

	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++)
			v += r[i] * e->info[3 * i + j] * r[j];
	return v > 0.0 ? v : 0.0;
}

/* An edge's χ² where the poses are. */
static double edge_chi2(const lm_graph *g, const edge *e)
{
	double r[3];

	residual(g, e, r, NULL, NULL);
	return chi2(e, r);
}

/* Reverse Cuthill–McKee over nodes nf..n-1 (nodes 0..nf-1 are fixed and
 * not unknowns): pos[node] = its place among the unknowns. Also checks
 * that every node is connected to node 0 (or to a fixed node). */
static int order_nodes(const lm_graph *g, size_t nf, size_t *pos, size_t *half_band)
{
	size_t n = g->n, *deg, *start, *adj, *fill, *queue, *order, i, k, head, tail, m;
	unsigned char *seen;
	int rc = 0;

	deg = calloc(n + 1, sizeof(*deg));
	start = calloc(n + 1, sizeof(*start));
	adj = malloc((2 * g->ne + 1) * sizeof(*adj));
	fill = malloc((n + 1) * sizeof(*fill));
	queue = malloc((n + 1) * sizeof(*queue));
	order = malloc((n + 1) * sizeof(*order));
	seen = calloc(n + 1, 1);
	if (!deg || !start || !adj || !fill || !queue || !order || !seen) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto out;
	}
	for (k = 0; k < g->ne; k++) {
		deg[g->e[k].a]++;
		deg[g->e[k].b]++;
	}
	for (i = 0; i < n; i++)
		start[i + 1] = start[i] + deg[i];
	memcpy(fill, start, n * sizeof(*fill));
	for (k = 0; k < g->ne; k++) {
		adj[fill[g->e[k].a]++] = g->e[k].b;
		adj[fill[g->e[k].b]++] = g->e[k].a;
	}
	/* Connected to the fixed nodes? */
	head = tail = 0;
	for (i = 0; i < nf; i++) {
		queue[tail++] = i;
		seen[i] = 1;
	}
	while (head < tail) {
		size_t u = queue[head++];

		for (k = start[u]; k < start[u + 1]; k++)
			if (!seen[adj[k]]) {
				seen[adj[k]] = 1;
				queue[tail++] = adj[k];
			}
	}
	if (tail != n) {
		rc = lm_error_set(LM_ENOTFOUND, "%zu nodes are not connected to node 0",
				  n - tail);
		goto out;
	}
	/* Cuthill–McKee from low-degree nodes, neighbours by degree. */
	memset(seen, 0, n);
	memset(seen, 1, nf);
	m = 0;
	while (m < n - nf) {
		size_t s = 0, best = (size_t)-1;

		for (i = nf; i < n; i++)
			if (!seen[i] && deg[i] < best) {
				best = deg[i];
				s = i;
			}
		head = tail = 0;
		queue[tail++] = s;
		seen[s] = 1;
		while (head < tail) {
			size_t u = queue[head++], first = tail;

			order[m++] = u;
			for (k = start[u]; k < start[u + 1]; k++)
				if (!seen[adj[k]]) {
					seen[adj[k]] = 1;
					queue[tail++] = adj[k];
				}
			/* Insertion sort of the newcomers by degree. */
			for (i = first + 1; i < tail; i++) {
				size_t v = queue[i], j = i;

				while (j > first && deg[queue[j - 1]] > deg[v]) {
					queue[j] = queue[j - 1];
					j--;
				}
				queue[j] = v;
			}
		}
	}
	for (i = 0; i < m; i++)
		pos[order[i]] = m - 1 - i; /* reversed */
	*half_band = 0;
	for (k = 0; k < g->ne; k++) {
		size_t a = g->e[k].a, b = g->e[k].b, d;

		if (a < nf || b < nf)
			continue;
		d = pos[a] > pos[b] ? pos[a] - pos[b] : pos[b] - pos[a];
		if (d > *half_band)
			*half_band = d;
	}
out:
	free(deg);
	free(start);
	free(adj);
	free(fill);
	free(queue);
	free(order);
	free(seen);
	return rc;
}

/* A Gauss–Newton step moving no pose more than this (m, rad) leaves the
 * next iteration's system close enough to this one's to reuse its
 * factorization. */
#define LM__GRAPH_REFACTOR_STEP 0.05

/* The normal equations of one iteration, lower triangle, in a CHOLMOD
 * matrix whose pattern comes from the edges (make_pattern()): each entry
 * is added straight into its slot, in the order the edges give them, the
 * slots found in the first iteration and kept (the pattern is the same in
 * every iteration: the edges do not change). The sums are those
 * cholmod_triplet_to_sparse() made of the same entries as triplets,
 * without the triplets' sort. Lower, not upper: the simplicial
 * factorization transposes an upper matrix twice and a lower one once. */
typedef struct filler {
	cholmod_sparse *A;
	int *nbr;          /* nbr[start[q]..start[q]+count[q]): the unknowns
			    * after q that an edge joins to q, ascending */
	int *start, *count;
	int *slot;         /* slot[k]: where the k-th entry goes in A->x */
	int known;         /* 1 once slot[] is filled */
	size_t k;
} filler;

static void filler_free(filler *f, cholmod_common *cc)
{
	lm__cholmod.free_sparse(&f->A, cc);
	free(f->nbr);
	free(f->start);
	free(f->count);
	free(f->slot);
}

/* The unknowns' blocks (pos[node] each) and the pairs the edges join:
 * every diagonal block, each joined pair's block below it, columns
 * sorted, the values zero. 0 or LM_ENOMEM. */
static int make_pattern(filler *f, const lm_graph *g, size_t nf, const size_t *pos,
			size_t N, cholmod_common *cc)
{
	size_t nb = N / 3, k, q, nnz = 0;
	int *fill = NULL, *Ap, *Ai, c;

	f->start = calloc(nb + 1, sizeof(*f->start));
	f->count = calloc(nb + 1, sizeof(*f->count));
	f->nbr = malloc((g->ne ? g->ne : 1) * sizeof(*f->nbr));
	f->slot = malloc((21 * g->ne + N) * sizeof(*f->slot));
	fill = malloc((nb + 1) * sizeof(*fill));
	if (!f->start || !f->count || !f->nbr || !f->slot || !fill) {
		free(fill);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	for (k = 0; k < g->ne; k++) {
		const edge *e = &g->e[k];

		if (e->a >= nf && e->b >= nf && pos[e->a] != pos[e->b])
			f->start[(pos[e->a] < pos[e->b] ? pos[e->a] : pos[e->b]) + 1]++;
	}
	for (q = 0; q < nb; q++)
		f->start[q + 1] += f->start[q];
	memcpy(fill, f->start, nb * sizeof(*fill));
	for (k = 0; k < g->ne; k++) {
		const edge *e = &g->e[k];
		size_t lo, hi;

		if (e->a < nf || e->b < nf || pos[e->a] == pos[e->b])
			continue;
		lo = pos[e->a] < pos[e->b] ? pos[e->a] : pos[e->b];
		hi = pos[e->a] < pos[e->b] ? pos[e->b] : pos[e->a];
		f->nbr[fill[lo]++] = (int)hi;
	}
	free(fill);
	/* Each list sorted (a handful of neighbours), repeats dropped. */
	for (q = 0; q < nb; q++) {
		int *l = f->nbr + f->start[q], n = f->start[q + 1] - f->start[q], i, m = 0;

		for (i = 1; i < n; i++) {
			int v = l[i], j = i;

			while (j > 0 && l[j - 1] > v) {
				l[j] = l[j - 1];
				j--;
			}
			l[j] = v;
		}
		for (i = 0; i < n; i++)
			if (m == 0 || l[m - 1] != l[i])
				l[m++] = l[i];
		f->count[q] = m;
		nnz += 6 + 9 * (size_t)m;
	}
	f->A = lm__cholmod.allocate_sparse(N, N, nnz, 1, 1, -1, CHOLMOD_REAL, cc);
	if (!f->A)
		return lm_error_set(LM_ENOMEM, "out of memory");
	Ap = f->A->p;
	Ai = f->A->i;
	Ap[0] = 0;
	for (q = 0; q < nb; q++)
		for (c = 0; c < 3; c++) {
			int col = 3 * (int)q + c, p = Ap[col], i, r;

			for (r = col; r < 3 * (int)q + 3; r++)
				Ai[p++] = r;
			for (i = 0; i < f->count[q]; i++)
				for (r = 0; r < 3; r++)
					Ai[p++] = 3 * f->nbr[f->start[q] + i] + r;
			Ap[col + 1] = p;
		}
	memset(f->A->x, 0, nnz * sizeof(double));
	return 0;
}

/* The factor's analysis under a fill-reducing order of the unknowns'
 * blocks: AMD over the nodes (the pattern make_pattern() found), each
 * node's three unknowns kept together. CHOLMOD's own analysis runs AMD
 * over the 3N unknowns, a pattern nine times the size, to find the same
 * blocks as supervariables: its order breaks ties otherwise, but its
 * factor is as sparse (the kits, the sim, the office runs), for over
 * twice the ordering's work. NULL when out of memory (cc->status says
 * so). */
static cholmod_factor *analyze_blocks(const filler *f, size_t N, cholmod_common *cc)
{
	size_t nb = N / 3, q, nnz = nb;
	cholmod_sparse *P;
	cholmod_factor *L = NULL;
	int *perm = malloc((N ? N : 1) * sizeof(*perm)), *Pp, *Pi, p = 0, i;

	for (q = 0; q < nb; q++)
		nnz += (size_t)f->count[q];
	P = lm__cholmod.allocate_sparse(nb, nb, nnz, 1, 1, -1, CHOLMOD_PATTERN, cc);
	if (!perm || !P) {
		cc->status = CHOLMOD_OUT_OF_MEMORY;
		goto out;
	}
	Pp = P->p;
	Pi = P->i;
	for (q = 0; q < nb; q++) {
		Pp[q] = p;
		Pi[p++] = (int)q;
		for (i = 0; i < f->count[q]; i++)
			Pi[p++] = f->nbr[f->start[q] + i];
	}
	Pp[nb] = p;
	if (!lm__cholmod.amd(P, NULL, 0, perm, cc))
		goto out;
	/* Spread over the unknowns, from the last block down: perm[0..nb)
	 * is read before it is overwritten. */
	for (q = nb; q-- > 0;) {
		int b = perm[q];

		perm[3 * q] = 3 * b;
		perm[3 * q + 1] = 3 * b + 1;
		perm[3 * q + 2] = 3 * b + 2;
	}
	cc->nmethods = 1;
	cc->method[0].ordering = CHOLMOD_GIVEN;
	L = lm__cholmod.analyze_p(f->A, perm, NULL, 0, cc);
out:
	lm__cholmod.free_sparse(&P, cc);
	free(perm);
	return L;
}

/* Where entry (i, j), i ≥ j, lies in A->x. */
__attribute__((noinline)) static int slot_of(const filler *f, size_t i, size_t j)
{
	const int *Ap = f->A->p, *l = f->nbr + f->start[j / 3];
	int lo = 0, hi = f->count[j / 3] - 1, P = (int)(i / 3);

	if (i / 3 == j / 3)
		return Ap[j] + (int)(i - j);
	while (lo < hi) {
		int mid = lo + (hi - lo) / 2;

		if (l[mid] < P)
			lo = mid + 1;
		else
			hi = mid;
	}
	return Ap[j] + (int)(3 - j % 3) + 3 * lo + (int)(i % 3);
}

/* Entry (i, j) or (j, i), the k-th of the iteration, adds v. Inline: it
 * is called for every entry of every edge. */
static inline void add_entry(filler *f, size_t i, size_t j, double v)
{
	size_t k = f->k++;

	if (!f->known)
		f->slot[k] = i < j ? slot_of(f, j, i) : slot_of(f, i, j);
	((double *)f->A->x)[f->slot[k]] += v;
}

/* What a solve needs of the graph's shape alone (its nodes, its edges'
 * ends, the nodes held), not of its poses: the unknowns' places, the
 * normal equations' pattern, the factor's analysis. */
struct lm__graph_plan {
	size_t n, ne, nf, N, hb;
	size_t *pos;
	int started; /* cc is CHOLMOD's, to finish */
	cholmod_common cc;
	filler f;
	cholmod_factor *L;
	cholmod_dense *B;
};

void lm__graph_plan_free(lm__graph_plan *p)
{
	if (!p)
		return;
	if (p->started) {
		lm__cholmod.free_factor(&p->L, &p->cc);
		filler_free(&p->f, &p->cc);
		lm__cholmod.free_dense(&p->B, &p->cc);
		lm__cholmod.finish(&p->cc);
	}
	free(p->pos);
	free(p);
}

/* The plan of a graph with edges, more nodes than nf, nf ≥ 1. */
static int plan_make(lm__graph_plan **out, const lm_graph *g, size_t nf)
{
	lm__graph_plan *p;
	int rc;

	if (3 * g->n > (size_t)INT_MAX / 8 || g->ne > (size_t)INT_MAX / 64)
		return lm_error_set(LM_EINVAL, "the pose graph is too large");
	if (!(p = calloc(1, sizeof(*p))) || !(p->pos = malloc(g->n * sizeof(*p->pos)))) {
		free(p);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	p->n = g->n;
	p->ne = g->ne;
	p->nf = nf;
	p->N = 3 * (g->n - nf);
	/* The ordering is kept for the report's bandwidth; CHOLMOD orders the
	 * factorization itself (AMD), so loops across the whole run cost
	 * fill, not a band as wide as the run. */
	if ((rc = order_nodes(g, nf, p->pos, &p->hb)) < 0 || (rc = lm__cholmod_load()) < 0)
		goto fail;
	lm__cholmod.start(&p->cc);
	p->started = 1;
	p->cc.print = 0;
	p->cc.error_handler = NULL;
	/* A pose graph's factor is thin (a chain with loops): the supernodal
	 * method's dense blocks are tiny, and the threaded BLAS under them
	 * spins on a busy machine (seconds for 4,000 nodes); the simplicial
	 * one does the same work in milliseconds. */
	p->cc.supernodal = CHOLMOD_SIMPLICIAL;
	p->B = lm__cholmod.zeros(p->N, 1, CHOLMOD_REAL, &p->cc);
	if (!p->B) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto fail;
	}
	if ((rc = make_pattern(&p->f, g, nf, p->pos, p->N, &p->cc)) < 0)
		goto fail;
	if (!(p->L = analyze_blocks(&p->f, p->N, &p->cc))) {
		rc = p->cc.status == CHOLMOD_OUT_OF_MEMORY ?
			lm_error_set(LM_ENOMEM, "out of memory") :
			lm_error_set(LM_EEXTERNAL, "the pose graph's analysis failed (CHOLMOD %d)",
				     p->cc.status);
		goto fail;
	}
	*out = p;
	return 0;
fail:
	lm__graph_plan_free(p);
	return rc;
}

int lm__graph_plan_new(lm__graph_plan **out, const lm_graph *g, size_t fixed)
{
	size_t nf = fixed > 1 ? fixed : 1;

	if (!out || !g || g->ne == 0 || g->n <= nf)
		return lm_error_set(LM_EINVAL, "no graph to plan a solve of");
	return plan_make(out, g, nf);
}

int lm_graph_optimize(lm_graph *g, lm_graph_report *report,
		      const lm_graph_options *options)
{
	return lm__graph_optimize_planned(g, report, options, NULL, 1);
}

int lm__graph_optimize_planned(lm_graph *g, lm_graph_report *report,
			       const lm_graph_options *options, lm__graph_plan *plan,
			       int report_chi2)
{
	static const lm_graph_options defaults = LM_GRAPH_OPTIONS_INIT;
	lm_graph_report rep = { 0 };
	size_t *pos, N, k, nf;
	double *rhs, *chi0 = NULL;
	cholmod_common *cc;
	filler *f;
	cholmod_factor *L;
	cholmod_dense *B;
	unsigned int it;
	double last_step = INFINITY, last_cost = INFINITY;
	int rc = 0, want_cost, factored = 0;

	if (!g) {
		lm__graph_plan_free(plan);
		return lm_error_set(LM_EINVAL, "no graph given");
	}
	if (!options)
		options = &defaults;
	if (options->version != LM_GRAPH_OPTIONS_VERSION || !(options->robust_scale > 0.0) ||
	    !(options->cost_tolerance >= 0.0)) {
		lm__graph_plan_free(plan);
		return lm_error_set(LM_EINVAL, "bad graph options");
	}
	nf = options->fixed_nodes > 1 ? options->fixed_nodes : 1;
	/* A plan of another shape is no use. */
	if (plan && (plan->n != g->n || plan->ne != g->ne || plan->nf != nf)) {
		lm__graph_plan_free(plan);
		plan = NULL;
	}
	if (g->ne == 0)
		return lm_error_set(LM_EEMPTY, "the graph has no edge");
	/* The cost is summed only for a cost tolerance: a log per edge. */
	want_cost = options->cost_tolerance > 0.0;
	if (g->n <= nf) {
		if (report)
			*report = rep; /* nothing to move: nothing done */
		return 0;
	}
	if (!plan && (rc = plan_make(&plan, g, nf)) < 0)
		return rc;
	pos = plan->pos;
	N = plan->N;
	cc = &plan->cc;
	f = &plan->f;
	L = plan->L;
	B = plan->B;
	rhs = B->x;
	/* Each edge's χ² where the poses start: the first iteration finds
	 * those of the edges it moves (their residuals are its own), the
	 * held edges' are kept for the report's after, as held they stay. */
	if (report_chi2 && !(chi0 = malloc(g->ne * sizeof(*chi0)))) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto out;
	}
	if (chi0 && options->iterations == 0)
		for (k = 0; k < g->ne; k++)
			chi0[k] = edge_chi2(g, &g->e[k]);
	for (it = 0; it < options->iterations; it++) {
		double step = 0.0, *diag = NULL, cost = 0.0;
		cholmod_sparse *A = f->A;
		cholmod_dense *X;
		/* After a small step the system barely changed: the last
		 * factorization, with the new gradient, gives nearly the same
		 * step (and the same answer once the steps stop). */
		int refactor = !factored || last_step > LM__GRAPH_REFACTOR_STEP;

		f->k = 0;
		memset(rhs, 0, N * sizeof(*rhs));
		if (refactor) {
			if (f->known)
				memset(A->x, 0, A->nzmax * sizeof(double));
			diag = calloc(N, sizeof(*diag));
			if (!diag) {
				rc = lm_error_set(LM_ENOMEM, "out of memory");
				goto out;
			}
		}
		for (k = 0; k < g->ne; k++) {
			edge *e = &g->e[k];
			double r[3], Ja[3][3], Jb[3][3], WJ[2][3][3], Wr[3];
			const double (*J[2])[3] = { (const double (*)[3])Ja, (const double (*)[3])Jb };
			size_t node[2] = { e->a, e->b };
			int s, t, i, j, l;

			if (e->a < nf && e->b < nf) {
				if (it == 0 && chi0)
					chi0[k] = edge_chi2(g, e);
				continue; /* held at both ends: nothing to move */
			}
			residual(g, e, r, Ja, Jb);
			if (e->robust) {
				double q = chi2(e, r), c = options->robust_scale;

				if (it == 0 && chi0)
					chi0[k] = q;
				e->w = 1.0 / (1.0 + q / (c * c));
				if (want_cost)
					cost += c * c * log1p(q / (c * c));
			} else if (want_cost || (it == 0 && chi0)) {
				double q = chi2(e, r);

				if (it == 0 && chi0)
					chi0[k] = q;
				cost += q;
			}
			/* Ω r and Ω J, weighted. A product with an entry of J that is
			 * zero by its form (NZ) is left out of its sum: adding it
			 * adds nothing (the entries are finite). */
#pragma GCC unroll 3
			for (i = 0; i < 3; i++) {
				Wr[i] = 0.0;
#pragma GCC unroll 3
				for (l = 0; l < 3; l++)
					Wr[i] += e->w * e->info[3 * i + l] * r[l];
#pragma GCC unroll 2
				for (s = 0; refactor && s < 2; s++)
#pragma GCC unroll 3
					for (j = 0; j < 3; j++) {
						WJ[s][i][j] = 0.0;
#pragma GCC unroll 3
						for (l = 0; l < 3; l++)
							if (NZ[s][l][j])
								WJ[s][i][j] += e->w * e->info[3 * i + l] * J[s][l][j];
					}
			}
			/* Every ordered pair of blocks, the upper triangle only:
			 * each unordered pair of unknowns is added once. */
#pragma GCC unroll 2
			for (s = 0; s < 2; s++) {
				if (node[s] < nf)
					continue;
#pragma GCC unroll 3
				for (i = 0; i < 3; i++) {
					size_t vi = 3 * pos[node[s]] + (size_t)i;

#pragma GCC unroll 3
					for (l = 0; l < 3; l++)
						if (NZ[s][l][i])
							rhs[vi] -= J[s][l][i] * Wr[l];
#pragma GCC unroll 2
					for (t = 0; refactor && t < 2; t++) {
						if (node[t] < nf)
							continue;
#pragma GCC unroll 3
						for (j = 0; j < 3; j++) {
							size_t vj = 3 * pos[node[t]] + (size_t)j;
							double h = 0.0;

							if (vi > vj)
								continue;
#pragma GCC unroll 3
							for (l = 0; l < 3; l++)
								if (NZ[s][l][i])
									h += J[s][l][i] * WJ[t][l][j];
							if (vi == vj)
								diag[vi] += h;
							else
								add_entry(f, vi, vj, h);
						}
					}
				}
			}
		}
		if (it == 0 && chi0)
			for (k = 0; k < g->ne; k++)
				rep.chi2_before += chi0[k];
		/* The cost where the last step left the poses. */
		if (want_cost && it > 0 && last_cost - cost < options->cost_tolerance * last_cost) {
			free(diag);
			break;
		}
		last_cost = cost;
		/* A touch of damping keeps a barely constrained direction from
		 * making the system singular. */
		for (k = 0; refactor && k < N; k++)
			add_entry(f, k, k, diag[k] + 1e-9 * (1.0 + fabs(diag[k])));
		free(diag);
		if (refactor) {
			f->known = 1;
			factored = 1;
			if (!lm__cholmod.factorize(A, L, cc) || cc->status < 0 || L->minor < L->n) {
				rc = cc->status == CHOLMOD_OUT_OF_MEMORY ?
					lm_error_set(LM_ENOMEM, "out of memory") :
					lm_error_set(LM_EEXTERNAL,
						     "the pose graph's system is not positive definite "
						     "(CHOLMOD %d)", cc->status);
				goto out;
			}
		}
		X = lm__cholmod.solve(CHOLMOD_A, L, B, cc);
		if (!X) {
			rc = lm_error_set(LM_ENOMEM, "out of memory");
			goto out;
		}
		for (k = nf; k < g->n; k++) {
			const double *d = (const double *)X->x + 3 * pos[k];

			g->x[k].x += d[0];
			g->x[k].y += d[1];
			g->x[k].theta = lm_angle_wrap(g->x[k].theta + d[2]);
			step = fmax(step, fmax(fabs(d[0]), fmax(fabs(d[1]), fabs(d[2]))));
		}
		lm__cholmod.free_dense(&X, cc);
		rep.iterations = it + 1;
		last_step = step;
		if (step < options->tolerance)
			break;
	}
	if (chi0 && options->iterations == 0)
		for (k = 0; k < g->ne; k++)
			rep.chi2_before += chi0[k];
	for (k = 0; k < g->ne; k++) {
		const edge *e = &g->e[k];

		if (chi0)
			rep.chi2_after += e->a < nf && e->b < nf ? chi0[k] : edge_chi2(g, e);
		if (e->robust && e->w < 0.1)
			rep.outliers++;
	}
	if (!chi0)
		rep.chi2_before = rep.chi2_after = NAN;
	rep.bandwidth = plan->hb;
	if (report)
		*report = rep;
out:
	lm__graph_plan_free(plan);
	free(chi0);
	return rc;
}
