/* cs_config.h - model files and --set: INI text (read with inih) turned
 * into registry settings.
 *
 * Reading and applying are apart: cs_ini_read() turns a file into entries
 * (section, key, value, line) and checks only the syntax; cs_config_apply()
 * gives the entries to the parameter registry, which checks names, units
 * and bounds.  A model file's [section] key = value sets the registry
 * parameter "section.key" (keys before any section: "key"); a drive table
 * entry (driveN.table = FILE.csv [unit]) reads the table, relative to the
 * INI file's folder. */
#ifndef CS_CONFIG_H
#define CS_CONFIG_H

#include <stddef.h>

#include <stdio.h>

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
  char *text;          /* the file's bytes (NUL-terminated) */
  size_t len;
} csIni;

/* read path into ini (free with cs_ini_free); syntax errors name the line */
csStatus cs_ini_read(const char *path, csIni *ini, csError *err);
/* the same from text in memory (`file` names it in messages) */
csStatus cs_ini_parse(const char *text, size_t len, const char *file, csIni *ini,
                      csError *err);
void cs_ini_free(csIni *ini);

/* registry name of an entry: "section.key" or "key" */
void cs_ini_name(const csIniEntry *e, char *buf, int size);

/* apply the entries whose section passes the filter (NULL: all) to m */
csStatus cs_config_apply(csModel *m, const csIni *ini,
                         int (*use)(const char *section), csError *err);

/* apply entry e of ini to the registry parameter `name` (its own name, or
 * its key alone in a section of settings such as [data.NAME]); errors name
 * the file, the line and the parameter */
csStatus cs_config_apply_as(csModel *m, const csIni *ini, const csIniEntry *e,
                            const char *name, csError *err);

/* read a model file and apply it to m */
csStatus cs_config_load(csModel *m, const char *path, csError *err);

/* give drive j (0 = joint 2) the table at path: CSV lines "t, q" (an
 * optional header line, '#' comments), q in unit (rad, deg, or m for the
 * prismatic drive); errors name the table file and line */
csStatus cs_config_load_table(csModel *m, int j, const char *path,
                              const char *unit, csError *err);

/* apply one "NAME=VALUE" from the command line */
csStatus cs_config_set_arg(csModel *m, const char *arg, csError *err);

/* the one model-file writer (cranesim params --ini, a tune's or fit's
 * optimum.ini): each parameter of the registry once, at its finest level
 * (no groups such as lugre.mu_k, no aliases; drive tables are files and
 * are not written), the keys without a section first, then a [section] at
 * each change of prefix, values with their unit (cs_param_format_unit).
 *   base:     NULL for every parameter; else only those whose value in m
 *             differs from base's
 *   describe: each line with its description and unit as a comment
 *   between:  text written after the keys without a section, before the
 *             first [section] (a [study] section), or NULL */
void cs_config_write(FILE *f, const csModel *m, const csModel *base, int describe, const char *between);

#endif
