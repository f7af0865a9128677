/* lasmap-pca: the commands, and what they share. */
#ifndef LM_PCA_CLI_H
#define LM_PCA_CLI_H

#include <lasmap.h>

/* The commands: argc/argv start at the command's name. */
int pca_cmd_build(int argc, char **argv);
int pca_cmd_info(int argc, char **argv);
int pca_cmd_localize(int argc, char **argv);
int pca_cmd_eval(int argc, char **argv);
int pca_cmd_track(int argc, char **argv);

/* Load a PCA file or exit 1 with the loader's detail. */
lm_pca *pca_load_or_fail(const char *path);

/* The options of localize and eval that choose and tune the method,
 * parsed by pca_locate_option(); `plain_original` remembers that
 * --method plain was asked without --occlusion or --trim, which then
 * mean the original's method. */
typedef struct pca_locate_args {
	lm_pca_locate_options o;
	const char *world;   /* --world */
	int occlusion_given, trim_given;
} pca_locate_args;

void pca_locate_args_init(pca_locate_args *a);

/* Handle one of the shared options (getopt_long codes below); returns 1
 * if it was one. */
int pca_locate_option(pca_locate_args *a, int c, const char *arg);

/* The --help text of the shared options. */
void pca_locate_usage(void);

/* The localizer of the chosen method: the world is --world or the one
 * the PCA records. Exits on failure. *world_out receives the world (free
 * it after the localizer), or NULL for the plain method. */
lm_pca_locator *pca_locator_or_fail(const lm_pca *pca, pca_locate_args *a,
				    lm_world **world_out);

/* The scans a command reads: a scan set, one scan file or a CARMEN log,
 * told apart by their first bytes (a pipe is read once: lm_input keeps
 * it for the sniffing). */
typedef struct pca_source {
	const char *path;
	lm_scanset_reader *set;
	lm_carmen_reader *log;
	lm_scan *one;
	lm_input *in;
	size_t count;  /* scans to expect, 0 if unknown */
	size_t served; /* scans handed out so far */
} pca_source;

/* Open @path; a scan set must have the PCA's geometry. Exits on errors. */
void pca_source_open(pca_source *s, const char *path, const lm_pca *pca);
void pca_source_close(pca_source *s);

enum {
	PCA_OPT_METHOD = 300,
	PCA_OPT_WORLD,
	PCA_OPT_NO_WORLD_CHECK,
	PCA_OPT_CANDIDATES,
	PCA_OPT_REFINED,
	PCA_OPT_PROPOSALS,
	PCA_OPT_OCCLUSION,
	PCA_OPT_TRIM,
	PCA_OPT_THREADS,
	PCA_OPT_FIELD_WEIGHT,
	PCA_OPT_PROGRESS,
	PCA_OPT_RAY_PENALTY,
	PCA_OPT_RAY_TOLERANCE,
	PCA_OPT_MARGIN,
	PCA_OPT_EXH_KEEP,
	PCA_OPT_SWEEP
};

#define PCA_LOCATE_LONGOPTS \
	{ "method", required_argument, NULL, PCA_OPT_METHOD }, \
	{ "world", required_argument, NULL, PCA_OPT_WORLD }, \
	{ "no-world-check", no_argument, NULL, PCA_OPT_NO_WORLD_CHECK }, \
	{ "candidates", required_argument, NULL, PCA_OPT_CANDIDATES }, \
	{ "refined", required_argument, NULL, PCA_OPT_REFINED }, \
	{ "proposals", required_argument, NULL, PCA_OPT_PROPOSALS }, \
	{ "occlusion", required_argument, NULL, PCA_OPT_OCCLUSION }, \
	{ "trim", required_argument, NULL, PCA_OPT_TRIM }, \
	{ "threads", required_argument, NULL, PCA_OPT_THREADS }, \
	{ "field-weight", required_argument, NULL, PCA_OPT_FIELD_WEIGHT }, \
	{ "progress", no_argument, NULL, PCA_OPT_PROGRESS }, \
	{ "ray-penalty", required_argument, NULL, PCA_OPT_RAY_PENALTY }, \
	{ "ray-tolerance", required_argument, NULL, PCA_OPT_RAY_TOLERANCE }, \
	{ "ambiguity-margin", required_argument, NULL, PCA_OPT_MARGIN }, \
	{ "exhaustive-keep", required_argument, NULL, PCA_OPT_EXH_KEEP }, \
	{ "sweep", required_argument, NULL, PCA_OPT_SWEEP }

#endif
