/* A team of persistent threads for short parallel loops inside one call
 * (an alignment's starts and hypotheses, each some hundred
 * microseconds): a thread per loop would cost as much to start as the
 * work it takes. Not installed. */
#ifndef LM_TEAM_H
#define LM_TEAM_H

#include <stddef.h>

typedef struct lm__team lm__team;

/* Work item i of a loop; slot: 0 on the caller's thread, 1.. on the
 * helpers' (for per-thread scratch). */
typedef void (*lm__team_fn)(void *ctx, size_t i, unsigned slot);

/* A team of `helpers` threads beside the caller's, asleep until a loop
 * comes. 0 or LM_ENOMEM; helpers that cannot be started leave fewer
 * (the loops are done either way). */
int lm__team_new(lm__team **out, unsigned helpers);

/* Stops and joins the helpers (they are asleep: no loop is running);
 * NULL is ignored. */
void lm__team_free(lm__team *t);

/* The threads a loop runs on, the caller's included: 1 for NULL. */
unsigned lm__team_threads(const lm__team *t);

/* fn(ctx, i, slot) for each i in [0, n), once, the items handed out in
 * order to whichever thread is free, the caller's included; returns
 * when every item is done. NULL or a team without helpers: all on the
 * caller's thread, in order. fn must not call lm__team_for() on the
 * same team. */
void lm__team_for(lm__team *t, size_t n, lm__team_fn fn, void *ctx);

#endif
