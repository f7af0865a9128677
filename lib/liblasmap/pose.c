/* 2-D rigid transforms. */
#include "config.h"

#include <math.h>

#include "lasmap/pose.h"

double lm_angle_wrap(double a)
{
	if (a > -M_PI && a <= M_PI)
		return a;
	a = fmod(a, 2.0 * M_PI);
	if (a <= -M_PI)
		a += 2.0 * M_PI;
	else if (a > M_PI)
		a -= 2.0 * M_PI;
	return a;
}

lm_pose lm_pose_compose(const lm_pose *a, const lm_pose *b)
{
	double c = cos(a->theta), s = sin(a->theta);
	lm_pose r;

	r.x = a->x + c * b->x - s * b->y;
	r.y = a->y + s * b->x + c * b->y;
	r.theta = lm_angle_wrap(a->theta + b->theta);
	return r;
}

lm_pose lm_pose_inverse(const lm_pose *a)
{
	double c = cos(a->theta), s = sin(a->theta);
	lm_pose r;

	r.x = -c * a->x - s * a->y;
	r.y = s * a->x - c * a->y;
	r.theta = lm_angle_wrap(-a->theta);
	return r;
}

lm_pose lm_pose_between(const lm_pose *a, const lm_pose *b)
{
	lm_pose inv = lm_pose_inverse(a);

	return lm_pose_compose(&inv, b);
}

lm_point lm_pose_apply(const lm_pose *p, lm_point q)
{
	double c = cos(p->theta), s = sin(p->theta);
	lm_point r;

	r.x = p->x + c * q.x - s * q.y;
	r.y = p->y + s * q.x + c * q.y;
	return r;
}
