/* The scan struct, shared by the modules that walk its arrays in hot
 * loops (histograms, alignment). Not installed. */
#ifndef LM_SCAN_PRIVATE_H
#define LM_SCAN_PRIVATE_H

#include "lasmap/scan.h"

struct lm_scan {
	size_t n;
	int polar;
	double start_angle; /* (rad) */
	double step;        /* (rad) */
	double max_range;   /* (m) */
	double *range;      /* raw readings (m) */
	unsigned char *status;
	lm_point *point;    /* current coordinates; NaN when invalid */
	lm_pose pose;
	double timestamp;
};

#endif
