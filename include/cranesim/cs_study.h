/* cs_study.h - study definition files and their expansion into cases.
 *
 * A study is an INI file (same reader as model files):
 *   [study]  name, kind (sweep), description, model (a model file, relative
 *            to the study), compare (none | friction), timeseries (none | all)
 *   [sweep]  mode (grid | zip | lhs | random | sobol | morris), seed,
 *            samples, levels (morris), from_fit (lhs / random: a fit's
 *            results folder), and one line per swept registry parameter:
 *              NAME = v1, v2, ...            a list (units allowed)
 *              NAME = linspace(a, b, n)      n values from a to b
 *              NAME = logspace(a, b, n)      n values, equal ratios
 *              NAME = range(a, b)            sampled: uniform in [a, b]
 *              NAME = logrange(a, b)         sampled: log-uniform
 *              NAME = normal(mean, sd), lognormal(median, factor),
 *                     triangular(lo, mode, hi)   lhs / random / sobol
 *            (the sampled kinds: the table of cs_sensitivity.h)
 *   [scenarios] (a tune) one line per parameter: a list, linspace() or
 *            logspace() as in [sweep], the grid of them; or mode = lhs |
 *            random, samples = N, seed = S and a distribution per line,
 *            drawn once (the same scenarios at every evaluation)
 *   any other [section] key = value sets the registry parameter section.key
 *   of the study's base model (after the model file).
 * Case k is sweep point k / V with variant k % V; V = 2 with compare =
 * friction (variant 0 friction on, 1 off), else 1. */
#ifndef CS_STUDY_H
#define CS_STUDY_H

#include "cs_model.h"
#include "cs_params.h"
#include "cs_record.h"

enum { CS_MAX_AXES = 16, CS_MAX_VARS = 40, CS_MAX_TERMS = 16 };
#define CS_HORIZON_DEFAULT 0.3

typedef enum { CS_KIND_SWEEP, CS_KIND_TUNE, CS_KIND_FIT, CS_KIND_COUNT } csStudyKind;

/* the study kinds: one row each (study.c's table); adding a kind is a row
 * there and its run function in main.c's table */
typedef struct {
  const char *name;          /* [study] kind = name; a results folder's kind */
  int optimises;             /* 1: [variables] searched by optim.c (tune,
                                fit); 0: cases run by batch.c (sweep) */
  int fits;                  /* 1: [data] records, residuals (fit) */
  int scenarios;             /* 1: [scenarios] allowed (tune) */
} csStudyKindInfo;

/* the row of kind k (NULL outside the table) */
const csStudyKindInfo *cs_study_kind(csStudyKind k);

/* a free variable of a tune or fit: [variables] NAME = start, lo, hi[, log] */
typedef struct {
  const csParamInfo *param;
  double start, lo, hi;      /* in the parameter's unit */
  int log;                   /* searched on a log scale */
  int line;
} csVariable;

/* [objective] METRIC = weight[, max | mean | quantile(q)] (the aggregate
 * over a tune's [scenarios]; a bare weight: the mean, which without
 * scenarios is the one value); [constraints] METRIC = <= limit | >= limit
 * (met in every scenario) */
typedef enum { CS_AGG_MEAN = 0, CS_AGG_MAX = 1, CS_AGG_QUANTILE = 2 } csAggregate;
typedef struct { int metric; double weight; int agg; double q; } csTerm;
typedef struct { int metric; int upper; double limit; int line; } csConstraint;

/* [optimize]: the search */
/* the defaults of [optimize] xtol_rel and ftol_rel; a least-squares fit
 * that asks for neither tighter also stops at a Gauss-Newton step of 0.05
 * standard errors (lsq.c) */
#define CS_OPT_XTOL_DEFAULT 1e-4
#define CS_OPT_FTOL_DEFAULT 1e-8
/* the default maxeval of a least-squares fit: this many steps of n + 1;
 * a horizon stage before the whole records and a start after the first at
 * most CS_LSQ_SHORT_STEPS (cs_lsq_stage_maxeval: a horizon stage only
 * brings the search near, and a spring pull's first 30 % crawled through
 * all 150 steps before a whole-record search of 3) */
#define CS_LSQ_STEPS 150
#define CS_LSQ_SHORT_STEPS 28

typedef struct {
  int lsq;                   /* 1: least squares (GSL trust-region
                                Levenberg-Marquardt), the default of a fit */
  int algorithm;             /* nlopt_algorithm, when not lsq */
  int local;                 /* polish after a global algorithm, -1: none */
  int maxeval;               /* per start (and per phase); default 200, least
                                squares CS_LSQ_STEPS (n + 1) */
  int maxeval_given;         /* the study sets maxeval */
  double maxtime;            /* s per start, 0: no limit */
  double xtol_rel, ftol_rel;
  int starts;                /* local searches from several starts, in parallel;
                                with starts_auto the most that are drawn */
  int starts_auto;           /* starts = auto (a least-squares fit's default):
                                starts one after another until two agree
                                (CS_STARTS_AGREE_F, CS_STARTS_AGREE_U), the
                                first fits to the noise, or CS_STARTS_AUTO
                                have run */
  int nhorizons;             /* fit, least squares: the stages before the whole
                                records (0: none) */
  double horizon[8];         /* their spans: fractions in (0, 1) of each
                                record's window, increasing */
  int horizons_given;        /* 1: horizons = ... in the study; else the
                                default (CS_HORIZON_DEFAULT when a fit record
                                simulates a mass: crane, spring, force) */
  int init;                  /* csInitMode: where the first start comes from */
} csOptimSpec;

/* starts = auto: at most this many starts; two agree when their objectives
 * differ by less than CS_STARTS_AGREE_F (one unit of the noise-normalised
 * sum of squares: no difference the data can tell) and every variable by
 * less than CS_STARTS_AGREE_U of its range in the search coordinates; a
 * start that fits to the noise ends them, its objective within
 * CS_STARTS_NOISE_FIT of the records' weights (their mean squared
 * residuals about 1: no start can do better) */
#define CS_STARTS_AUTO 8
#define CS_STARTS_AGREE_F 1.0
#define CS_STARTS_AGREE_U 1e-3
#define CS_STARTS_NOISE_FIT 1.05
/* ... and they end when the first CS_STARTS_FAR_N starts after the first
 * all ended more than CS_STARTS_FAR times above its objective (the
 * data's basin far narrower than the box the starts are drawn from), if
 * the first ended within CS_STARTS_FAR_FIT of the records' weights (a
 * first start far from the noise is a local minimum that a later start
 * may leave: set (c) truth 15, first at 1.4e3 times the noise, two starts
 * 100 times above it, the fifth at the truth) */
#define CS_STARTS_FAR 100.0
#define CS_STARTS_FAR_N 2
#define CS_STARTS_FAR_FIT 2.0

/* optimize.init: the first start of a fit */
typedef enum {
  CS_INIT_AUTO,              /* inverse when a fit record is a rig record (and
                                its objective is the lower), else given */
  CS_INIT_INVERSE,           /* the equation-error estimate from the rig records
                                (init.c), for the variables it gives */
  CS_INIT_GIVEN              /* the starts of [variables] */
} csInitMode;

/* the sweep modes, in the order of their table in study.c */
typedef enum { CS_SWEEP_GRID, CS_SWEEP_ZIP, CS_SWEEP_LHS, CS_SWEEP_RANDOM, CS_SWEEP_SOBOL, CS_SWEEP_MORRIS,
               CS_SWEEP_COUNT } csSweepMode;

/* the mode's word in a study file */
const char *cs_sweep_mode_name(csSweepMode m);

typedef struct {
  const csParamInfo *param;  /* the swept registry parameter */
  int line;                  /* line in the study file */
  int sampled;               /* 1: a distribution (lhs, random, sobol,
                                morris), 0: list */
  int dist;                  /* csDistKind of a sampled axis */
  double arg[3];             /* its arguments (parameter's unit) */
  int fit;                   /* 1: drawn jointly from from_fit's estimate */
  int log;                   /* range on a log scale */
  double lo, hi;             /* range */
  int n;                     /* list length */
  double *values;            /* list values (enum: choice index) */
} csAxis;

typedef struct {
  char file[256];            /* the study file */
  char name[64];             /* [study] name: results/<name> */
  csStudyKind kind;          /* [study] kind (its name: cs_study_kind()) */
  char description[256];
  char model_file[300];      /* resolved path, "" for the embedded crane */
  int compare_friction;      /* compare = friction */
  int timeseries;            /* write each case's time series */
  csSweepMode mode;
  unsigned long long seed;
  int samples;               /* lhs / random; sobol: N; morris: r */
  int levels;                /* morris: p (default 4) */
  int levels_line;
  char from_fit[300];        /* fit.csv of from_fit, "" without */
  int nfit;                  /* its parameters: the last nfit axes */
  double fit_mean[CS_MAX_AXES], fit_sd[CS_MAX_AXES]; /* in the search space */
  double fit_corr[CS_MAX_AXES * CS_MAX_AXES];
  double *unit;              /* sobol / morris: the unit-cube design,
                                npoints x naxes */
  int naxes;
  csAxis axis[CS_MAX_AXES];
  int npoints;               /* sweep points */
  double *point;             /* npoints x naxes values */
  int nvariants;             /* 1, or 2 with compare = friction */
  csModel *base;             /* the base model (finalized copy checked) */
  int nvars;                 /* tune and fit */
  csVariable var[CS_MAX_VARS];
  int nterms, ncons;
  csTerm term[CS_MAX_TERMS];
  csConstraint con[CS_MAX_TERMS];
  csOptimSpec opt;
  /* a tune's [scenarios]: a grid (the first axis slowest) or a sample over
   * parameters other than the variables; every evaluation runs every
   * scenario */
  int nscen_axes;
  csAxis scen_axis[CS_MAX_AXES];
  int nscen;                 /* scenarios (0: none) */
  csSweepMode scen_mode;     /* grid (lists), lhs or random (distributions
                                drawn once: the same scenarios at every
                                evaluation) */
  int scen_samples;          /* lhs / random: the scenarios drawn */
  unsigned long long scen_seed;
  double *scen_point;        /* nscen x nscen_axes values */
  int nrecords;              /* fit: the measured records */
  csRecord *record;
  char *text;                /* the study file's bytes */
  long text_len;
} csStudy;

/* read, check and expand a study; every error names file, line and key */
csStatus cs_study_load(const char *path, csStudy **out, csError *err);
void cs_study_free(csStudy *s);

int cs_study_cases(const csStudy *s);

/* the finalized model of case k */
csStatus cs_study_case_model(const csStudy *s, int k, csModel *m, csError *err);

/* tune / fit: the finalized model with the variables at x[nvars] (values
 * in the parameters' units) */
csStatus cs_study_point_model(const csStudy *s, const double *x, csModel *m,
                              csError *err);

/* the smallest and largest value of scenario axis a over the scenarios */
double cs_study_scen_min(const csStudy *s, int a);
double cs_study_scen_max(const csStudy *s, int a);

/* tune with [scenarios]: the finalized model of scenario k with the
 * variables at x */
csStatus cs_study_scenario_model(const csStudy *s, int k, const double *x, csModel *m,
                                 csError *err);

/* fit: the finalized model of record r with the variables at x */
csStatus cs_study_record_model(const csStudy *st, int r, const double *x, csModel *m,
                               csError *err);

/* a 64-bit fingerprint of everything that determines the cases' results */
unsigned long long cs_study_fingerprint(const csStudy *s);

/* about what a run of the study will write, in bytes, and what most of it
 * is (into what, for the message of a refusal) */
double cs_estimate_study(const csStudy *st, char *what, size_t n);

/* a least-squares stage's evaluations at most: maxeval, but, unless the
 * study gives maxeval, CS_LSQ_SHORT_STEPS steps of n + 1 in a horizon
 * stage before the whole records (last 0) and in every start after the
 * first (start > 0: the data's start, or the given one, gets the long
 * search; a Latin hypercube point from far off rarely converges, and
 * starts = auto would spend 8 long searches on a record none of them fits) */
static inline int cs_lsq_stage_maxeval(const csStudy *st, int last, int start) {
  int h = CS_LSQ_SHORT_STEPS * (st->nvars + 1);
  return st->opt.maxeval_given || (last && start == 0) || st->opt.maxeval < h ? st->opt.maxeval : h;
}

#endif
