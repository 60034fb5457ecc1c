/* cs_study.h - study definition files and their expansion into cases.
 *
 * A study is an INI file (same reader as model files):
 *   [study]  name, kind (sweep), description, model (a model file, relative
 *            to the study), compare (none | friction), timeseries (none | all)
 *   [sweep]  mode (grid | zip | lhs | random), seed, samples, and one line
 *            per swept registry parameter:
 *              NAME = v1, v2, ...            a list (units allowed)
 *              NAME = linspace(a, b, n)      n values from a to b
 *              NAME = logspace(a, b, n)      n values, equal ratios
 *              NAME = range(a, b)            lhs / random: uniform in [a, b]
 *              NAME = logrange(a, b)         lhs / random: log-uniform
 *   any other [section] key = value sets the registry parameter section.key
 *   of the study's base model (after the model file).
 * Case k is sweep point k / V with variant k % V; V = 2 with compare =
 * friction (variant 0 friction on, 1 off), else 1. */
#ifndef CS_STUDY_H
#define CS_STUDY_H

#include "cs_model.h"
#include "cs_params.h"

enum { CS_MAX_AXES = 16 };

typedef enum { CS_SWEEP_GRID, CS_SWEEP_ZIP, CS_SWEEP_LHS, CS_SWEEP_RANDOM } csSweepMode;

typedef struct {
  const csParamInfo *param;  /* the swept registry parameter */
  int line;                  /* line in the study file */
  int sampled;               /* 1: range for lhs/random, 0: list */
  int log;                   /* range on a log scale */
  double lo, hi;             /* range */
  int n;                     /* list length */
  double *values;            /* list values (enum: choice index) */
} csAxis;

typedef struct {
  char file[256];            /* the study file */
  char name[64];             /* [study] name: results/<name> */
  char kind[16];             /* "sweep" */
  char description[256];
  char model_file[300];      /* resolved path, "" for the embedded crane */
  int compare_friction;      /* compare = friction */
  int timeseries;            /* write each case's time series */
  csSweepMode mode;
  unsigned long long seed;
  int samples;               /* lhs / random */
  int naxes;
  csAxis axis[CS_MAX_AXES];
  int npoints;               /* sweep points */
  double *point;             /* npoints x naxes values */
  int nvariants;             /* 1, or 2 with compare = friction */
  csModel *base;             /* the base model (finalized copy checked) */
  char *text;                /* the study file's bytes */
  long text_len;
} csStudy;

/* read, check and expand a study; every error names file, line and key */
csStatus cs_study_load(const char *path, csStudy **out, csError *err);
void cs_study_free(csStudy *s);

int cs_study_cases(const csStudy *s);

/* the finalized model of case k */
csStatus cs_study_case_model(const csStudy *s, int k, csModel *m, csError *err);

/* a 64-bit fingerprint of everything that determines the cases' results */
unsigned long long cs_study_fingerprint(const csStudy *s);

#endif
