/* synth.c - synthetic measurements from a time series. */
#include "cs_synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_csv.h"
#include "cs_files.h"
#include "cs_rng.h"

enum { MAXC = 256 };

typedef struct {
  int nc;
  char names[MAXC][64];
  int src[MAXC];             /* column of the input */
  double sigma[MAXC];        /* noise of each output column */
} plan;

/* "A,B,NEW=OLD": the output columns and where they come from */
static csStatus parse_columns(const csSynthSpec *sp, const csTable *t, plan *p, csError *err) {
  char buf[4096];
  snprintf(buf, sizeof buf, "%s", sp->columns);
  char *save;
  for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    if (p->nc == MAXC) return cs_error_set(err, CS_ERR_INVALID, "--columns", "more than %d columns", MAXC);
    char *eq = strchr(tok, '=');
    const char *old = eq ? eq + 1 : tok;
    if (eq) *eq = '\0';
    if (!tok[0] || strlen(tok) >= sizeof p->names[0])
      return cs_error_set(err, CS_ERR_INVALID, "--columns", "'%.40s': a column needs a name of at most 63 characters", tok);
    snprintf(p->names[p->nc], sizeof p->names[0], "%s", tok);
    p->src[p->nc] = cs_table_col(t, old);
    if (p->src[p->nc] < 0) {
      cs_error_set(err, CS_ERR_INVALID, "--columns", "no column '%s'", old);
      snprintf(err->file, sizeof err->file, "%s", sp->in);
      return CS_ERR_INVALID;
    }
    p->nc++;
  }
  return p->nc ? CS_OK : cs_error_set(err, CS_ERR_INVALID, "--columns", "no columns named");
}

/* "COL=SIGMA": a finite sigma >= 0 for an output column */
static csStatus parse_noise(const char *spec, plan *p, csError *err) {
  const char *eq = strchr(spec, '=');
  char *end = NULL;
  double sigma = eq ? strtod(eq + 1, &end) : NAN;
  if (!eq || end == eq + 1 || *end || !isfinite(sigma) || sigma < 0)
    return cs_error_set(err, CS_ERR_INVALID, "--noise", "'%s': expected COL=SIGMA with a finite SIGMA >= 0", spec);
  for (int c = 0; c < p->nc; c++)
    if ((int)strlen(p->names[c]) == (int)(eq - spec) && strncmp(p->names[c], spec, (size_t)(eq - spec)) == 0) {
      p->sigma[c] = sigma;
      return CS_OK;
    }
  return cs_error_set(err, CS_ERR_INVALID, "--noise", "'%s': %.*s is not an output column", spec, (int)(eq - spec), spec);
}

static csStatus write_out(const csSynthSpec *sp, const csTable *t, const plan *p, int *rows, csError *err) {
  csOut o;
  csStatus s = cs_out_open(&o, sp->out, err);
  if (s != CS_OK) return s;
  FILE *f = o.f;
  char which[48];
  if (sp->every == 1) snprintf(which, sizeof which, "every row");
  else snprintf(which, sizeof which, "one row in %ld", sp->every);
  fprintf(f, "# synthetic data from %s: %s, Gaussian noise (seed %llu):", sp->in, which, sp->seed);
  for (int c = 0; c < p->nc; c++)
    if (p->sigma[c] > 0) fprintf(f, " %s %g", p->names[c], p->sigma[c]);
  fprintf(f, "\n");
  for (int c = 0; c < p->nc; c++) fprintf(f, "%s%s", c ? "," : "", p->names[c]);
  fprintf(f, "\n");
  unsigned long long rng = sp->seed;
  *rows = 0;
  for (long r = 0; r < t->nrows; r += sp->every) {
    for (int c = 0; c < p->nc; c++) {
      double v = cs_table_at(t, (int)r, p->src[c]) + (p->sigma[c] > 0 ? p->sigma[c] * cs_rng_gauss(&rng) : 0.0);
      fprintf(f, "%s%.10g", c ? "," : "", v);
    }
    fprintf(f, "\n");
    (*rows)++;
  }
  return cs_out_commit(&o, err);
}

csStatus cs_synth(const csSynthSpec *sp, int *rows, csError *err) {
  if (sp->every < 1) return cs_error_set(err, CS_ERR_INVALID, "--every", "a whole number >= 1");
  csTable t;
  csCsvOptions o = {0, 0, 0, 1, "the input"};
  csStatus s = cs_csv_read(sp->in, CS_LIMIT_DATA, &o, &t, err);
  if (s != CS_OK) return s;
  plan *p = calloc(1, sizeof *p);
  if (!p) s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  if (s == CS_OK) s = parse_columns(sp, &t, p, err);
  for (int k = 0; s == CS_OK && k < sp->nnoise; k++) s = parse_noise(sp->noise[k], p, err);
  if (s == CS_OK) s = write_out(sp, &t, p, rows, err);
  free(p);
  cs_table_free(&t);
  return s;
}
