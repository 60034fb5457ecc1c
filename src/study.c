/* study.c - study files: [study], [sweep] and model overrides; expansion of
 * the sweep into points (grid, zip, Latin hypercube, uniform random). */
#include "cs_study.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "cs_metrics.h"
#include "cs_output.h"
#include "cs_rng.h"

/* ---- parsing helpers ----------------------------------------------------- */

static csStatus at(csError *err, const csStudy *st, int line, const char *key,
                   csStatus code, const char *msg) {
  cs_error_set(err, code, key, "%s", msg);
  if (err) {
    snprintf(err->file, sizeof err->file, "%s", st->file);
    err->line = line;
  }
  return code;
}

static void trim(char *s) {
  char *b = s;
  while (isspace((unsigned char)*b)) b++;
  memmove(s, b, strlen(b) + 1);
  for (int n = (int)strlen(s); n > 0 && isspace((unsigned char)s[n - 1]); n--) s[n - 1] = '\0';
}

/* value text -> number through the registry (units, bounds, enums) */
static csStatus param_value(const csParamInfo *p, const char *text, double *v,
                            csError *err) {
  static _Thread_local csModel scratch;
  cs_model_default(&scratch);
  char t[128];
  snprintf(t, sizeof t, "%s", text);
  trim(t);
  csStatus st = cs_param_set(&scratch, p->name, t, err);
  if (st == CS_OK) *v = cs_param_get(&scratch, p);
  return st;
}

/* "fn(a, b[, n])" -> fn and its arguments; returns the argument count */
static int call_args(const char *value, char *fn, int fnsize, char args[3][96]) {
  const char *open = strchr(value, '('), *close = strrchr(value, ')');
  if (!open || !close || close < open) return -1;
  snprintf(fn, (size_t)fnsize, "%.*s", (int)(open - value), value);
  trim(fn);
  char inner[300];
  snprintf(inner, sizeof inner, "%.*s", (int)(close - open - 1), open + 1);
  int n = 0;
  char *save, *tok = strtok_r(inner, ",", &save);
  while (tok && n < 3) {
    snprintf(args[n], 96, "%s", tok);
    trim(args[n++]);
    tok = strtok_r(NULL, ",", &save);
  }
  return tok ? 4 : n;
}

static csStatus parse_axis(csStudy *st, const csIniEntry *e, csAxis *ax, csError *err) {
  char name[200];
  snprintf(name, sizeof name, "%s", e->key);
  ax->param = cs_param_find(name);
  ax->line = e->line;
  if (!ax->param) {
    const char *sug = cs_param_suggest(name);
    char msg[300];
    snprintf(msg, sizeof msg, "unknown parameter to sweep%s%s%s", sug ? " (did you mean '" : "",
             sug ? sug : "", sug ? "'?)" : "");
    return at(err, st, e->line, name, CS_ERR_UNKNOWN_KEY, msg);
  }
  if (ax->param->type == CS_PARAM_FILE)
    return at(err, st, e->line, name, CS_ERR_INVALID, "a table cannot be swept");
  char fn[32], args[3][96];
  int na = call_args(e->value, fn, sizeof fn, args);
  csStatus s;
  if (na >= 0) {
    int lin = strcmp(fn, "linspace") == 0, lgs = strcmp(fn, "logspace") == 0;
    int rng = strcmp(fn, "range") == 0, lgr = strcmp(fn, "logrange") == 0;
    if (!lin && !lgs && !rng && !lgr)
      return at(err, st, e->line, name, CS_ERR_PARSE,
                "unknown function: use linspace(a, b, n), logspace(a, b, n), "
                "range(a, b) or logrange(a, b)");
    if (ax->param->type != CS_PARAM_REAL)
      return at(err, st, e->line, name, CS_ERR_INVALID,
                "ranges need a real parameter; list the values instead");
    if (na != ((lin || lgs) ? 3 : 2))
      return at(err, st, e->line, name, CS_ERR_PARSE,
                (lin || lgs) ? "expected 3 arguments (a, b, n)" : "expected 2 arguments (a, b)");
    double a, b;
    if ((s = param_value(ax->param, args[0], &a, err)) != CS_OK ||
        (s = param_value(ax->param, args[1], &b, err)) != CS_OK) {
      if (err) { snprintf(err->file, sizeof err->file, "%s", st->file); err->line = e->line; }
      return s;
    }
    if ((lgs || lgr) && !(a > 0 && b > 0))
      return at(err, st, e->line, name, CS_ERR_INVALID, "a log scale needs positive bounds");
    if (rng || lgr) {
      if (!(b > a)) return at(err, st, e->line, name, CS_ERR_INVALID, "empty range: need a < b");
      ax->sampled = 1;
      ax->log = lgr;
      ax->lo = a;
      ax->hi = b;
      return CS_OK;
    }
    char *end;
    long n = strtol(args[2], &end, 10);
    if (*end || n < 1 || n > 100000)
      return at(err, st, e->line, name, CS_ERR_PARSE, "n must be a whole number from 1 to 100000");
    ax->n = (int)n;
    ax->values = malloc(sizeof(double) * (size_t)n);
    if (!ax->values) return at(err, st, e->line, name, CS_ERR_NOMEM, "out of memory");
    for (int i = 0; i < n; i++) {
      double f = n == 1 ? 0.0 : (double)i / (double)(n - 1);
      ax->values[i] = lgs ? a * pow(b / a, f) : a + (b - a) * f;
      if (i == n - 1) ax->values[i] = b; /* exactly the end point */
    }
    return CS_OK;
  }
  /* a list */
  char buf[256];
  snprintf(buf, sizeof buf, "%s", e->value);
  int count = 1;
  for (char *c = buf; *c; c++) count += *c == ',';
  ax->values = malloc(sizeof(double) * (size_t)count);
  if (!ax->values) return at(err, st, e->line, name, CS_ERR_NOMEM, "out of memory");
  char *save, *tok = strtok_r(buf, ",", &save);
  while (tok) {
    if ((s = param_value(ax->param, tok, &ax->values[ax->n], err)) != CS_OK) {
      if (err) { snprintf(err->file, sizeof err->file, "%s", st->file); err->line = e->line; }
      return s;
    }
    ax->n++;
    tok = strtok_r(NULL, ",", &save);
  }
  if (ax->n == 0) return at(err, st, e->line, name, CS_ERR_PARSE, "no values");
  return CS_OK;
}

/* ---- expansion ------------------------------------------------------------ */

static csStatus expand(csStudy *st, int sweep_line, csError *err) {
  int na = st->naxes;
  long np = 1;
  if (st->mode == CS_SWEEP_GRID || st->mode == CS_SWEEP_ZIP) {
    for (int a = 0; a < na; a++)
      if (st->axis[a].sampled)
        return at(err, st, st->axis[a].line, st->axis[a].param->name, CS_ERR_INVALID,
                  "range() and logrange() are for mode = lhs or random; "
                  "use linspace() or logspace() in a grid or zip");
    if (st->mode == CS_SWEEP_GRID) {
      for (int a = 0; a < na; a++) {
        np *= st->axis[a].n;
        if (np > 10000000) return at(err, st, sweep_line, "sweep", CS_ERR_INVALID, "more than 1e7 cases");
      }
    } else if (na > 0) {
      np = st->axis[0].n;
      for (int a = 1; a < na; a++)
        if (st->axis[a].n != np) {
          char msg[200];
          snprintf(msg, sizeof msg, "mode = zip needs lists of equal length (%d here, %ld before)",
                   st->axis[a].n, np);
          return at(err, st, st->axis[a].line, st->axis[a].param->name, CS_ERR_INVALID, msg);
        }
    }
  } else {
    for (int a = 0; a < na; a++)
      if (!st->axis[a].sampled)
        return at(err, st, st->axis[a].line, st->axis[a].param->name, CS_ERR_INVALID,
                  "mode = lhs or random samples ranges: write range(a, b) or logrange(a, b)");
    if (st->samples < 1)
      return at(err, st, sweep_line, "sweep.samples", CS_ERR_INVALID, "lhs and random need samples >= 1");
    np = st->samples;
  }
  st->npoints = (int)np;
  st->point = calloc((size_t)np * (size_t)(na ? na : 1), sizeof(double));
  if (!st->point) return at(err, st, sweep_line, "sweep", CS_ERR_NOMEM, "out of memory");
  unsigned long long rng = st->seed;
  for (int a = 0; a < na; a++) {
    const csAxis *ax = &st->axis[a];
    if (st->mode == CS_SWEEP_GRID) {
      long inner = 1; /* the first axis varies slowest */
      for (int b = a + 1; b < na; b++) inner *= st->axis[b].n;
      for (long p = 0; p < np; p++) st->point[p * na + a] = ax->values[(p / inner) % ax->n];
    } else if (st->mode == CS_SWEEP_ZIP) {
      for (long p = 0; p < np; p++) st->point[p * na + a] = ax->values[p];
    } else {
      /* lhs: one sample in each of np strata, strata shuffled per axis */
      int *perm = malloc(sizeof(int) * (size_t)np);
      if (!perm) return at(err, st, sweep_line, "sweep", CS_ERR_NOMEM, "out of memory");
      for (long p = 0; p < np; p++) perm[p] = (int)p;
      for (long p = np - 1; p > 0; p--) {
        long q = (long)(cs_rng_next(&rng) % (unsigned long long)(p + 1));
        int t = perm[p]; perm[p] = perm[q]; perm[q] = t;
      }
      for (long p = 0; p < np; p++) {
        double u = cs_rng_uniform(&rng);
        double f = st->mode == CS_SWEEP_LHS ? (perm[p] + u) / (double)np : u;
        st->point[p * na + a] = ax->log ? ax->lo * pow(ax->hi / ax->lo, f)
                                        : ax->lo + (ax->hi - ax->lo) * f;
      }
      free(perm);
    }
  }
  return CS_OK;
}

/* ---- loading ---------------------------------------------------------------- */

static int is_model_section(const char *section) {
  static const char *const own[] = {"study", "sweep", "optimize", "variables",
                                     "objective", "constraints", "data"};
  for (size_t i = 0; i < sizeof own / sizeof *own; i++)
    if (strcmp(section, own[i]) == 0) return 0;
  return 1;
}

/* ---- tune and fit sections ------------------------------------------------ */

static int metric_or_error(csStudy *st, const csIniEntry *e, csError *err, csStatus *s) {
  int k = cs_metric_find(e->key);
  if (k < 0) {
    char msg[200];
    snprintf(msg, sizeof msg, "unknown metric (the metrics of metrics.csv: max_sway, "
             "residual_sway, tdr2_peak, ...)");
    *s = at(err, st, e->line, e->key, CS_ERR_UNKNOWN_KEY, msg);
  }
  return k;
}

static csStatus number(csStudy *st, const csIniEntry *e, double *v, csError *err) {
  char *end;
  *v = strtod(e->value, &end);
  while (isspace((unsigned char)*end)) end++;
  if (end == e->value || *end || !isfinite(*v)) {
    char full[200];
    cs_ini_name(e, full, sizeof full);
    return at(err, st, e->line, full, CS_ERR_PARSE, "expected a number");
  }
  return CS_OK;
}

static csStatus parse_optimize(csStudy *st, const csIni *ini, csError *err) {
  csOptimSpec *o = &st->opt;
  o->algorithm = -1;
  o->local = -1;
  o->maxeval = 200;
  o->xtol_rel = 1e-4;
  o->ftol_rel = 1e-8;
  o->starts = 1;
  csStatus s = CS_OK;
  for (int i = 0; i < ini->n && s == CS_OK; i++) {
    const csIniEntry *e = &ini->e[i];
    char full[200];
    cs_ini_name(e, full, sizeof full);
    if (strcmp(e->section, "optimize") != 0) continue;
    if (strcmp(e->key, "algorithm") == 0 || strcmp(e->key, "local") == 0) {
      const char *name = strncmp(e->value, "NLOPT_", 6) == 0 ? e->value + 6 : e->value;
      int a = (int)nlopt_algorithm_from_string(name);
      if (a < 0 || a >= NLOPT_NUM_ALGORITHMS)
        s = at(err, st, e->line, full, CS_ERR_PARSE,
               "unknown NLopt algorithm (for example LN_COBYLA, LN_BOBYQA, LN_SBPLX, "
               "LN_NELDERMEAD, GN_CRS2_LM, GN_ISRES, GN_DIRECT_L)");
      else if (e->key[0] == 'a') o->algorithm = a;
      else o->local = a;
      if (s == CS_OK && e->key[0] == 'l' && name[0] == 'G')
        s = at(err, st, e->line, full, CS_ERR_INVALID, "the polish must be a local (L...) algorithm");
      if (s == CS_OK && name[1] == 'D')
        s = at(err, st, e->line, full, CS_ERR_INVALID,
               "gradient-based (GD_/LD_) algorithms need derivatives the simulation does not give");
    } else if (strcmp(e->key, "maxeval") == 0 || strcmp(e->key, "starts") == 0) {
      double v;
      if ((s = number(st, e, &v, err)) == CS_OK && !(v >= 1 && v <= 1e7 && v == floor(v)))
        s = at(err, st, e->line, full, CS_ERR_BOUNDS, "a whole number from 1 to 1e7");
      if (e->key[0] == 'm') o->maxeval = (int)v;
      else o->starts = (int)v;
    } else if (strcmp(e->key, "maxtime") == 0 || strcmp(e->key, "xtol_rel") == 0 ||
               strcmp(e->key, "ftol_rel") == 0) {
      double v;
      if ((s = number(st, e, &v, err)) == CS_OK && !(v >= 0))
        s = at(err, st, e->line, full, CS_ERR_BOUNDS, "must not be negative");
      if (e->key[0] == 'm') o->maxtime = v;
      else if (e->key[0] == 'x') o->xtol_rel = v;
      else o->ftol_rel = v;
    } else if (strcmp(e->key, "seed") == 0) {
      char *end;
      st->seed = strtoull(e->value, &end, 10);
      if (*end || e->value[0] == '-' || !e->value[0])
        s = at(err, st, e->line, full, CS_ERR_PARSE, "seed is a whole number >= 0");
    } else {
      s = at(err, st, e->line, full, CS_ERR_UNKNOWN_KEY,
             "unknown optimize key (algorithm, local, maxeval, maxtime, xtol_rel, ftol_rel, starts, seed)");
    }
  }
  if (s == CS_OK && o->algorithm < 0)
    o->algorithm = st->ncons > 0 ? NLOPT_LN_COBYLA : NLOPT_LN_BOBYQA;
  if (s == CS_OK && st->ncons > 0) {
    nlopt_algorithm a = (nlopt_algorithm)o->algorithm;
    int ok = a == NLOPT_LN_COBYLA || a == NLOPT_GN_ISRES || a == NLOPT_LN_AUGLAG ||
             a == NLOPT_GN_AGS || a == NLOPT_AUGLAG;
    if (!ok)
      s = at(err, st, 0, "optimize.algorithm", CS_ERR_INVALID,
             "constraints need an algorithm that handles them: LN_COBYLA or GN_ISRES");
    if (s == CS_OK && o->local >= 0 && o->local != NLOPT_LN_COBYLA)
      s = at(err, st, 0, "optimize.local", CS_ERR_INVALID, "with constraints the polish must be LN_COBYLA");
  }
  return s;
}

static csStatus parse_variables(csStudy *st, const csIni *ini, csError *err) {
  csStatus s = CS_OK;
  for (int i = 0; i < ini->n && s == CS_OK; i++) {
    const csIniEntry *e = &ini->e[i];
    if (strcmp(e->section, "variables") != 0) continue;
    if (st->nvars == CS_MAX_VARS) return at(err, st, e->line, e->key, CS_ERR_INVALID, "16 variables at most");
    csVariable *v = &st->var[st->nvars];
    v->line = e->line;
    v->param = cs_param_find(e->key);
    if (!v->param || v->param->type != CS_PARAM_REAL) {
      const char *sug = cs_param_suggest(e->key);
      char msg[300];
      snprintf(msg, sizeof msg, "%s%s%s%s", v->param ? "a variable must be a real parameter" : "unknown parameter",
               sug && !v->param ? " (did you mean '" : "", sug && !v->param ? sug : "", sug && !v->param ? "'?)" : "");
      return at(err, st, e->line, e->key, v->param ? CS_ERR_INVALID : CS_ERR_UNKNOWN_KEY, msg);
    }
    char buf[256], *tok[5], *save;
    int n = 0;
    snprintf(buf, sizeof buf, "%s", e->value);
    for (char *t = strtok_r(buf, ",", &save); t && n < 5; t = strtok_r(NULL, ",", &save)) {
      tok[n++] = t;
      trim(t);
    }
    if (n == 4 && strcmp(tok[3], "log") == 0) v->log = 1;
    else if (n != 3)
      return at(err, st, e->line, e->key, CS_ERR_PARSE, "expected start, lo, hi[, log]");
    double vals[3];
    for (int k = 0; k < 3; k++)
      if ((s = param_value(v->param, tok[k], &vals[k], err)) != CS_OK) {
        if (err) { snprintf(err->file, sizeof err->file, "%s", st->file); err->line = e->line; }
        return s;
      }
    v->start = vals[0];
    v->lo = vals[1];
    v->hi = vals[2];
    if (!(v->lo < v->hi)) return at(err, st, e->line, e->key, CS_ERR_INVALID, "empty bounds: need lo < hi");
    if (!(v->start >= v->lo && v->start <= v->hi))
      return at(err, st, e->line, e->key, CS_ERR_INVALID, "the start lies outside [lo, hi]");
    if (v->log && !(v->lo > 0)) return at(err, st, e->line, e->key, CS_ERR_INVALID, "a log scale needs lo > 0");
    for (int k = 0; k < st->nvars; k++)
      if (st->var[k].param == v->param) return at(err, st, e->line, e->key, CS_ERR_PARSE, "a variable given twice");
    st->nvars++;
  }
  if (st->nvars == 0) return at(err, st, 0, "variables", CS_ERR_INVALID, "a tune or fit needs [variables]");
  return CS_OK;
}

static csStatus parse_objective(csStudy *st, const csIni *ini, csError *err) {
  csStatus s = CS_OK;
  for (int i = 0; i < ini->n && s == CS_OK; i++) {
    const csIniEntry *e = &ini->e[i];
    int obj = strcmp(e->section, "objective") == 0, con = strcmp(e->section, "constraints") == 0;
    if (!obj && !con) continue;
    if ((obj ? st->nterms : st->ncons) == CS_MAX_TERMS)
      return at(err, st, e->line, e->key, CS_ERR_INVALID, "16 terms at most");
    int k = metric_or_error(st, e, err, &s);
    if (s != CS_OK) return s;
    if (obj) {
      double w;
      if ((s = number(st, e, &w, err)) != CS_OK) return s;
      st->term[st->nterms++] = (csTerm){k, w};
    } else {
      const char *v = e->value;
      while (isspace((unsigned char)*v)) v++;
      int upper = strncmp(v, "<=", 2) == 0, lower = strncmp(v, ">=", 2) == 0;
      char *end;
      double lim = strtod(v + 2, &end);
      while (isspace((unsigned char)*end)) end++;
      if ((!upper && !lower) || end == v + 2 || *end || !isfinite(lim))
        return at(err, st, e->line, e->key, CS_ERR_PARSE, "expected '<= LIMIT' or '>= LIMIT'");
      st->con[st->ncons++] = (csConstraint){k, upper, lim, e->line};
    }
  }
  if (st->kindc == CS_KIND_TUNE && st->nterms == 0)
    return at(err, st, 0, "objective", CS_ERR_INVALID, "a tune needs [objective] METRIC = weight lines");
  return CS_OK;
}

static csStatus parse_data(csStudy *st, const csIni *ini, const char *path, csError *err) {
  csFitSpec *f = &st->fit;
  char file[300] = "", channels[256] = "", weights[256] = "";
  int fline = 0, cline = 0, wline = 0;
  f->t_start = -INFINITY;
  f->t_end = INFINITY;
  f->t_col = f->v_col = f->x_col = -1;
  csStatus s = CS_OK;
  int rig = 0;
  for (int i = 0; i < ini->n && s == CS_OK; i++) {
    const csIniEntry *e = &ini->e[i];
    if (strcmp(e->section, "data") != 0) continue;
    char full[200];
    cs_ini_name(e, full, sizeof full);
    if (strcmp(e->key, "file") == 0) { snprintf(file, sizeof file, "%s", e->value); fline = e->line; }
    else if (strcmp(e->key, "channels") == 0) { snprintf(channels, sizeof channels, "%s", e->value); cline = e->line; }
    else if (strcmp(e->key, "weights") == 0) { snprintf(weights, sizeof weights, "%s", e->value); wline = e->line; }
    else if (strcmp(e->key, "t_start") == 0) s = number(st, e, &f->t_start, err);
    else if (strcmp(e->key, "t_end") == 0) s = number(st, e, &f->t_end, err);
    else if (strcmp(e->key, "target") == 0) {
      if (strcmp(e->value, "rig") == 0) rig = 1;
      else if (strcmp(e->value, "crane") != 0) s = at(err, st, e->line, full, CS_ERR_PARSE, "target is crane or rig");
    } else s = at(err, st, e->line, full, CS_ERR_UNKNOWN_KEY,
                  "unknown data key (target, file, channels, weights, t_start, t_end)");
  }
  if (s != CS_OK) return s;
  if (!file[0]) return at(err, st, 0, "data.file", CS_ERR_INVALID, "a fit needs [data] file = measured.csv");
  char dp[600];
  const char *slash = strrchr(path, '/');
  if (file[0] == '/' || !slash) snprintf(dp, sizeof dp, "%s", file);
  else snprintf(dp, sizeof dp, "%.*s/%s", (int)(slash - path), path, file);
  if ((s = cs_table_read(dp, &f->data, err)) != CS_OK) return s;
  f->t_col = cs_table_col(&f->data, "t");
  f->v_col = cs_table_col(&f->data, "v");
  f->x_col = cs_table_col(&f->data, "x");
  if (rig) {
    if (cs_table_col(&f->data, "F") < 0)
      return at(err, st, fline, "data.file", CS_ERR_INVALID, "rig data need a column F");
    f->target = f->t_col < 0 && f->v_col >= 0 ? CS_FIT_RIG_STEADY
                : f->t_col >= 0 && f->v_col >= 0 ? CS_FIT_RIG_VELOCITY
                : f->t_col >= 0 && f->x_col >= 0 ? CS_FIT_RIG_DISPLACEMENT : -1;
    if (f->target < 0)
      return at(err, st, fline, "data.file", CS_ERR_INVALID,
                "rig data are (v, F), (t, v, F) or (t, x, F)");
    if (!channels[0]) snprintf(channels, sizeof channels, "F");
  } else {
    f->target = CS_FIT_CRANE;
    if (f->t_col < 0) return at(err, st, fline, "data.file", CS_ERR_INVALID, "crane data need a column t");
  }
  if (f->t_col >= 0)
    for (int r = 1; r < f->data.nrows; r++)
      if (!(f->data.v[r * f->data.ncols + f->t_col] > f->data.v[(r - 1) * f->data.ncols + f->t_col]))
        return at(err, st, fline, "data.file", CS_ERR_INVALID, "the times t must increase");
  if (!channels[0]) return at(err, st, 0, "data.channels", CS_ERR_INVALID, "name the channels to fit");
  char *save;
  for (char *t = strtok_r(channels, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
    trim(t);
    if (f->nch == CS_MAX_CHANNELS) return at(err, st, cline, "data.channels", CS_ERR_INVALID, "16 channels at most");
    int dc = cs_table_col(&f->data, t), sc = 0;
    char msg[300];
    if (dc < 0) {
      snprintf(msg, sizeof msg, "channel '%.40s' is not a column of %.200s", t, dp);
      return at(err, st, cline, "data.channels", CS_ERR_INVALID, msg);
    }
    if (!rig) {
      sc = -1;
      for (int c = 1; c < cs_ts_columns(); c++)
        if (strcmp(cs_ts_column(c), t) == 0) sc = c;
      if (sc < 0) {
        snprintf(msg, sizeof msg, "channel '%s' is not a time-series column (t, psi2, xl, tdr2, ...)", t);
        return at(err, st, cline, "data.channels", CS_ERR_INVALID, msg);
      }
    } else if (strcmp(t, "F") != 0) {
      return at(err, st, cline, "data.channels", CS_ERR_INVALID, "the rig's channel is F");
    }
    snprintf(f->ch_name[f->nch], 48, "%s", t);
    f->ch_data[f->nch] = dc;
    f->ch_sim[f->nch] = sc;
    /* default weight: 1 / the channel's standard deviation */
    double mean = 0, var = 0;
    for (int r = 0; r < f->data.nrows; r++) mean += f->data.v[r * f->data.ncols + dc];
    mean /= f->data.nrows;
    for (int r = 0; r < f->data.nrows; r++) {
      double d = f->data.v[r * f->data.ncols + dc] - mean;
      var += d * d;
    }
    var /= f->data.nrows;
    f->weight[f->nch] = var > 0 ? 1.0 / sqrt(var) : 1.0;
    f->nch++;
  }
  if (weights[0]) {
    int k = 0;
    for (char *t = strtok_r(weights, ",", &save); t; t = strtok_r(NULL, ",", &save), k++) {
      char *end;
      double w = strtod(t, &end);
      while (isspace((unsigned char)*end)) end++;
      if (k >= f->nch || end == t || *end || !(w >= 0) || !isfinite(w))
        return at(err, st, wline, "data.weights", CS_ERR_PARSE, "one weight >= 0 per channel");
      f->weight[k] = w;
    }
    if (k != f->nch) return at(err, st, wline, "data.weights", CS_ERR_PARSE, "one weight per channel");
  }
  return CS_OK;
}

static char *read_all(const char *path, long *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *buf = malloc((size_t)n + 1);
  if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
    free(buf);
    buf = NULL;
  }
  fclose(f);
  if (buf) buf[n] = '\0';
  *len = n;
  return buf;
}

csStatus cs_study_load(const char *path, csStudy **out, csError *err) {
  *out = NULL;
  csStudy *st = calloc(1, sizeof *st);
  if (!st) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  st->base = malloc(sizeof *st->base);
  if (!st->base) {
    free(st);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  snprintf(st->file, sizeof st->file, "%s", path);
  snprintf(st->kind, sizeof st->kind, "sweep");
  st->nvariants = 1;
  cs_model_default(st->base);
  csIni ini;
  csStatus s = cs_ini_read(path, &ini, err);
  if (s != CS_OK) {
    cs_study_free(st);
    return s;
  }
  st->text = read_all(path, &st->text_len);
  int sweep_line = 0, have_name = 0;
  const char *slash = strrchr(path, '/');

  /* [study] */
  for (int i = 0; i < ini.n && s == CS_OK; i++) {
    const csIniEntry *e = &ini.e[i];
    if (strcmp(e->section, "study") != 0) continue;
    char full[200];
    cs_ini_name(e, full, sizeof full);
    if (strcmp(e->key, "name") == 0) {
      int okname = e->value[0] != '\0' && strlen(e->value) < sizeof st->name;
      for (const char *c = e->value; *c; c++)
        okname &= isalnum((unsigned char)*c) || *c == '_' || *c == '-' || *c == '.';
      if (!okname) s = at(err, st, e->line, full, CS_ERR_PARSE, "a name of letters, digits, '_', '-', '.' (a folder name)");
      snprintf(st->name, sizeof st->name, "%.63s", e->value);
      have_name = 1;
    } else if (strcmp(e->key, "kind") == 0) {
      static const char *const kinds[] = {"sweep", "tune", "fit"};
      int k = 0;
      while (k < 3 && strcmp(kinds[k], e->value) != 0) k++;
      if (k == 3) s = at(err, st, e->line, full, CS_ERR_PARSE, "unknown kind: sweep, tune or fit");
      else {
        st->kindc = k;
        snprintf(st->kind, sizeof st->kind, "%s", kinds[k]);
      }
    } else if (strcmp(e->key, "description") == 0) {
      snprintf(st->description, sizeof st->description, "%s", e->value);
    } else if (strcmp(e->key, "model") == 0) {
      if (e->value[0] == '/' || !slash)
        snprintf(st->model_file, sizeof st->model_file, "%s", e->value);
      else
        snprintf(st->model_file, sizeof st->model_file, "%.*s/%s", (int)(slash - path), path, e->value);
    } else if (strcmp(e->key, "compare") == 0) {
      if (strcmp(e->value, "friction") == 0) st->compare_friction = 1;
      else if (strcmp(e->value, "none") != 0) s = at(err, st, e->line, full, CS_ERR_PARSE, "compare is none or friction");
    } else if (strcmp(e->key, "timeseries") == 0) {
      if (strcmp(e->value, "all") == 0) st->timeseries = 1;
      else if (strcmp(e->value, "none") != 0) s = at(err, st, e->line, full, CS_ERR_PARSE, "timeseries is none or all");
    } else {
      s = at(err, st, e->line, full, CS_ERR_UNKNOWN_KEY,
             "unknown study key (name, kind, description, model, compare, timeseries)");
    }
  }
  if (s == CS_OK && !have_name) s = at(err, st, 0, "study.name", CS_ERR_INVALID, "the study needs [study] name = ...");

  /* the base model: the model file, then the study's own sections */
  if (s == CS_OK && st->model_file[0]) s = cs_config_load(st->base, st->model_file, err);
  if (s == CS_OK) s = cs_config_apply(st->base, &ini, is_model_section, err);

  /* tune and fit */
  if (s == CS_OK && st->kindc != CS_KIND_SWEEP) {
    if (st->compare_friction)
      s = at(err, st, 0, "study.compare", CS_ERR_INVALID, "compare = friction is for sweeps");
    if (s == CS_OK) s = parse_variables(st, &ini, err);
    if (s == CS_OK) s = parse_objective(st, &ini, err);
    if (s == CS_OK) s = parse_optimize(st, &ini, err);
    if (s == CS_OK && st->kindc == CS_KIND_FIT) s = parse_data(st, &ini, path, err);
    for (int i = 0; s == CS_OK && i < ini.n; i++)
      if (strcmp(ini.e[i].section, "sweep") == 0)
        s = at(err, st, ini.e[i].line, "sweep", CS_ERR_INVALID, "a tune or fit has no [sweep]");
  } else if (s == CS_OK) {
    static const char *const opt_sections[] = {"optimize", "variables", "objective", "constraints", "data"};
    for (int i = 0; s == CS_OK && i < ini.n; i++)
      for (size_t k = 0; k < 5; k++)
        if (strcmp(ini.e[i].section, opt_sections[k]) == 0) {
          s = at(err, st, ini.e[i].line, ini.e[i].section, CS_ERR_INVALID,
                 "this section belongs to kind = tune or fit");
          break;
        }
  }

  /* [sweep] */
  for (int i = 0; i < ini.n && s == CS_OK; i++) {
    const csIniEntry *e = &ini.e[i];
    if (strcmp(e->section, "sweep") != 0) continue;
    if (!sweep_line) sweep_line = e->line;
    char full[200];
    cs_ini_name(e, full, sizeof full);
    if (strcmp(e->key, "mode") == 0) {
      static const char *const modes[] = {"grid", "zip", "lhs", "random"};
      int k = 0;
      while (k < 4 && strcmp(modes[k], e->value) != 0) k++;
      if (k == 4) s = at(err, st, e->line, full, CS_ERR_PARSE, "mode is grid, zip, lhs or random");
      st->mode = (csSweepMode)k;
    } else if (strcmp(e->key, "seed") == 0 || strcmp(e->key, "samples") == 0) {
      char *end;
      unsigned long long v = strtoull(e->value, &end, 10);
      if (*end || e->value[0] == '\0' || e->value[0] == '-' || (e->key[1] == 'a' && (v < 1 || v > 10000000)))
        s = at(err, st, e->line, full, CS_ERR_PARSE,
               e->key[1] == 'a' ? "samples is a whole number from 1 to 1e7" : "seed is a whole number >= 0");
      if (e->key[1] == 'e') st->seed = v;
      else st->samples = (int)v;
    } else {
      if (st->naxes == CS_MAX_AXES) {
        s = at(err, st, e->line, full, CS_ERR_INVALID, "too many swept parameters (16 at most)");
        break;
      }
      for (int a = 0; a < st->naxes; a++)
        if (strcmp(st->axis[a].param->name, e->key) == 0)
          s = at(err, st, e->line, e->key, CS_ERR_PARSE, "swept twice");
      if (s == CS_OK) s = parse_axis(st, e, &st->axis[st->naxes], err);
      if (s == CS_OK) st->naxes++;
      else free(st->axis[st->naxes].values); /* a half-parsed axis */
    }
  }
  if (s == CS_OK && st->compare_friction) {
    for (int a = 0; a < st->naxes; a++)
      if (strcmp(st->axis[a].param->name, "friction") == 0)
        s = at(err, st, st->axis[a].line, "friction", CS_ERR_INVALID,
               "compare = friction runs both variants: do not sweep friction as well");
    st->nvariants = 2;
  }
  if (s == CS_OK) s = expand(st, sweep_line, err);

  /* a tune or fit: the model at the start must be valid */
  if (s == CS_OK && st->kindc != CS_KIND_SWEEP) {
    csModel *m = malloc(sizeof *m);
    double x[CS_MAX_VARS];
    for (int k = 0; k < st->nvars; k++) x[k] = st->var[k].start;
    s = m ? cs_study_point_model(st, x, m, err) : cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    if (s != CS_OK && err) snprintf(err->file, sizeof err->file, "%s", st->file);
    free(m);
  }

  /* every case must make a valid model: check them all now */
  if (s == CS_OK && st->kindc == CS_KIND_SWEEP) {
    csModel *m = malloc(sizeof *m);
    if (!m) s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    for (int k = 0; s == CS_OK && k < cs_study_cases(st); k++) {
      s = cs_study_case_model(st, k, m, err);
      if (s != CS_OK && err) {
        char msg[600];
        snprintf(msg, sizeof msg, "%s (case %d)", err->msg, k);
        snprintf(err->msg, sizeof err->msg, "%.500s", msg);
        snprintf(err->file, sizeof err->file, "%s", st->file);
      }
    }
    free(m);
  }
  cs_ini_free(&ini);
  if (s != CS_OK) {
    cs_study_free(st);
    return s;
  }
  *out = st;
  return CS_OK;
}

void cs_study_free(csStudy *st) {
  if (!st) return;
  cs_table_free(&st->fit.data);
  for (int a = 0; a < st->naxes; a++) free(st->axis[a].values);
  free(st->point);
  free(st->base);
  free(st->text);
  free(st);
}

int cs_study_cases(const csStudy *st) { return st->npoints * st->nvariants; }

csStatus cs_study_case_model(const csStudy *st, int k, csModel *m, csError *err) {
  if (k < 0 || k >= cs_study_cases(st)) return cs_error_set(err, CS_ERR_ARG, "", "no case %d", k);
  *m = *st->base;
  int p = k / st->nvariants, v = k % st->nvariants;
  for (int a = 0; a < st->naxes; a++) {
    csStatus s = cs_param_set_value(m, st->axis[a].param, st->point[p * st->naxes + a], err);
    if (s != CS_OK) return s;
  }
  if (st->compare_friction) m->friction = v == 0;
  return cs_model_finalize(m, err);
}

csStatus cs_study_point_model(const csStudy *st, const double *x, csModel *m, csError *err) {
  *m = *st->base;
  for (int k = 0; k < st->nvars; k++) {
    csStatus s = cs_param_set_value(m, st->var[k].param, x[k], err);
    if (s != CS_OK) return s;
  }
  return cs_model_finalize(m, err);
}

unsigned long long cs_study_fingerprint(const csStudy *st) {
  /* FNV-1a over the base model's bytes and the points */
  unsigned long long h = 1469598103934665603ULL;
  const unsigned char *b = (const unsigned char *)st->base;
  for (size_t i = 0; i < sizeof *st->base; i++) h = (h ^ b[i]) * 1099511628211ULL;
  b = (const unsigned char *)st->point;
  for (size_t i = 0; i < sizeof(double) * (size_t)st->npoints * (size_t)(st->naxes ? st->naxes : 1); i++)
    h = (h ^ b[i]) * 1099511628211ULL;
  h = (h ^ (unsigned long long)st->nvariants) * 1099511628211ULL;
  h = (h ^ (unsigned long long)st->timeseries) * 1099511628211ULL;
  return h;
}
