/* ROS map_server YAML files, parsed with libyaml. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <yaml.h>

#include "lasmap/errors.h"
#include "lm-io.h"
#include "world-private.h"

enum { K_IMAGE = 1, K_RESOLUTION = 2, K_ORIGIN = 4, K_NEGATE = 8,
       K_OCC = 16, K_FREE = 32, K_MODE = 64 };

/* The file is read as a stream of events, never as a document: what is
 * not one of our keys is skipped, and a file too large or too deeply
 * nested is refused as soon as it shows, before libyaml spends minutes
 * on it (its scanner is quadratic in the flow nesting depth). */
typedef struct yreader {
	const char *path;
	FILE *f;
	size_t bytes;     /* read so far */
	int too_big;
	int depth;        /* open sequences and mappings */
	yaml_parser_t parser;
	yaml_event_t ev;
	int have_ev;
} yreader;

static int read_bounded(void *data, unsigned char *buf, size_t size, size_t *got)
{
	yreader *y = data;

	if (size > LM_WORLD_YAML_MAX_BYTES + 1 - y->bytes)
		size = LM_WORLD_YAML_MAX_BYTES + 1 - y->bytes;
	*got = size ? fread(buf, 1, size, y->f) : 0;
	y->bytes += *got;
	if (y->bytes > LM_WORLD_YAML_MAX_BYTES) {
		y->too_big = 1;
		return 0;
	}
	return *got > 0 || !ferror(y->f);
}

static size_t line_of(const yreader *y)
{
	return y->ev.start_mark.line + 1;
}

/* The next event, counting the nesting. */
static int next_event(yreader *y)
{
	if (y->have_ev)
		yaml_event_delete(&y->ev);
	y->have_ev = 0;
	if (!yaml_parser_parse(&y->parser, &y->ev)) {
		if (y->too_big)
			return lm_error_set(LM_EFORMAT,
					    "%s: larger than %d bytes: not a map_server YAML",
					    y->path, LM_WORLD_YAML_MAX_BYTES);
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s", y->path,
				    y->parser.problem_mark.line + 1,
				    y->parser.problem ? y->parser.problem : "not YAML");
	}
	y->have_ev = 1;
	if (y->ev.type == YAML_SEQUENCE_START_EVENT ||
	    y->ev.type == YAML_MAPPING_START_EVENT) {
		if (++y->depth > LM_WORLD_YAML_MAX_DEPTH)
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: nested deeper than %d levels",
					    y->path, line_of(y), LM_WORLD_YAML_MAX_DEPTH);
	} else if (y->ev.type == YAML_SEQUENCE_END_EVENT ||
		   y->ev.type == YAML_MAPPING_END_EVENT) {
		y->depth--;
	}
	return 0;
}

/* Skip the node whose first event is the current one. */
static int skip_node(yreader *y)
{
	int d = y->depth, rc;

	if (y->ev.type != YAML_SEQUENCE_START_EVENT &&
	    y->ev.type != YAML_MAPPING_START_EVENT)
		return 0;
	while (y->depth >= d)
		if ((rc = next_event(y)) < 0)
			return rc;
	return 0;
}

/* The current event's scalar, or NULL. */
static const char *scalar(const yreader *y)
{
	return y->ev.type == YAML_SCALAR_EVENT ? (const char *)y->ev.data.scalar.value
					       : NULL;
}

static int number(const yreader *y, const char *key, double *out)
{
	const char *s = scalar(y), *end;
	double v;

	if (!s || lm__strtod(s, &end, &v) < 0 || !lm__line_is_blank(end) ||
	    !isfinite(v))
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s must be a number",
				    y->path, line_of(y), key);
	*out = v;
	return 0;
}

static int threshold(const yreader *y, const char *key, double *out)
{
	int rc = number(y, key, out);

	if (rc == 0 && !(*out >= 0.0 && *out <= 1.0))
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s must be in 0..1",
				    y->path, line_of(y), key);
	return rc;
}

static int boolean(const yreader *y, int *out)
{
	static const char *const yes[] = { "1", "true", "yes", "on" };
	static const char *const no[] = { "0", "false", "no", "off" };
	const char *s = scalar(y);
	int i;

	for (i = 0; s && i < 4; i++) {
		if (strcasecmp(s, yes[i]) == 0)
			return *out = 1, 0;
		if (strcasecmp(s, no[i]) == 0)
			return *out = 0, 0;
	}
	return lm_error_set(LM_EFORMAT, "%s:%zu: negate must be 0, 1, true or false",
			    y->path, line_of(y));
}

static int origin(yreader *y, lm__map_yaml *m)
{
	double v[3];
	size_t line = line_of(y);
	int k = 0, rc;

	if (y->ev.type != YAML_SEQUENCE_START_EVENT)
		return lm_error_set(LM_EFORMAT, "%s:%zu: origin must be [x, y, yaw]",
				    y->path, line);
	for (;;) {
		if ((rc = next_event(y)) < 0)
			return rc;
		if (y->ev.type == YAML_SEQUENCE_END_EVENT)
			break;
		if (k == 3)
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: origin has more than 3 numbers",
					    y->path, line);
		if ((rc = number(y, "origin", &v[k++])) < 0)
			return rc;
	}
	if (k != 3)
		return lm_error_set(LM_EFORMAT, "%s:%zu: origin needs 3 numbers, has %d",
				    y->path, line, k);
	m->origin.x = v[0];
	m->origin.y = v[1];
	m->origin.theta = v[2];
	return 0;
}

static int mode(const yreader *y)
{
	const char *s = scalar(y);

	if (s && (strcmp(s, "trinary") == 0 || strcmp(s, "scale") == 0))
		return 0;
	if (s && strcmp(s, "raw") == 0)
		return lm_error_set(LM_EUNSUPPORTED,
				    "%s:%zu: mode raw is not supported (use trinary or scale)",
				    y->path, line_of(y));
	return lm_error_set(LM_EFORMAT, "%s:%zu: mode must be trinary, scale or raw",
			    y->path, line_of(y));
}

static int key_bit(const char *key)
{
	static const char *const names[] = {
		"image", "resolution", "origin", "negate", "occupied_thresh",
		"free_thresh", "mode"
	};
	int i;

	for (i = 0; i < 7; i++)
		if (strcmp(key, names[i]) == 0)
			return 1 << i;
	return 0; /* other keys are left for other tools */
}

/* The value of key `bit`, whose first event is the current one. */
static int value(yreader *y, lm__map_yaml *m, int bit, const char *key)
{
	switch (bit) {
	case K_IMAGE:
		if (!scalar(y) || !*scalar(y))
			return lm_error_set(LM_EFORMAT, "%s:%zu: image must be a file name",
					    y->path, line_of(y));
		m->image = strdup(scalar(y));
		m->image_line = line_of(y);
		return m->image ? 0 : lm_error_set(LM_ENOMEM, "out of memory");
	case K_RESOLUTION:
		if (number(y, key, &m->resolution) < 0)
			return LM_EFORMAT;
		if (!(m->resolution > 0.0))
			return lm_error_set(LM_EFORMAT, "%s:%zu: resolution must be positive",
					    y->path, line_of(y));
		return 0;
	case K_ORIGIN:
		return origin(y, m);
	case K_NEGATE:
		return boolean(y, &m->rule.negate);
	case K_OCC:
		return threshold(y, key, &m->rule.occupied_thresh);
	case K_FREE:
		return threshold(y, key, &m->rule.free_thresh);
	default:
		return mode(y);
	}
}

/* The pairs of the root mapping, up to its end. */
static int pairs(yreader *y, lm__map_yaml *m, unsigned *seen)
{
	int rc;

	for (;;) {
		char key[32] = "";
		size_t key_line;
		int bit = 0;

		if ((rc = next_event(y)) < 0)
			return rc;
		if (y->ev.type == YAML_MAPPING_END_EVENT)
			return 0;
		key_line = line_of(y);
		if (scalar(y) && strlen(scalar(y)) < sizeof(key)) {
			strcpy(key, scalar(y));
			bit = key_bit(key);
		} else if ((rc = skip_node(y)) < 0) {
			return rc;
		}
		if (bit && (*seen & (unsigned)bit))
			return lm_error_set(LM_EFORMAT, "%s:%zu: %s given twice", y->path,
					    key_line, key);
		*seen |= (unsigned)bit;
		if ((rc = next_event(y)) < 0 ||
		    (rc = bit ? value(y, m, bit, key) : skip_node(y)) < 0)
			return rc;
	}
}

static int parse(lm__map_yaml *m, unsigned *seen, const char *path, FILE *f)
{
	yreader y;
	int rc;

	memset(&y, 0, sizeof(y));
	y.path = path;
	y.f = f;
	if (!yaml_parser_initialize(&y.parser))
		return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
	yaml_parser_set_input(&y.parser, read_bounded, &y);
	do
		rc = next_event(&y);
	while (rc == 0 && (y.ev.type == YAML_STREAM_START_EVENT ||
			   y.ev.type == YAML_DOCUMENT_START_EVENT));
	if (rc == 0 && y.ev.type != YAML_MAPPING_START_EVENT)
		rc = lm_error_set(LM_EFORMAT, "%s:%zu: not a map_server YAML mapping",
				  path, line_of(&y));
	if (rc == 0)
		rc = pairs(&y, m, seen);
	if (y.have_ev)
		yaml_event_delete(&y.ev);
	yaml_parser_delete(&y.parser);
	return rc;
}

void lm__map_yaml_clear(lm__map_yaml *m)
{
	free(m->image);
	memset(m, 0, sizeof(*m));
}

int lm__map_yaml_read(lm__map_yaml *out, const char *file, const char *path)
{
	lm__map_yaml m;
	unsigned seen = 0;
	FILE *f;
	int rc;

	memset(&m, 0, sizeof(m));
	m.rule.occupied_thresh = 0.65;
	m.rule.free_thresh = 0.196;
	f = fopen(file, "rb");
	if (!f)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
	rc = parse(&m, &seen, path, f);
	fclose(f);
	if (rc == 0 && (!(seen & K_IMAGE) || !(seen & K_RESOLUTION) || !(seen & K_ORIGIN)))
		rc = lm_error_set(LM_EFORMAT, "%s: a map needs image, resolution and origin (%s missing)",
				  path, !(seen & K_IMAGE) ? "image"
				  : !(seen & K_RESOLUTION) ? "resolution" : "origin");
	if (rc == 0 && m.rule.free_thresh > m.rule.occupied_thresh)
		rc = lm_error_set(LM_EFORMAT, "%s: free_thresh is above occupied_thresh",
				  path);
	if (rc < 0) {
		lm__map_yaml_clear(&m);
		return rc;
	}
	*out = m;
	return 0;
}

/* The image path relative to the YAML file's directory. */
static char *image_path(const char *yaml, const char *image)
{
	const char *slash = strrchr(yaml, '/');
	size_t dir = slash ? (size_t)(slash - yaml) + 1 : 0;
	char *p;

	if (image[0] == '/' || dir == 0)
		return strdup(image);
	p = malloc(dir + strlen(image) + 1);
	if (p) {
		memcpy(p, yaml, dir);
		strcpy(p + dir, image);
	}
	return p;
}

int lm__world_load_yaml(lm_world **out, const char *file, const char *path,
			size_t max_cells)
{
	lm__map_yaml m;
	char *img;
	int rc;

	if ((rc = lm__map_yaml_read(&m, file, path)) < 0)
		return rc;
	if (!(img = image_path(path, m.image))) {
		lm__map_yaml_clear(&m);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	rc = lm__world_load_pgm(out, img, img, &m.rule, max_cells, m.resolution, &m.origin);
	if (rc < 0) {
		char why[400];

		snprintf(why, sizeof(why), "%s", lm_error_detail());
		lm_error_set(rc, "%s:%zu: image: %s", path, m.image_line, why);
	}
	free(img);
	lm__map_yaml_clear(&m);
	return rc;
}
