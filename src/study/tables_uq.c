/* tables_uq.c - the tables of uncertainty and global sensitivity, from the
 * stored case files: stats.csv and .md (lhs and random sweeps: mean, sd
 * and quantiles of every metric, and with compare = friction the friction
 * effect with its interval), sobol.csv and .md (first-order and total
 * indices with bootstrap intervals), morris.csv and .md (mu*, sigma).  The
 * numbers come from sensitivity.c; they are the same however and wherever
 * the cases ran. */
#include "batch_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_files.h"
#include "cs_math.h"
#include "cs_sensitivity.h"

enum { SOBOL_BOOT = 1000 };

/* every case's values; NULL when out of memory */
static csCaseVals *read_all(const csStudy *st, const char *dir) {
  int nc = cs_study_cases(st);
  csCaseVals *c = malloc(sizeof *c * (size_t)(nc > 0 ? nc : 1));
  char *row = malloc(ROW_MAX);
  if (!c || !row) {
    free(c), free(row);
    return NULL;
  }
  for (int k = 0; k < nc; k++) cs_case_read(dir, st, k, row, &c[k]);
  free(row);
  return c;
}

/* the failed cases and those not run, as a table */
static void md_failed(FILE *md, const csStudy *st, const csCaseVals *c) {
  int nc = cs_study_cases(st), failed = 0, missing = 0;
  for (int k = 0; k < nc; k++) failed += c[k].have && !c[k].ok, missing += !c[k].have;
  if (failed) {
    fprintf(md, "\n## Failed cases\n\n%d case%s failed; the figures above leave %s out.\n\n"
                "| case | point |%s parameters | reason |\n|---:|---:|%s---|---|\n",
            failed, failed > 1 ? "s" : "", failed > 1 ? "them" : "it", st->compare_friction ? " friction |" : "",
            st->compare_friction ? "---|" : "");
    for (int k = 0; k < nc; k++) {
      if (!c[k].have || c[k].ok) continue;
      fprintf(md, "| %d | %d | ", k, k / st->nvariants);
      if (st->compare_friction) fprintf(md, "%s | ", k % 2 ? "off" : "on");
      cs_md_point(md, st, k / st->nvariants);
      fprintf(md, " | ");
      cs_md_escape(md, c[k].reason);
      fprintf(md, " |\n");
    }
  }
  if (missing) fprintf(md, "\n%d of %d cases are not run yet.\n", missing, nc);
}

static double to_shown(const char *unit, double v) {
  return strcmp(unit, "rad") == 0 ? v * 180.0 / CS_PI : v;
}

/* ---- stats ------------------------------------------------------------------------ */

typedef struct {
  int n;
  double mean, sd, q[3]; /* 2.5, 50, 97.5 % */
} csSummary;

static csSummary summarize(double *v, int n) {
  csSummary s = {n, NAN, NAN, {NAN, NAN, NAN}};
  if (n == 0) return s;
  double m = 0, ss = 0;
  for (int i = 0; i < n; i++) m += v[i];
  m /= n;
  for (int i = 0; i < n; i++) ss += (v[i] - m) * (v[i] - m);
  s.mean = m;
  s.sd = n > 1 ? sqrt(ss / (n - 1)) : NAN;
  cs_sort(v, n);
  s.q[0] = cs_quantile_sorted(v, n, 0.025);
  s.q[1] = cs_quantile_sorted(v, n, 0.5);
  s.q[2] = cs_quantile_sorted(v, n, 0.975);
  return s;
}

static void csv_num(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, ",%.10g", v);
  else fprintf(f, ",");
}

/* metric i over the points: variant v (0, 1), or with v = 2 the change
 * with - without friction, v = 3 the relative change (the settling time
 * only where both settled) */
static int gather(const csStudy *st, const csCaseVals *c, int i, int v, double *out) {
  int n = 0, V = st->nvariants;
  for (int p = 0; p < st->npoints; p++) {
    if (v < 2) {
      const csCaseVals *a = &c[p * V + v];
      if (a->have && a->ok && isfinite(a->v[i])) out[n++] = a->v[i];
      continue;
    }
    const csCaseVals *a = &c[2 * p], *b = &c[2 * p + 1];
    if (!a->have || !b->have || !a->ok || !b->ok || !isfinite(a->v[i]) || !isfinite(b->v[i])) continue;
    if (i == CS_METRIC_settling_time && (a->v[CS_METRIC_settled] != 1 || b->v[CS_METRIC_settled] != 1)) continue;
    double d = a->v[i] - b->v[i];
    if (v == 2) out[n++] = d;
    else if (b->v[i] != 0) out[n++] = d / fabs(b->v[i]);
  }
  return n;
}

/* a relative change as a signed percentage without exponents: +18.3 %,
 * +0.071 %, +5731 % */
static void md_percent(FILE *md, double r) {
  double v = 100 * r, a = fabs(v);
  if (a >= 100) fprintf(md, "%+.0f %%", v);
  else if (a >= 1) fprintf(md, "%+.1f %%", v);
  else fprintf(md, "%+.2g %%", v);
}

/* stats.md's friction effect: at each drawn point the change with - without
 * friction, its median and the interval holding 95 % of the draws */
static void stats_effect(FILE *md, const csStudy *st, const csCaseVals *c, double *w) {
  fprintf(md, "## Friction effect\n\nThe change with − without friction at each drawn point: its median and the "
              "interval holding 95 %% of the draws (2.5 … 97.5 %%), relative to the value without friction where "
              "a relative change means something.\n\n| metric | effect (95 %%) | absolute change (95 %%) | points |\n"
              "|---|---|---|---:|\n");
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    if (!(in->kind & CS_MK_HEAD)) continue;
    int rel = (in->kind & ~CS_MK_HEAD) == CS_MK_REL;
    int n = gather(st, c, i, 2, w);
    csSummary a = summarize(w, n);
    int nr = rel ? gather(st, c, i, 3, w) : 0;
    csSummary r = summarize(w, nr);
    fprintf(md, "| %s | ", in->name);
    if (nr) {
      md_percent(md, r.q[1]), fprintf(md, " (95 %%: ");
      md_percent(md, r.q[0]), fprintf(md, " … ");
      md_percent(md, r.q[2]), fprintf(md, ")");
    } else {
      fprintf(md, "–");
    }
    fprintf(md, " | ");
    if (n) {
      cs_md_value(md, in->unit, a.q[1], 1), fprintf(md, " %s (95 %%: ", cs_md_unit(in->unit));
      cs_md_value(md, in->unit, a.q[0], 1), fprintf(md, " … ");
      cs_md_value(md, in->unit, a.q[2], 1), fprintf(md, ")");
    } else {
      fprintf(md, "–");
    }
    fprintf(md, " | %d |\n", n);
  }
}

csStatus cs_tables_stats(const csStudy *st, const char *dir, csError *err) {
  csCaseVals *c = read_all(st, dir);
  double *w = malloc(sizeof(double) * (size_t)(st->npoints > 0 ? st->npoints : 1));
  if (!c || !w) {
    free(c), free(w);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  csOut oc, om;
  csStatus s = cs_out_open2(&oc, &om, dir, "stats.csv", "stats.md", err);
  if (s != CS_OK) {
    free(c), free(w);
    return s;
  }
  FILE *f = oc.f, *md = om.f;
  static const char *const VNAME[4] = {"on", "off", "effect", "effect_rel"};
  fprintf(f, "metric,unit,friction,cases,mean,sd,q2.5,q50,q97.5\n");
  int nv = st->compare_friction ? 4 : 1;
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    for (int v = 0; v < nv; v++) {
      int n = gather(st, c, i, v, w);
      if (n == 0) continue;
      csSummary sm = summarize(w, n);
      fprintf(f, "%s,%s,%s,%d", in->name, v == 3 ? "-" : in->unit, st->compare_friction ? VNAME[v] : "all", n);
      csv_num(f, sm.mean), csv_num(f, sm.sd), csv_num(f, sm.q[0]), csv_num(f, sm.q[1]), csv_num(f, sm.q[2]);
      fprintf(f, "\n");
    }
  }
  /* stats.md: the headline metrics */
  int ok = 0;
  for (int p = 0; p < st->npoints; p++) ok += c[p * st->nvariants].have && c[p * st->nvariants].ok;
  fprintf(md, "# %s: the metrics' distribution\n\n", st->name);
  if (st->description[0]) fprintf(md, "%s\n\n", st->description);
  fprintf(md, "%d points drawn (%s", st->npoints, cs_sweep_mode_name(st->mode));
  int nfree = st->naxes - st->nfit;
  if (st->nfit) fprintf(md, "; %d parameter%s jointly from the fit %s, normal in its search space", st->nfit,
                        st->nfit > 1 ? "s" : "", st->from_fit);
  if (nfree) fprintf(md, "; %d parameter%s from %s distribution%s", nfree, nfree > 1 ? "s" : "",
                     nfree > 1 ? "their" : "its", nfree > 1 ? "s" : "");
  fprintf(md, "), %d succeeded%s. Mean, standard deviation and the 2.5, 50 and 97.5 %% quantiles over the "
              "successful cases (angles in degrees); stats.csv has every metric.\n\n",
          ok, st->compare_friction ? " with friction" : "");
  for (int v = 0; v < (st->compare_friction ? 2 : 1); v++) {
    if (st->compare_friction) fprintf(md, "## %s friction\n\n", v ? "Without" : "With");
    fprintf(md, "| metric | unit | cases | mean | sd | 2.5 %% | median | 97.5 %% |\n|---|---|---:|---:|---:|---:|---:|---:|\n");
    for (int i = 0; i < CS_METRIC_COUNT; i++) {
      const csMetricInfo *in = cs_metric_info(i);
      if (!(in->kind & CS_MK_HEAD)) continue;
      int n = gather(st, c, i, v, w);
      fprintf(md, "| %s | %s | %d | ", in->name, cs_md_unit(in->unit), n);
      csSummary sm = summarize(w, n);
      double sd = sm.sd;
      cs_md_value(md, in->unit, sm.mean, 0), fprintf(md, " | ");
      if (isfinite(sd)) fprintf(md, "%.3g", to_shown(in->unit, sd));
      else fprintf(md, "–");
      for (int q = 0; q < 3; q++) fprintf(md, " | "), cs_md_value(md, in->unit, sm.q[q], 0);
      fprintf(md, " |\n");
    }
    fprintf(md, "\n");
  }
  if (st->compare_friction) stats_effect(md, st, c, w);
  md_failed(md, st, c);
  free(c), free(w);
  return cs_out_commit2(&oc, &om, err);
}

/* ---- sobol -------------------------------------------------------------------------- */

csStatus cs_tables_sobol(const csStudy *st, const char *dir, csError *err) {
  int k = st->naxes, n = st->samples, np = st->npoints;
  csCaseVals *c = read_all(st, dir);
  double *y = malloc(sizeof(double) * (size_t)np);
  csSobolIndex *idx = malloc(sizeof *idx * (size_t)k * CS_METRIC_COUNT);
  int *used = malloc(sizeof(int) * CS_METRIC_COUNT);
  if (!c || !y || !idx || !used) {
    free(c), free(y), free(idx), free(used);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  csStatus s = CS_OK;
  for (int i = 0; i < CS_METRIC_COUNT && s == CS_OK; i++) {
    for (int p = 0; p < np; p++) {
      const csCaseVals *a = &c[p * st->nvariants];
      y[p] = a->have && a->ok ? a->v[i] : NAN;
    }
    s = cs_sobol_indices(n, k, y, SOBOL_BOOT, 0x736f626fULL + (unsigned long long)i, idx + (size_t)i * k, &used[i], err);
  }
  csOut oc, om;
  if (s == CS_OK) s = cs_out_open2(&oc, &om, dir, "sobol.csv", "sobol.md", err);
  if (s != CS_OK) {
    free(c), free(y), free(idx), free(used);
    return s;
  }
  FILE *f = oc.f, *md = om.f;
  fprintf(f, "metric,parameter,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi,samples,of\n");
  for (int i = 0; i < CS_METRIC_COUNT; i++)
    for (int a = 0; a < k; a++) {
      const csSobolIndex *x = &idx[(size_t)i * k + a];
      if (!isfinite(x->s1)) continue; /* constant, or too few samples */
      fprintf(f, "%s,%s", cs_metric_info(i)->name, st->axis[a].param->name);
      csv_num(f, x->s1), csv_num(f, x->s1_lo), csv_num(f, x->s1_hi);
      csv_num(f, x->st), csv_num(f, x->st_lo), csv_num(f, x->st_hi);
      fprintf(f, ",%d,%d\n", used[i], n);
    }
  fprintf(md, "# %s: Sobol indices\n\n", st->name);
  if (st->description[0]) fprintf(md, "%s\n\n", st->description);
  fprintf(md, "Saltelli's design on a Sobol sequence: N = %d samples of %d parameters, N (k + 2) = %d points%s. "
              "First-order index S1 (Saltelli et al. 2010): the share of the metric's variance its parameter "
              "explains alone; total index ST (Jansen 1999): the share it has a hand in, interactions included "
              "(ST − S1: its interactions; the S1 add up to at most 1). 95 %% intervals from %d bootstrap "
              "resamples of the samples. A sample with a failed case is left out whole, so each metric says "
              "how many samples its indices rest on.%s\n\n",
          n, k, np, st->compare_friction ? ", each with and without friction (the indices: with friction)" : "",
          SOBOL_BOOT, " sobol.csv has every metric.");
  fprintf(md, "| parameter | distribution |\n|---|---|\n");
  for (int a = 0; a < k; a++) {
    const csAxis *ax = &st->axis[a];
    const csDistInfo *d = cs_dist_info(ax->dist);
    fprintf(md, "| %s | %s(", ax->param->name, d->name);
    for (int q = 0; q < d->nargs; q++) fprintf(md, "%s%g", q ? ", " : "", ax->arg[q]);
    fprintf(md, ") %s |\n", ax->param->unit);
  }
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    if (!(in->kind & CS_MK_HEAD)) continue;
    fprintf(md, "\n## %s\n\n", in->name);
    if (!isfinite(idx[(size_t)i * k].s1)) {
      fprintf(md, "No indices: %s (%d of %d samples complete).\n", used[i] < 2 ? "too few complete samples" : "the metric does not vary",
              used[i], n);
      continue;
    }
    fprintf(md, "On %d of %d samples.\n\n| parameter | S1 | S1 95 %% | ST | ST 95 %% |\n|---|---:|---|---:|---|\n", used[i], n);
    for (int a = 0; a < k; a++) {
      const csSobolIndex *x = &idx[(size_t)i * k + a];
      fprintf(md, "| %s | %.3f | %.3f … %.3f | %.3f | %.3f … %.3f |\n", st->axis[a].param->name, x->s1, x->s1_lo,
              x->s1_hi, x->st, x->st_lo, x->st_hi);
    }
  }
  md_failed(md, st, c);
  free(c), free(y), free(idx), free(used);
  return cs_out_commit2(&oc, &om, err);
}

/* ---- morris ------------------------------------------------------------------------- */

csStatus cs_tables_morris(const csStudy *st, const char *dir, csError *err) {
  int k = st->naxes, r = st->samples, np = st->npoints;
  csCaseVals *c = read_all(st, dir);
  double *y = malloc(sizeof(double) * (size_t)np);
  csMorrisEffect *eff = malloc(sizeof *eff * (size_t)k * CS_METRIC_COUNT);
  if (!c || !y || !eff) {
    free(c), free(y), free(eff);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  csStatus s = CS_OK;
  for (int i = 0; i < CS_METRIC_COUNT && s == CS_OK; i++) {
    for (int p = 0; p < np; p++) {
      const csCaseVals *a = &c[p * st->nvariants];
      y[p] = a->have && a->ok ? a->v[i] : NAN;
    }
    s = cs_morris_effects(r, k, st->unit, y, eff + (size_t)i * k, err);
  }
  csOut oc, om;
  if (s == CS_OK) s = cs_out_open2(&oc, &om, dir, "morris.csv", "morris.md", err);
  if (s != CS_OK) {
    free(c), free(y), free(eff);
    return s;
  }
  FILE *f = oc.f, *md = om.f;
  fprintf(f, "metric,unit,parameter,mu,mu_star,sigma,se_mu_star,effects\n");
  for (int i = 0; i < CS_METRIC_COUNT; i++)
    for (int a = 0; a < k; a++) {
      const csMorrisEffect *e = &eff[(size_t)i * k + a];
      if (!e->count) continue;
      fprintf(f, "%s,%s,%s", cs_metric_info(i)->name, cs_metric_info(i)->unit, st->axis[a].param->name);
      csv_num(f, e->mu), csv_num(f, e->mu_star), csv_num(f, e->sigma), csv_num(f, e->se_mu_star);
      fprintf(f, ",%d\n", e->count);
    }
  fprintf(md, "# %s: Morris screening\n\n", st->name);
  if (st->description[0]) fprintf(md, "%s\n\n", st->description);
  fprintf(md, "%d trajectories of %d steps on a grid of %d levels per parameter (%d points%s). An elementary "
              "effect is the metric's change when one parameter steps by Δ = %d/%d of its range (its "
              "distribution's quantiles), divided by Δ: the metric's unit per whole range. μ*: the mean of "
              "|effect| (how much the parameter matters), σ: their standard deviation (large against μ*: "
              "interactions or a curved response), μ: the mean with signs. morris.csv has every metric.\n",
          r, k, st->levels, np, st->compare_friction ? ", each with and without friction (the effects: with friction)" : "",
          st->levels, 2 * (st->levels - 1));
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    if (!(in->kind & CS_MK_HEAD)) continue;
    fprintf(md, "\n## %s [%s]\n\n| parameter | μ* | ± se | σ | μ | effects |\n|---|---:|---:|---:|---:|---:|\n", in->name,
            cs_md_unit(in->unit));
    for (int a = 0; a < k; a++) {
      const csMorrisEffect *e = &eff[(size_t)i * k + a];
      fprintf(md, "| %s | ", st->axis[a].param->name);
      cs_md_value(md, in->unit, e->mu_star, 0), fprintf(md, " | ");
      cs_md_value(md, in->unit, e->se_mu_star, 0), fprintf(md, " | ");
      cs_md_value(md, in->unit, e->sigma, 0), fprintf(md, " | ");
      cs_md_value(md, in->unit, e->mu, 1);
      fprintf(md, " | %d |\n", e->count);
    }
  }
  md_failed(md, st, c);
  free(c), free(y), free(eff);
  return cs_out_commit2(&oc, &om, err);
}
