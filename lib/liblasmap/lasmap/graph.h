/**
 * @file lasmap/graph.h
 * @brief 2-D pose graphs: poses tied by measured relative motions, and
 *        their least-squares optimization (loop closing).
 *
 * An edge from node a to node b says "b is at z in the frame of a", with
 * an information matrix over the three parameters (x, y, theta) of that
 * relative pose, as lm_align_result.information gives it. The optimizer
 * (Gauss–Newton, node 0 held fixed, or a first run of nodes) moves the poses to minimize the sum
 * of the edges' squared, information-weighted errors; edges marked robust
 * (loop closures, which can be wrong) are reweighted with a Cauchy kernel
 * so that a false one cannot tear the map. The linear systems are solved
 * by CHOLMOD's sparse Cholesky factorization (SuiteSparse), from the
 * poses as they are: a graph grown by a few nodes and edges since its
 * last optimization starts next to its optimum.
 */
#ifndef LASMAP_GRAPH_H
#define LASMAP_GRAPH_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/** Opaque pose graph. */
typedef struct lm_graph lm_graph;

/** Optimizer options. Initialise with LM_GRAPH_OPTIONS_INIT. */
typedef struct lm_graph_options {
	unsigned int version;      /**< LM_GRAPH_OPTIONS_VERSION */
	unsigned int iterations;   /**< Gauss–Newton iterations at most: 20 */
	/** Cauchy scale of robust edges, in units of their χ (the square root
	 *  of the information-weighted squared error): 3. */
	double robust_scale;
	/** Stop when no pose moves more than this (m, and rad): 1e-5. */
	double tolerance;
	/** Nodes 0 .. fixed_nodes - 1 are held where they are (node 0 always
	 *  is): 1. Holding a solved map and moving only what came since
	 *  costs a system as large as what came since, not as the graph. */
	size_t fixed_nodes;
	/** Also stop once a step lowered the cost (robust edges' Cauchy cost)
	 *  by less than this share of it; 0: only tolerance decides: 0. */
	double cost_tolerance;
} lm_graph_options;

#define LM_GRAPH_OPTIONS_VERSION 3
#define LM_GRAPH_OPTIONS_INIT { LM_GRAPH_OPTIONS_VERSION, 20, 3.0, 1e-5, 1, 0.0 }

/** What an optimization did. */
typedef struct lm_graph_report {
	unsigned int iterations; /**< iterations run */
	double chi2_before;      /**< Σ eᵀΩe over the edges, before (robust weights 1) */
	double chi2_after;       /**< the same, after */
	size_t bandwidth;        /**< half-bandwidth (in nodes) of the ordered system */
	size_t outliers;         /**< robust edges left with weight < 0.1 */
} lm_graph_report;

/**
 * A graph of @p nodes poses, all at the origin.
 * @return 0, LM_EINVAL (no nodes) or LM_ENOMEM
 */
LM_EXTERN(int) lm_graph_new(lm_graph **out, size_t nodes);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_graph_free(lm_graph *g);

/**
 * Add a node (numbered lm_graph_size() before the call) at pose @p p.
 * @return 0, LM_EINVAL (a non-finite pose) or LM_ENOMEM
 */
LM_EXTERN(int) lm_graph_add_node(lm_graph *g, const lm_pose *p);

/** Number of nodes. */
LM_EXTERN(size_t) lm_graph_size(const lm_graph *g);

/** Set the (initial) pose of node @p i. */
LM_EXTERN(int) lm_graph_set_pose(lm_graph *g, size_t i, const lm_pose *p);

/** The pose of node @p i. */
LM_EXTERN(lm_pose) lm_graph_pose(const lm_graph *g, size_t i);

/**
 * Add an edge: node @p b is at @p z in the frame of node @p a.
 * @param info row-major 3×3 information over z's (x, y, theta); must be
 *        symmetric positive semi-definite
 * @param robust nonzero for an edge that may be wrong (a loop closure)
 * @return 0, or LM_EINVAL (bad nodes, a == b, non-finite values)
 */
LM_EXTERN(int) lm_graph_add_edge(lm_graph *g, size_t a, size_t b, const lm_pose *z,
				 const double info[9], int robust);

/** Number of edges. */
LM_EXTERN(size_t) lm_graph_edges(const lm_graph *g);

/**
 * Optimize the poses (node 0 stays where it is).
 * @param report receives what happened (may be NULL)
 * @param options NULL for the defaults
 * @return 0; LM_EEMPTY when the graph has no edge; LM_ENOTFOUND when the
 *         nodes are not all connected to node 0; LM_EEXTERNAL when the
 *         linear system cannot be solved, or when CHOLMOD (opened on the
 *         first solve) cannot be opened: the detail names it
 */
LM_EXTERN(int) lm_graph_optimize(lm_graph *g, lm_graph_report *report,
				 const lm_graph_options *options);

LM_END_DECL

#endif
