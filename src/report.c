/* report.c - report.md from the files of a results folder. */
#include "cs_report.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_csv.h"
#include "cs_files.h"

enum { LINE_MAX = 16384 };

static FILE *open_in(const char *dir, const char *name) {
  char p[700];
  snprintf(p, sizeof p, "%s/%s", dir, name);
  return fopen(p, "r");
}

/* a CSV field list -> markdown table row; quotes dropped, '|' escaped */
static void md_row(FILE *out, char *line, const int *keep, int nkeep) {
  char *field[256];
  int n = cs_csv_split(line, field, 256);
  fputc('|', out);
  for (int k = 0; k < nkeep; k++) {
    const char *v = keep[k] < n ? field[keep[k]] : "";
    fputc(' ', out);
    for (; *v; v++) {
      if (*v == '|') fputc('\\', out);
      fputc(*v, out);
    }
    fprintf(out, " |");
  }
  fputc('\n', out);
}

/* include a markdown file, its headings one level down */
static void include_md(FILE *out, const char *dir, const char *name) {
  FILE *f = open_in(dir, name);
  if (!f) return;
  char line[LINE_MAX];
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#') fputc('#', out);
    fputs(line, out);
  }
  fclose(f);
  fputc('\n', out);
}

/* the summary's columns worth a glance, by name */
static int pick_columns(char *header, int *keep, int max) {
  static const char *const want[] = {"case", "friction", "status", "reason", "max_sway",
                                     "residual_sway", "tdr2_peak", "tdr3_peak", "tdr4_peak",
                                     "tdr5_peak", "fsz_min", "fsz_min_support"};
  char *names[256];
  int n = 0;
  for (char *t = strtok(header, ",\n"); t && n < 256; t = strtok(NULL, ",\n")) names[n++] = t;
  int nk = 0, status = -1;
  for (int i = 0; i < n; i++)
    if (strcmp(names[i], "status") == 0) status = i;
  for (int i = 0; i < n && nk < max; i++) {
    int take = i > 1 && i < status && strcmp(names[i], "friction") != 0; /* swept parameters */
    for (size_t w = 0; w < sizeof want / sizeof *want; w++) take |= strcmp(names[i], want[w]) == 0;
    if (take) keep[nk++] = i;
  }
  return nk;
}

static const char *caption(const char *png) {
  static const struct { const char *part, *text; } C[] = {
      {"fig3_trajectory", "Load trajectory in the x-y plane (the paper's Fig. 3)"},
      {"fig4_drives", "Drive torques of joints 2-4 and drive force of joint 5 (the paper's Fig. 4)"},
      {"sway", "Rope angle from the vertical"},
      {"friction", "Friction torques and force"},
      {"supports", "Vertical support forces: below zero a support would lift off"},
      {"sweep_", "Metric against the swept parameters"},
      {"convergence", "Objective of every evaluation and the best so far"},
      {"before_after", "Driving functions, sway and slew torque at the start and at the optimum"},
      {"fit_estimates", "Fitted parameters with one standard error"},
      {"fit_", "Measured and fitted channel with its residual"},
      {"rig_presliding", "LuGre presliding hysteresis"},
      {"rig_lag", "LuGre frictional lag at three frequencies"},
      {"rig_stickslip", "LuGre stick-slip"},
      {"rig_breakaway", "LuGre break-away force against the force rate"},
      {"rig_steady", "LuGre steady state against the Stribeck curve"},
  };
  for (size_t i = 0; i < sizeof C / sizeof *C; i++)
    if (strstr(png, C[i].part)) return C[i].text;
  return "Figure";
}

static int cmp_str(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* what was run: the manifest as a table */
static void section_manifest(FILE *out, const char *dir, char *line, int size) {
  FILE *f = open_in(dir, "manifest.ini");
  if (!f) return;
  fprintf(out, "## What was run\n\n| | |\n|---|---|\n");
  while (fgets(line, size, f)) {
    char *eq = strstr(line, " = ");
    if (!eq) continue;
    *eq = '\0';
    line[strcspn(line, "\n")] = '\0';
    eq[3 + strcspn(eq + 3, "\n")] = '\0';
    fprintf(out, "| %s | %s |\n", line, eq + 3);
  }
  fclose(f);
  fputc('\n', out);
}

/* simulate: the metrics */
static void section_metrics(FILE *out, const char *dir, char *line, int size) {
  FILE *f = open_in(dir, "metrics.csv");
  if (!f) return;
  fprintf(out, "## Metrics\n\n| metric | value | unit | description |\n|---|---:|---|---|\n");
  int keep[4] = {0, 1, 2, 3};
  if (fgets(line, size, f))
    while (fgets(line, size, f)) md_row(out, line, keep, 4);
  fclose(f);
  fputc('\n', out);
}

/* the failed cases of summary.csv with their reasons */
static void failed_cases(FILE *out, FILE *f, const char *header, char *line, int size) {
  fprintf(out, "Failed cases (status `failed`, with the reason):\n\n");
  rewind(f);
  if (!fgets(line, size, f)) return;
  char copy[LINE_MAX];
  snprintf(copy, sizeof copy, "%s", header);
  int n = 0, kr[2] = {0, 0};
  for (char *t = strtok(copy, ",\n"); t; t = strtok(NULL, ",\n"), n++) {
    if (strcmp(t, "case") == 0) kr[0] = n;
    if (strcmp(t, "reason") == 0) kr[1] = n;
  }
  fprintf(out, "| case | reason |\n|---|---|\n");
  while (fgets(line, size, f))
    if (strstr(line, ",failed,")) md_row(out, line, kr, 2);
  fputc('\n', out);
}

/* a study: counts, failures, the summary at a glance */
static void section_cases(FILE *out, const char *dir, char *line, int size) {
  FILE *f = open_in(dir, "summary.csv");
  if (!f) return;
  int keep[64], nk = 0, rows = 0, failed = 0;
  static _Thread_local char header[LINE_MAX];
  if (fgets(header, sizeof header, f)) {
    char copy[LINE_MAX];
    memcpy(copy, header, sizeof copy);
    nk = pick_columns(copy, keep, 64);
    while (fgets(line, size, f)) {
      rows++;
      failed += strstr(line, ",failed,") != NULL;
    }
  }
  fprintf(out, "## Cases\n\n%d cases in summary.csv, %d ok, %d failed.\n\n", rows, rows - failed, failed);
  if (failed) failed_cases(out, f, header, line, size);
  rewind(f);
  if (fgets(line, size, f) && nk > 0) {
    fprintf(out, "Summary (the first 40 rows; all columns in summary.csv; angles in rad, torques in N m, forces in N):\n\n");
    md_row(out, line, keep, nk);
    fputc('|', out);
    for (int k = 0; k < nk; k++) fprintf(out, "---|");
    fputc('\n', out);
    for (int r = 0; r < 40 && fgets(line, size, f); r++) md_row(out, line, keep, nk);
    fputc('\n', out);
  }
  fclose(f);
}

/* friction rig: the break-away table */
static void section_rig(FILE *out, const char *dir, char *line, int size) {
  FILE *f = open_in(dir, "breakaway.csv");
  if (!f) return;
  fprintf(out, "## LuGre rig\n\nFiles: steady.csv, presliding.csv, lag.csv, stickslip.csv, breakaway.csv.\n\n"
               "| force rate [N/s] | break-away force [N] |\n|---:|---:|\n");
  int keep[2] = {0, 1};
  if (fgets(line, size, f))
    while (fgets(line, size, f)) md_row(out, line, keep, 2);
  fclose(f);
  fputc('\n', out);
}

/* the figures found in plots/ */
static void section_figures(FILE *out, const char *dir) {
  char plots[700];
  snprintf(plots, sizeof plots, "%s/plots", dir);
  DIR *d = opendir(plots);
  char *png[256];
  int np = 0;
  if (d) {
    struct dirent *e;
    while ((e = readdir(d)) && np < 256) {
      size_t n = strlen(e->d_name);
      if (n > 4 && strcmp(e->d_name + n - 4, ".png") == 0 && (png[np] = strdup(e->d_name))) np++;
    }
    closedir(d);
  }
  qsort(png, (size_t)np, sizeof *png, cmp_str);
  fprintf(out, "## Figures\n\n");
  if (np == 0) fprintf(out, "None yet: `make plots RESULTS=%s` makes them and rewrites this report.\n", dir);
  for (int i = 0; i < np; i++) {
    fprintf(out, "### %s\n\n![%s](plots/%s)\n\n", caption(png[i]), png[i], png[i]);
    free(png[i]);
  }
}

csStatus cs_report_write(const char *dir, csError *err) {
  char path[1100];
  static _Thread_local char line[LINE_MAX];
  snprintf(path, sizeof path, "%s/report.md", dir);
  csOut o;
  csStatus s = cs_out_open(&o, path, err);
  if (s != CS_OK) return s;
  FILE *out = o.f;
  const char *base = strrchr(dir, '/');
  base = base && base[1] ? base + 1 : dir;
  fprintf(out, "# cranesim report: %s\n\n", base);
  section_manifest(out, dir, line, LINE_MAX);
  section_metrics(out, dir, line, LINE_MAX);
  section_cases(out, dir, line, LINE_MAX);
  include_md(out, dir, "fit.md");
  include_md(out, dir, "compare.md");
  include_md(out, dir, "sensitivity.md");
  section_rig(out, dir, line, LINE_MAX);
  section_figures(out, dir);
  return cs_out_commit(&o, err);
}
