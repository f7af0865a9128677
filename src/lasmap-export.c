/* lasmap-export: a saved map (.lmap) as EPS, PGM and ROS YAML. */
#include "config.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "cli.h"

static void usage(void)
{
	printf(_("Usage: %s [OPTION]... MAP.lmap\n"), cli_program());
	fputs(_("Export a LasMap map file as an image: an EPS drawing with one circle\n"
		"per point, rasterized by Ghostscript into a binary PGM (P5), with a\n"
		"ROS map_server YAML file beside it for the ros format. Without --pgm\n"
		"or --eps, describe the map and the image it would make.\n"
		"\n"), stdout);
	fputs(_("  -p, --pgm=FILE           write the raster image (PGM P5)\n"
		"  -e, --eps=FILE           write (keep) the EPS drawing\n"
		"  -y, --yaml=FILE          write the YAML description (default with\n"
		"                           --format=ros: the PGM name ending in .yaml)\n"
		"  -f, --format=FORMAT      pixel convention: 'stage' (Stage 1.3: black\n"
		"                           free, white obstacles; the default) or 'ros'\n"
		"                           (0 occupied, 254 free, 205 unknown)\n"
		"  -r, --resolution=M       metres per pixel (default 0.01 for stage,\n"
		"                           0.05 for ros)\n"
		"      --margin=M           border around the map in metres (default 0.5)\n"
		"      --point-radius=M     radius of each point's circle in metres\n"
		"                           (default half a pixel, at least 0.01)\n"
		"      --free-range=M       ros: rays without a return clear free space up\n"
		"                           to this many metres (default 5; 0 = none)\n"
		"  -h, --help               show this help and exit\n"
		"  -V, --version            show the version and exit\n"
		"\n"), stdout);
	fputs(_("Walls of the ros format:\n"
		"      --walls=MODE         'points' (one circle per map point, the\n"
		"                           default) or 'occupancy' (a cell is a wall when\n"
		"                           more rays ended in it than passed through it:\n"
		"                           thin walls, open doorways; PGM only)\n"
		"\n"), stdout);
	fputs(_("Ghostscript is loaded at run time: set LASMAP_LIBGS to use another\n"
		"library file than libgs.so.10.\n"), stdout);
}

static double metres(const char *arg, const char *option, int allow_zero)
{
	double v;

	if (cli_parse_double(arg, &v) < 0 || !(allow_zero ? v >= 0.0 : v > 0.0) ||
	    v > 1e6) {
		if (allow_zero)
			cli_usage_error(_("%s: '%s' is not a number of metres, 0 or more"),
					option, arg);
		cli_usage_error(_("%s: '%s' is not a positive number of metres"),
				option, arg);
	}
	return v;
}

static void describe(const char *path, const lm_map *m,
		     const lm_export_options *o)
{
	lm_export_info in;
	lm_bbox b;
	int rc;

	printf(_("%s: %zu scans, %zu points\n"), path, lm_map_count(m),
	       lm_map_point_count(m));
	if (lm_map_bbox(&b, m) == 0)
		printf(_("points from (%.3f, %.3f) m to (%.3f, %.3f) m\n"),
		       b.xmin, b.ymin, b.xmax, b.ymax);
	if ((rc = lm_export_layout(&in, m, o)) < 0)
		cli_fail(rc, _("%s: cannot lay out an image"), path);
	printf(_("image: %d x %d pixels of %g m, lower-left corner at (%g, %g) m\n"),
	       in.width_px, in.height_px, in.resolution_m, in.origin.x, in.origin.y);
}

int main(int argc, char **argv)
{
	enum { OPT_MARGIN = 256, OPT_RADIUS, OPT_FREE, OPT_WALLS };
	static const struct option longopts[] = {
		{ "pgm", required_argument, NULL, 'p' },
		{ "eps", required_argument, NULL, 'e' },
		{ "yaml", required_argument, NULL, 'y' },
		{ "format", required_argument, NULL, 'f' },
		{ "resolution", required_argument, NULL, 'r' },
		{ "margin", required_argument, NULL, OPT_MARGIN },
		{ "point-radius", required_argument, NULL, OPT_RADIUS },
		{ "free-range", required_argument, NULL, OPT_FREE },
		{ "walls", required_argument, NULL, OPT_WALLS },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	lm_export_options o = LM_EXPORT_OPTIONS_INIT;
	lm_export_info in;
	lm_map *m = NULL;
	const char *path;
	int c, rc;

	cli_init("lasmap-export");
	while ((c = getopt_long(argc, argv, "p:e:y:f:r:hV", longopts, NULL)) != -1) {
		switch (c) {
		case 'p': cli_check_pgm_name("--pgm", optarg); o.pgm_path = optarg; break;
		case 'e': o.eps_path = optarg; break;
		case 'y': o.yaml_path = optarg; break;
		case 'f':
			if (strcmp(optarg, "stage") == 0)
				o.convention = LM_MAP_CONVENTION_STAGE;
			else if (strcmp(optarg, "ros") == 0)
				o.convention = LM_MAP_CONVENTION_ROS;
			else
				cli_usage_error(_("--format: '%s' is neither 'stage' nor 'ros'"),
						optarg);
			break;
		case 'r': o.resolution_m = metres(optarg, "--resolution", 0); break;
		case OPT_MARGIN: o.margin_m = metres(optarg, "--margin", 1); break;
		case OPT_RADIUS: o.point_radius_m = metres(optarg, "--point-radius", 0); break;
		case OPT_FREE: o.free_range_max_m = metres(optarg, "--free-range", 1); break;
		case OPT_WALLS:
			if (strcmp(optarg, "points") == 0)
				o.occupancy_walls = 0;
			else if (strcmp(optarg, "occupancy") == 0)
				o.occupancy_walls = 1;
			else
				cli_usage_error(_("--walls: '%s' is neither 'points' nor 'occupancy'"),
						optarg);
			break;
		case 'h': usage(); return CLI_EXIT_OK;
		case 'V': printf("lasmap-export (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			return CLI_EXIT_OK;
		default: cli_bad_option(argv);
		}
	}
	if (optind != argc - 1)
		cli_usage_error(_("expected one map file"));
	path = argv[optind];
	if (o.yaml_path && !o.pgm_path)
		cli_usage_error(_("--yaml describes a raster: give --pgm too"));
	if (o.occupancy_walls && (o.convention != LM_MAP_CONVENTION_ROS ||
				  o.eps_path || !o.pgm_path))
		cli_usage_error(_("--walls=occupancy paints a ros PGM: give --format=ros "
				  "and --pgm, and no --eps"));
	if ((rc = lm_map_load(&m, path)) < 0)
		cli_fail(rc, _("cannot read the map"));
	if (!o.pgm_path && !o.eps_path) {
		describe(path, m, &o);
		lm_map_free(m);
		return CLI_EXIT_OK;
	}
	if ((rc = lm_map_export(&in, m, &o)) < 0)
		cli_fail(rc, _("%s: export failed"), path);
	printf(_("%s: %zu points, %d x %d pixels of %g m, lower-left corner at (%g, %g) m\n"),
	       o.pgm_path ? o.pgm_path : o.eps_path, in.points, in.width_px,
	       in.height_px, in.resolution_m, in.origin.x, in.origin.y);
	lm_map_free(m);
	return CLI_EXIT_OK;
}
