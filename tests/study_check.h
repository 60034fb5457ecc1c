/* study_check.h - what the study and optimisation tests share: write a text
 * file, load a study (a failure is a failed check with its message), a bad
 * study refused with its status, file, line, key and words, the fitted
 * value of a variable by name. */
#ifndef STUDY_CHECK_H
#define STUDY_CHECK_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "cs_optim.h"
#include "cs_study.h"

static inline void check_write_text(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  CHECK(f != NULL, "cannot write %s", path);
  if (!f) return;
  fputs(text, f);
  fclose(f);
}

static inline csStudy *check_load_study(const char *path) {
  csStudy *st;
  csError err;
  if (cs_study_load(path, &st, &err) != CS_OK) {
    char msg[1200];
    cs_error_format(&err, msg, sizeof msg);
    CHECK(0, "load %s: %s", path, msg);
    return NULL;
  }
  return st;
}

/* the study `file` is refused with status `code`, its message naming the
 * file the error is in, `in` (NULL: the study itself; a data file it
 * names), at `line` of it (0: not checked), for `key` (NULL: not checked),
 * and saying `words` (NULL: not checked) */
static inline void check_study_bad(const char *file, const char *in, csStatus code, int line, const char *key,
                                   const char *words) {
  csStudy *st = NULL;
  csError err;
  cs_error_clear(&err);
  csStatus s = cs_study_load(file, &st, &err);
  char msg[1200];
  cs_error_format(&err, msg, sizeof msg);
  CHECK(s == code, "%s: %s, expected %s (%s)", file, cs_status_name(s), cs_status_name(code), msg);
  if (line) CHECK(err.line == line, "%s: line %d, expected %d (%s)", file, err.line, line, msg);
  if (key) CHECK(strcmp(err.key, key) == 0, "%s: key '%s', expected '%s' (%s)", file, err.key, key, msg);
  if (words) CHECK(strstr(msg, words) != NULL, "%s: no '%s' in: %s", file, words, msg);
  if (!in) in = file;
  CHECK(strstr(msg, in) != NULL, "%s: the message names %s: %s", file, in, msg);
  NOTE("%s", msg);
  if (s == CS_OK) cs_study_free(st);
}

static inline double check_fitted(const csStudy *st, const csOptimReport *r, const char *name) {
  for (int k = 0; k < st->nvars; k++)
    if (strcmp(st->var[k].param->name, name) == 0) return r->x_best[k];
  return NAN;
}

#endif
