/* test_friction.c - the LuGre element and the joint friction formulas of the
 * paper on cases with hand-computed answers. */
#include <math.h>
#ifndef M_E
#define M_E 2.7182818284590452354
#endif

#include "check.h"
#include "cs_friction.h"
#include "cs_math.h"

int main(void) {
  static csModel m;
  cs_model_default(&m);
  CHECK(cs_model_finalize(&m, NULL) == CS_OK, "finalize");
  const csLuGre *p = &m.face[0];

  /* Stribeck curve: g(0) = mu_s, g(inf) = mu_k, g(v_s) = mu_k + (mu_s-mu_k)/e */
  CHECK(fabs(cs_lugre_g(p, 0) - 0.15) < 1e-15, "g(0) = mu_s");
  CHECK(fabs(cs_lugre_g(p, 1.0) - 0.10) < 1e-15, "g(large v) = mu_k");
  CHECK(fabs(cs_lugre_g(p, 0.01) - (0.10 + 0.05 / M_E)) < 1e-15, "g(v_s)");
  /* the curve is the formula to the last bit at every speed, where exp
   * underflows (|v| / v_s past 27.3) too, and NaN stays NaN */
  {
    int same = 1;
    double worst = 0;
    for (double r = -40; r <= 40; r += 0.0137) {
      double v = r * p->v_s, q = v / p->v_s, g = cs_lugre_g(p, v);
      double f = p->mu_k + (p->mu_s - p->mu_k) * exp(-q * q);
      if (g != f) same = 0, worst = r;
    }
    CHECK(same, "g(v) bit for bit the formula (first difference at |v| / v_s = %g)", worst);
    CHECK(isnan(cs_lugre_g(p, NAN)), "g(NaN) is NaN");
  }

  /* at the steady bristle state z = g(v) sgn(v) / sigma0: zdot = 0 and mu
   * is the steady curve */
  for (double v = -0.3; v <= 0.3; v += 0.01) {
    if (fabs(v) < 1e-9) continue;
    double zss = cs_lugre_g(p, v) * (v > 0 ? 1 : -1) / p->sigma0, zd;
    double mu = cs_lugre_eval(p, CS_SIGMA1_CONSTANT, 0.01, v, zss, &zd);
    CHECK(fabs(zd) < 1e-12 && fabs(mu - cs_lugre_steady(p, v)) < 1e-12,
          "steady state at v = %g: zdot %g, mu %g vs %g", v, zd, mu, cs_lugre_steady(p, v));
  }

  /* sticking: v = 0 gives zdot = 0 and mu = sigma0 z */
  {
    double zd, mu = cs_lugre_eval(p, CS_SIGMA1_CONSTANT, 0.01, 0.0, 1e-6, &zd);
    CHECK(zd == 0 && fabs(mu - 0.1) < 1e-15, "stick: mu = sigma0 z (%g)", mu);
  }

  /* exponential sigma1 law: damping vanishes at large v */
  {
    double zd1, zd2, v = 0.1, z = 0;
    double mu1 = cs_lugre_eval(p, CS_SIGMA1_CONSTANT, 0.01, v, z, &zd1);
    double mu2 = cs_lugre_eval(p, CS_SIGMA1_EXPONENTIAL, 0.01, v, z, &zd2);
    CHECK(fabs(mu1 - (p->sigma1 * v + p->sigma2 * v)) < 1e-12, "constant sigma1");
    CHECK(fabs(mu2 - p->sigma2 * v) < 1e-12, "exponential sigma1 at v = 10 v_d");
  }

  /* zero friction coefficients: no bristle force, no bristle motion */
  {
    csLuGre zero = *p;
    zero.mu_s = zero.mu_k = 0;
    double zd, mu = cs_lugre_eval(&zero, CS_SIGMA1_CONSTANT, 0.01, 0.2, 0, &zd);
    CHECK(zd == 0 && fabs(mu - zero.sigma2 * 0.2) < 1e-15, "mu_s = mu_k = 0");
  }

  /* thrust face: uniform pressure radius of joint 2 is 0.204 m (MODEL.md),
   * the printed formula gives 0.306 m, outside the face */
  CHECK(fabs(m.thrust_k[0] - 0.2041666667) < 1e-9, "r_C joint 2 = %g", m.thrust_k[0]);
  CHECK(fabs(m.face_r[CS_F2A] - 0.15) < 1e-15 && fabs(m.face_r[CS_F3B] - 0.04) < 1e-15,
        "bearing radii d/2");
  {
    static csModel mp;
    cs_model_default(&mp);
    mp.thrust_face = CS_THRUST_PRINTED;
    cs_model_finalize(&mp, NULL);
    CHECK(fabs(mp.thrust_k[0] - 0.30625) < 1e-12, "printed r_C joint 2 = %g", mp.thrust_k[0]);
  }

  /* revolute joint faces (Fig. 2a) */
  {
    double nf[3];
    double f1[3] = {0, 0, -5000}, n0[3] = {0, 0, 0};
    cs_friction_revolute(&m, 0, f1, n0, nf);
    CHECK(nf[0] == 0 && nf[1] == 0 && nf[2] == 5000, "pure axial force loads face C only");
    double f2[3] = {400, -300, 0};
    cs_friction_revolute(&m, 0, f2, n0, nf);
    CHECK(fabs(nf[0] - 250) < 1e-12 && fabs(nf[1] - 250) < 1e-12 && nf[2] == 0,
          "a radial force is shared by A and B: %g %g", nf[0], nf[1]);
    double f0[3] = {0, 0, 0}, n1[3] = {0, 1000, 0};
    cs_friction_revolute(&m, 1, f0, n1, nf); /* joint 3, a = 0.4 */
    CHECK(fabs(nf[0] - 2500) < 1e-9 && fabs(nf[1] - 2500) < 1e-9,
          "a bending moment is a couple of a: %g %g", nf[0], nf[1]);
    /* force and moment together: A and B differ */
    double f3[3] = {1000, 0, 0}, n3[3] = {0, 200, 0};
    cs_friction_revolute(&m, 0, f3, n3, nf); /* a = 1: fny = 200 */
    CHECK(fabs(nf[0] - 300) < 1e-9 && fabs(nf[1] - 700) < 1e-9,
          "A = |f/2 - n/a|, B = |f/2 + n/a|: %g %g", nf[0], nf[1]);
  }

  /* prismatic joint pads (Fig. 2b) */
  {
    double pad[8], zero3[3] = {0, 0, 0};
    double f1[3] = {1200, 0, 0};
    /* a transverse force through the overlap's middle: n_O = f lo / 2
     * cancels, leaving a quarter of f on four pads */
    double lo = m.l4 - 1.5, n1[3] = {0, 0.5 * 1200 * lo, 0};
    double s = cs_friction_pads(&m, 1.5, f1, n1, pad);
    CHECK(fabs(s - 1200) < 1e-9, "a centred transverse force: pads sum %g", s);
    CHECK(fabs(pad[0] - 300) < 1e-9 && pad[1] == 0, "pad 1 carries f/4 (%g)", pad[0]);
    /* torsion only: n_z = 100 N m; each pad carries its share */
    double n2[3] = {0, 0, 100};
    s = cs_friction_pads(&m, 1.5, zero3, n2, pad);
    double rr = 0.12 * 0.12 + 0.10 * 0.10;
    double expect = 4 * 0.5 * 0.10 / rr * 100 + 4 * 0.5 * 0.12 / rr * 100;
    CHECK(fabs(s - expect) < 1e-9, "torsion: pads sum %g, expected %g", s, expect);
    /* a pure bending moment: a couple across the overlap */
    double n3[3] = {0, 600, 0};
    s = cs_friction_pads(&m, 1.5, zero3, n3, pad);
    CHECK(fabs(s - 4 * 0.5 * 600 / lo) < 1e-9, "bending: pads sum %g", s);
  }
  return check_done("test_friction");
}
