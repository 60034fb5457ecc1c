/* tables.c - the tables of a sweep, built from its stored case files:
 * summary.csv, compare.csv and .md (with and without friction),
 * sensitivity.csv and .md (sampled sweeps).  They come out the same
 * however and wherever the cases were computed. */
#include "batch_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_csv.h"
#include "cs_files.h"
#include "cs_math.h"
#include "cs_metrics.h"
#include "cs_results.h"
#include "cs_stats.h"

/* ---- the row of one case ------------------------------------------------ */

void cs_case_path(const char *dir, int k, const char *suffix, char *buf, size_t n) {
  snprintf(buf, n, "%s/cases/%06d%s", dir, k, suffix);
}

void cs_case_header(FILE *f, const csStudy *st) {
  fprintf(f, "case,point");
  if (st->compare_friction) fprintf(f, ",friction");
  for (int a = 0; a < st->naxes; a++) fprintf(f, ",%s", st->axis[a].param->name);
  fprintf(f, ",status,reason");
  for (int i = 0; i < CS_METRIC_COUNT; i++) fprintf(f, ",%s", cs_metric_info(i)->name);
  fputc('\n', f);
}

void cs_case_row(FILE *f, const csStudy *st, int k, const csModel *m, const csMetrics *mt,
                 const csError *run) {
  fprintf(f, "%d,%d", k, k / st->nvariants);
  if (st->compare_friction) fprintf(f, ",%s", m->friction ? "on" : "off");
  for (int a = 0; a < st->naxes; a++) {
    char v[64];
    cs_param_format(m, st->axis[a].param, v, sizeof v);
    fprintf(f, ",%s", v);
  }
  if (run->code == CS_OK) {
    fprintf(f, ",ok,");
  } else {
    char msg[700];
    cs_error_format(run, msg, sizeof msg);
    fprintf(f, ",failed,");
    cs_csv_text(f, msg);
  }
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    double v = cs_metric_value(mt, i);
    if (isfinite(v)) fprintf(f, ",%.10g", v);
    else fprintf(f, ",");
  }
  fputc('\n', f);
}

/* ---- reading case files back --------------------------------------------- */

/* the data row of case k (without newline), or 0 when it is not stored */
static int read_case_row(const char *dir, int k, char *row, int size) {
  char path[1100];
  cs_case_path(dir, k, ".csv", path, sizeof path);
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  char *head = malloc((size_t)size);
  int ok = head && fgets(head, size, f) && fgets(row, size, f);
  free(head);
  fclose(f);
  if (ok) row[strcspn(row, "\n")] = '\0';
  return ok;
}

/* ---- tables ------------------------------------------------------------- */


static csStatus write_summary(const csStudy *st, const char *dir, int *done,
                              int *failed, csError *err) {
  csOut out;
  csStatus s = cs_out_open_in(&out, dir, "summary.csv", err);
  if (s != CS_OK) return s;
  FILE *f = out.f;
  cs_case_header(f, st);
  char *row = malloc(ROW_MAX), *copy = malloc(ROW_MAX);
  *done = *failed = 0;
  int status_col = 2 + st->compare_friction + st->naxes;
  for (int k = 0; row && copy && k < cs_study_cases(st); k++) {
    if (!read_case_row(dir, k, row, ROW_MAX)) continue;
    fprintf(f, "%s\n", row);
    memcpy(copy, row, ROW_MAX);
    char *fld[FIELDS_MAX];
    int n = cs_csv_split(copy, fld, FIELDS_MAX);
    (*done)++;
    if (n > status_col && strcmp(fld[status_col], "ok") != 0) (*failed)++;
  }
  int nomem = !row || !copy;
  free(row);
  free(copy);
  if (nomem) {
    cs_out_abort(&out);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  return cs_out_commit(&out, err);
}

void cs_md_escape(FILE *f, const char *s) {
  for (; *s; s++) {
    if (*s == '|') fputc('\\', f);
    fputc(*s, f);
  }
}

/* ---- compare = friction: every case read back ---------------------------------- */

/* the metric values of case k (NaN: empty cell) */
void cs_case_read(const char *dir, const csStudy *st, int k, char *row, csCaseVals *c) {
  int base = 2 + st->compare_friction + st->naxes; /* status column */
  char *fld[FIELDS_MAX];
  memset(c, 0, sizeof *c);
  for (int i = 0; i <= CS_METRIC_COUNT; i++) c->v[i] = NAN;
  if (!read_case_row(dir, k, row, ROW_MAX)) return;
  int n = cs_csv_split(row, fld, FIELDS_MAX);
  if (n < base + 2 + CS_METRIC_COUNT) return;
  c->have = 1;
  c->ok = strcmp(fld[base], "ok") == 0;
  snprintf(c->reason, sizeof c->reason, "%s", fld[base + 1]);
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    char *e;
    double v = strtod(fld[base + 2 + i], &e);
    if (e != fld[base + 2 + i]) c->v[i] = v;
  }
}

/* a value for a person: angles in degrees, four significant digits */
void cs_md_value(FILE *md, const char *unit, double v, int sign) {
  if (!isfinite(v)) {
    fprintf(md, "–");
    return;
  }
  if (strcmp(unit, "rad") == 0) v *= 180.0 / CS_PI;
  fprintf(md, sign ? "%+.4g" : "%.4g", v);
}

const char *cs_md_unit(const char *unit) { return strcmp(unit, "rad") == 0 ? "deg" : unit; }

/* "load.mass = 500 kg, rope.length = 2 m" of point p */
void cs_md_point(FILE *md, const csStudy *st, int p) {
  for (int a = 0; a < st->naxes; a++) {
    char v[96];
    cs_param_text(st->axis[a].param, st->point[p * st->naxes + a], v, (int)sizeof v);
    fprintf(md, "%s%s = %s", a ? ", " : "", st->axis[a].param->name, v);
  }
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  if (n == 0) return NAN;
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* the friction-effect table: one row per headline metric over the points
 * `use` marks (c: 2 cases per point, with friction first) */
static void effect_table(FILE *md, const csStudy *st, const csCaseVals *c, const int *use, double *work) {
  fprintf(md, "| metric | unit | with friction | without friction | median change | median relative "
              "| largest change | largest relative | where the change is largest (relative, if it has one) |\n"
              "|---|---|---|---|---:|---:|---:|---:|---|\n");
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    if (!(in->kind & CS_MK_HEAD)) continue;
    int rel = (in->kind & ~CS_MK_HEAD) == CS_MK_REL, n = 0, nr = 0, worst = -1, worst_abs = -1;
    /* a settling time means something only where the load settled */
    int need_settled = i == CS_METRIC_settling_time;
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY}, big = -1, dbig = 0, rbig = 0;
    double *d = work, *r = work + st->npoints;
    for (int p = 0; p < st->npoints; p++) {
      if (!use[p]) continue;
      double a = c[2 * p].v[i], b = c[2 * p + 1].v[i];
      if (!isfinite(a) || !isfinite(b)) continue;
      if (need_settled && (c[2 * p].v[CS_METRIC_settled] != 1 || c[2 * p + 1].v[CS_METRIC_settled] != 1)) continue;
      lo[0] = fmin(lo[0], a), hi[0] = fmax(hi[0], a);
      lo[1] = fmin(lo[1], b), hi[1] = fmax(hi[1], b);
      double dd = a - b, rr = b != 0 ? dd / fabs(b) : NAN;
      d[n++] = dd;
      if (isfinite(rr)) r[nr++] = rr;
      double size = rel ? fabs(rr) : fabs(dd);
      if (isfinite(size) && size > big) big = size, worst = p;
      if (worst_abs < 0 || fabs(dd) > fabs(dbig)) dbig = dd, worst_abs = p;
      if (isfinite(rr) && fabs(rr) > fabs(rbig)) rbig = rr;
    }
    fprintf(md, "| %s | %s | ", in->name, cs_md_unit(in->unit));
    if (n == 0) {
      fprintf(md, "– | – | – | – | – | – | %s |\n", need_settled ? "no point settled with and without friction"
                                                                  : "no point with both cases");
      continue;
    }
    for (int v = 0; v < 2; v++) {
      cs_md_value(md, in->unit, lo[v], 0);
      fprintf(md, " … ");
      cs_md_value(md, in->unit, hi[v], 0);
      fprintf(md, " | ");
    }
    cs_md_value(md, in->unit, median(d, n), 1);
    fprintf(md, " | ");
    if (rel && nr) fprintf(md, "%+.1f %%", 100 * median(r, nr));
    else fprintf(md, "–");
    fprintf(md, " | ");
    cs_md_value(md, in->unit, dbig, 1);
    fprintf(md, " | ");
    if (rel && nr) fprintf(md, "%+.1f %%", 100 * rbig);
    else fprintf(md, "–");
    /* no relative change anywhere (every case without friction at 0): where the change is */
    if (worst < 0) worst = worst_abs;
    fprintf(md, " | point %d: ", worst);
    cs_md_point(md, st, worst);
    fprintf(md, " |\n");
  }
}

/* the validity marks of a case as words */
static void md_marks(FILE *md, const csCaseVals *c) {
  if (!c->have) { fprintf(md, "not run"); return; }
  if (!c->ok) { fprintf(md, "failed"); return; }
  int n = 0;
  if (c->v[CS_METRIC_lifted_off] == 1) fprintf(md, "%slifts off", n++ ? ", " : "");
  if (c->v[CS_METRIC_beyond_model] == 1) fprintf(md, "%sbeyond the model", n++ ? ", " : "");
  if (c->v[CS_METRIC_settled] == 0) fprintf(md, "%sunsettled", n++ ? ", " : "");
  if (!n) fprintf(md, "–");
}

/* compare.csv: every point and metric (SI units), with friction and without */
static void compare_csv(FILE *f, const csStudy *st, const csCaseVals *c, int np) {
  fprintf(f, "point");
  for (int a = 0; a < st->naxes; a++) fprintf(f, ",%s", st->axis[a].param->name);
  fprintf(f, ",metric,unit,with_friction,without_friction,abs_diff,rel_diff,diff_kind\n");
  for (int p = 0; p < np; p++) {
    const csCaseVals *a = &c[2 * p], *b = &c[2 * p + 1];
    if (!a->have || !b->have) continue;
    for (int i = 0; i <= CS_METRIC_COUNT; i++) {
      const char *name = i < CS_METRIC_COUNT ? cs_metric_info(i)->name : "load_end_distance";
      const char *unit = i < CS_METRIC_COUNT ? cs_metric_info(i)->unit : "m";
      int kind = i < CS_METRIC_COUNT ? cs_metric_info(i)->kind & ~CS_MK_HEAD : CS_MK_ABS;
      double va = a->v[i], vb = b->v[i];
      int ha = a->ok && isfinite(va), hb = b->ok && isfinite(vb);
      if (i == CS_METRIC_COUNT) { /* the distance between the two final load positions */
        double s2 = 0; /* an empty cell counts as 0, as it always did */
        for (int r = 0; r < 3; r++) {
          double xa = a->v[CS_METRIC_xl_end + r], xb = b->v[CS_METRIC_xl_end + r];
          double dd = (isfinite(xa) ? xa : 0) - (isfinite(xb) ? xb : 0);
          s2 += dd * dd;
        }
        va = sqrt(s2), vb = 0;
        ha = a->ok, hb = 0;
      }
      fprintf(f, "%d", p);
      for (int k = 0; k < st->naxes; k++) {
        char v[64];
        cs_param_text_si(st->axis[k].param, st->point[p * st->naxes + k], v, (int)sizeof v);
        fprintf(f, ",%s", v);
      }
      fprintf(f, ",%s,%s,", name, unit);
      if (ha) fprintf(f, "%.10g", va);
      fprintf(f, ",");
      if (hb) fprintf(f, "%.10g", vb);
      fprintf(f, ",");
      if (ha && hb) {
        fprintf(f, "%.10g,", va - vb);
        if (vb != 0.0) fprintf(f, "%.10g", (va - vb) / fabs(vb));
      } else {
        fprintf(f, ",");
      }
      fprintf(f, ",%s\n", kind == CS_MK_REL ? "rel" : kind == CS_MK_MARK ? "mark" : "abs");
    }
  }
}

/* compare.md's validity: the marks with and without friction, the points
 * beyond the model, the failed cases */
static void compare_validity(FILE *md, const csStudy *st, const csCaseVals *c, int np, int marked, int failed) {
  fprintf(md, "\n## Validity\n\nlifts off: a support force went below 0 (linear supports pull; a "
              "real wheel would leave the ground). beyond the model: the support forces' centre of "
              "pressure left the support polygon (the load moment exceeds the restoring moment: the "
              "crane would tip, which linear supports cannot show) or the sway passed "
              "metrics.sway_limit. unsettled: the sway was above metrics.settle_threshold at the end.\n\n");
  fprintf(md, "| mark | with friction | without friction |\n|---|---:|---:|\n");
  static const struct { int metric; double bad; const char *text; } MARK[] = {
      {CS_METRIC_lifted_off, 1, "lifts off"}, {CS_METRIC_beyond_model, 1, "beyond the model"},
      {CS_METRIC_settled, 0, "unsettled"}};
  for (size_t m = 0; m < sizeof MARK / sizeof *MARK; m++) {
    int n[2] = {0, 0}, of[2] = {0, 0};
    for (int p = 0; p < np; p++)
      for (int v = 0; v < 2; v++)
        if (c[2 * p + v].ok) of[v]++, n[v] += c[2 * p + v].v[MARK[m].metric] == MARK[m].bad;
    fprintf(md, "| %s | %d of %d | %d of %d |\n", MARK[m].text, n[0], of[0], n[1], of[1]);
  }
  if (marked) {
    fprintf(md, "\nThe points beyond the model (summary.csv marks every case):\n\n"
                "| point | parameters | with friction | without friction |\n|---:|---|---|---|\n");
    for (int p = 0; p < np; p++) {
      int any = 0;
      for (int v = 0; v < 2; v++) any |= c[2 * p + v].ok && c[2 * p + v].v[CS_METRIC_beyond_model] == 1;
      if (!any) continue;
      fprintf(md, "| %d | ", p);
      cs_md_point(md, st, p);
      fprintf(md, " | ");
      md_marks(md, &c[2 * p]);
      fprintf(md, " | ");
      md_marks(md, &c[2 * p + 1]);
      fprintf(md, " |\n");
    }
  }
  if (failed) {
    fprintf(md, "\n## Failed cases\n\n| case | point | friction | parameters | reason |\n|---:|---:|---|---|---|\n");
    for (int k = 0; k < 2 * np; k++) {
      if (!c[k].have || c[k].ok) continue;
      fprintf(md, "| %d | %d | %s | ", k, k / 2, k % 2 ? "off" : "on");
      cs_md_point(md, st, k / 2);
      fprintf(md, " | ");
      cs_md_escape(md, c[k].reason);
      fprintf(md, " |\n");
    }
  }
}

static csStatus write_compare(const csStudy *st, const char *dir, csError *err) {
  csOut oc, om;
  int np = st->npoints;
  char *r0 = malloc(ROW_MAX);
  csCaseVals *c = malloc(sizeof *c * 2 * (size_t)(np > 0 ? np : 1));
  int *use = malloc(sizeof *use * (size_t)(np > 0 ? np : 1));
  double *work = malloc(sizeof *work * 2 * (size_t)(np > 0 ? np : 1));
  if (!r0 || !c || !use || !work) {
    free(r0), free(c), free(use), free(work);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  for (int k = 0; k < 2 * np; k++) cs_case_read(dir, st, k, r0, &c[k]);
  free(r0);
  csStatus s = cs_out_open2(&oc, &om, dir, "compare.csv", "compare.md", err);
  if (s != CS_OK) {
    free(c), free(use), free(work);
    return s;
  }
  FILE *f = oc.f, *md = om.f;
  compare_csv(f, st, c, np);
  int both = 0, inside = 0, marked = 0, failed = 0;
  for (int p = 0; p < np; p++) {
    const csCaseVals *a = &c[2 * p], *b = &c[2 * p + 1];
    int ok = a->have && b->have && a->ok && b->ok;
    both += ok;
    use[p] = ok && a->v[CS_METRIC_beyond_model] != 1 && b->v[CS_METRIC_beyond_model] != 1;
    inside += use[p];
    failed += (a->have && !a->ok) + (b->have && !b->ok);
    for (int v = 0; v < 2; v++) marked |= c[2 * p + v].ok && c[2 * p + v].v[CS_METRIC_beyond_model] == 1;
  }
  /* compare.md: the answer at a glance */
  fprintf(md, "# %s: with and without friction\n\n", st->name);
  if (st->description[0]) fprintf(md, "%s\n\n", st->description);
  fprintf(md, "%d points, each with and without friction; both cases succeeded at %d. compare.csv holds "
              "every point and metric (SI units).\n\n## Friction effect\n\n", np, both);
  if (inside == 0 && both > 0) {
    for (int p = 0; p < np; p++) use[p] = c[2 * p].ok && c[2 * p + 1].ok;
    fprintf(md, "Over all %d points where both cases succeeded (every one is beyond the model). ", both);
  } else {
    fprintf(md, "Over the %d points where both cases succeeded within the model", inside);
    if (both > inside) fprintf(md, " (%d beyond the model are left out: see Validity)", both - inside);
    fprintf(md, ". ");
  }
  fprintf(md, "Ranges are min … max over the points; change = with − without friction, relative "
              "change = change / |without|, for metrics whose relative change means something (the "
              "others, signed margins and times, get the change alone); angles in degrees.\n\n");
  effect_table(md, st, c, use, work);
  if (st->mode == CS_SWEEP_LHS || st->mode == CS_SWEEP_RANDOM)
    fprintf(md, "\nOver drawn points the ranges above are the draws' extremes: stats.md gives each effect's median "
                "with the interval holding 95 %% of the draws.\n");
  compare_validity(md, st, c, np, marked, failed);
  int stored = 0;
  for (int k = 0; k < 2 * np; k++) stored += c[k].have;
  if (stored < 2 * np) fprintf(md, "\n%d of %d cases are not run yet.\n", 2 * np - stored, 2 * np);
  free(c), free(use), free(work);
  return cs_out_commit2(&oc, &om, err);
}

/* ---- sensitivity (sampled sweeps) ---------------------------------------------- */

static csStatus write_sensitivity(const csStudy *st, const char *dir, csError *err) {
  int np = st->npoints, na = st->naxes, base = 2 + st->compare_friction + na;
  double *x = malloc(sizeof(double) * (size_t)np * (size_t)na);
  double *y = malloc(sizeof(double) * (size_t)np * CS_METRIC_COUNT);
  char *row = malloc(ROW_MAX);
  int n = 0;
  csStatus s = CS_OK;
  if (!x || !y || !row) s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  /* the points whose (friction-on) case succeeded */
  for (int p = 0; s == CS_OK && p < np; p++) {
    char *fld[FIELDS_MAX];
    if (!read_case_row(dir, p * st->nvariants, row, ROW_MAX)) continue;
    int nf = cs_csv_split(row, fld, FIELDS_MAX);
    if (nf < base + 2 + CS_METRIC_COUNT || strcmp(fld[base], "ok") != 0) continue;
    for (int a = 0; a < na; a++) x[a * np + n] = st->point[p * na + a];
    for (int i = 0; i < CS_METRIC_COUNT; i++) {
      char *e;
      double v = strtod(fld[base + 2 + i], &e);
      y[i * np + n] = e != fld[base + 2 + i] ? v : NAN;
    }
    n++;
  }
  csOut oc, om;
  if (s == CS_OK) s = cs_out_open2(&oc, &om, dir, "sensitivity.csv", "sensitivity.md", err);
  if (s == CS_OK) {
    FILE *f = oc.f, *md = om.f;
    fprintf(f, "metric,parameter,spearman,cases\n");
    fprintf(md, "# %s: sensitivity\n\nSpearman rank correlation of each metric with each "
                "sampled parameter over the %d successful cases%s (+1: the metric rises "
                "with the parameter, 0: no monotone influence; |rho| below about %.2f is "
                "within sampling noise).\n\n| metric |", st->name, n,
            st->compare_friction ? " with friction" : "", n > 3 ? 2.0 / sqrt(n - 1.0) : 1.0);
    for (int a = 0; a < na; a++) fprintf(md, " %s |", st->axis[a].param->name);
    fprintf(md, "\n|---|");
    for (int a = 0; a < na; a++) fprintf(md, "---:|");
    fprintf(md, "\n");
    for (int i = 0; i < CS_METRIC_COUNT; i++) {
      const char *name = cs_metric_info(i)->name;
      int finite = 1;
      for (int k = 0; k < n; k++) finite &= isfinite(y[i * np + k]) != 0;
      if (!finite || n < 3) continue;
      fprintf(md, "| %s |", name);
      for (int a = 0; a < na; a++) {
        double r = cs_spearman(&x[a * np], &y[i * np], n);
        if (isfinite(r)) {
          fprintf(f, "%s,%s,%.6f,%d\n", name, st->axis[a].param->name, r, n);
          fprintf(md, " %+.2f |", r);
        } else {
          fprintf(f, "%s,%s,,%d\n", name, st->axis[a].param->name, n);
          fprintf(md, " – |");
        }
      }
      fprintf(md, "\n");
    }
    s = cs_out_commit2(&oc, &om, err);
  }
  free(x);
  free(y);
  free(row);
  return s;
}


/* the tables beside summary.csv that a sweep of st writes: the one rule for
 * cs_tables_write and for what the command line announces */
enum { T_COMPARE = 1, T_SENSITIVITY = 2, T_STATS = 4, T_SOBOL = 8, T_MORRIS = 16 };
static int tables_of(const csStudy *st) {
  int sampled = st->mode == CS_SWEEP_LHS || st->mode == CS_SWEEP_RANDOM;
  return (st->compare_friction ? T_COMPARE : 0) | (sampled && st->npoints >= 3 ? T_SENSITIVITY : 0) |
         (sampled ? T_STATS : 0) | (st->mode == CS_SWEEP_SOBOL ? T_SOBOL : 0) |
         (st->mode == CS_SWEEP_MORRIS ? T_MORRIS : 0);
}

const char *cs_sweep_tables(const csStudy *st, char *buf, size_t n) {
  static const struct { int bit; const char *names; } T[] = {
      {T_COMPARE, "compare.csv, compare.md"}, {T_SENSITIVITY, "sensitivity.csv, sensitivity.md"},
      {T_STATS, "stats.csv, stats.md"},       {T_SOBOL, "sobol.csv, sobol.md"},
      {T_MORRIS, "morris.csv, morris.md"}};
  int t = tables_of(st);
  snprintf(buf, n, "summary.csv");
  for (size_t k = 0; k < sizeof T / sizeof *T; k++)
    if (t & T[k].bit) snprintf(buf + strlen(buf), n - strlen(buf), ", %s", T[k].names);
  return buf;
}

csStatus cs_tables_write(const csStudy *st, const char *dir, int *done, int *failed, csError *err) {
  int t = tables_of(st);
  csStatus s = write_summary(st, dir, done, failed, err);
  if (s == CS_OK && (t & T_COMPARE)) s = write_compare(st, dir, err);
  if (s == CS_OK && (t & T_SENSITIVITY)) s = write_sensitivity(st, dir, err);
  if (s == CS_OK && (t & T_STATS)) s = cs_tables_stats(st, dir, err);
  if (s == CS_OK && (t & T_SOBOL)) s = cs_tables_sobol(st, dir, err);
  if (s == CS_OK && (t & T_MORRIS)) s = cs_tables_morris(st, dir, err);
  return s;
}
