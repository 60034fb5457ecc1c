/* study.c - study files: [study], the base model, [sweep] and its
 * expansion into points (grid, zip, Latin hypercube, uniform random); the
 * model of each case; the fingerprint. */
#include "study_impl.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_rng.h"

/* ---- helpers shared by the study readers --------------------------------- */

csStatus cs_study_fail(csError *err, const csStudy *st, int line, const char *key,
                       csStatus code, const char *fmt, ...) {
  char msg[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  cs_error_set(err, code, key, "%s", msg);
  return cs_study_place(err, st, line, code);
}

csStatus cs_study_place(csError *err, const csStudy *st, int line, csStatus code) {
  if (err) {
    snprintf(err->file, sizeof err->file, "%s", st->file);
    err->line = line;
  }
  return code;
}

void cs_study_trim(char *s) {
  char *b = s;
  while (isspace((unsigned char)*b)) b++;
  memmove(s, b, strlen(b) + 1);
  for (int n = (int)strlen(s); n > 0 && isspace((unsigned char)s[n - 1]); n--) s[n - 1] = '\0';
}

csStatus cs_study_param_value(const csParamInfo *p, const char *text, double *v,
                              csError *err) {
  csModel scratch;
  cs_model_default(&scratch);
  char t[128];
  size_t n = strlen(text);
  if (n >= sizeof t) /* never cut a value short */
    return cs_error_set(err, CS_ERR_PARSE, p->name, "the value is too long (%zu characters, at most %zu)", n,
                        sizeof t - 1);
  memcpy(t, text, n + 1);
  cs_study_trim(t);
  csStatus st = cs_param_set(&scratch, p->name, t, err);
  if (st == CS_OK) *v = cs_param_get(&scratch, p);
  return st;
}

csStatus cs_study_number(const csStudy *st, const csIniEntry *e, double *v, csError *err) {
  char *end;
  *v = strtod(e->value, &end);
  while (isspace((unsigned char)*end)) end++;
  if (end == e->value || *end || !isfinite(*v)) {
    char full[200];
    cs_ini_name(e, full, sizeof full);
    return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "expected a number");
  }
  return CS_OK;
}

void cs_study_path(const csStudy *st, const char *rel, char *out, size_t n) {
  const char *slash = strrchr(st->file, '/');
  if (rel[0] == '/' || !slash) snprintf(out, n, "%s", rel);
  else snprintf(out, n, "%.*s/%s", (int)(slash - st->file), st->file, rel);
}

/* a whole number in [lo, hi] */
static int whole_number(const char *text, unsigned long long lo, unsigned long long hi,
                        unsigned long long *v) {
  char *end;
  if (!text[0] || text[0] == '-') return 0;
  *v = strtoull(text, &end, 10);
  return *end == '\0' && *v >= lo && *v <= hi;
}

/* ---- one swept parameter ----------------------------------------------------- */

/* "fn(a, b[, n])" -> fn and its arguments; returns the argument count */
static int call_args(const char *value, char *fn, int fnsize, char args[3][96]) {
  const char *open = strchr(value, '('), *close = strrchr(value, ')');
  if (!open || !close || close < open) return -1;
  snprintf(fn, (size_t)fnsize, "%.*s", (int)(open - value), value);
  cs_study_trim(fn);
  char inner[300];
  snprintf(inner, sizeof inner, "%.*s", (int)(close - open - 1), open + 1);
  int n = 0;
  char *save, *tok = strtok_r(inner, ",", &save);
  while (tok && n < 3) {
    snprintf(args[n], 96, "%s", tok);
    cs_study_trim(args[n++]);
    tok = strtok_r(NULL, ",", &save);
  }
  return tok ? 4 : n;
}

/* a value of a range or list at line of the study file */
static csStatus axis_value(const csStudy *st, const csAxis *ax, const char *text, double *v,
                           csError *err) {
  csStatus s = cs_study_param_value(ax->param, text, v, err);
  return s == CS_OK ? s : cs_study_place(err, st, ax->line, s);
}

/* NAME = linspace(a, b, n) | logspace(a, b, n) | range(a, b) | logrange(a, b) */
static csStatus parse_axis_function(const csStudy *st, const char *fn, int na, char args[3][96],
                                    csAxis *ax, csError *err) {
  const char *name = ax->param->name;
  int lin = strcmp(fn, "linspace") == 0, lgs = strcmp(fn, "logspace") == 0;
  int rng = strcmp(fn, "range") == 0, lgr = strcmp(fn, "logrange") == 0;
  if (!lin && !lgs && !rng && !lgr)
    return cs_study_fail(err, st, ax->line, name, CS_ERR_PARSE,
                         "unknown function: use linspace(a, b, n), logspace(a, b, n), "
                         "range(a, b) or logrange(a, b)");
  if (ax->param->type != CS_PARAM_REAL)
    return cs_study_fail(err, st, ax->line, name, CS_ERR_INVALID,
                         "ranges need a real parameter; list the values instead");
  if (na != ((lin || lgs) ? 3 : 2))
    return cs_study_fail(err, st, ax->line, name, CS_ERR_PARSE, "%s",
                         (lin || lgs) ? "expected 3 arguments (a, b, n)" : "expected 2 arguments (a, b)");
  double a, b;
  csStatus s;
  if ((s = axis_value(st, ax, args[0], &a, err)) != CS_OK || (s = axis_value(st, ax, args[1], &b, err)) != CS_OK)
    return s;
  if ((lgs || lgr) && !(a > 0 && b > 0))
    return cs_study_fail(err, st, ax->line, name, CS_ERR_INVALID, "a log scale needs positive bounds");
  if (rng || lgr) {
    if (!(b > a)) return cs_study_fail(err, st, ax->line, name, CS_ERR_INVALID, "empty range: need a < b");
    ax->sampled = 1;
    ax->log = lgr;
    ax->lo = a;
    ax->hi = b;
    return CS_OK;
  }
  unsigned long long n;
  if (!whole_number(args[2], 1, 100000, &n))
    return cs_study_fail(err, st, ax->line, name, CS_ERR_PARSE, "n must be a whole number from 1 to 100000");
  ax->n = (int)n;
  ax->values = malloc(sizeof(double) * (size_t)n);
  if (!ax->values) return cs_study_fail(err, st, ax->line, name, CS_ERR_NOMEM, "out of memory");
  for (int i = 0; i < ax->n; i++) {
    double f = n == 1 ? 0.0 : (double)i / (double)(n - 1);
    ax->values[i] = lgs ? a * pow(b / a, f) : a + (b - a) * f;
    if (i == ax->n - 1) ax->values[i] = b; /* exactly the end point */
  }
  return CS_OK;
}

/* NAME = v1, v2, ... */
static csStatus parse_axis_list(const csStudy *st, const char *value, csAxis *ax, csError *err) {
  char buf[256];
  snprintf(buf, sizeof buf, "%s", value);
  int count = 1;
  for (char *c = buf; *c; c++) count += *c == ',';
  ax->values = malloc(sizeof(double) * (size_t)count);
  if (!ax->values) return cs_study_fail(err, st, ax->line, ax->param->name, CS_ERR_NOMEM, "out of memory");
  char *save;
  for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    csStatus s = axis_value(st, ax, tok, &ax->values[ax->n], err);
    if (s != CS_OK) return s;
    ax->n++;
  }
  if (ax->n == 0) return cs_study_fail(err, st, ax->line, ax->param->name, CS_ERR_PARSE, "no values");
  return CS_OK;
}

static csStatus parse_axis(const csStudy *st, const csIniEntry *e, csAxis *ax, csError *err) {
  ax->param = cs_param_find(e->key);
  ax->line = e->line;
  if (!ax->param) {
    const char *sug = cs_param_suggest(e->key);
    return cs_study_fail(err, st, e->line, e->key, CS_ERR_UNKNOWN_KEY, "unknown parameter to sweep%s%s%s",
                         sug ? " (did you mean '" : "", sug ? sug : "", sug ? "'?)" : "");
  }
  if (ax->param->type == CS_PARAM_FILE)
    return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "a table cannot be swept");
  char fn[32], args[3][96];
  int na = call_args(e->value, fn, sizeof fn, args);
  if (na >= 0) return parse_axis_function(st, fn, na, args, ax, err);
  return parse_axis_list(st, e->value, ax, err);
}

/* ---- [sweep] ----------------------------------------------------------------- */

static csStatus parse_sweep_key(csStudy *st, const csIniEntry *e, csError *err) {
  char full[200];
  cs_ini_name(e, full, sizeof full);
  if (strcmp(e->key, "mode") == 0) {
    static const char *const modes[] = {"grid", "zip", "lhs", "random"};
    int k = 0;
    while (k < 4 && strcmp(modes[k], e->value) != 0) k++;
    if (k == 4) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "mode is grid, zip, lhs or random");
    st->mode = (csSweepMode)k;
    return CS_OK;
  }
  unsigned long long v;
  if (strcmp(e->key, "seed") == 0) {
    if (!whole_number(e->value, 0, ~0ULL, &v))
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "seed is a whole number >= 0");
    st->seed = v;
    return CS_OK;
  }
  if (strcmp(e->key, "samples") == 0) {
    if (!whole_number(e->value, 1, 10000000, &v))
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "samples is a whole number from 1 to 1e7");
    st->samples = (int)v;
    return CS_OK;
  }
  if (st->naxes == CS_MAX_AXES)
    return cs_study_fail(err, st, e->line, full, CS_ERR_INVALID, "too many swept parameters (16 at most)");
  for (int a = 0; a < st->naxes; a++)
    if (strcmp(st->axis[a].param->name, e->key) == 0)
      return cs_study_fail(err, st, e->line, e->key, CS_ERR_PARSE, "swept twice");
  csStatus s = parse_axis(st, e, &st->axis[st->naxes], err);
  if (s == CS_OK) st->naxes++;
  else free(st->axis[st->naxes].values); /* a half-parsed axis */
  return s;
}

static csStatus parse_sweep(csStudy *st, const csIni *ini, int *sweep_line, csError *err) {
  csStatus s = CS_OK;
  for (int i = 0; i < ini->n && s == CS_OK; i++) {
    const csIniEntry *e = &ini->e[i];
    if (strcmp(e->section, "sweep") != 0) continue;
    if (!*sweep_line) *sweep_line = e->line;
    s = parse_sweep_key(st, e, err);
  }
  if (s == CS_OK && st->compare_friction) {
    for (int a = 0; a < st->naxes; a++)
      if (strcmp(st->axis[a].param->name, "friction") == 0)
        return cs_study_fail(err, st, st->axis[a].line, "friction", CS_ERR_INVALID,
                             "compare = friction runs both variants: do not sweep friction as well");
    st->nvariants = 2;
  }
  return s;
}

/* ---- expansion ---------------------------------------------------------------- */

/* the number of points of a grid or zip sweep */
static csStatus count_listed(csStudy *st, int sweep_line, long *np, csError *err) {
  int na = st->naxes;
  for (int a = 0; a < na; a++)
    if (st->axis[a].sampled)
      return cs_study_fail(err, st, st->axis[a].line, st->axis[a].param->name, CS_ERR_INVALID,
                           "range() and logrange() are for mode = lhs or random; "
                           "use linspace() or logspace() in a grid or zip");
  *np = 1;
  if (st->mode == CS_SWEEP_GRID) {
    for (int a = 0; a < na; a++) {
      *np *= st->axis[a].n;
      if (*np > 10000000) return cs_study_fail(err, st, sweep_line, "sweep", CS_ERR_INVALID, "more than 1e7 cases");
    }
  } else if (na > 0) {
    *np = st->axis[0].n;
    for (int a = 1; a < na; a++)
      if (st->axis[a].n != *np)
        return cs_study_fail(err, st, st->axis[a].line, st->axis[a].param->name, CS_ERR_INVALID,
                             "mode = zip needs lists of equal length (%d here, %ld before)", st->axis[a].n, *np);
  }
  return CS_OK;
}

/* the number of points of a sampled (lhs, random) sweep */
static csStatus count_sampled(csStudy *st, int sweep_line, long *np, csError *err) {
  for (int a = 0; a < st->naxes; a++)
    if (!st->axis[a].sampled)
      return cs_study_fail(err, st, st->axis[a].line, st->axis[a].param->name, CS_ERR_INVALID,
                           "mode = lhs or random samples ranges: write range(a, b) or logrange(a, b)");
  if (st->samples < 1)
    return cs_study_fail(err, st, sweep_line, "sweep.samples", CS_ERR_INVALID, "lhs and random need samples >= 1");
  *np = st->samples;
  return CS_OK;
}

/* axis a of a sampled sweep: lhs puts one sample in each of np strata
 * (strata shuffled per axis), random samples uniformly */
static csStatus sample_axis(csStudy *st, int a, unsigned long long *rng, csError *err) {
  const csAxis *ax = &st->axis[a];
  int np = st->npoints, na = st->naxes;
  int *perm = malloc(sizeof(int) * (size_t)np);
  if (!perm) return cs_study_fail(err, st, ax->line, "sweep", CS_ERR_NOMEM, "out of memory");
  cs_rng_shuffle(perm, np, rng);
  for (int p = 0; p < np; p++) {
    double u = cs_rng_uniform(rng);
    double f = st->mode == CS_SWEEP_LHS ? (perm[p] + u) / (double)np : u;
    st->point[(size_t)p * na + a] = ax->log ? ax->lo * pow(ax->hi / ax->lo, f) : ax->lo + (ax->hi - ax->lo) * f;
  }
  free(perm);
  return CS_OK;
}

static csStatus expand(csStudy *st, int sweep_line, csError *err) {
  int na = st->naxes;
  long np = 1;
  int listed = st->mode == CS_SWEEP_GRID || st->mode == CS_SWEEP_ZIP;
  csStatus s = listed ? count_listed(st, sweep_line, &np, err) : count_sampled(st, sweep_line, &np, err);
  if (s != CS_OK) return s;
  st->npoints = (int)np;
  st->point = calloc((size_t)np * (size_t)(na ? na : 1), sizeof(double));
  if (!st->point) return cs_study_fail(err, st, sweep_line, "sweep", CS_ERR_NOMEM, "out of memory");
  unsigned long long rng = st->seed;
  for (int a = 0; a < na && s == CS_OK; a++) {
    const csAxis *ax = &st->axis[a];
    if (st->mode == CS_SWEEP_GRID) {
      long inner = 1; /* the first axis varies slowest */
      for (int b = a + 1; b < na; b++) inner *= st->axis[b].n;
      for (long p = 0; p < np; p++) st->point[p * na + a] = ax->values[(p / inner) % ax->n];
    } else if (st->mode == CS_SWEEP_ZIP) {
      for (long p = 0; p < np; p++) st->point[p * na + a] = ax->values[p];
    } else {
      s = sample_axis(st, a, &rng, err);
    }
  }
  return s;
}

/* ---- [study] ------------------------------------------------------------------ */

static csStatus parse_study_key(csStudy *st, const csIniEntry *e, int *have_name, csError *err) {
  char full[200];
  cs_ini_name(e, full, sizeof full);
  const char *v = e->value;
  if (strcmp(e->key, "name") == 0) {
    int okname = v[0] != '\0' && strlen(v) < sizeof st->name && strcmp(v, ".") != 0 && strcmp(v, "..") != 0;
    for (const char *c = v; *c; c++) okname &= isalnum((unsigned char)*c) || *c == '_' || *c == '-' || *c == '.';
    if (!okname)
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE,
                           "a name of letters, digits, '_', '-', '.', but not . or .. (the folder results/<name>)");
    snprintf(st->name, sizeof st->name, "%.63s", v);
    *have_name = 1;
  } else if (strcmp(e->key, "kind") == 0) {
    static const char *const kinds[] = {"sweep", "tune", "fit"};
    int k = 0;
    while (k < 3 && strcmp(kinds[k], v) != 0) k++;
    if (k == 3) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "unknown kind: sweep, tune or fit");
    st->kindc = k;
    snprintf(st->kind, sizeof st->kind, "%s", kinds[k]);
  } else if (strcmp(e->key, "description") == 0) {
    snprintf(st->description, sizeof st->description, "%s", v);
  } else if (strcmp(e->key, "model") == 0) {
    cs_study_path(st, v, st->model_file, sizeof st->model_file);
  } else if (strcmp(e->key, "compare") == 0) {
    if (strcmp(v, "friction") == 0) st->compare_friction = 1;
    else if (strcmp(v, "none") != 0) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "compare is none or friction");
  } else if (strcmp(e->key, "timeseries") == 0) {
    if (strcmp(v, "all") == 0) st->timeseries = 1;
    else if (strcmp(v, "none") != 0) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "timeseries is none or all");
  } else {
    return cs_study_fail(err, st, e->line, full, CS_ERR_UNKNOWN_KEY,
                         "unknown study key (name, kind, description, model, compare, timeseries)");
  }
  return CS_OK;
}

static csStatus parse_study(csStudy *st, const csIni *ini, csError *err) {
  int have_name = 0;
  csStatus s = CS_OK;
  for (int i = 0; i < ini->n && s == CS_OK; i++)
    if (strcmp(ini->e[i].section, "study") == 0) s = parse_study_key(st, &ini->e[i], &have_name, err);
  if (s == CS_OK && !have_name)
    s = cs_study_fail(err, st, 0, "study.name", CS_ERR_INVALID, "the study needs [study] name = ...");
  return s;
}

/* ---- the sections of each kind -------------------------------------------------- */

static const char *const OPTIM_SECTIONS[] = {"optimize", "variables", "objective", "constraints", "data"};

static int is_optim_section(const char *section) {
  for (size_t i = 0; i < sizeof OPTIM_SECTIONS / sizeof *OPTIM_SECTIONS; i++)
    if (strcmp(section, OPTIM_SECTIONS[i]) == 0) return 1;
  return strncmp(section, "data.", 5) == 0;
}

/* the sections that set the base model: all but the study's own */
static int is_model_section(const char *section) {
  return strcmp(section, "study") != 0 && strcmp(section, "sweep") != 0 && !is_optim_section(section);
}

static csStatus check_sections(csStudy *st, const csIni *ini, csError *err) {
  for (int i = 0; i < ini->n; i++) {
    const csIniEntry *e = &ini->e[i];
    if (st->kindc != CS_KIND_SWEEP && strcmp(e->section, "sweep") == 0)
      return cs_study_fail(err, st, e->line, "sweep", CS_ERR_INVALID, "a tune or fit has no [sweep]");
    if (st->kindc == CS_KIND_SWEEP && is_optim_section(e->section))
      return cs_study_fail(err, st, e->line, e->section, CS_ERR_INVALID, "this section belongs to kind = tune or fit");
  }
  return CS_OK;
}

/* every case of a sweep, or the start of a tune or fit, must make a valid
 * model: checked before anything runs */
static csStatus check_models(const csStudy *st, csError *err) {
  csModel m;
  csStatus s = CS_OK;
  if (st->kindc != CS_KIND_SWEEP) {
    double x[CS_MAX_VARS];
    for (int k = 0; k < st->nvars; k++) x[k] = st->var[k].start;
    s = cs_study_point_model(st, x, &m, err);
    for (int r = 0; s == CS_OK && r < st->nrecords; r++) {
      s = cs_study_record_model(st, r, x, &m, err);
      if (s != CS_OK && err) {
        char msg[600];
        snprintf(msg, sizeof msg, "%s (record %s at the start)", err->msg, st->record[r].name);
        snprintf(err->msg, sizeof err->msg, "%.500s", msg);
      }
    }
    if (s != CS_OK && err) snprintf(err->file, sizeof err->file, "%s", st->file);
    return s;
  }
  for (int k = 0; s == CS_OK && k < cs_study_cases(st); k++) {
    s = cs_study_case_model(st, k, &m, err);
    if (s != CS_OK && err) {
      char msg[600];
      snprintf(msg, sizeof msg, "%s (case %d)", err->msg, k);
      snprintf(err->msg, sizeof err->msg, "%.500s", msg);
      snprintf(err->file, sizeof err->file, "%s", st->file);
    }
  }
  return s;
}

/* ---- loading ---------------------------------------------------------------------- */

/* a least-squares fit of a record whose mass is simulated (the crane, a
 * spring pull, a measured force) starts over the first part of the
 * records: the longer a simulation runs from other parameters, the further
 * its slips and swings drift from the data's, and the rougher the objective */
static void default_horizons(csStudy *st) {
  csOptimSpec *o = &st->opt;
  if (o->horizons_given || !o->lsq) return;
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    if (rec->role == CS_ROLE_FIT && cs_record_kind(rec->kind)->drifts) {
      o->nhorizons = 1;
      o->horizon[0] = CS_HORIZON_DEFAULT;
      return;
    }
  }
}

static csStatus parse_all(csStudy *st, const csIni *ini, csError *err) {
  csStatus s = parse_study(st, ini, err);
  /* the base model: the model file, then the study's own sections */
  if (s == CS_OK && st->model_file[0]) s = cs_config_load(st->base, st->model_file, err);
  if (s == CS_OK) s = cs_config_apply(st->base, ini, is_model_section, err);
  if (s == CS_OK && st->kindc != CS_KIND_SWEEP && st->compare_friction)
    s = cs_study_fail(err, st, 0, "study.compare", CS_ERR_INVALID, "compare = friction is for sweeps");
  if (s == CS_OK && st->kindc != CS_KIND_SWEEP) s = cs_study_parse_optim(st, ini, err);
  if (s == CS_OK && st->kindc == CS_KIND_FIT) s = cs_study_parse_data(st, ini, err);
  if (s == CS_OK && st->kindc == CS_KIND_FIT) default_horizons(st);
  if (s == CS_OK) s = check_sections(st, ini, err);
  int sweep_line = 0;
  if (s == CS_OK) s = parse_sweep(st, ini, &sweep_line, err);
  if (s == CS_OK) s = expand(st, sweep_line, err);
  if (s == CS_OK) s = check_models(st, err);
  return s;
}

csStatus cs_study_load(const char *path, csStudy **out, csError *err) {
  *out = NULL;
  csStudy *st = calloc(1, sizeof *st);
  if (st) st->base = malloc(sizeof *st->base);
  if (!st || !st->base) {
    free(st);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  snprintf(st->file, sizeof st->file, "%s", path);
  snprintf(st->kind, sizeof st->kind, "sweep");
  st->nvariants = 1;
  cs_model_default(st->base);
  csIni ini;
  csStatus s = cs_ini_read(path, &ini, err);
  if (s == CS_OK) {
    st->text = ini.text; /* the study's bytes, copied into its results */
    st->text_len = (long)ini.len;
    ini.text = NULL;
    s = parse_all(st, &ini, err);
    cs_ini_free(&ini);
  }
  if (s != CS_OK) {
    cs_study_free(st);
    return s;
  }
  *out = st;
  return CS_OK;
}

void cs_study_free(csStudy *st) {
  if (!st) return;
  for (int r = 0; r < st->nrecords; r++) cs_record_free(&st->record[r]);
  free(st->record);
  for (int a = 0; a < st->naxes; a++) free(st->axis[a].values);
  free(st->point);
  if (st->base) cs_model_release(st->base);
  free(st->base);
  free(st->text);
  free(st);
}

/* ---- the models of cases and points ------------------------------------------------ */

int cs_study_cases(const csStudy *st) { return st->npoints * st->nvariants; }

csStatus cs_study_case_model(const csStudy *st, int k, csModel *m, csError *err) {
  if (k < 0 || k >= cs_study_cases(st)) return cs_error_set(err, CS_ERR_ARG, "", "no case %d", k);
  cs_model_copy(m, st->base);
  int p = k / st->nvariants, v = k % st->nvariants;
  for (int a = 0; a < st->naxes; a++) {
    csStatus s = cs_param_set_value(m, st->axis[a].param, st->point[p * st->naxes + a], err);
    if (s != CS_OK) return s;
  }
  if (st->compare_friction) m->friction = v == 0;
  return cs_model_finalize(m, err);
}

/* m = base with the variables at x, finalized */
static csStatus with_variables(const csStudy *st, const csModel *base, const double *x, csModel *m, csError *err) {
  cs_model_copy(m, base);
  for (int k = 0; k < st->nvars; k++) {
    csStatus s = cs_param_set_value(m, st->var[k].param, x[k], err);
    if (s != CS_OK) return s;
  }
  return cs_model_finalize(m, err);
}

csStatus cs_study_point_model(const csStudy *st, const double *x, csModel *m, csError *err) {
  return with_variables(st, st->base, x, m, err);
}

csStatus cs_study_record_model(const csStudy *st, int r, const double *x, csModel *m, csError *err) {
  return with_variables(st, st->record[r].model, x, m, err);
}

unsigned long long cs_study_fingerprint(const csStudy *st) {
  /* FNV-1a over the base model's parameters and tables, and the points */
  unsigned long long h = cs_param_hash(st->base, 1469598103934665603ULL);
  const unsigned char *b = (const unsigned char *)st->point;
  for (size_t i = 0; i < sizeof(double) * (size_t)st->npoints * (size_t)(st->naxes ? st->naxes : 1); i++)
    h = (h ^ b[i]) * 1099511628211ULL;
  h = (h ^ (unsigned long long)st->nvariants) * 1099511628211ULL;
  h = (h ^ (unsigned long long)st->timeseries) * 1099511628211ULL;
  return h;
}
