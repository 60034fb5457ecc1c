/* cli.h - inside the command line (src/cli): the exit codes, the options
 * every command parses, and what the files of the command line share:
 *   main.c      main(), the signals, the command table, the one mapping of
 *               an error to the exit status (cli_exit_of)
 *   options.c   the usage text and the options (getopt_long), a command's
 *               model or study read from its file and --set
 *   print.c     what the user reads: summaries, tables, progress lines,
 *               errors
 *   commands.c  the commands: each takes its options, calls the library
 *               and picks its exit status
 * Only the command line prints and picks exit codes: 0 success, 1 a
 * simulation failed, 2 bad input or usage, 3 an output could not be
 * written, 130 interrupted. */
#ifndef CS_CLI_H
#define CS_CLI_H

#include <getopt.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>

#include "cs_batch.h"
#include "cs_config.h"
#include "cs_files.h"
#include "cs_math.h"
#include "cs_metrics.h"
#include "cs_mpi.h"
#include "cs_optim.h"
#include "cs_params.h"
#include "cs_report.h"
#include "cs_results.h"
#include "cs_rig.h"
#include "cs_rig_experiments.h"
#include "cs_sim.h"
#include "cs_simulate.h"
#include "cs_study.h"
#include "cs_synth.h"
#include "cs_sys.h"
#include "cs_timeseries.h"
#include "cs_version.h"

enum { EXIT_RUN_FAILED = 1, EXIT_BAD_INPUT = 2, EXIT_IO = 3, EXIT_INTERRUPTED = 130 };

/* the one mapping of a failure to the exit status: an I/O error is 3 (an
 * output could not be written), an interruption 130, and any other error
 * `other`: EXIT_BAD_INPUT where nothing ran yet, EXIT_RUN_FAILED after a
 * run, or EXIT_BY_CODE: 1 for the errors of a run (diverged, friction
 * loop, tolerance, mass matrix, equilibrium), 2 for the others */
enum { EXIT_BY_CODE = -1 };

/* what the commands take: [FILE] and these options */
typedef struct {
  const char *file;          /* the positional argument */
  const char *file2;         /* a second one (synth) */
  const char *out;           /* --out DIR */
  int nset;                  /* --set NAME=VALUE, in order */
  const char *set[256];
  int markdown, ini, resume; /* --markdown, --ini, --resume */
  int overwrite;             /* --overwrite */
  double max_output;         /* --max-output BYTES */
  int threads;               /* --threads N */
  const char *columns;       /* synth */
  long every;
  unsigned long long seed;
  int nnoise;
  const char *noise[CS_SYNTH_MAX_NOISE];
} options;

enum { O_SET = 1, O_OUT, O_MARKDOWN, O_INI, O_THREADS, O_RESUME, O_COLUMNS, O_EVERY, O_NOISE, O_SEED, O_OVERWRITE,
       O_MAX_OUTPUT };

/* the bytes a folder keeps free for its last words (metrics.csv,
 * manifest.ini, report.md: a few 4 KiB blocks) */
#define FRICTION_RESERVE ((size_t)8 << 10)
#define DEFAULT_MAX_OUTPUT 4294967296.0 /* 4 GiB */

/* the options several commands share */
#define OPT_SET {"set", required_argument, NULL, O_SET}
#define OPT_OUT {"out", required_argument, NULL, O_OUT}
#define OPT_OVERWRITE {"overwrite", no_argument, NULL, O_OVERWRITE}
#define OPT_MAX_OUTPUT {"max-output", required_argument, NULL, O_MAX_OUTPUT}
#define OPT_END {NULL, 0, NULL, 0}

/* the progress line of a long simulate: after 3 s, then every 10 s (or in
 * place on a terminal) */
typedef struct {
  double t0, last;
  int tty, shown;
} sim_progress;

/* the progress line of a study's run */
typedef struct {
  int tty;
  int first;                 /* cases done before this run (resumed) */
  double last;               /* elapsed at the last plain line */
} progress_state;

/* SIGINT and SIGTERM set this (main.c) */
extern volatile sig_atomic_t cli_interrupted;

/* ---- main.c */
int cli_exit_of(const csError *e, int other);

/* ---- options.c: the options */
void cli_usage(FILE *f);
int cli_parse_options(int argc, char **argv, const struct option *allowed, int positional, options *o);
int cli_model_command(int argc, char **argv, const struct option *opts, options *o, csModel *m);
void cli_model_name(const options *o, char *name, size_t size);
void cli_simulate_dir(const options *o, char *buf, size_t size);
int cli_load_study(const char *file, csStudy **st);

/* ---- print.c: what is printed */
void cli_print_error(const csError *e);
void cli_bytes_text(double b, char *buf, size_t n);
int cli_output_too_large(double bytes, const char *what, double limit, const char *fix);
void cli_simulate_summary(const char *dir, const csSimulateReport *rep);
void cli_on_sim_progress(void *user, double t, double duration);
void cli_on_sim_started(void *user, const csModel *m, const char *integ);
void cli_params_ini(const csModel *m);
void cli_params_table(const csModel *m, int markdown);
void cli_list_table(int n, const char *(*name)(int), const char *(*unit)(int), const char *(*desc)(int),
                    int markdown);
void cli_friction_summary(const csRig *r, const csRigReport *rep);
void cli_progress(void *user, int done, int total, int failed, double elapsed);
void cli_optim_progress(void *user, int evals, int failed, double best, double elapsed);
void cli_optim_summary(const csStudy *st, const csOptimReport *rep, int written, int report);
int cli_report_failed(const char *dir, const csError *rerr, int rc);
void cli_optim_notice(void *user, const char *text);
/* the study as read; with_start: a fit's start from the data too (check) */
void cli_describe_study(const csStudy *st, int with_start);
int cli_list_bare_angles(const char *file, int study, int shown);
void cli_window_note(const csStudy *st);

/* ---- commands.c: the commands */
int cli_cmd_simulate(int argc, char **argv);
int cli_cmd_params(int argc, char **argv);
int cli_cmd_metrics(int argc, char **argv);
int cli_cmd_columns(int argc, char **argv);
int cli_cmd_friction(int argc, char **argv);
int cli_cmd_synth(int argc, char **argv);
int cli_cmd_report(int argc, char **argv);
int cli_cmd_check(int argc, char **argv);
int cli_cmd_run(int argc, char **argv);

#endif
