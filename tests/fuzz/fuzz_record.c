/* fuzz_record.c - libFuzzer harness for measured records: a study's text
 * and its data files in one input, in parts separated by a line "#%%"
 * (the study first, then d1.csv, d2.csv, ... up to four), written to a
 * private folder (mkdtemp, in the working folder) and read as `cranesim
 * check` and `run` read them: the whole [data.NAME] path (the files, their
 * clocks, t_shift, scale, offset, the window, the kinds' settings, gaps and
 * epoch-like clocks, the noise, the record's model and span), the output
 * estimate, and a fit's start from its data (init.c).  Every file is
 * removed after each input and the folder when the run ends; an input that
 * crashes is kept by libFuzzer itself. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cs_optim.h"
#include "cs_results.h"
#include "cs_study.h"

enum { MAX_PARTS = 5 };
static char folder[64];

static void remove_folder(void) {
  char p[128];
  snprintf(p, sizeof p, "%s/study.ini", folder);
  unlink(p);
  for (int k = 1; k < MAX_PARTS; k++) {
    snprintf(p, sizeof p, "%s/d%d.csv", folder, k);
    unlink(p);
  }
  if (folder[0]) rmdir(folder);
}

static int put(const char *name, const uint8_t *data, size_t n) {
  char p[128];
  snprintf(p, sizeof p, "%s/%s", folder, name);
  FILE *f = fopen(p, "wb");
  if (!f) return -1;
  fwrite(data, 1, n, f);
  return fclose(f);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (!folder[0]) {
    snprintf(folder, sizeof folder, "cs_fuzz_record_XXXXXX");
    if (!mkdtemp(folder)) {
      folder[0] = '\0';
      return 0;
    }
    atexit(remove_folder);
  }
  static const char sep[] = "\n#%%\n";
  const size_t ns = sizeof sep - 1;
  size_t at = 0;
  for (int part = 0; part < MAX_PARTS; part++) {
    size_t end = at;
    while (end < size && !(end + ns <= size && memcmp(data + end, sep, ns) == 0)) end++;
    char name[16];
    if (part == 0) snprintf(name, sizeof name, "study.ini");
    else snprintf(name, sizeof name, "d%d.csv", part);
    put(name, data + at, end - at);
    if (end >= size) break;
    at = end + ns;
  }
  char path[128];
  snprintf(path, sizeof path, "%s/study.ini", folder);
  csStudy *st;
  csError err;
  if (cs_study_load(path, &st, &err) == CS_OK) {
    char what[300], note[600];
    (void)cs_estimate_study(st, what, sizeof what);
    if (st->kind == CS_KIND_FIT) {
      double x[CS_MAX_VARS];
      (void)cs_fit_data_start(st, x, NULL, 1, note, sizeof note, NULL, &err);
    }
    cs_study_free(st);
  }
  char p[128];
  unlink(path);
  for (int k = 1; k < MAX_PARTS; k++) {
    snprintf(p, sizeof p, "%s/d%d.csv", folder, k);
    unlink(p);
  }
  return 0;
}
