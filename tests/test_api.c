/* test_api.c - a program that embeds cranesim through its public API alone
 * (include/cranesim/cranesim.h; tests/test_layers.sh checks that this file
 * includes nothing else of the project): the embedded default crane
 * simulated and its metrics read by name, a model changed through the
 * parameter registry, and a study's cases built and run one by one. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "cranesim.h"

static double metric(const csMetrics *mt, const char *name) {
  for (int i = 0; i < CS_METRIC_COUNT; i++)
    if (strcmp(cs_metric_info(i)->name, name) == 0) return cs_metric_value(mt, i);
  return NAN;
}

/* one run of m: its residual sway (rad), NAN when it fails */
static double residual_sway(const csModel *m) {
  csSim *s = cs_sim_create(m);
  csError err;
  double r = NAN;
  if (s && cs_sim_run(s, &err) == CS_OK) r = metric(cs_sim_metrics(s), "residual_sway");
  cs_sim_free(s);
  return r;
}

int main(void) {
  static csModel m;
  csError err;

  /* the default crane through the registry: a shorter run, no friction */
  cs_model_default(&m);
  CHECK(cs_param_set(&m, "sim.duration", "14", &err) == CS_OK, "sim.duration by name");
  CHECK(cs_param_set(&m, "friction", "off", &err) == CS_OK, "friction by name");
  CHECK(cs_model_finalize(&m, &err) == CS_OK, "the model finalizes");
  csSim *s = cs_sim_create(&m);
  CHECK(s != NULL, "a simulation of the default crane");
  CHECK(s && cs_sim_run(s, &err) == CS_OK, "it runs");
  if (s) {
    const csMetrics *mt = cs_sim_metrics(s);
    double sway = metric(mt, "max_sway"), end = metric(mt, "t_end");
    CHECK(sway > 0.001 && sway < 0.5, "max_sway %g rad: the slew swings the load", sway);
    CHECK(fabs(end - 14) < 1e-9, "t_end %g s", end);
    CHECK(cs_sim_data(s)->t == end, "the data hold the end state");
  }
  cs_sim_free(s);
  cs_model_release(&m);

  /* a longer rope swings longer: the registry and the simulation agree */
  double r[2];
  for (int k = 0; k < 2; k++) {
    cs_model_default(&m);
    cs_param_set(&m, "sim.duration", "16", &err);
    cs_param_set(&m, "friction", "off", &err);
    cs_param_set(&m, "rope.length", k ? "5" : "2", &err);
    CHECK(cs_model_finalize(&m, &err) == CS_OK, "rope %d finalizes", k);
    r[k] = residual_sway(&m);
    cs_model_release(&m);
  }
  CHECK(isfinite(r[0]) && isfinite(r[1]) && r[0] != r[1], "residual sway rope 2 m %g, 5 m %g rad", r[0], r[1]);

  /* a study file: its cases as models, run one by one */
  char path[64];
  snprintf(path, sizeof path, "/tmp/cranesim_api_%d.ini", (int)getpid());
  FILE *f = fopen(path, "w");
  CHECK(f != NULL, "write %s", path);
  if (f) {
    fprintf(f, "[study]\nname = api_sweep\nkind = sweep\ncompare = none\n\n[sim]\nduration = 4\n\n[sweep]\n"
               "load.mass = 500, 1500\n");
    fclose(f);
  }
  csStudy *st = NULL;
  CHECK(cs_study_load(path, &st, &err) == CS_OK, "the study loads");
  if (st) {
    int n = cs_study_cases(st);
    CHECK(n == 2, "%d cases", n);
    double peak[2] = {NAN, NAN};
    for (int k = 0; k < n && k < 2; k++) {
      csModel cm;
      if (cs_study_case_model(st, k, &cm, &err) != CS_OK) continue;
      csSim *cs = cs_sim_create(&cm);
      if (cs && cs_sim_run(cs, &err) == CS_OK) peak[k] = metric(cs_sim_metrics(cs), "rope_tension_peak");
      cs_sim_free(cs);
      cs_model_release(&cm);
    }
    CHECK(peak[1] > 2.5 * peak[0] && peak[1] < 3.5 * peak[0],
          "rope tension peak 500 kg %g N, 1500 kg %g N: about 3 times", peak[0], peak[1]);
    cs_study_free(st);
  }
  remove(path);
  return check_done("test_api");
}
