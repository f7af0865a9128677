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

typedef struct map_yaml {
	const char *path;
	char *image;
	size_t image_line;
	double resolution;
	double origin[3];
	lm__pgm_rule rule;
	unsigned seen;
} map_yaml;

enum { K_IMAGE = 1, K_RESOLUTION = 2, K_ORIGIN = 4, K_NEGATE = 8,
       K_OCC = 16, K_FREE = 32, K_MODE = 64 };

static size_t line_of(const yaml_node_t *n)
{
	return n->start_mark.line + 1;
}

static const char *scalar(const yaml_node_t *n)
{
	return n && n->type == YAML_SCALAR_NODE ? (const char *)n->data.scalar.value
						: NULL;
}

static int number(const map_yaml *m, const yaml_node_t *n, const char *key,
		  double *out)
{
	const char *s = scalar(n), *end;
	double v;

	if (!s || lm__strtod(s, &end, &v) < 0 || !lm__line_is_blank(end) ||
	    !isfinite(v))
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s must be a number",
				    m->path, line_of(n), key);
	*out = v;
	return 0;
}

static int threshold(const map_yaml *m, const yaml_node_t *n, const char *key,
		     double *out)
{
	int rc = number(m, n, key, out);

	if (rc == 0 && !(*out >= 0.0 && *out <= 1.0))
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s must be in 0..1",
				    m->path, line_of(n), key);
	return rc;
}

static int boolean(const map_yaml *m, const yaml_node_t *n, int *out)
{
	static const char *const yes[] = { "1", "true", "yes", "on" };
	static const char *const no[] = { "0", "false", "no", "off" };
	const char *s = scalar(n);
	int i;

	for (i = 0; s && i < 4; i++) {
		if (strcasecmp(s, yes[i]) == 0)
			return *out = 1, 0;
		if (strcasecmp(s, no[i]) == 0)
			return *out = 0, 0;
	}
	return lm_error_set(LM_EFORMAT, "%s:%zu: negate must be 0, 1, true or false",
			    m->path, line_of(n));
}

static int origin(map_yaml *m, yaml_document_t *doc, const yaml_node_t *n)
{
	yaml_node_item_t *it;
	int k = 0, rc;

	if (n->type != YAML_SEQUENCE_NODE)
		return lm_error_set(LM_EFORMAT, "%s:%zu: origin must be [x, y, yaw]",
				    m->path, line_of(n));
	for (it = n->data.sequence.items.start; it < n->data.sequence.items.top; it++) {
		if (k == 3)
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: origin has more than 3 numbers",
					    m->path, line_of(n));
		if ((rc = number(m, yaml_document_get_node(doc, *it), "origin",
				 &m->origin[k++])) < 0)
			return rc;
	}
	if (k != 3)
		return lm_error_set(LM_EFORMAT, "%s:%zu: origin needs 3 numbers, has %d",
				    m->path, line_of(n), k);
	return 0;
}

static int mode(const map_yaml *m, const yaml_node_t *n)
{
	const char *s = scalar(n);

	if (s && (strcmp(s, "trinary") == 0 || strcmp(s, "scale") == 0))
		return 0;
	if (s && strcmp(s, "raw") == 0)
		return lm_error_set(LM_EUNSUPPORTED,
				    "%s:%zu: mode raw is not supported (use trinary or scale)",
				    m->path, line_of(n));
	return lm_error_set(LM_EFORMAT, "%s:%zu: mode must be trinary, scale or raw",
			    m->path, line_of(n));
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

static int entry(map_yaml *m, yaml_document_t *doc, const yaml_node_t *k,
		 const yaml_node_t *v)
{
	const char *key = scalar(k);
	int bit = key ? key_bit(key) : 0;

	if (!bit)
		return 0;
	if (m->seen & (unsigned)bit)
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s given twice", m->path,
				    line_of(k), key);
	m->seen |= (unsigned)bit;
	switch (bit) {
	case K_IMAGE:
		if (!scalar(v) || !*scalar(v))
			return lm_error_set(LM_EFORMAT, "%s:%zu: image must be a file name",
					    m->path, line_of(v));
		m->image = strdup(scalar(v));
		m->image_line = line_of(v);
		return m->image ? 0 : lm_error_set(LM_ENOMEM, "out of memory");
	case K_RESOLUTION:
		if (number(m, v, key, &m->resolution) < 0)
			return LM_EFORMAT;
		if (!(m->resolution > 0.0))
			return lm_error_set(LM_EFORMAT, "%s:%zu: resolution must be positive",
					    m->path, line_of(v));
		return 0;
	case K_ORIGIN:
		return origin(m, doc, v);
	case K_NEGATE:
		return boolean(m, v, &m->rule.negate);
	case K_OCC:
		return threshold(m, v, key, &m->rule.occupied_thresh);
	case K_FREE:
		return threshold(m, v, key, &m->rule.free_thresh);
	default:
		return mode(m, v);
	}
}

static int parse(map_yaml *m, FILE *f)
{
	yaml_parser_t parser;
	yaml_document_t doc;
	yaml_node_t *root;
	yaml_node_pair_t *pair;
	int rc = 0;

	if (!yaml_parser_initialize(&parser))
		return lm_error_set(LM_ENOMEM, "%s: out of memory", m->path);
	yaml_parser_set_input_file(&parser, f);
	if (!yaml_parser_load(&parser, &doc)) {
		rc = lm_error_set(LM_EFORMAT, "%s:%zu: %s", m->path,
				  parser.problem_mark.line + 1,
				  parser.problem ? parser.problem : "not YAML");
		yaml_parser_delete(&parser);
		return rc;
	}
	root = yaml_document_get_root_node(&doc);
	if (!root || root->type != YAML_MAPPING_NODE) {
		rc = lm_error_set(LM_EFORMAT, "%s:%zu: not a map_server YAML mapping",
				  m->path, root ? line_of(root) : 1);
	} else {
		for (pair = root->data.mapping.pairs.start;
		     pair < root->data.mapping.pairs.top && rc == 0; pair++)
			rc = entry(m, &doc, yaml_document_get_node(&doc, pair->key),
				   yaml_document_get_node(&doc, pair->value));
	}
	yaml_document_delete(&doc);
	yaml_parser_delete(&parser);
	return rc;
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
	map_yaml m;
	lm_pose o;
	char *img = NULL;
	FILE *f;
	int rc;

	memset(&m, 0, sizeof(m));
	m.path = path;
	m.rule.occupied_thresh = 0.65;
	m.rule.free_thresh = 0.196;
	f = fopen(file, "rb");
	if (!f)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
	rc = parse(&m, f);
	fclose(f);
	if (rc < 0)
		goto out;
	if (!(m.seen & K_IMAGE) || !(m.seen & K_RESOLUTION) || !(m.seen & K_ORIGIN)) {
		rc = lm_error_set(LM_EFORMAT, "%s: a map needs image, resolution and origin (%s missing)",
				  path, !(m.seen & K_IMAGE) ? "image"
				  : !(m.seen & K_RESOLUTION) ? "resolution" : "origin");
		goto out;
	}
	if (m.rule.free_thresh > m.rule.occupied_thresh) {
		rc = lm_error_set(LM_EFORMAT, "%s: free_thresh is above occupied_thresh",
				  path);
		goto out;
	}
	if (!(img = image_path(path, m.image))) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto out;
	}
	o.x = m.origin[0];
	o.y = m.origin[1];
	o.theta = m.origin[2];
	rc = lm__world_load_pgm(out, img, img, &m.rule, max_cells, m.resolution, &o);
	if (rc < 0) {
		char why[400];

		snprintf(why, sizeof(why), "%s", lm_error_detail());
		lm_error_set(rc, "%s:%zu: image: %s", path, m.image_line, why);
	}
out:
	free(img);
	free(m.image);
	return rc;
}
