/* study_impl.h - what the readers of a study file share (study.c: [study]
 * and [sweep]; study_optim.c: the optimisation sections; record.c: the
 * measured records).  Not a public header. */
#ifndef CS_STUDY_IMPL_H
#define CS_STUDY_IMPL_H

#include <stddef.h>

#include "cs_config.h"
#include "cs_study.h"

/* fill err with code, key and message at line of the study file */
csStatus cs_study_fail(csError *err, const csStudy *st, int line, const char *key,
                       csStatus code, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));

/* an error from a deeper layer, placed at line of the study file */
csStatus cs_study_place(csError *err, const csStudy *st, int line, csStatus code);

/* s without leading and trailing blanks, in place */
void cs_study_trim(char *s);

/* value text -> number through the registry (units, bounds, enums) */
csStatus cs_study_param_value(const csParamInfo *p, const char *text, double *v,
                              csError *err);

/* a whole finite number */
csStatus cs_study_number(const csStudy *st, const csIniEntry *e, double *v,
                         csError *err);

/* a path relative to the study file's folder */
void cs_study_path(const csStudy *st, const char *rel, char *out, size_t n);

/* the optimisation sections ([variables], [objective], [constraints],
 * [optimize]) of a tune or fit */
csStatus cs_study_parse_optim(csStudy *st, const csIni *ini, csError *err);

/* the measured data ([data]) of a fit */
csStatus cs_study_parse_data(csStudy *st, const csIni *ini, csError *err);

#endif
