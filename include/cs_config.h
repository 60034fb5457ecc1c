/* cs_config.h - text input: INI files (read with inih) and --set NAME=VALUE.
 *
 * Reading and applying are apart: cs_ini_read() turns a file into entries
 * (section, key, value, line) and checks only the syntax; cs_config_apply()
 * gives the entries to the parameter registry, which checks names, units
 * and bounds.  A model file's [section] key = value sets the registry
 * parameter "section.key" (keys before any section: "key"). */
#ifndef CS_CONFIG_H
#define CS_CONFIG_H

#include "cs_model.h"

typedef struct {
  char section[64];
  char key[96];
  char value[256];
  int line;
} csIniEntry;

typedef struct {
  char file[256];      /* path as given */
  int n, cap;
  csIniEntry *e;
} csIni;

/* read path into ini (free with cs_ini_free); syntax errors name the line */
csStatus cs_ini_read(const char *path, csIni *ini, csError *err);
void cs_ini_free(csIni *ini);

/* registry name of an entry: "section.key" or "key" */
void cs_ini_name(const csIniEntry *e, char *buf, int size);

/* apply the entries whose section passes the filter (NULL: all) to m */
csStatus cs_config_apply(csModel *m, const csIni *ini,
                         int (*use)(const char *section), csError *err);

/* read a model file and apply it to m */
csStatus cs_config_load(csModel *m, const char *path, csError *err);

/* read a drive table: CSV lines "t, q" (an optional header line, '#'
 * comments), q in unit (rad, deg, or m for the prismatic drive); errors name
 * the table file and line */
csStatus cs_config_load_table(csProfile *p, const char *path, const char *unit,
                              int prismatic, csError *err);

/* a numeric CSV table with a header line of column names (measured data) */
enum { CS_CSV_MAXCOLS = 64 };
typedef struct {
  char file[300];
  int ncols, nrows;
  char name[CS_CSV_MAXCOLS][48];
  double *v;                     /* nrows x ncols, row-major */
} csTable;

/* read path; errors name the file and line (a missing or malformed value,
 * a row of the wrong length, fewer than 2 rows) */
csStatus cs_table_read(const char *path, csTable *t, csError *err);
void cs_table_free(csTable *t);
int cs_table_col(const csTable *t, const char *name);  /* -1 if absent */

/* split a CSV line in place into at most max fields; a field in double
 * quotes may hold commas; returns the number of fields */
int cs_csv_split(char *line, char **field, int max);

/* apply one "NAME=VALUE" from the command line */
csStatus cs_config_set_arg(csModel *m, const char *arg, csError *err);

#endif
