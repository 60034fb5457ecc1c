/* study_optim.c - the optimisation sections of a tune or fit study:
 * [variables], [objective], [constraints] and [optimize] (NLopt's
 * algorithm names are checked here). */
#include "study_impl.h"

#include <ctype.h>
#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_metrics.h"
#include "cs_params.h"

/* ---- [variables] NAME = start, lo, hi[, log] -------------------------------- */

static csStatus variable_param(csStudy *st, const csIniEntry *e, csVariable *v, csError *err) {
  v->line = e->line;
  v->param = cs_param_find(e->key);
  if (v->param && v->param->type == CS_PARAM_REAL) return CS_OK;
  if (v->param)
    return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "a variable must be a real parameter");
  const char *sug = cs_param_suggest(e->key);
  return cs_study_fail(err, st, e->line, e->key, CS_ERR_UNKNOWN_KEY, "unknown parameter%s%s%s",
                       sug ? " (did you mean '" : "", sug ? sug : "", sug ? "'?)" : "");
}

static csStatus parse_variable(csStudy *st, const csIniEntry *e, csVariable *v, csError *err) {
  csStatus s = variable_param(st, e, v, err);
  if (s != CS_OK) return s;
  char buf[256], *tok[5], *save;
  int n = 0;
  snprintf(buf, sizeof buf, "%s", e->value);
  for (char *t = strtok_r(buf, ",", &save); t && n < 5; t = strtok_r(NULL, ",", &save)) {
    tok[n++] = t;
    cs_study_trim(t);
  }
  if (n == 4 && strcmp(tok[3], "log") == 0) v->log = 1;
  else if (n != 3) return cs_study_fail(err, st, e->line, e->key, CS_ERR_PARSE, "expected start, lo, hi[, log]");
  double vals[3];
  for (int k = 0; k < 3; k++)
    if ((s = cs_study_param_value(v->param, tok[k], &vals[k], err)) != CS_OK)
      return cs_study_place(err, st, e->line, s);
  v->start = vals[0];
  v->lo = vals[1];
  v->hi = vals[2];
  if (!(v->lo < v->hi)) return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "empty bounds: need lo < hi");
  if (!(v->start >= v->lo && v->start <= v->hi))
    return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "the start lies outside [lo, hi]");
  if (v->log && !(v->lo > 0)) return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "a log scale needs lo > 0");
  for (int k = 0; k < st->nvars; k++)
    if (st->var[k].param == v->param) return cs_study_fail(err, st, e->line, e->key, CS_ERR_PARSE, "a variable given twice");
  return CS_OK;
}

static csStatus parse_variables(csStudy *st, const csIni *ini, csError *err) {
  for (int i = 0; i < ini->n; i++) {
    const csIniEntry *e = &ini->e[i];
    if (strcmp(e->section, "variables") != 0) continue;
    if (st->nvars == CS_MAX_VARS) return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "40 variables at most");
    csStatus s = parse_variable(st, e, &st->var[st->nvars], err);
    if (s != CS_OK) return s;
    st->nvars++;
  }
  if (st->nvars == 0) return cs_study_fail(err, st, 0, "variables", CS_ERR_INVALID, "a tune or fit needs [variables]");
  return CS_OK;
}

/* ---- [objective] METRIC = weight; [constraints] METRIC = <= | >= LIMIT ------ */

static const char *metric_name_at(int i) { return cs_metric_info(i)->name; }

static csStatus metric_of(csStudy *st, const csIniEntry *e, int *k, csError *err) {
  *k = cs_metric_find(e->key);
  if (*k >= 0) return CS_OK;
  const char *sug = cs_nearest_name(e->key, CS_METRIC_COUNT, metric_name_at);
  char full[200];
  cs_ini_name(e, full, sizeof full);
  if (sug)
    return cs_study_fail(err, st, e->line, full, CS_ERR_UNKNOWN_KEY, "unknown metric (did you mean '%s'? `cranesim "
                         "metrics` lists them)", sug);
  return cs_study_fail(err, st, e->line, full, CS_ERR_UNKNOWN_KEY,
                       "unknown metric (`cranesim metrics` lists the metrics of metrics.csv: max_sway, residual_sway, "
                       "tdr2_peak, ...)");
}

static csStatus parse_constraint(csStudy *st, const csIniEntry *e, int k, csError *err) {
  const char *v = e->value;
  while (isspace((unsigned char)*v)) v++;
  int upper = strncmp(v, "<=", 2) == 0, lower = strncmp(v, ">=", 2) == 0;
  char *end;
  double lim = strtod(v + 2, &end);
  while (isspace((unsigned char)*end)) end++;
  if ((!upper && !lower) || end == v + 2 || *end || !isfinite(lim))
    return cs_study_fail(err, st, e->line, e->key, CS_ERR_PARSE, "expected '<= LIMIT' or '>= LIMIT'");
  st->con[st->ncons++] = (csConstraint){k, upper, lim, e->line};
  return CS_OK;
}

/* METRIC = weight[, max | mean | quantile(q)] */
static csStatus parse_term(csStudy *st, const csIniEntry *e, int k, csError *err) {
  char full[200];
  cs_ini_name(e, full, sizeof full);
  const char *v = e->value;
  char *end;
  double w = strtod(v, &end);
  if (end == v || !isfinite(w)) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "expected a number");
  while (isspace((unsigned char)*end)) end++;
  csTerm t = {k, w, CS_AGG_MEAN, 0.0};
  if (*end == ',') {
    char word[64];
    snprintf(word, sizeof word, "%s", end + 1);
    cs_study_trim(word);
    char *qe = NULL;
    double q = strncmp(word, "quantile(", 9) == 0 ? strtod(word + 9, &qe) : -1;
    if (qe) while (isspace((unsigned char)*qe)) qe++;
    if (strcmp(word, "max") == 0) {
      t.agg = CS_AGG_MAX;
    } else if (strcmp(word, "mean") == 0) {
      t.agg = CS_AGG_MEAN;
    } else if (qe && qe != word + 9 && strcmp(qe, ")") == 0 && q >= 0 && q <= 1) {
      t.agg = CS_AGG_QUANTILE;
      t.q = q;
    } else {
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE,
                           "'%s': expected weight[, max | mean | quantile(q)] with 0 <= q <= 1", e->value);
    }
  } else if (*end) {
    return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "expected weight[, max | mean | quantile(q)]");
  }
  st->term[st->nterms++] = t;
  return CS_OK;
}

static csStatus parse_objective(csStudy *st, const csIni *ini, csError *err) {
  for (int i = 0; i < ini->n; i++) {
    const csIniEntry *e = &ini->e[i];
    int obj = strcmp(e->section, "objective") == 0, con = strcmp(e->section, "constraints") == 0;
    if (!obj && !con) continue;
    if ((obj ? st->nterms : st->ncons) == CS_MAX_TERMS)
      return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID, "16 terms at most");
    int k;
    csStatus s = metric_of(st, e, &k, err);
    if (s == CS_OK && obj) {
      s = parse_term(st, e, k, err);
    } else if (s == CS_OK) {
      s = parse_constraint(st, e, k, err);
    }
    if (s != CS_OK) return s;
  }
  if (st->kind == CS_KIND_TUNE && st->nterms == 0)
    return cs_study_fail(err, st, 0, "objective", CS_ERR_INVALID, "a tune needs [objective] METRIC = weight lines");
  return CS_OK;
}

/* ---- [optimize] ---------------------------------------------------------------- */

/* algorithm = NAME or local = NAME (lsq, or an NLopt name) */
static csStatus parse_algorithm(csStudy *st, const csIniEntry *e, const char *full, int local, csError *err) {
  const char *name = strncmp(e->value, "NLOPT_", 6) == 0 ? e->value + 6 : e->value;
  if (strcmp(name, "lsq") == 0) {
    if (local || st->kind != CS_KIND_FIT)
      return cs_study_fail(err, st, e->line, full, CS_ERR_INVALID,
                           "lsq (least squares) is the algorithm of a fit, not a polish or a tune");
    st->opt.lsq = 1;
    return CS_OK;
  }
  int a = (int)nlopt_algorithm_from_string(name);
  if (a < 0 || a >= NLOPT_NUM_ALGORITHMS)
    return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE,
                         "unknown algorithm: lsq (a fit's least squares) or an NLopt name (LN_COBYLA, LN_BOBYQA, "
                         "LN_SBPLX, LN_NELDERMEAD, GN_CRS2_LM, GN_ISRES, GN_DIRECT_L, ...)");
  if (local) st->opt.local = a;
  else st->opt.algorithm = a, st->opt.lsq = 0;
  if (local && name[0] == 'G')
    return cs_study_fail(err, st, e->line, full, CS_ERR_INVALID, "the polish must be a local (L...) algorithm");
  if (name[1] == 'D')
    return cs_study_fail(err, st, e->line, full, CS_ERR_INVALID,
                         "gradient-based (GD_/LD_) algorithms need derivatives the simulation does not give");
  return CS_OK;
}

/* horizons = f1, f2, ...: a fit first over the first f1 of each record's
 * window, then f2, ..., then the whole (1 may end the list) */
static csStatus parse_horizons(csStudy *st, const csIniEntry *e, const char *full, csError *err) {
  csOptimSpec *o = &st->opt;
  o->nhorizons = 0;
  o->horizons_given = 1;
  const char *p = e->value;
  for (;;) {
    char *end;
    while (isspace((unsigned char)*p)) p++;
    double f = strtod(p, &end);
    if (end == p)
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "expected fractions of the records' windows: 0.3, 1");
    p = end;
    while (isspace((unsigned char)*p)) p++;
    int last = *p == '\0';
    if (!(f > 0 && f <= 1) || (f == 1 && !last))
      return cs_study_fail(err, st, e->line, full, CS_ERR_BOUNDS, "each fraction in (0, 1], 1 only at the end");
    if (o->nhorizons > 0 && !(f > o->horizon[o->nhorizons - 1]))
      return cs_study_fail(err, st, e->line, full, CS_ERR_INVALID, "the fractions must increase");
    if (f < 1) {
      if (o->nhorizons == (int)(sizeof o->horizon / sizeof o->horizon[0]))
        return cs_study_fail(err, st, e->line, full, CS_ERR_BOUNDS, "at most 8 stages");
      o->horizon[o->nhorizons++] = f;
    }
    if (last) break;
    if (*p != ',') return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "fractions are separated by commas");
    p++;
  }
  return CS_OK;
}

static csStatus parse_optimize_key(csStudy *st, const csIniEntry *e, csError *err) {
  csOptimSpec *o = &st->opt;
  char full[200];
  cs_ini_name(e, full, sizeof full);
  const char *k = e->key;
  if (strcmp(k, "algorithm") == 0 || strcmp(k, "local") == 0)
    return parse_algorithm(st, e, full, strcmp(k, "local") == 0, err);
  double v;
  if (strcmp(k, "starts") == 0 && strcmp(e->value, "auto") == 0) {
    o->starts_auto = 2; /* given */
    return CS_OK;
  }
  if (strcmp(k, "maxeval") == 0 || strcmp(k, "starts") == 0) {
    csStatus s = cs_study_number(st, e, &v, err);
    if (s == CS_OK && !(v >= 1 && v <= 1e7 && v == floor(v)))
      s = cs_study_fail(err, st, e->line, full, CS_ERR_BOUNDS, "a whole number from 1 to 1e7");
    if (s == CS_OK && strcmp(k, "maxeval") == 0) o->maxeval = (int)v, o->maxeval_given = 1;
    else if (s == CS_OK) o->starts = (int)v, o->starts_auto = -1; /* -1: a number given */
    return s;
  }
  if (strcmp(k, "maxtime") == 0 || strcmp(k, "xtol_rel") == 0 || strcmp(k, "ftol_rel") == 0) {
    csStatus s = cs_study_number(st, e, &v, err);
    if (s == CS_OK && !(v >= 0)) s = cs_study_fail(err, st, e->line, full, CS_ERR_BOUNDS, "must not be negative");
    if (s != CS_OK) return s;
    if (strcmp(k, "maxtime") == 0) o->maxtime = v;
    else if (strcmp(k, "xtol_rel") == 0) o->xtol_rel = v;
    else o->ftol_rel = v;
    return CS_OK;
  }
  if (strcmp(k, "horizons") == 0) return parse_horizons(st, e, full, err);
  if (strcmp(k, "init") == 0) {
    static const char *const modes[] = {"auto", "inverse", "given"};
    for (int m = 0; m < 3; m++)
      if (strcmp(e->value, modes[m]) == 0) {
        o->init = m;
        return CS_OK;
      }
    return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "'%s' is not one of auto, inverse, given", e->value);
  }
  if (strcmp(k, "seed") == 0) {
    char *end;
    st->seed = strtoull(e->value, &end, 10);
    if (*end || e->value[0] == '-' || !e->value[0])
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "seed is a whole number >= 0");
    return CS_OK;
  }
  return cs_study_fail(err, st, e->line, full, CS_ERR_UNKNOWN_KEY,
                       "unknown optimize key (algorithm, local, maxeval, maxtime, xtol_rel, ftol_rel, starts, horizons, init, "
                       "seed)");
}

/* constraints need an algorithm that handles them */
static csStatus check_constrained(csStudy *st, csError *err) {
  const csOptimSpec *o = &st->opt;
  nlopt_algorithm a = (nlopt_algorithm)o->algorithm;
  int ok = a == NLOPT_LN_COBYLA || a == NLOPT_GN_ISRES || a == NLOPT_LN_AUGLAG || a == NLOPT_GN_AGS || a == NLOPT_AUGLAG;
  if (!ok)
    return cs_study_fail(err, st, 0, "optimize.algorithm", CS_ERR_INVALID,
                         "constraints need an algorithm that handles them: LN_COBYLA or GN_ISRES");
  if (o->local >= 0 && o->local != NLOPT_LN_COBYLA)
    return cs_study_fail(err, st, 0, "optimize.local", CS_ERR_INVALID, "with constraints the polish must be LN_COBYLA");
  return CS_OK;
}

static csStatus parse_optimize(csStudy *st, const csIni *ini, csError *err) {
  csOptimSpec *o = &st->opt;
  o->algorithm = -1;
  o->local = -1;
  o->maxeval = -1; /* the default below, once the algorithm is known */
  o->xtol_rel = CS_OPT_XTOL_DEFAULT;
  o->ftol_rel = CS_OPT_FTOL_DEFAULT;
  o->starts = 1;
  for (int i = 0; i < ini->n; i++) {
    if (strcmp(ini->e[i].section, "optimize") != 0) continue;
    csStatus s = parse_optimize_key(st, &ini->e[i], err);
    if (s != CS_OK) return s;
  }
  if (o->algorithm < 0 && !o->lsq) { /* the defaults: a fit least squares, a tune BOBYQA (COBYLA with constraints) */
    o->lsq = st->kind == CS_KIND_FIT && st->ncons == 0;
    o->algorithm = st->ncons > 0 ? NLOPT_LN_COBYLA : NLOPT_LN_BOBYQA;
  }
  if (o->lsq && o->algorithm < 0) o->algorithm = NLOPT_LN_BOBYQA;
  if (o->starts_auto == 2 && !o->lsq)
    return cs_study_fail(err, st, 0, "optimize.starts", CS_ERR_INVALID,
                         "starts = auto runs the starts of a least-squares fit one after another: give a number for "
                         "%s", st->kind == CS_KIND_FIT ? "an NLopt algorithm" : "a tune");
  /* a least-squares fit's default is auto; elsewhere one start */
  o->starts_auto = o->starts_auto == 2 || (o->starts_auto == 0 && o->lsq && st->kind == CS_KIND_FIT);
  if (o->starts_auto) o->starts = CS_STARTS_AUTO;
  /* least squares: CS_LSQ_STEPS steps of n + 1 evaluations (a spring pull
   * from its data start needs about 110); NLopt 200 evaluations */
  if (o->maxeval < 0) o->maxeval = o->lsq ? CS_LSQ_STEPS * (st->nvars + 1) : 200;
  if (o->lsq && o->maxeval < st->nvars + 1) { /* one step is the point and a difference column per variable */
    int line = 0;
    for (int i = 0; i < ini->n; i++)
      if (strcmp(ini->e[i].section, "optimize") == 0 && strcmp(ini->e[i].key, "maxeval") == 0) line = ini->e[i].line;
    return cs_study_fail(err, st, line, "optimize.maxeval", CS_ERR_BOUNDS,
                         "maxeval = %d is less than one step of least squares: a step takes n + 1 = %d evaluations "
                         "(the point and a difference column for each of the %d variables), so at least %d",
                         o->maxeval, st->nvars + 1, st->nvars, st->nvars + 1);
  }
  if (o->init == CS_INIT_INVERSE && st->kind != CS_KIND_FIT)
    return cs_study_fail(err, st, 0, "optimize.init", CS_ERR_INVALID, "init = inverse is the start of a fit from its data");
  if (o->lsq && st->ncons > 0)
    return cs_study_fail(err, st, 0, "optimize.algorithm", CS_ERR_INVALID, "a fit has no constraints");
  if (o->nhorizons > 0 && !o->lsq)
    return cs_study_fail(err, st, 0, "optimize.horizons", CS_ERR_INVALID,
                         "horizons are stages of a least-squares fit (algorithm = lsq)");
  return st->ncons > 0 ? check_constrained(st, err) : CS_OK;
}

csStatus cs_study_parse_optim(csStudy *st, const csIni *ini, csError *err) {
  csStatus s = parse_variables(st, ini, err);
  if (s == CS_OK) s = parse_objective(st, ini, err);
  if (s == CS_OK) s = parse_optimize(st, ini, err);
  return s;
}
