/* options.c - the command line's usage text and options (getopt_long), and
 * the model or study a command reads from its file and --set. */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

void cli_usage(FILE *f) {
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
int cli_parse_options(int argc, char **argv, const struct option *allowed, int positional, options *o) {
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

static int load_model(const options *o, csModel *m) {
  csError err;
  cs_error_clear(&err);
  cs_model_default(m);
  csStatus s = o->file ? cs_config_load(m, o->file, &err) : CS_OK;
  for (int i = 0; s == CS_OK && i < o->nset; i++) s = cs_config_set_arg(m, o->set[i], &err);
  if (s == CS_OK) s = cs_model_finalize(m, &err);
  if (s == CS_OK) return 0;
  cs_model_release(m);
  cli_print_error(&err);
  return EXIT_BAD_INPUT;
}

/* the options of a command that takes a model (opts), then the model */
int cli_model_command(int argc, char **argv, const struct option *opts, options *o, csModel *m) {
  int rc = cli_parse_options(argc, argv, opts, 1, o);
  return rc ? rc : load_model(o, m);
}

/* the name of a model file's runs: its file name without .ini, or
 * "default" (the folder's owner in its manifest, whatever the path typed) */
void cli_model_name(const options *o, char *name, size_t size) {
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
void cli_simulate_dir(const options *o, char *buf, size_t size) {
  char name[256];
  cli_model_name(o, name, sizeof name);
  cs_results_dir(buf, size, o->out, name);
}

/* read a study; 0 or the exit status */
int cli_load_study(const char *file, csStudy **st) {
  csError err;
  cs_error_clear(&err);
  if (cs_study_load(file, st, &err) == CS_OK) return 0;
  cli_print_error(&err);
  return EXIT_BAD_INPUT;
}
