/* test_rig.c - the classic single-mass behaviours of LuGre (Canudas de Wit
 * et al. 1995) with that paper's parameters. */
#include <math.h>

#include "check.h"
#include "cs_friction.h"
#include "cs_rig.h"

typedef struct { double fmin, fmax; long n; } range;

static int track(void *user, const csRigSample *s) {
  range *r = user;
  r->fmin = fmin(r->fmin, s->F);
  r->fmax = fmax(r->fmax, s->F);
  r->n++;
  return 0;
}

int main(void) {
  static csModel m;
  cs_model_default(&m);
  cs_model_finalize(&m, NULL);
  csRig r = m.rig;
  csError err;

  /* steady-state friction equals the Stribeck curve at constant velocity */
  {
    double worst = 0;
    for (double v = 1e-4; v < 1.0; v *= 3) {
      for (int s = -1; s <= 1; s += 2) {
        double f = 0;
        cs_rig_steady(&r, s * v, &f, NULL, NULL);
        worst = fmax(worst, fabs(f - cs_lugre_steady(&r.lugre, s * v)));
      }
    }
    NOTE("steady friction vs Stribeck curve: %.2e N", worst);
    CHECK(worst < 1e-9, "steady state off the Stribeck curve by %g N", worst);
  }

  /* presliding: the loop is closed and bounded by the break-away force */
  {
    double xmax, closure, fpeak;
    range rg = {1e9, -1e9, 0};
    CHECK(cs_rig_presliding(&r, 0.95, 2.0, track, &rg, 100, &xmax, &closure, &fpeak, &err) == CS_OK,
          "presliding run");
    NOTE("presliding: |x| <= %.3g m, |F| <= %.4g N, closure %.2g m", xmax, fpeak, closure);
    CHECK(xmax < 5 * r.lugre.mu_s / r.lugre.sigma0, "presliding stays micro: %g m", xmax);
    CHECK(fpeak < r.lugre.mu_s, "friction below break-away: %g", fpeak);
    CHECK(closure < 1e-3 * xmax, "loop not closed: %g", closure);
    CHECK(rg.fmin < -1.3 && rg.fmax > 1.3, "the force went round the loop");
    /* above break-away it slides: the same rig at 1.05 F_s leaves presliding */
    double x2, c2, f2;
    cs_rig_presliding(&r, 1.05, 2.0, NULL, NULL, 1, &x2, &c2, &f2, &err);
    CHECK(x2 > 100 * xmax, "above F_s the mass must slide (%g m)", x2);
  }

  /* frictional lag: the hysteresis loop in (v, F) widens with frequency */
  {
    double area[3], width[3];
    static const double w[3] = {1, 10, 25};
    for (int k = 0; k < 3; k++)
      CHECK(cs_rig_lag(&r, 1e-3, w[k], 3, NULL, NULL, 1, &area[k], &width[k], &err) == CS_OK, "lag");
    NOTE("lag loop width: %.3g, %.3g, %.3g N at w = 1, 10, 25 rad/s", width[0], width[1], width[2]);
    CHECK(width[0] < width[1] && width[1] < width[2], "the loop must widen with frequency");
    CHECK(area[0] < area[1] && area[1] < area[2], "the loop area must grow with frequency");
    CHECK(width[0] > 1e-3, "even at 1 rad/s there is a lag (%g)", width[0]);
  }

  /* stick-slip of the spring-pulled mass */
  {
    double stick;
    int slips;
    range rg = {1e9, -1e9, 0};
    CHECK(cs_rig_stickslip(&r, 30, track, &rg, 1000, &stick, &slips, &err) == CS_OK, "stick-slip");
    NOTE("stick-slip: %d slips in 30 s, stuck %.0f %% of the time, F in [%.3f, %.3f] N",
         slips, 100 * stick, rg.fmin, rg.fmax);
    CHECK(slips >= 3, "stick-slip needs repeated slips (%d)", slips);
    CHECK(stick > 0.2 && stick < 0.9, "stuck fraction %g", stick);
    CHECK(rg.fmax > 1.4, "sticking reaches near F_s (%g)", rg.fmax);
    /* a stiff spring pulled fast slides steadily: no stick-slip */
    csRig stiff = r;
    stiff.spring = 1e4;
    stiff.pull_speed = 0.5;
    double s2;
    int n2;
    cs_rig_stickslip(&stiff, 5, NULL, NULL, 1, &s2, &n2, &err);
    CHECK(s2 < 0.05, "a stiff fast pull must not stick (%g)", s2);
  }

  /* break-away force falls as the force rate rises (0.1 to 46 N/s; above
   * about 50 N/s the sigma1 zdot spike of the ramp sets the peak instead) */
  {
    double prev = 1e9, first = 0, last = 0;
    int mono = 1;
    for (int k = 0; k <= 8; k++) {
      double rate = 0.1 * pow(10.0, k / 3.0), fb;
      CHECK(cs_rig_breakaway(&r, rate, &fb, NULL, &err) == CS_OK, "break-away at %g N/s", rate);
      if (fb > prev + 1e-6) mono = 0;
      prev = fb;
      if (k == 0) first = fb;
      last = fb;
    }
    NOTE("break-away: %.4g N at 0.1 N/s, %.4g N at 46 N/s", first, last);
    CHECK(mono, "break-away must fall with the rate");
    CHECK(first > 0.97 * r.lugre.mu_s && first <= r.lugre.mu_s + 1e-9, "slow: near F_s (%g)", first);
    CHECK(last < 0.8 * first, "fast: clearly lower (%g)", last);
  }
  return check_done("test_rig");
}
