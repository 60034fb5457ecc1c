/* csv.c - numeric CSV tables and the field splitter. */
#include "cs_csv.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cs_files.h"

/* ---- one line ------------------------------------------------------------- */

/* a field without its surrounding blanks and one pair of double quotes */
static char *trim_field(char *s) {
  while (*s == ' ' || *s == '\t') s++;
  char *e = s + strlen(s);
  while (e > s && (e[-1] == ' ' || e[-1] == '\t')) *--e = '\0';
  if (e - s >= 2 && s[0] == '"' && e[-1] == '"') {
    e[-1] = '\0';
    s++;
  }
  return s;
}

/* split a table line at its commas; returns the number of fields (max + 1
 * when there are more) */
static int split_commas(char *line, char **field, int max) {
  int n = 0;
  for (char *p = line;;) {
    if (n == max) return max + 1;
    field[n++] = p;
    char *c = strchr(p, ',');
    if (!c) break;
    *c = '\0';
    p = c + 1;
  }
  for (int k = 0; k < n; k++) field[k] = trim_field(field[k]);
  return n;
}

/* a whole field as a finite number: 1, missing: 0 (with *v = NaN), else -1 */
static int parse_cell(const char *s, int allow_missing, double *v) {
  if (*s == '\0' || strcasecmp(s, "nan") == 0) {
    *v = NAN;
    return allow_missing ? 0 : -1;
  }
  char *end;
  *v = strtod(s, &end);
  return end != s && *end == '\0' && isfinite(*v) ? 1 : -1;
}

/* ---- the table -------------------------------------------------------------- */

typedef struct {
  const char *file;
  const csCsvOptions *o;
  csTable *t;
  int cap;
  csError *err;
} parser;

static csStatus at_line(parser *p, int line, const char *fmt, const char *a, const char *b) {
  char msg[400];
  snprintf(msg, sizeof msg, fmt, a, b);
  cs_error_set(p->err, CS_ERR_PARSE, "", "%s", msg);
  if (p->err) {
    snprintf(p->err->file, sizeof p->err->file, "%s", p->file);
    p->err->line = line;
  }
  return CS_ERR_PARSE;
}

static csStatus grow(parser *p) {
  csTable *t = p->t;
  if (t->nrows < p->cap) return CS_OK;
  int cap = p->cap ? 2 * p->cap : 256;
  double *v = realloc(t->v, sizeof(double) * (size_t)cap * (size_t)t->ncols);
  if (v) t->v = v;
  int *ln = v ? realloc(t->line, sizeof(int) * (size_t)cap) : NULL;
  if (ln) t->line = ln;
  if (!v || !ln) return cs_error_set(p->err, CS_ERR_NOMEM, "", "out of memory reading %s", p->file);
  p->cap = cap;
  return CS_OK;
}

static csStatus set_columns(parser *p, int n, char **field, int named, int line) {
  csTable *t = p->t;
  t->ncols = n;
  t->name = calloc((size_t)n, sizeof *t->name);
  t->missing = calloc((size_t)n, sizeof *t->missing);
  if (!t->name || !t->missing) return cs_error_set(p->err, CS_ERR_NOMEM, "", "out of memory");
  if (p->o->ncols > 0 && n != p->o->ncols) {
    char a[32], b[32];
    snprintf(a, sizeof a, "%d", n);
    snprintf(b, sizeof b, "%d", p->o->ncols);
    return at_line(p, line, "%s columns, expected %s", a, b);
  }
  for (int c = 0; named && c < n; c++) {
    if (!field[c][0]) return at_line(p, line, "the header has an empty column name%s%s", "", "");
    if (strlen(field[c]) >= sizeof t->name[0])
      return at_line(p, line, "column name '%.40s...' is too long%s", field[c], "");
    for (int k = 0; k < c; k++)
      if (strcmp(t->name[k], field[c]) == 0) return at_line(p, line, "column '%s' appears twice%s", field[c], "");
    snprintf(t->name[c], sizeof t->name[0], "%s", field[c]);
  }
  return CS_OK;
}

/* one data row */
static csStatus add_row(parser *p, int n, char **field, int line) {
  csTable *t = p->t;
  if (n != t->ncols) {
    char a[32], b[32];
    snprintf(a, sizeof a, "%d", n > t->ncols + 1000 ? t->ncols + 1000 : n);
    snprintf(b, sizeof b, "%d", t->ncols);
    return at_line(p, line, n == 1 ? "this row has %s field, the header %s" : "this row has %s fields, the header %s",
                   a, b);
  }
  csStatus s = grow(p);
  if (s != CS_OK) return s;
  double *row = t->v + (size_t)t->nrows * (size_t)t->ncols;
  for (int c = 0; c < n; c++) {
    int r = parse_cell(field[c], p->o->allow_missing, &row[c]);
    if (r < 0) {
      char col[96], msg[200];
      if (t->name[c][0]) snprintf(col, sizeof col, "%d (%s)", c + 1, t->name[c]);
      else snprintf(col, sizeof col, "%d", c + 1);
      snprintf(msg, sizeof msg, "'%.40s' is not a %snumber", field[c],
               field[c][0] && strcasecmp(field[c], "nan") != 0 ? "finite " : "");
      return at_line(p, line, "column %s: %s", col, msg);
    }
    if (r == 0) t->missing[c]++;
  }
  t->line[t->nrows++] = line;
  return CS_OK;
}

static int all_numbers(int n, char **field) {
  for (int c = 0; c < n; c++) {
    double v;
    if (parse_cell(field[c], 0, &v) < 0) return 0;
  }
  return 1;
}

csStatus cs_csv_parse(const char *text, size_t len, const char *file,
                      const csCsvOptions *o, csTable *t, csError *err) {
  memset(t, 0, sizeof *t);
  snprintf(t->file, sizeof t->file, "%s", file);
  parser p = {file, o, t, 0, err};
  if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) text += 3, len -= 3;
  enum { MAXF = 4096 };
  char **field = malloc(sizeof(char *) * (MAXF + 1));
  char *buf = NULL;
  size_t bufcap = 0;
  csStatus s = field ? CS_OK : cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  int lineno = 0;
  const char *end = text + len;
  for (const char *at = text; s == CS_OK && at < end;) {
    const char *nl = memchr(at, '\n', (size_t)(end - at));
    size_t n = nl ? (size_t)(nl - at) : (size_t)(end - at);
    lineno++;
    if (n + 1 > bufcap) {
      bufcap = 2 * (n + 1);
      char *b = realloc(buf, bufcap);
      if (!b) { s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory"); break; }
      buf = b;
    }
    memcpy(buf, at, n);
    buf[n] = '\0';
    at = nl ? nl + 1 : end;
    if (memchr(buf, '\0', n)) { s = at_line(&p, lineno, "a NUL byte: %s%s", "not a text file", ""); break; }
    if (n && buf[n - 1] == '\r') buf[--n] = '\0';
    char *line = buf;
    while (*line == ' ' || *line == '\t') line++;
    if (*line == '\0' || *line == '#') continue;
    int nf = split_commas(line, field, MAXF);
    if (nf > MAXF) { s = at_line(&p, lineno, "more than 4096 columns%s%s", "", ""); break; }
    if (t->ncols == 0) {
      int named = !(o->header_optional && all_numbers(nf, field));
      s = set_columns(&p, nf, field, named, lineno);
      if (s == CS_OK && !named) s = add_row(&p, nf, field, lineno);
    } else {
      s = add_row(&p, nf, field, lineno);
    }
  }
  free(buf);
  free(field);
  if (s == CS_OK && t->nrows < o->min_rows) {
    s = cs_error_set(err, CS_ERR_PARSE, "", "%s needs at least %d rows of numbers, it has %d",
                     o->what ? o->what : "the table", o->min_rows, t->nrows);
    if (err) snprintf(err->file, sizeof err->file, "%s", file);
  }
  if (s != CS_OK) cs_table_free(t);
  return s;
}

csStatus cs_csv_read(const char *path, size_t limit, const csCsvOptions *o,
                     csTable *t, csError *err) {
  char *text;
  size_t len;
  memset(t, 0, sizeof *t);
  csStatus s = cs_file_read(path, limit, o->what ? o->what : "the table", &text, &len, err);
  if (s != CS_OK) return s;
  s = cs_csv_parse(text, len, path, o, t, err);
  free(text);
  return s;
}

void cs_table_free(csTable *t) {
  free(t->v);
  free(t->line);
  free(t->name);
  free(t->missing);
  t->v = NULL;
  t->line = NULL;
  t->name = NULL;
  t->missing = NULL;
  t->nrows = t->ncols = 0;
}

int cs_table_col(const csTable *t, const char *name) {
  for (int c = 0; c < t->ncols; c++)
    if (strcmp(t->name[c], name) == 0) return c;
  return -1;
}

/* ---- the splitter of cranesim's own CSV files ---------------------------------- */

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
