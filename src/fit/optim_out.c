/* optim_out.c - the files of an optimisation: history.csv (merged from
 * the starts' parts), best.csv, optimum.ini, compare.csv and .md, and for a
 * fit residuals.csv, fit.csv and fit.md; its manifest. */
#include "optim_impl.h"
#include "cs_config.h"

#include <errno.h>
#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cs_files.h"
#include "cs_results.h"

/* ---- the history -------------------------------------------------------------- */

void cs_history_header(FILE *f, const csStudy *st) {
  fprintf(f, "start,phase,eval");
  for (int k = 0; k < st->nvars; k++) fprintf(f, ",%s", st->var[k].param->name);
  fprintf(f, ",objective");
  for (int k = 0; k < st->ncons; k++)
    fprintf(f, ",c_%s%s", cs_metric_info(st->con[k].metric)->name, st->con[k].upper ? "_max" : "_min");
  fprintf(f, ",status,reason\n");
}

void cs_history_line(FILE *f, const csStudy *st, int start, int phase, int eval, const double *x,
                     const csOutcome *o, int feasible) {
  fprintf(f, "%d,%d,%d", start, phase, eval);
  for (int k = 0; k < st->nvars; k++) fprintf(f, ",%.10g", x[k]);
  fprintf(f, ",%.10g", o->f);
  for (int k = 0; k < st->ncons; k++) fprintf(f, ",%.10g", o->c[k]);
  fprintf(f, ",%s,", o->ok ? (feasible ? "ok" : "infeasible") : "failed");
  cs_csv_text(f, o->reason);
  fputc('\n', f);
}

void cs_history_part(const char *dir, int k, char *buf, size_t n) {
  snprintf(buf, n, "%s/history_start%03d.csv", dir, k);
}

static void note_history_failure(csTally *all, const csError *e) {
#pragma omp critical(cs_optim_history)
  {
    if (!all->hist_failed++) cs_error_format(e, all->hist_why, sizeof all->hist_why);
  }
}

csOut *cs_history_part_open(const csStudy *st, const char *dir, int k, csTally *all) {
  char hp[1100];
  cs_history_part(dir, k, hp, sizeof hp);
  csOut *o = malloc(sizeof *o);
  csError e;
  if (!o) {
    cs_error_set(&e, CS_ERR_NOMEM, "", "out of memory for the history");
    note_history_failure(all, &e);
    return NULL;
  }
  if (cs_out_open(o, hp, &e) != CS_OK) {
    free(o);
    note_history_failure(all, &e);
    return NULL;
  }
  cs_history_header(o->f, st);
  return o;
}

void cs_history_part_close(csOut *o, csTally *all) {
  if (!o) return;
  csError e;
  if (cs_out_commit(o, &e) != CS_OK) note_history_failure(all, &e);
  free(o);
}

/* copy the rows of part `in` (its header skipped) to out; 0 on a read error */
static int copy_rows(FILE *in, FILE *out) {
  char *line = NULL;
  size_t cap = 0;
  int first = 1;
  while (getline(&line, &cap, in) > 0) {
    if (!first) fputs(line, out);
    first = 0;
  }
  free(line);
  return !ferror(in);
}

csStatus cs_history_merge(const csStudy *st, const char *dir, int starts, csError *err) {
  char hp[1100], final[1100];
  int there = 0, last = -1;
  for (int k = 0; k < starts; k++) {
    cs_history_part(dir, k, hp, sizeof hp);
    if (access(hp, F_OK) == 0) there++, last = k;
  }
  snprintf(final, sizeof final, "%s/history.csv", dir);
  if (there == 1) { /* one part is the history: renamed, no second copy on a full disk */
    cs_history_part(dir, last, hp, sizeof hp);
    if (rename(hp, final) != 0)
      return cs_error_set(err, CS_ERR_IO, "", "%s: cannot put it in place as %s: %s", hp, final, strerror(errno));
    return CS_OK;
  }
  csOut o;
  csStatus s = cs_out_open(&o, final, err);
  if (s != CS_OK) return s;
  cs_history_header(o.f, st);
  for (int k = 0; k < starts; k++) {
    cs_history_part(dir, k, hp, sizeof hp);
    FILE *in = fopen(hp, "r");
    if (!in) continue;
    int ok = copy_rows(in, o.f);
    fclose(in);
    if (!ok) {
      cs_out_abort(&o);
      s = cs_error_set(err, CS_ERR_IO, "", "cannot read it: %s", strerror(errno ? errno : EIO));
      if (err) snprintf(err->file, sizeof err->file, "%.1000s", hp);
      return s;
    }
  }
  if ((s = cs_out_commit(&o, err)) != CS_OK) return s; /* the parts stay */
  for (int k = 0; k < starts; k++) {
    cs_history_part(dir, k, hp, sizeof hp);
    remove(hp);
  }
  return CS_OK;
}

/* ---- best.csv ------------------------------------------------------------------ */

csStatus cs_write_best(const csStudy *st, const csOptimReport *rep, const char *dir, csError *err) {
  csOut o;
  csStatus s = cs_out_open_in(&o, dir, "best.csv", err);
  if (s != CS_OK) return s;
  fprintf(o.f, "parameter,unit,start,optimum,lo,hi\n");
  for (int k = 0; k < st->nvars; k++)
    fprintf(o.f, "%s,%s,%.10g,%.10g,%.10g,%.10g\n", st->var[k].param->name, st->var[k].param->unit,
            rep->x_start[k], rep->x_best[k], st->var[k].lo, st->var[k].hi);
  fprintf(o.f, "objective,-,%.10g,%.10g,,\n", rep->f_start, rep->f_best);
  return cs_out_commit(&o, err);
}

/* ---- optimum.ini ---------------------------------------------------------------- */

/* a study file of the optimum: every parameter that differs from the
 * embedded default, ready for cranesim run */
csStatus cs_write_optimum(const csStudy *st, const double *x, const char *dir, csError *err) {
  csModel mm, dd, *m = &mm, *def = &dd;
  csOut o;
  csStatus s = cs_study_point_model(st, x, m, err);
  if (s == CS_OK) s = cs_out_open_in(&o, dir, "optimum.ini", err);
  if (s == CS_OK) {
    FILE *f = o.f;
    cs_model_default(def);
    fprintf(f, "; the optimum of %s (kind = %s), written by cranesim: every parameter\n"
               "; that differs from the embedded default crane.\n", st->file, cs_study_kind(st->kind)->name);
    char study[600];
    snprintf(study, sizeof study, "\n[study]\nname = %s_optimum\nkind = sweep\ndescription = the optimum of %s\n",
             st->name, st->name);
    cs_config_write(f, m, def, 0, study);
    for (int j = 0; j < CS_ND; j++)
      if (m->drive[j].ref.ntable > 0)
        fprintf(f, "\n; drive%d follows a table in the original study: copy its table line here\n", j + 2);
    s = cs_out_commit(&o, err);
  }
  return s;
}

/* ---- compare.csv and compare.md ---------------------------------------------------- */

csStatus cs_write_compare(const csStudy *st, const csOutcome *a, const csOutcome *b, const char *dir,
                          csError *err) {
  csOut oc, om;
  csStatus s = cs_out_open2(&oc, &om, dir, "compare.csv", "compare.md", err);
  if (s != CS_OK) return s;
  FILE *f = oc.f, *md = om.f;
  fprintf(f, "metric,unit,start,optimum,abs_diff,rel_diff\n");
  fprintf(md, "# %s: the start against the optimum\n\n", st->name);
  if (!a->ok) fprintf(md, "The start failed: %s\n\n", a->reason);
  if (!b->ok) fprintf(md, "The optimum failed: %s\n\n", b->reason);
  fprintf(md, "| metric | unit | start | optimum | difference | relative |\n|---|---|---:|---:|---:|---:|\n");
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    double x = a->metric[i], y = b->metric[i];
    int ha = a->ok && isfinite(x), hb = b->ok && isfinite(y);
    fprintf(f, "%s,%s,", in->name, in->unit);
    fprintf(md, "| %s | %s |", in->name, in->unit);
    cs_write_pair_cells(f, md, ha, x, hb, y, 0);
  }
  return cs_out_commit2(&oc, &om, err);
}

/* ---- scenarios.csv ------------------------------------------------------------------ */

csStatus cs_write_scenarios(const csStudy *st, csEvaluator *e, const double *x_start, const double *x_best,
                            const char *dir, csError *err) {
  csOut o;
  csStatus s = cs_out_open_in(&o, dir, "scenarios.csv", err);
  if (s != CS_OK) return s;
  FILE *f = o.f;
  fprintf(f, "point,scenario");
  for (int a = 0; a < st->nscen_axes; a++) fprintf(f, ",%s", st->scen_axis[a].param->name);
  fprintf(f, ",status");
  for (int i = 0; i < CS_METRIC_COUNT; i++) fprintf(f, ",%s", cs_metric_info(i)->name);
  fputc('\n', f);
  int saved = e->scenario;
  for (int p = 0; p < 2; p++)
    for (int k = 0; k < st->nscen; k++) {
      csOutcome r;
      e->scenario = k;
      cs_eval_at(e, p ? x_best : x_start, 1, &r, NULL);
      fprintf(f, "%s,%d", p ? "optimum" : "start", k);
      for (int a = 0; a < st->nscen_axes; a++) fprintf(f, ",%.10g", st->scen_point[(size_t)k * st->nscen_axes + a]);
      fprintf(f, ",%s", r.ok ? "ok" : "failed");
      for (int i = 0; i < CS_METRIC_COUNT; i++) {
        if (r.ok && isfinite(r.metric[i])) fprintf(f, ",%.10g", r.metric[i]);
        else fputc(',', f);
      }
      fputc('\n', f);
    }
  e->scenario = saved;
  return cs_out_commit(&o, err);
}

/* ---- residuals.csv, fit.csv, fit.md --------------------------------------------------- */

/* residuals.csv: every record at the optimum, one row per sample of a
 * channel (t is the speed of a steady record's row) */
static csStatus write_residuals(const csStudy *st, csFitWork *w, const double *x, const char *dir, csError *err) {
  csOut out;
  csStatus s = cs_out_open_in(&out, dir, "residuals.csv", err);
  if (s != CS_OK) return s;
  FILE *f = out.f;
  fprintf(f, "record,role,channel,t,data,fit,residual,weighted\n");
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    double *rho = malloc(sizeof(double) * (size_t)rec->nres), *sim = malloc(sizeof(double) * (size_t)rec->nres);
    csError e;
    if (rho && sim && cs_fit_record(w, r, x, rho, sim, &e) == CS_OK)
      for (int i = 0, k = 0; i < rec->nrows; i++)
        for (int c = 0; c < rec->nch; c++) {
          double d = cs_record_value(rec, c, i);
          if (isnan(d)) continue;
          fprintf(f, rec->t_origin != 0 ? "%s,%s,%s,%.17g,%.10g,%.10g,%.10g,%.6g\n" /* a wall clock's digits */
                                        : "%s,%s,%s,%.10g,%.10g,%.10g,%.10g,%.6g\n",
                  rec->name, rec->role == CS_ROLE_FIT ? "fit" : "validate", rec->ch[c].name, rec->t[i] + rec->t_origin,
                  d, sim[k], sim[k] - d, rho[k]);
          k++;
        }
    free(rho);
    free(sim);
  }
  return cs_out_commit(&out, err);
}

/* whether the data determine parameter j: "no" (a direction the data do
 * not see) holds wherever the Jacobian was taken; "yes" only at a
 * converged optimum, where the standard errors hold; else "unknown" */
static const char *determined_word(const csFitReport *fr, int j) {
  if (fr->have_jacobian && !fr->determined[j]) return "no";
  return fr->verdict == CS_FIT_CONVERGED ? "yes" : "unknown";
}

/* fit.csv: value, standard error, determined, at a bound, start and bounds,
 * and the correlations with every variable */
static csStatus write_fit_csv(const csStudy *st, const double *xbest, const csOptimReport *rep, const char *dir,
                              csError *err) {
  const csFitReport *fr = &rep->fit;
  csOut out;
  csStatus s = cs_out_open_in(&out, dir, "fit.csv", err);
  if (s != CS_OK) return s;
  FILE *f = out.f;
  int shown = fr->verdict == CS_FIT_CONVERGED;
  fprintf(f, "parameter,unit,value,std_error,rel_std_error,determined,at_bound,start,lo,hi,log");
  for (int q = 0; q < st->nvars; q++) fprintf(f, ",corr_%s", st->var[q].param->name);
  fprintf(f, ",verdict\n");
  for (int j = 0; j < st->nvars; j++) {
    const csVariable *v = &st->var[j];
    fprintf(f, "%s,%s,%.10g,", v->param->name, v->param->unit, xbest[j]);
    if (shown && isfinite(fr->std[j])) fprintf(f, "%.6g,%.6g,", fr->std[j], xbest[j] != 0 ? fr->std[j] / fabs(xbest[j]) : 0);
    else fprintf(f, ",,");
    fprintf(f, "%s,%s,%.10g,%.10g,%.10g,%d", determined_word(fr, j),
            fr->at_bound[j] ? "yes" : "no", v->start, v->lo, v->hi, v->log);
    for (int q = 0; q < st->nvars; q++) {
      if (shown && isfinite(fr->corr[j][q])) fprintf(f, ",%.4f", fr->corr[j][q]);
      else fprintf(f, ",");
    }
    fprintf(f, ",%s\n", cs_fit_verdict_word(fr->verdict));
  }
  return cs_out_commit(&out, err);
}

/* the verdict a reader acts on: converged, or why the standard errors are
 * not shown */
static void fit_verdict(FILE *md, const csStudy *st, const csOptimReport *rep) {
  const csFitReport *fr = &rep->fit;
  if (fr->verdict != CS_FIT_CONVERGED) {
    const char *t = fr->verdict_text, *colon = strchr(t, ':');
    int head = colon ? (int)(colon - t) : (int)strlen(t);
    fprintf(md, "**%.*s**%s\n\n", head, t, colon ? colon : "");
  } else {
    fprintf(md, "Converged: a Gauss-Newton step from the optimum would move no parameter by more than %.2g of the "
                "standard error white noise would give it (s^2 at most 1: a step of s of them lowers the objective by "
                "about s^2 units of the noise, whatever the residuals' colour). Standard errors from the Jacobian of the residuals at the optimum (central "
                "differences), s^2 H^+ M H^+ plus the serial terms of each channel (below), with s^2 = %.4g (the mean squared residual per degree of freedom, %d "
                "residuals, %d parameters: 1 when the residuals are as large as the noise).\n\n",
            fr->step, fr->s2, fr->nres, st->nvars);
  }
  for (int k = 0; k < fr->ncombo; k++) fprintf(md, "- %s.\n", fr->combo[k]);
  if (fr->ncombo) fprintf(md, "\n");
}

static void fit_parameters(FILE *md, const csStudy *st, const double *xbest, const csFitReport *fr) {
  int shown = fr->verdict == CS_FIT_CONVERGED;
  fprintf(md, "| parameter | unit | fitted | std. error | relative | over white noise | determined by the data |\n"
              "|---|---|---:|---:|---:|---:|---|\n");
  for (int j = 0; j < st->nvars; j++) {
    fprintf(md, "| %s | %s | %.6g | ", st->var[j].param->name, st->var[j].param->unit, xbest[j]);
    if (shown && isfinite(fr->std[j]))
      fprintf(md, "%.3g | %.2g %% | %.3g | ", fr->std[j], xbest[j] != 0 ? 100 * fr->std[j] / fabs(xbest[j]) : 0,
              fr->se_factor[j]);
    else fprintf(md, "– | – | – | ");
    fprintf(md, "%s%s |\n", fr->have_jacobian && !fr->determined[j] ? "**no**: the data cannot determine it"
                            : !fr->have_jacobian ? "unknown"
                            : fr->verdict == CS_FIT_CONVERGED ? "yes"
                                                              : "not assessed (not converged)",
            fr->at_bound[j] ? " (on a bound of its range)" : "");
  }
  fprintf(md, "\n");
  int nd = 0;
  for (int j = 0; j < st->nvars; j++) nd += fr->determined[j];
  if (!shown || nd < 2) return;
  fprintf(md, "Correlations of the estimates:\n\n|   |");
  for (int q = 0; q < st->nvars; q++) fprintf(md, " %s |", st->var[q].param->name);
  fprintf(md, "\n|---|");
  for (int q = 0; q < st->nvars; q++) fprintf(md, "---:|");
  fprintf(md, "\n");
  for (int p = 0; p < st->nvars; p++) {
    fprintf(md, "| %s |", st->var[p].param->name);
    for (int q = 0; q < st->nvars; q++) {
      if (isfinite(fr->corr[p][q])) fprintf(md, " %+.2f |", fr->corr[p][q]);
      else fprintf(md, " – |");
    }
    fprintf(md, "\n");
  }
  fprintf(md, "\n");
}

static const char *const SOURCE[] = {"given (noise =)", "given (weights =)", "estimated from the data",
                                     "estimated from the residuals"};

static void fit_records(FILE *md, const csStudy *st, const csFitReport *fr) {
  fprintf(md, "Records (the objective is the sum over the fit records of weight x the mean squared residual; "
              "a validate record is only compared):\n\n");
  fprintf(md, "| record | role | kind | data | rows in the window | weight | mean squared residual |\n"
              "|---|---|---|---|---:|---:|---:|\n");
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    fprintf(md, "| %s | %s | %s | %s | %d | %g | ", rec->name, rec->role == CS_ROLE_FIT ? "fit" : "validate",
            cs_record_kind_name(rec->kind), rec->data.file, rec->nrows, rec->weight);
    if (fr->ok[r]) fprintf(md, "%.4g |\n", fr->chi2[r]);
    else fprintf(md, "failed: %s |\n", fr->reason[r]);
  }
  fprintf(md, "\n| record | channel | noise | noise from | RMS residual | missing samples | lag-1 autocorrelation | "
              "Newey-West lags | variance factor n/n_eff |\n|---|---|---:|---|---:|---:|---:|---:|---:|\n");
  for (int r = 0; r < st->nrecords; r++)
    for (int c = 0; c < st->record[r].nch; c++) {
      const csChannel *ch = &st->record[r].ch[c];
      fprintf(md, "| %s | %s | %.4g | %s | ", st->record[r].name, ch->name, fr->noise[r][c], SOURCE[fr->source[r][c]]);
      if (isfinite(fr->rms[r][c])) fprintf(md, "%.4g | %d | ", fr->rms[r][c], ch->missing);
      else fprintf(md, "– | %d | ", ch->missing);
      if (fr->have_jacobian && isfinite(fr->acf1[r][c]))
        fprintf(md, "%+.3f%s | %d | %.3g |\n", fr->acf1[r][c], fr->acf1[r][c] > 0.5 ? " (coloured)" : "",
                fr->nw_lag[r][c], fr->nw_factor[r][c]);
      else fprintf(md, "– | – | – |\n");
    }
  if (fr->have_jacobian)
    fprintf(md, "\nThe standard errors allow for the serial correlation of each channel's residuals (Newey-West, "
                "Bartlett weights over the lags shown, Andrews' bandwidth); the variance factor is the long-run "
                "variance of the channel's residuals over their plain variance (1 for white noise).\n");
  if (fr->reweighted)
    fprintf(md, "\nThe noise of the channels estimated from the data was re-estimated from the residuals and the "
                "search repeated from the optimum %d time%s.\n", fr->reweighted, fr->reweighted > 1 ? "s" : "");
}

/* fit.md: the same for a reader, with the verdict, the records and their channels */
static csStatus write_fit_md(const csStudy *st, const double *xbest, const csOptimReport *rep, const char *dir,
                             csError *err) {
  csOut out;
  csStatus s = cs_out_open_in(&out, dir, "fit.md", err);
  if (s != CS_OK) return s;
  FILE *md = out.f;
  fprintf(md, "# %s: fitted parameters\n\n", st->name);
  fprintf(md, "%s from %d start%s, %d evaluations; objective %.6g at the start, %.6g at the optimum.\n\n",
          st->opt.lsq ? "Least squares (GSL trust-region Levenberg-Marquardt)" : "NLopt", rep->starts_run,
          rep->starts_run > 1 ? "s" : "", rep->evals, rep->f_start, rep->f_best);
  if (rep->init_note[0]) fprintf(md, "Optimize.init: %s.\n\n", rep->init_note);
  if (rep->starts_note[0]) fprintf(md, "Optimize.%s.\n\n", rep->starts_note);
  if (rep->tol_note[0]) fprintf(md, "The integrator's tolerance: %s.\n\n", rep->tol_note);
  fit_verdict(md, st, rep);
  fit_parameters(md, st, xbest, &rep->fit);
  fit_records(md, st, &rep->fit);
  return cs_out_commit(&out, err);
}

csStatus cs_write_fit(const csStudy *st, csFitWork *w, const double *xbest, const csOptimReport *rep,
                      const char *dir, csError *err) {
  csStatus s = write_residuals(st, w, xbest, dir, err);
  if (s == CS_OK) s = write_fit_csv(st, xbest, rep, dir, err);
  if (s == CS_OK) s = write_fit_md(st, xbest, rep, dir, err);
  return s;
}

/* ---- manifest.ini ---------------------------------------------------------------------- */

csStatus cs_write_optim_manifest(csResults *res, const csStudy *st, const csOptimReport *rep, csStatus s,
                                 const csError *why, int last, csError *err) {
  const char *aname = nlopt_algorithm_to_string((nlopt_algorithm)st->opt.algorithm);
  csManifest mf = {0};
  cs_manifest_set(&mf, "study", "%.120s", st->file);
  if (st->opt.lsq)
    cs_manifest_set(&mf, "algorithm", "lsq (GSL trust-region Levenberg-Marquardt)");
  else
    cs_manifest_set(&mf, "algorithm", "%s%s%s", aname ? aname : "?", st->opt.local >= 0 ? " + " : "",
                    st->opt.local >= 0 ? nlopt_algorithm_to_string((nlopt_algorithm)st->opt.local) : "");
  cs_manifest_set(&mf, "evaluations", "%d", rep->evals);
  cs_manifest_set(&mf, "failed_evaluations", "%d", rep->failed);
  cs_manifest_set(&mf, "threads", "%d", rep->threads);
  cs_manifest_set(&mf, "wall_time_s", "%.3f", rep->wall);
  if (!last) return cs_results_manifest(res, CS_STATE_RUNNING, NULL, &mf, err);
  char reason[700] = "";
  csRunState state = s == CS_OK ? CS_STATE_COMPLETE : s == CS_ERR_CANCELLED ? CS_STATE_INTERRUPTED : CS_STATE_FAILED;
  if (s != CS_OK && why) cs_error_format(why, reason, sizeof reason);
  if (rep->have_best && st->ncons > 0) cs_manifest_set(&mf, "feasible", "%s", rep->feasible ? "yes" : "no");
  if (rep->history[0]) cs_manifest_set(&mf, "history", "%s", rep->history);
  if (st->kind == CS_KIND_FIT && s != CS_ERR_CANCELLED)
    cs_manifest_set(&mf, "verdict", "%s", rep->have_best ? cs_fit_verdict_word(rep->fit.verdict) : "failed");
  return cs_results_close(res, state, reason, &mf, err);
}
