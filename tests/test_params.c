/* test_params.c - the parameter registry: names, defaults within bounds,
 * setting by text with units, groups, bad values, suggestions. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "cs_friction.h"
#include "cs_math.h"
#include "cs_params.h"

int main(void) {
  static csModel m;
  cs_model_default(&m);
  csError err;

  /* names the issue requires */
  static const char *const required[] = {
      "sim.duration", "sim.dt", "sim.integrator", "sim.initial", "sim.output_dt",
      "friction", "load.mass", "rope.length", "lugre.sigma0", "lugre.sigma1",
      "lugre.sigma2", "lugre.mu_s", "lugre.mu_k", "lugre.v_s"};
  for (size_t i = 0; i < sizeof required / sizeof *required; i++)
    CHECK(cs_param_find(required[i]) != NULL, "missing parameter %s", required[i]);

  /* every default lies within its bounds, names are unique and described */
  int n = cs_param_count(), dup = 0, bad = 0;
  NOTE("%d registered parameters", n);
  for (int i = 0; i < n; i++) {
    const csParamInfo *p = cs_param_at(i);
    double v = cs_param_get(&m, p);
    if (p->type != CS_PARAM_ENUM) {
      int lo_ok = (p->flags & CS_LO_OPEN) ? v > p->lo : v >= p->lo;
      if (!(lo_ok && v <= p->hi)) {
        bad++;
        fprintf(stderr, "%s default %g outside its bounds\n", p->name, v);
      }
    }
    if (!(p->desc && p->desc[0] && p->unit && p->unit[0])) bad++;
    for (int j = i + 1; j < n; j++)
      if (strcmp(p->name, cs_param_at(j)->name) == 0) {
        dup++;
        fprintf(stderr, "duplicate name %s\n", p->name);
      }
  }
  CHECK(bad == 0, "%d defaults outside bounds or entries without unit/description", bad);
  CHECK(dup == 0, "%d duplicate names", dup);

  /* setting values */
  CHECK(cs_param_set(&m, "rope.length", "4.5", &err) == CS_OK && m.rope_l0 == 4.5, "rope.length");
  CHECK(cs_param_set(&m, "rope.length", " 5 m ", &err) == CS_OK && m.rope_l0 == 5, "value with its unit");
  CHECK(cs_param_set(&m, "column.alpha", "75 deg", &err) == CS_OK &&
        fabs(m.alpha2 - 75 * CS_PI / 180) < 1e-15, "degrees for a rad parameter");
  CHECK(cs_param_set(&m, "friction", "off", &err) == CS_OK && m.friction == 0, "enum off");
  CHECK(cs_param_set(&m, "sim.initial", "unloaded", &err) == CS_OK && m.initial == CS_INIT_UNLOADED, "enum");
  CHECK(cs_param_set(&m, "friction.fp_maxit", "20", &err) == CS_OK && m.fp_maxit == 20, "int");

  /* groups set every face, per-joint names their faces, per-face one */
  CHECK(cs_param_set(&m, "lugre.sigma0", "2e5", &err) == CS_OK, "group");
  int all = 1;
  for (int f = 0; f < CS_NF; f++) all &= m.face[f].sigma0 == 2e5;
  CHECK(all, "lugre.sigma0 sets all ten faces");
  cs_param_set(&m, "lugre.j3.mu_k", "0.08", &err);
  CHECK(m.face[CS_F3A].mu_k == 0.08 && m.face[CS_F3B].mu_k == 0.08 && m.face[CS_F3C].mu_k == 0.08 &&
        m.face[CS_F2C].mu_k == 0.10 && m.face[CS_F4A].mu_k == 0.10, "lugre.j3.mu_k sets joint 3 only");
  cs_param_set(&m, "lugre.j4B.v_s", "0.02", &err);
  CHECK(m.face[CS_F4B].v_s == 0.02 && m.face[CS_F4A].v_s == 0.01, "per-face name");

  /* errors: each with its code and key */
  CHECK(cs_param_set(&m, "rope.lenght", "3", &err) == CS_ERR_UNKNOWN_KEY &&
        strstr(err.msg, "rope.length") != NULL, "suggestion for a misspelt name: %s", err.msg);
  CHECK(cs_param_set(&m, "nonsense.entirely", "3", &err) == CS_ERR_UNKNOWN_KEY &&
        strstr(err.msg, "did you mean") == NULL, "no silly suggestion: %s", err.msg);
  CHECK(cs_param_set(&m, "load.mass", "-5", &err) == CS_ERR_BOUNDS && strcmp(err.key, "load.mass") == 0,
        "negative mass refused");
  CHECK(cs_param_set(&m, "sim.dt", "0", &err) == CS_ERR_BOUNDS, "open lower bound refused");
  CHECK(cs_param_set(&m, "load.mass", "12kg3", &err) == CS_ERR_PARSE, "malformed number: %s", err.msg);
  CHECK(cs_param_set(&m, "load.mass", "", &err) == CS_ERR_PARSE, "empty value");
  CHECK(cs_param_set(&m, "load.mass", "nan", &err) != CS_OK, "NaN refused");
  CHECK(cs_param_set(&m, "load.mass", "inf", &err) != CS_OK, "Inf refused");
  CHECK(cs_param_set(&m, "rope.length", "3 deg", &err) == CS_ERR_PARSE, "wrong unit refused: %s", err.msg);
  CHECK(cs_param_set(&m, "friction", "maybe", &err) == CS_ERR_PARSE &&
        strstr(err.msg, "off|on") != NULL, "bad enum lists the choices: %s", err.msg);
  CHECK(cs_param_set(&m, "friction.fp_maxit", "2.5", &err) == CS_ERR_PARSE, "int must be whole");
  CHECK(m.load_mass == 1000, "a refused value leaves the model unchanged");

  /* cross-parameter checks at finalize */
  cs_model_default(&m);
  cs_param_set(&m, "lugre.mu_k", "0.2", &err); /* above mu_s = 0.15: a rising Stribeck curve, accepted */
  CHECK(cs_model_finalize(&m, &err) == CS_OK, "mu_s < mu_k refused: %s", err.msg);
  CHECK(cs_lugre_g(&m.face[0], 0.0) < cs_lugre_g(&m.face[0], 10 * m.face[0].v_s) &&
            cs_lugre_gmax(&m.face[0]) == m.face[0].mu_k,
        "a rising Stribeck curve: g(0) %g, g(10 v_s) %g, largest %g", cs_lugre_g(&m.face[0], 0.0),
        cs_lugre_g(&m.face[0], 10 * m.face[0].v_s), cs_lugre_gmax(&m.face[0]));
  cs_model_default(&m);
  cs_param_set(&m, "joint3.dC", "0.01", &err); /* below d_B */
  CHECK(cs_model_finalize(&m, &err) == CS_ERR_INVALID && strcmp(err.key, "joint3.dC") == 0,
        "d_C below d_B: %s (key %s)", err.msg, err.key);
  cs_model_default(&m);
  cs_param_set(&m, "sim.integrator", "rk4", &err); /* a fixed step: output_dt must be a multiple */
  cs_param_set(&m, "sim.output_dt", "0.0100005", &err);
  CHECK(cs_model_finalize(&m, &err) == CS_ERR_INVALID && strcmp(err.key, "sim.output_dt") == 0,
        "output_dt not a multiple of dt");
  cs_model_default(&m);
  cs_param_set(&m, "drive5.delta", "2.5", &err);
  CHECK(cs_model_finalize(&m, &err) == CS_ERR_INVALID, "telescope beyond its guide");
  /* the one hash is FNV-1a: the published 64-bit vectors ("" and "a",
   * "foobar" from FNV's offset basis) */
  CHECK(cs_fnv1a(14695981039346656037ULL, "", 0) == 14695981039346656037ULL, "FNV-1a of nothing");
  CHECK(cs_fnv1a(14695981039346656037ULL, "a", 1) == 0xaf63dc4c8601ec8cULL, "FNV-1a of 'a': %016llx",
        cs_fnv1a(14695981039346656037ULL, "a", 1));
  CHECK(cs_fnv1a(14695981039346656037ULL, "foobar", 6) == 0x85944171f73967e8ULL, "FNV-1a of 'foobar': %016llx",
        cs_fnv1a(14695981039346656037ULL, "foobar", 6));
  CHECK(cs_fnv1a_word(7, 0x61) == cs_fnv1a(7, "a", 1), "a word below 256 hashes as its byte");
  return check_done("test_params");
}
