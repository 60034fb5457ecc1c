/* test_config.c - model files through inih and --set: good input applies,
 * every kind of bad input names file, line and key. */
#include <string.h>

#include "check.h"
#include "cs_config.h"
#include "cs_params.h"

#ifndef DATA
#define DATA "tests/data/"
#endif

static void expect(const char *file, csStatus code, int line, const char *key) {
  static csModel m;
  cs_model_default(&m);
  csError err;
  cs_error_clear(&err);
  csStatus st = cs_config_load(&m, file, &err);
  if (st == CS_OK) st = cs_model_finalize(&m, &err);
  char msg[1024];
  cs_error_format(&err, msg, sizeof msg);
  CHECK(st == code, "%s: status %s, expected %s (%s)", file, cs_status_name(st), cs_status_name(code), msg);
  if (line > 0)
    CHECK(err.line == line && strstr(msg, file) != NULL, "%s: line %d, expected %d (%s)", file, err.line, line, msg);
  if (key) CHECK(strcmp(err.key, key) == 0, "%s: key '%s', expected '%s'", file, err.key, key);
  NOTE("%s -> %s", file, msg);
}

int main(void) {
  static csModel m;
  csError err;

  /* a good file */
  cs_model_default(&m);
  CHECK(cs_config_load(&m, DATA "good.ini", &err) == CS_OK, "good.ini: %s", err.msg);
  CHECK(m.duration == 0.5 && m.initial == CS_INIT_UNLOADED && m.load_mass == 750, "values applied");
  CHECK(m.face[CS_F5].mu_k == 0.09 && m.face[CS_F2B].sigma0 == 2e5 && m.face[CS_F3A].sigma0 == 1e5,
        "group and per-joint sections");
  CHECK(m.alpha2 > 1.361 && m.alpha2 < 1.362, "degrees in a file");
  CHECK(cs_model_finalize(&m, &err) == CS_OK, "finalize");

  /* --set */
  CHECK(cs_config_set_arg(&m, "rope.stiffness=3e6", &err) == CS_OK && m.rope_stiff == 3e6, "--set");
  CHECK(cs_config_set_arg(&m, "rope.stifness=3e6", &err) == CS_ERR_UNKNOWN_KEY &&
        strcmp(err.file, "--set") == 0 && strstr(err.msg, "rope.stiffness"), "--set suggestion");
  CHECK(cs_config_set_arg(&m, "rope.stiffness", &err) == CS_ERR_PARSE, "--set without =");
  CHECK(cs_config_set_arg(&m, "=3", &err) == CS_ERR_PARSE, "--set without a name");
  CHECK(cs_config_set_arg(&m, "sim.dt=-1", &err) == CS_ERR_BOUNDS, "--set out of bounds");

  /* bad files */
  expect(DATA "bad_unknown.ini", CS_ERR_UNKNOWN_KEY, 5, "rope.lenght");
  expect(DATA "bad_syntax.ini", CS_ERR_PARSE, 3, NULL);
  expect(DATA "bad_value.ini", CS_ERR_PARSE, 2, "load.mass");
  expect(DATA "bad_bounds.ini", CS_ERR_BOUNDS, 3, "load.mass");
  expect(DATA "bad_duplicate.ini", CS_ERR_PARSE, 4, "rope.length");
  expect(DATA "bad_long.ini", CS_ERR_PARSE, 2, NULL);
  expect(DATA "bad_consistency.ini", CS_ERR_INVALID, 0, "joint2.dC");
  expect(DATA "no_such_file.ini", CS_ERR_IO, 0, NULL);
  return check_done("test_config");
}
