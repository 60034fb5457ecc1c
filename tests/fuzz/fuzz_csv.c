/* fuzz_csv.c - libFuzzer harness: measured data as CSV (header, comments,
 * missing cells). */
#include <stddef.h>
#include <stdint.h>

#include "cs_csv.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  csTable t;
  csError err;
  csCsvOptions o = {0, 1, 0, 1, "the data file"};
  if (cs_csv_parse((const char *)data, size, "fuzz.csv", &o, &t, &err) == CS_OK) {
    double s = 0;
    for (int r = 0; r < t.nrows; r++)
      for (int c = 0; c < t.ncols; c++) s += cs_table_at(&t, r, c);
    (void)s;
    cs_table_free(&t);
  }
  return 0;
}
