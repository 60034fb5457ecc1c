/* record.c - the measured records of a fit: the [data] and [data.NAME]
 * sections, the one table of record kinds (input, channels, settings
 * used), each record's data files on their own clocks, input, channels
 * with their scales and offsets, noise, window and own settings, and the
 * noise a channel shows in its data alone. */
#include "study_impl.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_files.h"
#include "cs_timeseries.h"

/* the keys of a record's section as written (the rest are settings) */
typedef struct {
  char file[1100], channels[256], weights[256], noise[256], input[32], model[300], shift[256], scale[512], offset[512];
  int fline, cline, wline, nline, iline, mline, sline, eline, tline, kline, oline;
  int rig;
  int nset;
  const csIniEntry *set[128];  /* registry settings of this record */
} record_keys;

/* ---- the kinds of record: one row each ------------------------------------------------ */

#define RIG_LUGRE "rig.sigma0 rig.sigma1 rig.sigma2 rig.fc rig.fs rig.vs"
#define RIG_STEP "rig.integrator rig.dt rig.rtol rig.atol"

/* rig.mass in an imposed-motion record: the inertia of the mass between
 * the drive and the force sensor */
static const csRecordKindInfo KINDS[CS_REC_NKINDS] = {
    [CS_REC_CRANE] = {.name = "crane", .timed = 1, .experiment = -1, .drifts = 1},
    [CS_REC_RIG_STEADY] = {.name = "steady", .input = "v", .experiment = -1, .channels = "F", .default_channels = "F",
                           .settings = "rig.sigma2 rig.fc rig.fs rig.vs"},
    [CS_REC_RIG_VELOCITY] = {.name = "velocity", .input = "v", .timed = 1, .experiment = CS_RIG_IMPOSED_V,
                             .channels = "F", .default_channels = "F", .settings = RIG_LUGRE " rig.mass " RIG_STEP},
    [CS_REC_RIG_DISPLACEMENT] = {.name = "displacement", .input = "x", .timed = 1, .experiment = CS_RIG_IMPOSED_X,
                                 .channels = "F", .default_channels = "F", .settings = RIG_LUGRE " rig.mass " RIG_STEP},
    [CS_REC_RIG_SPRING] = {.name = "spring", .timed = 1, .experiment = CS_RIG_PULLED, .drifts = 1, .channels = "x v u",
                           .settings = RIG_LUGRE " rig.mass rig.spring rig.pull_speed " RIG_STEP},
    [CS_REC_RIG_FORCE] = {.name = "force", .input = "u", .timed = 1, .experiment = CS_RIG_FORCED, .drifts = 1,
                          .channels = "x v", .settings = RIG_LUGRE " rig.mass " RIG_STEP},
};

const csRecordKindInfo *cs_record_kind(int kind) { return kind >= 0 && kind < CS_REC_NKINDS ? &KINDS[kind] : NULL; }

const char *cs_record_kind_name(int kind) { return kind >= 0 && kind < CS_REC_NKINDS ? KINDS[kind].name : "?"; }

/* 1 when `word` is one of the blank-separated words of list */
static int has_word(const char *list, const char *word) {
  size_t n = strlen(word);
  for (const char *p = list; p && *p;) {
    while (*p == ' ') p++;
    size_t m = strcspn(p, " ");
    if (m == n && strncmp(p, word, n) == 0) return 1;
    p += m;
  }
  return 0;
}

int cs_record_kind_uses(int kind, const char *name) {
  const csRecordKindInfo *k = cs_record_kind(kind);
  if (!k) return 0;
  return k->settings ? has_word(k->settings, name) : strncmp(name, "rig.", 4) != 0;
}

/* "a b c" as "a, b or c" */
static void word_list(const char *words, const char *last_sep, char *out, size_t n) {
  char buf[512], *save;
  snprintf(buf, sizeof buf, "%s", words);
  int count = 0, total = 0;
  for (char *t = strtok_r(buf, " ", &save); t; t = strtok_r(NULL, " ", &save)) total++;
  snprintf(buf, sizeof buf, "%s", words);
  out[0] = '\0';
  for (char *t = strtok_r(buf, " ", &save); t; t = strtok_r(NULL, " ", &save), count++) {
    size_t len = strlen(out);
    snprintf(out + len, n - len, "%s%s", count == 0 ? "" : count == total - 1 ? last_sep : ", ", t);
  }
}

void cs_record_free(csRecord *r) {
  for (int f = 0; f < r->nfiles; f++) cs_table_free(&r->file[f].tab);
  free(r->t);
  free(r->val);
  free(r->tdrive);
  free(r->drive);
  if (r->model) cs_model_release(r->model);
  free(r->model);
  memset(r, 0, sizeof *r);
}

/* ---- the section ------------------------------------------------------------------ */

/* "data.NAME.key": the full name of a key for messages */
static void key_name(const csRecord *r, const char *key, char *buf, size_t n) {
  snprintf(buf, n, "%s%s.%s", strcmp(r->name, "data") == 0 ? "" : "data.", r->name, key);
}

static csStatus text_key(csStudy *st, const char *full, char *dst, size_t n, int *line, const csIniEntry *e,
                         csError *err) {
  if (strlen(e->value) >= n)
    return cs_study_fail(err, st, e->line, full, CS_ERR_INVALID, "too long (%zu characters at most)", n - 1);
  snprintf(dst, n, "%s", e->value);
  *line = e->line;
  return CS_OK;
}

static csStatus parse_key(csStudy *st, csRecord *r, const csIniEntry *e, record_keys *k, csError *err) {
  char full[200];
  key_name(r, e->key, full, sizeof full);
  const char *v = e->value;
#define TEXT(name, field, ln) \
  if (strcmp(e->key, name) == 0) return text_key(st, full, k->field, sizeof k->field, &k->ln, e, err)
  TEXT("file", file, fline);
  TEXT("channels", channels, cline);
  TEXT("weights", weights, wline);
  TEXT("noise", noise, nline);
  TEXT("input", input, iline);
  TEXT("model", model, mline);
  TEXT("t_shift", shift, tline);
  TEXT("scale", scale, kline);
  TEXT("offset", offset, oline);
#undef TEXT
  if (strcmp(e->key, "t_start") == 0) return k->sline = e->line, cs_study_number(st, e, &r->t_start, err);
  if (strcmp(e->key, "t_end") == 0) return k->eline = e->line, cs_study_number(st, e, &r->t_end, err);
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
                       "neither a data key (target, input, file, channels, noise, weights, scale, offset, t_start, "
                       "t_end, t_shift, role, weight, model) nor a parameter%s%s%s",
                       sug ? " (did you mean '" : "", sug ? sug : "", sug ? "'?)" : "");
}

/* ---- the files ------------------------------------------------------------------------ */

/* the column called name: its file (the first that has it) into *file, and
 * in how many files it is into *count; -1 when none has it */
static int find_col(const csRecord *r, const char *name, int *file, int *count) {
  int c = -1, n = 0;
  for (int f = r->nfiles - 1; f >= 0; f--) {
    int k = cs_table_col(&r->file[f].tab, name);
    if (k >= 0) c = k, *file = f, n++;
  }
  if (count) *count = n;
  return c;
}

static int has_col(const csRecord *r, const char *name) {
  int f;
  return find_col(r, name, &f, NULL) >= 0;
}

/* file = a.csv, b.csv: every file read, its path in data.file */
static csStatus read_files(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  char full[200], buf[sizeof k->file], *save;
  key_name(r, "file", full, sizeof full);
  snprintf(buf, sizeof buf, "%s", k->file);
  for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
    cs_study_trim(t);
    if (!t[0]) return cs_study_fail(err, st, k->fline, full, CS_ERR_PARSE, "an empty file name in the list");
    if (r->nfiles == CS_MAX_FILES)
      return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID, "%d files at most", CS_MAX_FILES);
    char path[600];
    cs_study_path(st, t, path, sizeof path);
    csCsvOptions o = {0, 1, 0, 2, "the data file"};
    csRecordFile *f = &r->file[r->nfiles];
    csStatus s = cs_csv_read(path, CS_LIMIT_DATA, &o, &f->tab, err);
    if (s != CS_OK) return s;
    f->t_col = -1;
    r->nfiles++;
    size_t len = strlen(r->data.file);
    snprintf(r->data.file + len, sizeof r->data.file - len, "%s%s", len ? ", " : "", path);
  }
  if (r->nfiles == 0) return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID, "a record needs file = measured.csv");
  return CS_OK;
}

/* t_shift = 0.004, 0: one shift per file, or one for all */
static csStatus parse_shifts(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  if (!k->shift[0]) return CS_OK;
  char full[200], buf[sizeof k->shift], *save;
  key_name(r, "t_shift", full, sizeof full);
  snprintf(buf, sizeof buf, "%s", k->shift);
  double v[CS_MAX_FILES + 1];
  int n = 0;
  for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
    char *end;
    double x = strtod(t, &end);
    while (isspace((unsigned char)*end)) end++;
    if (end == t || *end || !isfinite(x))
      return cs_study_fail(err, st, k->tline, full, CS_ERR_PARSE, "expected a number (s) per file: '%.40s' is not one", t);
    if (n <= CS_MAX_FILES) v[n] = x;
    n++;
  }
  if (n != 1 && n != r->nfiles)
    return cs_study_fail(err, st, k->tline, full, CS_ERR_INVALID,
                         "one shift per file (%d file%s) or one for all: %d given", r->nfiles, r->nfiles > 1 ? "s" : "", n);
  for (int f = 0; f < r->nfiles; f++) r->file[f].t_shift = v[n == 1 ? 0 : f];
  return CS_OK;
}

/* ---- the kind of record ------------------------------------------------------------- */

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
    int i = CS_REC_CRANE + 1;
    while (i < CS_REC_NKINDS && strcmp(KINDS[i].name, k->input) != 0) i++;
    if (i == CS_REC_NKINDS)
      return cs_study_fail(err, st, k->iline, full, CS_ERR_PARSE, "input is velocity, displacement, steady, spring or force");
    r->kind = i;
    return CS_OK;
  }
  int t = has_col(r, "t"), v = has_col(r, "v"), x = has_col(r, "x"), F = has_col(r, "F");
  r->kind = !F ? -1 : !t && v ? CS_REC_RIG_STEADY : t && v ? CS_REC_RIG_VELOCITY : t && x ? CS_REC_RIG_DISPLACEMENT : -1;
  if (r->kind < 0) {
    key_name(r, "file", full, sizeof full);
    return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID,
                         "rig data are (v, F), (t, v, F) or (t, x, F); for a simulated mass say input = spring or force");
  }
  return CS_OK;
}

/* the settings a record's kind does not use are refused: a value that
 * changes nothing is a mistake of the user's */
static csStatus check_settings(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  char full[200], uses[600];
  const csRecordKindInfo *ki = &KINDS[r->kind];
  if (ki->settings && k->model[0]) {
    key_name(r, "model", full, sizeof full);
    return cs_study_fail(err, st, k->mline, full, CS_ERR_INVALID,
                         "a rig record takes no model file: write its rig.* settings in its section");
  }
  for (int i = 0; i < k->nset; i++) {
    const char *key = k->set[i]->key;
    if (cs_record_kind_uses(r->kind, key)) {
      if (strcmp(key, "rig.mass") == 0 && (ki->experiment == CS_RIG_IMPOSED_V || ki->experiment == CS_RIG_IMPOSED_X))
        r->inertia = 1; /* the force measured behind the mass: friction + m a */
      continue;
    }
    key_name(r, key, full, sizeof full);
    int line = k->set[i]->line;
    if (!ki->settings)
      return cs_study_fail(err, st, line, full, CS_ERR_INVALID,
                           "a crane record does not use %s (the friction rig's): a rig record says target = rig", key);
    if (strncmp(key, "rig.", 4) != 0)
      return cs_study_fail(err, st, line, full, CS_ERR_INVALID,
                           "a %s record (the friction rig) does not use %s, a crane parameter: its settings are rig.*",
                           ki->name, key);
    word_list(ki->settings, " and ", uses, sizeof uses);
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "a %s record does not use %s (it uses %s)", ki->name, key,
                         uses);
  }
  return CS_OK;
}

/* the columns a kind needs: t in every file (all but steady) and its input */
static csStatus kind_columns(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  char full[200];
  key_name(r, "file", full, sizeof full);
  const csRecordKindInfo *ki = &KINDS[r->kind];
  if (!ki->timed && r->nfiles > 1)
    return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID,
                         "a %s table is one file (no clock to line several up by)", ki->name);
  for (int f = 0; f < r->nfiles; f++) {
    r->file[f].t_col = cs_table_col(&r->file[f].tab, "t");
    if (ki->timed && r->file[f].t_col < 0)
      return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID, "%.300s has no column t (a %s record needs it)",
                           r->file[f].tab.file, ki->name);
    if (!ki->timed) r->file[f].t_col = -1;
  }
  if (!ki->input) return CS_OK;
  int count;
  r->in_col = find_col(r, ki->input, &r->in_file, &count);
  if (r->in_col < 0)
    return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID, "%.300s has no column %s (the input of a %s record)",
                         r->data.file, ki->input, ki->name);
  if (count > 1)
    return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID,
                         "the input %s is a column of %d of the files: it must come from one", ki->input, count);
  return CS_OK;
}

/* ---- channels, noise ------------------------------------------------------------------ */

/* the simulated counterpart of a channel: a time-series column, or a rig output */
static int channel_sim(const csRecord *r, const char *name) {
  const csRecordKindInfo *ki = &KINDS[r->kind];
  if (!ki->channels) {
    int c = cs_ts_find(name);
    return c >= 1 ? c : -1; /* not t itself */
  }
  static const char *const rig[] = {[CS_RIG_F] = "F", [CS_RIG_X] = "x", [CS_RIG_V] = "v", [CS_RIG_U] = "u"};
  for (int c = 0; c < CS_RIG_NOUT; c++)
    if (strcmp(rig[c], name) == 0) return has_word(ki->channels, name) ? c : -1;
  return -1;
}

static void channel_hint(const csRecord *r, char *out, size_t n) {
  const csRecordKindInfo *ki = &KINDS[r->kind];
  if (!ki->channels) snprintf(out, n, "a time-series column (psi2, xl, tdr2, ...: cranesim columns lists them)");
  else {
    word_list(ki->channels, " or ", out, n);
    if (has_word(ki->channels, "u") && r->kind == CS_REC_RIG_SPRING) snprintf(out + strlen(out), n - strlen(out), " (u: the spring force)");
    if (strcmp(ki->channels, "F") == 0) snprintf(out + strlen(out), n - strlen(out), " (the friction force)");
  }
}

static csStatus add_channel(csStudy *st, csRecord *r, const record_keys *k, const char *name, csError *err) {
  char full[200], hint[200];
  /* channels by default (F): a message names the files */
  int line = k->cline ? k->cline : k->fline;
  key_name(r, k->cline ? "channels" : "file", full, sizeof full);
  if (r->nch == CS_MAX_CHANNELS) return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "16 channels at most");
  csChannel *c = &r->ch[r->nch];
  snprintf(c->name, sizeof c->name, "%.47s", name);
  int count;
  c->col = find_col(r, name, &c->file, &count);
  c->scale = 1.0;
  c->offset = 0.0;
  if (c->col < 0)
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "channel '%.40s' is not a column of %.300s", name,
                         r->data.file);
  if (count > 1)
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID,
                         "channel '%.40s' is a column of %d of the files: it must come from one", name, count);
  c->sim = channel_sim(r, name);
  if (c->sim < 0) {
    channel_hint(r, hint, sizeof hint);
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "channel '%.40s': a %s record's channels are %s", name,
                         cs_record_kind_name(r->kind), hint);
  }
  for (int i = 0; i < r->nch; i++)
    if (strcmp(r->ch[i].name, name) == 0)
      return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "channel '%.40s' named twice", name);
  r->nch++;
  return CS_OK;
}

static csStatus parse_channels(csStudy *st, csRecord *r, record_keys *k, csError *err) {
  char full[200];
  key_name(r, "channels", full, sizeof full);
  if (!k->channels[0] && KINDS[r->kind].default_channels)
    snprintf(k->channels, sizeof k->channels, "%s", KINDS[r->kind].default_channels);
  if (!k->channels[0]) return cs_study_fail(err, st, r->line, full, CS_ERR_INVALID, "name the channels to fit");
  char *save;
  for (char *t = strtok_r(k->channels, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
    cs_study_trim(t);
    csStatus s = add_channel(st, r, k, t, err);
    if (s != CS_OK) return s;
  }
  /* every file gives a channel or the input */
  for (int f = 0; f < r->nfiles; f++) {
    int used = r->in_col >= 0 && r->in_file == f;
    for (int c = 0; c < r->nch; c++) used |= r->ch[c].file == f;
    if (!used) {
      key_name(r, "file", full, sizeof full);
      return cs_study_fail(err, st, k->fline, full, CS_ERR_INVALID, "%.300s holds no channel (%s) and not the input",
                           r->file[f].tab.file, k->channels);
    }
  }
  return CS_OK;
}

/* ---- scale and offset ------------------------------------------------------------------- */

/* the value used of a file's value */
static double used(double raw, double scale, double offset) {
  if (scale != 1.0) raw *= scale;
  if (offset != 0.0) raw += offset;
  return raw;
}

/* the scale and offset of column `name`: a channel's or the input's; NULL
 * when it is neither */
static int scaled_column(csRecord *r, const char *name, double **scale, double **offset, int *file, int *col) {
  for (int c = 0; c < r->nch; c++)
    if (strcmp(r->ch[c].name, name) == 0) {
      *scale = &r->ch[c].scale, *offset = &r->ch[c].offset, *file = r->ch[c].file, *col = r->ch[c].col;
      return 1;
    }
  if (r->in_col >= 0 && strcmp(KINDS[r->kind].input, name) == 0) {
    *scale = &r->in_scale, *offset = &r->in_offset, *file = r->in_file, *col = r->in_col;
    return 1;
  }
  return 0;
}

/* scale = F=-200, v=1e-3 and offset = F=first(10), v=0.2: value used =
 * scale x value + offset; first(N) is minus the mean of the column's first
 * N samples present in its file (scaled), so that it starts at zero */
static csStatus parse_scaling(csStudy *st, csRecord *r, const record_keys *k, int offset_pass, csError *err) {
  const char *text = offset_pass ? k->offset : k->scale;
  int line = offset_pass ? k->oline : k->kline;
  if (!text[0]) return CS_OK;
  char full[200], buf[512], *save, seen[CS_MAX_CHANNELS + 1][48];
  int nseen = 0;
  key_name(r, offset_pass ? "offset" : "scale", full, sizeof full);
  snprintf(buf, sizeof buf, "%s", text);
  for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
    char *eq = strchr(t, '=');
    if (!eq)
      return cs_study_fail(err, st, line, full, CS_ERR_PARSE, "'%.40s': expected COLUMN=%s", t,
                           offset_pass ? "NUMBER or COLUMN=first(N)" : "NUMBER");
    *eq = '\0';
    char *name = t, *value = eq + 1;
    cs_study_trim(name);
    cs_study_trim(value);
    double *sc, *of;
    int file, col;
    if (!scaled_column(r, name, &sc, &of, &file, &col)) {
      if (strcmp(name, "t") == 0)
        return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "t is a time: a file's clock is moved with t_shift");
      if (!has_col(r, name))
        return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "no file of record %s has a column '%.40s'", r->name,
                             name);
      return cs_study_fail(err, st, line, full, CS_ERR_INVALID,
                           "'%.40s' is neither a channel nor the input of record %s: nothing uses it", name, r->name);
    }
    for (int i = 0; i < nseen; i++)
      if (strcmp(seen[i], name) == 0)
        return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "'%.40s' named twice", name);
    snprintf(seen[nseen++], sizeof seen[0], "%.47s", name);
    char *end;
    long nfirst = -1;
    double x = NAN;
    if (offset_pass && strncmp(value, "first(", 6) == 0) {
      nfirst = strtol(value + 6, &end, 10);
      if (end == value + 6 || strcmp(end, ")") != 0 || nfirst < 1)
        return cs_study_fail(err, st, line, full, CS_ERR_PARSE, "'%.40s': first(N) takes a whole number N >= 1", value);
    } else {
      x = strtod(value, &end);
      if (end == value || *end || !isfinite(x) || (!offset_pass && x == 0))
        return cs_study_fail(err, st, line, full, CS_ERR_PARSE, "'%.40s=%.40s': expected %s", name, value,
                             offset_pass ? "a number or first(N)" : "a finite number other than 0");
    }
    if (!offset_pass) {
      *sc = x;
      continue;
    }
    if (nfirst < 0) {
      *of = x;
      continue;
    }
    const csTable *T = &r->file[file].tab;
    double sum = 0;
    long n = 0;
    for (int i = 0; i < T->nrows && n < nfirst; i++) {
      double v = cs_table_at(T, i, col);
      if (isnan(v)) continue;
      sum += used(v, *sc, 0.0);
      n++;
    }
    if (n < nfirst)
      return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "%s=first(%ld): %.300s has %ld sample%s of %s", name,
                           nfirst, T->file, n, n == 1 ? "" : "s", name);
    *of = -(sum / (double)n);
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
  if (k->weights[0] && (s = per_channel(st, r, k->weights, k->wline, "weights", v, 1, err)) == CS_OK)
    for (int c = 0; c < r->nch; c++) r->ch[c].noise = 1.0 / v[c], r->ch[c].source = CS_NOISE_WEIGHTS;
  /* residuals of a noise below this would overflow when squared */
  for (int c = 0; s == CS_OK && (k->noise[0] || k->weights[0]) && c < r->nch; c++)
    if (!(r->ch[c].noise >= 1e-100 && r->ch[c].noise <= 1e100))
      s = cs_study_fail(err, st, k->noise[0] ? k->nline : k->wline, k->noise[0] ? full : "weights", CS_ERR_BOUNDS,
                        "channel %s: a noise of %g is outside 1e-100 .. 1e100 (its squared residuals would not be "
                        "finite)", r->ch[c].name, r->ch[c].noise);
  if (s != CS_OK || k->noise[0] || k->weights[0]) return s;
  for (int c = 0; c < r->nch; c++) {
    r->ch[c].noise = cs_record_noise_estimate(r, c);
    r->ch[c].source = CS_NOISE_DATA;
    /* no robust spread (a constant or coarsely quantised channel): no
     * noise can be read from it, and none is made up */
    if (!(r->ch[c].noise > 0))
      return cs_study_fail(err, st, r->line, full, CS_ERR_INVALID,
                           "channel %s: its noise cannot be estimated from the data (the robust spread of its samples "
                           "about their neighbours is zero: constant or quantised): give noise = ...", r->ch[c].name);
  }
  return CS_OK;
}

/* ---- the rows, the window ------------------------------------------------------------------ */

/* the time of row i of file f on its shifted clock (a steady table: the speed used) */
static double row_time(const csRecord *r, int f, int i) {
  const csRecordFile *F = &r->file[f];
  return F->t_col < 0 ? used(cs_table_at(&F->tab, i, r->in_col), r->in_scale, r->in_offset)
                      : cs_table_at(&F->tab, i, F->t_col) + F->t_shift;
}

/* an error in the data file itself: its path and line */
static csStatus at_data(csError *err, const csStudy *st, const char *path, int line, const char *key, csStatus code,
                        const char *msg) {
  cs_study_fail(err, st, line, key, code, "%s", msg);
  if (err) snprintf(err->file, sizeof err->file, "%s", path);
  return code;
}

/* in every file the times increase, the input is complete */
static csStatus check_rows(csStudy *st, csRecord *r, csError *err) {
  char msg[300];
  for (int f = 0; f < r->nfiles; f++) {
    const csTable *D = &r->file[f].tab;
    int tc = r->file[f].t_col, ic = r->in_file == f ? r->in_col : -1;
    for (int i = 0; i < D->nrows; i++) {
      if (tc >= 0 && isnan(cs_table_at(D, i, tc)))
        return at_data(err, st, D->file, D->line[i], "t", CS_ERR_INVALID, "a time is missing");
      if (ic >= 0 && isnan(cs_table_at(D, i, ic))) {
        snprintf(msg, sizeof msg, "the input %s is missing (a %s record needs it at every sample)", D->name[ic],
                 cs_record_kind_name(r->kind));
        return at_data(err, st, D->file, D->line[i], D->name[ic], CS_ERR_INVALID, msg);
      }
      if (tc >= 0 && i > 0 && !(cs_table_at(D, i, tc) > cs_table_at(D, i - 1, tc))) {
        snprintf(msg, sizeof msg, "the times t must increase (%g after %g)", cs_table_at(D, i, tc),
                 cs_table_at(D, i - 1, tc));
        return at_data(err, st, D->file, D->line[i], "t", CS_ERR_INVALID, msg);
      }
    }
  }
  return CS_OK;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* the increasing times of the rows of the files with mark[f] (all rows, or
 * those in the window) into *out, each time once */
static int merged_times(const csRecord *r, const int *mark, int window, double **out) {
  size_t n = 0;
  for (int f = 0; f < r->nfiles; f++) n += mark[f] ? (size_t)r->file[f].tab.nrows : 0;
  double *t = malloc(sizeof(double) * (n ? n : 1));
  if (!t) return -1;
  int m = 0, sorted = 1;
  for (int f = 0; f < r->nfiles; f++)
    for (int i = 0; mark[f] && i < r->file[f].tab.nrows; i++) {
      double ti = row_time(r, f, i);
      if (window && (ti < r->t_start || ti > r->t_end)) continue;
      sorted &= m == 0 || ti > t[m - 1];
      t[m++] = ti;
    }
  if (!sorted) { /* several files: sort, and one row per time */
    qsort(t, (size_t)m, sizeof *t, cmp_double);
    int u = 0;
    for (int i = 0; i < m; i++)
      if (u == 0 || t[i] != t[u - 1]) t[u++] = t[i];
    m = u;
  }
  *out = t;
  return m;
}

/* ---- plausible times ------------------------------------------------------------------- */

#define EPOCH_LIKE 1e6     /* s: a record whose times start later than this (11.6 days) runs on a wall clock */
#define GAP_REFUSED 1000.0 /* median intervals: a longer gap that is also longer than the rest is refused */
#define GAP_NOTED 100.0    /* median intervals: a longer one is named in the record's note */

static void add_note(csRecord *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void add_note(csRecord *r, const char *fmt, ...) {
  size_t n = strlen(r->note);
  if (n && n + 2 < sizeof r->note) n += (size_t)snprintf(r->note + n, sizeof r->note - n, "; ");
  if (n + 1 >= sizeof r->note) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(r->note + n, sizeof r->note - n, fmt, ap);
  va_end(ap);
}

/* the gaps between the times of file f (its rows in the window, or all
 * when window = 0): one far longer than the file's median interval and
 * longer than all the rest of it (an extra last row at t = 1e9) is refused
 * at its line; a long one is noted */
static csStatus check_gaps(csStudy *st, csRecord *r, int f, int window, csError *err) {
  const csTable *D = &r->file[f].tab;
  if (r->file[f].t_col < 0 || D->nrows < 3) return CS_OK;
  double *dt = malloc(sizeof(double) * (size_t)D->nrows);
  int *at = malloc(sizeof(int) * (size_t)D->nrows);
  if (!dt || !at) {
    free(dt), free(at);
    return cs_study_fail(err, st, r->line, r->name, CS_ERR_NOMEM, "out of memory");
  }
  int m = 0, prev = -1;
  for (int i = 0; i < D->nrows; i++) {
    double ti = row_time(r, f, i);
    if (window && (ti < r->t_start || ti > r->t_end)) continue;
    if (prev >= 0) at[m] = i, dt[m++] = ti - row_time(r, f, prev);
    prev = i;
  }
  csStatus s = CS_OK;
  if (m >= 2) {
    int big = 0;
    double span = 0;
    for (int j = 0; j < m; j++) {
      span += dt[j];
      if (dt[j] > dt[big]) big = j;
    }
    double gap = dt[big];
    int line = D->line[at[big]];
    double before = row_time(r, f, at[big]) - gap;
    qsort(dt, (size_t)m, sizeof *dt, cmp_double);
    double med = dt[m / 2];
    if (med > 0 && gap > GAP_REFUSED * med && gap > span - gap) {
      char msg[400];
      snprintf(msg, sizeof msg, "a gap of %g s after t = %g s, %.3g times the file's median interval (%g s) and longer "
               "than all the rest of it: a stray row? remove it%s", gap, before, gap / med, med,
               window ? " or end the window before it (t_end)" : " (the rig is simulated over every row of this file)");
      s = at_data(err, st, D->file, line, "t", CS_ERR_INVALID, msg);
    } else if (med > 0 && gap > GAP_NOTED * med) {
      add_note(r, "%s:%d: a gap of %g s after t = %g s (%.3g median intervals)", D->file, line, gap, before, gap / med);
    }
  }
  free(dt), free(at);
  return s;
}

/* a channel with no value in the window is that channel's fault, not the window's */
static csStatus check_present(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  for (int c = 0; c < r->nch; c++) {
    int have = 0, rows = 0;
    for (int i = 0; i < r->nrows; i++) have += !isnan(cs_record_value(r, c, i));
    if (have) continue;
    const csRecordFile *F = &r->file[r->ch[c].file];
    for (int i = 0; i < F->tab.nrows; i++) rows += !isnan(cs_table_at(&F->tab, i, r->ch[c].col));
    char full[200];
    key_name(r, "channels", full, sizeof full);
    if (rows == 0)
      return cs_study_fail(err, st, k->cline ? k->cline : r->line, full, CS_ERR_INVALID,
                           "record %s: channel %s holds no number: every one of its %d cells in %.300s is empty or nan",
                           r->name, r->ch[c].name, F->tab.nrows, F->tab.file);
    return cs_study_fail(err, st, k->cline ? k->cline : r->line, full, CS_ERR_INVALID,
                         "record %s: channel %s has no value in the window [%g, %g] s (its %d values in %.300s lie "
                         "outside it)", r->name, r->ch[c].name, r->t_start, r->t_end, rows, F->tab.file);
  }
  return CS_OK;
}

/* the window: the merged times of the files with channels, and each
 * channel's values used at its own file's times (NaN at the others') */
static csStatus select_window(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  char full[200];
  int line = k->sline ? k->sline : k->eline ? k->eline : r->line; /* the window's line */
  key_name(r, k->sline || !k->eline ? "t_start" : "t_end", full, sizeof full);
  if (!(r->t_start <= r->t_end))
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "the window is reversed: t_start = %g > t_end = %g",
                         r->t_start, r->t_end);
  int timed = KINDS[r->kind].timed, mark[CS_MAX_FILES] = {0};
  for (int c = 0; c < r->nch; c++) mark[r->ch[c].file] = 1;
  if (timed) {
    r->nrows = merged_times(r, mark, 1, &r->t);
  } else { /* a steady table: its rows in its order */
    r->t = malloc(sizeof(double) * (size_t)r->file[0].tab.nrows);
    r->nrows = r->t ? r->file[0].tab.nrows : -1;
    for (int i = 0; i < r->nrows; i++) r->t[i] = row_time(r, 0, i);
  }
  if (r->nrows < 0) return cs_study_fail(err, st, r->line, full, CS_ERR_NOMEM, "out of memory");
  if (r->nrows == 0)
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID, "record %s: no sample in the window [%g, %g] s", r->name,
                         r->t_start, r->t_end);
  r->val = malloc(sizeof(double) * (size_t)r->nrows * (size_t)r->nch);
  if (!r->val) return cs_study_fail(err, st, r->line, full, CS_ERR_NOMEM, "out of memory");
  for (size_t i = 0; i < (size_t)r->nrows * (size_t)r->nch; i++) r->val[i] = NAN;
  for (int f = 0; f < r->nfiles; f++) {
    if (!mark[f]) continue;
    const csTable *D = &r->file[f].tab;
    int g = 0, rows = 0;
    for (int i = 0; i < D->nrows; i++) {
      double ti = row_time(r, f, i);
      if (timed) {
        if (ti < r->t_start || ti > r->t_end) continue;
        while (r->t[g] < ti) g++; /* its place among the merged times */
      } else g = i;
      rows++;
      for (int c = 0; c < r->nch; c++) {
        if (r->ch[c].file != f) continue;
        double v = cs_table_at(D, i, r->ch[c].col);
        r->ch[c].missing += isnan(v);
        r->val[(size_t)g * (size_t)r->nch + (size_t)c] = isnan(v) ? NAN : used(v, r->ch[c].scale, r->ch[c].offset);
      }
    }
    if (rows == 0)
      return cs_study_fail(err, st, line, full, CS_ERR_INVALID,
                           "record %s: %.300s has no sample in the window [%g, %g] s (on its clock, shifted by %g s)",
                           r->name, D->file, r->t_start, r->t_end, r->file[f].t_shift);
  }
  csStatus s = check_present(st, r, k, err);
  for (int f = 0; s == CS_OK && timed && f < r->nfiles; f++)
    if (mark[f]) s = check_gaps(st, r, f, 1, err);
  if (s != CS_OK) return s;
  r->nres = 0;
  for (size_t i = 0; i < (size_t)r->nrows * (size_t)r->nch; i++) r->nres += !isnan(r->val[i]);
  if (r->nres == 0)
    return cs_study_fail(err, st, r->line, full, CS_ERR_INVALID, "record %s: every sample in the window is missing", r->name);
  return CS_OK;
}

/* the rig's drive: the input file's rows (the input used), or for a spring
 * pull the rows of every file with channels; the window's samples must lie
 * within a sampled input's */
static csStatus record_drive(csStudy *st, csRecord *r, const record_keys *k, csError *err) {
  const csRecordKindInfo *ki = &KINDS[r->kind];
  if (ki->experiment < 0) return CS_OK;
  if (r->in_col < 0) {
    int mark[CS_MAX_FILES] = {0};
    for (int c = 0; c < r->nch; c++) mark[r->ch[c].file] = 1;
    for (int f = 0; f < r->nfiles; f++) /* the pull runs over every row of them */
      if (mark[f]) {
        csStatus gs = check_gaps(st, r, f, 0, err);
        if (gs != CS_OK) return gs;
      }
    r->ndrive = merged_times(r, mark, 0, &r->tdrive);
    return r->ndrive >= 0 ? CS_OK : cs_study_fail(err, st, r->line, r->name, CS_ERR_NOMEM, "out of memory");
  }
  csStatus gs = check_gaps(st, r, r->in_file, 0, err); /* the rig runs over every row of its input */
  if (gs != CS_OK) return gs;
  const csTable *D = &r->file[r->in_file].tab;
  r->ndrive = D->nrows;
  r->tdrive = malloc(sizeof(double) * (size_t)D->nrows);
  r->drive = malloc(sizeof(double) * (size_t)D->nrows);
  if (!r->tdrive || !r->drive) return cs_study_fail(err, st, r->line, r->name, CS_ERR_NOMEM, "out of memory");
  for (int i = 0; i < D->nrows; i++) {
    r->tdrive[i] = row_time(r, r->in_file, i);
    r->drive[i] = used(cs_table_at(D, i, r->in_col), r->in_scale, r->in_offset);
  }
  double a = r->tdrive[0], b = r->tdrive[r->ndrive - 1];
  if (r->t[0] < a || r->t[r->nrows - 1] > b) { /* at the window, else the shifts, else the files */
    char full[200];
    int line = k->sline ? k->sline : k->eline ? k->eline : k->tline ? k->tline : k->fline;
    key_name(r, k->sline ? "t_start" : k->eline ? "t_end" : k->tline ? "t_shift" : "file", full, sizeof full);
    return cs_study_fail(err, st, line, full, CS_ERR_INVALID,
                         "record %s: its channels have samples in [%g, %g] s, and its input %s only in [%g, %g] s: "
                         "narrow the window (t_start, t_end) or mend t_shift", r->name, r->t[0], r->t[r->nrows - 1],
                         ki->input, a, b);
  }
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
  double last = r->t[r->nrows - 1], first = r->t[0];
  if (r->kind == CS_REC_CRANE) {
    r->duration = r->model->duration;
    if (first > EPOCH_LIKE)
      return cs_study_fail(err, st, r->line, "t_shift", CS_ERR_INVALID,
                           "record %s starts at t = %.10g s, like a Unix clock, and a crane record is simulated from "
                           "t = 0: t_shift = %.10g puts its first sample at 0", r->name, first, -first);
    if (last > r->duration * (1 + 1e-12))
      return cs_study_fail(err, st, r->line, "sim.duration", CS_ERR_INVALID,
                           "record %s runs to t = %g s, beyond its simulation (sim.duration = %g s): set sim.duration "
                           "(in its section or in [sim]) or t_end", r->name, last, r->duration);
    if (r->duration > 10 * last && r->duration - last > 1.0)
      add_note(r, "simulated for %g s (sim.duration), and its data end at t = %g s: sim.duration = %g in its section "
               "would cost %.0f times less", r->duration, last, last, r->duration / fmax(last, 1e-9));
    if (r->nrows > 2) {
      double med = (last - first) / (r->nrows - 1);
      if (r->model->output_dt > 2 * med)
        add_note(r, "sampled every %g s (sim.output_dt), its data about every %g s: the simulation is interpolated "
                 "linearly between its samples; sim.output_dt = %g follows the data", r->model->output_dt, med, med);
    }
    if (r->t[0] < 0)
      return cs_study_fail(err, st, r->line, "t_shift", CS_ERR_INVALID,
                           "record %s starts at t = %g s, before the simulation: shift it with t_shift", r->name, r->t[0]);
  } else if (KINDS[r->kind].timed) {
    r->duration = r->tdrive[r->ndrive - 1];
    if (r->kind == CS_REC_RIG_SPRING && r->tdrive[0] < 0)
      return cs_study_fail(err, st, r->line, "t_shift", CS_ERR_INVALID,
                           "record %s: a spring pull starts at t = 0, and its data start before (t = %g s)", r->name,
                           r->tdrive[0]);
    if (r->tdrive[0] > EPOCH_LIKE) {
      if (r->kind == CS_REC_RIG_SPRING)
        return cs_study_fail(err, st, r->line, "t_shift", CS_ERR_INVALID,
                             "record %s starts at t = %.10g s, like a Unix clock, and a spring pull starts at t = 0: "
                             "t_shift = %.10g puts its first sample at 0", r->name, r->tdrive[0], -r->tdrive[0]);
      /* an imposed or measured drive does not care where its clock starts,
       * but the integrator's steps do (1.6e9 + 1e-3 keeps 7 digits): it is
       * simulated from its first sample */
      r->t_origin = r->tdrive[0];
      for (int i = 0; i < r->nrows; i++) r->t[i] -= r->t_origin;
      for (int i = 0; i < r->ndrive; i++) r->tdrive[i] -= r->t_origin;
      r->duration = r->tdrive[r->ndrive - 1];
      add_note(r, "its times start at t = %.10g s, like a Unix clock: simulated from its first sample (residuals.csv "
               "keeps the file's times); t_shift = %.10g would put it at 0", r->t_origin, -r->t_origin);
    }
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
  r->in_file = r->in_col = -1;
  r->in_scale = 1.0;
  csStatus s = CS_OK;
  for (int i = 0; i < ini->n && s == CS_OK; i++)
    if (strcmp(ini->e[i].section, section) == 0) {
      if (!r->line) r->line = ini->e[i].line;
      s = parse_key(st, r, &ini->e[i], &k, err);
    }
  char full[200];
  key_name(r, "file", full, sizeof full);
  if (s == CS_OK && !k.file[0])
    s = cs_study_fail(err, st, r->line, full, CS_ERR_INVALID, "a record needs file = measured.csv");
  if (s == CS_OK) s = read_files(st, r, &k, err);
  if (s == CS_OK) s = parse_shifts(st, r, &k, err);
  if (s == CS_OK) s = record_kind(st, r, &k, err);
  if (s == CS_OK) s = check_settings(st, r, &k, err);
  if (s == CS_OK) s = kind_columns(st, r, &k, err);
  if (s == CS_OK) s = check_rows(st, r, err);
  if (s == CS_OK) s = parse_channels(st, r, &k, err);
  if (s == CS_OK) s = parse_scaling(st, r, &k, 0, err);
  if (s == CS_OK) s = parse_scaling(st, r, &k, 1, err);
  if (s == CS_OK) s = select_window(st, r, &k, err);
  if (s == CS_OK) s = record_drive(st, r, &k, err);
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
    /* NAME goes into CSV fields and file names unquoted: letters, digits, _ and - */
    for (const char *p = sec + 5; strcmp(sec, "data") != 0 && *p; p++)
      if (!isalnum((unsigned char)*p) && *p != '_' && *p != '-')
        return cs_study_fail(err, st, ini->e[i].line, sec, CS_ERR_PARSE,
                             "a record's NAME in [data.NAME] has letters, digits, _ and - only ('%c' is none)", *p);
    if (strcmp(sec, "data.data") == 0)
      return cs_study_fail(err, st, ini->e[i].line, sec, CS_ERR_PARSE,
                           "[data.data] could not be told from [data]: name the record otherwise");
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


static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double cs_record_noise_estimate(const csRecord *r, int c) {
  /* the samples present, in the order of time (or speed) */
  int n = 0;
  double *t = malloc(sizeof(double) * (size_t)r->nrows), *y = malloc(sizeof(double) * (size_t)r->nrows);
  double *e = malloc(sizeof(double) * (size_t)r->nrows);
  for (int i = 0; t && y && e && i < r->nrows; i++) {
    double v = cs_record_value(r, c, i);
    if (isnan(v)) continue;
    t[n] = r->t[i];
    y[n++] = v;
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
  return sigma; /* 0: no spread (the caller refuses it), never a floor from the largest sample */
}
