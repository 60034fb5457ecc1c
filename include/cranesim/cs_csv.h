/* cs_csv.h - the one CSV reader of cranesim: numeric tables with a header
 * line (measured data, drive tables), and the field splitter for the CSV
 * files cranesim writes itself (case files, summaries).
 *
 * A numeric table is read as people have them: an optional UTF-8 byte-order
 * mark, '#' comment lines and blank lines anywhere, CRLF or LF line ends, a
 * header line of column names, then one row per line with one field per
 * column.  Every field is a whole finite number ("1e-3", " 2.5 "); with
 * allow_missing an empty field or "nan" is a missing value (NaN, counted per
 * column), else it is refused.  Errors name the file, the line and the
 * column. */
#ifndef CS_CSV_H
#define CS_CSV_H

#include <stddef.h>

#include "cs_status.h"

typedef struct {
  char file[512];            /* the path, for messages */
  int ncols, nrows;
  char (*name)[64];          /* ncols column names */
  double *v;                 /* nrows x ncols, row-major; NaN: missing */
  int *line;                 /* nrows: the file line of each row */
  int *missing;              /* ncols: missing values in each column */
} csTable;

typedef struct {
  int header_optional;       /* 1: the first line is a header only when it
                                is not all numbers (then the columns are
                                unnamed) */
  int allow_missing;         /* 1: empty and nan fields are missing values */
  int ncols;                 /* > 0: exactly this many columns */
  int min_rows;              /* fewer rows are refused */
  const char *what;          /* "the data file", "the drive table" */
} csCsvOptions;

/* parse text (len bytes) of the file `file` into t (free with
 * cs_table_free) */
csStatus cs_csv_parse(const char *text, size_t len, const char *file,
                      const csCsvOptions *o, csTable *t, csError *err);

/* read path (a regular file of at most limit bytes) and parse it */
csStatus cs_csv_read(const char *path, size_t limit, const csCsvOptions *o,
                     csTable *t, csError *err);

void cs_table_free(csTable *t);

/* the column called name, -1 if there is none */
int cs_table_col(const csTable *t, const char *name);

/* value of row r, column c */
static inline double cs_table_at(const csTable *t, int r, int c) {
  return t->v[(size_t)r * (size_t)t->ncols + (size_t)c];
}

/* split a line of a CSV file cranesim wrote in place into at most max
 * fields; a field in double quotes may hold commas; returns the number of
 * fields */
int cs_csv_split(char *line, char **field, int max);

#endif
