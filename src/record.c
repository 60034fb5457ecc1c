/* record.c - the measured data of a fit: the [data] section, its data file
 * and channels, the window and the weights. */
#include "study_impl.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_files.h"
#include "cs_timeseries.h"

/* the keys of [data] as written */
typedef struct {
  char file[300], channels[256], weights[256];
  int fline, cline, wline;
  int rig;
} data_keys;

static csStatus parse_data_key(csStudy *st, const csIniEntry *e, data_keys *k, csError *err) {
  csFitSpec *f = &st->fit;
  char full[200];
  cs_ini_name(e, full, sizeof full);
  if (strcmp(e->key, "file") == 0) {
    snprintf(k->file, sizeof k->file, "%s", e->value);
    k->fline = e->line;
  } else if (strcmp(e->key, "channels") == 0) {
    snprintf(k->channels, sizeof k->channels, "%s", e->value);
    k->cline = e->line;
  } else if (strcmp(e->key, "weights") == 0) {
    snprintf(k->weights, sizeof k->weights, "%s", e->value);
    k->wline = e->line;
  } else if (strcmp(e->key, "t_start") == 0) {
    return cs_study_number(st, e, &f->t_start, err);
  } else if (strcmp(e->key, "t_end") == 0) {
    return cs_study_number(st, e, &f->t_end, err);
  } else if (strcmp(e->key, "target") == 0) {
    if (strcmp(e->value, "rig") == 0) k->rig = 1;
    else if (strcmp(e->value, "crane") != 0)
      return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "target is crane or rig");
  } else {
    return cs_study_fail(err, st, e->line, full, CS_ERR_UNKNOWN_KEY,
                         "unknown data key (target, file, channels, weights, t_start, t_end)");
  }
  return CS_OK;
}

/* the kind of record the columns make */
static csStatus record_kind(csStudy *st, const data_keys *k, csError *err) {
  csFitSpec *f = &st->fit;
  if (!k->rig) {
    f->target = CS_FIT_CRANE;
    if (f->t_col < 0) return cs_study_fail(err, st, k->fline, "data.file", CS_ERR_INVALID, "crane data need a column t");
    return CS_OK;
  }
  if (cs_table_col(&f->data, "F") < 0)
    return cs_study_fail(err, st, k->fline, "data.file", CS_ERR_INVALID, "rig data need a column F");
  f->target = f->t_col < 0 && f->v_col >= 0    ? CS_FIT_RIG_STEADY
              : f->t_col >= 0 && f->v_col >= 0 ? CS_FIT_RIG_VELOCITY
              : f->t_col >= 0 && f->x_col >= 0 ? CS_FIT_RIG_DISPLACEMENT
                                               : -1;
  if (f->target < 0)
    return cs_study_fail(err, st, k->fline, "data.file", CS_ERR_INVALID, "rig data are (v, F), (t, v, F) or (t, x, F)");
  return CS_OK;
}

/* 1 / the standard deviation of column c (1 when it is constant) */
static double inverse_spread(const csTable *t, int c) {
  double mean = 0, var = 0;
  for (int r = 0; r < t->nrows; r++) mean += cs_table_at(t, r, c);
  mean /= t->nrows;
  for (int r = 0; r < t->nrows; r++) {
    double d = cs_table_at(t, r, c) - mean;
    var += d * d;
  }
  var /= t->nrows;
  return var > 0 ? 1.0 / sqrt(var) : 1.0;
}

static csStatus add_channel(csStudy *st, const data_keys *k, const char *name, const char *path, csError *err) {
  csFitSpec *f = &st->fit;
  if (f->nch == CS_MAX_CHANNELS)
    return cs_study_fail(err, st, k->cline, "data.channels", CS_ERR_INVALID, "16 channels at most");
  int dc = cs_table_col(&f->data, name), sc = 0;
  if (dc < 0)
    return cs_study_fail(err, st, k->cline, "data.channels", CS_ERR_INVALID, "channel '%.40s' is not a column of %.200s",
                         name, path);
  if (!k->rig) {
    sc = cs_ts_find(name);
    if (sc < 1)
      return cs_study_fail(err, st, k->cline, "data.channels", CS_ERR_INVALID,
                           "channel '%s' is not a time-series column (t, psi2, xl, tdr2, ...)", name);
  } else if (strcmp(name, "F") != 0) {
    return cs_study_fail(err, st, k->cline, "data.channels", CS_ERR_INVALID, "the rig's channel is F");
  }
  snprintf(f->ch_name[f->nch], sizeof f->ch_name[0], "%s", name);
  f->ch_data[f->nch] = dc;
  f->ch_sim[f->nch] = sc;
  f->weight[f->nch] = inverse_spread(&f->data, dc); /* the default weight */
  f->nch++;
  return CS_OK;
}

static csStatus parse_weights(csStudy *st, const data_keys *k, csError *err) {
  csFitSpec *f = &st->fit;
  char buf[256], *save;
  snprintf(buf, sizeof buf, "%s", k->weights);
  int n = 0;
  for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save), n++) {
    char *end;
    double w = strtod(t, &end);
    while (isspace((unsigned char)*end)) end++;
    if (n >= f->nch || end == t || *end || !(w >= 0) || !isfinite(w))
      return cs_study_fail(err, st, k->wline, "data.weights", CS_ERR_PARSE, "one weight >= 0 per channel");
    f->weight[n] = w;
  }
  if (n != f->nch) return cs_study_fail(err, st, k->wline, "data.weights", CS_ERR_PARSE, "one weight per channel");
  return CS_OK;
}

/* the times of a series must increase */
static csStatus check_times(csStudy *st, const data_keys *k, csError *err) {
  const csFitSpec *f = &st->fit;
  if (f->t_col < 0) return CS_OK;
  for (int r = 1; r < f->data.nrows; r++)
    if (!(cs_table_at(&f->data, r, f->t_col) > cs_table_at(&f->data, r - 1, f->t_col)))
      return cs_study_fail(err, st, k->fline, "data.file", CS_ERR_INVALID, "the times t must increase");
  return CS_OK;
}

csStatus cs_study_parse_data(csStudy *st, const csIni *ini, csError *err) {
  csFitSpec *f = &st->fit;
  data_keys k = {0};
  f->t_start = -INFINITY;
  f->t_end = INFINITY;
  f->t_col = f->v_col = f->x_col = -1;
  csStatus s = CS_OK;
  for (int i = 0; i < ini->n && s == CS_OK; i++)
    if (strcmp(ini->e[i].section, "data") == 0) s = parse_data_key(st, &ini->e[i], &k, err);
  if (s != CS_OK) return s;
  if (!k.file[0]) return cs_study_fail(err, st, 0, "data.file", CS_ERR_INVALID, "a fit needs [data] file = measured.csv");
  char dp[600];
  cs_study_path(st, k.file, dp, sizeof dp);
  csCsvOptions o = {0, 0, 0, 2, "the data file"};
  if ((s = cs_csv_read(dp, CS_LIMIT_DATA, &o, &f->data, err)) != CS_OK) return s;
  f->t_col = cs_table_col(&f->data, "t");
  f->v_col = cs_table_col(&f->data, "v");
  f->x_col = cs_table_col(&f->data, "x");
  if ((s = record_kind(st, &k, err)) != CS_OK || (s = check_times(st, &k, err)) != CS_OK) return s;
  if (k.rig && !k.channels[0]) snprintf(k.channels, sizeof k.channels, "F");
  if (!k.channels[0]) return cs_study_fail(err, st, 0, "data.channels", CS_ERR_INVALID, "name the channels to fit");
  char *save;
  for (char *t = strtok_r(k.channels, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
    cs_study_trim(t);
    if ((s = add_channel(st, &k, t, dp, err)) != CS_OK) return s;
  }
  return k.weights[0] ? parse_weights(st, &k, err) : CS_OK;
}
