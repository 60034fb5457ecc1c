/* test_sim.c - the simulation handle: sampling, divergence detection with
 * its reason, the state checks. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "cs_params.h"
#include "cs_sim.h"

typedef struct { long n; int finite; double tlast; int stop_at; } counter;

static int count(void *user, const csModel *m, const csData *d) {
  counter *c = user;
  (void)m;
  c->n++;
  for (int i = 0; i < CS_NY; i++) c->finite &= isfinite(d->y[i]) != 0;
  c->tlast = d->t;
  return c->stop_at && c->n >= c->stop_at;
}

int main(void) {
  static csModel m;
  csError err;

  /* the integrators' table and sim.integrator's choices name the same
   * integrators in the same order, and each name sets its own value */
  {
    const csParamInfo *p = cs_param_find("sim.integrator");
    CHECK(p != NULL, "sim.integrator is a parameter");
    char buf[32];
    int k = 0;
    for (; p && cs_param_choice(p, k, buf, sizeof buf); k++) {
      CHECK(k < CS_INTEG_COUNT && strcmp(buf, cs_integrator_name(k)) == 0,
            "choice %d of sim.integrator is %s, the table's row %d is %s", k, buf, k, cs_integrator_name(k));
      cs_model_default(&m);
      CHECK(cs_param_set(&m, "sim.integrator", buf, &err) == CS_OK && (int)m.integrator == k,
            "sim.integrator = %s sets integrator %d", buf, k);
    }
    CHECK(k == CS_INTEG_COUNT, "%d choices of sim.integrator, %d integrators", k, CS_INTEG_COUNT);
    CHECK(strcmp(cs_integrator_name(CS_INTEG_COUNT), "?") == 0, "no name past the table");
  }

  /* samples at every output_dt, the last one at the end */
  {
    cs_model_default(&m);
    m.integrator = CS_INTEG_RK4; /* these checks are of the paper's RK4 */
    m.friction = 0;
    m.duration = 0.5;
    m.dt = 1e-3;
    m.output_dt = 0.01;
    cs_model_finalize(&m, NULL);
    csSim *s = cs_sim_create(&m);
    counter c = {0, 1, 0, 0};
    cs_sim_set_sampler(s, count, &c);
    CHECK(cs_sim_run(s, &err) == CS_OK, "run");
    CHECK(c.n == 51 && fabs(c.tlast - 0.5) < 1e-12, "%ld samples, last at %g", c.n, c.tlast);
    CHECK(cs_sim_rhs_calls(s) == 4 * 500 + 1, "rhs calls %ld", cs_sim_rhs_calls(s));
    CHECK(cs_sim_metrics(s)->samples == 501, "metrics every step");
    cs_sim_free(s);

    /* a sampler that fails stops the run with CS_ERR_IO */
    s = cs_sim_create(&m);
    counter c2 = {0, 1, 0, 3};
    cs_sim_set_sampler(s, count, &c2);
    CHECK(cs_sim_run(s, &err) == CS_ERR_IO && c2.n == 3, "writer failure stops the run");
    cs_sim_free(s);
  }

  /* RK4 with friction at dt = 1e-4 is unstable for the bristles: detected,
   * reported with the time and the state, and no sample after it */
  {
    cs_model_default(&m);
    m.integrator = CS_INTEG_RK4; /* these checks are of the paper's RK4 */
    m.dt = 1e-4;
    m.duration = 3;
    cs_model_finalize(&m, NULL);
    csSim *s = cs_sim_create(&m);
    counter c = {0, 1, 0, 0};
    cs_sim_set_sampler(s, count, &c);
    csStatus st = cs_sim_run(s, &err);
    NOTE("dt 1e-4 with friction: %s: %s", cs_status_name(st), err.msg);
    CHECK(st == CS_ERR_DIVERGED || st == CS_ERR_FRICTION, "too large a step must be detected (%s)",
          cs_status_name(st));
    CHECK(strstr(err.msg, "LuGre state of face") != NULL && strstr(err.msg, "t = ") != NULL &&
          strstr(err.msg, "sim.dt") != NULL, "reason names state, time and step");
    CHECK(c.finite, "no non-finite sample was given to the writer");
    CHECK(cs_sim_metrics(s)->t_end < 3, "the run stopped early");
    cs_sim_free(s);
  }

  /* the same at dt = 1e-5 runs (short) */
  {
    cs_model_default(&m);
    m.integrator = CS_INTEG_RK4; /* these checks are of the paper's RK4 */
    m.duration = 0.2;
    cs_model_finalize(&m, NULL);
    csSim *s = cs_sim_create(&m);
    CHECK(cs_sim_run(s, &err) == CS_OK, "dt 1e-5 with friction: %s", err.msg);
    cs_sim_free(s);
  }

  /* the output sampling leaves the numbers alone: CVODE with friction
   * through the first stick-slip of the telescope (1.3-1.7 s), sampled
   * every 10 ms and every 1 ms with the right-hand side at each sample
   * (what the time series writes), and not at all: the same steps, the same
   * final state and the same peaks, bit for bit (a sample's friction loop
   * once left its warm start to the integrator's next one) */
  for (int integ = 0; integ < 2; integ++) {
    cs_model_default(&m);
    /* Dormand-Prince samples from its continuous extension the same way;
     * with friction it is stability-bound, so a shorter run */
    m.integrator = integ ? CS_INTEG_DOPRI5 : CS_INTEG_CVODE;
    m.duration = integ ? 0.3 : 2.0;
    cs_model_finalize(&m, NULL);
    double out_dt[3] = {0.01, 0.001, 0.0}, y[3][CS_NY], peak[3][CS_ND];
    long steps[3];
    for (int k = 0; k < 3; k++) {
      m.output_dt = out_dt[k] > 0 ? out_dt[k] : 0.01;
      csSim *s = cs_sim_create(&m);
      counter c = {0, 1, 0, 0};
      if (out_dt[k] > 0) cs_sim_set_sampler(s, count, &c);
      CHECK(cs_sim_run(s, &err) == CS_OK, "%s run sampled every %g s: %s", integ ? "dopri5" : "CVODE", out_dt[k],
            err.msg);
      CHECK(out_dt[k] == 0 || c.n == lround(m.duration / out_dt[k]) + 1, "%ld samples at %g s", c.n, out_dt[k]);
      steps[k] = cs_sim_steps(s);
      memcpy(y[k], cs_sim_data(s)->y, sizeof y[k]);
      memcpy(peak[k], cs_sim_metrics(s)->tdr_peak, sizeof peak[k]);
      cs_sim_free(s);
    }
    for (int k = 1; k < 3; k++) {
      const char *how = k == 1 ? "sampled every 1 ms" : "not sampled";
      const char *name = integ ? "dopri5" : "CVODE";
      CHECK(steps[k] == steps[0], "%s: %ld steps %s, %ld sampled every 10 ms", name, steps[k], how, steps[0]);
      CHECK(memcmp(y[k], y[0], sizeof y[0]) == 0 && memcmp(peak[k], peak[0], sizeof peak[0]) == 0,
            "%s: the final state or the peak torques differ %s and sampled every 10 ms", name, how);
    }
  }

  /* state checks */
  {
    cs_model_default(&m);
    m.integrator = CS_INTEG_RK4; /* these checks are of the paper's RK4 */
    cs_model_finalize(&m, NULL);
    double y[CS_NY] = {0};
    y[CS_Z5] = 1.5;
    CHECK(cs_sim_check_state(&m, y, 0, &err) == CS_OK, "a valid state");
    y[CS_THETA1] = 0.3;
    CHECK(cs_sim_check_state(&m, y, 1, &err) == CS_ERR_DIVERGED && strstr(err.msg, "theta1"), "%s", err.msg);
    y[CS_THETA1] = 0;
    y[CS_Z5] = 3.7;
    CHECK(cs_sim_check_state(&m, y, 1, &err) == CS_ERR_DIVERGED && strstr(err.msg, "z5"), "%s", err.msg);
    y[CS_Z5] = 1.5;
    y[CS_NQ + CS_PSI3] = NAN;
    CHECK(cs_sim_check_state(&m, y, 1, &err) == CS_ERR_DIVERGED && strstr(err.msg, "psi3"), "%s", err.msg);
  }
  return check_done("test_sim");
}
