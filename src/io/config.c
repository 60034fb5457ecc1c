/* config.c - INI files through inih, drive tables, and --set arguments. */
#include "cs_config.h"

#include <stddef.h>

#include <ctype.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_csv.h"
#include "cs_files.h"
#include "cs_math.h"
#include "cs_params.h"

/* reader state: inih pulls the text line by line through reader(), so
 * counting here gives the line of every handler call */
typedef struct {
  const char *at, *end;  /* the text not read yet */
  int line;
  int too_long;          /* first line longer than inih's buffer */
  csIni *ini;
  csError *err;
  int failed;
} reader_ctx;

/* like fgets on the text: one line (with its newline), at most num - 1
 * bytes; the rest of an over-long line is skipped so that line counts stay
 * right */
static char *reader(char *str, int num, void *stream) {
  reader_ctx *c = stream;
  if (c->at >= c->end || num < 2) return NULL;
  const char *nl = memchr(c->at, '\n', (size_t)(c->end - c->at));
  size_t line = nl ? (size_t)(nl - c->at) + 1 : (size_t)(c->end - c->at);
  size_t n = line < (size_t)num - 1 ? line : (size_t)num - 1;
  memcpy(str, c->at, n);
  str[n] = '\0';
  c->line++;
  if (n < line && !c->too_long) c->too_long = c->line;
  c->at += line;
  return str;
}

static int handler(void *user, const char *section, const char *name,
                   const char *value) {
  reader_ctx *c = user;
  csIni *ini = c->ini;
  if (c->failed) return 0;
  if (strlen(section) >= sizeof ini->e[0].section ||
      strlen(name) >= sizeof ini->e[0].key ||
      strlen(value) >= sizeof ini->e[0].value) {
    cs_error_set(c->err, CS_ERR_PARSE, name, "section, key or value too long");
    c->err->line = c->line;
    c->failed = 1;
    return 0;
  }
  /* a key given twice in the same section is a mistake, not an override */
  for (int i = 0; i < ini->n; i++)
    if (strcmp(ini->e[i].section, section) == 0 &&
        strcmp(ini->e[i].key, name) == 0) {
      char full[200];
      cs_ini_name(&ini->e[i], full, sizeof full);
      cs_error_set(c->err, CS_ERR_PARSE, full,
                   "set twice (first on line %d)", ini->e[i].line);
      c->err->line = c->line;
      c->failed = 1;
      return 0;
    }
  if (ini->n == ini->cap) {
    int cap = ini->cap ? 2 * ini->cap : 64;
    csIniEntry *e = realloc(ini->e, (size_t)cap * sizeof *e);
    if (!e) {
      cs_error_set(c->err, CS_ERR_NOMEM, "", "out of memory");
      c->failed = 1;
      return 0;
    }
    ini->e = e;
    ini->cap = cap;
  }
  csIniEntry *e = &ini->e[ini->n++];
  snprintf(e->section, sizeof e->section, "%s", section);
  snprintf(e->key, sizeof e->key, "%s", name);
  snprintf(e->value, sizeof e->value, "%s", value);
  e->line = c->line;
  return 1;
}

csStatus cs_ini_parse(const char *text, size_t len, const char *file, csIni *ini,
                      csError *err) {
  memset(ini, 0, sizeof *ini);
  snprintf(ini->file, sizeof ini->file, "%s", file);
  cs_error_clear(err);
  csError local;
  reader_ctx c = {text, text + len, 0, 0, ini, err ? err : &local, 0};
  if (memchr(text, '\0', len)) {
    cs_error_set(c.err, CS_ERR_PARSE, "", "a NUL byte: this is not a text file");
    snprintf(c.err->file, sizeof c.err->file, "%s", file);
    return CS_ERR_PARSE;
  }
  int rc = ini_parse_stream(reader, &c, handler, &c);
  if (c.failed) {
    snprintf(c.err->file, sizeof c.err->file, "%s", file);
    cs_ini_free(ini);
    return c.err->code;
  }
  if (c.too_long || rc != 0) {
    int line = c.too_long && (rc <= 0 || c.too_long < rc) ? c.too_long : rc;
    cs_error_set(c.err, CS_ERR_PARSE, "",
                 line == c.too_long ? "line too long (at most 199 characters)"
                 : rc < 0 ? "cannot read the file"
                          : "malformed line: expected [section] or key = value");
    snprintf(c.err->file, sizeof c.err->file, "%s", file);
    c.err->line = line > 0 ? line : 0;
    cs_ini_free(ini);
    return CS_ERR_PARSE;
  }
  return CS_OK;
}

csStatus cs_ini_read(const char *path, csIni *ini, csError *err) {
  char *text;
  size_t len;
  memset(ini, 0, sizeof *ini);
  csStatus s = cs_file_read(path, CS_LIMIT_INI, "the file", &text, &len, err);
  if (s != CS_OK) return s;
  s = cs_ini_parse(text, len, path, ini, err);
  if (s != CS_OK) {
    free(text);
    return s;
  }
  ini->text = text;
  ini->len = len;
  return CS_OK;
}

void cs_ini_free(csIni *ini) {
  free(ini->e);
  free(ini->text);
  ini->e = NULL;
  ini->text = NULL;
  ini->n = ini->cap = 0;
  ini->len = 0;
}

void cs_ini_name(const csIniEntry *e, char *buf, int size) {
  if (e->section[0])
    snprintf(buf, (size_t)size, "%s.%s", e->section, e->key);
  else
    snprintf(buf, (size_t)size, "%s", e->key);
}

/* a path relative to the directory of the INI file `base` */
static void relative_path(const char *base, const char *path, char *out, int size) {
  const char *slash = strrchr(base, '/');
  if (path[0] == '/' || !slash)
    snprintf(out, (size_t)size, "%s", path);
  else
    snprintf(out, (size_t)size, "%.*s/%s", (int)(slash - base), base, path);
}

csStatus cs_config_load_table(csModel *m, int j, const char *path,
                              const char *unit, csError *err) {
  int prismatic = j == 3;
  double scale = 1.0;
  if (strcmp(unit, "deg") == 0 && !prismatic) scale = CS_PI / 180.0;
  else if (!(strcmp(unit, "rad") == 0 && !prismatic) && !(strcmp(unit, "m") == 0 && prismatic))
    return cs_error_set(err, CS_ERR_PARSE, "", "table unit '%s' does not fit a %s "
                        "drive (use %s)", unit, prismatic ? "prismatic" : "revolute",
                        prismatic ? "m" : "rad or deg");
  csTable t;
  csCsvOptions o = {1, 0, 2, 2, "the drive table"};
  csStatus st = cs_csv_read(path, CS_LIMIT_TABLE, &o, &t, err);
  if (st != CS_OK) return st;
  double *q = malloc(sizeof(double) * (size_t)t.nrows), *tt = malloc(sizeof(double) * (size_t)t.nrows);
  if (!q || !tt) st = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  for (int k = 0; st == CS_OK && k < t.nrows; k++) {
    tt[k] = cs_table_at(&t, k, 0);
    q[k] = cs_table_at(&t, k, 1) * scale;
    if (k > 0 && !(tt[k] > tt[k - 1])) {
      st = cs_error_set(err, CS_ERR_PARSE, "", "times must increase (%g after %g)", tt[k], tt[k - 1]);
      if (err) {
        snprintf(err->file, sizeof err->file, "%s", path);
        err->line = t.line[k];
      }
    }
  }
  if (st == CS_OK && t.nrows > CS_TABLE_MAX) {
    st = cs_error_set(err, CS_ERR_PARSE, "", "more than %d points", CS_TABLE_MAX);
    if (err) snprintf(err->file, sizeof err->file, "%s", path);
  }
  if (st == CS_OK) st = cs_model_set_table(m, j, tt, q, t.nrows, err);
  free(q);
  free(tt);
  cs_table_free(&t);
  return st;
}

/* "FILE.csv [unit]" of a drive table entry */
static csStatus apply_table(csModel *m, const csParamInfo *p, const csIni *ini,
                            const csIniEntry *e, csError *err) {
  char val[256], *unit = NULL;
  snprintf(val, sizeof val, "%s", e->value);
  char *sp = strrchr(val, ' ');
  int j = (int)((p->offset - offsetof(csModel, drive)) / sizeof(csDrive));
  if (sp) {
    *sp = '\0';
    unit = sp + 1;
  }
  char path[600];
  relative_path(ini->file, val, path, sizeof path);
  csStatus st = cs_config_load_table(m, j, path, unit ? unit : (j == 3 ? "m" : "rad"), err);
  if (st == CS_ERR_IO && err) { /* the table cannot be read: the mistake is this line */
    char msg[sizeof err->msg];
    snprintf(msg, sizeof msg, "%s", err->msg);
    snprintf(err->msg, sizeof err->msg, "%.200s (%.300s)", msg, path);
    err->file[0] = '\0';
  }
  if (st != CS_OK && err && err->file[0] == '\0') {
    snprintf(err->file, sizeof err->file, "%s", ini->file);
    err->line = e->line;
    snprintf(err->key, sizeof err->key, "%s", p->name);
  }
  return st;
}

csStatus cs_config_apply_as(csModel *m, const csIni *ini, const csIniEntry *e,
                            const char *name, csError *err) {
  const csParamInfo *p = cs_param_find(name);
  if (p && p->type == CS_PARAM_FILE) return apply_table(m, p, ini, e, err);
  csStatus st = cs_param_set(m, name, e->value, err);
  if (st != CS_OK && err) {
    snprintf(err->file, sizeof err->file, "%s", ini->file);
    err->line = e->line;
  }
  return st;
}

csStatus cs_config_apply(csModel *m, const csIni *ini,
                         int (*use)(const char *section), csError *err) {
  for (int i = 0; i < ini->n; i++) {
    const csIniEntry *e = &ini->e[i];
    if (use && !use(e->section)) continue;
    char name[200];
    cs_ini_name(e, name, sizeof name);
    csStatus st = cs_config_apply_as(m, ini, e, name, err);
    if (st != CS_OK) return st;
  }
  return CS_OK;
}

csStatus cs_config_load(csModel *m, const char *path, csError *err) {
  csIni ini;
  csStatus st = cs_ini_read(path, &ini, err);
  if (st != CS_OK) return st;
  st = cs_config_apply(m, &ini, NULL, err);
  cs_ini_free(&ini);
  return st;
}

csStatus cs_config_set_arg(csModel *m, const char *arg, csError *err) {
  const char *eq = strchr(arg, '=');
  if (!eq || eq == arg) {
    cs_error_set(err, CS_ERR_PARSE, arg, "expected NAME=VALUE");
  } else {
    char name[200];
    snprintf(name, sizeof name, "%.*s", (int)(eq - arg), arg);
    if (cs_param_set(m, name, eq + 1, err) == CS_OK) return CS_OK;
  }
  if (err) snprintf(err->file, sizeof err->file, "--set");
  return err ? err->code : CS_ERR_PARSE;
}

/* ---- the model-file writer ------------------------------------------------------ */

void cs_config_write(FILE *f, const csModel *m, const csModel *base, int describe, const char *between) {
  char section[64] = "";
  for (int pass = 0; pass < 2; pass++) { /* keys without a section must come before the first [section] */
    if (pass == 1 && between) fputs(between, f);
    for (int i = 0; i < cs_param_count(); i++) {
      const csParamInfo *p = cs_param_at(i);
      const char *dot = strrchr(p->name, '.');
      if ((pass == 0) != (dot == NULL)) continue;
      if (p->count > 1 || (p->flags & CS_ALIAS) || p->type == CS_PARAM_FILE) continue; /* groups, aliases, tables */
      if (base && cs_param_get(m, p) == cs_param_get(base, p)) continue;
      char sec[64], val[64];
      snprintf(sec, sizeof sec, "%.*s", dot ? (int)(dot - p->name) : 0, p->name);
      if (dot && strcmp(sec, section) != 0) {
        fprintf(f, "\n[%s]\n", sec);
        snprintf(section, sizeof section, "%s", sec);
      }
      cs_param_format_unit(m, p, val, sizeof val);
      if (describe)
        fprintf(f, "%-12s = %-14s ; %s [%s]\n", dot ? dot + 1 : p->name, val, p->desc, p->unit);
      else
        fprintf(f, "%s = %s\n", dot ? dot + 1 : p->name, val);
    }
  }
}
