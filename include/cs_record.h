/* cs_record.h - measured records of a fit: [data] and any number of
 * [data.NAME] sections of a study file.
 *
 * A record is one measurement: a CSV file (as people have them: comments, a
 * byte-order mark, CRLF, columns in any order, extra columns, missing
 * cells), the channels fitted (time-series columns of the crane, or F, x, v,
 * u of the friction rig), the noise of each channel, a time window, and its
 * own settings: any registry parameter written in its section applies to
 * this record's simulation only.  role = validate keeps a record out of the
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

enum { CS_MAX_CHANNELS = 16, CS_MAX_RECORDS = 32 };

/* what the record measured, and so how it is simulated */
typedef enum {
  CS_REC_CRANE,              /* the crane: time-series channels at times t */
  CS_REC_RIG_STEADY,         /* rig, (v, F): steady friction at constant speeds */
  CS_REC_RIG_VELOCITY,       /* rig, (t, v, F): the measured velocity imposed */
  CS_REC_RIG_DISPLACEMENT,   /* rig, (t, x, F): the measured displacement imposed */
  CS_REC_RIG_SPRING,         /* rig, (t, x | v | u): the mass pulled through a spring */
  CS_REC_RIG_FORCE           /* rig, (t, u, x | v): the mass driven by a measured force u */
} csRecordKind;

typedef enum { CS_ROLE_FIT, CS_ROLE_VALIDATE } csRecordRole;

/* where a channel's noise came from */
typedef enum { CS_NOISE_GIVEN, CS_NOISE_WEIGHTS, CS_NOISE_DATA, CS_NOISE_RESIDUALS } csNoiseSource;


typedef struct {
  char name[48];             /* the column name */
  int col;                   /* its column in the data */
  int sim;                   /* time-series column (crane) or CS_RIG_F .. U */
  double noise;              /* its standard deviation, in its unit */
  int source;                /* csNoiseSource */
  int missing;               /* missing samples in the window */
} csChannel;

typedef struct {
  char name[48];             /* "data" for [data], NAME for [data.NAME] */
  int line;                  /* the first line of its section */
  int kind;                  /* csRecordKind */
  int role;                  /* csRecordRole */
  double weight;             /* of its mean square in the objective, >= 0 */
  csTable data;              /* the file as read */
  double t_shift;            /* s, added to the file's times */
  double t_start, t_end;     /* s, the window (on the shifted clock) */
  int t_col, in_col;         /* columns of t and of the input (v, x or u); -1 */
  int nch;
  csChannel ch[CS_MAX_CHANNELS];
  int nrows;                 /* rows in the window */
  int *row;                  /* nrows: their rows in data */
  double *t;                 /* nrows: s, their (shifted) times; or v for steady */
  int nres;                  /* residuals: the samples of all channels present */
  csModel *model;            /* the study's base model with this record's
                                settings (owned) */
  double duration;           /* s, simulated */
} csRecord;

/* the value of channel c at window row i (NaN: missing) */
static inline double cs_record_value(const csRecord *r, int c, int i) {
  return cs_table_at(&r->data, r->row[i], r->ch[c].col);
}

/* the input column (v, x or u) at window row i */
static inline double cs_record_input(const csRecord *r, int i) {
  return cs_table_at(&r->data, r->row[i], r->in_col);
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
