/* test_shaper.c - input shapers on the driving functions: the impulses
 * against the closed forms of Singer and Seering (1990) and Singhose (ZV,
 * ZVD, EI), and the residual vibration of a linear pendulum driven by the
 * shaped reference, integrated here: x'' + 2 zeta w x' + w^2 x = w^2 u(t). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "cs_drive.h"
#include "cs_math.h"
#include "cs_model.h"
#include "cs_params.h"
#include "cs_sim.h"


/* RK4 of the pendulum from rest at u(0) to time tend (dt a divisor of
 * tend); its residual amplitude about u(tend) at tend (the envelope of a
 * damped free oscillation, at the same time for every profile) */
static double residual(const csProfile *p, double f, double zeta, double tend) {
  double w = 2 * CS_PI * f, wd = w * sqrt(1 - zeta * zeta), dt = 1e-3;
  double x, v = 0, qd;
  cs_drive_eval(p, 0.0, &x, &qd);
  int n = (int)lround(tend / dt);
  for (int i = 0; i < n; i++) {
    double t = i * dt, u0, u1, u2;
    cs_drive_eval(p, t, &u0, &qd);
    cs_drive_eval(p, t + 0.5 * dt, &u1, &qd);
    cs_drive_eval(p, t + dt, &u2, &qd);
#define ACC(X, V, U) (w * w * ((U) - (X)) - 2 * zeta * w * (V))
    double k1x = v, k1v = ACC(x, v, u0);
    double k2x = v + 0.5 * dt * k1v, k2v = ACC(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v, u1);
    double k3x = v + 0.5 * dt * k2v, k3v = ACC(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v, u1);
    double k4x = v + dt * k3v, k4v = ACC(x + dt * k3x, v + dt * k3v, u2);
#undef ACC
    x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  double uf;
  cs_drive_eval(p, tend, &uf, &qd);
  double e = x - uf;
  return sqrt(e * e + pow((v + zeta * w * e) / wd, 2));
}

/* the profile of one quintic move with a shaper at (f, zeta, vtol) */
static void shaped(csProfile *p, int kind, double f, double zeta, double vtol) {
  memset(p, 0, sizeof *p);
  p->q0 = 0.25;
  p->move[0] = (csMove){CS_MOVE_QUINTIC, 0.5, 2.0, 1.0, 0.25};
  p->shaper.kind = kind;
  p->shaper.nimp = cs_shaper_impulses(kind, f, zeta, vtol, p->shaper.imp_t, p->shaper.imp_a);
}

/* the crane (friction off, boom and telescope held, rope 3 m) slewing by
 * delta deg in 6 s from t = 1 s with the shaper kind (at the model's
 * pendulum): the residual sway's radial and tangential parts over 8 s */
static int crane_slew(double delta, const char *kind, double *radial, double *tangential) {
  static csModel m;
  csError err;
  char dv[32];
  snprintf(dv, sizeof dv, "%g deg", delta);
  cs_model_default(&m);
  int ok = cs_param_set(&m, "friction", "off", &err) == CS_OK && cs_param_set(&m, "drive2.delta", dv, &err) == CS_OK &&
           cs_param_set(&m, "drive2.duration", "6", &err) == CS_OK && cs_param_set(&m, "drive3.delta", "0", &err) == CS_OK &&
           cs_param_set(&m, "drive5.delta", "0", &err) == CS_OK && cs_param_set(&m, "rope.length", "3", &err) == CS_OK &&
           cs_param_set(&m, "sim.duration", "16", &err) == CS_OK && cs_param_set(&m, "metrics.residual_window", "8", &err) == CS_OK &&
           cs_param_set(&m, "drive2.shaper.kind", kind, &err) == CS_OK && cs_model_finalize(&m, &err) == CS_OK;
  csSim *s = ok ? cs_sim_create(&m) : NULL;
  ok = s && cs_sim_run(s, &err) == CS_OK;
  if (ok) *radial = cs_sim_metrics(s)->residual_radial, *tangential = cs_sim_metrics(s)->residual_tangential;
  cs_sim_free(s);
  return ok;
}

int main(void) {
  double t[CS_SHAPER_MAX], a[CS_SHAPER_MAX];
  const double f = 0.28, zeta = 0.08, V = 0.05;

  /* closed forms */
  double rz = sqrt(1 - zeta * zeta), Td = 1 / (f * rz), K = exp(-zeta * CS_PI / rz);
  CHECK(cs_shaper_impulses(CS_SHAPER_NONE, f, zeta, V, t, a) == 0, "none: no impulses");
  CHECK(cs_shaper_impulses(CS_SHAPER_ZV, 0.0, zeta, V, t, a) == 0, "no frequency: no impulses");
  CHECK(cs_shaper_impulses(CS_SHAPER_ZV, f, zeta, V, t, a) == 2, "zv: two impulses");
  CHECK(fabs(a[0] - 1 / (1 + K)) < 1e-15 && fabs(a[1] - K / (1 + K)) < 1e-15, "zv amplitudes %g %g", a[0], a[1]);
  CHECK(t[0] == 0 && fabs(t[1] - Td / 2) < 1e-14, "zv times %g %g", t[0], t[1]);
  CHECK(cs_shaper_impulses(CS_SHAPER_ZVD, f, zeta, V, t, a) == 3, "zvd: three impulses");
  double d = (1 + K) * (1 + K);
  CHECK(fabs(a[0] - 1 / d) < 1e-15 && fabs(a[1] - 2 * K / d) < 1e-15 && fabs(a[2] - K * K / d) < 1e-15,
        "zvd amplitudes %g %g %g", a[0], a[1], a[2]);
  CHECK(t[0] == 0 && fabs(t[1] - Td / 2) < 1e-14 && fabs(t[2] - Td) < 1e-14, "zvd times");
  CHECK(cs_shaper_impulses(CS_SHAPER_EI, f, 0.0, V, t, a) == 3, "ei: three impulses");
  CHECK(fabs(a[0] - (1 + V) / 4) < 1e-15 && fabs(a[1] - (1 - V) / 2) < 1e-15 && fabs(a[2] - (1 + V) / 4) < 1e-15,
        "ei amplitudes %g %g %g", a[0], a[1], a[2]);
  CHECK(t[0] == 0 && fabs(t[1] - 0.5 / f) < 1e-14 && fabs(t[2] - 1 / f) < 1e-14, "ei times (undamped)");
  /* undamped ZV: half and half, T/2 apart */
  cs_shaper_impulses(CS_SHAPER_ZV, f, 0.0, V, t, a);
  CHECK(a[0] == 0.5 && a[1] == 0.5 && fabs(t[1] - 0.5 / f) < 1e-14, "undamped zv");

  /* the shaped reference: q0 plus the impulses' copies of the move, its
   * rate their derivative, the end shifted by the last impulse */
  csProfile p;
  shaped(&p, CS_SHAPER_ZVD, f, zeta, V);
  double q, qd, q1, qd1, q2, qd2, q3, qd3;
  csProfile plain = p;
  plain.shaper.nimp = 0;
  cs_drive_eval(&p, 3.0, &q, &qd);
  cs_drive_eval(&plain, 3.0, &q1, &qd1);
  cs_drive_eval(&plain, 3.0 - p.shaper.imp_t[1], &q2, &qd2);
  cs_drive_eval(&plain, 3.0 - p.shaper.imp_t[2], &q3, &qd3);
  double *A = p.shaper.imp_a;
  CHECK(fabs(q - (0.25 + A[0] * (q1 - 0.25) + A[1] * (q2 - 0.25) + A[2] * (q3 - 0.25))) < 1e-14, "convolution %g", q);
  CHECK(fabs(qd - (A[0] * qd1 + A[1] * qd2 + A[2] * qd3)) < 1e-14, "rate of the convolution");
  CHECK(fabs(cs_drive_end(&p) - (2.5 + p.shaper.imp_t[2])) < 1e-14, "end %g", cs_drive_end(&p));
  cs_drive_eval(&p, 30.0, &q, &qd);
  CHECK(fabs(q - 1.25) < 1e-15 && qd == 0, "reaches q0 + delta: %.17g", q);

  /* a table shaped the same way: no q0, the copies of the table */
  static double tab[3 * 3] = {1.0, 0.5, 0, 2.0, 1.0, 0, 3.0, 2.0, 0};
  cs_drive_table_slopes(3, tab);
  csProfile pt;
  memset(&pt, 0, sizeof pt);
  pt.ntable = 3;
  pt.table = tab;
  csProfile ptab = pt;
  pt.shaper.nimp = cs_shaper_impulses(CS_SHAPER_ZV, 0.5, 0.0, V, pt.shaper.imp_t, pt.shaper.imp_a);
  cs_drive_eval(&pt, 2.5, &q, &qd);
  cs_drive_eval(&ptab, 2.5, &q1, &qd1);
  cs_drive_eval(&ptab, 1.5, &q2, &qd2);
  CHECK(fabs(q - 0.5 * (q1 + q2)) < 1e-15 && fabs(qd - 0.5 * (qd1 + qd2)) < 1e-15, "a shaped table %g", q);
  cs_drive_eval(&pt, 0.0, &q, &qd);
  CHECK(q == 0.5 && qd == 0, "a shaped table starts at its first point");
  CHECK(cs_drive_end(&pt) == 4.0, "a shaped table ends T/2 later");

  /* zero residual vibration at the design frequency: < 1e-6 of the
   * unshaped move's, undamped and damped */
  const double zetas[2] = {0.0, zeta};
  for (int iz = 0; iz < 2; iz++) {
    double z = zetas[iz], tend = 20.0;
    shaped(&p, CS_SHAPER_NONE, f, z, V);
    double r0 = residual(&p, f, z, tend);
    CHECK(r0 > 1e-2, "the unshaped move leaves a residual (%g)", r0);
    shaped(&p, CS_SHAPER_ZV, f, z, V);
    double rzv = residual(&p, f, z, tend) / r0;
    shaped(&p, CS_SHAPER_ZVD, f, z, V);
    double rzvd = residual(&p, f, z, tend) / r0;
    NOTE("zeta %g: unshaped residual %.4g, ZV %.3g, ZVD %.3g of it", z, r0, rzv, rzvd);
    CHECK(rzv < 1e-6, "zv at zeta %g: residual %g of the unshaped", z, rzv);
    CHECK(rzvd < 1e-6, "zvd at zeta %g: residual %g of the unshaped", z, rzvd);
    /* a shaper designed 10 % off leaves a residual: the test sees it */
    shaped(&p, CS_SHAPER_ZV, 1.1 * f, z, V);
    double roff = residual(&p, f, z, tend) / r0;
    CHECK(roff > 1e-2, "zv 10 %% off: residual %g", roff);
    /* ZVD is flatter than ZV about the design frequency */
    shaped(&p, CS_SHAPER_ZVD, 1.1 * f, z, V);
    CHECK(residual(&p, f, z, tend) / r0 < roff / 3, "zvd less sensitive than zv");
  }
  /* EI (undamped): V at the design frequency, zero at the two frequencies
   * where cos(pi f'/f) = -(1 - V)/(1 + V), f (1 +- 0.14); below V between them */
  shaped(&p, CS_SHAPER_NONE, f, 0, V);
  double r0 = residual(&p, f, 0, 20.0);
  shaped(&p, CS_SHAPER_EI, f, 0, V);
  double rei = residual(&p, f, 0, 20.0) / r0;
  CHECK(fabs(rei - V) < 1e-6, "ei: residual %g of the unshaped at the design frequency (V = %g)", rei, V);
  int below = 1;
  for (double ff = 0.9 * f; ff <= 1.1 * f + 1e-12; ff += 0.02 * f) {
    shaped(&p, CS_SHAPER_NONE, ff, 0, V);
    double rr0 = residual(&p, ff, 0, 20.0);
    shaped(&p, CS_SHAPER_EI, f, 0, V);
    below &= residual(&p, ff, 0, 20.0) / rr0 <= V + 1e-6;
  }
  CHECK(below, "ei: residual <= V within +-10 %% of the design frequency");

  /* through the model: the pendulum's frequency from the rope and load */
  csModel m;
  csError err;
  cs_model_default(&m);
  CHECK(cs_param_set(&m, "drive2.shaper.kind", "zv", &err) == CS_OK, "set zv");
  CHECK(cs_param_set(&m, "drive2.shaper.kind", "zw", &err) != CS_OK && strcmp(err.key, "drive2.shaper.kind") == 0,
        "a bad kind names its key: %s", err.key);
  CHECK(cs_model_finalize(&m, &err) == CS_OK, "finalize");
  double L = m.rope_l0 + m.load_mass * m.gravity / m.rope_stiff, fp = sqrt(m.gravity / L) / (2 * CS_PI);
  CHECK(fabs(cs_pendulum_frequency(&m) - fp) < 1e-15, "pendulum frequency %g", fp);
  const csShaper *sh = &m.drive[0].ref.shaper;
  CHECK(sh->nimp == 2 && fabs(sh->imp_t[1] - 0.5 / fp) < 1e-12, "drive2: zv at the pendulum's %g Hz", fp);
  CHECK(m.drive[1].ref.shaper.nimp == 0, "drive3 unshaped");
  CHECK(fabs(cs_drive_end(&m.drive[0].ref) - (9.0 + 0.5 / fp)) < 1e-12, "the slew ends T/2 later");
  CHECK(cs_param_set(&m, "drive2.shaper.frequency", "0.5 Hz", &err) == CS_OK && cs_model_finalize(&m, &err) == CS_OK &&
        fabs(sh->imp_t[1] - 1.0) < 1e-15, "a given frequency");
  /* on the crane: a small slew's residual sway across the boom grows with
   * the slew (the tip's acceleration R psi2''), its part along the boom
   * with the square (the centripetal R psi2'^2); ZV at the model's
   * pendulum removes the part across the boom, not the centripetal one
   * (a squared rate is not the sum of the shaped copies) */
  double r2, t2, r4, t4, rzv, tz;
  CHECK(crane_slew(2, "none", &r2, &t2) && crane_slew(4, "none", &r4, &t4) && crane_slew(2, "zv", &rzv, &tz),
        "the crane slews");
  NOTE("residual sway of 2 and 4 deg slews: across %.4g, %.4g; along %.4g, %.4g; with zv at 2 deg %.4g, %.4g", t2, t4,
       r2, r4, tz, rzv);
  CHECK(fabs(t4 / t2 - 2) < 0.15, "across the boom: linear in the slew (ratio %g)", t4 / t2);
  CHECK(fabs(r4 / r2 - 4) < 0.5, "along the boom: quadratic in the slew (ratio %g)", r4 / r2);
  CHECK(tz < 0.1 * t2, "zv removes the sway across the boom: %g of %g", tz, t2);
  CHECK(rzv > 0.2 * r2, "zv leaves the centripetal part: %g of %g", rzv, r2);

  /* the fingerprint counts the shaper keys only with a shaper */
  csModel a0, a1;
  cs_model_default(&a0);
  cs_model_default(&a1);
  cs_param_set(&a1, "drive3.shaper.vtol", "0.1", &err);
  CHECK(cs_param_hash(&a0, 1) == cs_param_hash(&a1, 1), "no shaper: shaper keys out of the fingerprint");
  cs_param_set(&a1, "drive3.shaper.kind", "ei", &err);
  CHECK(cs_param_hash(&a0, 1) != cs_param_hash(&a1, 1), "a shaper changes the fingerprint");
  return check_done("test_shaper");
}
