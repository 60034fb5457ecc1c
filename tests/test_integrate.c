/* test_integrate.c - RK4 converges at fourth order on the frictionless
 * crane (a smooth case: equilibrium start, a quintic slew and boom move
 * starting on a step boundary), and on a harmonic oscillator. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "cs_dyn.h"
#include "cs_integrate.h"

static double min_tension;

static void run(const csModel *m0, double dt, double tend, double *y) {
  static csModel m;
  m = *m0;
  m.dt = dt;
  m.output_dt = dt;
  cs_model_finalize(&m, NULL);
  csData *d = cs_data_create(&m);
  cs_initial_state(&m, d, NULL);
  long n = lround(tend / dt);
  for (long i = 0; i < n; i++) {
    cs_rk4_step(&m, d, dt);
    d->t = (double)(i + 1) * dt;
    min_tension = fmin(min_tension, d->rope_tension);
  }
  memcpy(y, d->y, sizeof d->y);
  cs_data_free(d);
}

static double dist(const double *a, const double *b) {
  double s = 0;
  for (int i = 0; i < 2 * CS_NQ; i++) s = fmax(s, fabs(a[i] - b[i]));
  return s;
}

int main(void) {
  static csModel m;
  cs_model_default(&m);
  m.friction = 0;
  for (int j = 0; j < CS_ND; j++) {
    m.drive[j].ref.move[0].t0 = 0.0;
    m.drive[j].ref.move[0].duration = 2.0;
  }
  m.drive[0].ref.move[0].delta = 0.1;
  m.drive[1].ref.move[0].delta = -0.02;
  m.drive[3].ref.move[0].delta = 0.1;
  min_tension = INFINITY;
  double y1[CS_NY], y2[CS_NY], y3[CS_NY], y4[CS_NY];
  run(&m, 2e-3, 2.0, y1);
  run(&m, 1e-3, 2.0, y2);
  run(&m, 5e-4, 2.0, y3);
  run(&m, 2.5e-4, 2.0, y4);
  double e1 = dist(y1, y2), e2 = dist(y2, y3), e3 = dist(y3, y4);
  NOTE("RK4 on the crane: |y(h) - y(h/2)| = %.3e, %.3e, %.3e for h = 2, 1, 0.5 ms; "
       "ratios %.1f, %.1f (16 = fourth order)", e1, e2, e3, e1 / e2, e2 / e3);
  CHECK(min_tension > 1000, "the rope must stay taut for a smooth case (%g N)", min_tension);
  CHECK(e2 / e3 > 12 && e2 / e3 < 20, "order ratio %g, expected about 16", e2 / e3);
  CHECK(e1 / e2 > 10 && e1 / e2 < 22, "order ratio %g, expected about 16", e1 / e2);

  /* the classical RK4 amplification factor on a harmonic oscillator */
  {
    double w = 10, h = 0.01, x = 1, v = 0;
    for (int i = 0; i < 1000; i++) {
      double k1x = v, k1v = -w * w * x;
      double k2x = v + 0.5 * h * k1v, k2v = -w * w * (x + 0.5 * h * k1x);
      double k3x = v + 0.5 * h * k2v, k3v = -w * w * (x + 0.5 * h * k2x);
      double k4x = v + h * k3v, k4v = -w * w * (x + h * k3x);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    double amp = sqrt(x * x + v * v / (w * w));
    double z = w * h; /* |R(iz)|^2 = 1 - z^6/72 + z^8/576 */
    double expect = pow(1 - pow(z, 6) / 72 + pow(z, 8) / 576, 500);
    CHECK(fabs(amp - expect) < 1e-9, "RK4 amplitude %g, theory %g", amp, expect);
  }
  return check_done("test_integrate");
}
