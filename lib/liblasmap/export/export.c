/* The single export entry point: map → EPS → PGM (+ YAML), every file
 * under a temporary name until all of them are ready. */
#include "config.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "export-private.h"
#include "lasmap/errors.h"
#include "lasmap/output.h"
#include "lm-io.h"

static int eps_failed(int rc, const char *path)
{
	if (rc == LM_EIO)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno ? errno : EIO));
	return rc;
}

/* The YAML an export writes (malloc'd in *out, NULL if none). */
static int yaml_for(char **out, const lm_export_options *o)
{
	*out = NULL;
	if (!o->pgm_path)
		return 0;
	if (o->yaml_path)
		*out = strdup(o->yaml_path);
	else if (o->convention == LM_MAP_CONVENTION_ROS)
		*out = lm__yaml_path_for(o->pgm_path);
	else
		return 0;
	return *out ? 0 : lm_error_set(LM_ENOMEM, "export: out of memory");
}

/* Fail before writing anything when an output cannot be made or
 * Ghostscript is missing. */
static int check(const lm_export_options *o, const char *yaml_path)
{
	int rc;

	if (!o->pgm_path && !o->eps_path)
		return lm_error_set(LM_EINVAL, "export: neither a PGM nor an EPS file given");
	if ((o->pgm_path && (rc = lm_output_check(o->pgm_path)) < 0) ||
	    (o->eps_path && (rc = lm_output_check(o->eps_path)) < 0) ||
	    (yaml_path && (rc = lm_output_check(yaml_path)) < 0))
		return rc;
	return o->pgm_path ? lm__gs_check(o->ghostscript_library) : 0;
}

int lm_export_check(const lm_export_options *o)
{
	char *yaml_path;
	int rc;

	if (!o)
		return lm_error_set(LM_EINVAL, "export: no options");
	if ((rc = yaml_for(&yaml_path, o)) < 0)
		return rc;
	rc = check(o, yaml_path);
	free(yaml_path);
	return rc;
}

int lm_map_export(lm_export_info *out, const lm_map *m,
		  const lm_export_options *o)
{
	lm__wfile eps = { 0 }, pgm = { 0 }, yaml = { 0 };
	lm_output_batch *own = NULL;
	char *yaml_path = NULL, *field = NULL;
	lm__layout l;
	int rc;

	if ((rc = lm__export_layout(&l, m, o)) < 0)
		return rc;
	if ((rc = yaml_for(&yaml_path, o)) < 0)
		return rc;
	if ((rc = check(o, yaml_path)) < 0) {
		free(yaml_path);
		return rc;
	}
	/* Without an EPS to keep, its temporary file sits next to the PGM. */
	if ((rc = lm__wfile_open_staged(&eps, o->eps_path ? o->eps_path : o->pgm_path)) < 0)
		goto fail;
	rc = lm__export_write_eps(eps.f, m, &l);
	if (rc == 0 && fflush(eps.f) != 0)
		rc = LM_EIO; /* Ghostscript reads the file by name */
	if (rc < 0) {
		rc = eps_failed(rc, o->eps_path ? o->eps_path : o->pgm_path);
		goto fail;
	}
	if (o->pgm_path) {
		if ((rc = lm__wfile_open_staged(&pgm, o->pgm_path)) < 0 ||
		    (rc = lm__gs_render(pgm.tmp, eps.tmp, l.info.width_px,
					l.info.height_px, o->ghostscript_library,
					o->pgm_path)) < 0 ||
		    (l.occupancy && (rc = lm__occupancy_paint(pgm.tmp, m, &l,
							      o->pgm_path)) < 0))
			goto fail;
	}
	if (yaml_path) {
		if ((rc = lm__yaml_image_field(&field, yaml_path, o->pgm_path)) < 0 ||
		    (rc = lm__wfile_open(&yaml, yaml_path)) < 0 ||
		    (rc = lm__yaml_write(yaml.f, field, &l.info,
					 o->convention == LM_MAP_CONVENTION_STAGE)) < 0)
			goto fail;
	}
	/* Renamed together, unless the caller's batch holds them. */
	if (!lm__output_batch_active() && (rc = lm_output_batch_new(&own)) < 0)
		goto fail;
	if (o->eps_path)
		rc = lm__wfile_commit(&eps);
	else
		lm__wfile_abort(&eps);
	if (rc == 0 && pgm.f)
		rc = lm__wfile_commit(&pgm);
	if (rc == 0 && yaml.f)
		rc = lm__wfile_commit(&yaml);
	if (rc == 0 && own)
		rc = lm_output_batch_commit(own);
	lm_output_batch_free(own);
	own = NULL;
	if (rc < 0)
		goto fail;
	free(yaml_path);
	free(field);
	if (out)
		*out = l.info;
	return 0;
fail:
	lm__wfile_abort(&eps);
	lm__wfile_abort(&pgm);
	lm__wfile_abort(&yaml);
	free(yaml_path);
	free(field);
	return rc;
}
