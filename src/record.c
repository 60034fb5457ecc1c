/* record.c - the measured records of a fit: the [data] and [data.NAME]
 * sections, each record's data file, input, channels, noise, window and
 * own settings, and the noise a channel shows in its data alone. */
#include "study_impl.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_files.h"
#include "cs_timeseries.h"

/* the keys of a record's section as written (the rest are settings) */
typedef struct {
  char file[300], channels[256], weights[256], noise[256], input[32], model[300];
  int fline, cline, wline, nline, iline, mline, sline, eline;
  int rig;
  int nset;
  const csIniEntry *set[128];  /* registry settings of this record */
} record_keys;

static const char *const KIND_NAMES[] = {"crane", "steady", "velocity", "displacement", "spring", "force"};

const char *cs_record_kind_name(int kind) {
  return kind >= 0 && kind <= CS_REC_RIG_FORCE ? KIND_NAMES[kind] : "?";
}

void cs_record_free(csRecord *r) {
  cs_table_free(&r->data);
  free(r->row);
  free(r->t);
  if (r->model) cs_model_release(r->model);
  free(r->model);
  memset(r, 0, sizeof *r);
}

/* ---- the section ------------------------------------------------------------------ */

/* "data.NAME.key": the full name of a key for messages */
static void key_name(const csRecord *r, const char *key, char *buf, size_t n) {
  snprintf(buf, n, "%s%s.%s", strcmp(r->name, "data") == 0 ? "" : "data.", r->name, key);
}

static csStatus text_key(char *dst, size_t n, int *line, const csIniEntry *e) {
  snprintf(dst, n, "%.*s", (int)n - 1, e->value);
  *line = e->line;
  return CS_OK;
}

static csStatus parse_key(csStudy *st, csRecord *r, const csIniEntry *e, record_keys *k, csError *err) {
  char full[200];
  key_name(r, e->key, full, sizeof full);
  const char *v = e->value;
  if (strcmp(e->key, "file") == 0) return text_key(k->file, sizeof k->file, &k->fline, e);
  if (strcmp(e->key, "channels") == 0) return text_key(k->channels, sizeof k->channels, &k->cline, e);
  if (strcmp(e->key, "weights") == 0) return text_key(k->weights, sizeof k->weights, &k->wline, e);
  if (strcmp(e->key, "noise") == 0) return text_key(k->noise, sizeof k->noise, &k->nline, e);
  if (strcmp(e->key, "input") == 0) return text_key(k->input, sizeof k->input, &k->iline, e);
  if (strcmp(e->key, "model") == 0) return text_key(k->model, sizeof k->model, &k->mline, e);
  if (strcmp(e->key, "t_start") == 0) return k->sline = e->line, cs_study_number(st, e, &r->t_start, err);
  if (strcmp(e->key, "t_end") == 0) return k->eline = e->line, cs_study_number(st, e, &r->t_end, err);
  if (strcmp(e->key, "t_shift") == 0) return cs_study_number(st, e, &r->t_shift, err);
  if (strcmp(e->key, "weight") == 0) {
    csStatus s = cs_study_number(st, e, &r->weight, err);
    if (s == CS_OK && !(r->weight >= 0))
      return cs_study_fail(err, st, e->line, full, CS_ERR_BOUNDS, "a record's weight is a number >= 0");
    return s;
  }
  if (strcmp(e->key, "target") == 0) {
    if (strcmp(v, "rig") == 0) k->rig = 1;
    else if (strcmp(v, "crane") != 0) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "target is crane or rig");
    return CS_OK;
  }
  if (strcmp(e->key, "role") == 0) {
    if (strcmp(v, "validate") == 0) r->role = CS_ROLE_VALIDATE;
    else if (strcmp(v, "fit") != 0) return cs_study_fail(err, st, e->line, full, CS_ERR_PARSE, "role is fit or validate");
    return CS_OK;
  }
  if (cs_param_find(e->key)) { /* a setting of this record's model */
    if (k->nset == (int)(sizeof k->set / sizeof *k->set))
      return cs_study_fail(err, st, e->line, full, CS_ERR_INVALID, "too many settings in one record");
    k->set[k->nset++] = e;
    return CS_OK;
  }
  const char *sug = cs_param_suggest(e->key);
  return cs_study_fail(err, st, e->line, full, CS_ERR_UNKNOWN_KEY,
                       "neither a data key (target, input, file, channels, noise, weights, t_start, t_end, "
                       "t_shift, role, weight, model) nor a parameter%s%s%s",
                       sug ? " (did you mean '" : "", sug ? sug : "", sug ? "'?)" : "");
}

/* ---- the kind of record ------------------------------------------------------------- */

static int col(const csRecord *r, const char *name) { return cs_table_col(&r->data, name); }

/* the kind from input = ..., or from the columns (rig: (v, F) steady,
 * (t, v, F) velocity, (t, x, F) displacement) */
static csStatus record_kind(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  char full[200];
  key_name(r, "input", full, sizeof full);
  if (!k->rig) {
    if (k->input[0]) return cs_study_fail(err, st, k->iline, full, CS_ERR_INVALID, "input = ... is for target = rig");
    r->kind = CS_REC_CRANE;
    return CS_OK;
  }
  if (k->input[0]) {
    int i = 1;
    while (i <= CS_REC_RIG_FORCE && strcmp(KIND_NAMES[i], k->input) != 0) i++;
    if (i > CS_REC_RIG_FORCE)
      return cs_study_fail(err, st, k->iline, full, CS_ERR_PARSE, "input is velocity, displacement, steady, spring or force");
    r->kind = i;
    return CS_OK;
  }
  int t = col(r, "t") >= 0, v = col(r, "v") >= 0, x = col(r, "x") >= 0, F = col(r, "F") >= 0;
  r->kind = !F ? -1 : !t && v ? CS_REC_RIG_STEADY : t && v ? CS_REC_RIG_VELOCITY : t && x ? CS_REC_RIG_DISPLACEMENT : -1;
  if (r->kind < 0) {
    key_name(r, "file", full, sizeof full);
    return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID,
                         "rig data are (v, F), (t, v, F) or (t, x, F); for a simulated mass say input = spring or force");
  }
  return CS_OK;
}

/* the columns a kind needs: t (all but steady) and its input */
static csStatus kind_columns(csStudy *st, csRecord *r, const record_keys *k, const char *path, csError *err) {
  static const char *const input[] = {NULL, "v", "v", "x", NULL, "u"};
  char full[200];
  key_name(r, "file", full, sizeof full);
  r->t_col = col(r, "t");
  if (r->kind != CS_REC_RIG_STEADY && r->t_col < 0)
    return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID, "%.300s has no column t (a %s record needs it)", path,
                         cs_record_kind_name(r->kind));
  const char *in = input[r->kind];
  r->in_col = in ? col(r, in) : -1;
  if (in && r->in_col < 0)
    return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID, "%.300s has no column %s (the input of a %s record)",
                         path, in, cs_record_kind_name(r->kind));
  return CS_OK;
}

/* ---- channels, noise ------------------------------------------------------------------ */

/* the simulated counterpart of a channel: a time-series column, or a rig output */
static int channel_sim(const csRecord *r, const char *name) {
  if (r->kind == CS_REC_CRANE) {
    int c = cs_ts_find(name);
    return c >= 1 ? c : -1; /* not t itself */
  }
  static const char *const rig[] = {"F", "x", "v", "u"};
  int c = 0;
  while (c < 4 && strcmp(rig[c], name) != 0) c++;
  if (c == 4) return -1;
  int imposed = r->kind == CS_REC_RIG_STEADY || r->kind == CS_REC_RIG_VELOCITY || r->kind == CS_REC_RIG_DISPLACEMENT;
  if (imposed) return c == CS_RIG_F ? c : -1;
  if (r->kind == CS_REC_RIG_FORCE && c == CS_RIG_U) return -1;
  return c == CS_RIG_F ? -1 : c;
}

static const char *channel_hint(const csRecord *r) {
  switch (r->kind) {
    case CS_REC_CRANE: return "a time-series column (psi2, xl, tdr2, ...: cranesim columns lists them)";
    case CS_REC_RIG_SPRING: return "x, v or u (the spring force)";
    case CS_REC_RIG_FORCE: return "x or v";
    default: return "F (the friction force)";
  }
}

static csStatus add_channel(csStudy *st, csRecord *r, const record_keys *k, const char *name, const char *path,
                            csError *err) {
  char full[200];
  key_name(r, "channels", full, sizeof full);
  if (r->nch == CS_MAX_CHANNELS) return cs_study_fail(err, st, k->cline, full, CS_ERR_INVALID, "16 channels at most");
  csChannel *c = &r->ch[r->nch];
  snprintf(c->name, sizeof c->name, "%.47s", name);
  c->col = col(r, name);
  if (c->col < 0)
    return cs_study_fail(err, st, k->cline, full, CS_ERR_INVALID, "channel '%.40s' is not a column of %.300s", name, path);
  c->sim = channel_sim(r, name);
  if (c->sim < 0)
    return cs_study_fail(err, st, k->cline, full, CS_ERR_INVALID, "channel '%.40s': a %s record's channels are %s", name,
                         cs_record_kind_name(r->kind), channel_hint(r));
  for (int i = 0; i < r->nch; i++)
    if (strcmp(r->ch[i].name, name) == 0)
      return cs_study_fail(err, st, k->cline, full, CS_ERR_INVALID, "channel '%.40s' named twice", name);
  r->nch++;
  return CS_OK;
}

static csStatus parse_channels(csStudy *st, csRecord *r, record_keys *k, const char *path, csError *err) {
  char full[200];
  key_name(r, "channels", full, sizeof full);
  if (!k->channels[0] && r->kind != CS_REC_CRANE && r->kind <= CS_REC_RIG_DISPLACEMENT) snprintf(k->channels, sizeof k->channels, "F");
  if (!k->channels[0]) return cs_study_fail(err, st, r->line, full, CS_ERR_INVALID, "name the channels to fit");
  char *save;
  for (char *t = strtok_r(k->channels, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
    cs_study_trim(t);
    csStatus s = add_channel(st, r, k, t, path, err);
    if (s != CS_OK) return s;
  }
  return CS_OK;
}

/* "a, b, c": one positive (noise) or non-negative (weights) number per channel */
static csStatus per_channel(csStudy *st, csRecord *r, const char *text, int line, const char *key, double *v,
                            int positive, csError *err) {
  char full[200], buf[256], *save;
  key_name(r, key, full, sizeof full);
  snprintf(buf, sizeof buf, "%s", text);
  int n = 0;
  for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save), n++) {
    char *end;
    double w = strtod(t, &end);
    while (isspace((unsigned char)*end)) end++;
    if (n >= r->nch || end == t || *end || !isfinite(w) || (positive ? !(w > 0) : !(w >= 0)))
      return cs_study_fail(err, st, line, full, CS_ERR_PARSE, "one %s number per channel (%d channels)",
                           positive ? "positive" : "non-negative", r->nch);
    v[n] = w;
  }
  if (n != r->nch)
    return cs_study_fail(err, st, line, full, CS_ERR_PARSE, "one number per channel: %d given, %d channels", n, r->nch);
  return CS_OK;
}

/* each channel's noise: given (noise =), from weights = (1/noise), or
 * estimated from the data */
static csStatus channel_noise(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  double v[CS_MAX_CHANNELS];
  char full[200];
  key_name(r, "noise", full, sizeof full);
  if (k->noise[0] && k->weights[0])
    return cs_study_fail(err, st, k->wline, full, CS_ERR_INVALID, "give noise = or weights =, not both");
  csStatus s = CS_OK;
  if (k->noise[0] && (s = per_channel(st, r, k->noise, k->nline, "noise", v, 1, err)) == CS_OK)
    for (int c = 0; c < r->nch; c++) r->ch[c].noise = v[c], r->ch[c].source = CS_NOISE_GIVEN;
  if (k->weights[0] && (s = per_channel(st, r, k->weights, k->wline, "weights", v, 0, err)) == CS_OK)
    for (int c = 0; c < r->nch; c++) r->ch[c].noise = v[c] > 0 ? 1.0 / v[c] : INFINITY, r->ch[c].source = CS_NOISE_WEIGHTS;
  if (s != CS_OK || k->noise[0] || k->weights[0]) return s;
  for (int c = 0; c < r->nch; c++) {
    r->ch[c].noise = cs_record_noise_estimate(r, c);
    r->ch[c].source = CS_NOISE_DATA;
  }
  return CS_OK;
}

/* ---- the rows, the window ------------------------------------------------------------------ */

/* the time (or for a steady record the speed) of data row i */
static double row_time(const csRecord *r, int i) {
  return r->kind == CS_REC_RIG_STEADY ? cs_table_at(&r->data, i, r->in_col)
                                      : cs_table_at(&r->data, i, r->t_col) + r->t_shift;
}

/* an error in the data file itself: its path and line */
static csStatus at_data(csError *err, const csStudy *st, const char *path, int line, const char *key, csStatus code,
                        const char *msg) {
  cs_study_fail(err, st, line, key, code, "%s", msg);
  if (err) snprintf(err->file, sizeof err->file, "%s", path);
  return code;
}

/* times increase, inputs are complete */
static csStatus check_rows(csStudy *st, csRecord *r, const char *path, csError *err) {
  const csTable *D = &r->data;
  char msg[300];
  for (int i = 0; i < D->nrows; i++) {
    if (r->t_col >= 0 && isnan(cs_table_at(D, i, r->t_col)))
      return at_data(err, st, path, D->line[i], "t", CS_ERR_INVALID, "a time is missing");
    if (r->in_col >= 0 && isnan(cs_table_at(D, i, r->in_col))) {
      snprintf(msg, sizeof msg, "the input %s is missing (a %s record needs it at every sample)", D->name[r->in_col],
               cs_record_kind_name(r->kind));
      return at_data(err, st, path, D->line[i], D->name[r->in_col], CS_ERR_INVALID, msg);
    }
    if (r->t_col >= 0 && i > 0 && !(cs_table_at(D, i, r->t_col) > cs_table_at(D, i - 1, r->t_col))) {
      snprintf(msg, sizeof msg, "the times t must increase (%g after %g)", cs_table_at(D, i, r->t_col),
               cs_table_at(D, i - 1, r->t_col));
      return at_data(err, st, path, D->line[i], "t", CS_ERR_INVALID, msg);
    }
  }
  return CS_OK;
}

static csStatus select_window(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  char full[200];
  int line = k->sline ? k->sline : k->eline ? k->eline : r->line; /* the window's line */
  key_name(r, k->sline || !k->eline ? "t_start" : "t_end", full, sizeof full);
  if (!(r->t_start <= r->t_end))
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "the window is reversed: t_start = %g > t_end = %g",
                         r->t_start, r->t_end);
  const csTable *D = &r->data;
  r->row = malloc(sizeof(int) * (size_t)D->nrows);
  r->t = malloc(sizeof(double) * (size_t)D->nrows);
  if (!r->row || !r->t) return cs_study_fail(err, st, r->line, full, CS_ERR_NOMEM, "out of memory");
  for (int i = 0; i < D->nrows; i++) {
    double t = row_time(r, i);
    if (r->kind != CS_REC_RIG_STEADY && (t < r->t_start || t > r->t_end)) continue;
    r->row[r->nrows] = i;
    r->t[r->nrows++] = t;
  }
  if (r->nrows == 0)
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "record %s: no sample in the window [%g, %g] s", r->name,
                         r->t_start, r->t_end);
  r->nres = 0;
  for (int c = 0; c < r->nch; c++) {
    r->ch[c].missing = 0;
    for (int i = 0; i < r->nrows; i++) r->ch[c].missing += isnan(cs_record_value(r, c, i));
    r->nres += r->nrows - r->ch[c].missing;
  }
  if (r->nres == 0)
    return cs_study_fail(err, st, r->line, full, CS_ERR_INVALID, "record %s: every sample in the window is missing", r->name);
  return CS_OK;
}

/* ---- the record's model and its span -------------------------------------------------------- */

/* two registry parameters that set a field in common */
static int overlap(const csParamInfo *a, const csParamInfo *b) {
  for (int i = 0; i < a->count; i++)
    for (int j = 0; j < b->count; j++)
      if (a->offset + (size_t)i * a->stride == b->offset + (size_t)j * b->stride) return 1;
  return 0;
}

static csStatus record_model(csStudy *st, csRecord *r, const csIni *ini, const record_keys *k, csError *err) {
  r->model = malloc(sizeof *r->model);
  if (!r->model) return cs_study_fail(err, st, r->line, r->name, CS_ERR_NOMEM, "out of memory");
  cs_model_copy(r->model, st->base);
  if (k->model[0]) { /* a model file of this record's own, then its settings */
    char path[600];
    cs_study_path(st, k->model, path, sizeof path);
    csStatus s = cs_config_load(r->model, path, err);
    if (s != CS_OK) return s;
  }
  for (int i = 0; i < k->nset; i++) {
    const csIniEntry *e = k->set[i];
    const csParamInfo *p = cs_param_find(e->key);
    for (int v = 0; v < st->nvars; v++)
      if (overlap(p, st->var[v].param))
        return cs_study_fail(err, st, e->line, e->key, CS_ERR_INVALID,
                             "record %s sets %s, which the fit varies (%s): a record cannot fix a fitted parameter",
                             r->name, e->key, st->var[v].param->name);
    csStatus s = cs_config_apply_as(r->model, ini, e, e->key, err);
    if (s != CS_OK) return s;
  }
  csModel m;
  cs_model_copy(&m, r->model);
  return cs_model_finalize(&m, err) == CS_OK ? CS_OK : cs_study_place(err, st, r->line, err ? err->code : CS_ERR_INVALID);
}

/* the simulated span: a crane record its sim.duration, which must cover
 * the window; a rig record its data */
static csStatus record_span(csStudy *st, csRecord *r, csError *err) {
  double last = r->t[r->nrows - 1];
  if (r->kind == CS_REC_CRANE) {
    r->duration = r->model->duration;
    if (last > r->duration * (1 + 1e-12))
      return cs_study_fail(err, st, r->line, "sim.duration", CS_ERR_INVALID,
                           "record %s runs to t = %g s, beyond its simulation (sim.duration = %g s): set sim.duration "
                           "(in its section or in [sim]) or t_end", r->name, last, r->duration);
    if (r->t[0] < 0)
      return cs_study_fail(err, st, r->line, "t_shift", CS_ERR_INVALID,
                           "record %s starts at t = %g s, before the simulation: shift it with t_shift", r->name, r->t[0]);
  } else if (r->kind != CS_REC_RIG_STEADY) {
    const csTable *D = &r->data;
    r->duration = cs_table_at(D, D->nrows - 1, r->t_col) + r->t_shift;
    if (r->kind == CS_REC_RIG_SPRING && cs_table_at(D, 0, r->t_col) + r->t_shift < 0)
      return cs_study_fail(err, st, r->line, "t_shift", CS_ERR_INVALID,
                           "record %s: a spring pull starts at t = 0, and its data start before (t = %g s)", r->name,
                           cs_table_at(D, 0, r->t_col) + r->t_shift);
  }
  return CS_OK;
}

/* ---- one record ------------------------------------------------------------------------------ */

static csStatus parse_record(csStudy *st, const csIni *ini, const char *section, csRecord *r, csError *err) {
  record_keys k;
  memset(&k, 0, sizeof k);
  snprintf(r->name, sizeof r->name, "%.47s", strcmp(section, "data") == 0 ? "data" : section + 5);
  r->weight = 1.0;
  r->t_start = -INFINITY;
  r->t_end = INFINITY;
  r->t_col = r->in_col = -1;
  csStatus s = CS_OK;
  for (int i = 0; i < ini->n && s == CS_OK; i++)
    if (strcmp(ini->e[i].section, section) == 0) {
      if (!r->line) r->line = ini->e[i].line;
      s = parse_key(st, r, &ini->e[i], &k, err);
    }
  char full[200], path[600];
  key_name(r, "file", full, sizeof full);
  if (s == CS_OK && !k.file[0])
    s = cs_study_fail(err, st, r->line, full, CS_ERR_INVALID, "a record needs file = measured.csv");
  if (s != CS_OK) return s;
  cs_study_path(st, k.file, path, sizeof path);
  csCsvOptions o = {0, 1, 0, 2, "the data file"};
  if ((s = cs_csv_read(path, CS_LIMIT_DATA, &o, &r->data, err)) != CS_OK) return s;
  if (s == CS_OK) s = record_kind(st, r, &k, err);
  if (s == CS_OK) s = kind_columns(st, r, &k, path, err);
  if (s == CS_OK) s = check_rows(st, r, path, err);
  if (s == CS_OK) s = parse_channels(st, r, &k, path, err);
  if (s == CS_OK) s = select_window(st, r, &k, err);
  if (s == CS_OK) s = channel_noise(st, r, &k, err);
  if (s == CS_OK) s = record_model(st, r, ini, &k, err);
  if (s == CS_OK) s = record_span(st, r, err);
  return s;
}

csStatus cs_study_parse_data(csStudy *st, const csIni *ini, csError *err) {
  /* the record sections in the order of the file */
  char seen[CS_MAX_RECORDS][64];
  int n = 0;
  for (int i = 0; i < ini->n; i++) {
    const char *sec = ini->e[i].section;
    if (strcmp(sec, "data") != 0 && strncmp(sec, "data.", 5) != 0) continue;
    int known = 0;
    for (int k = 0; k < n; k++) known |= strcmp(seen[k], sec) == 0;
    if (known) continue;
    if (n == CS_MAX_RECORDS) return cs_study_fail(err, st, ini->e[i].line, sec, CS_ERR_INVALID, "32 records at most");
    if ((strcmp(sec, "data") != 0 && strlen(sec) <= 5) || strlen(sec) >= 48)
      return cs_study_fail(err, st, ini->e[i].line, sec, CS_ERR_PARSE, "a record section is [data] or [data.NAME]");
    snprintf(seen[n++], sizeof seen[0], "%s", sec);
  }
  if (n == 0) return cs_study_fail(err, st, 0, "data.file", CS_ERR_INVALID, "a fit needs [data] file = measured.csv");
  st->record = calloc((size_t)n, sizeof *st->record);
  if (!st->record) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  for (int k = 0; k < n; k++) {
    st->nrecords = k + 1;
    csStatus s = parse_record(st, ini, seen[k], &st->record[k], err);
    if (s != CS_OK) return s;
  }
  int fit = 0;
  for (int k = 0; k < n; k++) fit += st->record[k].role == CS_ROLE_FIT && st->record[k].weight > 0;
  if (!fit) return cs_study_fail(err, st, 0, "data", CS_ERR_INVALID, "every record is role = validate (or weight 0): nothing to fit");
  return CS_OK;
}

/* ---- the noise in the data alone ----------------------------------------------------------------- */

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double cs_record_noise_estimate(const csRecord *r, int c) {
  /* the samples present, in the order of time (or speed) */
  int n = 0;
  double *t = malloc(sizeof(double) * (size_t)r->nrows), *y = malloc(sizeof(double) * (size_t)r->nrows);
  double *e = malloc(sizeof(double) * (size_t)r->nrows), big = 0;
  for (int i = 0; t && y && e && i < r->nrows; i++) {
    double v = cs_record_value(r, c, i);
    if (isnan(v)) continue;
    t[n] = r->t[i];
    y[n++] = v;
    big = fmax(big, fabs(v));
  }
  /* a steady table need not be ordered: sort it by speed */
  if (r->kind == CS_REC_RIG_STEADY && n > 1) {
    for (int i = 1; i < n; i++)
      for (int j = i; j > 0 && t[j] < t[j - 1]; j--) {
        double a = t[j], b = y[j];
        t[j] = t[j - 1], y[j] = y[j - 1];
        t[j - 1] = a, y[j - 1] = b;
      }
  }
  /* the departure of each sample from the line through its neighbours,
   * divided by its standard deviation for unit noise: sqrt(1 + a^2 + b^2) */
  int m = 0;
  for (int i = 1; i + 1 < n; i++) {
    double h = t[i + 1] - t[i - 1];
    if (!(h > 0)) continue;
    double a = (t[i + 1] - t[i]) / h, b = (t[i] - t[i - 1]) / h;
    e[m++] = (y[i] - a * y[i - 1] - b * y[i + 1]) / sqrt(1 + a * a + b * b);
  }
  double sigma = 0;
  if (m >= 3) {
    double med = median(e, m);
    for (int i = 0; i < m; i++) e[i] = fabs(e[i] - med);
    sigma = 1.4826 * median(e, m);
  }
  free(t);
  free(y);
  free(e);
  /* noise-free data: a floor far below the signal, so that weights stay finite */
  double floor_ = 1e-9 * (big > 0 ? big : 1.0);
  return sigma > floor_ ? sigma : floor_;
}
