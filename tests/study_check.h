/* study_check.h - what the optimisation tests share: write a text file,
 * load a study (a failure is a failed check with its message), the fitted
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

static inline double check_fitted(const csStudy *st, const csOptimReport *r, const char *name) {
  for (int k = 0; k < st->nvars; k++)
    if (strcmp(st->var[k].param->name, name) == 0) return r->x_best[k];
  return NAN;
}

#endif
