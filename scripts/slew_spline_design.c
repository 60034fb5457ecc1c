/* slew_spline_design.c - the start of studies/tune_slew_robust.ini: the
 * weights of a spline move (driveN.spline.*) for a slew of 90 deg over TM
 * seconds whose residual sway is small over a band of pendulum frequencies,
 * on an idealised crane: rigid, no friction, the rope point on a circle of
 * radius R about the slew axis, the load a linear two-dimensional pendulum
 * under it.  The tip's path p(t) = R (cos psi, sin psi) is not linear in
 * psi: its x and y parts are what the pendulum filters (the centripetal
 * part included), and the residual sway at frequency f is
 *   (w^2 / g) |integral of p'(t) exp(-i w t) dt|,   w = 2 pi f,
 * both components together.  The rate psi' is the spline move's, sum_k c_k
 * B(t/h - k - 1) (docs/model.md), with c_k = u_k^2 >= 0; BOBYQA and SBPLX
 * minimise a p-norm (p = 8, 16, 40, 40) of the residual over NF frequencies
 * from FLO to FHI Hz, started from a sine-squared bell.  Deterministic.
 *   cc -O2 -o /tmp/slew_spline_design scripts/slew_spline_design.c -lnlopt -lm
 *   /tmp/slew_spline_design [TM=15.32] [N=30] [FLO=0.195] [FHI=0.36] [R=6.6]
 * prints the worst residual of the plain quintic and of the design, and the
 * weights as INI lines (spline.c1 = ...). */
#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#ifndef M_PI /* strict C11 has no M_PI */
#define M_PI 3.14159265358979323846
#endif
#include <stdlib.h>

#define G 9.81
enum { NF = 60, NMAX = 32 };
static double R = 6.6, Tm = 15.32, dt = 0.01, flo = 0.195, fhi = 0.36, P = 8;
static int N, nt;
static double *v, *ct, *st, *sp, *cp;

static double freq(int k) { return flo + (fhi - flo) * k / (NF - 1); }

/* the residual at frequency k of the rate v */
static double resid(int k) {
  double w = 2 * M_PI * freq(k), a = 0, b = 0, c = 0, d = 0;
  const double *C = ct + (size_t)k * nt, *S = st + (size_t)k * nt;
  for (int i = 0; i < nt; i++) {
    double vx = -R * v[i] * sp[i], vy = R * v[i] * cp[i];
    a += vx * C[i]; b += vx * S[i]; c += vy * C[i]; d += vy * S[i];
  }
  return w * w / G * dt * sqrt(a * a + b * b + c * c + d * d);
}
static double worst(double *fw) {
  double psi = 0, m = 0;
  for (int i = 0; i < nt; i++) {
    double mid = psi + 0.5 * v[i] * dt;
    sp[i] = sin(mid); cp[i] = cos(mid); psi += v[i] * dt;
  }
  for (int k = 0; k < NF; k++) {
    double r = resid(k);
    if (r > m) { m = r; if (fw) *fw = freq(k); }
  }
  return m;
}
static double bspline3(double x) {
  x = fabs(x);
  if (x >= 2) return 0;
  if (x >= 1) return (2 - x) * (2 - x) * (2 - x) / 6;
  return (4 - 6 * x * x + 3 * x * x * x) / 6;
}
static void build(const double *u) {
  double h = Tm / (N + 3), area = 0;
  for (int i = 0; i < nt; i++) {
    double s = 0;
    for (int k = 0; k < N; k++) s += u[k] * u[k] * bspline3(i * dt / h - (k + 2));
    v[i] = s; area += s * dt;
  }
  for (int i = 0; i < nt; i++) v[i] *= (M_PI / 2) / area;
}
static double objective(unsigned n, const double *u, double *grad, void *data) {
  (void)n; (void)grad; (void)data;
  build(u);
  double m = worst(NULL), s = 0;
  for (int k = 0; k < NF; k++) s += pow(resid(k) / m, P);
  return m * pow(s / NF, 1 / P);
}
int main(int argc, char **argv) {
  Tm = argc > 1 ? atof(argv[1]) : 15.32;
  N = argc > 2 ? atoi(argv[2]) : 30;
  if (argc > 3) flo = atof(argv[3]);
  if (argc > 4) fhi = atof(argv[4]);
  if (argc > 5) R = atof(argv[5]);
  if (N < 1 || N > NMAX || !(Tm > 0) || !(fhi > flo) || !(flo > 0)) {
    fprintf(stderr, "usage: slew_spline_design [TM > 0] [N 1..%d] [FLO > 0] [FHI > FLO] [R]\n", NMAX);
    return 2;
  }
  nt = (int)(Tm / dt) + 1;
  v = malloc(sizeof *v * nt); sp = malloc(sizeof *sp * nt); cp = malloc(sizeof *cp * nt);
  ct = malloc(sizeof *ct * NF * nt); st = malloc(sizeof *st * NF * nt);
  for (int k = 0; k < NF; k++)
    for (int i = 0; i < nt; i++) {
      ct[(size_t)k * nt + i] = cos(2 * M_PI * freq(k) * i * dt);
      st[(size_t)k * nt + i] = sin(2 * M_PI * freq(k) * i * dt);
    }
  double fw = 0;
  for (int i = 0; i < nt; i++) {
    double tau = i * dt / Tm;
    v[i] = (M_PI / 2) / Tm * 30 * tau * tau * (1 - tau) * (1 - tau);
  }
  double wq = worst(&fw);
  printf("; one 90 deg quintic over %g s: worst residual %.5f rad at %.3f Hz (%g-%g Hz, R %g m)\n", Tm, wq, fw, flo, fhi, R);
  double u[NMAX], lo[NMAX], hi[NMAX];
  for (int k = 0; k < N; k++) {
    double x = (k + 2.0) / (N + 3);
    u[k] = sqrt(sin(M_PI * x) * sin(M_PI * x) + 1e-3);
    lo[k] = -3; hi[k] = 3;
  }
  static const double pnorm[4] = {8, 16, 40, 40};
  for (int round = 0; round < 4; round++) {
    P = pnorm[round];
    nlopt_opt o = nlopt_create(round % 2 ? NLOPT_LN_SBPLX : NLOPT_LN_BOBYQA, N);
    nlopt_set_lower_bounds(o, lo); nlopt_set_upper_bounds(o, hi);
    nlopt_set_min_objective(o, objective, NULL);
    nlopt_set_maxeval(o, 6000); nlopt_set_xtol_rel(o, 1e-7);
    double f;
    nlopt_optimize(o, u, &f);
    nlopt_destroy(o);
  }
  build(u);
  double m = worst(&fw);
  printf("; the design, %d B-splines: worst residual %.5f rad at %.3f Hz\n", N, m, fw);
  printf("spline.n = %d\n", N);
  for (int k = 0; k < N; k++) printf("spline.c%d = %.5f\n", k + 1, u[k] * u[k]);
  return 0;
}
