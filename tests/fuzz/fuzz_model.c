/* fuzz_model.c - libFuzzer harness: a model file (INI text through inih and
 * the registry, drive tables relative to it) applied to the default crane. */
#include <stddef.h>
#include <stdint.h>

#include "cs_config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  csIni ini;
  csError err;
  if (cs_ini_parse((const char *)data, size, "fuzz.ini", &ini, &err) != CS_OK) return 0;
  csModel m;
  cs_model_default(&m);
  if (cs_config_apply(&m, &ini, NULL, &err) == CS_OK) cs_model_finalize(&m, &err);
  cs_model_release(&m);
  cs_ini_free(&ini);
  return 0;
}
