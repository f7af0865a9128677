/* 2-D rigid transforms. */
#include "config.h"

#include <math.h>

#include "lasmap/errors.h"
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

int lm_pose_fuse(lm_pose *out, const lm_pose *a, const double ia[9],
		 const lm_pose *b, const double ib[9])
{
	double M[3][4], xa[3], xb[3], x[3];
	int r, c, k;

	if (!out || !a || !b || !ia || !ib)
		return lm_error_set(LM_EINVAL, "no poses or information given");
	xa[0] = a->x;
	xa[1] = a->y;
	xa[2] = a->theta;
	xb[0] = b->x;
	xb[1] = b->y;
	xb[2] = a->theta + lm_angle_wrap(b->theta - a->theta);
	for (r = 0; r < 3; r++) {
		M[r][3] = 0.0;
		for (c = 0; c < 3; c++) {
			M[r][c] = ia[3 * r + c] + ib[3 * r + c];
			M[r][3] += ia[3 * r + c] * xa[c] + ib[3 * r + c] * xb[c];
		}
	}
	/* Gaussian elimination with partial pivoting on the 3×3 system. */
	for (k = 0; k < 3; k++) {
		int p = k;

		for (r = k + 1; r < 3; r++)
			if (fabs(M[r][k]) > fabs(M[p][k]))
				p = r;
		if (!(fabs(M[p][k]) > 1e-300))
			return lm_error_set(LM_EINVAL, "the combined information is singular");
		if (p != k)
			for (c = 0; c < 4; c++) {
				double t = M[k][c];

				M[k][c] = M[p][c];
				M[p][c] = t;
			}
		for (r = k + 1; r < 3; r++) {
			double f = M[r][k] / M[k][k];

			for (c = k; c < 4; c++)
				M[r][c] -= f * M[k][c];
		}
	}
	for (r = 2; r >= 0; r--) {
		double v = M[r][3];

		for (c = r + 1; c < 3; c++)
			v -= M[r][c] * x[c];
		x[r] = v / M[r][r];
	}
	out->x = x[0];
	out->y = x[1];
	out->theta = lm_angle_wrap(x[2]);
	return 0;
}
