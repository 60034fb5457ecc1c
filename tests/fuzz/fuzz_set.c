/* fuzz_set.c - libFuzzer harness: --set NAME=VALUE arguments (one per
 * line of the input) on the default crane. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cs_config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = malloc(size + 1);
  if (!text) return 0;
  memcpy(text, data, size);
  text[size] = '\0';
  csModel m;
  cs_model_default(&m);
  csError err;
  char *save;
  for (char *line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save))
    cs_config_set_arg(&m, line, &err);
  cs_model_finalize(&m, &err);
  free(text);
  return 0;
}
