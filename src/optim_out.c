/* optim_out.c - the files of an optimisation: history.csv (merged from
 * the starts' parts), best.csv, optimum.ini, compare.csv and .md, and for a
 * fit residuals.csv, fit.csv and fit.md; its manifest. */
#include "optim_impl.h"

#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>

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

csStatus cs_history_merge(const csStudy *st, const char *dir, int starts, csError *err) {
  csOut o;
  csStatus s = cs_out_open_in(&o, dir, "history.csv", err);
  if (s != CS_OK) return s;
  cs_history_header(o.f, st);
  for (int k = 0; k < starts; k++) {
    char hp[1100], line[4096];
    cs_history_part(dir, k, hp, sizeof hp);
    FILE *in = fopen(hp, "r");
    if (!in) continue;
    if (fgets(line, sizeof line, in))
      while (fgets(line, sizeof line, in)) fputs(line, o.f);
    fclose(in);
    remove(hp);
  }
  return cs_out_commit(&o, err);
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
               "; that differs from the embedded default crane.\n", st->file, st->kind);
    for (int k = 0; k < cs_param_count(); k++) {
      const csParamInfo *p = cs_param_at(k);
      if (p->count > 1 || p->type == CS_PARAM_FILE || strchr(p->name, '.')) continue;
      if (cs_param_get(m, p) != cs_param_get(def, p)) {
        char v[64];
        cs_param_format(m, p, v, sizeof v);
        fprintf(f, "%s = %s\n", p->name, v);
      }
    }
    fprintf(f, "\n[study]\nname = %s_optimum\nkind = sweep\ndescription = the optimum of %s\n",
            st->name, st->name);
    char section[64] = "study";
    for (int k = 0; k < cs_param_count(); k++) {
      const csParamInfo *p = cs_param_at(k);
      const char *dot = strrchr(p->name, '.');
      if (p->count > 1 || p->type == CS_PARAM_FILE || !dot) continue;
      if (cs_param_get(m, p) == cs_param_get(def, p)) continue;
      char sec[64], v[64];
      snprintf(sec, sizeof sec, "%.*s", (int)(dot - p->name), p->name);
      if (strcmp(sec, section) != 0) {
        fprintf(f, "\n[%s]\n", sec);
        snprintf(section, sizeof section, "%s", sec);
      }
      cs_param_format(m, p, v, sizeof v);
      fprintf(f, "%s = %s\n", dot + 1, v);
    }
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

/* ---- residuals.csv, fit.csv, fit.md --------------------------------------------------- */

/* residuals.csv: data, fit and residual of every channel over time (or
 * velocity), and the RMS residual of each channel */
static csStatus write_residuals(const csStudy *st, const csEvaluator *e, const csOutcome *o, const char *dir,
                                csOptimReport *rep, int *rows, csError *err) {
  const csFitSpec *fs = &st->fit;
  csOut out;
  csStatus s = cs_out_open_in(&out, dir, "residuals.csv", err);
  if (s != CS_OK) return s;
  FILE *f = out.f;
  fprintf(f, "%s", fs->t_col >= 0 ? "t" : "v");
  for (int c = 0; c < fs->nch; c++) fprintf(f, ",%s_data,%s_fit,%s_residual", fs->ch_name[c], fs->ch_name[c], fs->ch_name[c]);
  fprintf(f, "\n");
  int k = 0;
  double sq[CS_MAX_CHANNELS] = {0};
  const csTable *D = &fs->data;
  *rows = 0;
  for (int r = 0; o->ok && r < D->nrows; r++) {
    if (!cs_fit_in_window(fs, r)) continue;
    fprintf(f, "%.10g", cs_table_at(D, r, fs->t_col >= 0 ? fs->t_col : fs->v_col));
    for (int c = 0; c < fs->nch; c++, k++) {
      double d = cs_table_at(D, r, fs->ch_data[c]);
      fprintf(f, ",%.10g,%.10g,%.10g", d, d + e->raw[k], e->raw[k]);
      sq[c] += e->raw[k] * e->raw[k];
    }
    fprintf(f, "\n");
    (*rows)++;
  }
  for (int c = 0; c < fs->nch; c++) rep->rms[c] = *rows ? sqrt(sq[c] / *rows) : NAN;
  return cs_out_commit(&out, err);
}

/* fit.csv: value, standard error, determined, start and bounds */
static csStatus write_fit_csv(const csStudy *st, const double *xbest, const csOptimReport *rep, const char *dir,
                              csError *err) {
  csOut out;
  csStatus s = cs_out_open_in(&out, dir, "fit.csv", err);
  if (s != CS_OK) return s;
  FILE *f = out.f;
  fprintf(f, "parameter,unit,value,std_error,rel_std_error,determined,start,lo,hi,log\n");
  for (int j = 0; j < st->nvars; j++) {
    const csVariable *v = &st->var[j];
    fprintf(f, "%s,%s,%.10g,", v->param->name, v->param->unit, xbest[j]);
    if (isfinite(rep->std[j])) fprintf(f, "%.6g,%.6g,", rep->std[j], xbest[j] != 0 ? rep->std[j] / fabs(xbest[j]) : 0);
    else fprintf(f, ",,");
    fprintf(f, "%s,%.10g,%.10g,%.10g,%d\n", rep->determined[j] ? "yes" : "no", v->start, v->lo, v->hi, v->log);
  }
  return cs_out_commit(&out, err);
}

/* fit.md: the same for a reader, with the channels' residuals */
static csStatus write_fit_md(const csStudy *st, const double *xbest, const csOptimReport *rep, int rows,
                             const char *dir, csError *err) {
  const csFitSpec *fs = &st->fit;
  csOut out;
  csStatus s = cs_out_open_in(&out, dir, "fit.md", err);
  if (s != CS_OK) return s;
  FILE *md = out.f;
  fprintf(md, "# %s: fitted parameters\n\nData: %s (%d rows in the window, channels:", st->name,
          fs->data.file, rows);
  for (int c = 0; c < fs->nch; c++) fprintf(md, " %s", fs->ch_name[c]);
  fprintf(md, "). Standard errors from the Jacobian of the weighted residuals at the optimum, "
              "s^2 (J^T J)^-1 with s^2 = SSR / (N - p).\n\n");
  fprintf(md, "| parameter | unit | fitted | std. error | relative | determined by the data |\n|---|---|---:|---:|---:|---|\n");
  for (int j = 0; j < st->nvars; j++) {
    fprintf(md, "| %s | %s | %.6g | ", st->var[j].param->name, st->var[j].param->unit, xbest[j]);
    if (isfinite(rep->std[j])) fprintf(md, "%.3g | %.2g %% | ", rep->std[j], xbest[j] != 0 ? 100 * rep->std[j] / fabs(xbest[j]) : 0);
    else fprintf(md, "– | – | ");
    fprintf(md, "%s |\n", rep->determined[j] ? "yes" : "**no**: the data cannot determine it");
  }
  fprintf(md, "\n| channel | RMS residual | weight |\n|---|---:|---:|\n");
  for (int c = 0; c < fs->nch; c++) fprintf(md, "| %s | %.4g | %.4g |\n", fs->ch_name[c], rep->rms[c], fs->weight[c]);
  return cs_out_commit(&out, err);
}

csStatus cs_write_fit(const csStudy *st, csEvaluator *e, const double *xbest, csOptimReport *rep,
                      const char *dir, csError *err) {
  csOutcome o;
  cs_eval_at(e, xbest, 0, &o, NULL); /* the residuals at the optimum */
  int rows = 0;
  csStatus s = write_residuals(st, e, &o, dir, rep, &rows, err);
  if (s == CS_OK) s = write_fit_csv(st, xbest, rep, dir, err);
  if (s == CS_OK) s = write_fit_md(st, xbest, rep, rows, dir, err);
  return s;
}

/* ---- manifest.ini ---------------------------------------------------------------------- */

csStatus cs_write_optim_manifest(const csStudy *st, const csOptimReport *rep, csStatus s, const char *dir,
                                 csError *err) {
  const char *aname = nlopt_algorithm_to_string((nlopt_algorithm)st->opt.algorithm);
  csManifest mf = {0};
  cs_manifest_set(&mf, "study", "%.120s", st->file);
  cs_manifest_set(&mf, "kind", "%s", st->kind);
  cs_manifest_set(&mf, "algorithm", "%s%s%s", aname ? aname : "?", st->opt.local >= 0 ? " + " : "",
                  st->opt.local >= 0 ? nlopt_algorithm_to_string((nlopt_algorithm)st->opt.local) : "");
  cs_manifest_set(&mf, "evaluations", "%d", rep->evals);
  cs_manifest_set(&mf, "failed_evaluations", "%d", rep->failed);
  cs_manifest_set(&mf, "threads", "%d", rep->threads);
  cs_manifest_set(&mf, "wall_time_s", "%.3f", rep->wall);
  cs_manifest_set(&mf, "state", "%s", s == CS_OK ? (rep->feasible ? "complete" : "complete, infeasible") : "failed");
  return cs_manifest_write(&mf, dir, err);
}
