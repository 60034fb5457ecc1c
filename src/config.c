/* config.c - INI files through inih, and --set arguments. */
#include "cs_config.h"

#include <stddef.h>

#include <ctype.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_drive.h"
#include "cs_params.h"

/* reader state: inih calls the reader once per line, so counting here gives
 * the line of every handler call */
typedef struct {
  FILE *f;
  int line;
  int too_long;        /* first line longer than inih's buffer */
  csIni *ini;
  csError *err;
  int failed;
} reader_ctx;

static char *reader(char *str, int num, void *stream) {
  reader_ctx *c = stream;
  char *s = fgets(str, num, c->f);
  if (!s) return NULL;
  c->line++;
  size_t n = strlen(s);
  if (n == (size_t)num - 1 && s[n - 1] != '\n' && !feof(c->f) && !c->too_long)
    c->too_long = c->line;
  /* skip the rest of an over-long line so that line counts stay right */
  if (n == (size_t)num - 1 && s[n - 1] != '\n') {
    int ch;
    while ((ch = fgetc(c->f)) != EOF && ch != '\n') {
    }
  }
  return s;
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

csStatus cs_ini_read(const char *path, csIni *ini, csError *err) {
  memset(ini, 0, sizeof *ini);
  snprintf(ini->file, sizeof ini->file, "%s", path);
  cs_error_clear(err);
  reader_ctx c = {0};
  c.f = fopen(path, "r");
  c.ini = ini;
  c.err = err;
  csError local;
  if (!c.err) c.err = &local;
  if (!c.f) {
    cs_error_set(c.err, CS_ERR_IO, "", "cannot open the file");
    snprintf(c.err->file, sizeof c.err->file, "%s", path);
    return CS_ERR_IO;
  }
  int rc = ini_parse_stream(reader, &c, handler, &c);
  fclose(c.f);
  if (c.failed) {
    snprintf(c.err->file, sizeof c.err->file, "%s", path);
    cs_ini_free(ini);
    return c.err->code;
  }
  if (c.too_long || rc != 0) {
    int line = c.too_long && (rc <= 0 || c.too_long < rc) ? c.too_long : rc;
    cs_error_set(c.err, CS_ERR_PARSE, "",
                 line == c.too_long ? "line too long (at most 199 characters)"
                 : rc < 0 ? "cannot read the file"
                          : "malformed line: expected [section] or key = value");
    snprintf(c.err->file, sizeof c.err->file, "%s", path);
    c.err->line = line > 0 ? line : 0;
    cs_ini_free(ini);
    return CS_ERR_PARSE;
  }
  return CS_OK;
}

void cs_ini_free(csIni *ini) {
  free(ini->e);
  ini->e = NULL;
  ini->n = ini->cap = 0;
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

csStatus cs_config_load_table(csProfile *p, const char *path, const char *unit,
                              int prismatic, csError *err) {
  double scale = 1.0;
  if (strcmp(unit, "deg") == 0 && !prismatic) scale = 3.14159265358979323846 / 180.0;
  else if (!(strcmp(unit, "rad") == 0 && !prismatic) && !(strcmp(unit, "m") == 0 && prismatic))
    return cs_error_set(err, CS_ERR_PARSE, "", "table unit '%s' does not fit a %s "
                        "drive (use %s)", unit, prismatic ? "prismatic" : "revolute",
                        prismatic ? "m" : "rad or deg");
  FILE *f = fopen(path, "r");
  if (!f) {
    cs_error_set(err, CS_ERR_IO, "", "cannot open the table %s", path);
    return CS_ERR_IO;
  }
  char line[512];
  int n = 0, lineno = 0;
  csStatus st = CS_OK;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    char *s = line;
    while (isspace((unsigned char)*s)) s++;
    if (*s == '\0' || *s == '#') continue;
    char *end;
    double t = strtod(s, &end);
    if (end == s) {
      if (n == 0 && lineno == 1) continue; /* a header */
      st = cs_error_set(err, CS_ERR_PARSE, "", "expected 't, q' numbers");
      break;
    }
    while (isspace((unsigned char)*end)) end++;
    if (*end == ',' || *end == ';') end++;
    char *e2;
    double q = strtod(end, &e2);
    while (e2 && isspace((unsigned char)*e2)) e2++;
    if (e2 == end || (*e2 != '\0' && *e2 != ',')) {
      st = cs_error_set(err, CS_ERR_PARSE, "", "expected 't, q' numbers");
      break;
    }
    if (!isfinite(t) || !isfinite(q)) {
      st = cs_error_set(err, CS_ERR_PARSE, "", "a value is not finite");
      break;
    }
    if (n >= CS_TABLE_MAX) {
      st = cs_error_set(err, CS_ERR_PARSE, "", "more than %d points", CS_TABLE_MAX);
      break;
    }
    if (n > 0 && !(t > p->table_t[n - 1])) {
      st = cs_error_set(err, CS_ERR_PARSE, "", "times must increase (%g after %g)",
                        t, p->table_t[n - 1]);
      break;
    }
    p->table_t[n] = t;
    p->table_q[n] = q * scale;
    n++;
  }
  fclose(f);
  if (st == CS_OK && n < 2) {
    st = cs_error_set(err, CS_ERR_PARSE, "", "a table needs at least 2 points");
    lineno = 0;
  }
  if (st != CS_OK) {
    if (err) {
      snprintf(err->file, sizeof err->file, "%s", path);
      err->line = lineno;
    }
    p->ntable = 0;
    return st;
  }
  p->ntable = n;
  cs_drive_table_prepare(p);
  return CS_OK;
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
  csStatus st = cs_config_load_table(&m->drive[j].ref, path,
                                     unit ? unit : (j == 3 ? "m" : "rad"), j == 3, err);
  if (st != CS_OK && err && err->file[0] == '\0') {
    snprintf(err->file, sizeof err->file, "%s", ini->file);
    err->line = e->line;
    snprintf(err->key, sizeof err->key, "%s", p->name);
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
    const csParamInfo *p = cs_param_find(name);
    if (p && p->type == CS_PARAM_FILE) {
      csStatus st = apply_table(m, p, ini, e, err);
      if (st != CS_OK) return st;
      continue;
    }
    csStatus st = cs_param_set(m, name, e->value, err);
    if (st != CS_OK) {
      if (err) {
        snprintf(err->file, sizeof err->file, "%s", ini->file);
        err->line = e->line;
      }
      return st;
    }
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

/* ---- numeric CSV tables ---------------------------------------------------- */

csStatus cs_table_read(const char *path, csTable *t, csError *err) {
  memset(t, 0, sizeof *t);
  snprintf(t->file, sizeof t->file, "%s", path);
  FILE *f = fopen(path, "r");
  csStatus st = CS_OK;
  if (!f) st = cs_error_set(err, CS_ERR_IO, "", "cannot open the data file");
  char line[8192];
  int lineno = 0, cap = 0;
  while (st == CS_OK && fgets(line, sizeof line, f)) {
    lineno++;
    line[strcspn(line, "\r\n")] = '\0';
    char *s = line;
    while (isspace((unsigned char)*s)) s++;
    if (*s == '\0' || *s == '#') continue;
    if (t->ncols == 0) { /* the header */
      for (char *tok = strtok(s, ","); tok; tok = strtok(NULL, ",")) {
        while (isspace((unsigned char)*tok)) tok++;
        int n = (int)strlen(tok);
        while (n > 0 && isspace((unsigned char)tok[n - 1])) tok[--n] = '\0';
        if (t->ncols == CS_CSV_MAXCOLS || n == 0 || n >= 48) {
          st = cs_error_set(err, CS_ERR_PARSE, "", "header: empty, too long or more than %d columns",
                            CS_CSV_MAXCOLS);
          break;
        }
        snprintf(t->name[t->ncols++], 48, "%s", tok);
      }
      continue;
    }
    if (t->nrows == cap) {
      cap = cap ? 2 * cap : 1024;
      double *v = realloc(t->v, sizeof(double) * (size_t)cap * (size_t)t->ncols);
      if (!v) { st = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory"); break; }
      t->v = v;
    }
    int c = 0;
    char *p = s;
    for (;;) {
      char *end;
      double x = strtod(p, &end);
      if (end == p || !isfinite(x) || c == t->ncols) break;
      t->v[(size_t)t->nrows * (size_t)t->ncols + (size_t)c++] = x;
      while (isspace((unsigned char)*end)) end++;
      if (*end == '\0') { p = end; break; }
      if (*end != ',') { p = end; break; }
      p = end + 1;
    }
    if (c != t->ncols || *p != '\0') {
      st = cs_error_set(err, CS_ERR_PARSE, "", "expected %d numbers separated by commas", t->ncols);
      break;
    }
    t->nrows++;
  }
  if (f) fclose(f);
  if (st == CS_OK && t->nrows < 2) {
    st = cs_error_set(err, CS_ERR_PARSE, "", "a data file needs a header and at least 2 rows");
    lineno = 0;
  }
  if (st != CS_OK) {
    if (err) {
      snprintf(err->file, sizeof err->file, "%s", path);
      err->line = st == CS_ERR_IO ? 0 : lineno;
    }
    cs_table_free(t);
  }
  return st;
}

void cs_table_free(csTable *t) {
  free(t->v);
  t->v = NULL;
  t->nrows = 0;
}

int cs_table_col(const csTable *t, const char *name) {
  for (int c = 0; c < t->ncols; c++)
    if (strcmp(t->name[c], name) == 0) return c;
  return -1;
}

int cs_csv_split(char *line, char **field, int max) {
  int n = 0;
  char *p = line;
  while (n < max) {
    if (*p == '"') {
      field[n++] = ++p;
      while (*p && *p != '"') p++;
      if (*p) *p++ = '\0';
    } else {
      field[n++] = p;
      while (*p && *p != ',' && *p != '\n' && *p != '\r') p++;
    }
    if (*p != ',') {
      *p = '\0';
      break;
    }
    *p++ = '\0';
  }
  return n;
}
