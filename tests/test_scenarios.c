/* test_scenarios.c - a tune's [scenarios]: the grid, the models of its
 * scenarios, the aggregates of the objective's terms (mean, max,
 * quantile) and the constraints' worst case, against each scenario run on
 * its own; the errors of the section and of the terms' words. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "optim_impl.h"
#include "study_check.h"

static char root[] = "/tmp/cs_test_scenXXXXXX";

static const char *BASE =
    "[study]\nname = sc\nkind = tune\n"                                          /* 1-3 */
    "[sim]\nduration = 12\nintegrator = cvode\nrtol = 1e-5\natol = 1e-6\n"       /* 4-8 */
    "output_dt = 0.05\n"                                                          /* 9 */
    "[drive2]\nduration = 6\n[drive3]\ndelta = 0\n[drive5]\ndelta = 0\n"          /* 10-15 */
    "[metrics]\nresidual_window = 4\n"                                            /* 16-17 */
    "[variables]\ndrive2.duration = 6, 4, 8\n"                                   /* 18-19 */
    "[optimize]\nalgorithm = LN_COBYLA\nmaxeval = 3\n"                            /* 20-22 */
    "[constraints]\ntdr2_peak = <= 20000\n";                                      /* 23-24 */

/* the study BASE plus text (from line 25) in file name */
static void write_study(const char *name, const char *text, char *path, size_t n) {
  snprintf(path, n, "%s/%s", root, name);
  char all[4000];
  snprintf(all, sizeof all, "%s%s", BASE, text);
  check_write_text(path, all);
}

/* the study BASE plus text refused with code at line, for key, saying words */
static void expect_bad_text(const char *name, const char *text, csStatus code, int line, const char *key,
                            const char *words) {
  char path[300];
  write_study(name, text, path, sizeof path);
  check_study_bad(path, NULL, code, line, key, words);
}

int main(void) {
  if (!mkdtemp(root)) return 1;

  /* the aggregates */
  double v[5] = {3, 1, 4, 1, 5};
  CHECK(cs_aggregate(CS_AGG_MEAN, 0, v, 5) == 14.0 / 5, "mean");
  CHECK(cs_aggregate(CS_AGG_MAX, 0, v, 5) == 5, "max");
  double w[5] = {3, 1, 4, 1, 5};
  CHECK(fabs(cs_aggregate(CS_AGG_QUANTILE, 0.5, w, 5) - 3) < 1e-15, "median");
  double u[5] = {3, 1, 4, 1, 5};
  CHECK(fabs(cs_aggregate(CS_AGG_QUANTILE, 0.9, u, 5) - 4.6) < 1e-12, "quantile(0.9), type 7: %g",
        cs_aggregate(CS_AGG_QUANTILE, 0.9, u, 5));
  double z[2] = {1, NAN};
  CHECK(isnan(cs_aggregate(CS_AGG_MAX, 0, z, 2)), "max of a metric that does not apply");

  /* a grid of 2 x 2 scenarios, the first axis slowest */
  char path[300];
  write_study("ok.ini",
              "[scenarios]\nrope.length = 2.5, 3.5\nload.mass = 800, 1200\n"
              "[objective]\nresidual_sway = 1, max\nmax_sway = 0.5, quantile(0.75)\ntdr2_peak = 1e-6\n",
              path, sizeof path);
  csStudy *st = check_load_study(path);
  if (!st) return check_done("test_scenarios");
  CHECK(st->nscen == 4 && st->nscen_axes == 2, "4 scenarios: %d", st->nscen);
  CHECK(st->scen_point[0] == 2.5 && st->scen_point[1] == 800 && st->scen_point[2] == 2.5 && st->scen_point[3] == 1200 &&
        st->scen_point[4] == 3.5 && st->scen_point[7] == 1200, "grid order");
  CHECK(st->term[0].agg == CS_AGG_MAX && st->term[1].agg == CS_AGG_QUANTILE && st->term[1].q == 0.75 &&
        st->term[2].agg == CS_AGG_MEAN, "the terms' aggregates");
  csModel m;
  csError err;
  double x[1] = {6.0};
  CHECK(cs_study_scenario_model(st, 2, x, &m, &err) == CS_OK && m.rope_l0 == 3.5 && m.load_mass == 800 &&
        m.drive[0].ref.move[0].duration == 6.0, "scenario 2's model");

  /* an evaluation over the scenarios against each scenario on its own */
  csEvaluator e;
  CHECK(cs_eval_init(&e, st, NULL, NULL), "evaluator");
  csOutcome all, one[4];
  cs_eval_at(&e, x, 0, &all, NULL);
  CHECK(all.ok, "the scenarios ran: %s", all.reason);
  double rs[4], ms[4], tq[4], worst = -HUGE_VAL;
  for (int k = 0; k < 4; k++) {
    e.scenario = k;
    cs_eval_at(&e, x, 1, &one[k], NULL);
    CHECK(one[k].ok, "scenario %d alone", k);
    rs[k] = one[k].metric[cs_metric_find("residual_sway")];
    ms[k] = one[k].metric[cs_metric_find("max_sway")];
    tq[k] = one[k].metric[cs_metric_find("tdr2_peak")];
    worst = fmax(worst, (tq[k] - 20000) / 20000);
  }
  double f = fmax(fmax(rs[0], rs[1]), fmax(rs[2], rs[3]));
  double msort[4];
  memcpy(msort, ms, sizeof ms);
  f += 0.5 * cs_aggregate(CS_AGG_QUANTILE, 0.75, msort, 4);
  f += 1e-6 * (tq[0] + tq[1] + tq[2] + tq[3]) / 4;
  NOTE("residual sway per scenario %.4g %.4g %.4g %.4g; objective %.6g", rs[0], rs[1], rs[2], rs[3], all.f);
  CHECK(fabs(all.f - f) <= 1e-12 * fabs(f), "the objective is the terms' aggregates: %.15g, %.15g", all.f, f);
  CHECK(all.c[0] == worst, "the constraint is the worst scenario's: %g, %g", all.c[0], worst);
  CHECK(rs[0] != rs[3], "the scenarios differ");
  /* the same point again: the same numbers */
  csOutcome again;
  cs_eval_at(&e, x, 0, &again, NULL);
  CHECK(again.f == all.f && again.c[0] == all.c[0], "deterministic");
  /* the scenarios of one evaluation on 2 and 3 threads: the same bits */
  double *m1 = malloc(sizeof(double) * 4 * CS_METRIC_COUNT);
  if (m1) memcpy(m1, e.scen_metric, sizeof(double) * 4 * CS_METRIC_COUNT);
  for (int nt = 2; nt <= 3 && m1; nt++) {
    csOutcome par;
    cs_eval_set_threads(&e, nt, 0);
    CHECK(e.threads == nt, "%d threads over the scenarios: %d", nt, e.threads);
    cs_eval_at(&e, x, 0, &par, NULL);
    CHECK(par.ok && par.f == all.f && par.c[0] == all.c[0] &&
              memcmp(m1, e.scen_metric, sizeof(double) * 4 * CS_METRIC_COUNT) == 0,
          "the scenarios on %d threads: objective %.17g, one thread's %.17g", nt, par.f, all.f);
  }
  free(m1);
  cs_eval_free(&e);
  cs_study_free(st);

  /* drawn scenarios: lhs puts one draw in each of the n strata of every
   * axis; the same seed draws the same scenarios, another seed others */
  write_study("lhs.ini",
              "[scenarios]\nmode = lhs\nsamples = 8\nseed = 5\nrope.length = range(2, 6)\n"
              "load.mass = logrange(200, 1600)\n[objective]\nresidual_sway = 1, max\n",
              path, sizeof path);
  st = check_load_study(path);
  if (st) {
    CHECK(st->nscen == 8 && st->nscen_axes == 2 && st->scen_mode == CS_SWEEP_LHS, "8 drawn scenarios: %d", st->nscen);
    int seen[2][8] = {{0}};
    for (int k = 0; k < st->nscen; k++) {
      double L = st->scen_point[k * 2], M = st->scen_point[k * 2 + 1];
      int sL = (int)floor((L - 2) / 4 * 8), sM = (int)floor(log(M / 200) / log(8) * 8);
      if (sL >= 0 && sL < 8) seen[0][sL]++;
      if (sM >= 0 && sM < 8) seen[1][sM]++;
    }
    int strata = 1;
    for (int a = 0; a < 2; a++)
      for (int b = 0; b < 8; b++) strata &= seen[a][b] == 1;
    CHECK(strata, "lhs: one draw in each stratum of each axis");
    double first = st->scen_point[0];
    cs_study_free(st);
    st = check_load_study(path);
    CHECK(st && st->scen_point[0] == first, "the same seed, the same draws");
    if (st) cs_study_free(st);
    write_study("lhs2.ini",
                "[scenarios]\nmode = lhs\nsamples = 8\nseed = 6\nrope.length = range(2, 6)\n"
                "load.mass = logrange(200, 1600)\n[objective]\nresidual_sway = 1, max\n",
                path, sizeof path);
    st = check_load_study(path);
    CHECK(st && st->scen_point[0] != first, "another seed, other draws");
    if (st) cs_study_free(st);
  }

  /* errors name file, line and key */
  expect_bad_text("agg.ini", "[scenarios]\nrope.length = 2.5, 3.5\n[objective]\nresidual_sway = 1, worst\n",
                  CS_ERR_PARSE, 28, "objective.residual_sway", "max | mean | quantile(q)");
  expect_bad_text("q.ini", "[scenarios]\nrope.length = 2.5, 3.5\n[objective]\nresidual_sway = 1, quantile(1.5)\n",
                  CS_ERR_PARSE, 28, "objective.residual_sway", "0 <= q <= 1");
  expect_bad_text("var.ini", "[scenarios]\ndrive2.duration = 5, 6\n[objective]\nresidual_sway = 1\n", CS_ERR_INVALID,
                  26, "drive2.duration", "a variable cannot be a scenario parameter");
  expect_bad_text("sampled.ini", "[scenarios]\nrope.length = range(2, 3)\n[objective]\nresidual_sway = 1\n",
                  CS_ERR_INVALID, 26, "rope.length", "list, linspace() or logspace()");
  expect_bad_text("lhslist.ini", "[scenarios]\nmode = lhs\nsamples = 4\nrope.length = 2.5, 3.5\n[objective]\nresidual_sway = 1\n",
                  CS_ERR_INVALID, 28, "rope.length", "draws from distributions");
  expect_bad_text("nosamples.ini", "[scenarios]\nmode = random\nrope.length = range(2, 3)\n[objective]\nresidual_sway = 1\n",
                  CS_ERR_INVALID, 26, "scenarios.samples", "needs samples = N");
  expect_bad_text("gridsamples.ini", "[scenarios]\nsamples = 4\nrope.length = 2, 3\n[objective]\nresidual_sway = 1\n",
                  CS_ERR_INVALID, 26, "scenarios.samples", "for mode = lhs or random");
  expect_bad_text("mode.ini", "[scenarios]\nmode = sobol\nrope.length = 2, 3\n[objective]\nresidual_sway = 1\n",
                  CS_ERR_PARSE, 26, "scenarios.mode", "grid, lhs or random");
  expect_bad_text("metric.ini", "[objective]\nresidual_swey = 1\n", CS_ERR_UNKNOWN_KEY, 26, "objective.residual_swey",
                  "did you mean 'residual_sway'?");
  expect_bad_text("unknown.ini", "[scenarios]\nrope.lenght = 2, 3\n[objective]\nresidual_sway = 1\n",
                  CS_ERR_UNKNOWN_KEY, 26, "rope.lenght", "unknown parameter");
  char cmd[400];
  snprintf(cmd, sizeof cmd, "rm -rf %s", root);
  if (system(cmd) != 0) NOTE("could not remove %s", root);
  return check_done("test_scenarios");
}
