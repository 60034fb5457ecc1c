/* commands.c - the commands (simulate, params, metrics, columns, friction,
 * synth, report, check, run): each parses its options, calls the library
 * and picks its exit status. */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

/* the state of a finished run and why, for its manifest */
static csRunState run_state(csStatus st, const csError *why, char *reason, size_t n) {
  reason[0] = '\0';
  if (st == CS_OK) return CS_STATE_COMPLETE;
  cs_error_format(why, reason, (int)n);
  return st == CS_ERR_CANCELLED ? CS_STATE_INTERRUPTED : CS_STATE_FAILED;
}

/* simulate m into its folder (cs_simulate_run) and print what happened */
static int simulate(const options *po, csModel *pm) {
  const options o = *po;
  csModel m;
  cs_model_copy(&m, pm);
  char dir[1024];
  cli_simulate_dir(&o, dir, sizeof dir);
  csError err;
  cs_error_clear(&err);
  char what[300];
  double bytes = cs_estimate_simulate(&m, what, sizeof what);
  int rc = cli_output_too_large(bytes, what, o.max_output, "a larger sim.output_dt or a shorter sim.duration");
  if (rc) return rc;
  char owner[256];
  cli_model_name(&o, owner, sizeof owner);
  sim_progress prog = {cs_wall_clock(), 0, isatty(2), 0};
  csSimulateSpec spec = {dir, owner, o.file, o.overwrite, (const volatile int *)&cli_interrupted, cli_on_sim_started,
                         cli_on_sim_progress, &prog};
  csSimulateReport rep;
  if (cs_simulate_run(&m, &spec, &rep, &err) != CS_OK) {
    cli_print_error(&err);
    cs_model_release(&m);
    return cli_exit_of(&err, EXIT_BY_CODE);
  }
  if (prog.shown && prog.tty) fputc('\n', stderr);
  csStatus st = rep.run;
  if (st != CS_OK && rep.run_err.code != CS_ERR_IO) cli_print_error(&rep.run_err); /* an I/O failure is files_err's */
  if (st != CS_OK && rep.files == CS_OK)
    fprintf(stderr, "cranesim: the run %s (%s); %s/metrics.csv says so, timeseries.csv holds the valid part "
            "up to t = %g s\n", st == CS_ERR_CANCELLED ? "was INTERRUPTED" : "FAILED", cs_status_name(st), dir,
            rep.metrics.t_end);
  cli_simulate_summary(dir, &rep);
  cs_model_release(&m);
  if (rep.files != CS_OK) {
    cli_print_error(&rep.files_err);
    fprintf(stderr, "cranesim: %s holds no time series; metrics.csv and manifest.ini say why where there was room\n",
            dir);
    return EXIT_IO;
  }
  return st == CS_OK ? 0 : cli_exit_of(&rep.run_err, EXIT_BY_CODE);
}

int cli_cmd_simulate(int argc, char **argv) {
  static const struct option opts[] = {OPT_SET, OPT_OUT, OPT_OVERWRITE, OPT_MAX_OUTPUT, OPT_END};
  options o;
  csModel m;
  int rc = cli_model_command(argc, argv, opts, &o, &m);
  if (rc) return rc;
  rc = simulate(&o, &m);
  cs_model_release(&m);
  return rc;
}

int cli_cmd_params(int argc, char **argv) {
  static const struct option opts[] = {OPT_SET, {"markdown", no_argument, NULL, O_MARKDOWN},
                                       {"ini", no_argument, NULL, O_INI}, OPT_END};
  options o;
  csModel m;
  int rc = cli_model_command(argc, argv, opts, &o, &m);
  if (rc) return rc;
  if (o.ini) cli_params_ini(&m);
  else cli_params_table(&m, o.markdown);
  cs_model_release(&m);
  return 0;
}

static const char *metric_name(int i) { return cs_metric_info(i)->name; }

static const char *metric_unit(int i) { return cs_metric_info(i)->unit; }

static const char *metric_desc(int i) { return cs_metric_info(i)->desc; }

static const char *column_name(int i) { return cs_ts_column(i)->name; }

static const char *column_unit(int i) { return cs_ts_column(i)->unit; }

static const char *column_desc(int i) { return cs_ts_column(i)->desc; }

int cli_cmd_metrics(int argc, char **argv) {
  static const struct option opts[] = {{"markdown", no_argument, NULL, O_MARKDOWN}, OPT_END};
  options o;
  int rc = cli_parse_options(argc, argv, opts, 0, &o);
  if (!rc) cli_list_table(CS_METRIC_COUNT, metric_name, metric_unit, metric_desc, o.markdown);
  return rc;
}

int cli_cmd_columns(int argc, char **argv) {
  static const struct option opts[] = {{"markdown", no_argument, NULL, O_MARKDOWN}, OPT_END};
  options o;
  int rc = cli_parse_options(argc, argv, opts, 0, &o);
  if (!rc) cli_list_table(CS_TS_COUNT, column_name, column_unit, column_desc, o.markdown);
  return rc;
}

int cli_cmd_friction(int argc, char **argv) {
  static const struct option opts[] = {OPT_SET, OPT_OUT, OPT_OVERWRITE, OPT_END};
  options o;
  csModel m;
  int rc = cli_model_command(argc, argv, opts, &o, &m);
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
  cli_model_name(&o, owner, sizeof owner);
  csResultsSpec spec = {"friction", owner, 0, o.overwrite, FRICTION_RESERVE};
  double t0 = cs_wall_clock();
  csStatus s = cs_results_open(&res, dir, &spec, &err); /* one writer at a time */
  if (s == CS_OK) {
    s = cs_results_manifest(&res, CS_STATE_RUNNING, NULL, NULL, &err);
    if (s == CS_OK) s = cs_rig_experiments(r, dir, (const volatile int *)&cli_interrupted, &rep, &err);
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
    cli_print_error(&err);
    return cli_exit_of(&err, EXIT_BY_CODE);
  }
  cli_friction_summary(r, &rep);
  return 0;
}

/* the summary of an optimisation and its exit status (report.md aside) */
static int optim_exit(const csStudy *st, const csOptimReport *rep, csStatus s, const csError *err, int report) {
  if (s != CS_OK && rep->evals == 0) {
    cli_print_error(err);
    return cli_exit_of(err, EXIT_BAD_INPUT);
  }
  cli_optim_summary(st, rep, s == CS_OK, report);
  if (!rep->have_best && s != CS_ERR_CANCELLED) return EXIT_RUN_FAILED; /* the summary said why */
  if (s == CS_ERR_CANCELLED) {
    printf("  interrupted\n");
    return EXIT_INTERRUPTED;
  }
  if (s != CS_OK) {
    cli_print_error(err);
    return cli_exit_of(err, EXIT_RUN_FAILED);
  }
  if (st->kind == CS_KIND_FIT && rep->fit.verdict == CS_FIT_FAILED) return EXIT_RUN_FAILED;
  return rep->feasible ? 0 : EXIT_RUN_FAILED;
}

static int run_optim(const csStudy *st, const options *oa, progress_state *ps) {
  csOptimOptions o = {0};
  o.notice = cli_optim_notice;
  o.threads = oa->threads;
  o.out = oa->out;
  o.cancel = &cli_interrupted;
  o.progress = cli_optim_progress;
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
  return report ? rc : cli_report_failed(rep.dir, &rerr, rc);
}

int cli_cmd_synth(int argc, char **argv) {
  static const struct option opts[] = {{"columns", required_argument, NULL, O_COLUMNS},
                                       {"every", required_argument, NULL, O_EVERY},
                                       {"noise", required_argument, NULL, O_NOISE},
                                       {"seed", required_argument, NULL, O_SEED}, OPT_END};
  options o;
  int rc = cli_parse_options(argc, argv, opts, 2, &o);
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
    cli_print_error(&err);
    return strcmp(err.file, o.file2) == 0 ? cli_exit_of(&err, EXIT_BAD_INPUT) : EXIT_BAD_INPUT; /* IN.csv is an input */
  }
  printf("%s written\n", o.file2);
  return 0;
}

int cli_cmd_report(int argc, char **argv) {
  static const struct option opts[] = {OPT_END};
  options o;
  int rc = cli_parse_options(argc, argv, opts, 1, &o);
  if (rc || !o.file) {
    fprintf(stderr, "cranesim: error: usage: cranesim report RESULTS_DIR\n");
    return EXIT_BAD_INPUT;
  }
  csError err;
  cs_error_clear(&err);
  if (cs_report_write(o.file, &err) != CS_OK) {
    cli_print_error(&err);
    return cli_exit_of(&err, EXIT_BAD_INPUT);
  }
  printf("%s/report.md and report.html written\n", o.file);
  return 0;
}

/* a study's output against --max-output; `say`: print the estimate */
static int study_output(const csStudy *st, double limit, int say) {
  char what[300], a[32], b[32];
  double bytes = cs_estimate_study(st, what, sizeof what);
  cli_bytes_text(bytes, a, sizeof a);
  cli_bytes_text(limit, b, sizeof b);
  if (say) printf("  output: about %s (%s; --max-output %s)\n", a, what, b);
  const char *fix = st->kind == CS_KIND_SWEEP && st->timeseries ? "timeseries = none, fewer cases or a larger sim.output_dt"
                    : st->kind == CS_KIND_SWEEP                 ? "fewer cases"
                                                                 : "a smaller optimize.maxeval or fewer starts";
  return cli_output_too_large(bytes, what, limit, fix);
}

int cli_cmd_check(int argc, char **argv) {
  static const struct option opts[] = {OPT_MAX_OUTPUT, OPT_END};
  options o;
  csStudy *st;
  int rc = cli_parse_options(argc, argv, opts, 1, &o);
  if (rc || !o.file) {
    fprintf(stderr, "cranesim: error: usage: cranesim check STUDY.ini\n");
    return EXIT_BAD_INPUT;
  }
  if ((rc = cli_load_study(o.file, &st))) return rc;
  cli_describe_study(st, 1);
  cli_window_note(st);
  int bare = cli_list_bare_angles(o.file, 1, 0);
  cli_list_bare_angles(st->model_file, 0, bare);
  rc = study_output(st, o.max_output, 1);
  if (!rc) printf("%s: ok\n", o.file);
  cs_study_free(st);
  return rc;
}

/* what a sweep did, and its exit status; report: 1 report.md written, 0
 * none (no case done), -1 it could not be written */
static int sweep_summary(const csStudy *st, const csBatchReport *rep, csStatus s, const csError *err, int report) {
  if (s != CS_OK && s != CS_ERR_CANCELLED && rep->done == 0) {
    cli_print_error(err);
    return cli_exit_of(err, EXIT_BAD_INPUT);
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
    cli_print_error(err);
    return cli_exit_of(err, EXIT_RUN_FAILED);
  }
  if (rep->failed) {
    printf("  %d case%s failed: see the status and reason columns of summary.csv\n", rep->failed,
           rep->failed > 1 ? "s" : "");
    return EXIT_RUN_FAILED;
  }
  return 0;
}

static int run_sweep(const csStudy *st, const options *o, progress_state *ps) {
  csBatchOptions opt = {o->threads, o->resume, o->out, cli_progress, ps, &cli_interrupted, o->overwrite};
  csBatchReport rep;
  csError err;
  cs_error_clear(&err);
  csStatus s = cs_batch_run(st, &opt, &rep, &err);
  int report = 0;
  csError rerr;
  cs_error_clear(&rerr);
  if (rep.done > 0) report = cs_report_write(rep.dir, &rerr) == CS_OK ? 1 : -1;
  int rc = sweep_summary(st, &rep, s, &err, report);
  return report < 0 ? cli_report_failed(rep.dir, &rerr, rc) : rc;
}

int cli_cmd_run(int argc, char **argv) {
  static const struct option opts[] = {{"threads", required_argument, NULL, O_THREADS},
                                       {"resume", no_argument, NULL, O_RESUME}, OPT_OUT, OPT_OVERWRITE,
                                       OPT_MAX_OUTPUT, OPT_END};
  options o;
  csStudy *st;
  int rc = cli_parse_options(argc, argv, opts, 1, &o);
  if (rc) return rc;
  if (!o.file) {
    fprintf(stderr, "cranesim: error: usage: cranesim run STUDY.ini [--threads N] [--resume] [--out DIR]\n");
    return EXIT_BAD_INPUT;
  }
  if ((rc = cli_load_study(o.file, &st))) return rc;
  cli_describe_study(st, 0);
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
