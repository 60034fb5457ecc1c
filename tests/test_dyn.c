/* test_dyn.c - equations of motion: energy conservation, static equilibrium,
 * the friction loop, friction on against off. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "cs_dyn.h"
#include "cs_friction.h"
#include "cs_kin.h"
#include "cs_integrate.h"
#include "cs_math.h"
#include "cs_sim.h"

/* the conservative crane: no friction, no damping, drives held still */
static void conservative(csModel *m) {
  cs_model_default(m);
  m->friction = 0;
  m->rope_damp = 0;
  for (int i = 0; i < CS_NS; i++)
    for (int r = 0; r < 3; r++) m->support[i].damp[r] = 0;
  for (int j = 0; j < CS_ND; j++) {
    m->drive[j].damp = 0;
    m->drive[j].ref.move[0].delta = 0;
  }
  m->initial = CS_INIT_UNLOADED;
}

/* largest |E - E0| over 10 s, relative to the largest kinetic energy;
 * kick > 0 starts from the equilibrium with small joint and load velocities
 * (the rope stays taut: a smooth problem) */
static double energy_drift(csModel *m, double dt, double kick, double *kmax_out) {
  m->dt = dt;
  m->output_dt = dt;
  if (kick > 0) m->initial = CS_INIT_EQUILIBRIUM;
  cs_model_finalize(m, NULL);
  csData *d = cs_data_create(m);
  cs_initial_state(m, d, NULL);
  if (kick > 0) {
    d->y[CS_NQ + CS_PSI2] = 0.05 * kick;
    d->y[CS_NQ + CS_PSI3] = -0.02 * kick;
    d->y[CS_NQ + CS_XL] = 0.1 * kick;
  }
  double e0 = 0, drift = 0, kmax = 0;
  long n = lround(10.0 / dt);
  for (long i = 0; i <= n; i++) {
    if (cs_rhs(m, d, d->t, d->y, d->stage[0]) != 0) { drift = INFINITY; break; }
    double e = cs_energy(m, d, d->y), k = 0;
    for (int a = 0; a < CS_NC; a++)
      for (int b = 0; b < CS_NC; b++)
        k += 0.5 * d->y[CS_NQ + a] * d->A[a][b] * d->y[CS_NQ + b];
    for (int r = 0; r < 3; r++) k += 0.5 * m->load_mass * d->y[CS_NQ + CS_XL + r] * d->y[CS_NQ + CS_XL + r];
    if (i == 0) e0 = e;
    drift = fmax(drift, fabs(e - e0));
    kmax = fmax(kmax, k);
    if (i < n) cs_rk4_advance(m, d, dt);
  }
  cs_data_free(d);
  *kmax_out = kmax;
  return drift / kmax;
}

int main(void) {
  static csModel m;

  /* energy of the conservative system from the unloaded start: the load
   * bounces and the rope goes slack for a quarter of the time, so the
   * rope force has a kink and RK4 loses its order there; the drift must
   * still be small and shrink with the step */
  {
    double k1, k2, k3;
    conservative(&m);
    double e1 = energy_drift(&m, 1e-3, 0, &k1);
    double e2 = energy_drift(&m, 5e-4, 0, &k2);
    double e3 = energy_drift(&m, 2.5e-4, 0, &k3);
    NOTE("unloaded start, energy drift over 10 s / max kinetic energy (%.4g J): "
         "dt 1e-3 %.2e, 5e-4 %.2e, 2.5e-4 %.2e", k1, e1, e2, e3);
    CHECK(k1 > 500, "the free oscillation should be vigorous (K max %g J)", k1);
    CHECK(e1 < 1e-3, "energy drift %g at dt 1e-3", e1);
    CHECK(e3 < 1e-4, "energy drift %g at dt 2.5e-4", e3);
    CHECK(e2 < e1 / 2.5 && e3 < e2 / 2.5, "drift must shrink with the step (%g %g %g)", e1, e2, e3);

    /* smooth case (taut rope): the drift falls at RK4's order */
    double s1, s2, ks1, ks2;
    conservative(&m);
    s1 = energy_drift(&m, 1e-3, 1, &ks1);
    conservative(&m);
    s2 = energy_drift(&m, 5e-4, 1, &ks2);
    NOTE("taut rope, energy drift / max kinetic energy (%.4g J): dt 1e-3 %.2e, "
         "5e-4 %.2e, ratio %.1f", ks1, s1, s2, s1 / s2);
    CHECK(s1 < 1e-4, "smooth energy drift %g at dt 1e-3", s1);
    CHECK(s1 / s2 > 12, "smooth energy drift must fall ~16x per halving (%g)", s1 / s2);

    /* the test can fail: a sign error in the velocity term breaks it */
    conservative(&m);
    m.rope_stiff *= 1.0; /* unchanged model, but a wrong energy: */
    m.dt = 5e-4; m.output_dt = 5e-4;
    cs_model_finalize(&m, NULL);
    csData *d = cs_data_create(&m);
    cs_initial_state(&m, d, NULL);
    double e0 = 0, worst = 0;
    for (int i = 0; i < 4000; i++) {
      cs_rhs(&m, d, d->t, d->y, d->stage[0]);
      /* energy without the support springs: must visibly vary */
      double e = cs_energy(&m, d, d->y);
      for (int s = 0; s < CS_NS; s++)
        for (int r = 0; r < 3; r++)
          e -= 0.5 * m.support[s].stiff[r] * d->support_u[s][r] * d->support_u[s][r];
      if (i == 0) e0 = e;
      worst = fmax(worst, fabs(e - e0));
      cs_rk4_advance(&m, d, m.dt);
    }
    CHECK(worst / k2 > 1e-2, "a missing energy term must show (%g)", worst / k2);
    cs_data_free(d);
  }

  /* static equilibrium: zero residual, supports carry the total weight,
   * the state does not move */
  {
    cs_model_default(&m);
    cs_model_finalize(&m, NULL);
    csData *d = cs_data_create(&m);
    CHECK(cs_initial_state(&m, d, NULL) == CS_OK, "equilibrium found");
    double res[CS_NQ], rmax = 0, W = m.total_mass * m.gravity;
    cs_static_residual(&m, d, 0.0, d->y, res);
    for (int i = 0; i < CS_NQ; i++) rmax = fmax(rmax, fabs(res[i]));
    CHECK(rmax < 1e-8 * W, "static residual %g N", rmax);
    double fz = 0;
    for (int i = 0; i < CS_NS; i++) fz += d->support_force[i][2];
    CHECK(fabs(fz - W) < 1e-8 * W, "support forces %g N, total weight %g N", fz, W);
    CHECK(fabs(d->rope_tension - m.load_mass * m.gravity) < 1e-6 * W,
          "rope tension %g, load weight %g", d->rope_tension, m.load_mass * m.gravity);
    double yd[CS_NY], amax = 0;
    cs_rhs(&m, d, 0.0, d->y, yd);
    for (int i = 0; i < CS_NQ; i++) amax = fmax(amax, fabs(yd[CS_NQ + i]));
    CHECK(amax < 1e-9, "accelerations at equilibrium %g", amax);
    NOTE("equilibrium: residual %.2e N, sum of support forces %.6f N (weight %.6f N), "
         "chassis sinks %.2f mm", rmax, fz, W, -1e3 * d->y[CS_Z1]);
    cs_data_free(d);
  }

  /* the friction loop converges, and its answer is self-consistent */
  {
    cs_model_default(&m);
    m.drive[0].ref.move[0].t0 = 0.0;
    m.drive[0].ref.move[0].duration = 1.0;
    m.duration = 0.3;
    cs_model_finalize(&m, NULL);
    csData *d = cs_data_create(&m);
    cs_initial_state(&m, d, NULL);
    int maxit = 0, ok = 1;
    double worst = 0;
    for (int i = 0; i < 30000 && ok; i++) {
      ok = cs_rhs(&m, d, d->t, d->y, d->stage[0]) == 0;
      maxit = d->fp_iter > maxit ? d->fp_iter : maxit;
      if (i % 1000 == 999) {
        /* recompute the friction from the converged accelerations */
        double sf[CS_ND];
        memcpy(sf, d->sf, sizeof sf);
        static csModel tight;
        tight = m;
        tight.fp_tol = 1e-14;
        tight.fp_maxit = 200;
        double yd[CS_NY];
        cs_rhs(&tight, d, d->t, d->y, yd);
        for (int j = 0; j < CS_ND; j++)
          worst = fmax(worst, fabs(sf[j] - d->sf[j]) / (1 + fabs(d->sf[j])));
        cs_rhs(&m, d, d->t, d->y, d->stage[0]);
      }
      d->t = (i + 1) * m.dt;
      if (ok) cs_rk4_advance(&m, d, m.dt);
    }
    CHECK(ok, "friction loop failed during the slew");
    CHECK(maxit < m.fp_maxit, "friction loop needed %d iterations", maxit);
    CHECK(worst < 1e-8, "friction at tolerance 1e-10 vs 1e-14 differs by %g", worst);
    NOTE("friction loop: at most %d fixed-point iterations, friction within %.1e of the "
         "tight solution", maxit, worst);
    cs_data_free(d);
  }

  /* a stick transient in which the plain fixed point diverges: a quick
   * slew and telescope extension with mu_k = 0.075, mu_s = 0.2; at about
   * t = 2.03 s the telescope pads' mu reaches about 9 and the loop's gain
   * exceeds 1.  The under-relaxed restart must carry the run through, and
   * its friction must be consistent with its own accelerations */
  {
    cs_model_default(&m);
    m.drive[0].ref.move[0] = (csMove){CS_MOVE_QUINTIC, 0.2, 1.5, 20 * CS_PI / 180, 0.25};
    m.drive[1].ref.move[0].delta = 0;
    m.drive[2].ref.move[0].delta = 0;
    m.drive[3].ref.move[0] = (csMove){CS_MOVE_QUINTIC, 0.2, 1.5, 0.15, 0.25};
    for (int f = 0; f < CS_NF; f++) { m.face[f].mu_k = 0.075; m.face[f].mu_s = 0.2; }
    cs_model_finalize(&m, NULL);
    csData *d = cs_data_create(&m);
    cs_initial_state(&m, d, NULL);
    int ok = 1, maxit = 0;
    double tmax = 0, worst = 0, mumax = 0;
    for (long i = 0; i < 210000 && ok; i++) {
      ok = cs_rhs(&m, d, d->t, d->y, d->stage[0]) == 0;
      if (d->fp_iter > maxit) {
        maxit = d->fp_iter;
        tmax = d->t;
        /* consistency of the friction of joint 5 with its accelerations */
        double qdd[CS_NQ], pad[8];
        memcpy(qdd, d->qacc, sizeof qdd);
        cs_rnea(&m, d, d->y, d->y + CS_NQ, qdd, d->rope_on_tip, d->fO, d->nO);
        double f5 = d->mu[CS_F5] * cs_friction_pads(&m, d->y[CS_Z5], d->fO[3], d->nO[3], pad);
        worst = fmax(worst, fabs(f5 - d->sf[3]) / (1 + fabs(d->sf[3])));
        mumax = fmax(mumax, fabs(d->mu[CS_F5]));
      }
      if (ok) ok = cs_rk4_advance(&m, d, m.dt) == 0;
      d->t = (double)(i + 1) * m.dt;
    }
    NOTE("stick transient: friction loop needed %d iterations at t = %.4f s (plain limit %d), "
         "mu up to %.2f, friction consistent to %.1e", maxit, tmax, m.fp_maxit, mumax, worst);
    CHECK(ok, "the run with a diverging fixed point must go through (t = %g)", d->t);
    CHECK(maxit > m.fp_maxit, "the under-relaxed restart was needed (%d iterations)", maxit);
    CHECK(worst < 1e-6, "friction consistent with its accelerations (%g)", worst);
    cs_data_free(d);
  }

  /* friction on against off on a short slew, and friction coefficients of
   * zero giving exactly the frictionless run */
  {
    csMetrics mt[3];
    double end[3][3];
    for (int k = 0; k < 3; k++) {
      cs_model_default(&m);
      for (int j = 0; j < CS_ND; j++) {
        m.drive[j].ref.move[0].t0 = 0.1;
        m.drive[j].ref.move[0].duration = 1.0;
      }
      m.drive[0].ref.move[0].delta = 0.3;
      m.drive[3].ref.move[0].delta = 0.1;
      m.duration = 1.5;
      m.friction = k != 1;
      if (k == 2)
        for (int f = 0; f < CS_NF; f++) {
          m.face[f].mu_s = m.face[f].mu_k = 0;
          m.face[f].sigma2 = 0;
        }
      cs_model_finalize(&m, NULL);
      csSim *s = cs_sim_create(&m);
      csError err;
      CHECK(cs_sim_run(s, &err) == CS_OK, "run %d: %s", k, err.msg);
      mt[k] = *cs_sim_metrics(s);
      memcpy(end[k], cs_sim_data(s)->y + CS_XL, sizeof end[k]);
      cs_sim_free(s);
    }
    NOTE("peak slew torque: friction %.1f N m, none %.1f N m; peak telescope force %.1f / %.1f N",
         mt[0].tdr_peak[0], mt[1].tdr_peak[0], mt[0].tdr_peak[3], mt[1].tdr_peak[3]);
    CHECK(mt[0].tdr_peak[0] > 1.05 * mt[1].tdr_peak[0], "friction must raise the slew torque");
    CHECK(mt[0].tdr_peak[3] > 1.05 * mt[1].tdr_peak[3], "friction must raise the telescope force");
    double dl = 0;
    for (int r = 0; r < 3; r++) dl = fmax(dl, fabs(end[0][r] - end[1][r]));
    NOTE("load position with and without friction differs by %.3g mm", 1e3 * dl);
    CHECK(dl > 1e-4, "the load path must differ with friction (%g m)", dl);
    int same = memcmp(end[1], end[2], sizeof end[1]) == 0 &&
               mt[1].tdr_peak[0] == mt[2].tdr_peak[0] && mt[1].max_sway == mt[2].max_sway;
    CHECK(same, "zero friction coefficients must equal friction off");
  }
  /* the block form that CVODE's Jacobian keeps (cs_cvode.h): a bristle
   * rate changes with its own z and its joint's rate only, and never with
   * q, exactly (to the bit) */
  {
    cs_model_default(&m);
    cs_model_finalize(&m, NULL);
    csData *d = cs_data_create(&m);
    CHECK(cs_initial_state(&m, d, NULL) == CS_OK, "initial state");
    double y[CS_NY], yp[CS_NY], f0[CS_NY], f1[CS_NY], t = 2.1;
    memcpy(y, d->y, sizeof y);
    for (int i = CS_NQ; i < 2 * CS_NQ; i++) y[i] += 1e-3 * (i % 5 - 2);
    for (int f = 0; f < CS_NF; f++) y[2 * CS_NQ + f] = 1e-6 * (f % 3 - 1);
    for (int j = 0; j < CS_ND; j++) y[CS_NQ + CS_PSI2 + j] = 2e-3 * (j + 1); /* all slide */
    CHECK(cs_rhs(&m, d, t, y, f0) == 0, "base state");
    int wrong = 0, moved = 0;
    for (int j = 0; j < CS_NY; j++) {
      memcpy(yp, y, sizeof yp);
      yp[j] += j >= 2 * CS_NQ ? 1e-8 : 1e-5 * (1.0 + fabs(y[j])); /* z is ~1e-6 m */
      CHECK(cs_rhs(&m, d, t, yp, f1) == 0, "column %d", j);
      for (int f = 0; f < CS_NF; f++) {
        int joint = f < CS_F5 ? f / 3 : 3;
        int may = j == 2 * CS_NQ + f || j == CS_NQ + CS_PSI2 + joint;
        int changed = f1[2 * CS_NQ + f] != f0[2 * CS_NQ + f];
        wrong += changed && !may;
        moved += changed && may;
      }
    }
    CHECK(wrong == 0, "%d bristle rates changed with a state they must not depend on", wrong);
    CHECK(moved == 2 * CS_NF, "each bristle rate must change with its z and its joint rate (%d of %d)",
          moved, 2 * CS_NF);
    cs_data_free(d);
  }

  /* the friction loop's warm start: from a nearby state's friction values
   * it finds the root of a loop from zero to fp_tol and takes fewer
   * iterations; cs_initial_state forgets it, so that a case's numbers do
   * not depend on the cases a thread ran before */
  {
    cs_model_default(&m);
    cs_model_finalize(&m, NULL);
    csData *d = cs_data_create(&m), *e = cs_data_create(&m);
    CHECK(cs_initial_state(&m, d, NULL) == CS_OK && cs_initial_state(&m, e, NULL) == CS_OK,
          "initial state");
    double y[CS_NY], yn[CS_NY], f1[CS_NY], f2[CS_NY], t = 2.1;
    memcpy(y, d->y, sizeof y);
    for (int j = 0; j < CS_ND; j++) y[CS_NQ + CS_PSI2 + j] = 2e-3 * (j + 1);
    for (int f = 0; f < CS_NF; f++) y[2 * CS_NQ + f] = 1e-6 * (f % 3 - 1);
    memcpy(yn, y, sizeof yn);
    for (int i = 0; i < CS_NY; i++) yn[i] += 1e-6 * (i < 2 * CS_NQ ? 1.0 : 1e-3);
    CHECK(cs_rhs(&m, d, t, yn, f1) == 0 && cs_rhs(&m, d, t, y, f1) == 0, "warm");
    int warm_it = d->fp_iter;
    CHECK(cs_rhs(&m, e, t, y, f2) == 0, "cold");
    int cold_it = e->fp_iter;
    double w = 0.0;
    for (int i = 0; i < CS_NY; i++) w = fmax(w, fabs(f1[i] - f2[i]) / (1.0 + fabs(f2[i])));
    NOTE("friction loop: %d iterations from a nearby state, %d from zero; results %.1e apart",
         warm_it, cold_it, w);
    CHECK(warm_it < cold_it, "the warm start must save iterations (%d vs %d)", warm_it, cold_it);
    CHECK(w < 1e-8, "warm and cold loops must agree to fp_tol (%g)", w);
    CHECK(cs_initial_state(&m, d, NULL) == CS_OK && cs_rhs(&m, d, t, y, f1) == 0, "restart");
    CHECK(memcmp(f1, f2, sizeof f1) == 0 && d->fp_iter == cold_it,
          "after cs_initial_state the loop must start from zero again");
    cs_data_free(d);
    cs_data_free(e);
  }

  /* cs_rhs_cached equals cs_rhs: for states that share q (and qdot) with
   * the last call, in any order, with friction on and off */
  for (int fr = 0; fr < 2; fr++) {
    cs_model_default(&m);
    m.friction = fr;
    cs_model_finalize(&m, NULL);
    csData *d = cs_data_create(&m), *e = cs_data_create(&m);
    CHECK(cs_initial_state(&m, d, NULL) == CS_OK, "initial state");
    memcpy(e->drive_offset, d->drive_offset, sizeof e->drive_offset);
    double y[CS_NY], yp[CS_NY], f1[CS_NY], f2[CS_NY], t = 1.3;
    memcpy(y, d->y, sizeof y);
    for (int i = CS_NQ; i < 2 * CS_NQ; i++) y[i] += 1e-3 * (i % 5 - 2); /* moving */
    for (int f = 0; f < CS_NF; f++) y[2 * CS_NQ + f] = 1e-6 * (f % 3 - 1);
    /* d and e see the same states in the same order, so that their
     * friction loops start from the same values (d->sf_warm) */
    CHECK(cs_rhs(&m, d, t, y, f1) == 0 && cs_rhs(&m, e, t, y, f2) == 0, "base state");
    double worst = 0.0;
    int calls = 0;
    const int order[] = {30, 35, 13, 20, 33, 25, 3, 27, 17, 0, 29};
    for (unsigned k = 0; k < sizeof order / sizeof *order; k++) {
      int j = order[k];
      memcpy(yp, y, sizeof yp);
      yp[j] += 1e-7 * (1.0 + fabs(y[j]));
      if (j < CS_NQ) { /* a different q: the next calls start from it */
        CHECK(cs_rhs_cached(&m, d, t, yp, f1) == 0 && cs_rhs(&m, e, t, yp, f2) == 0, "q column");
        memcpy(y, yp, sizeof y);
      } else {
        CHECK(cs_rhs_cached(&m, d, t, yp, f1) == 0 && cs_rhs(&m, e, t, yp, f2) == 0, "column %d", j);
      }
      for (int i = 0; i < CS_NY; i++) worst = fmax(worst, fabs(f1[i] - f2[i]) / (1.0 + fabs(f2[i])));
      calls++;
    }
    /* kinematics at another state in between (an energy or equilibrium
     * evaluation) make the cache stale: the next call is a full one */
    {
      double yz[CS_NY], tq[CS_NQ], qo[CS_NQ];
      memcpy(yz, y, sizeof yz);
      yz[CS_NQ + CS_PSI3] += 1e-7; /* a rate column */
      memcpy(qo, y, sizeof qo);
      qo[CS_PSI2] += 0.3;
      cs_static_residual(&m, d, t, qo, tq); /* another pose */
      CHECK(cs_rhs_cached(&m, d, t, yz, f1) == 0 && cs_rhs(&m, e, t, yz, f2) == 0, "after statics");
      for (int i = 0; i < CS_NY; i++) worst = fmax(worst, fabs(f1[i] - f2[i]) / (1.0 + fabs(f2[i])));
    }
    /* a different time is a full evaluation */
    CHECK(cs_rhs_cached(&m, d, t + 0.1, y, f1) == 0 && cs_rhs(&m, e, t + 0.1, y, f2) == 0, "new time");
    for (int i = 0; i < CS_NY; i++) worst = fmax(worst, fabs(f1[i] - f2[i]) / (1.0 + fabs(f2[i])));
    CHECK(calls == 11 && worst == 0.0, "cs_rhs_cached differs from cs_rhs by %g (friction %d)", worst, fr);
    cs_data_free(d);
    cs_data_free(e);
  }
  return check_done("test_dyn");
}
