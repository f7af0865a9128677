/* The single export entry point: map → EPS → PGM (+ YAML), every file
 * under a temporary name until all of them are ready. */
#include "config.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "export-private.h"
#include "lasmap/errors.h"
#include "lm-io.h"

static int eps_failed(int rc, const char *path)
{
	if (rc == LM_EIO)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno ? errno : EIO));
	return rc;
}

int lm_map_export(lm_export_info *out, const lm_map *m,
		  const lm_export_options *o)
{
	lm__wfile eps = { 0 }, pgm = { 0 }, yaml = { 0 };
	char *yaml_path = NULL, *field = NULL;
	lm__layout l;
	int rc;

	if ((rc = lm__export_layout(&l, m, o)) < 0)
		return rc;
	if (!o->pgm_path && !o->eps_path)
		return lm_error_set(LM_EINVAL, "export: neither a PGM nor an EPS file given");
	if (o->pgm_path) {
		/* Fail before writing anything when Ghostscript is missing. */
		if ((rc = lm__gs_check(o->ghostscript_library)) < 0)
			return rc;
		if (o->yaml_path)
			yaml_path = strdup(o->yaml_path);
		else if (o->convention == LM_MAP_CONVENTION_ROS)
			yaml_path = lm__yaml_path_for(o->pgm_path);
		if ((o->yaml_path || o->convention == LM_MAP_CONVENTION_ROS) && !yaml_path)
			return lm_error_set(LM_ENOMEM, "out of memory");
	}
	/* Without an EPS to keep, its temporary file sits next to the PGM. */
	if ((rc = lm__wfile_open(&eps, o->eps_path ? o->eps_path : o->pgm_path)) < 0)
		goto fail;
	rc = lm__export_write_eps(eps.f, m, &l);
	if (rc == 0 && fflush(eps.f) != 0)
		rc = LM_EIO; /* Ghostscript reads the file by name */
	if (rc < 0) {
		rc = eps_failed(rc, o->eps_path ? o->eps_path : o->pgm_path);
		goto fail;
	}
	if (o->pgm_path) {
		if ((rc = lm__wfile_open(&pgm, o->pgm_path)) < 0 ||
		    (rc = lm__gs_render(pgm.tmp, eps.tmp, l.info.width_px,
					l.info.height_px, o->ghostscript_library)) < 0)
			goto fail;
	}
	if (yaml_path) {
		if ((rc = lm__yaml_image_field(&field, yaml_path, o->pgm_path)) < 0 ||
		    (rc = lm__wfile_open(&yaml, yaml_path)) < 0 ||
		    (rc = lm__yaml_write(yaml.f, field, &l.info,
					 o->convention == LM_MAP_CONVENTION_STAGE)) < 0)
			goto fail;
	}
	if (o->eps_path)
		rc = lm__wfile_commit(&eps);
	else
		lm__wfile_abort(&eps);
	if (rc == 0 && pgm.f)
		rc = lm__wfile_commit(&pgm);
	if (rc == 0 && yaml.f)
		rc = lm__wfile_commit(&yaml);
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
