/* cs_params.h - the parameter registry: one table of every settable value
 * (name, unit, bounds, description) that model files, study files, --set,
 * sweeps, fits, `cranesim params` and the README all use.
 *
 * A registry entry points at a field of csModel.  Group entries (for example
 * lugre.sigma0) point at several fields at once and set them all.  Defaults
 * are not stored here: they are whatever cs_model_default() puts in the
 * field, so the table and the embedded crane cannot disagree. */
#ifndef CS_PARAMS_H
#define CS_PARAMS_H

#include <stddef.h>

#include "cs_model.h"

/* FILE: a drive table, read by the config layer (cs_config.h); the
 * registry lists it, cs_param_set() refuses it */
typedef enum { CS_PARAM_REAL, CS_PARAM_INT, CS_PARAM_ENUM, CS_PARAM_FILE } csParamType;

/* flags: CS_LO_OPEN: the lower bound itself is not allowed; CS_ALIAS:
 * a group of fields other entries own (left out of the fingerprint, which
 * they already cover) */
/* CS_SHAPER_KEY: a drive shaper's setting, in the fingerprint only when a
 * drive has a shaper (cs_param_hash); CS_SPLINE_KEY likewise for a spline
 * move's settings, only when a drive has one (spline.n > 0) */
enum { CS_LO_OPEN = 1, CS_ALIAS = 2, CS_SHAPER_KEY = 4, CS_SPLINE_KEY = 8 };

typedef struct {
  const char *name;     /* dotted name, e.g. "rope.stiffness" */
  const char *unit;     /* SI unit, "-" when dimensionless */
  csParamType type;
  size_t offset;        /* byte offset of the (first) field in csModel */
  int count;            /* fields set at once (1, or a group) */
  size_t stride;        /* bytes between the fields of a group */
  double lo, hi;        /* bounds, inclusive unless flags say otherwise */
  int flags;            /* CS_LO_OPEN */
  const char *choices;  /* ENUM: "a|b|c", value = index */
  const char *desc;     /* one line */
} csParamInfo;

int cs_param_count(void);
const csParamInfo *cs_param_at(int i);
const csParamInfo *cs_param_find(const char *name);

/* nearest known name to a misspelt one, or NULL when none is close */
const char *cs_param_suggest(const char *name);
/* the one of n names (name_at(0 .. n-1)) nearest to name by edit
 * distance, NULL when none is within a third of its length (2 at least) */
const char *cs_nearest_name(const char *name, int n, const char *(*name_at)(int));

/* set from text: a number with an optional unit ("80 deg" for rad
 * parameters, or the parameter's own unit), or an enum choice */
csStatus cs_param_set(csModel *m, const char *name, const char *value,
                      csError *err);

/* set a numeric value (sweeps, fits); enum values by index */
csStatus cs_param_set_value(csModel *m, const csParamInfo *p, double v,
                            csError *err);

/* value of the (first) field */
double cs_param_get(const csModel *m, const csParamInfo *p);

/* value as text ("on", "1e+05") */
void cs_param_format(const csModel *m, const csParamInfo *p, char *buf,
                     int size);

/* the value as files cranesim writes for reading back give it: with
 * " rad" after an angle, so that it never reads as something else */
void cs_param_format_unit(const csModel *m, const csParamInfo *p, char *buf, int size);

/* how many numbers of text (a value, a list, linspace(...)) an angle
 * parameter p takes as radians because no unit follows them (zeros do not
 * count; 0 for other
 * parameters); an angle beyond 2 pi without a unit is refused when set
 * ("did you mean ... deg?") */
int cs_param_bare_angles(const csParamInfo *p, const char *text);

/* a value v of p as summary.csv writes it (SI: "%.10g", an enum's choice) */
void cs_param_text_si(const csParamInfo *p, double v, char *buf, int size);
/* a value v of p for a person: four digits and the unit, angles in deg
 * ("1500 kg", "90 deg", "on") */
void cs_param_text(const csParamInfo *p, double v, char *buf, int size);

/* the enum choice k of p as text, NULL past the end */
int cs_param_choice(const csParamInfo *p, int k, char *buf, int size);

/* the one hash of cranesim, 64-bit FNV-1a (the model's and a study's
 * fingerprints): h updated with the n bytes at p, or with the word w in
 * one step (not byte by byte: the study fingerprint's counts, as they have
 * always been hashed).  CS_FNV_OFFSET is the start the fingerprints have
 * always used: one digit short of FNV's offset basis 14695981039346656037,
 * kept so that a resumed folder's fingerprint still matches. */
#define CS_FNV_OFFSET 1469598103934665603ULL
#define CS_FNV_PRIME 1099511628211ULL
unsigned long long cs_fnv1a(unsigned long long h, const void *p, size_t n);
unsigned long long cs_fnv1a_word(unsigned long long h, unsigned long long w);

/* h updated (cs_fnv1a) with every registry value of m and its drive tables:
 * two models that run the same hash the same */
unsigned long long cs_param_hash(const csModel *m, unsigned long long h);

#endif
