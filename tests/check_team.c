/* The team of persistent helper threads (base/team.c): every item of
 * every loop runs once, on the caller's thread or a helper's, and the
 * loop returns only when all are done. */
#include "config.h"

#include <check.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>

#include "team.h"
#include "test-util.h"

typedef struct count_ctx {
	atomic_int *hits;
	atomic_int slots[8];
	int loop;
	int *seen;           /* the loop each item last ran in */
} count_ctx;

static void count_item(void *ctx, size_t i, unsigned slot)
{
	count_ctx *c = ctx;

	atomic_fetch_add(&c->hits[i], 1);
	c->seen[i] = c->loop;
	if (slot < 8)
		atomic_fetch_add(&c->slots[slot], 1);
	if (i % 7 == 0) {
		/* Some items take their time, so that the others go to
		 * whoever is free. */
		struct timespec ts = { 0, 20000 };

		nanosleep(&ts, NULL);
	}
}

/* Many short loops of varied sizes one after another (a helper that
 * wakes late must not run an item of the next loop with the last one's
 * function): each item once per loop, and done when the loop returns. */
START_TEST(test_every_item_once)
{
	unsigned helpers;

	for (helpers = 0; helpers <= 3; helpers++) {
		lm__team *t;
		count_ctx c = { 0 };
		atomic_int hits[64];
		int seen[64], loop;
		size_t i, n;
		int others = 0;

		ck_assert_int_eq(lm__team_new(&t, helpers), 0);
		ck_assert_uint_eq(lm__team_threads(t), helpers + 1);
		c.hits = hits;
		c.seen = seen;
		for (loop = 0; loop < 400; loop++) {
			n = (size_t)(loop % 13 == 0 ? 64 : loop % 5);
			for (i = 0; i < n; i++) {
				atomic_init(&hits[i], 0);
				seen[i] = -1;
			}
			c.loop = loop;
			lm__team_for(t, n, count_item, &c);
			for (i = 0; i < n; i++) {
				ck_assert_int_eq(atomic_load(&hits[i]), 1);
				ck_assert_int_eq(seen[i], loop);
			}
		}
		for (i = 1; i < 8; i++)
			others += atomic_load(&c.slots[i]);
		if (helpers == 0)
			ck_assert_int_eq(others, 0);
		lm__team_free(t);
	}
}
END_TEST

static void in_order(void *ctx, size_t i, unsigned slot)
{
	size_t *next = ctx;

	ck_assert_uint_eq(slot, 0);
	ck_assert_uint_eq(*next, i);
	(*next)++;
}

/* No team: every item on the caller's thread, in order; freeing NULL
 * is a no-op; a team is freed with its helpers asleep. */
START_TEST(test_without_a_team)
{
	lm__team *t;
	size_t next = 0;

	ck_assert_uint_eq(lm__team_threads(NULL), 1);
	lm__team_for(NULL, 9, in_order, &next);
	ck_assert_uint_eq(next, 9);
	lm__team_free(NULL);
	ck_assert_int_eq(lm__team_new(&t, 2), 0);
	next = 0;
	lm__team_for(t, 1, in_order, &next); /* one item: the caller's */
	ck_assert_uint_eq(next, 1);
	lm__team_for(t, 0, in_order, &next);
	ck_assert_uint_eq(next, 1);
	lm__team_free(t);
}
END_TEST

static Suite *team_suite(void)
{
	Suite *s = suite_create("team");
	TCase *tc = tcase_create("core");

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_every_item_once);
	tcase_add_test(tc, test_without_a_team);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(team_suite());
}
