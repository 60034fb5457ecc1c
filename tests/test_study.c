/* test_study.c - study files: parsing, the base model, sweep expansion
 * (counts and order), and every kind of bad study with file, line, key. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "study_check.h"
#include "cs_math.h"
#include "cs_study.h"
#include "cs_params.h"
#include "study_impl.h"

#define S "tests/data/studies/"

/* a sweep or variable value: trimmed and read by the registry; one too long
 * for its buffer is refused, never cut short */
static void test_param_value(void) {
  const csParamInfo *p = cs_param_find("load.mass");
  double v = 0;
  csError err;
  cs_error_clear(&err);
  CHECK(p && cs_study_param_value(p, "  900 ", &v, &err) == CS_OK && v == 900, "a padded value: %g", v);
  char text[300];
  memset(text, ' ', sizeof text);
  memcpy(text, "1000", 4);
  text[sizeof text - 1] = '\0';
  cs_error_clear(&err);
  csStatus st = p ? cs_study_param_value(p, text, &v, &err) : CS_ERR_ARG;
  CHECK(st == CS_ERR_PARSE && strstr(err.msg, "too long") && strcmp(err.key, "load.mass") == 0,
        "a 299-character value: %s (%s)", cs_status_name(st), err.msg);
}

int main(void) {
  test_param_value();
  csStudy *st;
  csError err;
  static csModel m;
  const double deg = CS_PI / 180;

  /* grid: 3 x 2 x 2 = 12 cases, the first axis slowest */
  if (cs_study_load(S "grid.ini", &st, &err) != CS_OK) {
    CHECK(0, "grid: %s", err.msg);
    return check_done("test_study");
  }
  CHECK(cs_study_cases(st) == 12 && st->npoints == 12 && st->nvariants == 1, "grid cases %d", cs_study_cases(st));
  CHECK(strcmp(st->name, "grid") == 0 && st->base->duration == 0.05 && st->base->friction == 0, "base model");
  CHECK(cs_study_case_model(st, 0, &m, &err) == CS_OK && m.load_mass == 500 &&
        fabs(m.alpha2 - 75 * deg) < 1e-15 && m.unilateral == 0, "case 0");
  CHECK(cs_study_case_model(st, 1, &m, &err) == CS_OK && m.load_mass == 500 && m.unilateral == 1, "case 1: last axis fastest");
  CHECK(cs_study_case_model(st, 2, &m, &err) == CS_OK && fabs(m.alpha2 - 80 * deg) < 1e-15, "case 2");
  CHECK(cs_study_case_model(st, 11, &m, &err) == CS_OK && m.load_mass == 1500 &&
        fabs(m.alpha2 - 80 * deg) < 1e-15 && m.unilateral == 1, "case 11");
  CHECK(cs_study_case_model(st, 12, &m, &err) == CS_ERR_ARG, "no case 12");
  unsigned long long fp = cs_study_fingerprint(st);
  cs_study_free(st);
  CHECK(cs_study_load(S "grid.ini", &st, &err) == CS_OK && cs_study_fingerprint(st) == fp, "fingerprint is stable");
  cs_study_free(st);

  /* zip: 4 cases, linspace and logspace end points exact */
  CHECK(cs_study_load(S "zip.ini", &st, &err) == CS_OK, "zip: %s", err.msg);
  CHECK(cs_study_cases(st) == 4, "zip cases %d", cs_study_cases(st));
  cs_study_case_model(st, 1, &m, &err);
  CHECK(fabs(m.load_mass - 833.3333333333334) < 1e-9 && fabs(m.rope_stiff - 1e5 * pow(100, 1.0 / 3)) < 1e-6, "zip case 1: %g %g", m.load_mass, m.rope_stiff);
  cs_study_case_model(st, 3, &m, &err);
  CHECK(m.load_mass == 1500 && m.rope_stiff == 1e7, "zip end points");
  cs_study_free(st);

  /* lhs: 10 samples x 2 variants; one sample per stratum on each axis,
   * reproducible from the seed */
  CHECK(cs_study_load(S "lhs.ini", &st, &err) == CS_OK, "lhs: %s", err.msg);
  CHECK(cs_study_cases(st) == 20 && st->npoints == 10, "lhs cases %d", cs_study_cases(st));
  int strata[10] = {0}, lstrata[10] = {0}, inrange = 1;
  for (int p = 0; p < 10; p++) {
    double mu = st->point[p * 2], s0 = st->point[p * 2 + 1];
    inrange &= mu >= 0.05 && mu <= 0.1 && s0 >= 1e4 && s0 <= 1e6;
    strata[(int)((mu - 0.05) / 0.005)]++;
    lstrata[(int)(log10(s0 / 1e4) / 0.2)]++;
  }
  int one = 1;
  for (int i = 0; i < 10; i++) one &= strata[i] == 1 && lstrata[i] == 1;
  CHECK(inrange && one, "Latin hypercube: one sample per stratum");
  cs_study_case_model(st, 4, &m, &err);
  CHECK(m.friction == 1 && m.face[3].mu_k == st->point[2 * 2], "case 4 = point 2, friction on");
  cs_study_case_model(st, 5, &m, &err);
  CHECK(m.friction == 0 && m.face[3].mu_k == st->point[2 * 2], "case 5 = point 2, friction off");
  double first = st->point[0];
  cs_study_free(st);
  CHECK(cs_study_load(S "lhs.ini", &st, &err) == CS_OK && st->point[0] == first, "same seed, same samples");
  cs_study_free(st);

  /* a model file relative to the study, then the study's own overrides */
  CHECK(cs_study_load(S "model_ref.ini", &st, &err) == CS_OK, "model_ref: %s", err.msg);
  CHECK(st->base->load_mass == 800 && st->base->duration == 0.5 && cs_study_cases(st) == 1,
        "model file then overrides: %g %g", st->base->load_mass, st->base->duration);
  cs_study_free(st);

  /* bad studies */
  check_study_bad(S "bad_name.ini", NULL, CS_ERR_UNKNOWN_KEY, 5, "load.mas", NULL);
  check_study_bad(S "bad_zip.ini", NULL, CS_ERR_INVALID, 6, "rope.length", NULL);
  check_study_bad(S "bad_lhs_list.ini", NULL, CS_ERR_INVALID, 6, "load.mass", NULL);
  check_study_bad(S "bad_grid_range.ini", NULL, CS_ERR_INVALID, 5, "load.mass", NULL);
  check_study_bad(S "bad_bounds.ini", NULL, CS_ERR_BOUNDS, 4, "load.mass", NULL);
  check_study_bad(S "bad_compare.ini", NULL, CS_ERR_INVALID, 5, "friction", NULL);
  check_study_bad(S "bad_kind.ini", NULL, CS_ERR_PARSE, 3, "study.kind", NULL);
  check_study_bad(S "bad_key.ini", NULL, CS_ERR_UNKNOWN_KEY, 3, "study.colour", NULL);
  check_study_bad(S "bad_range.ini", NULL, CS_ERR_INVALID, 6, "load.mass", NULL);
  check_study_bad(S "bad_log.ini", NULL, CS_ERR_INVALID, 5, "rope.damping", NULL);
  check_study_bad(S "bad_model_key.ini", NULL, CS_ERR_UNKNOWN_KEY, 4, "rope.lenght", NULL);
  check_study_bad(S "bad_args.ini", NULL, CS_ERR_PARSE, 5, "load.mass", NULL);
  check_study_bad(S "bad_noname.ini", NULL, CS_ERR_INVALID, 0, "study.name", NULL);
  check_study_bad(S "bad_case.ini", NULL, CS_ERR_INVALID, 0, "drive5.delta", NULL);
  check_study_bad(S "no_such_study.ini", NULL, CS_ERR_IO, 0, NULL, NULL);
  return check_done("test_study");
}
