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

#endif
