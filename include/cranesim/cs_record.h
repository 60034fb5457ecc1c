/* cs_record.h - measured records of a fit: [data] and any number of
 * [data.NAME] sections of a study file.
 *
 * A record is one measurement: one or several CSV files (as people have
 * them: comments, a byte-order mark, CRLF, columns in any order, extra
 * columns, missing cells; each file with its own clock and time shift),
 * the channels fitted (time-series columns of the crane, or F, x, v, u of
 * the friction rig), each with a scale and an offset, the noise of each
 * channel, a time window, and its own settings: a registry parameter its
 * kind uses, written in its section, applies to this record's simulation
 * only.  role = validate keeps a record out of the
 * objective; its residuals at the fitted parameters are reported beside the
 * others.
 *
 * Residuals are (simulated - measured) / noise, so a channel counts by how
 * well it is measured, never by the size of its signal; the objective is
 * the sum over fit records of weight x the mean squared residual of the
 * record, so a long record does not drown a short one. */
#ifndef CS_RECORD_H
#define CS_RECORD_H

#include "cs_csv.h"
#include "cs_model.h"
#include "cs_rig.h"

enum { CS_MAX_CHANNELS = 16, CS_MAX_RECORDS = 32, CS_MAX_FILES = 8 };

/* what the record measured, and so how it is simulated */
typedef enum {
  CS_REC_CRANE,              /* the crane: time-series channels at times t */
  CS_REC_RIG_STEADY,         /* rig, (v, F): steady friction at constant speeds */
  CS_REC_RIG_VELOCITY,       /* rig, (t, v, F): the measured velocity imposed */
  CS_REC_RIG_DISPLACEMENT,   /* rig, (t, x, F): the measured displacement imposed */
  CS_REC_RIG_SPRING,         /* rig, (t, x | v | u): the mass pulled through a spring */
  CS_REC_RIG_FORCE,          /* rig, (t, u, x | v): the mass driven by a measured force u */
  CS_REC_NKINDS
} csRecordKind;

/* one kind of record: a row of the one table of kinds (record.c) */
typedef struct {
  const char *name;          /* "velocity" (input = velocity), ... */
  const char *input;         /* the input column (v, x, u); NULL: none */
  int timed;                 /* 1: the data have a time column t */
  int experiment;            /* its csRigExperiment; -1: the crane, or the
                                steady curve in closed form */
  int drifts;                /* 1: simulates a mass, whose motion drifts from
                                the data's from wrong parameters (horizons) */
  const char *channels;      /* the channels it fits, "x v u"; NULL: any
                                time-series column (the crane) */
  const char *default_channels; /* without channels = ...; NULL: none */
  const char *settings;      /* the registry parameters it uses, "rig.fc
                                ..."; NULL: every parameter but rig.* (the
                                crane, which alone may have model = ...) */
} csRecordKindInfo;

/* the row of a kind (NULL for none) */
const csRecordKindInfo *cs_record_kind(int kind);

/* 1 when a record of the kind uses the registry parameter `name` */
int cs_record_kind_uses(int kind, const char *name);

typedef enum { CS_ROLE_FIT, CS_ROLE_VALIDATE } csRecordRole;

/* where a channel's noise came from */
typedef enum { CS_NOISE_GIVEN, CS_NOISE_WEIGHTS, CS_NOISE_DATA, CS_NOISE_RESIDUALS } csNoiseSource;

/* one file of a record: its own clock */
typedef struct {
  csTable tab;               /* the file as read */
  double t_shift;            /* s, added to its times */
  int t_col;                 /* its column t; -1 for a steady table */
} csRecordFile;

typedef struct {
  char name[48];             /* the column name */
  int file;                  /* its file (index into the record's files) */
  int col;                   /* its column there */
  int sim;                   /* time-series column (crane) or CS_RIG_F .. U */
  double scale, offset;      /* the value used is scale x the file's + offset */
  double noise;              /* its standard deviation, in its unit (scaled) */
  int source;                /* csNoiseSource */
  int missing;               /* missing cells of its file in the window */
} csChannel;

/* A record's channels may come from several files, each with its own time
 * column: nothing is resampled.  The window's samples of every file are
 * merged into one increasing list of times t (a steady table: its speeds,
 * in the file's order); a channel has a value at the times of its own
 * file's samples and NaN (missing) at the others', so residuals, noise and
 * reports see each channel at its own times. */
typedef struct {
  char name[48];             /* "data" for [data], NAME for [data.NAME] */
  int line;                  /* the first line of its section */
  int kind;                  /* csRecordKind */
  int role;                  /* csRecordRole */
  double weight;             /* of its mean square in the objective, >= 0 */
  struct {
    char file[1100];         /* its files, for messages: "a.csv, b.csv" */
  } data;
  int nfiles;
  csRecordFile file[CS_MAX_FILES];
  double t_start, t_end;     /* s, the window (on each file's shifted clock) */
  int in_file, in_col;       /* the file and column of the input (v, x or u); -1 */
  double in_scale, in_offset;/* the input used is in_scale x the file's + in_offset */
  int inertia;               /* imposed motion with rig.mass set by the record:
                                the force is friction + mass x acceleration */
  int nch;
  csChannel ch[CS_MAX_CHANNELS];
  int nrows;                 /* the merged samples in the window */
  double *t;                 /* nrows: s, their (shifted) times; or v for steady */
  double *val;               /* nrows x nch: the channels' values used (scaled),
                                NaN where missing or not sampled */
  int ndrive;                /* the rig's drive: its samples (the input file's
                                rows, or for a spring pull every file's) */
  double *tdrive;            /* ndrive: s, their shifted times */
  double *drive;             /* ndrive: the input used there; NULL for a pull */
  int nres;                  /* residuals: the samples of all channels present */
  csModel *model;            /* the study's base model with this record's
                                settings (owned) */
  double duration;           /* s, simulated */
  double t_origin;           /* s: a rig record on an epoch-like clock is
                                simulated from its first sample: t and tdrive
                                are the file's (shifted) times minus this
                                (0 otherwise); residuals.csv adds it back */
  char note[600];            /* what its times look like (a Unix clock, a
                                simulation far longer than the record, a
                                gap), for cranesim check and run; "" when none */
} csRecord;

/* the value of channel c at window row i (NaN: missing) */
static inline double cs_record_value(const csRecord *r, int c, int i) {
  return r->val[(size_t)i * (size_t)r->nch + (size_t)c];
}

void cs_record_free(csRecord *r);

/* the standard deviation of the noise in channel c estimated from the data
 * alone: the robust spread (1.4826 MAD) of each sample's departure from the
 * line through its neighbours, scaled to one sample's noise */
double cs_record_noise_estimate(const csRecord *r, int c);

/* the kind's name: "crane", "velocity", "displacement", "steady",
 * "spring", "force" */
const char *cs_record_kind_name(int kind);

#endif
