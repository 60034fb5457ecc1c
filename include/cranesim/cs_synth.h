/* cs_synth.h - synthetic measurements from a time series (cranesim synth):
 * chosen columns (renamed NEW=OLD), every n-th row, seeded Gaussian noise
 * per column, so that the same command gives the same file. */
#ifndef CS_SYNTH_H
#define CS_SYNTH_H

#include "cs_status.h"

enum { CS_SYNTH_MAX_NOISE = 64 };

typedef struct {
  const char *in, *out;      /* CSV files */
  const char *columns;       /* "A,B,NEW=OLD" */
  long every;                /* keep every n-th row, >= 1 */
  int nnoise;
  const char *noise[CS_SYNTH_MAX_NOISE]; /* "COL=SIGMA", COL an output column */
  unsigned long long seed;
} csSynthSpec;

/* write the synthetic file; *rows: the data rows written */
csStatus cs_synth(const csSynthSpec *spec, int *rows, csError *err);

#endif
