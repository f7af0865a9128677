/* lasmap-pca: build a PCA of a scan set, show it, localize scans with
 * it, and measure how well it localizes (the original's PCA menu as a
 * batch tool). */
#include "config.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lasmap.h>

#include "cli.h"
#include "pca-cli.h"

static void usage(void)
{
	printf(_("Usage: %s COMMAND [OPTION]... ARGS\n"), cli_program());
	printf(_("Absolute localization by principal components of simulated scans.\n\n"
		 "Commands:\n"
		 "  build SET -o ENV.pca    compute the PCA of a scan set and save it\n"
		 "  info ENV.pca            show a PCA file: geometry, counts, eigenvalues\n"
		 "  localize ENV.pca SCANS  print the most likely pose of every scan\n"
		 "  eval ENV.pca SET        localize every scan of a set with known poses\n"
		 "                          and report how many were found\n"
		 "  track ENV.pca LOG       follow the robot through a log from an unknown\n"
		 "                          start: one pose and state per scan\n\n"
		 "'%s COMMAND --help' describes a command's options.\n"),
	       cli_program());
}

lm_pca *pca_load_or_fail(const char *path)
{
	lm_pca *p = NULL;
	int rc;

	if ((rc = lm_pca_load(&p, path)) < 0)
		cli_fail(rc, _("cannot read the PCA file"));
	return p;
}

/* ------------------------------------------------------------ build */

static void build_usage(void)
{
	lm_pca_options d = LM_PCA_OPTIONS_INIT;

	printf(_("Usage: %s build [OPTION]... SET -o ENV.pca\n"), cli_program());
	printf(_("Compute the mean scan, the covariance and its eigenvectors of the scan\n"
		 "set SET (binary or text, see lasmap/scanset.h), keep the principal ones,\n"
		 "project every scan and save it all to ENV.pca. Rays without echo count\n"
		 "as the maximum range.\n\n"));
	printf(_("  -o, --output FILE    the PCA file to write (required)\n"));
	printf(_("      --variance V     keep the fewest eigenvectors holding this share\n"
		 "                       of the variance (default %g)\n"), d.variance);
	printf(_("      --eigens K       keep exactly K eigenvectors instead\n"));
	printf(_("      --max-range M    readings beyond M metres, like rays without echo,\n"
		 "                       count as M; 0 = the set's maximum range\n"
		 "                       (default %g)\n"), d.max_range_m);
	printf(_("      --world FILE     record the world map the set was simulated in,\n"
		 "                       for the verified localization (default: the world\n"
		 "                       the set carries, if any)\n"));
	printf(_("      --block N        scans per BLAS block (default %zu)\n"), d.block_scans);
	printf(_("      --threads N      threads reading and multiplying a binary set's\n"
		 "                       blocks, 1 to %d; 0 = one per processor (default)\n"),
	       LM_PCA_MAX_THREADS);
	printf(_("      --memory MB      keep a text set in memory between the two passes\n"
		 "                       if it takes at most MB megabytes (a binary set is\n"
		 "                       read twice); 0 = read twice (default %zu)\n"),
	       d.cache_bytes >> 20);
	printf(_("  -q, --quiet          print no summary\n"));
	printf(_("  -h, --help           show this help and exit\n\n"));
	printf(_("A progress bar is shown on a terminal. Exit status: 0 on success, 1 if\n"
		 "the set cannot be read or analysed, 2 on bad usage.\n"));
}

typedef struct bar {
	cli_progress p;
	const char *phase;
	size_t scans;
} bar;

/* The library's phase names, for the catalogue. */
static const char *const phase_names[] = {
	N_("covariance"), N_("eigenvectors"), N_("projection")
};

static void on_progress(void *ctx, double f, const char *phase)
{
	bar *b = ctx;
	size_t total = strcmp(phase, phase_names[1]) ? b->scans : 1;

	if (b->phase != phase) {
		if (b->phase)
			cli_progress_end(&b->p);
		b->phase = phase;
		cli_progress_start(&b->p, _(phase), total);
	}
	cli_progress_update(&b->p, (size_t)(f * (double)total + 0.5));
}

/* How many scans a set holds, for the progress bar (0 if unknown). A
 * pipe can be read only once: by the build. */
static size_t set_count(const char *path)
{
	lm_scanset_reader *r = NULL;
	struct stat st;
	size_t n = 0;

	if (stat(path, &st) == 0 && S_ISREG(st.st_mode) &&
	    lm_scanset_reader_open(&r, path) == 0)
		n = (size_t)lm_scanset_reader_info(r)->count;
	lm_scanset_reader_close(r);
	return n;
}

static double file_mb(const char *path)
{
	struct stat st;

	return stat(path, &st) == 0 ? (double)st.st_size / 1e6 : 0.0;
}

int pca_cmd_build(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "output", required_argument, NULL, 'o' },
		{ "variance", required_argument, NULL, 'v' },
		{ "eigens", required_argument, NULL, 'k' },
		{ "world", required_argument, NULL, 'w' },
		{ "max-range", required_argument, NULL, 'r' },
		{ "block", required_argument, NULL, 'b' },
		{ "memory", required_argument, NULL, 'm' },
		{ "threads", required_argument, NULL, 't' },
		{ "quiet", no_argument, NULL, 'q' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	const char *out = NULL, *wpath;
	char *world_abs = NULL;
	const lm_scanset_info *g;
	lm_pca_timing t;
	lm_pca *p = NULL;
	double t0, t_save, total, asked;
	uint32_t crc;
	bar b = { { 0 }, NULL, 0 };
	int quiet = 0, c, rc, variance_given = 0;
	long v;

	while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
		switch (c) {
		case 'o': out = optarg; break;
		case 'v':
			if (cli_parse_double(optarg, &o.variance) < 0 ||
			    !(o.variance > 0.0 && o.variance <= 1.0))
				cli_usage_error(_("--variance must be a share in (0, 1]"));
			variance_given = 1;
			break;
		case 'k':
			if (cli_parse_long(optarg, 1, LM_SCAN_MAX_RAYS, &v) < 0)
				cli_usage_error(_("--eigens must be a whole number from 1 to %d"),
						LM_SCAN_MAX_RAYS);
			o.eigens = (size_t)v;
			break;
		case 'w': o.world_path = optarg; break;
		case 'r':
			if (cli_parse_double(optarg, &o.max_range_m) < 0 || !(o.max_range_m >= 0.0) ||
			    !isfinite(o.max_range_m))
				cli_usage_error(_("--max-range must be a number of metres >= 0"));
			break;
		case 'b':
			if (cli_parse_long(optarg, 1, 1L << 24, &v) < 0)
				cli_usage_error(_("--block must be a whole number of scans"));
			o.block_scans = (size_t)v;
			break;
		case 'm':
			if (cli_parse_long(optarg, 0, 1L << 40, &v) < 0)
				cli_usage_error(_("--memory must be a whole number of megabytes"));
			o.cache_bytes = (size_t)v << 20;
			break;
		case 't':
			if (cli_parse_long(optarg, 0, LM_PCA_MAX_THREADS, &v) < 0)
				cli_usage_error(_("--threads must be a whole number from 0 to %d"),
						LM_PCA_MAX_THREADS);
			o.threads = (unsigned int)v;
			break;
		case 'q': quiet = 1; break;
		case 'h': build_usage(); return CLI_EXIT_OK;
		default: cli_bad_option(argv);
		}
	}
	if (argc - optind != 1)
		cli_usage_error(_("build: expected one scan set"));
	if (!out)
		cli_usage_error(_("build: no output file (-o ENV.pca)"));
	if (variance_given && o.eigens)
		cli_usage_error(_("--variance and --eigens exclude each other"));
	if (o.world_path) {
		/* Recorded absolute, so that the PCA works from any directory. */
		world_abs = realpath(o.world_path, NULL);
		if (!world_abs)
			cli_fail(lm_error_set(LM_EIO, "%s: %s", o.world_path, strerror(errno)),
				 _("cannot find the world map"));
		o.world_path = world_abs;
	}
	b.scans = set_count(argv[optind]);
	o.progress = on_progress;
	o.progress_ctx = &b;
	/* The build's own threads each call BLAS (a binary set's lanes; a
	 * text set's reader beside it): BLAS threads would only compete
	 * with them (docs/BENCHMARKS.md). */
	lm_pca_blas_threads(1);
	t0 = cli_now();
	rc = lm_pca_build(&p, argv[optind], &o);
	if (b.phase)
		cli_progress_end(&b.p);
	if (rc < 0)
		cli_fail(rc, _("cannot build the PCA of %s"), argv[optind]);
	t_save = cli_now();
	if ((rc = lm_pca_save(p, out)) < 0)
		cli_fail(rc, _("cannot write the PCA file"));
	total = cli_now() - t0;
	t_save = cli_now() - t_save;
	if (!quiet) {
		g = lm_pca_geometry(p);
		t = lm_pca_build_timing(p);
		asked = o.eigens ? -1.0 : o.variance;
		cli_printf_c(_("wrote %s (%.1f MB)\n"), out, file_mb(out));
		cli_printf_c(_("scans:        %zu of %zu rays, from %.3f deg every %.3f deg, maximum range %.3f m\n"),
			     lm_pca_count(p), g->rays, LM_RAD2DEG(g->start_angle),
			     LM_RAD2DEG(g->step), g->max_range);
		if (asked > 0.0)
			cli_printf_c(_("eigenvectors: %zu of %zu, holding %.2f %% of the variance (asked: %.2f %%)\n"),
				     lm_pca_eigens(p), lm_pca_dim(p),
				     100.0 * lm_pca_variance_held(p), 100.0 * asked);
		else
			cli_printf_c(_("eigenvectors: %zu of %zu (asked), holding %.2f %% of the variance\n"),
				     lm_pca_eigens(p), lm_pca_dim(p),
				     100.0 * lm_pca_variance_held(p));
		if (lm_pca_world(p, &wpath, &crc) == 0)
			cli_printf_c(_("world:        %s (grid checksum %08x)\n"), wpath,
				     (unsigned)crc);
		else
			cli_printf_c(_("world:        none recorded (the verified method will need --world)\n"));
		cli_printf_c(_("time:         covariance pass %.2f s, eigenvectors %.2f s, projection pass %.2f s (reading, all threads' time: %.2f s), save %.2f s; total %.2f s\n"),
			     t.covariance_s, t.eigen_s, t.projection_s, t.read_s, t_save, total);
	}
	lm_pca_free(p);
	free(world_abs);
	return CLI_EXIT_OK;
}

/* ------------------------------------------------------------- info */

static void info_usage(void)
{
	printf(_("Usage: %s info [OPTION]... ENV.pca\n"), cli_program());
	printf(_("Show what a PCA file holds: the scan geometry, the numbers of scans and\n"
		 "of eigenvectors, the eigenvalues kept with the share of the variance\n"
		 "they hold, and the world map it was built in.\n\n"));
	printf(_("      --all          list every eigenvalue, not only those kept\n"));
	printf(_("  -h, --help         show this help and exit\n"));
}

int pca_cmd_info(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "all", no_argument, NULL, 'a' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	const lm_scanset_info *g;
	const float *ev;
	const char *wpath;
	double total = 0.0, sum = 0.0;
	size_t i, n, show;
	uint32_t crc;
	lm_pca *p;
	int c, all = 0;

	while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
		switch (c) {
		case 'a': all = 1; break;
		case 'h': info_usage(); return CLI_EXIT_OK;
		default: cli_bad_option(argv);
		}
	}
	if (argc - optind != 1)
		cli_usage_error(_("info: expected one PCA file"));
	p = pca_load_or_fail(argv[optind]);
	g = lm_pca_geometry(p);
	ev = lm_pca_eigenvalues(p);
	n = lm_pca_dim(p);
	for (i = 0; i < n; i++)
		total += ev[i] > 0.0f ? ev[i] : 0.0;
	/* The original's field names, kept in the file format, glossed. */
	cli_printf_c(_("(in parentheses: the field names of the original's PCA files)\n"));
	cli_printf_c(_("scans (num_muestras):       %zu\n"), lm_pca_count(p));
	cli_printf_c(_("dimension (pca_mat_dim):    %zu rays, from %.3f deg every %.3f deg, maximum range %.3f m\n"),
		     n, LM_RAD2DEG(g->start_angle), LM_RAD2DEG(g->step), g->max_range);
	cli_printf_c(_("eigenvectors (num_eigens):  %zu, holding %.2f %% of the variance\n"),
		     lm_pca_eigens(p), 100.0 * lm_pca_variance_held(p));
	cli_printf_c(_("total variance:             %.3f m^2\n"), total);
	if (lm_pca_world(p, &wpath, &crc) == 0)
		cli_printf_c(_("world:                      %s (grid checksum %08x)\n"), wpath,
			     (unsigned)crc);
	else
		cli_printf_c(_("world:                      none recorded\n"));
	show = all ? n : lm_pca_eigens(p);
	cli_printf_c(_("eigenvalues (m^2, share, cumulative share):\n"));
	for (i = 0; i < show; i++) {
		double v = ev[i] > 0.0f ? ev[i] : 0.0;

		sum += v;
		cli_printf_c("%5zu %12.3f %8.4f %% %8.4f %%%s\n", i + 1, (double)ev[i],
			     total > 0.0 ? 100.0 * v / total : 0.0,
			     total > 0.0 ? 100.0 * sum / total : 0.0,
			     i + 1 == lm_pca_eigens(p) && all ? _("  <- last kept") : "");
	}
	lm_pca_free(p);
	return CLI_EXIT_OK;
}

/* ------------------------------------------------------------- main */

int main(int argc, char **argv)
{
	const char *cmd;

	cli_init("lasmap-pca");
	if (argc < 2)
		cli_usage_error(_("expected a command: build, info, localize, eval or track"));
	cmd = argv[1];
	if (!strcmp(cmd, "-h") || !strcmp(cmd, "--help")) {
		usage();
		return CLI_EXIT_OK;
	}
	if (!strcmp(cmd, "-V") || !strcmp(cmd, "--version")) {
		printf("lasmap-pca (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
		return CLI_EXIT_OK;
	}
	if (!strcmp(cmd, "build"))
		return pca_cmd_build(argc - 1, argv + 1);
	if (!strcmp(cmd, "info"))
		return pca_cmd_info(argc - 1, argv + 1);
	if (!strcmp(cmd, "localize"))
		return pca_cmd_localize(argc - 1, argv + 1);
	if (!strcmp(cmd, "eval"))
		return pca_cmd_eval(argc - 1, argv + 1);
	if (!strcmp(cmd, "track"))
		return pca_cmd_track(argc - 1, argv + 1);
	cli_usage_error(_("unknown command '%s': expected build, info, localize, eval or track"), cmd);
}
