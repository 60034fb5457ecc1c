/* main.c - the cranesim command line: the options of each command
 * (getopt_long), the commands, what the user reads on the terminal, and
 * the exit status.  Only this file prints to the user and picks exit
 * codes: 0 success, 1 a simulation failed, 2 bad input or usage, 3 an
 * output could not be written, 130 interrupted. */
#include <getopt.h>
#include <math.h>
#include <nlopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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
#include "cs_sensitivity.h"
#include "cs_sim.h"
#include "cs_simulate.h"
#include "cs_study.h"
#include "cs_synth.h"
#include "cs_sys.h"
#include "cs_timeseries.h"
#include "cs_version.h"

enum { EXIT_RUN_FAILED = 1, EXIT_BAD_INPUT = 2, EXIT_IO = 3, EXIT_INTERRUPTED = 130 };

/* SIGINT and SIGTERM set this; every long command stops soon after, with
 * the valid part of its output written and marked interrupted */
static volatile sig_atomic_t interrupted = 0;

static void on_signal(int sig) {
  (void)sig;
  interrupted = 1;
}

static const double RAD2DEG = 180.0 / CS_PI;

static void usage(FILE *f) {
  fprintf(f,
          "cranesim %s - truck-mounted crane dynamics with LuGre joint friction\n"
          "\n"
          "usage:\n"
          "  cranesim simulate [MODEL.ini] [--set NAME=VALUE]... [--out DIR] [--overwrite] [--max-output BYTES]\n"
          "      simulate the crane (the embedded default without a file); writes\n"
          "      DIR/timeseries.csv and DIR/metrics.csv (DIR: results/<model>)\n"
          "  cranesim check STUDY.ini [--max-output BYTES]\n"
          "      validate a study without running it; prints its cases and output size\n"
          "  cranesim run STUDY.ini [--threads N] [--resume] [--out DIR] [--overwrite] [--max-output BYTES]\n"
          "      run a study's cases in parallel into DIR (results/<study name>)\n"
          "      --overwrite: write into a folder of another study or kind;\n"
          "      --max-output: refuse a run that would write more (4 GiB)\n"
          "  cranesim report RESULTS_DIR\n"
          "      (re)write RESULTS_DIR/report.md; `make plots RESULTS=DIR` also plots\n"
          "  cranesim synth IN.csv OUT.csv --columns A,NEW=OLD [--every N] [--noise COL=SIGMA]... [--seed S]\n"
          "      synthetic measurements from a time series: columns, rows, noise\n"
          "  cranesim friction [MODEL.ini] [--set rig.NAME=VALUE]... [--out DIR] [--overwrite]\n"
          "      the LuGre element on the single-mass rig of Canudas de Wit et\n"
          "      al. (1995); writes CSV files to DIR (results/friction)\n"
          "  cranesim params [MODEL.ini] [--set NAME=VALUE]... [--markdown | --ini]\n"
          "      every parameter: name, unit, value, bounds, description; --ini\n"
          "      writes a complete model file to edit\n"
          "  cranesim metrics [--markdown] | cranesim columns [--markdown]\n"
          "      the metrics of metrics.csv, the columns of timeseries.csv\n"
          "  cranesim --version | --help\n"
          "\n"
          "exit status: 0 success, 1 a simulation failed, 2 bad input or usage,\n"
          "3 an output could not be written, 130 interrupted\n",
          CS_VERSION);
}

static void print_error(const csError *e) {
  char buf[1024];
  cs_error_format(e, buf, sizeof buf);
  fprintf(stderr, "cranesim: error: %s\n", buf);
}

/* the one mapping of a failure to the exit status: an I/O error is 3 (an
 * output could not be written), an interruption 130, and any other error
 * `other`: EXIT_BAD_INPUT where nothing ran yet, EXIT_RUN_FAILED after a
 * run, or EXIT_BY_CODE: 1 for the errors of a run (diverged, friction
 * loop, tolerance, mass matrix, equilibrium), 2 for the others */
enum { EXIT_BY_CODE = -1 };
static int exit_of(const csError *e, int other) {
  if (e->code == CS_ERR_IO) return EXIT_IO;
  if (e->code == CS_ERR_CANCELLED) return EXIT_INTERRUPTED;
  if (other != EXIT_BY_CODE) return other;
  if (e->code == CS_ERR_DIVERGED || e->code == CS_ERR_FRICTION || e->code == CS_ERR_TOLERANCE ||
      e->code == CS_ERR_NOT_SPD || e->code == CS_ERR_EQUILIBRIUM)
    return EXIT_RUN_FAILED;
  return EXIT_BAD_INPUT;
}

/* ---- options ------------------------------------------------------------------ */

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

/* a whole number in [lo, hi] */
static int whole(const char *text, long long lo, long long hi, long long *v) {
  char *end;
  *v = strtoll(text, &end, 10);
  return text[0] && *end == '\0' && *v >= lo && *v <= hi;
}

static int take_option(int c, const char *name, options *o) {
  long long v;
  switch (c) {
    case O_SET:
      if (o->nset == (int)(sizeof o->set / sizeof *o->set)) break;
      o->set[o->nset++] = optarg;
      return 0;
    case O_OUT: o->out = optarg; return 0;
    case O_MARKDOWN: o->markdown = 1; return 0;
    case O_INI: o->ini = 1; return 0;
    case O_RESUME: o->resume = 1; return 0;
    case O_OVERWRITE: o->overwrite = 1; return 0;
    case O_MAX_OUTPUT: {
      char *end;
      double b = strtod(optarg, &end);
      if (optarg[0] && *end == '\0' && b >= 1 && isfinite(b)) { o->max_output = b; return 0; }
      fprintf(stderr, "cranesim: error: --max-output: '%s' is not a number of bytes >= 1\n", optarg);
      return EXIT_BAD_INPUT;
    }
    case O_COLUMNS: o->columns = optarg; return 0;
    case O_THREADS:
      if (whole(optarg, 1, 4096, &v)) { o->threads = (int)v; return 0; }
      fprintf(stderr, "cranesim: error: --threads: '%s' is not a thread count\n", optarg);
      return EXIT_BAD_INPUT;
    case O_EVERY:
      if (whole(optarg, 1, 1000000000, &v)) { o->every = (long)v; return 0; }
      fprintf(stderr, "cranesim: error: --every: '%s' is not a whole number >= 1\n", optarg);
      return EXIT_BAD_INPUT;
    case O_SEED:
      if (whole(optarg, 0, 9223372036854775807LL, &v)) { o->seed = (unsigned long long)v; return 0; }
      fprintf(stderr, "cranesim: error: --seed: '%s' is not a whole number >= 0\n", optarg);
      return EXIT_BAD_INPUT;
    case O_NOISE:
      if (o->nnoise == CS_SYNTH_MAX_NOISE) break;
      o->noise[o->nnoise++] = optarg;
      return 0;
  }
  fprintf(stderr, "cranesim: error: %s: too many\n", name);
  return EXIT_BAD_INPUT;
}

/* parse argv (after the command) with the options `allowed`; at most
 * `positional` plain arguments */
static int parse_options(int argc, char **argv, const struct option *allowed, int positional, options *o) {
  memset(o, 0, sizeof *o);
  o->every = 1;
  o->seed = 1;
  o->max_output = DEFAULT_MAX_OUTPUT;
  opterr = 0;
  optind = 0; /* glibc: start afresh */
  int c, idx = 0;
  while ((c = getopt_long(argc, argv, ":", allowed, &idx)) != -1) {
    if (c == ':' || c == '?') {
      if (c == ':') fprintf(stderr, "cranesim: error: %s needs a value\n", argv[optind - 1]);
      else fprintf(stderr, "cranesim: error: unknown option '%s'\n", argv[optind - 1]);
      return EXIT_BAD_INPUT;
    }
    int rc = take_option(c, allowed[idx].name, o);
    if (rc) return rc;
  }
  for (int i = optind; i < argc; i++) {
    if (i - optind >= positional) {
      fprintf(stderr, "cranesim: error: unexpected argument '%s'\n", argv[i]);
      return EXIT_BAD_INPUT;
    }
    if (!o->file) o->file = argv[i];
    else o->file2 = argv[i];
  }
  return 0;
}

#define OPT_SET {"set", required_argument, NULL, O_SET}
#define OPT_OUT {"out", required_argument, NULL, O_OUT}
#define OPT_OVERWRITE {"overwrite", no_argument, NULL, O_OVERWRITE}
#define OPT_MAX_OUTPUT {"max-output", required_argument, NULL, O_MAX_OUTPUT}
#define OPT_END {NULL, 0, NULL, 0}

/* the model of simulate, friction and params: the file, then --set in order */
static int load_model(const options *o, csModel *m);

/* the options of a command that takes a model (opts), then the model */
static int model_command(int argc, char **argv, const struct option *opts, options *o, csModel *m) {
  int rc = parse_options(argc, argv, opts, 1, o);
  return rc ? rc : load_model(o, m);
}

static int load_model(const options *o, csModel *m) {
  csError err;
  cs_error_clear(&err);
  cs_model_default(m);
  csStatus s = o->file ? cs_config_load(m, o->file, &err) : CS_OK;
  for (int i = 0; s == CS_OK && i < o->nset; i++) s = cs_config_set_arg(m, o->set[i], &err);
  if (s == CS_OK) s = cs_model_finalize(m, &err);
  if (s == CS_OK) return 0;
  cs_model_release(m);
  print_error(&err);
  return EXIT_BAD_INPUT;
}

/* the name of a model file's runs: its file name without .ini, or
 * "default" (the folder's owner in its manifest, whatever the path typed) */
static void model_name(const options *o, char *name, size_t size) {
  snprintf(name, size, "default");
  if (o->file) {
    const char *b = strrchr(o->file, '/');
    b = b ? b + 1 : o->file;
    int n = (int)strlen(b);
    if (n > 4 && strcmp(b + n - 4, ".ini") == 0) n -= 4;
    snprintf(name, size, "%.*s", n, b);
  }
}

/* the folder of simulate: --out, or results/<the model file's name without
 * .ini>, or results/default */
static void simulate_dir(const options *o, char *buf, size_t size) {
  char name[256];
  model_name(o, name, sizeof name);
  cs_results_dir(buf, size, o->out, name);
}


/* ---- the size of the output ----------------------------------------------------- */

static void bytes_text(double b, char *buf, size_t n) {
  if (b >= 1e9) snprintf(buf, n, "%.3g GB", b / 1e9);
  else if (b >= 1e6) snprintf(buf, n, "%.3g MB", b / 1e6);
  else snprintf(buf, n, "%.3g kB", b / 1e3);
}

/* 0 when a run's estimated output is within --max-output; else says so
 * (with the figure and what makes it) and gives the exit status */
static int output_too_large(double bytes, const char *what, double limit, const char *fix) {
  if (bytes <= limit) return 0;
  char a[32], b[32];
  bytes_text(bytes, a, sizeof a);
  bytes_text(limit, b, sizeof b);
  fprintf(stderr, "cranesim: error: --max-output: this run would write about %s (%.4g bytes; %s), more than "
          "the %s allowed (%.0f bytes): %s, or raise --max-output BYTES\n", a, bytes, what, b, limit, fix);
  return EXIT_BAD_INPUT;
}

/* ---- simulate ------------------------------------------------------------------ */

/* the state of a finished run and why, for its manifest */
static csRunState run_state(csStatus st, const csError *why, char *reason, size_t n) {
  reason[0] = '\0';
  if (st == CS_OK) return CS_STATE_COMPLETE;
  cs_error_format(why, reason, (int)n);
  return st == CS_ERR_CANCELLED ? CS_STATE_INTERRUPTED : CS_STATE_FAILED;
}

static void simulate_summary(const char *dir, const csSimulateReport *rep) {
  const csMetrics *mt = &rep->metrics;
  csStatus st = rep->run;
  double wall = rep->wall;
  int written = rep->files == CS_OK;
  printf("cranesim simulate: %s, %g s simulated in %.2f s wall (%.3g s per "
         "simulated second), %s, %ld steps, %ld right-hand sides\n",
         st == CS_OK ? "ok" : st == CS_ERR_CANCELLED ? "INTERRUPTED" : "FAILED", mt->t_end, wall,
         mt->t_end > 0 ? wall / mt->t_end : 0.0, rep->integ, rep->steps, rep->rhs_calls);
  printf("  max sway            %8.3f deg at t = %.2f s\n", mt->max_sway * RAD2DEG, mt->t_max_sway);
  double rs = cs_metric_value(mt, CS_METRIC_residual_sway);
  if (isfinite(rs))
    printf("  residual sway       %8.3f deg (along the boom %.3f, across %.3f) in the %g s after t = %.2f s\n",
           rs * RAD2DEG, cs_metric_value(mt, CS_METRIC_residual_sway_radial) * RAD2DEG,
           cs_metric_value(mt, CS_METRIC_residual_sway_tangential) * RAD2DEG, mt->residual_window, mt->t_drive_end);
  else
    printf("  residual sway       does not apply: the run ended before t_drive_end %.2f s + metrics.residual_window "
           "%g s\n", mt->t_drive_end, mt->residual_window);
  printf("  peak drive torque   %10.4g %10.4g %10.4g N m (joints 2, 3, 4)\n", mt->tdr_peak[0], mt->tdr_peak[1],
         mt->tdr_peak[2]);
  printf("  peak drive force    %10.4g N (telescope)\n", mt->tdr_peak[3]);
  printf("  peak friction       %10.4g %10.4g %10.4g N m, %.4g N\n", mt->sf_peak[0], mt->sf_peak[1], mt->sf_peak[2],
         mt->sf_peak[3]);
  printf("  peak rope tension   %10.4g N\n", mt->rope_peak);
  printf("  min support force   %10.4g N at support %d, t = %.2f s%s\n", mt->fsz_min, mt->fsz_min_support,
         mt->t_fsz_min, mt->fsz_min < 0 ? " (would lift off)" : "");
  printf("  load at the end     (%.4f, %.4f, %.4f) m\n", mt->final_load[0], mt->final_load[1], mt->final_load[2]);
  if (written) printf("  written: %s/timeseries.csv, metrics.csv, manifest.ini, report.md\n", dir);
}

/* the wall time of an RK4 run, said before it starts when it is over a
 * minute: from the measured cost of a step of the default crane (about 14
 * us with friction, 9 us without, docs/benchmarks.md); an adaptive run's
 * cost is not known in advance, its progress line says it */
static void simulate_estimate(const csModel *m) {
  if (m->integrator != CS_INTEG_RK4 || !(m->dt > 0)) return;
  double steps = m->duration / m->dt, secs = steps * (m->friction ? 14e-6 : 9e-6);
  if (secs < 60) return;
  char el[32];
  long t = lround(secs);
  if (t >= 86400) snprintf(el, sizeof el, "%.1f days", secs / 86400);
  else if (t >= 3600) snprintf(el, sizeof el, "%.1f hours", secs / 3600);
  else snprintf(el, sizeof el, "%ld minutes", (t + 30) / 60);
  fprintf(stderr, "cranesim: this run will take about %s (%.3g RK4 steps of %g s at about %.0f us each); "
          "Ctrl-C stops it with the valid part written. CVODE is much faster: --set sim.integrator=cvode\n",
          el, steps, m->dt, m->friction ? 14.0 : 9.0);
}

/* the progress line of a long simulate: after 3 s, then every 10 s (or in
 * place on a terminal) */
typedef struct {
  double t0, last;
  int tty, shown;
} sim_progress;

static void clock_text(double s, char *buf, int n);

static void on_sim_progress(void *user, double t, double duration) {
  sim_progress *p = user;
  double el = cs_wall_clock() - p->t0;
  if (el < 3.0 || t <= 0 || (!p->tty && p->shown && el - p->last < 10.0)) return;
  char a[32], b[32];
  clock_text(el, a, sizeof a);
  clock_text(el / t * (duration - t), b, sizeof b);
  fprintf(stderr, p->tty ? "\r  simulated %.4g of %g s, elapsed %s, left ~%s   " : "  simulated %.4g of %g s, elapsed %s, left ~%s\n",
          t, duration, a, b);
  fflush(stderr);
  p->last = el;
  p->shown = 1;
}

static int simulate(const options *po, csModel *pm);

static int cmd_simulate(int argc, char **argv) {
  static const struct option opts[] = {OPT_SET, OPT_OUT, OPT_OVERWRITE, OPT_MAX_OUTPUT, OPT_END};
  options o;
  csModel m;
  int rc = model_command(argc, argv, opts, &o, &m);
  if (rc) return rc;
  rc = simulate(&o, &m);
  cs_model_release(&m);
  return rc;
}

/* the run has started: what it is, and how long an RK4 run will take */
static void on_sim_started(void *user, const csModel *m, const char *integ) {
  (void)user;
  fprintf(stderr, "cranesim: simulating %g s, %s, friction %s, start %s\n", m->duration, integ,
          m->friction ? "on" : "off", m->initial == CS_INIT_EQUILIBRIUM ? "equilibrium" : "unloaded");
  static const char *const kinds[] = {"none", "zv", "zvd", "ei"};
  for (int j = 0; j < CS_ND; j++) { /* each shaper as designed: its frequency and impulses */
    const csShaper *sh = &m->drive[j].ref.shaper;
    if (sh->nimp < 2) continue;
    fprintf(stderr, "  drive%d shaped: %s at %.4g Hz%s, impulses", j + 2, kinds[sh->kind],
            sh->frequency > 0 ? sh->frequency : cs_pendulum_frequency(m),
            sh->frequency > 0 ? "" : " (the model's pendulum)");
    for (int i = 0; i < sh->nimp; i++) fprintf(stderr, "%s %.4g at %.4g s", i ? "," : "", sh->imp_a[i], sh->imp_t[i]);
    fprintf(stderr, "\n");
  }
  simulate_estimate(m);
}

/* simulate m into its folder (cs_simulate_run) and print what happened */
static int simulate(const options *po, csModel *pm) {
  const options o = *po;
  csModel m;
  cs_model_copy(&m, pm);
  char dir[1024];
  simulate_dir(&o, dir, sizeof dir);
  csError err;
  cs_error_clear(&err);
  char what[300];
  double bytes = cs_estimate_simulate(&m, what, sizeof what);
  int rc = output_too_large(bytes, what, o.max_output, "a larger sim.output_dt or a shorter sim.duration");
  if (rc) return rc;
  char owner[256];
  model_name(&o, owner, sizeof owner);
  sim_progress prog = {cs_wall_clock(), 0, isatty(2), 0};
  csSimulateSpec spec = {dir, owner, o.file, o.overwrite, (const volatile int *)&interrupted, on_sim_started,
                         on_sim_progress, &prog};
  csSimulateReport rep;
  if (cs_simulate_run(&m, &spec, &rep, &err) != CS_OK) {
    print_error(&err);
    cs_model_release(&m);
    return exit_of(&err, EXIT_BY_CODE);
  }
  if (prog.shown && prog.tty) fputc('\n', stderr);
  csStatus st = rep.run;
  if (st != CS_OK && rep.run_err.code != CS_ERR_IO) print_error(&rep.run_err); /* an I/O failure is files_err's */
  if (st != CS_OK && rep.files == CS_OK)
    fprintf(stderr, "cranesim: the run %s (%s); %s/metrics.csv says so, timeseries.csv holds the valid part "
            "up to t = %g s\n", st == CS_ERR_CANCELLED ? "was INTERRUPTED" : "FAILED", cs_status_name(st), dir,
            rep.metrics.t_end);
  simulate_summary(dir, &rep);
  cs_model_release(&m);
  if (rep.files != CS_OK) {
    print_error(&rep.files_err);
    fprintf(stderr, "cranesim: %s holds no time series; metrics.csv and manifest.ini say why where there was room\n",
            dir);
    return EXIT_IO;
  }
  return st == CS_OK ? 0 : exit_of(&rep.run_err, EXIT_BY_CODE);
}

/* ---- params, metrics, columns --------------------------------------------------- */

/* a complete model file: every parameter at its value */
static void params_ini(const csModel *m) {
  printf("; cranesim model file: every parameter of the registry with its\n"
         "; current value.  [section] key = value sets section.key.\n");
  cs_config_write(stdout, m, NULL, 1, NULL);
}

/* a markdown cell: '|' escaped */
static void md_cell(const char *s) {
  for (; *s; s++) {
    if (*s == '|') putchar('\\');
    putchar(*s);
  }
}

static void params_table(const csModel *m, int markdown) {
  if (markdown) printf("| name | unit | default | bounds | description |\n|---|---|---|---|---|\n");
  for (int i = 0; i < cs_param_count(); i++) {
    const csParamInfo *p = cs_param_at(i);
    char val[64], bounds[96];
    cs_param_format(m, p, val, sizeof val);
    if (p->type == CS_PARAM_ENUM) snprintf(bounds, sizeof bounds, "%s", p->choices);
    else if (p->type == CS_PARAM_FILE) snprintf(bounds, sizeof bounds, "FILE.csv [unit]");
    else snprintf(bounds, sizeof bounds, "%s%g, %g]", (p->flags & CS_LO_OPEN) ? "(" : "[", p->lo, p->hi);
    if (markdown) {
      printf("| `%s` | ", p->name);
      md_cell(p->unit);
      printf(" | %s | ", val);
      md_cell(bounds);
      printf(" | ");
      md_cell(p->desc);
      printf(" |\n");
    } else {
      printf("%-24s %-10s %-14s %-26s %s\n", p->name, p->unit, val, bounds, p->desc);
    }
  }
}

static int cmd_params(int argc, char **argv) {
  static const struct option opts[] = {OPT_SET, {"markdown", no_argument, NULL, O_MARKDOWN},
                                       {"ini", no_argument, NULL, O_INI}, OPT_END};
  options o;
  csModel m;
  int rc = model_command(argc, argv, opts, &o, &m);
  if (rc) return rc;
  if (o.ini) params_ini(&m);
  else params_table(&m, o.markdown);
  cs_model_release(&m);
  return 0;
}

/* name, unit and description of a list (metrics or columns) */
static void list_table(int n, const char *(*name)(int), const char *(*unit)(int), const char *(*desc)(int),
                       int markdown) {
  if (markdown) printf("| name | unit | description |\n|---|---|---|\n");
  for (int i = 0; i < n; i++) {
    if (markdown) {
      printf("| `%s` | %s | ", name(i), unit(i));
      md_cell(desc(i));
      printf(" |\n");
    } else {
      printf("%-20s %-6s %s\n", name(i), unit(i), desc(i));
    }
  }
}

static const char *metric_name(int i) { return cs_metric_info(i)->name; }
static const char *metric_unit(int i) { return cs_metric_info(i)->unit; }
static const char *metric_desc(int i) { return cs_metric_info(i)->desc; }
static const char *column_name(int i) { return cs_ts_column(i)->name; }
static const char *column_unit(int i) { return cs_ts_column(i)->unit; }
static const char *column_desc(int i) { return cs_ts_column(i)->desc; }

static int cmd_metrics(int argc, char **argv) {
  static const struct option opts[] = {{"markdown", no_argument, NULL, O_MARKDOWN}, OPT_END};
  options o;
  int rc = parse_options(argc, argv, opts, 0, &o);
  if (!rc) list_table(CS_METRIC_COUNT, metric_name, metric_unit, metric_desc, o.markdown);
  return rc;
}

static int cmd_columns(int argc, char **argv) {
  static const struct option opts[] = {{"markdown", no_argument, NULL, O_MARKDOWN}, OPT_END};
  options o;
  int rc = parse_options(argc, argv, opts, 0, &o);
  if (!rc) list_table(CS_TS_COUNT, column_name, column_unit, column_desc, o.markdown);
  return rc;
}

/* ---- friction ------------------------------------------------------------------- */

static void friction_summary(const csRig *r, const csRigReport *rep) {
  printf("  steady state:  largest difference to the Stribeck curve %.3g N (%d velocities)   -> steady.csv\n",
         rep->steady_worst, 2 * CS_RIG_STEADY_N);
  printf("  presliding:    force +-%g F_s, |x| <= %.3g m, |F| <= %.4g N, loop closure %.3g m   -> presliding.csv\n",
         CS_RIG_PRE_RATIO, rep->pre_xmax, rep->pre_fpeak, rep->pre_closure);
  printf("  frictional lag, v = %g m/s (cos wt + %g):", CS_RIG_LAG_V0, CS_RIG_LAG_OFFSET);
  for (int k = 0; k < CS_RIG_LAG_N; k++) printf(" w %g: loop width %.3g N;", rep->lag_omega[k], rep->lag_width[k]);
  printf("   -> lag.csv\n");
  printf("  stick-slip:    k %g N/m pulled at %g m/s for %g s: %d slips, stuck %.0f %% of the time   -> stickslip.csv\n",
         r->spring, r->pull_speed, CS_RIG_STICKSLIP_S, rep->slips, 100 * rep->stick);
  printf("  break-away:   ");
  for (int k = 0; k < CS_RIG_BREAK_N; k += 3) printf(" %g N/s: %.4g N;", rep->break_rate[k], rep->break_force[k]);
  printf("   -> breakaway.csv\n");
  printf("  chirp:         the velocity a sin(...) swept from %g to %g Hz in %g s, a from %g to %g v_s   -> chirp.csv\n",
         CS_RIG_CHIRP_F0, CS_RIG_CHIRP_F1, CS_RIG_CHIRP_S, CS_RIG_CHIRP_A0, CS_RIG_CHIRP_A1);
}

static int cmd_friction(int argc, char **argv) {
  static const struct option opts[] = {OPT_SET, OPT_OUT, OPT_OVERWRITE, OPT_END};
  options o;
  csModel m;
  int rc = model_command(argc, argv, opts, &o, &m);
  if (rc) return rc;
  const csRig *r = &m.rig;
  printf("LuGre rig: m %g kg, sigma0 %g N/m, sigma1 %g N s/m, sigma2 %g N s/m, F_c %g N, F_s %g N, v_s %g m/s, "
         "RK4 dt %g s\n", r->mass, r->lugre.sigma0, r->lugre.sigma1, r->lugre.sigma2, r->lugre.mu_k, r->lugre.mu_s,
         r->lugre.v_s, r->dt);
  csRigReport rep;
  csError err;
  cs_error_clear(&err);
  char dir[1024];
  cs_results_dir(dir, sizeof dir, o.out, "friction");
  csResults res;
  char owner[256];
  model_name(&o, owner, sizeof owner);
  csResultsSpec spec = {"friction", owner, 0, o.overwrite, FRICTION_RESERVE};
  double t0 = cs_wall_clock();
  csStatus s = cs_results_open(&res, dir, &spec, &err); /* one writer at a time */
  if (s == CS_OK) {
    s = cs_results_manifest(&res, CS_STATE_RUNNING, NULL, NULL, &err);
    if (s == CS_OK) s = cs_rig_experiments(r, dir, (const volatile int *)&interrupted, &rep, &err);
    csManifest mf = {0};
    cs_manifest_set(&mf, "model", "%s", o.file ? o.file : "(the embedded default rig)");
    cs_manifest_set(&mf, "wall_time_s", "%.3f", cs_wall_clock() - t0);
    char reason[700];
    csRunState state = run_state(s, &err, reason, sizeof reason);
    csError merr;
    csStatus ms = cs_results_close(&res, state, reason, &mf, s == CS_OK ? &err : &merr);
    if (s == CS_OK) s = ms;
  }
  cs_model_release(&m);
  if (s != CS_OK) {
    print_error(&err);
    return exit_of(&err, EXIT_BY_CODE);
  }
  friction_summary(r, &rep);
  return 0;
}

/* ---- studies -------------------------------------------------------------------- */

static void clock_text(double s, char *buf, int n) {
  long t = lround(s);
  if (t >= 3600) snprintf(buf, (size_t)n, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else snprintf(buf, (size_t)n, "%ld:%02ld", t / 60, t % 60);
}

typedef struct {
  int tty;
  int first;                 /* cases done before this run (resumed) */
  double last;               /* elapsed at the last plain line */
} progress_state;

static void progress(void *user, int done, int total, int failed, double elapsed) {
  progress_state *p = user;
  if (elapsed == 0.0) p->first = done;
  int now_done = done - p->first, left = total - done;
  char el[32], eta[32] = "?";
  clock_text(elapsed, el, sizeof el);
  if (now_done > 0) clock_text(elapsed / now_done * left, eta, sizeof eta);
  if (p->tty) {
    fprintf(stderr, "\r  %d/%d cases, %d failed, elapsed %s, left ~%s   ", done, total, failed, el, eta);
    if (done == total) fputc('\n', stderr);
  } else if (done == total || elapsed - p->last >= 10.0 || elapsed == 0.0) {
    fprintf(stderr, "  %d/%d cases, %d failed, elapsed %s, left ~%s\n", done, total, failed, el, eta);
    p->last = elapsed;
  }
  fflush(stderr);
}

static void optim_progress(void *user, int evals, int failed, double best, double elapsed) {
  progress_state *p = user;
  char el[32], bs[48];
  clock_text(elapsed, el, sizeof el);
  /* no best yet: a fit's horizon stages see only part of the records */
  if (isfinite(best)) snprintf(bs, sizeof bs, "best %.6g", best);
  else snprintf(bs, sizeof bs, "no whole-record objective yet");
  if (p->tty) {
    fprintf(stderr, "\r  %d evaluations, %d failed, %s, elapsed %s   ", evals, failed, bs, el);
  } else if (elapsed - p->last >= 10.0) {
    fprintf(stderr, "  %d evaluations, %d failed, %s, elapsed %s\n", evals, failed, bs, el);
    p->last = elapsed;
  }
  fflush(stderr);
}

/* a fit's verdict, each parameter's standard error, each record's residuals */
static void fit_summary(const csStudy *st, const csOptimReport *rep) {
  const csFitReport *fr = &rep->fit;
  if (rep->init_note[0]) printf("  %s\n", rep->init_note);
  if (rep->tol_note[0]) printf("  %s\n", rep->tol_note);
  if (rep->starts_note[0]) printf("  %s\n", rep->starts_note);
  printf("  %s\n", fr->verdict_text);
  if (rep->have_best && rep->failed > 0 && rep->fail_count > 0)
    printf("  %d of %d evaluations failed (rejected as steps); the most frequent reason (%d): %s\n", rep->failed,
           rep->evals, rep->fail_count, rep->fail_reason);
  if (!rep->have_best) return;
  for (int k = 0; k < fr->ncombo; k++) printf("  %s\n", fr->combo[k]);
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    printf("  record %-14s %-8s", rec->name, rec->role == CS_ROLE_FIT ? "fit" : "validate");
    if (!fr->ok[r]) {
      printf(" failed: %s\n", fr->reason[r]);
      continue;
    }
    printf(" mean squared residual %.3g; RMS", fr->chi2[r]);
    for (int c = 0; c < rec->nch; c++) printf(" %s %.3g", rec->ch[c].name, fr->rms[r][c]);
    printf("\n");
  }
}

static void optim_summary(const csStudy *st, const csOptimReport *rep, int written, int report) {
  int fit = st->kind == CS_KIND_FIT;
  if (!rep->have_best) { /* nothing to show as a result */
    printf("%s: %d evaluations, every one failed, in %.1f s\n", rep->dir, rep->evals, rep->wall);
    if (fit) fit_summary(st, rep);
    return;
  }
  printf("%s: %d evaluations (%d failed; %d in the search%s) in %.1f s on %d thread%s; objective %.6g -> %.6g%s\n",
         rep->dir, rep->evals, rep->failed, rep->search_evals,
         rep->evals > rep->search_evals ? ", the others for the verdict and the standard errors" : "", rep->wall,
         rep->threads, rep->threads > 1 ? "s" : "", rep->f_start, rep->f_best,
         rep->feasible ? "" : " (constraints NOT met)");
  const csFitReport *fr = &rep->fit;
  int shown = fit && fr->verdict == CS_FIT_CONVERGED;
  for (int k = 0; k < st->nvars; k++) {
    const csVariable *v = &st->var[k];
    printf("  %-28s %12.6g -> %12.6g %s", v->param->name, rep->x_start[k], rep->x_best[k], v->param->unit);
    if (shown && fr->determined[k]) printf("  +- %.3g", fr->std[k]);
    else if (fit && fr->have_jacobian && !fr->determined[k]) printf("  (not determined by the data)");
    printf("\n");
  }
  if (fit) fit_summary(st, rep);
  if (written)
    printf("  written: history.csv, best.csv, optimum.ini%s%s%s, manifest.ini\n",
           fit ? ", fit.csv, fit.md, residuals.csv"
               : ", compare.csv, compare.md, start_timeseries.csv, best_timeseries.csv",
           !fit && st->nscen > 0 ? ", scenarios.csv" : "",
           report ? ", report.md, report.html" : " (the report NOT written: see the error)");
}

/* the report (report.md, report.html) of dir could not be written after a
 * run that wrote its tables: say so; the exit status is the run's, or
 * EXIT_IO (an output could not be written) when the run succeeded */
static int report_failed(const char *dir, const csError *rerr, int rc) {
  print_error(rerr);
  fprintf(stderr, "cranesim: the report of %s is not complete (its tables are); `cranesim report %s` writes it "
                  "again\n", dir, dir);
  return rc ? rc : exit_of(rerr, EXIT_IO);
}

static void optim_notice(void *user, const char *text) {
  progress_state *p = user;
  fprintf(stderr, "%s  note: %s\n", p->tty ? "\r" : "", text);
  fflush(stderr);
}

/* the summary of an optimisation and its exit status (report.md aside) */
static int optim_exit(const csStudy *st, const csOptimReport *rep, csStatus s, const csError *err, int report) {
  if (s != CS_OK && rep->evals == 0) {
    print_error(err);
    return exit_of(err, EXIT_BAD_INPUT);
  }
  optim_summary(st, rep, s == CS_OK, report);
  if (!rep->have_best && s != CS_ERR_CANCELLED) return EXIT_RUN_FAILED; /* the summary said why */
  if (s == CS_ERR_CANCELLED) {
    printf("  interrupted\n");
    return EXIT_INTERRUPTED;
  }
  if (s != CS_OK) {
    print_error(err);
    return exit_of(err, EXIT_RUN_FAILED);
  }
  if (st->kind == CS_KIND_FIT && rep->fit.verdict == CS_FIT_FAILED) return EXIT_RUN_FAILED;
  return rep->feasible ? 0 : EXIT_RUN_FAILED;
}

static int run_optim(const csStudy *st, const options *oa, progress_state *ps) {
  csOptimOptions o = {0};
  o.notice = optim_notice;
  o.threads = oa->threads;
  o.out = oa->out;
  o.cancel = &interrupted;
  o.progress = optim_progress;
  o.progress_user = ps;
  csOptimReport rep;
  csError err;
  cs_error_clear(&err);
  csStatus s = cs_optim_run(st, &o, &rep, &err);
  if (ps->tty) fputc('\n', stderr);
  int report = 1;
  csError rerr;
  cs_error_clear(&rerr);
  if (rep.evals > 0) report = cs_report_write(rep.dir, &rerr) == CS_OK;
  int rc = optim_exit(st, &rep, s, &err, report);
  return report ? rc : report_failed(rep.dir, &rerr, rc);
}

static void describe_optim(const csStudy *st) {
  printf("study %s (%s): %d variable%s, %s", st->name, cs_study_kind(st->kind)->name, st->nvars, st->nvars > 1 ? "s" : "",
         st->opt.lsq ? "least squares" : nlopt_algorithm_to_string((nlopt_algorithm)st->opt.algorithm));
  if (st->opt.local >= 0) printf(" then %s", nlopt_algorithm_to_string((nlopt_algorithm)st->opt.local));
  if (st->opt.lsq)
    printf(", at most %d steps of %d evaluations per start and stage (maxeval %d), ", st->opt.maxeval / (st->nvars + 1),
           st->nvars + 1, st->opt.maxeval);
  if (st->opt.lsq && st->opt.starts_auto)
    printf("starts = auto (until two agree, at most %d)\n", st->opt.starts);
  else if (st->opt.lsq)
    printf("%d start%s\n", st->opt.starts, st->opt.starts > 1 ? "s" : "");
  else
    printf(", at most %d evaluations per start, %d start%s\n", st->opt.maxeval, st->opt.starts,
           st->opt.starts > 1 ? "s" : "");
  for (int k = 0; k < st->nvars; k++)
    printf("  %-28s start %g in [%g, %g] %s%s\n", st->var[k].param->name, st->var[k].start, st->var[k].lo,
           st->var[k].hi, st->var[k].param->unit, st->var[k].log ? ", log scale" : "");
  if (st->nscen > 0) {
    printf("  %d scenarios, every one at each evaluation:", st->nscen);
    if (st->scen_mode != CS_SWEEP_GRID) { /* drawn once (mode, seed): the same ones at every evaluation */
      printf(" %s draws (seed %llu) of", cs_sweep_mode_name(st->scen_mode), st->scen_seed);
      for (int a = 0; a < st->nscen_axes; a++)
        printf("%s %s in [%g, %g]", a ? "," : "", st->scen_axis[a].param->name,
               cs_study_scen_min(st, a), cs_study_scen_max(st, a));
    }
    for (int a = 0; st->scen_mode == CS_SWEEP_GRID && a < st->nscen_axes; a++)
      printf("%s %s (%d)", a ? " x" : "", st->scen_axis[a].param->name, st->scen_axis[a].n);
    printf("\n");
  }
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    printf("  record %s (%s, %s): %s, %d rows in the window, channel%s", rec->name,
           rec->role == CS_ROLE_FIT ? "fit" : "validate", cs_record_kind_name(rec->kind), rec->data.file, rec->nrows,
           rec->nch > 1 ? "s" : "");
    for (int c = 0; c < rec->nch; c++) {
      printf(" %s", rec->ch[c].name);
      if (rec->ch[c].missing) printf(" (%d missing)", rec->ch[c].missing);
    }
    printf("\n");
    if (rec->note[0]) printf("    note: %s\n", rec->note);
  }
  if (st->kind == CS_KIND_FIT) {
    double x[CS_MAX_VARS];
    char note[600];
    csError e;
    if (cs_fit_data_start(st, x, NULL, note, sizeof note, &e) == CS_OK && note[0]) printf("  %s\n", note);
  }
  if (st->opt.nhorizons > 0) {
    printf("  horizons: the first");
    for (int k = 0; k < st->opt.nhorizons; k++) printf("%s %g", k ? "," : "", st->opt.horizon[k]);
    printf(" of every record's window, then all of it\n");
  }
}

static void describe_study(const csStudy *st) {
  if (cs_study_kind(st->kind)->optimises) {
    describe_optim(st);
    return;
  }
  printf("study %s (%s, %s): %d sweep point%s x %d variant%s = %d case%s\n", st->name, cs_study_kind(st->kind)->name, cs_sweep_mode_name(st->mode),
         st->npoints, st->npoints > 1 ? "s" : "", st->nvariants, st->nvariants > 1 ? "s" : "", cs_study_cases(st),
         cs_study_cases(st) > 1 ? "s" : "");
  for (int a = 0; a < st->naxes; a++) {
    const csAxis *ax = &st->axis[a];
    if (ax->fit)
      printf("  %-28s from the fit: %g, standard error %g %s%s\n", ax->param->name, ax->arg[0],
             ax->log ? ax->arg[0] * log(ax->arg[1]) : ax->arg[1], ax->param->unit, ax->log ? " (log scale)" : "");
    else if (ax->sampled && cs_dist_info(ax->dist)->nargs == 3)
      printf("  %-28s %s(%g, %g, %g) %s\n", ax->param->name, cs_dist_info(ax->dist)->name, ax->arg[0], ax->arg[1],
             ax->arg[2], ax->param->unit);
    else if (ax->sampled)
      printf("  %-28s %s(%g, %g) %s\n", ax->param->name, cs_dist_info(ax->dist)->name, ax->arg[0], ax->arg[1],
             ax->param->unit);
    else
      printf("  %-28s %d values from %g to %g %s\n", ax->param->name, ax->n, ax->values[0], ax->values[ax->n - 1],
             ax->param->unit);
  }
  if (st->compare_friction) printf("  compare: friction on and off\n");
  char integ[128];
  cs_integrator_desc(st->base, integ, sizeof integ);
  printf("  model: %s; %g s, %s, time series %s\n", st->model_file[0] ? st->model_file : "the embedded default crane",
         st->base->duration, integ, st->timeseries ? "for every case" : "not kept");
}

static int cmd_synth(int argc, char **argv) {
  static const struct option opts[] = {{"columns", required_argument, NULL, O_COLUMNS},
                                       {"every", required_argument, NULL, O_EVERY},
                                       {"noise", required_argument, NULL, O_NOISE},
                                       {"seed", required_argument, NULL, O_SEED}, OPT_END};
  options o;
  int rc = parse_options(argc, argv, opts, 2, &o);
  if (rc) return rc;
  if (!o.file || !o.file2 || !o.columns) {
    fprintf(stderr, "cranesim: error: usage: cranesim synth IN.csv OUT.csv --columns A,B,NEW=OLD "
                    "[--every N] [--noise COL=SIGMA]... [--seed S]\n");
    return EXIT_BAD_INPUT;
  }
  csSynthSpec sp = {o.file, o.file2, o.columns, o.every, o.nnoise, {0}, o.seed};
  memcpy(sp.noise, o.noise, sizeof o.noise);
  csError err;
  cs_error_clear(&err);
  int rows = 0;
  if (cs_synth(&sp, &rows, &err) != CS_OK) {
    print_error(&err);
    return strcmp(err.file, o.file2) == 0 ? exit_of(&err, EXIT_BAD_INPUT) : EXIT_BAD_INPUT; /* IN.csv is an input */
  }
  printf("%s written\n", o.file2);
  return 0;
}

static int cmd_report(int argc, char **argv) {
  static const struct option opts[] = {OPT_END};
  options o;
  int rc = parse_options(argc, argv, opts, 1, &o);
  if (rc || !o.file) {
    fprintf(stderr, "cranesim: error: usage: cranesim report RESULTS_DIR\n");
    return EXIT_BAD_INPUT;
  }
  csError err;
  cs_error_clear(&err);
  if (cs_report_write(o.file, &err) != CS_OK) {
    print_error(&err);
    return exit_of(&err, EXIT_BAD_INPUT);
  }
  printf("%s/report.md and report.html written\n", o.file);
  return 0;
}

/* read a study; 0 or the exit status */
static int load_study(const char *file, csStudy **st) {
  csError err;
  cs_error_clear(&err);
  if (cs_study_load(file, st, &err) == CS_OK) return 0;
  print_error(&err);
  return EXIT_BAD_INPUT;
}

/* the angles of an INI file given without a unit (taken as radians):
 * "FILE:LINE: NAME = VALUE"; study sections name parameters by their key */
static int list_bare_angles(const char *file, int study, int shown) {
  csIni ini;
  csError err;
  if (!file[0] || cs_ini_read(file, &ini, &err) != CS_OK) return shown;
  for (int i = 0; i < ini.n; i++) {
    const csIniEntry *e = &ini.e[i];
    char name[200];
    if (study && (strcmp(e->section, "sweep") == 0 || strcmp(e->section, "variables") == 0))
      snprintf(name, sizeof name, "%s", e->key);
    else
      cs_ini_name(e, name, sizeof name);
    if (cs_param_bare_angles(cs_param_find(name), e->value) == 0) continue;
    if (!shown++) printf("angles without a unit, taken as radians (write 'deg' or 'rad' after them):\n");
    printf("  %s:%d: %s = %s\n", file, e->line, name, e->value);
  }
  cs_ini_free(&ini);
  return shown;
}

/* a study's output against --max-output; `say`: print the estimate */
static int study_output(const csStudy *st, double limit, int say) {
  char what[300], a[32], b[32];
  double bytes = cs_estimate_study(st, what, sizeof what);
  bytes_text(bytes, a, sizeof a);
  bytes_text(limit, b, sizeof b);
  if (say) printf("  output: about %s (%s; --max-output %s)\n", a, what, b);
  const char *fix = st->kind == CS_KIND_SWEEP && st->timeseries ? "timeseries = none, fewer cases or a larger sim.output_dt"
                    : st->kind == CS_KIND_SWEEP                 ? "fewer cases"
                                                                 : "a smaller optimize.maxeval or fewer starts";
  return output_too_large(bytes, what, limit, fix);
}

/* a note when the study's model (a tune's or fit's at the start) ends
 * before the residual window after its drives does: the residual metrics
 * would not apply there */
static void window_note(const csStudy *st) {
  if (cs_study_kind(st->kind)->fits) return; /* a fit scores residuals, not these metrics */
  csModel m;
  double x[CS_MAX_VARS];
  for (int k = 0; k < st->nvars; k++) x[k] = st->var[k].start;
  if (cs_study_point_model(st, x, &m, NULL) != CS_OK) return;
  csMetrics mt; /* a run that reaches sim.duration: does it cover the window? */
  cs_metrics_init(&mt, &m);
  mt.t_end = m.duration;
  double end = mt.t_drive_end + mt.residual_window;
  if (isnan(cs_metrics_in_window(&mt, 0.0)))
    printf("  note: sim.duration = %g s ends before the residual window after the drives (%g s, metrics.residual_window "
           "= %g s%s): residual_sway and settling_time do not apply there\n", m.duration, end, m.residual_window,
           cs_study_kind(st->kind)->optimises ? ", at the start" : "");
  cs_model_release(&m);
}

static int cmd_check(int argc, char **argv) {
  static const struct option opts[] = {OPT_MAX_OUTPUT, OPT_END};
  options o;
  csStudy *st;
  int rc = parse_options(argc, argv, opts, 1, &o);
  if (rc || !o.file) {
    fprintf(stderr, "cranesim: error: usage: cranesim check STUDY.ini\n");
    return EXIT_BAD_INPUT;
  }
  if ((rc = load_study(o.file, &st))) return rc;
  describe_study(st);
  window_note(st);
  int bare = list_bare_angles(o.file, 1, 0);
  list_bare_angles(st->model_file, 0, bare);
  rc = study_output(st, o.max_output, 1);
  if (!rc) printf("%s: ok\n", o.file);
  cs_study_free(st);
  return rc;
}

/* what a sweep did, and its exit status; report: 1 report.md written, 0
 * none (no case done), -1 it could not be written */
static int sweep_summary(const csStudy *st, const csBatchReport *rep, csStatus s, const csError *err, int report) {
  if (s != CS_OK && s != CS_ERR_CANCELLED && rep->done == 0) {
    print_error(err);
    return exit_of(err, EXIT_BAD_INPUT);
  }
  printf("%s: %d of %d cases done (%d failed, %d from an earlier run) in %.1f s on %d thread%s", rep->dir, rep->done,
         rep->total, rep->failed, rep->resumed, rep->wall, rep->threads, rep->threads > 1 ? "s" : "");
  if (rep->ranks > 1) printf(" in each of %d MPI ranks", rep->ranks);
  if (rep->done > rep->resumed && rep->wall > 0) printf(", %.3g cases/s", (rep->done - rep->resumed) / rep->wall);
  printf("\n");
  char tables[200];
  if (s == CS_OK || s == CS_ERR_CANCELLED) /* after an I/O error the message says what is missing */
    printf("  tables: %s/%s%s\n", rep->dir, cs_sweep_tables(st, tables, sizeof tables),
           report > 0 ? ", report.md" : report < 0 ? " (the report NOT written: see the error)"
                                                   : " (no report.md: no case done)");
  if (s == CS_ERR_CANCELLED) {
    printf("  interrupted: run again with --resume to finish the missing cases\n");
    return EXIT_INTERRUPTED;
  }
  if (s != CS_OK) {
    print_error(err);
    return exit_of(err, EXIT_RUN_FAILED);
  }
  if (rep->failed) {
    printf("  %d case%s failed: see the status and reason columns of summary.csv\n", rep->failed,
           rep->failed > 1 ? "s" : "");
    return EXIT_RUN_FAILED;
  }
  return 0;
}

static int run_sweep(const csStudy *st, const options *o, progress_state *ps) {
  csBatchOptions opt = {o->threads, o->resume, o->out, progress, ps, &interrupted, o->overwrite};
  csBatchReport rep;
  csError err;
  cs_error_clear(&err);
  csStatus s = cs_batch_run(st, &opt, &rep, &err);
  int report = 0;
  csError rerr;
  cs_error_clear(&rerr);
  if (rep.done > 0) report = cs_report_write(rep.dir, &rerr) == CS_OK ? 1 : -1;
  int rc = sweep_summary(st, &rep, s, &err, report);
  return report < 0 ? report_failed(rep.dir, &rerr, rc) : rc;
}

static int cmd_run(int argc, char **argv) {
  static const struct option opts[] = {{"threads", required_argument, NULL, O_THREADS},
                                       {"resume", no_argument, NULL, O_RESUME}, OPT_OUT, OPT_OVERWRITE,
                                       OPT_MAX_OUTPUT, OPT_END};
  options o;
  csStudy *st;
  int rc = parse_options(argc, argv, opts, 1, &o);
  if (rc) return rc;
  if (!o.file) {
    fprintf(stderr, "cranesim: error: usage: cranesim run STUDY.ini [--threads N] [--resume] [--out DIR]\n");
    return EXIT_BAD_INPUT;
  }
  if ((rc = load_study(o.file, &st))) return rc;
  describe_study(st);
  progress_state ps = {isatty(2), 0, 0.0};
  if ((rc = study_output(st, o.max_output, 0))) {
    /* said */
  } else if (cs_study_kind(st->kind)->optimises && o.resume) {
    fprintf(stderr, "cranesim: error: --resume is for sweeps\n");
    rc = EXIT_BAD_INPUT;
  } else {
    rc = cs_study_kind(st->kind)->optimises ? run_optim(st, &o, &ps) : run_sweep(st, &o, &ps);
  }
  cs_study_free(st);
  return rc;
}

/* ---- the commands --------------------------------------------------------------- */

static int dispatch(int argc, char **argv) {
  static const struct {
    const char *name;
    int (*fn)(int, char **);
  } cmds[] = {{"simulate", cmd_simulate}, {"params", cmd_params},   {"friction", cmd_friction},
              {"check", cmd_check},       {"report", cmd_report},   {"synth", cmd_synth},
              {"run", cmd_run},           {"metrics", cmd_metrics}, {"columns", cmd_columns}};
  if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "help") == 0 || strcmp(argv[1], "-h") == 0) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? EXIT_BAD_INPUT : 0;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("cranesim %s\n", CS_VERSION);
    return 0;
  }
  for (size_t i = 0; i < sizeof cmds / sizeof *cmds; i++)
    if (strcmp(argv[1], cmds[i].name) == 0) return cmds[i].fn(argc - 1, argv + 1);
  fprintf(stderr, "cranesim: error: unknown command '%s'\n\n", argv[1]);
  usage(stderr);
  return EXIT_BAD_INPUT;
}

/* under mpirun every rank runs main(); the batch driver spreads a sweep's
 * cases over them (and a fit or tune its starts), and only rank 0 writes
 * and prints.  Other commands run on rank 0 alone. */
int main(int argc, char **argv) {
  if (cs_mpi_init(&argc, &argv) != 0) return EXIT_BAD_INPUT;
  /* sigaction, not signal(): under _POSIX_C_SOURCE signal() is System V's,
   * which resets the handler, so a second Ctrl-C would kill with no cleanup */
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  int rank = cs_mpi_rank();
  int rc = rank == 0 || (argc >= 2 && strcmp(argv[1], "run") == 0) ? dispatch(argc, argv) : 0;
  cs_mpi_finalize();
  return rank > 0 ? 0 : rc;
}
