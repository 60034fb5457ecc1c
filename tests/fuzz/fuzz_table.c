/* fuzz_table.c - libFuzzer harness: a drive table (t, q) read, prepared
 * and evaluated as a driving function. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "cs_csv.h"
#include "cs_drive.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  csTable t;
  csError err;
  csCsvOptions o = {1, 0, 2, 2, "the drive table"};
  if (cs_csv_parse((const char *)data, size, "fuzz.csv", &o, &t, &err) != CS_OK) return 0;
  double *tt = malloc(sizeof(double) * (size_t)t.nrows), *q = malloc(sizeof(double) * (size_t)t.nrows);
  csModel m;
  cs_model_default(&m);
  for (int k = 0; tt && q && k < t.nrows; k++) {
    tt[k] = cs_table_at(&t, k, 0);
    q[k] = cs_table_at(&t, k, 1);
  }
  if (tt && q && cs_model_set_table(&m, 0, tt, q, t.nrows, &err) == CS_OK) {
    double qq, qd;
    for (int k = -2; k <= 2 * t.nrows + 2; k++) cs_drive_eval(&m.drive[0].ref, 0.5 * k, &qq, &qd);
    cs_model_finalize(&m, &err);
  }
  cs_model_release(&m);
  free(tt);
  free(q);
  cs_table_free(&t);
  return 0;
}
