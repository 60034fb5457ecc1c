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

enum { ROW_MAX = 16384, FIELDS_MAX = 128 };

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

static void md_escape(FILE *f, const char *s) {
  for (; *s; s++) {
    if (*s == '|') fputc('\\', f);
    fputc(*s, f);
  }
}

/* the rows of point p: every metric with friction (f0) and without (f1),
 * and the distance of the two final load positions */
static void compare_point(const csStudy *st, int p, char **f0, char **f1, int ok0, int ok1, FILE *f, FILE *md) {
  int base = 3 + st->naxes; /* case, point, friction, axes..., status, reason */
  for (int i = 0; i <= CS_METRIC_COUNT; i++) {
    const char *name, *unit;
    double a, b;
    int ha, hb;
    char *e;
    if (i < CS_METRIC_COUNT) {
      name = cs_metric_info(i)->name;
      unit = cs_metric_info(i)->unit;
      a = strtod(f0[base + 2 + i], &e);
      ha = e != f0[base + 2 + i];
      b = strtod(f1[base + 2 + i], &e);
      hb = e != f1[base + 2 + i];
    } else { /* the distance between the two final load positions */
      name = "load_end_distance";
      unit = "m";
      int ix = base + 2 + CS_METRIC_xl_end;
      double s2 = 0;
      ha = hb = 1;
      for (int r = 0; r < 3; r++) {
        double d = strtod(f0[ix + r], NULL) - strtod(f1[ix + r], NULL);
        s2 += d * d;
      }
      a = sqrt(s2);
      b = 0.0;
    }
    if (!ok0) ha = 0;
    if (!ok1) hb = 0;
    fprintf(f, "%d", p);
    for (int k = 0; k < st->naxes; k++) fprintf(f, ",%s", f0[3 + k]);
    fprintf(f, ",%s,%s,", name, unit);
    fprintf(md, "| %s | %s |", name, unit);
    cs_write_pair_cells(f, md, ha, a, i < CS_METRIC_COUNT && hb, b, 1);
  }
}

/* the section of point p in both files (r0, r1: row buffers) */
static void compare_section(const csStudy *st, const char *dir, int p, char *r0, char *r1, FILE *f, FILE *md) {
  int base = 3 + st->naxes;
  char *f0[FIELDS_MAX], *f1[FIELDS_MAX];
  int have0 = read_case_row(dir, 2 * p, r0, ROW_MAX), have1 = read_case_row(dir, 2 * p + 1, r1, ROW_MAX);
  int n0 = have0 ? cs_csv_split(r0, f0, FIELDS_MAX) : 0, n1 = have1 ? cs_csv_split(r1, f1, FIELDS_MAX) : 0;
  fprintf(md, "\n## point %d", p);
  for (int a = 0; a < st->naxes && have0; a++) fprintf(md, "%s %s = %s", a ? "," : ":", st->axis[a].param->name, f0[3 + a]);
  fprintf(md, "\n\n");
  if (!have0 || !have1 || n0 < base + 2 + CS_METRIC_COUNT || n1 < base + 2 + CS_METRIC_COUNT) {
    fprintf(md, "not run yet.\n");
    return;
  }
  int ok0 = strcmp(f0[base], "ok") == 0, ok1 = strcmp(f1[base], "ok") == 0;
  if (!ok0 || !ok1) {
    fprintf(md, "failed: ");
    md_escape(md, !ok0 ? f0[base + 1] : f1[base + 1]);
    fprintf(md, " (friction %s)\n", !ok0 ? "on" : "off");
  }
  fprintf(md, "| metric | unit | with friction | without friction | difference | relative |\n");
  fprintf(md, "|---|---|---:|---:|---:|---:|\n");
  compare_point(st, p, f0, f1, ok0, ok1, f, md);
}

static csStatus write_compare(const csStudy *st, const char *dir, csError *err) {
  csOut oc, om;
  csStatus s = cs_out_open2(&oc, &om, dir, "compare.csv", "compare.md", err);
  if (s != CS_OK) return s;
  FILE *f = oc.f, *md = om.f;
  fprintf(f, "point");
  for (int a = 0; a < st->naxes; a++) fprintf(f, ",%s", st->axis[a].param->name);
  fprintf(f, ",metric,unit,with_friction,without_friction,abs_diff,rel_diff\n");
  fprintf(md, "# %s: with and without friction\n\n", st->name);
  if (st->description[0]) fprintf(md, "%s\n\n", st->description);
  fprintf(md, "Relative difference = (with − without) / |without|.\n");
  char *r0 = malloc(ROW_MAX), *r1 = malloc(ROW_MAX);
  for (int p = 0; r0 && r1 && p < st->npoints; p++) compare_section(st, dir, p, r0, r1, f, md);
  int nomem = !r0 || !r1;
  free(r0);
  free(r1);
  if (nomem) {
    cs_out_abort(&oc);
    cs_out_abort(&om);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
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


csStatus cs_tables_write(const csStudy *st, const char *dir, int *done, int *failed, csError *err) {
  csStatus s = write_summary(st, dir, done, failed, err);
  if (s == CS_OK && st->compare_friction) s = write_compare(st, dir, err);
  if (s == CS_OK && (st->mode == CS_SWEEP_LHS || st->mode == CS_SWEEP_RANDOM) && st->npoints >= 3)
    s = write_sensitivity(st, dir, err);
  return s;
}
