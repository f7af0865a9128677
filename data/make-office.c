/*
 * Draws the demo world data/office.pgm + data/office.yaml: an office
 * floor of 20 m x 15 m at 5 cm per pixel, in the ROS map_server
 * convention (0 occupied, 254 free, 205 unknown). Three rooms south of a
 * corridor, four north of it, doors, desks, cabinets, a rotated meeting
 * table, round pillars and a slanted wall, so that alignment has more than
 * two wall directions to work with. Deterministic: the same bytes on every
 * run (tests/office-world.sh checks the committed files against it).
 *
 *   make-office OUTDIR
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RES 0.05
#define W 400
#define H 300

enum { OCC = 0, UNKNOWN = 205, FREE = 254 };

static unsigned char img[H][W];

/* Centre of pixel (col, row) in metres; row 0 is the top of the image. */
static double px(int col)
{
	return (col + 0.5) * RES;
}

static double py(int row)
{
	return (H - row - 0.5) * RES;
}

static void rect(double x0, double y0, double x1, double y1, int v)
{
	int r, c;

	for (r = 0; r < H; r++)
		for (c = 0; c < W; c++)
			if (px(c) >= x0 && px(c) < x1 && py(r) >= y0 && py(r) < y1)
				img[r][c] = (unsigned char)v;
}

/* A w x h rectangle centred on (cx, cy), turned by deg degrees. */
static void turned_rect(double cx, double cy, double w, double h, double deg)
{
	double a = deg * M_PI / 180.0, c = cos(a), s = sin(a);
	int r, k;

	for (r = 0; r < H; r++)
		for (k = 0; k < W; k++) {
			double dx = px(k) - cx, dy = py(r) - cy;
			double u = c * dx + s * dy, v = -s * dx + c * dy;

			if (fabs(u) <= w / 2 && fabs(v) <= h / 2)
				img[r][k] = OCC;
		}
}

static void disc(double cx, double cy, double radius)
{
	int r, c;

	for (r = 0; r < H; r++)
		for (c = 0; c < W; c++)
			if (hypot(px(c) - cx, py(r) - cy) <= radius)
				img[r][c] = OCC;
}

/* A wall of the given thickness from (x0, y0) to (x1, y1). */
static void segment(double x0, double y0, double x1, double y1, double thick)
{
	double ex = x1 - x0, ey = y1 - y0, len2 = ex * ex + ey * ey;
	int r, c;

	for (r = 0; r < H; r++)
		for (c = 0; c < W; c++) {
			double t = ((px(c) - x0) * ex + (py(r) - y0) * ey) / len2;

			t = t < 0 ? 0 : t > 1 ? 1 : t;
			if (hypot(px(c) - (x0 + t * ex), py(r) - (y0 + t * ey)) <= thick / 2)
				img[r][c] = OCC;
		}
}

/* Pixels beyond the line (x0, y0)-(x1, y1), on its left, become v. */
static void beyond(double x0, double y0, double x1, double y1, int v)
{
	int r, c;

	for (r = 0; r < H; r++)
		for (c = 0; c < W; c++)
			if ((x1 - x0) * (py(r) - y0) - (y1 - y0) * (px(c) - x0) > 0 &&
			    img[r][c] == FREE)
				img[r][c] = (unsigned char)v;
}

/* A horizontal wall at y0..y1 from x0 to x1 with door gaps [d, d + 0.9). */
static void hwall(double y0, double y1, double x0, double x1, const double *doors,
		  int n)
{
	double x = x0;
	int i;

	for (i = 0; i < n; i++) {
		rect(x, y0, doors[i], y1, OCC);
		x = doors[i] + 0.9;
	}
	rect(x, y0, x1, y1, OCC);
}

static void draw(void)
{
	static const double south_doors[] = { 3.0, 9.0, 15.5 };
	static const double north_doors[] = { 2.0, 7.0, 12.0, 17.0 };

	memset(img, UNKNOWN, sizeof(img));
	/* Floor, then the outer walls (0.2 m) around it. */
	rect(0.45, 0.45, 19.55, 14.55, FREE);
	rect(0.25, 0.25, 19.75, 0.45, OCC);
	rect(0.25, 14.55, 19.75, 14.75, OCC);
	rect(0.25, 0.25, 0.45, 14.75, OCC);
	rect(19.55, 0.25, 19.75, 14.75, OCC);
	/* The corridor (y 6..8) and its walls with one door per room. */
	hwall(5.9, 6.0, 0.45, 19.55, south_doors, 3);
	hwall(8.0, 8.1, 0.45, 19.55, north_doors, 4);
	/* South rooms A | B | C, with a door between A and B. */
	rect(6.45, 0.45, 6.55, 2.0, OCC);
	rect(6.45, 2.9, 6.55, 5.9, OCC);
	rect(12.95, 0.45, 13.05, 5.9, OCC);
	/* North rooms D | E | F | G. */
	rect(4.95, 8.1, 5.05, 14.55, OCC);
	rect(9.95, 8.1, 10.05, 14.55, OCC);
	rect(14.95, 8.1, 15.05, 14.55, OCC);
	/* Room D: a slanted wall cuts off the north-west corner, never seen. */
	segment(0.45, 11.8, 2.8, 14.55, 0.15);
	beyond(0.45, 11.8, 2.8, 14.55, UNKNOWN);
	rect(2.5, 9.0, 4.5, 9.7, OCC);              /* desk */
	/* Room A: table, two cabinets. */
	rect(2.2, 2.1, 3.8, 2.9, OCC);
	rect(0.45, 3.5, 0.95, 4.5, OCC);
	rect(4.5, 0.45, 5.5, 0.95, OCC);
	/* Room B: a round pillar, two desks, a cabinet. */
	disc(9.75, 3.0, 0.25);
	rect(7.5, 0.45, 9.0, 1.15, OCC);
	rect(10.5, 0.45, 12.0, 1.15, OCC);
	rect(12.45, 4.0, 12.95, 5.5, OCC);
	/* Room C: a meeting table turned 15 degrees, cabinets on the east. */
	turned_rect(16.3, 3.0, 3.0, 1.2, 15.0);
	rect(19.05, 1.0, 19.55, 2.0, OCC);
	rect(19.05, 2.2, 19.55, 3.2, OCC);
	/* Room E: a desk turned 25 degrees, a cabinet. */
	turned_rect(7.5, 11.5, 1.6, 0.8, 25.0);
	rect(5.05, 13.0, 5.55, 14.0, OCC);
	/* Room F: a round table, a cabinet. */
	disc(12.5, 11.5, 0.6);
	rect(14.45, 9.0, 14.95, 10.5, OCC);
	/* Room G: shelves on the north wall, a desk, a thin pillar. */
	rect(16.0, 14.05, 19.0, 14.55, OCC);
	rect(17.5, 9.0, 19.0, 9.8, OCC);
	disc(16.0, 11.0, 0.15);
	/* Corridor: a plant pot and a cabinet at the east end. */
	disc(1.2, 7.0, 0.2);
	rect(18.8, 6.0, 19.55, 6.4, OCC);
}

static FILE *open_out(const char *dir, const char *name)
{
	char path[4096];
	FILE *f;

	snprintf(path, sizeof(path), "%s/%s", dir, name);
	f = fopen(path, "wb");
	if (!f) {
		perror(path);
		exit(1);
	}
	return f;
}

int main(int argc, char **argv)
{
	FILE *f;

	if (argc != 2) {
		fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
		return 2;
	}
	draw();
	f = open_out(argv[1], "office.pgm");
	fprintf(f, "P5\n# LasMap demo world: an office floor, 20 m x 15 m at 0.05 m\n"
		"%d %d\n255\n", W, H);
	if (fwrite(img, 1, sizeof(img), f) != sizeof(img) || fclose(f) != 0) {
		perror("office.pgm");
		return 1;
	}
	f = open_out(argv[1], "office.yaml");
	fputs("# LasMap demo world (drawn by data/make-office): an office floor\n"
	      "# with seven rooms off a corridor, doors, furniture, pillars and\n"
	      "# a slanted wall. ROS map_server convention.\n"
	      "image: office.pgm\n"
	      "resolution: 0.05\n"
	      "origin: [0.0, 0.0, 0.0]\n"
	      "negate: 0\n"
	      "occupied_thresh: 0.65\n"
	      "free_thresh: 0.196\n"
	      "mode: trinary\n", f);
	if (fclose(f) != 0) {
		perror("office.yaml");
		return 1;
	}
	return 0;
}
