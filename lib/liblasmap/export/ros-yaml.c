/* The ROS map_server YAML sidecar, written with libyaml's emitter. */
#include "config.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <yaml.h>

#include "export-private.h"
#include "lasmap/errors.h"
#include "lm-io.h"

/* ROS1 map_saver's thresholds: with 254 free, 205 unknown and 0
 * occupied, (255 - v) / 255 falls below, between and above them. */
#define OCCUPIED_THRESH "0.65"
#define FREE_THRESH "0.196"

char *lm__yaml_path_for(const char *pgm_path)
{
	const char *slash = strrchr(pgm_path, '/');
	const char *dot = strrchr(pgm_path, '.');
	size_t stem = dot && dot > (slash ? slash + 1 : pgm_path) ?
		      (size_t)(dot - pgm_path) : strlen(pgm_path);
	char *y = malloc(stem + 6);

	if (!y)
		return NULL;
	memcpy(y, pgm_path, stem);
	memcpy(y + stem, ".yaml", 6);
	return y;
}

/* The directory part of a path, resolved ("." when there is none). */
static char *real_dir(const char *path)
{
	const char *slash = strrchr(path, '/');
	char *dir, *real;

	if (!slash)
		return realpath(".", NULL);
	dir = strndup(path, slash == path ? 1 : (size_t)(slash - path));
	if (!dir)
		return NULL;
	real = realpath(dir, NULL);
	free(dir);
	return real;
}

int lm__yaml_image_field(char **out, const char *yaml_path,
			 const char *pgm_path)
{
	const char *base = strrchr(pgm_path, '/');
	char *ydir = real_dir(yaml_path), *pdir = real_dir(pgm_path), *f = NULL;
	size_t yl;

	base = base ? base + 1 : pgm_path;
	if (!ydir || !pdir) {
		int e = errno;

		free(ydir);
		free(pdir);
		return lm_error_set(LM_EIO, "%s: %s", ydir ? pgm_path : yaml_path,
				    strerror(e));
	}
	yl = strlen(ydir);
	if (strcmp(ydir, pdir) == 0) {
		f = strdup(base);
	} else if (strncmp(pdir, ydir, yl) == 0 &&
		   (pdir[yl] == '/' || strcmp(ydir, "/") == 0)) {
		/* Under the YAML's directory: relative, as map_server reads it. */
		const char *sub = pdir + yl + (pdir[yl] == '/');

		f = malloc(strlen(sub) + strlen(base) + 2);
		if (f)
			sprintf(f, "%s/%s", sub, base);
	} else {
		f = malloc(strlen(pdir) + strlen(base) + 2);
		if (f)
			sprintf(f, "%s/%s", strcmp(pdir, "/") == 0 ? "" : pdir, base);
	}
	free(ydir);
	free(pdir);
	if (!f)
		return lm_error_set(LM_ENOMEM, "out of memory");
	*out = f;
	return 0;
}

/* A file name YAML reads back as that string when written plain: no
 * number, boolean or null look-alike, no indicator characters. */
static int plain_safe(const char *s)
{
	static const char *const words[] = {
		"y", "n", "yes", "no", "on", "off", "true", "false", "null"
	};
	const char *p;
	size_t i;

	if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') ||
	      *s == '_' || *s == '/'))
		return 0;
	for (p = s; *p; p++)
		if (!((*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') ||
		      (*p >= '0' && *p <= '9') || strchr("_./-", *p)))
			return 0;
	for (i = 0; i < sizeof(words) / sizeof(words[0]); i++)
		if (strcasecmp(s, words[i]) == 0)
			return 0;
	return 1;
}

static int emit(yaml_emitter_t *e, yaml_event_t *ev, int ok)
{
	return ok && yaml_emitter_emit(e, ev);
}

static int scalar(yaml_emitter_t *e, const char *v, yaml_scalar_style_t style)
{
	yaml_event_t ev;

	return emit(e, &ev, yaml_scalar_event_initialize(&ev, NULL, NULL,
		    (const yaml_char_t *)v, (int)strlen(v), 1, 1, style));
}

static int number(yaml_emitter_t *e, double v)
{
	char buf[40];

	lm__snprintf(buf, sizeof(buf), "%.10g", v == 0.0 ? 0.0 : v);
	return scalar(e, buf, YAML_PLAIN_SCALAR_STYLE);
}

static int pair(yaml_emitter_t *e, const char *key, const char *v)
{
	return scalar(e, key, YAML_PLAIN_SCALAR_STYLE) &&
	       scalar(e, v, YAML_PLAIN_SCALAR_STYLE);
}

int lm__yaml_write(FILE *f, const char *image_field,
		   const lm_export_info *info, int negate)
{
	yaml_emitter_t e;
	yaml_event_t ev;
	int ok;

	if (!yaml_emitter_initialize(&e))
		return lm_error_set(LM_ENOMEM, "libyaml: out of memory");
	yaml_emitter_set_output_file(&e, f);
	yaml_emitter_set_unicode(&e, 1);
	ok = emit(&e, &ev, yaml_stream_start_event_initialize(&ev, YAML_UTF8_ENCODING));
	ok = emit(&e, &ev, ok && yaml_document_start_event_initialize(&ev, NULL,
		  NULL, NULL, 1));
	ok = emit(&e, &ev, ok && yaml_mapping_start_event_initialize(&ev, NULL,
		  NULL, 1, YAML_BLOCK_MAPPING_STYLE));
	ok = ok && scalar(&e, "image", YAML_PLAIN_SCALAR_STYLE) &&
	     scalar(&e, image_field, plain_safe(image_field) ?
		    YAML_PLAIN_SCALAR_STYLE : YAML_DOUBLE_QUOTED_SCALAR_STYLE);
	ok = ok && pair(&e, "mode", "trinary");
	ok = ok && scalar(&e, "resolution", YAML_PLAIN_SCALAR_STYLE) &&
	     number(&e, info->resolution_m);
	ok = ok && scalar(&e, "origin", YAML_PLAIN_SCALAR_STYLE);
	ok = emit(&e, &ev, ok && yaml_sequence_start_event_initialize(&ev, NULL,
		  NULL, 1, YAML_FLOW_SEQUENCE_STYLE));
	ok = ok && number(&e, info->origin.x) && number(&e, info->origin.y) &&
	     number(&e, info->origin.theta);
	ok = emit(&e, &ev, ok && yaml_sequence_end_event_initialize(&ev));
	ok = ok && pair(&e, "negate", negate ? "1" : "0");
	ok = ok && pair(&e, "occupied_thresh", OCCUPIED_THRESH);
	ok = ok && pair(&e, "free_thresh", FREE_THRESH);
	ok = emit(&e, &ev, ok && yaml_mapping_end_event_initialize(&ev));
	ok = emit(&e, &ev, ok && yaml_document_end_event_initialize(&ev, 1));
	ok = emit(&e, &ev, ok && yaml_stream_end_event_initialize(&ev));
	ok = ok && yaml_emitter_flush(&e);
	if (!ok) {
		int rc = lm_error_set(LM_EEXTERNAL, "libyaml: %s",
				      e.problem ? e.problem : "cannot write");

		yaml_emitter_delete(&e);
		return rc;
	}
	yaml_emitter_delete(&e);
	return 0;
}

int lm_ros_yaml_save(const char *yaml_path, const char *image_path,
		     const lm_export_info *info, int negate)
{
	lm__wfile w;
	char *field = NULL;
	int rc;

	if (!yaml_path || !image_path || !info || !(info->resolution_m > 0.0) ||
	    !isfinite(info->resolution_m))
		return lm_error_set(LM_EINVAL, "the YAML needs a file, an image and "
				    "a resolution");
	/* map_server cannot read a NaN origin back. */
	if (!isfinite(info->origin.x) || !isfinite(info->origin.y) ||
	    !isfinite(info->origin.theta))
		return lm_error_set(LM_EINVAL, "%s: the map origin is not finite",
				    yaml_path);
	if ((rc = lm__yaml_image_field(&field, yaml_path, image_path)) < 0)
		return rc;
	if ((rc = lm__wfile_open(&w, yaml_path)) < 0) {
		free(field);
		return rc;
	}
	rc = lm__yaml_write(w.f, field, info, negate);
	free(field);
	if (rc < 0) {
		lm__wfile_abort(&w);
		return rc;
	}
	return lm__wfile_commit(&w);
}
