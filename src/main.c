/* main.c - the cranesim command line.  Only this file prints to the user and
 * picks exit codes: 0 success, 1 a simulation failed, 2 bad input or usage. */
#include <math.h>
#include <nlopt.h>
#include <signal.h>
#ifdef CS_MPI
#include <mpi.h>
#endif
#include <stdio.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cs_batch.h"
#include "cs_config.h"
#include "cs_optim.h"
#include "cs_mpi.h"
#include "cs_output.h"
#include "cs_params.h"
#include "cs_report.h"
#include "cs_rig.h"
#include "cs_rng.h"
#include "cs_sim.h"
#include "cs_study.h"
#include "cs_version.h"

enum { EXIT_RUN_FAILED = 1, EXIT_BAD_INPUT = 2 }; /* 130: interrupted */

static const double RAD2DEG = 180.0 / 3.14159265358979323846;

static void usage(FILE *f) {
  fprintf(f,
          "cranesim %s - truck-mounted crane dynamics with LuGre joint friction\n"
          "\n"
          "usage:\n"
          "  cranesim simulate [MODEL.ini] [--set NAME=VALUE]... [--out DIR]\n"
          "      simulate the crane (the embedded default without a file); writes\n"
          "      DIR/timeseries.csv and DIR/metrics.csv (DIR: results/<model>)\n"
          "  cranesim check STUDY.ini\n"
          "      validate a study without running it; prints its cases\n"
          "  cranesim run STUDY.ini [--threads N] [--resume] [--out DIR]\n"
          "      run a study's cases in parallel into DIR (results/<study name>)\n"
          "  cranesim report RESULTS_DIR\n"
          "      (re)write RESULTS_DIR/report.md; `make plots RESULTS=DIR` also plots\n"
          "  cranesim synth IN.csv OUT.csv --columns A,NEW=OLD [--every N] [--noise COL=SIGMA]... [--seed S]\n"
          "      synthetic measurements from a time series: columns, rows, noise\n"
          "  cranesim friction [MODEL.ini] [--set rig.NAME=VALUE]... [--out DIR]\n"
          "      the LuGre element on the single-mass rig of Canudas de Wit et\n"
          "      al. (1995); writes CSV files to DIR (results/friction)\n"
          "  cranesim params [MODEL.ini] [--set NAME=VALUE]... [--markdown | --ini]\n"
          "      every parameter: name, unit, value, bounds, description; --ini\n"
          "      writes a complete model file to edit\n"
          "  cranesim --version | --help\n",
          CS_VERSION);
}

static void print_error(const csError *e) {
  char buf[1024];
  cs_error_format(e, buf, sizeof buf);
  fprintf(stderr, "cranesim: error: %s\n", buf);
}

/* common options: [FILE.ini] [--set NAME=VALUE]... [--out DIR] */
typedef struct {
  const char *file;
  const char *out;
  int markdown;
  int ini;
} options;

static int parse_model_args(int argc, char **argv, csModel *m, options *o) {
  csError err;
  cs_error_clear(&err);
  cs_model_default(m);
  memset(o, 0, sizeof *o);
  /* the file first, so --set overrides it whatever the order */
  for (int i = 0; i < argc; i++) {
    if (strcmp(argv[i], "--set") == 0 || strcmp(argv[i], "--out") == 0) {
      if (i + 1 >= argc) {
        fprintf(stderr, "cranesim: error: %s needs a value\n", argv[i]);
        return EXIT_BAD_INPUT;
      }
      if (argv[i][2] == 'o') o->out = argv[i + 1];
      i++;
    } else if (strcmp(argv[i], "--markdown") == 0) {
      o->markdown = 1;
    } else if (strcmp(argv[i], "--ini") == 0) {
      o->ini = 1;
    } else if (argv[i][0] == '-') {
      fprintf(stderr, "cranesim: error: unknown option '%s'\n", argv[i]);
      return EXIT_BAD_INPUT;
    } else if (o->file) {
      fprintf(stderr, "cranesim: error: more than one model file ('%s', '%s')\n",
              o->file, argv[i]);
      return EXIT_BAD_INPUT;
    } else {
      o->file = argv[i];
    }
  }
  if (o->file && cs_config_load(m, o->file, &err) != CS_OK) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  for (int i = 0; i + 1 < argc; i++)
    if (strcmp(argv[i], "--set") == 0) {
      if (cs_config_set_arg(m, argv[i + 1], &err) != CS_OK) {
        print_error(&err);
        return EXIT_BAD_INPUT;
      }
      i++;
    }
  if (cs_model_finalize(m, &err) != CS_OK) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  return 0;
}

/* results/<basename of file without .ini>, or results/<fallback> */
static void default_out(const char *file, const char *fallback, char *buf,
                        int size) {
  if (!file) {
    snprintf(buf, (size_t)size, "results/%s", fallback);
    return;
  }
  const char *b = strrchr(file, '/');
  b = b ? b + 1 : file;
  int n = (int)strlen(b);
  if (n > 4 && strcmp(b + n - 4, ".ini") == 0) n -= 4;
  snprintf(buf, (size_t)size, "results/%.*s", n, b);
}

/* "rk4 dt 1e-05 s" or "cvode rtol 1e-06 atol 1e-08" */
static void integrator_desc(const csModel *m, char *buf, size_t size) {
  static const char *const names[] = {"rk4", "dopri5", "cvode"};
  if (m->integrator == CS_INTEG_RK4)
    snprintf(buf, size, "rk4 dt %g s", m->dt);
  else
    snprintf(buf, size, "%s rtol %g atol %g", names[m->integrator], m->rtol, m->atol);
}

static int cmd_simulate(int argc, char **argv) {
  static csModel m;
  options o;
  int rc = parse_model_args(argc, argv, &m, &o);
  if (rc) return rc;
  char dir[400], path[512];
  if (o.out) snprintf(dir, sizeof dir, "%s", o.out);
  else default_out(o.file, "default", dir, sizeof dir);
  csError err;
  cs_error_clear(&err);
  if (cs_mkdir_p(dir, &err) != CS_OK) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  snprintf(path, sizeof path, "%s/timeseries.csv", dir);
  csTsWriter *w = cs_ts_open(path, &err);
  csSim *sim = w ? cs_sim_create(&m) : NULL;
  if (!sim) {
    if (w) cs_ts_close(w, 0, NULL);
    else print_error(&err);
    return EXIT_BAD_INPUT;
  }
  cs_sim_set_sampler(sim, cs_ts_sample, w);
  char integ[128];
  integrator_desc(&m, integ, sizeof integ);
  fprintf(stderr, "cranesim: simulating %g s, %s, friction %s, start %s\n",
          m.duration, integ, m.friction ? "on" : "off",
          m.initial == CS_INIT_EQUILIBRIUM ? "equilibrium" : "unloaded");
  double t0 = cs_wall_clock();
  csError run;
  cs_error_clear(&run);
  csStatus st = cs_sim_run(sim, &run);
  double wall = cs_wall_clock() - t0;
  /* the time series up to the failure is kept: every row in it is valid */
  csError werr;
  cs_error_clear(&werr);
  cs_ts_close(w, 1, &werr);
  snprintf(path, sizeof path, "%s/metrics.csv", dir);
  cs_write_metrics(path, &m, cs_sim_metrics(sim), &run, &werr);
  const csMetrics *mt = cs_sim_metrics(sim);
  {
    char v[6][192];
    snprintf(v[0], sizeof v[0], "%s", o.file ? o.file : "(the embedded default crane)");
    snprintf(v[1], sizeof v[1], "%g s, %s", m.duration, integ);
    snprintf(v[2], sizeof v[2], "%s", m.friction ? "on" : "off");
    snprintf(v[3], sizeof v[3], "%s", m.initial == CS_INIT_EQUILIBRIUM ? "equilibrium" : "unloaded");
    snprintf(v[4], sizeof v[4], "%.3f", wall);
    snprintf(v[5], sizeof v[5], "%s", st == CS_OK ? "ok" : "failed");
    static const char *const keys[6] = {"model", "simulated", "friction", "initial", "wall_time_s", "state"};
    const char *vals[6] = {v[0], v[1], v[2], v[3], v[4], v[5]};
    cs_write_manifest(dir, 6, keys, vals, &werr);
    cs_report_write(dir, &werr);
  }
  if (st != CS_OK) {
    print_error(&run);
    fprintf(stderr, "cranesim: the run FAILED (%s); %s/metrics.csv says so, "
            "timeseries.csv holds the valid part up to t = %g s\n",
            cs_status_name(st), dir, mt->t_end);
  }
  printf("cranesim simulate: %s, %g s simulated in %.2f s wall (%.3g s per "
         "simulated second), %s, %ld steps, %ld right-hand sides\n",
         st == CS_OK ? "ok" : "FAILED", mt->t_end, wall,
         mt->t_end > 0 ? wall / mt->t_end : 0.0, integ, cs_sim_steps(sim),
         cs_sim_rhs_calls(sim));
  printf("  max sway            %8.3f deg at t = %.2f s\n",
         mt->max_sway * RAD2DEG, mt->t_max_sway);
  printf("  peak drive torque   %10.4g %10.4g %10.4g N m (joints 2, 3, 4)\n",
         mt->tdr_peak[0], mt->tdr_peak[1], mt->tdr_peak[2]);
  printf("  peak drive force    %10.4g N (telescope)\n", mt->tdr_peak[3]);
  printf("  peak friction       %10.4g %10.4g %10.4g N m, %.4g N\n",
         mt->sf_peak[0], mt->sf_peak[1], mt->sf_peak[2], mt->sf_peak[3]);
  printf("  peak rope tension   %10.4g N\n", mt->rope_peak);
  printf("  min support force   %10.4g N at support %d, t = %.2f s%s\n",
         mt->fsz_min, mt->fsz_min_support, mt->t_fsz_min,
         mt->fsz_min < 0 ? " (would lift off)" : "");
  printf("  load at the end     (%.4f, %.4f, %.4f) m\n", mt->final_load[0],
         mt->final_load[1], mt->final_load[2]);
  printf("  written: %s/timeseries.csv, metrics.csv, report.md\n", dir);
  cs_sim_free(sim);
  if (werr.code != CS_OK) {
    print_error(&werr);
    return EXIT_BAD_INPUT;
  }
  return st == CS_OK ? 0 : EXIT_RUN_FAILED;
}

static int cmd_params(int argc, char **argv) {
  static csModel m;
  options o;
  int rc = parse_model_args(argc, argv, &m, &o);
  if (rc) return rc;
  if (o.ini) { /* a complete model file: every parameter at its value */
    char section[64] = "";
    printf("; cranesim model file: every parameter of the registry with its\n"
           "; current value.  [section] key = value sets section.key.\n");
    /* keys without a section must come before the first [section] */
    for (int pass = 0; pass < 2; pass++)
    for (int i = 0; i < cs_param_count(); i++) {
      const csParamInfo *p = cs_param_at(i);
      char val[64], sec[64];
      const char *dot = strrchr(p->name, '.');
      int ns = dot ? (int)(dot - p->name) : 0;
      if ((pass == 0) != (dot == NULL)) continue;
      if (p->count > 1 && strncmp(p->name, "lugre.", 6) == 0) continue; /* groups */
      if (strncmp(p->name, "lugre.j", 7) == 0 && ns == 8) continue;  /* per joint */
      if (p->type == CS_PARAM_FILE) continue;                        /* tables */
      snprintf(sec, sizeof sec, "%.*s", ns, p->name);
      if (strcmp(sec, section) != 0) {
        printf("\n[%s]\n", sec);
        snprintf(section, sizeof section, "%s", sec);
      }
      cs_param_format(&m, p, val, sizeof val);
      printf("%-12s = %-14s ; %s [%s]\n", dot ? dot + 1 : p->name, val, p->desc, p->unit);
    }
    return 0;
  }
  if (o.markdown) {
    printf("| name | unit | default | bounds | description |\n");
    printf("|---|---|---|---|---|\n");
  }
  for (int i = 0; i < cs_param_count(); i++) {
    const csParamInfo *p = cs_param_at(i);
    char val[64], bounds[96];
    cs_param_format(&m, p, val, sizeof val);
    if (p->type == CS_PARAM_ENUM)
      snprintf(bounds, sizeof bounds, "%s", p->choices);
    else if (p->type == CS_PARAM_FILE)
      snprintf(bounds, sizeof bounds, "FILE.csv [unit]");
    else
      snprintf(bounds, sizeof bounds, "%s%g, %g]",
               (p->flags & CS_LO_OPEN) ? "(" : "[", p->lo, p->hi);
    if (o.markdown) {
      char b2[128];
      int k = 0;
      for (const char *s = bounds; *s && k < 120; s++) {
        if (*s == '|') b2[k++] = '\\';
        b2[k++] = *s;
      }
      b2[k] = '\0';
      printf("| `%s` | %s | %s | %s | %s |\n", p->name, p->unit, val, b2, p->desc);
    } else {
      printf("%-24s %-10s %-14s %-26s %s\n", p->name, p->unit, val, bounds,
             p->desc);
    }
  }
  return 0;
}

/* ---- the friction rig ------------------------------------------------------- */

typedef struct {
  FILE *f;
  double extra; /* a column value that stays constant through a run */
  int with_extra;
} rig_writer;

static int rig_sample(void *user, const csRigSample *s) {
  rig_writer *w = user;
  if (w->with_extra) fprintf(w->f, "%.10g,", w->extra);
  fprintf(w->f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", s->t, s->u, s->x, s->v,
          s->F, s->z);
  return ferror(w->f) ? 1 : 0;
}

static int cmd_friction(int argc, char **argv) {
  static csModel m;
  options o;
  int rc = parse_model_args(argc, argv, &m, &o);
  if (rc) return rc;
  const csRig *r = &m.rig;
  char dir[400], path[512];
  snprintf(dir, sizeof dir, "%s", o.out ? o.out : "results/friction");
  csError err;
  cs_error_clear(&err);
  if (cs_mkdir_p(dir, &err) != CS_OK) goto fail;
  int every = (int)lround(1e-3 / r->dt);
  if (every < 1) every = 1;
  printf("LuGre rig: m %g kg, sigma0 %g N/m, sigma1 %g N s/m, sigma2 %g N s/m, "
         "F_c %g N, F_s %g N, v_s %g m/s, RK4 dt %g s\n",
         r->mass, r->lugre.sigma0, r->lugre.sigma1, r->lugre.sigma2,
         r->lugre.mu_k, r->lugre.mu_s, r->lugre.v_s, r->dt);

  /* steady state against the Stribeck curve */
  snprintf(path, sizeof path, "%s/steady.csv", dir);
  FILE *f = cs_file_begin(path, &err);
  if (!f) goto fail;
  fprintf(f, "v,F_sim,F_stribeck\n");
  double worst = 0.0;
  for (int i = -40; i <= 40; i++) {
    if (i == 0) continue;
    double v = (i > 0 ? 1 : -1) * r->lugre.v_s * 1e-2 * pow(10.0, abs(i) / 10.0);
    double fs = cs_rig_steady(r, v);
    double fe = (v > 0 ? 1 : -1) * (r->lugre.mu_k + (r->lugre.mu_s - r->lugre.mu_k) *
                exp(-(v / r->lugre.v_s) * (v / r->lugre.v_s))) + r->lugre.sigma2 * v;
    worst = fmax(worst, fabs(fs - fe));
    fprintf(f, "%.10g,%.10g,%.10g\n", v, fs, fe);
  }
  if (cs_file_commit(f, path, &err) != CS_OK) goto fail;
  printf("  steady state:  largest difference to the Stribeck curve %.3g N "
         "(80 velocities)   -> steady.csv\n", worst);

  /* presliding hysteresis */
  snprintf(path, sizeof path, "%s/presliding.csv", dir);
  if (!(f = cs_file_begin(path, &err))) goto fail;
  fprintf(f, "t,u,x,v,F,z\n");
  rig_writer w = {f, 0, 0};
  double xmax, closure, fpk;
  if (cs_rig_presliding(r, 0.95, 2.0, rig_sample, &w, every, &xmax, &closure,
                        &fpk, &err) != CS_OK || cs_file_commit(f, path, &err))
    goto fail;
  printf("  presliding:    force +-0.95 F_s, |x| <= %.3g m, |F| <= %.4g N, "
         "loop closure %.3g m   -> presliding.csv\n", xmax, fpk, closure);

  /* frictional lag */
  snprintf(path, sizeof path, "%s/lag.csv", dir);
  if (!(f = cs_file_begin(path, &err))) goto fail;
  fprintf(f, "omega,t,u,x,v,F,z\n");
  static const double W[3] = {1, 10, 25};
  printf("  frictional lag, v = 1e-3 (cos wt + 1.5):");
  for (int k = 0; k < 3; k++) {
    double area, width;
    rig_writer wl = {f, W[k], 1};
    if (cs_rig_lag(r, 1e-3, W[k], 3, rig_sample, &wl, every / 10 ? every / 10 : 1,
                   &area, &width, &err) != CS_OK)
      goto fail;
    printf(" w %g: loop width %.3g N;", W[k], width);
  }
  if (cs_file_commit(f, path, &err) != CS_OK) goto fail;
  printf("   -> lag.csv\n");

  /* stick-slip */
  snprintf(path, sizeof path, "%s/stickslip.csv", dir);
  if (!(f = cs_file_begin(path, &err))) goto fail;
  fprintf(f, "t,u,x,v,F,z\n");
  w = (rig_writer){f, 0, 0};
  double stick;
  int slips;
  if (cs_rig_stickslip(r, 30.0, rig_sample, &w, every, &stick, &slips, &err) !=
          CS_OK || cs_file_commit(f, path, &err))
    goto fail;
  printf("  stick-slip:    k %g N/m pulled at %g m/s for 30 s: %d slips, stuck "
         "%.0f %% of the time   -> stickslip.csv\n", r->spring, r->pull_speed,
         slips, 100 * stick);

  /* break-away force against the rate of the applied force */
  snprintf(path, sizeof path, "%s/breakaway.csv", dir);
  if (!(f = cs_file_begin(path, &err))) goto fail;
  fprintf(f, "rate,F_breakaway\n");
  printf("  break-away:   ");
  /* up to ~50 N/s: beyond that the sigma1 zdot spike of the fast ramp, not
   * the bristle lag, sets the peak friction force */
  for (int k = 0; k <= 8; k++) {
    double rate = 0.1 * pow(10.0, k / 3.0), fb;
    if (cs_rig_breakaway(r, rate, &fb, &err) != CS_OK) goto fail;
    fprintf(f, "%.10g,%.10g\n", rate, fb);
    if (k % 3 == 0) printf(" %g N/s: %.4g N;", rate, fb);
  }
  if (cs_file_commit(f, path, &err) != CS_OK) goto fail;
  printf("   -> breakaway.csv\n");
  return 0;
fail:
  print_error(&err);
  return err.code == CS_ERR_DIVERGED ? EXIT_RUN_FAILED : EXIT_BAD_INPUT;
}

/* ---- studies -------------------------------------------------------------- */

static volatile int interrupted = 0;

static void on_signal(int sig) {
  (void)sig;
  interrupted = 1;
}

static void clock_text(double s, char *buf, int n) {
  long t = lround(s);
  if (t >= 3600) snprintf(buf, (size_t)n, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else snprintf(buf, (size_t)n, "%ld:%02ld", t / 60, t % 60);
}

typedef struct {
  int tty;
  int first;        /* cases done before this run (resumed) */
  double last;      /* elapsed at the last plain line */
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
  char el[32];
  clock_text(elapsed, el, sizeof el);
  if (p->tty) {
    fprintf(stderr, "\r  %d evaluations, %d failed, best %.6g, elapsed %s   ", evals, failed, best, el);
  } else if (elapsed - p->last >= 10.0) {
    fprintf(stderr, "  %d evaluations, %d failed, best %.6g, elapsed %s\n", evals, failed, best, el);
    p->last = elapsed;
  }
  fflush(stderr);
}

static int run_optim(const csStudy *st, const csBatchOptions *bo, progress_state *ps) {
  csOptimOptions o = {0};
  o.threads = bo->threads;
  o.out = bo->out;
  o.cancel = &interrupted;
  o.progress = optim_progress;
  o.progress_user = ps;
  csOptimReport rep;
  csError err;
  cs_error_clear(&err);
  csStatus s = cs_optim_run(st, &o, &rep, &err);
  if (ps->tty) fputc('\n', stderr);
  if (rep.evals > 0) {
    csError rerr;
    cs_report_write(rep.dir, &rerr);
  }
  if (s != CS_OK && rep.evals == 0) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  printf("%s: %d evaluations (%d failed) in %.1f s on %d thread%s; objective %.6g -> %.6g%s\n",
         rep.dir, rep.evals, rep.failed, rep.wall, rep.threads, rep.threads > 1 ? "s" : "",
         rep.f_start, rep.f_best, rep.feasible ? "" : " (constraints NOT met)");
  for (int k = 0; k < st->nvars; k++) {
    const csVariable *v = &st->var[k];
    printf("  %-28s %12.6g -> %12.6g %s", v->param->name, rep.x_start[k], rep.x_best[k], v->param->unit);
    if (st->kindc == CS_KIND_FIT) {
      if (isfinite(rep.std[k])) printf("  +- %.3g%s", rep.std[k], rep.determined[k] ? "" : "  (not determined)");
      else printf("  (not determined by the data)");
    }
    printf("\n");
  }
  if (st->kindc == CS_KIND_FIT)
    for (int c = 0; c < st->fit.nch; c++) printf("  RMS residual %-10s %.4g\n", st->fit.ch_name[c], rep.rms[c]);
  printf("  written: history.csv, best.csv, optimum.ini%s%s, report.md\n",
         st->kindc == CS_KIND_FIT ? ", fit.csv, fit.md, residuals.csv" : "",
         st->kindc == CS_KIND_FIT && st->fit.target != CS_FIT_CRANE ? "" : ", compare.md");
  if (s == CS_ERR_CANCELLED) {
    printf("  interrupted\n");
    return 130;
  }
  if (s != CS_OK) {
    print_error(&err);
    return EXIT_RUN_FAILED;
  }
  return rep.feasible ? 0 : EXIT_RUN_FAILED;
}

static void describe_study(const csStudy *st) {
  if (st->kindc != CS_KIND_SWEEP) {
    printf("study %s (%s): %d variable%s, %s", st->name, st->kind, st->nvars, st->nvars > 1 ? "s" : "",
           nlopt_algorithm_to_string((nlopt_algorithm)st->opt.algorithm));
    if (st->opt.local >= 0) printf(" then %s", nlopt_algorithm_to_string((nlopt_algorithm)st->opt.local));
    printf(", at most %d evaluations per start, %d start%s\n", st->opt.maxeval, st->opt.starts,
           st->opt.starts > 1 ? "s" : "");
    for (int k = 0; k < st->nvars; k++)
      printf("  %-28s start %g in [%g, %g] %s%s\n", st->var[k].param->name, st->var[k].start, st->var[k].lo,
             st->var[k].hi, st->var[k].param->unit, st->var[k].log ? ", log scale" : "");
    if (st->kindc == CS_KIND_FIT)
      printf("  data: %s, %d rows, %d channel%s\n", st->fit.data.file, st->fit.data.nrows, st->fit.nch,
             st->fit.nch > 1 ? "s" : "");
    return;
  }
  static const char *const modes[] = {"grid", "zip", "lhs", "random"};
  printf("study %s (%s, %s): %d sweep point%s x %d variant%s = %d case%s\n", st->name, st->kind,
         modes[st->mode], st->npoints, st->npoints > 1 ? "s" : "", st->nvariants,
         st->nvariants > 1 ? "s" : "", cs_study_cases(st), cs_study_cases(st) > 1 ? "s" : "");
  for (int a = 0; a < st->naxes; a++) {
    const csAxis *ax = &st->axis[a];
    if (ax->sampled)
      printf("  %-28s %s(%g, %g) %s\n", ax->param->name, ax->log ? "logrange" : "range", ax->lo,
             ax->hi, ax->param->unit);
    else
      printf("  %-28s %d values from %g to %g %s\n", ax->param->name, ax->n, ax->values[0],
             ax->values[ax->n - 1], ax->param->unit);
  }
  if (st->compare_friction) printf("  compare: friction on and off\n");
  char integ[128];
  integrator_desc(st->base, integ, sizeof integ);
  printf("  model: %s; %g s, %s, time series %s\n",
         st->model_file[0] ? st->model_file : "the embedded default crane", st->base->duration,
         integ, st->timeseries ? "for every case" : "not kept");
}

/* synthetic measurements: columns of a CSV (NEW=OLD renames), every n-th row,
 * Gaussian noise per column, reproducible from the seed */
static int cmd_synth(int argc, char **argv) {
  const char *in = NULL, *outp = NULL, *cols = NULL;
  long every = 1;
  unsigned long long seed = 1;
  const char *noise[CS_CSV_MAXCOLS];
  int nnoise = 0;
  for (int i = 0; i < argc; i++) {
    if (strcmp(argv[i], "--columns") == 0 && i + 1 < argc) cols = argv[++i];
    else if (strcmp(argv[i], "--every") == 0 && i + 1 < argc) every = strtol(argv[++i], NULL, 10);
    else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc) seed = strtoull(argv[++i], NULL, 10);
    else if (strcmp(argv[i], "--noise") == 0 && i + 1 < argc && nnoise < CS_CSV_MAXCOLS) noise[nnoise++] = argv[++i];
    else if (!in) in = argv[i];
    else if (!outp) outp = argv[i];
    else in = NULL;
  }
  if (!in || !outp || !cols || every < 1) {
    fprintf(stderr, "cranesim: error: usage: cranesim synth IN.csv OUT.csv --columns A,B,NEW=OLD "
                    "[--every N] [--noise COL=SIGMA]... [--seed S]\n");
    return EXIT_BAD_INPUT;
  }
  csTable t;
  csError err;
  cs_error_clear(&err);
  if (cs_table_read(in, &t, &err) != CS_OK) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  char names[CS_CSV_MAXCOLS][48], buf[1024];
  int src[CS_CSV_MAXCOLS], nc = 0;
  double sigma[CS_CSV_MAXCOLS] = {0};
  snprintf(buf, sizeof buf, "%s", cols);
  for (char *tok = strtok(buf, ","); tok && nc < CS_CSV_MAXCOLS; tok = strtok(NULL, ",")) {
    char *eq = strchr(tok, '=');
    const char *old = eq ? eq + 1 : tok;
    if (eq) *eq = '\0';
    snprintf(names[nc], 48, "%s", tok);
    src[nc] = cs_table_col(&t, old);
    if (src[nc] < 0) {
      fprintf(stderr, "cranesim: error: %s: no column '%s'\n", in, old);
      cs_table_free(&t);
      return EXIT_BAD_INPUT;
    }
    nc++;
  }
  for (int k = 0; k < nnoise; k++) {
    const char *eq = strchr(noise[k], '=');
    int found = 0;
    for (int c = 0; eq && c < nc; c++)
      if ((int)strlen(names[c]) == (int)(eq - noise[k]) && strncmp(names[c], noise[k], (size_t)(eq - noise[k])) == 0) {
        sigma[c] = strtod(eq + 1, NULL);
        found = 1;
      }
    if (!found) {
      fprintf(stderr, "cranesim: error: --noise %s: expected COL=SIGMA for an output column\n", noise[k]);
      cs_table_free(&t);
      return EXIT_BAD_INPUT;
    }
  }
  FILE *f = cs_file_begin(outp, &err);
  if (!f) {
    print_error(&err);
    cs_table_free(&t);
    return EXIT_BAD_INPUT;
  }
  fprintf(f, "# synthetic data from %s: every %ld-th row, Gaussian noise (seed %llu):", in, every, seed);
  for (int c = 0; c < nc; c++) if (sigma[c] > 0) fprintf(f, " %s %g", names[c], sigma[c]);
  fprintf(f, "\n");
  for (int c = 0; c < nc; c++) fprintf(f, "%s%s", c ? "," : "", names[c]);
  fprintf(f, "\n");
  unsigned long long rng = seed;
  for (int r = 0; r < t.nrows; r += (int)every) {
    for (int c = 0; c < nc; c++) {
      double v = t.v[r * t.ncols + src[c]] + (sigma[c] > 0 ? sigma[c] * cs_rng_gauss(&rng) : 0.0);
      fprintf(f, "%s%.10g", c ? "," : "", v);
    }
    fprintf(f, "\n");
  }
  cs_table_free(&t);
  if (cs_file_commit(f, outp, &err) != CS_OK) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  printf("%s written\n", outp);
  return 0;
}

static int cmd_report(int argc, char **argv) {
  if (argc != 1) {
    fprintf(stderr, "cranesim: error: usage: cranesim report RESULTS_DIR\n");
    return EXIT_BAD_INPUT;
  }
  csError err;
  cs_error_clear(&err);
  if (cs_report_write(argv[0], &err) != CS_OK) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  printf("%s/report.md written\n", argv[0]);
  return 0;
}

static int cmd_check(int argc, char **argv) {
  if (argc != 1) {
    fprintf(stderr, "cranesim: error: usage: cranesim check STUDY.ini\n");
    return EXIT_BAD_INPUT;
  }
  csError err;
  cs_error_clear(&err);
  csStudy *st;
  if (cs_study_load(argv[0], &st, &err) != CS_OK) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  describe_study(st);
  printf("%s: ok\n", argv[0]);
  cs_study_free(st);
  return 0;
}

static int cmd_run(int argc, char **argv) {
  csBatchOptions opt = {0};
  const char *file = NULL;
  for (int i = 0; i < argc; i++) {
    if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
      char *end;
      long n = strtol(argv[++i], &end, 10);
      if (*end || n < 1 || n > 4096) {
        fprintf(stderr, "cranesim: error: --threads: '%s' is not a thread count\n", argv[i]);
        return EXIT_BAD_INPUT;
      }
      opt.threads = (int)n;
    } else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      opt.out = argv[++i];
    } else if (strcmp(argv[i], "--resume") == 0) {
      opt.resume = 1;
    } else if (argv[i][0] == '-' || file) {
      fprintf(stderr, "cranesim: error: usage: cranesim run STUDY.ini [--threads N] [--resume] [--out DIR]\n");
      return EXIT_BAD_INPUT;
    } else {
      file = argv[i];
    }
  }
  if (!file) {
    fprintf(stderr, "cranesim: error: usage: cranesim run STUDY.ini [--threads N] [--resume] [--out DIR]\n");
    return EXIT_BAD_INPUT;
  }
  csError err;
  cs_error_clear(&err);
  csStudy *st;
  if (cs_study_load(file, &st, &err) != CS_OK) {
    print_error(&err);
    return EXIT_BAD_INPUT;
  }
  describe_study(st);
  progress_state ps = {isatty(2), 0, 0.0};
  opt.progress = progress;
  opt.progress_user = &ps;
  opt.cancel = &interrupted;
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  if (st->kindc != CS_KIND_SWEEP) {
    if (opt.resume) {
      fprintf(stderr, "cranesim: error: --resume is for sweeps\n");
      cs_study_free(st);
      return EXIT_BAD_INPUT;
    }
    int rc = run_optim(st, &opt, &ps);
    cs_study_free(st);
    return rc;
  }
  csBatchReport rep;
  csStatus s = cs_batch_run(st, &opt, &rep, &err);
  if (rep.done > 0) {
    csError rerr;
    cs_report_write(rep.dir, &rerr);
  }
  int rc = 0;
  if (s != CS_OK && s != CS_ERR_CANCELLED && rep.done == 0) {
    print_error(&err);
    rc = EXIT_BAD_INPUT;
  } else {
    printf("%s: %d of %d cases done (%d failed, %d from an earlier run) in %.1f s on %d "
           "thread%s", rep.dir, rep.done, rep.total, rep.failed, rep.resumed, rep.wall,
           rep.threads, rep.threads > 1 ? "s" : "");
    if (rep.ranks > 1) printf(" in each of %d MPI ranks", rep.ranks);
    if (rep.done > rep.resumed && rep.wall > 0)
      printf(", %.3g cases/s", (rep.done - rep.resumed) / rep.wall);
    printf("\n  tables: %s/summary.csv%s%s, report.md\n", rep.dir,
           st->compare_friction ? ", compare.csv, compare.md" : "",
           st->mode >= CS_SWEEP_LHS ? ", sensitivity.csv, sensitivity.md" : "");
    if (s == CS_ERR_CANCELLED) {
      printf("  interrupted: run again with --resume to finish the missing cases\n");
      rc = 130;
    } else if (s != CS_OK) {
      print_error(&err);
      rc = EXIT_RUN_FAILED;
    } else if (rep.failed) {
      printf("  %d case%s failed: see the status and reason columns of summary.csv\n",
             rep.failed, rep.failed > 1 ? "s" : "");
      rc = EXIT_RUN_FAILED;
    }
  }
  cs_study_free(st);
  return rc;
}

static int dispatch(int argc, char **argv) {
  if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "help") == 0 ||
      strcmp(argv[1], "-h") == 0) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? EXIT_BAD_INPUT : 0;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("cranesim %s\n", CS_VERSION);
    return 0;
  }
  if (strcmp(argv[1], "simulate") == 0) return cmd_simulate(argc - 2, argv + 2);
  if (strcmp(argv[1], "params") == 0) return cmd_params(argc - 2, argv + 2);
  if (strcmp(argv[1], "friction") == 0) return cmd_friction(argc - 2, argv + 2);
  if (strcmp(argv[1], "check") == 0) return cmd_check(argc - 2, argv + 2);
  if (strcmp(argv[1], "report") == 0) return cmd_report(argc - 2, argv + 2);
  if (strcmp(argv[1], "synth") == 0) return cmd_synth(argc - 2, argv + 2);
  if (strcmp(argv[1], "run") == 0) return cmd_run(argc - 2, argv + 2);
  fprintf(stderr, "cranesim: error: unknown command '%s'\n\n", argv[1]);
  usage(stderr);
  return EXIT_BAD_INPUT;
}

/* under mpirun every rank runs main(); the batch driver spreads a sweep's
 * cases over them, and only rank 0 writes and prints (the other ranks'
 * output goes to /dev/null).  Other commands run on rank 0 alone. */
int main(int argc, char **argv) {
#ifdef CS_MPI
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS ||
      provided < MPI_THREAD_SERIALIZED) {
    fprintf(stderr, "cranesim: error: MPI could not start with MPI_THREAD_SERIALIZED\n");
    return EXIT_BAD_INPUT;
  }
  int rank = cs_mpi_rank();
  if (rank > 0) {
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) return 1;
    if (argc < 2 || strcmp(argv[1], "run") != 0) {
      MPI_Finalize();
      return 0;
    }
  }
  int rc = dispatch(argc, argv);
  MPI_Finalize();
  return rank > 0 ? 0 : rc;
#else
  return dispatch(argc, argv);
#endif
}
