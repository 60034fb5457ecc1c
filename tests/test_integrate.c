/* test_integrate.c - RK4 converges at fourth order and Dormand-Prince at
 * fifth order on the frictionless crane (a smooth case: equilibrium start,
 * a quintic slew and boom move starting on a step boundary), RK4's
 * amplification on a harmonic oscillator, the Dormand-Prince continuous
 * extension's local order, and the adaptive integrators (dopri5, cvode)
 * against converged RK4 runs with friction and without: error within
 * tolerance, shrinking with it, deterministic, and reported when a run
 * cannot meet it; CVODE's vector kernels compiled here against SUNDIALS'
 * own, bit for bit; no step-size trap on LuGre's kink. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "cs_dyn.h"
#include "cvode_impl.h"
#include "cs_integrate.h"
#include "cs_linalg.h"
#include "cs_sim.h"

static double min_tension;

static void run_with(const csModel *m0, double dt, double tend, double *y,
                     int (*step)(const csModel *, csData *, double)) {
  static csModel m;
  m = *m0;
  m.dt = dt;
  m.output_dt = dt;
  cs_model_finalize(&m, NULL);
  csData *d = cs_data_create(&m);
  cs_initial_state(&m, d, NULL);
  long n = lround(tend / dt);
  for (long i = 0; i < n; i++) {
    step(&m, d, dt);
    d->t = (double)(i + 1) * dt;
    min_tension = fmin(min_tension, d->rope_tension);
  }
  memcpy(y, d->y, sizeof d->y);
  cs_data_free(d);
}

static void run(const csModel *m0, double dt, double tend, double *y) {
  run_with(m0, dt, tend, y, cs_rk4_step);
}

/* the load path every 10 ms of a whole simulation */
typedef struct {
  double p[4096][3];
  int n;
} Path;

static int path_sample(void *user, const csModel *m, const csData *d) {
  (void)m;
  Path *p = user;
  if (p->n >= 4096) return 1;
  memcpy(p->p[p->n++], d->y + CS_XL, sizeof p->p[0]);
  return 0;
}

static csStatus simulate(const csModel *m, Path *p, long *rhs, csError *err) {
  csSim *s = cs_sim_create(m);
  p->n = 0;
  cs_sim_set_state_sampler(s, path_sample, p);
  csStatus st = cs_sim_run(s, err);
  if (rhs) *rhs = cs_sim_rhs_calls(s);
  cs_sim_free(s);
  return st;
}

static double path_dist(const Path *a, const Path *b) {
  if (a->n != b->n || a->n == 0) return INFINITY;
  double w = 0;
  for (int i = 0; i < a->n; i++)
    w = fmax(w, sqrt(pow(a->p[i][0] - b->p[i][0], 2) + pow(a->p[i][1] - b->p[i][1], 2) +
                     pow(a->p[i][2] - b->p[i][2], 2)));
  return w;
}

static double dist(const double *a, const double *b) {
  double s = 0;
  for (int i = 0; i < 2 * CS_NQ; i++) s = fmax(s, fabs(a[i] - b[i]));
  return s;
}

static double urand(double a, double b) { return a + (b - a) * rand() / (double)RAND_MAX; }

/* CVODE's block solver: on a random Jacobian of the crane's block form it
 * gives the dense LU's answer for I - gamma J; a zero pivot is reported */
static void test_newton_block(void) {
  static double D[CS_NY * CS_NY];
  static csJacobian J;
  double b[CS_NY], x[CS_NY], xd[CS_NY], g = 3e-3;
  srand(7);
  memset(&J, 0, sizeof J);
  for (int i = 0; i < CS_NQ; i++)
    for (int j = 0; j < CS_NY; j++) J.Jv[i][j] = urand(-300, 300);
  for (int i = 0; i < CS_NQ; i++) J.Jv[i][CS_NQ + i] = -urand(0, 1000); /* damping */
  for (int f = 0; f < CS_NF; f++) {
    for (int j = 0; j < CS_NQ; j++) J.Jzv[f][j] = urand(-1, 1);
    J.Jzz[f] = -urand(0, 3e4);
  }
  for (int i = 0; i < CS_NY; i++) b[i] = urand(-1, 1);
  /* the dense Newton matrix, row-major, from the blocks */
  memset(D, 0, sizeof D);
  for (int i = 0; i < CS_NQ; i++) {
    D[i * CS_NY + i] = 1.0;
    D[i * CS_NY + CS_NQ + i] = -g;
    for (int j = 0; j < CS_NY; j++)
      D[(CS_NQ + i) * CS_NY + j] = (CS_NQ + i == j) - g * J.Jv[i][j];
  }
  for (int f = 0; f < CS_NF; f++) {
    int r = 2 * CS_NQ + f;
    for (int j = 0; j < CS_NQ; j++) D[r * CS_NY + CS_NQ + j] = -g * J.Jzv[f][j];
    D[r * CS_NY + r] = 1.0 - g * J.Jzz[f];
  }
  csNewtonLU f;
  CHECK(cs_newton_factor(&f, &J, g) == 0, "a regular Newton matrix was not factored");
  cs_newton_solve(&f, b, x);
  memcpy(xd, b, sizeof xd);
  CHECK(cs_lu_solve(CS_NY, D, xd) == 0, "dense LU");
  double w = 0.0;
  for (int i = 0; i < CS_NY; i++) w = fmax(w, fabs(x[i] - xd[i]) / (1.0 + fabs(xd[i])));
  CHECK(w < 1e-12, "block solve differs from the dense LU by %g", w);
  J.Jzz[3] = 1.0 / g; /* 1 - gamma Jzz = 0 */
  CHECK(cs_newton_factor(&f, &J, g) == 2 * CS_NQ + 4,
        "the zero pivot of bristle state 3 must be reported (got %d)", f.last);
}

/* the kernels of cvode_vec.c give SUNDIALS' serial results to the bit, in
 * every special case of its linear sum, scale and linear combination
 * (aliased outputs, coefficients 1, -1, a = b, a = -b) */
static int same_bits(N_Vector a, N_Vector b) {
  return memcmp(N_VGetArrayPointer(a), N_VGetArrayPointer(b), CS_NY * sizeof(double)) == 0;
}

static void test_vector_kernels(void) {
  SUNContext ctx;
  if (SUNContext_Create(CS_SUN_COMM_NULL, &ctx) != 0) {
    CHECK(0, "no SUNDIALS context");
    return;
  }
  N_Vector ref = N_VNew_Serial(CS_NY, ctx), ours = N_VNew_Serial(CS_NY, ctx);
  cs_cvode_vec_ops(ours);
  N_Vector x[2] = {N_VClone(ref), N_VClone(ours)}, y[2] = {N_VClone(ref), N_VClone(ours)};
  N_Vector z[2] = {N_VClone(ref), N_VClone(ours)}, w[2] = {N_VClone(ref), N_VClone(ours)};
  /* values whose sums and products round */
  unsigned long long r = 88172645463325252ull;
  for (int k = 0; k < 2; k++)
    for (int i = 0; i < CS_NY; i++) {
      double v[4];
      for (int j = 0; j < 4; j++) {
        r ^= r << 13, r ^= r >> 7, r ^= r << 17;
        v[j] = ((double)(r >> 11) / 9007199254740992.0 - 0.3) * pow(10.0, (int)(r % 7) - 3);
      }
      N_VGetArrayPointer(x[k])[i] = v[0];
      N_VGetArrayPointer(y[k])[i] = v[1];
      N_VGetArrayPointer(z[k])[i] = v[2];
      N_VGetArrayPointer(w[k])[i] = v[3] + 2.0;
    }
  /* the same inputs in both, and kept (aliased outputs overwrite them) */
  N_Vector px = N_VClone(ref), py = N_VClone(ref);
  N_VScale(1.0, x[0], px);
  N_VScale(1.0, y[0], py);
  N_VScale(1.0, w[0], w[1]);
  const double cs[] = {1.0, -1.0, 0.7, -0.7, 1.3, 0.0};
  int bad = 0, n = 0;
  for (int ia = 0; ia < 6; ia++)
    for (int ib = 0; ib < 6; ib++)
      for (int alias = 0; alias < 3; alias++) {
        N_Vector out[2];
        for (int k = 0; k < 2; k++) {
          N_VScale(1.0, px, x[k]);
          N_VScale(1.0, py, y[k]);
          out[k] = alias == 0 ? z[k] : alias == 1 ? x[k] : y[k];
          N_VLinearSum(cs[ia], x[k], cs[ib], y[k], out[k]);
        }
        bad += !same_bits(out[0], out[1]);
        n++;
      }
  CHECK(bad == 0, "N_VLinearSum differs from SUNDIALS' in %d of %d cases", bad, n);
  bad = 0;
  for (int ia = 0; ia < 6; ia++)
    for (int alias = 0; alias < 2; alias++) {
      N_Vector out[2];
      for (int k = 0; k < 2; k++) {
        N_VScale(1.0, py, y[k]);
        out[k] = alias ? y[k] : z[k];
        N_VScale(cs[ia], y[k], out[k]);
      }
      bad += !same_bits(out[0], out[1]);
    }
  CHECK(bad == 0, "N_VScale differs from SUNDIALS' in %d cases", bad);
  /* the element-wise operations and the norms */
  for (int k = 0; k < 2; k++) N_VScale(1.0, px, x[k]), N_VScale(1.0, py, y[k]);
  for (int k = 0; k < 2; k++) N_VProd(x[k], y[k], z[k]);
  CHECK(same_bits(z[0], z[1]), "N_VProd differs");
  for (int k = 0; k < 2; k++) N_VDiv(x[k], w[k], z[k]);
  CHECK(same_bits(z[0], z[1]), "N_VDiv differs");
  for (int k = 0; k < 2; k++) N_VAbs(x[k], z[k]);
  CHECK(same_bits(z[0], z[1]), "N_VAbs differs");
  for (int k = 0; k < 2; k++) N_VInv(w[k], z[k]);
  CHECK(same_bits(z[0], z[1]), "N_VInv differs");
  for (int k = 0; k < 2; k++) N_VAddConst(x[k], 0.37, z[k]);
  CHECK(same_bits(z[0], z[1]), "N_VAddConst differs");
  for (int k = 0; k < 2; k++) N_VConst(-2.5, z[k]);
  CHECK(same_bits(z[0], z[1]), "N_VConst differs");
  CHECK(N_VMaxNorm(x[0]) == N_VMaxNorm(x[1]), "N_VMaxNorm differs");
  CHECK(N_VWrmsNorm(x[0], w[0]) == N_VWrmsNorm(x[1], w[1]), "N_VWrmsNorm differs");
  CHECK(N_VWSqrSumLocal(x[0], w[0]) == N_VWSqrSumLocal(x[1], w[1]), "N_VWSqrSumLocal differs");
  /* fused: a linear combination of 1 to 4 vectors, into a fresh vector or
   * into its first one with c0 = 1 or not; Z_j = a_j x + Y_j */
  bad = 0;
  for (int nv = 1; nv <= 4; nv++)
    for (int into = 0; into < 2; into++)
      for (int c0 = 0; c0 < 2; c0++) {
        double c[4] = {c0 ? 1.0 : 0.9, -1.0, 0.3, 1.7};
        N_Vector out[2];
        for (int k = 0; k < 2; k++) {
          N_VScale(1.0, px, x[k]);
          N_Vector X[4] = {x[k], y[k], w[k], y[k]};
          out[k] = into ? x[k] : z[k];
          N_VLinearCombination(nv, c, X, out[k]);
        }
        bad += !same_bits(out[0], out[1]);
      }
  CHECK(bad == 0, "N_VLinearCombination differs from SUNDIALS' in %d cases", bad);
  {
    double a[2] = {0.3, -1.0};
    N_Vector Y[2][2] = {{y[0], w[0]}, {y[1], w[1]}}, Z[2][2] = {{z[0], x[0]}, {z[1], x[1]}};
    for (int k = 0; k < 2; k++) N_VScaleAddMulti(2, a, y[k], Y[k], Z[k]);
    CHECK(same_bits(z[0], z[1]) && same_bits(x[0], x[1]), "N_VScaleAddMulti differs");
  }
  for (int k = 0; k < 2; k++) {
    N_VDestroy(x[k]);
    N_VDestroy(y[k]);
    N_VDestroy(z[k]);
    N_VDestroy(w[k]);
  }
  N_VDestroy(px);
  N_VDestroy(py);
  N_VDestroy(ref);
  N_VDestroy(ours);
  SUNContext_Free(&ctx);
}

/* LuGre's kink at zero rate (cvode_ls.c): a joint that sticks within its
 * tolerance of zero rate once held CVODE's step at a few microseconds for
 * thousands of steps.  Whole default runs on settings where that happened
 * (the right-hand sides before the fix in brackets; the default run needed
 * about 24,000) now cost about what the default costs. */
static int no_sample(void *user, const csModel *m, const csData *d) {
  (void)user;
  (void)m;
  (void)d;
  return 0;
}

static void test_kink(void) {
  static const struct {
    double mass, hmax, rtol, atol;
    long before;
  } RUNS[] = {{1000, 0.02, 1e-5, 1e-7, 1728199},
              {800, 0.03, 1e-5, 1e-6, 1418745},
              {800, 0.03, 1e-4, 1e-4 / 99, 1158522}};
  static csModel m;
  cs_model_default(&m);
  m.integrator = CS_INTEG_CVODE;
  cs_model_finalize(&m, NULL);
  csSim *s = cs_sim_create(&m);
  csError err;
  CHECK(cs_sim_run(s, &err) == CS_OK, "the default run: %s", err.msg);
  long base = cs_sim_rhs_calls(s);
  cs_sim_free(s);
  /* and BDF's instability near the imaginary axis (CVODE's stability
   * limit detection): with sim.nls_coef 0.1 and the time series' samples
   * (a right-hand side at each), the default run once took 30,556 steps,
   * 19.5 s to 20 s at 14 us with the state alternating step by step */
  cs_model_default(&m);
  m.integrator = CS_INTEG_CVODE;
  m.nls_coef = 0.1;
  cs_model_finalize(&m, NULL);
  s = cs_sim_create(&m);
  cs_sim_set_sampler(s, no_sample, NULL);
  CHECK(cs_sim_run(s, &err) == CS_OK, "nls_coef 0.1: %s", err.msg);
  NOTE("stability limit: sim.nls_coef 0.1 with samples: %ld steps, %ld right-hand sides (before: 30556 and "
       "49547)", cs_sim_steps(s), cs_sim_rhs_calls(s));
  CHECK(cs_sim_rhs_calls(s) < 2 * base, "nls_coef 0.1: %ld right-hand sides", cs_sim_rhs_calls(s));
  cs_sim_free(s);
  /* and a loose setting whose runs once left the bristles' bound with a
   * kink window too wide (rtol 1e-3, atol 1e-4, order 2, nls_coef 0.1) */
  static const double LOOSE_MASS[] = {950, 1000, 1150};
  for (size_t r = 0; r < sizeof LOOSE_MASS / sizeof LOOSE_MASS[0]; r++) {
    cs_model_default(&m);
    m.integrator = CS_INTEG_CVODE;
    m.load_mass = LOOSE_MASS[r];
    m.rtol = 1e-3;
    m.atol = 1e-4;
    m.max_order = 2;
    m.nls_coef = 0.1;
    cs_model_finalize(&m, NULL);
    s = cs_sim_create(&m);
    cs_sim_set_sampler(s, no_sample, NULL);
    csStatus st = cs_sim_run(s, &err);
    CHECK(st == CS_OK, "loose setting, load %g kg: %s", LOOSE_MASS[r], st == CS_OK ? "" : err.msg);
    cs_sim_free(s);
  }
  for (size_t r = 0; r < sizeof RUNS / sizeof RUNS[0]; r++) {
    cs_model_default(&m);
    m.integrator = CS_INTEG_CVODE;
    m.load_mass = RUNS[r].mass;
    m.hmax = RUNS[r].hmax;
    m.rtol = RUNS[r].rtol;
    m.atol = RUNS[r].atol;
    cs_model_finalize(&m, NULL);
    s = cs_sim_create(&m);
    csStatus st = cs_sim_run(s, &err);
    long rhs = cs_sim_rhs_calls(s);
    NOTE("kink: load %g kg, hmax %g s, rtol %g, atol %.3g: %ld right-hand sides (before the fix %ld; "
         "the default run %ld)", RUNS[r].mass, RUNS[r].hmax, RUNS[r].rtol, RUNS[r].atol, rhs,
         RUNS[r].before, base);
    CHECK(st == CS_OK && rhs < 2 * base, "kink: run %zu took %ld right-hand sides (%s)", r, rhs,
          st == CS_OK ? "ok" : err.msg);
    cs_sim_free(s);
  }
}

int main(void) {
  test_newton_block();
  test_vector_kernels();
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

  /* Dormand-Prince with fixed steps: fifth order on the same smooth case */
  {
    double z1[CS_NY], z2[CS_NY], z3[CS_NY], z4[CS_NY];
    run_with(&m, 8e-3, 2.0, z1, cs_dopri5_step);
    run_with(&m, 4e-3, 2.0, z2, cs_dopri5_step);
    run_with(&m, 2e-3, 2.0, z3, cs_dopri5_step);
    run_with(&m, 1e-3, 2.0, z4, cs_dopri5_step);
    double d1 = dist(z1, z2), d2 = dist(z2, z3), d3 = dist(z3, z4);
    NOTE("Dormand-Prince on the crane: |y(h) - y(h/2)| = %.3e, %.3e, %.3e for h = 8, 4, 2 ms; "
         "ratios %.1f, %.1f (32 = fifth order)", d1, d2, d3, d1 / d2, d2 / d3);
    CHECK(d2 / d3 > 24 && d2 / d3 < 60, "Dormand-Prince order ratio %g, expected about 32", d2 / d3);
  }

  /* its continuous extension: the interpolated y(t + 0.4 h) of one step
   * from the same state has a local error of order h^5 (ratio 32) */
  {
    static csModel mm;
    mm = m;
    mm.output_dt = 1e-5;
    mm.dt = 1e-5;
    cs_model_finalize(&mm, NULL);
    csData *d = cs_data_create(&mm);
    double e[3];
    for (int k = 0; k < 3; k++) {
      double h = 0.02 / (1 << k), y[CS_NY], yref[CS_NY];
      cs_initial_state(&mm, d, NULL);
      for (int i = 0; i < 50; i++) cs_rk4_step(&mm, d, 1e-3); /* into the move */
      double t0 = d->t, y0[CS_NY];
      memcpy(y0, d->y, sizeof y0);
      cs_dopri5_step(&mm, d, h);
      cs_dopri5_dense(d, t0 + 0.4 * h, y);
      memcpy(d->y, y0, sizeof y0);
      d->t = t0;
      long n = lround(0.4 * h / 1e-5);
      for (long i = 0; i < n; i++) cs_rk4_step(&mm, d, 1e-5);
      memcpy(yref, d->y, sizeof yref);
      e[k] = dist(y, yref);
    }
    cs_data_free(d);
    NOTE("Dormand-Prince dense output at 0.4 h: local errors %.3e, %.3e, %.3e for h = 20, 10, 5 ms; "
         "ratios %.1f, %.1f (32 = order 5 locally)", e[0], e[1], e[2], e[0] / e[1], e[1] / e[2]);
    CHECK(e[0] / e[1] > 20 && e[1] / e[2] > 20, "dense output ratios %g, %g: expected about 32",
          e[0] / e[1], e[1] / e[2]);
  }

  /* the adaptive integrators on whole runs: the default crane's first
   * 2.5 s (the slew breaks away at 1 s), with friction and without */
  {
    static csModel a;
    static Path ref, p, q;
    csError err;
    long rhs_ref = 0, rhs = 0;
    for (int fr = 0; fr <= 1; fr++) {
      cs_model_default(&a);
      a.integrator = CS_INTEG_RK4; /* the reference */
      a.friction = fr;
      a.duration = 2.5;
      a.dt = fr ? 1e-5 : 2.5e-5;
      CHECK(cs_model_finalize(&a, &err) == CS_OK, "model");
      CHECK(simulate(&a, &ref, &rhs_ref, &err) == CS_OK, "reference: %s", err.msg);
      double e_loose = 0, e_tight = 0;
      for (int integ = CS_INTEG_DOPRI5; integ <= CS_INTEG_CVODE; integ++) {
        if (fr && integ == CS_INTEG_DOPRI5) continue; /* too stiff: see the bench */
        const char *name = integ == CS_INTEG_DOPRI5 ? "dopri5" : "cvode";
        for (int k = 0; k < 2; k++) {
          a.integrator = integ;
          a.rtol = k ? 1e-8 : 1e-5;
          a.atol = 0.1 * a.rtol;
          CHECK(cs_model_finalize(&a, &err) == CS_OK, "model");
          csStatus st = simulate(&a, &p, &rhs, &err);
          CHECK(st == CS_OK, "%s rtol %g, friction %d: %s", name, a.rtol, fr, err.msg);
          double e = path_dist(&ref, &p);
          NOTE("%s rtol %g, friction %s: load path within %.2e m of RK4 at %g s; "
               "%ld right-hand sides (RK4: %ld)", name, a.rtol, fr ? "on" : "off", e, a.dt, rhs,
               rhs_ref);
          if (k) e_tight = e; else e_loose = e;
          CHECK(e < (k ? 1e-5 : 2e-3), "%s rtol %g: load error %g m", name, a.rtol, e);
        }
        CHECK(e_tight < 0.1 * e_loose, "%s: the error must shrink with rtol (%g -> %g)", name,
              e_loose, e_tight);
        /* the same again: bit-identical paths (a fresh csSim each time) */
        CHECK(simulate(&a, &q, NULL, &err) == CS_OK && memcmp(&p, &q, sizeof p) == 0,
              "%s: a second run differs", name);
        if (fr) CHECK(rhs < rhs_ref / 20, "cvode with friction: %ld right-hand sides, RK4 %ld", rhs,
                      rhs_ref);
      }
    }
    /* sim.max_order: BDF up to order 2 still meets the tolerance with
     * friction (a.friction is on here), and it is a different method: the
     * path is not bit-identical to order 5 */
    {
      a.integrator = CS_INTEG_CVODE;
      a.rtol = 1e-5;
      a.atol = 1e-6;
      a.max_order = 2;
      CHECK(cs_model_finalize(&a, &err) == CS_OK, "model");
      long rhs2 = 0;
      CHECK(simulate(&a, &q, &rhs2, &err) == CS_OK, "order 2: %s", err.msg);
      double e_ord2 = path_dist(&ref, &q);
      a.max_order = 5;
      CHECK(simulate(&a, &p, &rhs, &err) == CS_OK, "order 5: %s", err.msg);
      NOTE("cvode rtol 1e-5 with friction, BDF order <= 2: %.2e m, %ld right-hand sides "
           "(order <= 5: %.2e m, %ld)", e_ord2, rhs2, path_dist(&ref, &p), rhs);
      CHECK(e_ord2 < 2e-3 && memcmp(&p, &q, sizeof p) != 0, "order 2: error %g m", e_ord2);
      /* sim.nls_coef reaches CVODE: CVODE's own default 0.1 stops the
       * Newton iterations earlier, so the path differs, within tolerance */
      a.nls_coef = 0.1;
      long rhs_nls = 0;
      CHECK(simulate(&a, &q, &rhs_nls, &err) == CS_OK, "nls_coef 0.1: %s", err.msg);
      double e_nls = path_dist(&ref, &q);
      NOTE("cvode rtol 1e-5 with friction, sim.nls_coef 0.1: %.2e m, %ld right-hand sides "
           "(0.01: %ld)", e_nls, rhs_nls, rhs);
      CHECK(e_nls < 2e-3 && memcmp(&p, &q, sizeof p) != 0, "nls_coef 0.1: error %g m", e_nls);
      a.nls_coef = 0.01;
    }
    /* a run that cannot finish within its step budget is reported */
    for (int integ = CS_INTEG_DOPRI5; integ <= CS_INTEG_CVODE; integ++) {
      a.integrator = integ;
      a.max_steps = 50;
      a.rtol = 1e-6;
      cs_model_finalize(&a, &err);
      cs_error_clear(&err);
      csStatus st = simulate(&a, &p, NULL, &err);
      CHECK(st == CS_ERR_TOLERANCE && strstr(err.key, "max_steps"), "%d: status %s key '%s': %s",
            integ, cs_status_name(st), err.key, err.msg);
    }
  }
  test_kink();
  return check_done("test_integrate");
}
