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

#include "cs_csv.h"
#include "cs_files.h"
#include "cs_rng.h"
#include "cs_sensitivity.h"


/* ---- the study kinds --------------------------------------------------------------- */

static const csStudyKindInfo KINDS[] = {
    [CS_KIND_SWEEP] = {"sweep", 0, 0, 0},
    [CS_KIND_TUNE] = {"tune", 1, 0, 1},
    [CS_KIND_FIT] = {"fit", 1, 1, 0},
};
_Static_assert(sizeof KINDS / sizeof KINDS[0] == CS_KIND_COUNT, "one row per study kind");

const csStudyKindInfo *cs_study_kind(csStudyKind k) { return k >= 0 && k < CS_KIND_COUNT ? &KINDS[k] : NULL; }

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

/* argument i of a distribution: a value of the parameter (units allowed),
 * but a lognormal's factor is a bare number and a normal's sd a bare
 * number or a value with the parameter's unit */
static csStatus dist_arg(const csStudy *st, csAxis *ax, int kind, int i, const char *text, csError *err) {
  int spread = i == 1 && (kind == CS_DIST_NORMAL || kind == CS_DIST_LOGNORMAL);
  if (spread) {
    char *e;
    double v = strtod(text, &e);
    while (isspace((unsigned char)*e)) e++;
    if (e != text && !*e && isfinite(v)) {
      ax->arg[i] = v;
      return CS_OK;
    }
    if (kind == CS_DIST_LOGNORMAL)
      return cs_study_fail(err, st, ax->line, ax->param->name, CS_ERR_PARSE,
                           "expected lognormal(median, factor): the factor '%s' is a bare number > 1", text);
  }
  return axis_value(st, ax, text, &ax->arg[i], err);
}

/* NAME = linspace(a, b, n) | logspace(a, b, n), or a distribution of the
 * table of cs_sensitivity.h: range(a, b), logrange(a, b), normal(mean, sd),
 * lognormal(median, factor), triangular(lo, mode, hi) */
static csStatus parse_axis_function(const csStudy *st, const char *fn, int na, char args[3][96],
                                    csAxis *ax, csError *err) {
  const char *name = ax->param->name;
  int lin = strcmp(fn, "linspace") == 0, lgs = strcmp(fn, "logspace") == 0, kind = -1;
  const csDistInfo *d = lin || lgs ? NULL : cs_dist_find(fn, &kind);
  if (!lin && !lgs && !d) {
    char list[300] = "linspace(a, b, n), logspace(a, b, n)";
    for (int k = 0; k < CS_DIST_COUNT; k++)
      snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", k == CS_DIST_COUNT - 1 ? " or " : ", ",
               cs_dist_info(k)->usage);
    return cs_study_fail(err, st, ax->line, name, CS_ERR_PARSE, "unknown function: use %s", list);
  }
  if (ax->param->type != CS_PARAM_REAL)
    return cs_study_fail(err, st, ax->line, name, CS_ERR_INVALID,
                         "ranges need a real parameter; list the values instead");
  if (d) {
    if (na != d->nargs) return cs_study_fail(err, st, ax->line, name, CS_ERR_PARSE, "expected %s", d->usage);
    for (int i = 0; i < na; i++) {
      csStatus s = dist_arg(st, ax, kind, i, args[i], err);
      if (s != CS_OK) return s;
    }
    const char *why = cs_dist_check(kind, ax->arg);
    if (why) return cs_study_fail(err, st, ax->line, name, CS_ERR_INVALID, "%s", why);
    ax->sampled = 1;
    ax->dist = kind;
    ax->log = kind == CS_DIST_LOGUNIFORM;
    ax->lo = ax->arg[0];
    ax->hi = ax->arg[na - 1];
    return CS_OK;
  }
  if (na != 3) return cs_study_fail(err, st, ax->line, name, CS_ERR_PARSE, "expected 3 arguments (a, b, n)");
  double a, b;
  csStatus s;
  if ((s = axis_value(st, ax, args[0], &a, err)) != CS_OK || (s = axis_value(st, ax, args[1], &b, err)) != CS_OK)
    return s;
  if (lgs && !(a > 0 && b > 0))
    return cs_study_fail(err, st, ax->line, name, CS_ERR_INVALID, "a log scale needs positive bounds");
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

/* the sweep modes: word, 1 when its points are sampled from distributions
 * (ranges), 1 when it may draw from a fit */
static const struct {
  const char *name;
  int sampled, from_fit;
} MODES[CS_SWEEP_COUNT] = {
    [CS_SWEEP_GRID] = {"grid", 0, 0},     [CS_SWEEP_ZIP] = {"zip", 0, 0},
    [CS_SWEEP_LHS] = {"lhs", 1, 1},       [CS_SWEEP_RANDOM] = {"random", 1, 1},
    [CS_SWEEP_SOBOL] = {"sobol", 1, 0},   [CS_SWEEP_MORRIS] = {"morris", 1, 0},
};

const char *cs_sweep_mode_name(csSweepMode m) { return m >= 0 && m < CS_SWEEP_COUNT ? MODES[m].name : "?"; }

static csStatus parse_sweep_key(csStudy *st, const csIniEntry *e, int *fit_line, csError *err) {
  char full[200];
  cs_ini_name(e, full, sizeof full);
  if (strcmp(e->key, "mode") == 0) {
    int k = 0;
    while (k < CS_SWEEP_COUNT && strcmp(MODES[k].name, e->value) != 0) k++;
    if (k == CS_SWEEP_COUNT)
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "mode is grid, zip, lhs, random, sobol or morris");
    st->mode = (csSweepMode)k;
    return CS_OK;
  }
  if (strcmp(e->key, "from_fit") == 0) {
    if (!e->value[0]) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "from_fit names a fit's results folder");
    char path[300];
    cs_study_path(st, e->value, path, sizeof path);
    size_t n = strlen(path);
    if (n < 7 || strcmp(path + n - 7, "fit.csv") != 0) snprintf(st->from_fit, sizeof st->from_fit, "%.290s/fit.csv", path);
    else snprintf(st->from_fit, sizeof st->from_fit, "%s", path);
    *fit_line = e->line;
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
  if (strcmp(e->key, "levels") == 0) {
    if (!whole_number(e->value, 2, 1000, &v) || v % 2)
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "levels is an even whole number from 2 to 1000");
    st->levels = (int)v;
    st->levels_line = e->line;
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

/* the column of a header field, -1 when missing */
static int column_of(char **fld, int n, const char *name) {
  for (int i = 0; i < n; i++)
    if (strcmp(fld[i], name) == 0) return i;
  return -1;
}

/* from_fit: the fitted parameters become axes drawn jointly from the fit's
 * estimate, standard errors and correlations (log variables on a log
 * scale); a fit that did not converge, or whose data do not determine a
 * parameter, is refused with the reason */
/* the columns of a fit.csv */
typedef struct { int p, v, s, d, l, verd, first_corr, ncorr; } fit_columns;

/* one row of a fit.csv (fld): parameter k of the fit, drawn as a normal (or
 * lognormal) axis with its correlations */
static csStatus read_fit_row(csStudy *st, int line, const char *key, char **fld, const fit_columns *c, int k,
                             csError *err) {
  csStatus s = CS_OK;
  if (strcmp(fld[c->verd], "converged") != 0)
    return cs_study_fail(err, st, line, key, CS_ERR_INVALID,
                         "the fit in %s did not converge (verdict: %s): its standard errors do not hold; "
                         "fit again until it converges", st->from_fit, fld[c->verd]);
  if (strcmp(fld[c->d], "yes") != 0)
    return cs_study_fail(err, st, line, key, CS_ERR_INVALID,
                         "the fit in %s does not determine %s (determined: %s): its data cannot tell its value, "
                         "so there is no distribution to draw it from", st->from_fit, fld[c->p], fld[c->d]);
  const csParamInfo *p = cs_param_find(fld[c->p]);
  char *e1, *e2;
  double v = strtod(fld[c->v], &e1), se = strtod(fld[c->s], &e2);
  if (!p || p->type != CS_PARAM_REAL || e1 == fld[c->v] || e2 == fld[c->s] || !(se > 0) || !isfinite(v))
    return cs_study_fail(err, st, line, key, CS_ERR_PARSE, "%s: parameter %s has no value with a standard error",
                         st->from_fit, fld[c->p]);
  if (st->naxes == CS_MAX_AXES)
    return cs_study_fail(err, st, line, key, CS_ERR_INVALID, "too many swept parameters (16 at most)");
  for (int a = 0; a < st->naxes && s == CS_OK; a++)
    if (st->axis[a].param == p)
      s = cs_study_fail(err, st, st->axis[a].line, p->name, CS_ERR_PARSE,
                        "swept twice: from_fit draws it already");
  if (s != CS_OK) return s;
  int lg = atoi(fld[c->l]) != 0;
  if (lg && !(v > 0))
    return cs_study_fail(err, st, line, key, CS_ERR_PARSE, "%s: %s is on a log scale but not positive", st->from_fit, p->name);
  csAxis *ax = &st->axis[st->naxes++];
  memset(ax, 0, sizeof *ax);
  ax->param = p;
  ax->line = line;
  ax->sampled = 1;
  ax->fit = 1;
  ax->log = lg;
  ax->dist = lg ? CS_DIST_LOGNORMAL : CS_DIST_NORMAL;
  ax->arg[0] = v;
  ax->arg[1] = lg ? exp(se / v) : se; /* delta method: sd of log x = se / x */
  st->fit_mean[k] = lg ? log(v) : v;
  st->fit_sd[k] = lg ? se / v : se;
  /* the correlations with every fitted parameter, in the file's order */
  for (int j = 0; j < c->ncorr && j < CS_MAX_AXES; j++) {
    char *e3;
    double r = strtod(fld[c->first_corr + j], &e3);
    st->fit_corr[k * CS_MAX_AXES + j] = e3 != fld[c->first_corr + j] && fabs(r) <= 1 ? r : NAN;
  }
  return CS_OK;
}

static csStatus read_fit(csStudy *st, int line, csError *err) {
  const char *key = "sweep.from_fit";
  if (!MODES[st->mode].from_fit)
    return cs_study_fail(err, st, line, key, CS_ERR_INVALID,
                         "from_fit is for mode = random or lhs (the Sobol and Morris estimators assume "
                         "independent inputs; a fit's parameters are correlated)");
  char *text = NULL;
  size_t len = 0;
  csStatus s = cs_file_read(st->from_fit, CS_LIMIT_INI, "the fit's fit.csv", &text, &len, err);
  if (s != CS_OK) return cs_study_place(err, st, line, s);
  enum { MAXF = 64 };
  char *fld[MAXF], *save = NULL, *ln = strtok_r(text, "\n", &save);
  int nh = ln ? cs_csv_split(ln, fld, MAXF) : 0;
  int cp = column_of(fld, nh, "parameter"), cv = column_of(fld, nh, "value"), cs = column_of(fld, nh, "std_error");
  int cd = column_of(fld, nh, "determined"), cl = column_of(fld, nh, "log"), cverd = column_of(fld, nh, "verdict");
  int first_corr = cl >= 0 ? cl + 1 : -1, ncorr = 0; /* corr_* follow log */
  while (first_corr >= 0 && first_corr + ncorr < nh && strncmp(fld[first_corr + ncorr], "corr_", 5) == 0) ncorr++;
  if (cp < 0 || cv < 0 || cs < 0 || cd < 0 || cl < 0 || cverd < 0 || first_corr >= nh || strncmp(fld[first_corr], "corr_", 5) != 0) {
    free(text);
    return cs_study_fail(err, st, line, key, CS_ERR_PARSE,
                         "%s is not a fit.csv of this version (it needs the columns parameter, value, std_error, "
                         "determined, log, corr_* and verdict): run the fit again",
                         st->from_fit);
  }
  fit_columns cols = {cp, cv, cs, cd, cl, cverd, first_corr, ncorr};
  int k = 0;
  s = CS_OK;
  while (s == CS_OK && (ln = strtok_r(NULL, "\n", &save))) {
    if (!ln[0] || ln[0] == '\r') continue;
    int nf = cs_csv_split(ln, fld, MAXF);
    if (nf < nh) {
      s = cs_study_fail(err, st, line, key, CS_ERR_PARSE, "%s: a row with %d fields, the header has %d", st->from_fit, nf, nh);
      break;
    }
    s = read_fit_row(st, line, key, fld, &cols, k, err);
    if (s != CS_OK) break;
    k++;
  }
  free(text);
  if (s == CS_OK && k == 0)
    s = cs_study_fail(err, st, line, key, CS_ERR_PARSE, "%s lists no fitted parameter", st->from_fit);
  if (s == CS_OK && k != ncorr)
    s = cs_study_fail(err, st, line, key, CS_ERR_PARSE, "%s: %d parameters but %d correlation columns", st->from_fit, k, ncorr);
  for (int i = 0; s == CS_OK && i < k; i++)
    for (int j = 0; j < k; j++)
      if (!isfinite(st->fit_corr[i * CS_MAX_AXES + j]))
        s = cs_study_fail(err, st, line, key, CS_ERR_PARSE, "%s: the correlation of %s with %s is missing", st->from_fit,
                          st->axis[st->naxes - k + i].param->name, st->axis[st->naxes - k + j].param->name);
  if (s == CS_OK) st->nfit = k;
  return s;
}

static csStatus parse_sweep(csStudy *st, const csIni *ini, int *sweep_line, csError *err) {
  csStatus s = CS_OK;
  int fit_line = 0;
  for (int i = 0; i < ini->n && s == CS_OK; i++) {
    const csIniEntry *e = &ini->e[i];
    if (strcmp(e->section, "sweep") != 0) continue;
    if (!*sweep_line) *sweep_line = e->line;
    s = parse_sweep_key(st, e, &fit_line, err);
  }
  if (s == CS_OK && st->levels && st->mode != CS_SWEEP_MORRIS)
    return cs_study_fail(err, st, st->levels_line, "sweep.levels", CS_ERR_INVALID, "levels is for mode = morris");
  if (s == CS_OK && st->from_fit[0]) s = read_fit(st, fit_line, err);
  if (s == CS_OK && st->compare_friction) {
    for (int a = 0; a < st->naxes; a++)
      if (strcmp(st->axis[a].param->name, "friction") == 0)
        return cs_study_fail(err, st, st->axis[a].line, "friction", CS_ERR_INVALID,
                             "compare = friction runs both variants: do not sweep friction as well");
    st->nvariants = 2;
  }
  return s;
}

/* ---- [scenarios] of a tune ------------------------------------------------------ */

enum { CS_MAX_SCENARIOS = 10000 };

/* [scenarios] mode, samples or seed: 1 when e is one of them */
static int scenario_setting(csStudy *st, const csIniEntry *e, csStatus *s, csError *err) {
  unsigned long long v;
  *s = CS_OK;
  if (strcmp(e->key, "mode") == 0) {
    if (strcmp(e->value, "grid") == 0) st->scen_mode = CS_SWEEP_GRID;
    else if (strcmp(e->value, "lhs") == 0) st->scen_mode = CS_SWEEP_LHS;
    else if (strcmp(e->value, "random") == 0) st->scen_mode = CS_SWEEP_RANDOM;
    else *s = cs_study_fail(err, st, e->line, "scenarios.mode", CS_ERR_PARSE, "mode is grid, lhs or random");
  } else if (strcmp(e->key, "samples") == 0) {
    if (!whole_number(e->value, 1, CS_MAX_SCENARIOS, &v))
      *s = cs_study_fail(err, st, e->line, "scenarios.samples", CS_ERR_PARSE, "samples is a whole number from 1 to %d",
                         CS_MAX_SCENARIOS);
    else st->scen_samples = (int)v;
  } else if (strcmp(e->key, "seed") == 0) {
    if (!whole_number(e->value, 0, ~0ULL, &v))
      *s = cs_study_fail(err, st, e->line, "scenarios.seed", CS_ERR_PARSE, "seed is a whole number >= 0");
    else st->scen_seed = v;
  } else {
    return 0;
  }
  return 1;
}

/* the scenarios of a grid: every combination, the first axis slowest */
static void scenario_grid(csStudy *st) {
  int na = st->nscen_axes;
  for (int a = 0; a < na; a++) {
    long inner = 1;
    for (int b = a + 1; b < na; b++) inner *= st->scen_axis[b].n;
    for (long p = 0; p < st->nscen; p++)
      st->scen_point[p * na + a] = st->scen_axis[a].values[(p / inner) % st->scen_axis[a].n];
  }
}

/* the scenarios drawn: lhs one in each of n strata per axis (shuffled),
 * random uniform draws, through each axis's quantile function */
static csStatus scenario_draws(csStudy *st, int line, csError *err) {
  int na = st->nscen_axes, n = st->nscen;
  int *perm = malloc(sizeof(int) * (size_t)n);
  if (!perm) return cs_study_fail(err, st, line, "scenarios", CS_ERR_NOMEM, "out of memory");
  unsigned long long rng = st->scen_seed;
  for (int a = 0; a < na; a++) {
    cs_rng_shuffle(perm, n, &rng);
    for (int p = 0; p < n; p++) {
      double u = cs_rng_uniform(&rng);
      double f = st->scen_mode == CS_SWEEP_LHS ? (perm[p] + u) / (double)n : u;
      st->scen_point[(size_t)p * na + a] = cs_dist_quantile(st->scen_axis[a].dist, st->scen_axis[a].arg, f);
    }
  }
  free(perm);
  return CS_OK;
}

static csStatus parse_scenarios(csStudy *st, const csIni *ini, csError *err) {
  int line = 0;
  st->scen_mode = CS_SWEEP_GRID;
  st->scen_seed = 1;
  for (int i = 0; i < ini->n; i++) {
    const csIniEntry *e = &ini->e[i];
    if (strcmp(e->section, "scenarios") != 0) continue;
    if (!cs_study_kind(st->kind)->scenarios)
      return cs_study_fail(err, st, e->line, "scenarios", CS_ERR_INVALID, "[scenarios] is for kind = tune");
    if (!line) line = e->line;
    csStatus s;
    if (scenario_setting(st, e, &s, err)) {
      if (s != CS_OK) return s;
      continue;
    }
    if (st->nscen_axes == CS_MAX_AXES)
      return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "16 scenario parameters at most");
    csAxis *ax = &st->scen_axis[st->nscen_axes];
    memset(ax, 0, sizeof *ax);
    s = parse_axis(st, e, ax, err);
    if (ax->values || ax->sampled) st->nscen_axes++; /* freed with the study */
    if (s != CS_OK) return s;
    for (int a = 0; a + 1 < st->nscen_axes; a++)
      if (st->scen_axis[a].param == ax->param)
        return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "given twice in [scenarios]");
    for (int k = 0; k < st->nvars; k++)
      if (st->var[k].param == ax->param)
        return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "a variable cannot be a scenario parameter too");
  }
  int sampled = st->scen_mode != CS_SWEEP_GRID, na = st->nscen_axes;
  if (!na) return line && (sampled || st->scen_samples)
                      ? cs_study_fail(err, st, line, "scenarios", CS_ERR_INVALID, "[scenarios] has no parameter")
                      : CS_OK;
  for (int a = 0; a < na; a++) {
    const csAxis *ax = &st->scen_axis[a];
    if (sampled && !ax->sampled)
      return cs_study_fail(err, st, ax->line, ax->param->name, CS_ERR_INVALID,
                           "mode = %s draws from distributions: write range(a, b), logrange(a, b), normal(mean, sd), "
                           "lognormal(median, factor) or triangular(lo, mode, hi)", cs_sweep_mode_name(st->scen_mode));
    if (!sampled && ax->sampled)
      return cs_study_fail(err, st, ax->line, ax->param->name, CS_ERR_INVALID,
                           "a grid's axis is a list, linspace() or logspace(); distributions are drawn with "
                           "mode = lhs or random and samples = N in [scenarios]");
  }
  if (sampled && st->scen_samples < 1)
    return cs_study_fail(err, st, line, "scenarios.samples", CS_ERR_INVALID, "mode = %s needs samples = N",
                         cs_sweep_mode_name(st->scen_mode));
  if (!sampled && st->scen_samples)
    return cs_study_fail(err, st, line, "scenarios.samples", CS_ERR_INVALID, "samples is for mode = lhs or random");
  long n = sampled ? st->scen_samples : 1;
  for (int a = 0; !sampled && a < na; a++) {
    n *= st->scen_axis[a].n;
    if (n > CS_MAX_SCENARIOS)
      return cs_study_fail(err, st, line, "scenarios", CS_ERR_INVALID, "more than %d scenarios", CS_MAX_SCENARIOS);
  }
  size_t cells = (size_t)n * (size_t)na;
  st->scen_point = cells <= (size_t)CS_MAX_SCENARIOS * CS_MAX_AXES ? malloc(sizeof(double) * cells) : NULL;
  if (!st->scen_point) return cs_study_fail(err, st, line, "scenarios", CS_ERR_NOMEM, "out of memory");
  st->nscen = (int)n;
  if (!sampled) scenario_grid(st);
  return sampled ? scenario_draws(st, line, err) : CS_OK;
}

/* ---- expansion ---------------------------------------------------------------- */

/* the number of points of a grid or zip sweep */
static csStatus count_listed(csStudy *st, int sweep_line, long *np, csError *err) {
  int na = st->naxes;
  for (int a = 0; a < na; a++)
    if (st->axis[a].sampled)
      return cs_study_fail(err, st, st->axis[a].line, st->axis[a].param->name, CS_ERR_INVALID,
                           "%s() is for mode = lhs, random, sobol or morris; "
                           "use linspace() or logspace() in a grid or zip", cs_dist_info(st->axis[a].dist)->name);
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

/* the number of points of a sampled (lhs, random, sobol, morris) sweep */
static csStatus count_sampled(csStudy *st, int sweep_line, long *np, csError *err) {
  const char *mode = cs_sweep_mode_name(st->mode);
  for (int a = 0; a < st->naxes; a++) {
    const csAxis *ax = &st->axis[a];
    if (!ax->sampled)
      return cs_study_fail(err, st, ax->line, ax->param->name, CS_ERR_INVALID,
                           "mode = %s samples distributions: write range(a, b), logrange(a, b)%s", mode,
                           st->mode == CS_SWEEP_MORRIS ? " or triangular(lo, mode, hi)"
                                                       : ", normal(mean, sd), lognormal(median, factor) or "
                                                         "triangular(lo, mode, hi)");
    if (st->mode == CS_SWEEP_MORRIS && !cs_dist_info(ax->dist)->bounded)
      return cs_study_fail(err, st, ax->line, ax->param->name, CS_ERR_INVALID,
                           "mode = morris steps over a grid of levels between finite bounds: write range(a, b), "
                           "logrange(a, b) or triangular(lo, mode, hi)");
  }
  if (st->samples < 1)
    return cs_study_fail(err, st, sweep_line, "sweep.samples", CS_ERR_INVALID, "%s needs samples >= 1%s", mode,
                         st->mode == CS_SWEEP_MORRIS ? " (the trajectories)" : "");
  int k = st->naxes;
  if ((st->mode == CS_SWEEP_SOBOL || st->mode == CS_SWEEP_MORRIS) && k < 1)
    return cs_study_fail(err, st, sweep_line, "sweep", CS_ERR_INVALID, "mode = %s needs a swept parameter", mode);
  long per = st->mode == CS_SWEEP_SOBOL ? k + 2 : st->mode == CS_SWEEP_MORRIS ? k + 1 : 1;
  *np = (long)st->samples * per;
  if (*np * st->nvariants > 10000000)
    return cs_study_fail(err, st, sweep_line, "sweep.samples", CS_ERR_INVALID, "more than 1e7 cases");
  if (st->mode == CS_SWEEP_MORRIS && !st->levels) st->levels = 4;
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
    st->point[(size_t)p * na + a] = cs_dist_quantile(ax->dist, ax->arg, f);
  }
  free(perm);
  return CS_OK;
}

/* the fitted parameters (the last nfit axes) drawn jointly from the fit:
 * normal in the search space, from a generator of their own so that the
 * other axes draw what they would without them */
static csStatus sample_fit(csStudy *st, int sweep_line, csError *err) {
  int k = st->nfit, np = st->npoints, na = st->naxes, a0 = na - k;
  double corr[CS_MAX_AXES * CS_MAX_AXES];
  for (int i = 0; i < k; i++)
    for (int j = 0; j < k; j++) corr[i * k + j] = st->fit_corr[i * CS_MAX_AXES + j];
  double *x = malloc(sizeof(double) * (size_t)np * (size_t)k);
  if (!x) return cs_study_fail(err, st, sweep_line, "sweep", CS_ERR_NOMEM, "out of memory");
  csStatus s = cs_mvn_draws(np, k, st->fit_mean, st->fit_sd, corr, st->mode == CS_SWEEP_LHS,
                            st->seed ^ 0x66697463ULL /* "fitc" */, x, err);
  if (s != CS_OK) {
    free(x);
    char msg[400];
    snprintf(msg, sizeof msg, "%.200s: %.190s", st->from_fit, err ? err->msg : "");
    return cs_study_fail(err, st, st->axis[a0].line, "sweep.from_fit", s, "%s", msg);
  }
  for (int p = 0; p < np; p++)
    for (int i = 0; i < k; i++) {
      double v = x[(size_t)p * k + i];
      st->point[(size_t)p * na + a0 + i] = st->axis[a0 + i].log ? exp(v) : v;
    }
  free(x);
  return CS_OK;
}

/* sobol and morris: the unit-cube design, then each axis's quantiles */
static csStatus sample_design(csStudy *st, int sweep_line, csError *err) {
  int np = st->npoints, na = st->naxes;
  st->unit = malloc(sizeof(double) * (size_t)np * (size_t)na);
  if (!st->unit) return cs_study_fail(err, st, sweep_line, "sweep", CS_ERR_NOMEM, "out of memory");
  csStatus s = st->mode == CS_SWEEP_SOBOL ? cs_sobol_design(st->samples, na, st->unit, err)
                                          : cs_morris_design(st->samples, na, st->levels, st->seed, st->unit, err);
  if (s != CS_OK) return cs_study_place(err, st, sweep_line, s);
  for (int p = 0; p < np; p++)
    for (int a = 0; a < na; a++)
      st->point[(size_t)p * na + a] = cs_dist_quantile(st->axis[a].dist, st->axis[a].arg, st->unit[(size_t)p * na + a]);
  return CS_OK;
}

static csStatus expand(csStudy *st, int sweep_line, csError *err) {
  int na = st->naxes;
  long np = 1;
  int listed = !MODES[st->mode].sampled;
  csStatus s = listed ? count_listed(st, sweep_line, &np, err) : count_sampled(st, sweep_line, &np, err);
  if (s != CS_OK) return s;
  st->npoints = (int)np;
  st->point = calloc((size_t)np * (size_t)(na ? na : 1), sizeof(double));
  if (!st->point) return cs_study_fail(err, st, sweep_line, "sweep", CS_ERR_NOMEM, "out of memory");
  if (st->mode == CS_SWEEP_SOBOL || st->mode == CS_SWEEP_MORRIS) return sample_design(st, sweep_line, err);
  unsigned long long rng = st->seed;
  for (int a = 0; a < na - st->nfit && s == CS_OK; a++) {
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
  if (s == CS_OK && st->nfit) s = sample_fit(st, sweep_line, err);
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
    int k = 0;
    while (k < CS_KIND_COUNT && strcmp(KINDS[k].name, v) != 0) k++;
    if (k == CS_KIND_COUNT) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "unknown kind: sweep, tune or fit");
    st->kind = (csStudyKind)k;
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
  return strcmp(section, "study") != 0 && strcmp(section, "sweep") != 0 && strcmp(section, "scenarios") != 0 &&
         !is_optim_section(section);
}

static csStatus check_sections(csStudy *st, const csIni *ini, csError *err) {
  for (int i = 0; i < ini->n; i++) {
    const csIniEntry *e = &ini->e[i];
    if (cs_study_kind(st->kind)->optimises && strcmp(e->section, "sweep") == 0)
      return cs_study_fail(err, st, e->line, "sweep", CS_ERR_INVALID, "a tune or fit has no [sweep]");
    if (st->kind == CS_KIND_SWEEP && is_optim_section(e->section))
      return cs_study_fail(err, st, e->line, e->section, CS_ERR_INVALID, "this section belongs to kind = tune or fit");
  }
  return CS_OK;
}

/* every case of a sweep, or the start of a tune or fit, must make a valid
 * model: checked before anything runs */
static csStatus check_models(const csStudy *st, csError *err) {
  csModel m;
  csStatus s = CS_OK;
  if (cs_study_kind(st->kind)->optimises) {
    double x[CS_MAX_VARS];
    for (int k = 0; k < st->nvars; k++) x[k] = st->var[k].start;
    s = cs_study_point_model(st, x, &m, err);
    for (int k = 0; s == CS_OK && k < st->nscen; k++) {
      s = cs_study_scenario_model(st, k, x, &m, err);
      if (s != CS_OK && err) {
        char msg[600];
        snprintf(msg, sizeof msg, "%s (scenario %d at the start)", err->msg, k);
        snprintf(err->msg, sizeof err->msg, "%.500s", msg);
      }
    }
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
  if (s == CS_OK && cs_study_kind(st->kind)->optimises && st->compare_friction)
    s = cs_study_fail(err, st, 0, "study.compare", CS_ERR_INVALID, "compare = friction is for sweeps");
  if (s == CS_OK && cs_study_kind(st->kind)->optimises) s = cs_study_parse_optim(st, ini, err);
  if (s == CS_OK && cs_study_kind(st->kind)->fits) s = cs_study_parse_data(st, ini, err);
  if (s == CS_OK && cs_study_kind(st->kind)->fits) default_horizons(st);
  if (s == CS_OK) s = check_sections(st, ini, err);
  if (s == CS_OK) s = parse_scenarios(st, ini, err);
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
  st->kind = CS_KIND_SWEEP;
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
  for (int a = 0; a < st->nscen_axes; a++) free(st->scen_axis[a].values);
  free(st->scen_point);
  free(st->unit);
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

static double scen_extreme(const csStudy *s, int a, int sign) {
  double v = sign * -INFINITY;
  for (int k = 0; k < s->nscen; k++) {
    double x = s->scen_point[(size_t)k * s->nscen_axes + a];
    v = sign > 0 ? fmax(v, x) : fmin(v, x);
  }
  return v;
}

double cs_study_scen_min(const csStudy *s, int a) { return scen_extreme(s, a, -1); }
double cs_study_scen_max(const csStudy *s, int a) { return scen_extreme(s, a, 1); }

csStatus cs_study_scenario_model(const csStudy *st, int k, const double *x, csModel *m, csError *err) {
  if (k < 0 || k >= st->nscen) return cs_error_set(err, CS_ERR_ARG, "", "no scenario %d", k);
  csModel *b = malloc(sizeof *b);
  if (!b) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  cs_model_copy(b, st->base);
  csStatus s = CS_OK;
  for (int a = 0; s == CS_OK && a < st->nscen_axes; a++)
    s = cs_param_set_value(b, st->scen_axis[a].param, st->scen_point[(size_t)k * st->nscen_axes + a], err);
  if (s == CS_OK) s = with_variables(st, b, x, m, err);
  free(b);
  return s;
}

csStatus cs_study_record_model(const csStudy *st, int r, const double *x, csModel *m, csError *err) {
  return with_variables(st, st->record[r].model, x, m, err);
}

unsigned long long cs_study_fingerprint(const csStudy *st) {
  /* FNV-1a over the base model's parameters and tables, and the points */
  unsigned long long h = cs_param_hash(st->base, CS_FNV_OFFSET);
  h = cs_fnv1a(h, st->point, sizeof(double) * (size_t)st->npoints * (size_t)(st->naxes ? st->naxes : 1));
  h = cs_fnv1a_word(h, (unsigned long long)st->nvariants);
  h = cs_fnv1a_word(h, (unsigned long long)st->timeseries);
  if (st->nscen > 0) /* a tune's scenarios (none: the fingerprint as before) */
    h = cs_fnv1a(h, st->scen_point, sizeof(double) * (size_t)st->nscen * (size_t)st->nscen_axes);
  return h;
}
