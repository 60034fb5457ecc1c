/* print.c - what the user reads on the terminal: the summaries of each
 * command, the tables of params, metrics and columns, the progress lines,
 * the errors. */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <nlopt.h>

#include "cli.h"
#include "cs_sensitivity.h"

void cli_print_error(const csError *e) {
  char buf[1024];
  cs_error_format(e, buf, sizeof buf);
  fprintf(stderr, "cranesim: error: %s\n", buf);
}

static const double RAD2DEG = 180.0 / CS_PI;

void cli_bytes_text(double b, char *buf, size_t n) {
  if (b >= 1e9) snprintf(buf, n, "%.3g GB", b / 1e9);
  else if (b >= 1e6) snprintf(buf, n, "%.3g MB", b / 1e6);
  else snprintf(buf, n, "%.3g kB", b / 1e3);
}

/* 0 when a run's estimated output is within --max-output; else says so
 * (with the figure and what makes it) and gives the exit status */
int cli_output_too_large(double bytes, const char *what, double limit, const char *fix) {
  if (bytes <= limit) return 0;
  char a[32], b[32];
  cli_bytes_text(bytes, a, sizeof a);
  cli_bytes_text(limit, b, sizeof b);
  fprintf(stderr, "cranesim: error: --max-output: this run would write about %s (%.4g bytes; %s), more than "
          "the %s allowed (%.0f bytes): %s, or raise --max-output BYTES\n", a, bytes, what, b, limit, fix);
  return EXIT_BAD_INPUT;
}

void cli_simulate_summary(const char *dir, const csSimulateReport *rep) {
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

static void clock_text(double s, char *buf, int n) {
  long t = lround(s);
  if (t >= 3600) snprintf(buf, (size_t)n, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else snprintf(buf, (size_t)n, "%ld:%02ld", t / 60, t % 60);
}

void cli_on_sim_progress(void *user, double t, double duration) {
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

/* the run has started: what it is, and how long an RK4 run will take */
void cli_on_sim_started(void *user, const csModel *m, const char *integ) {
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

/* a complete model file: every parameter at its value */
void cli_params_ini(const csModel *m) {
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

void cli_params_table(const csModel *m, int markdown) {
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

/* name, unit and description of a list (metrics or columns) */
void cli_list_table(int n, const char *(*name)(int), const char *(*unit)(int), const char *(*desc)(int),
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

void cli_friction_summary(const csRig *r, const csRigReport *rep) {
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

void cli_progress(void *user, int done, int total, int failed, double elapsed) {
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

void cli_optim_progress(void *user, int evals, int failed, double best, double elapsed) {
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

void cli_optim_summary(const csStudy *st, const csOptimReport *rep, int written, int report) {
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
int cli_report_failed(const char *dir, const csError *rerr, int rc) {
  cli_print_error(rerr);
  fprintf(stderr, "cranesim: the report of %s is not complete (its tables are); `cranesim report %s` writes it "
                  "again\n", dir, dir);
  return rc ? rc : cli_exit_of(rerr, EXIT_IO);
}

void cli_optim_notice(void *user, const char *text) {
  progress_state *p = user;
  fprintf(stderr, "%s  note: %s\n", p->tty ? "\r" : "", text);
  fflush(stderr);
}

static void describe_optim(const csStudy *st, int with_start) {
  printf("study %s (%s): %d variable%s, %s", st->name, cs_study_kind(st->kind)->name, st->nvars, st->nvars > 1 ? "s" : "",
         st->opt.lsq ? "least squares" : nlopt_algorithm_to_string((nlopt_algorithm)st->opt.algorithm));
  if (st->opt.local >= 0) printf(" then %s", nlopt_algorithm_to_string((nlopt_algorithm)st->opt.local));
  if (st->opt.lsq) {
    printf(", at most %d steps of %d evaluations per start and stage (maxeval %d", st->opt.maxeval / (st->nvars + 1),
           st->nvars + 1, st->opt.maxeval);
    if (cs_lsq_stage_maxeval(st, 0, 1) < st->opt.maxeval)
      printf("; %d in a horizon stage and in a start after the first", cs_lsq_stage_maxeval(st, 0, 1) / (st->nvars + 1));
    printf("), ");
  }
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
  if (st->kind == CS_KIND_FIT && with_start) { /* (a run says it in its summary, with its objective) */
    double x[CS_MAX_VARS];
    char note[1200];
    csError e;
    if (cs_fit_data_start(st, x, NULL, cs_thread_count(0), note, sizeof note, NULL, &e) == CS_OK && note[0])
      printf("  %s\n", note);
  }
  if (st->opt.nhorizons > 0) {
    printf("  horizons: the first");
    for (int k = 0; k < st->opt.nhorizons; k++) printf("%s %g", k ? "," : "", st->opt.horizon[k]);
    printf(" of every record's window, then all of it\n");
  }
}

void cli_describe_study(const csStudy *st, int with_start) {
  if (cs_study_kind(st->kind)->optimises) {
    describe_optim(st, with_start);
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

/* the angles of an INI file given without a unit (taken as radians):
 * "FILE:LINE: NAME = VALUE"; study sections name parameters by their key */
int cli_list_bare_angles(const char *file, int study, int shown) {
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

/* a note when the study's model (a tune's or fit's at the start) ends
 * before the residual window after its drives does: the residual metrics
 * would not apply there */
void cli_window_note(const csStudy *st) {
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
