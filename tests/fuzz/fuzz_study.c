/* fuzz_study.c - libFuzzer harness: a study file, read from a temporary
 * file as `cranesim check` reads it (sections, sweeps, optimisation,
 * measured records).  The file is written in the working folder, where
 * scripts/fuzz.sh puts the data files of the seeds (tests/data/optim/),
 * so that a record's files, channels, clocks and scales are read; it is
 * removed after every input (none is left when the run ends). */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <unistd.h>

#include "cs_study.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static char path[64];
  if (!path[0]) snprintf(path, sizeof path, "cs_fuzz_study_%d.ini", (int)getpid());
  FILE *f = fopen(path, "wb");
  if (!f) return 0;
  fwrite(data, 1, size, f);
  fclose(f);
  csStudy *st;
  csError err;
  if (cs_study_load(path, &st, &err) == CS_OK) cs_study_free(st);
  unlink(path);
  return 0;
}
