/* batch_impl.h - what the batch driver (batch.c) and its tables (tables.c)
 * share: the case files.  Not a public header. */
#ifndef CS_BATCH_IMPL_H
#define CS_BATCH_IMPL_H

#include <stdio.h>

#include "cs_batch.h"
#include "cs_metrics.h"

/* DIR/cases/NNNNNN<suffix> of case k */
void cs_case_path(const char *dir, int k, const char *suffix, char *buf, size_t n);

/* the header and the row of a case file (and of summary.csv) */
void cs_case_header(FILE *f, const csStudy *st);
void cs_case_row(FILE *f, const csStudy *st, int k, const csModel *m, const csMetrics *mt,
                 const csError *run);

/* summary.csv, and compare and sensitivity when the study has them, from
 * the stored case files; *done and *failed count the stored cases */
csStatus cs_tables_write(const csStudy *st, const char *dir, int *done, int *failed, csError *err);

/* ---- what tables.c and tables_uq.c share ---- */

enum { ROW_MAX = 16384, FIELDS_MAX = 128 };

typedef struct {
  int have, ok;
  double v[CS_METRIC_COUNT + 1]; /* the metrics, then load_end_distance */
  char reason[400];
} csCaseVals;

/* the stored row of case k (have = 0 when it is not stored); row: a
 * ROW_MAX buffer */
void cs_case_read(const char *dir, const csStudy *st, int k, char *row, csCaseVals *c);

/* markdown: '|' escaped; a value for a person (angles in degrees, four
 * digits, sign: always signed); the unit shown; "NAME = value, ..." of
 * point p */
void cs_md_escape(FILE *f, const char *s);
void cs_md_value(FILE *md, const char *unit, double v, int sign);
const char *cs_md_unit(const char *unit);
void cs_md_point(FILE *md, const csStudy *st, int p);

/* tables_uq.c: stats.csv/.md (lhs, random), sobol.csv/.md, morris.csv/.md */
csStatus cs_tables_stats(const csStudy *st, const char *dir, csError *err);
csStatus cs_tables_sobol(const csStudy *st, const char *dir, csError *err);
csStatus cs_tables_morris(const csStudy *st, const char *dir, csError *err);

#endif
