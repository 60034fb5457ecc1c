/* test_fit.c - identification from measured records: every kind of record
 * recovers the parameters that made its noise-free data; the objective of
 * several records is the weighted sum of theirs; a validate record never
 * moves the fit; least squares and BOBYQA agree on a smooth problem; the
 * spring-pulled rig integrated by CVODE has the stick-slip period of the
 * classic RK4 experiment; the rig's CVODE against RK4; the force measured
 * behind a mass (rig.mass in an imposed-motion record). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "study_check.h"
#include "cs_fit.h"
#include "cs_friction.h"
#include "cs_math.h"
#include "cs_optim.h"
#include "cs_params.h"
#include "cs_rig.h"
#include "cs_rng.h"
#include "cs_config.h"
#include "cs_sim.h"
#include "cs_timeseries.h"

static char root[] = "/tmp/cs_test_fitXXXXXX";

static void write_file(const char *name, const char *text) {
  char path[600];
  snprintf(path, sizeof path, "%s/%s", root, name);
  check_write_text(path, text);
}

static csStudy *load(const char *name) {
  char path[600];
  snprintf(path, sizeof path, "%s/%s", root, name);
  return check_load_study(path);
}

/* run a fit study into root/out */
static int fit(csStudy *st, const char *out, csOptimReport *r) {
  char dir[600];
  snprintf(dir, sizeof dir, "%s/%s", root, out);
  csOptimOptions o = {0};
  o.out = dir;
  o.overwrite = 1;
  csError err;
  csStatus s = cs_optim_run(st, &o, r, &err);
  CHECK(s == CS_OK, "fit %s: %s", out, err.msg);
  return s == CS_OK;
}

/* the rig of the classic paper, integrated tightly: the truth */
static csRig truth(void) {
  csModel m;
  cs_model_default(&m);
  csRig r = m.rig;
  r.integrator = CS_RIG_CVODE;
  r.rtol = 1e-11;
  r.atol = 1e-13;
  return r;
}

/* run the truth and write columns of its outputs (names and the CS_RIG_
 * outputs) to a CSV; with `noise` > 0 Gaussian noise on the last column */
static void rig_record(const char *name, const csRigDrive *d, const char *incol, const char *cols,
                       const int *outs, int nout, double noise) {
  csRig r = truth();
  double (*o)[CS_RIG_NOUT] = malloc(sizeof *o * (size_t)d->n);
  csRigSim *s = cs_rig_sim_create();
  csError err;
  CHECK(cs_rig_run(s, &r, d, o, &err) == CS_OK, "truth of %s: %s", name, err.msg);
  char path[600];
  snprintf(path, sizeof path, "%s/%s", root, name);
  FILE *f = fopen(path, "w");
  fprintf(f, "# %s: made by test_fit\nt%s%s,%s\n", name, incol ? "," : "", incol ? incol : "", cols);
  unsigned long long rng = 5;
  for (int k = 0; k < d->n; k++) {
    fprintf(f, "%.12g", d->t[k]);
    if (incol) fprintf(f, ",%.12g", d->in[k]);
    for (int c = 0; c < nout; c++)
      fprintf(f, ",%.12g", o[k][outs[c]] + (c == nout - 1 && noise > 0 ? noise * cs_rng_gauss(&rng) : 0.0));
    fprintf(f, "\n");
  }
  fclose(f);
  cs_rig_sim_free(s);
  free(o);
}

static const char *RIG_VARS = "[variables]\nrig.sigma0 = 5e4, 1e4, 1e6, log\nrig.sigma1 = 200, 10, 3000, log\n"
                              "rig.sigma2 = 0.8, 0, 5\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.3, 0.1, 3\n"
                              "rig.vs = 2e-3, 1e-4, 1e-1, log\n";

/* 1. every rig record kind from noise-free data */
static void rig_kinds(void) {
  int n = 6001;
  double *t = malloc(sizeof(double) * n), *v = malloc(sizeof(double) * n), *x = malloc(sizeof(double) * n);
  double *u = malloc(sizeof(double) * n);
  for (int k = 0; k < n; k++) { /* 6 s: a chirp of the velocity, its displacement, a force */
    t[k] = 1e-3 * k;
    double ph = 2 * CS_PI * (0.3 * t[k] + 0.25 * t[k] * t[k]);
    v[k] = 5e-3 * sin(ph) + 1e-3;
    x[k] = k ? x[k - 1] + 0.5e-3 * (v[k] + v[k - 1]) : 0.0;
    u[k] = 1.4 * sin(2 * CS_PI * 0.5 * t[k]) + 0.4 * sin(2 * CS_PI * 1.7 * t[k]);
  }
  static const int F[] = {CS_RIG_F}, XV[] = {CS_RIG_X, CS_RIG_V}, X[] = {CS_RIG_X};
  csRigDrive dv = {.experiment = CS_RIG_IMPOSED_V, .n = n, .t = t, .in = v};
  csRigDrive df = {.experiment = CS_RIG_FORCED, .n = n, .t = t, .in = u};
  rig_record("vel.csv", &dv, "v", "F", F, 1, 0);
  rig_record("force.csv", &df, "u", "x,v", XV, 2, 0);
  int ns = 12001;
  double *ts = malloc(sizeof(double) * ns);
  for (int k = 0; k < ns; k++) ts[k] = 1e-3 * k;
  csRigDrive ds = {.experiment = CS_RIG_PULLED, .n = ns, .t = ts, .in = NULL};
  rig_record("spring.csv", &ds, NULL, "x", X, 1, 0);
  /* a displacement record: the velocity of its x by central differences is
   * what the fit imposes, so the truth is made from those velocities */
  for (int k = 0; k < n; k++) {
    int a = k ? k - 1 : k, b = k + 1 < n ? k + 1 : k;
    v[k] = (x[b] - x[a]) / (t[b] - t[a]);
  }
  rig_record("velx.csv", &dv, "v", "F", F, 1, 0);
  { /* the same rows as (t, x, F) */
    char p1[600], p2[600], line[256];
    snprintf(p1, sizeof p1, "%s/velx.csv", root);
    snprintf(p2, sizeof p2, "%s/disp.csv", root);
    FILE *in = fopen(p1, "r"), *out = fopen(p2, "w");
    int k = -2;
    while (fgets(line, sizeof line, in)) {
      if (k == -1) fprintf(out, "t,x,F\n");
      else if (k >= 0) {
        double tt, vv, FF;
        sscanf(line, "%lf,%lf,%lf", &tt, &vv, &FF);
        fprintf(out, "%.12g,%.12g,%.12g\n", tt, x[k], FF);
      } else fputs(line, out);
      k++;
    }
    fclose(in);
    fclose(out);
  }
  struct { const char *name, *data, *input, *vars; double tol; } K[] = {
      {"velocity", "vel.csv", "", NULL, 2e-3},
      {"displacement", "disp.csv", "", NULL, 2e-3},
      {"force", "force.csv", "input = force\nchannels = x, v\n",
       "[variables]\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.3, 0.1, 3\nrig.vs = 2e-3, 1e-4, 1e-1, log\n", 1e-3},
      {"spring", "spring.csv", "input = spring\nchannels = x\n",
       "[variables]\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.3, 0.1, 3\n", 1e-3},
  };
  for (size_t i = 0; i < sizeof K / sizeof *K; i++) {
    char text[2000], name[64];
    snprintf(text, sizeof text, "[study]\nname = k\nkind = fit\n[data]\ntarget = rig\nfile = %s\n%s%s"
             "[optimize]\nmaxeval = 400\nxtol_rel = 1e-10\nftol_rel = 1e-14\n", K[i].data, K[i].input,
             K[i].vars ? K[i].vars : RIG_VARS);
    snprintf(name, sizeof name, "kind_%s.ini", K[i].name);
    write_file(name, text);
    csStudy *st = load(name);
    csOptimReport r;
    snprintf(name, sizeof name, "o_%s", K[i].name);
    if (!st || !fit(st, name, &r)) continue;
    double fc = check_fitted(st, &r, "rig.fc"), fs = check_fitted(st, &r, "rig.fs"), s0 = check_fitted(st, &r, "rig.sigma0");
    NOTE("%s record: F_c %.6f, F_s %.6f, sigma0 %.6g, v_s %.6g, %d evaluations, %.2f s", K[i].name, fc, fs, s0,
         check_fitted(st, &r, "rig.vs"), r.evals, r.wall);
    CHECK(fabs(fc - 1) < K[i].tol && fabs(fs / 1.5 - 1) < K[i].tol, "%s record recovers F_c, F_s: %g %g", K[i].name, fc, fs);
    if (!K[i].vars)
      CHECK(fabs(s0 / 1e5 - 1) < 50 * K[i].tol && fabs(check_fitted(st, &r, "rig.vs") / 1e-3 - 1) < 10 * K[i].tol,
            "%s record recovers sigma0 and v_s: %g %g", K[i].name, s0, check_fitted(st, &r, "rig.vs"));
    cs_study_free(st);
  }
  free(t), free(v), free(x), free(u), free(ts);
}

/* the slew's record and the two variables fitted, common to its studies */
#define SLEW_FIT                                                                                  \
  "[data]\nfile = slew_ts.csv\nchannels = psi2, tdr2\nnoise = 1e-5, 20\n"                        \
  "[variables]\nlugre.j2.mu_k = 0.12, 0.05, 0.3\nlugre.j2.mu_s = 0.18, 0.05, 0.4\n"

/* 2. a crane record: mu_k, mu_s of the slew bearing from psi2 and tdr2 of a
 * slew made by RK4 at 1e-5 s, fitted with CVODE */
static void crane_kind(void) {
  write_file("slew_model.ini", "[sim]\nduration = 1.5\noutput_dt = 0.01\n[drive2]\nt0 = 0.2\nduration = 1\n"
                               "delta = 20 deg\n[drive3]\ndelta = 0\n[drive4]\ndelta = 0\n[drive5]\ndelta = 0\n");
  csModel m;
  cs_model_default(&m);
  char path[600];
  snprintf(path, sizeof path, "%s/slew_model.ini", root);
  csError err;
  CHECK(cs_config_load(&m, path, &err) == CS_OK && cs_model_finalize(&m, &err) == CS_OK, "slew model");
  csSim *sim = cs_sim_create(&m);
  snprintf(path, sizeof path, "%s/slew_ts.csv", root);
  csTsWriter *w = cs_ts_open(path, &err);
  cs_sim_set_sampler(sim, cs_ts_sample, w);
  CHECK(cs_sim_run(sim, &err) == CS_OK, "the truth of the slew");
  cs_ts_close(w, 1, &err);
  cs_sim_free(sim);
  write_file("fit_slew.ini", "[study]\nname = slew\nkind = fit\nmodel = slew_model.ini\n"
                             "[sim]\nintegrator = cvode\nrtol = 1e-7\natol = 1e-8\n"
                             SLEW_FIT);
  csStudy *st = load("fit_slew.ini");
  csOptimReport r;
  if (st && fit(st, "o_slew", &r)) {
    double mk = check_fitted(st, &r, "lugre.j2.mu_k"), ms = check_fitted(st, &r, "lugre.j2.mu_s");
    NOTE("crane record: mu_k %.6f (0.10), mu_s %.6f (0.15), %d evaluations, %.1f s; %s, step %.3g SE", mk, ms, r.evals,
         r.wall, r.fit.converged ? "converged" : "NOT converged", r.fit.step);
    CHECK(fabs(mk / 0.10 - 1) < 0.005 && fabs(ms / 0.15 - 1) < 0.005, "crane record recovers mu_k, mu_s: %g %g", mk, ms);
  }
  cs_study_free(st);
  /* the same at the default tolerance (sim.rtol 1e-5, not the study's):
   * the fit tightens it before the search, and everything after the search
   * (the files, the manifest) reads the tightened study, which lives until
   * the end of the run (it was freed before the manifest was written) */
  write_file("fit_slew_t.ini", "[study]\nname = slew_t\nkind = fit\nmodel = slew_model.ini\n"
                               "[sim]\nintegrator = cvode\n"
                               SLEW_FIT);
  st = load("fit_slew_t.ini");
  if (st && fit(st, "o_slew_t", &r)) {
    double mk = check_fitted(st, &r, "lugre.j2.mu_k"), ms = check_fitted(st, &r, "lugre.j2.mu_s");
    CHECK(strstr(r.tol_note, "sim.rtol 1e-05 -> ") != NULL, "the default tolerance was not tightened: '%s'", r.tol_note);
    CHECK(fabs(mk / 0.10 - 1) < 0.005 && fabs(ms / 0.15 - 1) < 0.005, "at the tightened tolerance: %g %g", mk, ms);
    char man[700];
    snprintf(man, sizeof man, "%s/o_slew_t/manifest.ini", root);
    FILE *f = fopen(man, "r");
    char line[400];
    int status = 0;
    while (f && fgets(line, sizeof line, f)) status |= strncmp(line, "state = complete", 16) == 0;
    if (f) fclose(f);
    CHECK(status, "%s does not say state = complete", man);
    NOTE("crane record at the default tolerance: %s; %d evaluations, %.1f s", r.tol_note, r.evals, r.wall);
  }
  cs_study_free(st);
  /* the same in two stages: the first 40 % of the record, then all of it */
  write_file("fit_slew_h.ini", "[study]\nname = slew_h\nkind = fit\nmodel = slew_model.ini\n"
                               "[sim]\nintegrator = cvode\nrtol = 1e-7\natol = 1e-8\n"
                               SLEW_FIT
                               "[optimize]\nhorizons = 0.4, 1\n");
  st = load("fit_slew_h.ini");
  if (st && fit(st, "o_slew_h", &r)) {
    double mk = check_fitted(st, &r, "lugre.j2.mu_k"), ms = check_fitted(st, &r, "lugre.j2.mu_s");
    NOTE("in two horizons: mu_k %.6f, mu_s %.6f, %d evaluations", mk, ms, r.evals);
    CHECK(fabs(mk / 0.10 - 1) < 0.005 && fabs(ms / 0.15 - 1) < 0.005, "horizons: mu_k, mu_s recovered: %g %g", mk, ms);
    /* the first stage is in the history as phase 6, and simulated only its part */
    char hp[700], line[2000];
    snprintf(hp, sizeof hp, "%s/o_slew_h/history.csv", root);
    FILE *h = fopen(hp, "r");
    int staged = 0, whole = 0;
    while (h && fgets(line, sizeof line, h)) {
      int start, phase;
      if (sscanf(line, "%d,%d,", &start, &phase) != 2) continue;
      staged += phase == 6;
      whole += phase == 1;
    }
    if (h) fclose(h);
    NOTE("history: %d evaluations of the first stage, %d of the whole records' search", staged, whole);
    CHECK(staged > 0 && whole > 0, "both stages in the history");
  }
  cs_study_free(st);
}

/* 3. the objective of several records is the weighted sum of theirs; a
 * validate record changes nothing */
static void several_records(void) {
  int n = 3001;
  double *t = malloc(sizeof(double) * n), *v = malloc(sizeof(double) * n);
  static const int F[] = {CS_RIG_F};
  for (int k = 0; k < n; k++) t[k] = 1e-3 * k, v[k] = 4e-3 * sin(2 * CS_PI * 1.5 * t[k]);
  csRigDrive d = {.experiment = CS_RIG_IMPOSED_V, .n = n, .t = t, .in = v};
  rig_record("a.csv", &d, "v", "F", F, 1, 0.01);
  for (int k = 0; k < n; k++) v[k] = 2e-2 * sin(2 * CS_PI * 0.4 * t[k]) - 3e-3;
  rig_record("b.csv", &d, "v", "F", F, 1, 0.02);
  rig_record("c.csv", &d, "v", "F", F, 1, 0.03);
  const char *head = "[study]\nname = m\nkind = fit\n";
  const char *vars = "[variables]\nrig.fc = 0.9, 0.1, 3\nrig.fs = 1.4, 0.1, 3\nrig.vs = 2e-3, 1e-4, 1e-1, log\n"
                     "[optimize]\nmaxeval = 300\nxtol_rel = 1e-10\n";
  char text[2000];
  snprintf(text, sizeof text, "%s[data.a]\ntarget = rig\nfile = a.csv\nnoise = 0.01\nweight = 2\n"
           "[data.b]\ntarget = rig\nfile = b.csv\nnoise = 0.02\n%s", head, vars);
  write_file("ab.ini", text);
  snprintf(text, sizeof text, "%s[data.a]\ntarget = rig\nfile = a.csv\nnoise = 0.01\n%s", head, vars);
  write_file("a.ini", text);
  snprintf(text, sizeof text, "%s[data.b]\ntarget = rig\nfile = b.csv\nnoise = 0.02\n%s", head, vars);
  write_file("b.ini", text);
  csStudy *ab = load("ab.ini"), *a = load("a.ini"), *b = load("b.ini");
  if (ab && a && b) {
    double x[CS_MAX_VARS] = {1.05, 1.45, 1.2e-3};
    double f[3];
    csStudy *sts[3] = {ab, a, b};
    for (int i = 0; i < 3; i++) {
      csFitNoise noise;
      cs_fit_noise_init(&noise, sts[i]);
      csFitWork *w = cs_fit_work_create(sts[i], &noise, NULL);
      int N = cs_fit_size(sts[i]);
      double *R = malloc(sizeof(double) * N);
      csError err;
      CHECK(cs_fit_vector(w, x, R, &err) == CS_OK, "fit vector %d: %s", i, err.msg);
      f[i] = 0;
      for (int k = 0; k < N; k++) f[i] += R[k] * R[k];
      free(R);
      cs_fit_work_free(w);
    }
    NOTE("objective of a and b: %.12g = 2 x %.12g + %.12g (%.3g apart)", f[0], f[1], f[2], f[0] - (2 * f[1] + f[2]));
    CHECK(fabs(f[0] - (2 * f[1] + f[2])) < 1e-12 * f[0], "the objective of two records is the weighted sum");
  }
  cs_study_free(ab), cs_study_free(a), cs_study_free(b);

  /* a validate record: its data do not move the fit by a bit */
  double xb[2][CS_MAX_VARS];
  for (int pass = 0; pass < 2; pass++) {
    snprintf(text, sizeof text, "%s[data.a]\ntarget = rig\nfile = a.csv\n[data.check]\ntarget = rig\nrole = validate\n"
             "file = %s\n%s", head, pass ? "c.csv" : "b.csv", vars);
    write_file("val.ini", text);
    csStudy *st = load("val.ini");
    csOptimReport r;
    if (st && fit(st, pass ? "o_val2" : "o_val1", &r)) {
      memcpy(xb[pass], r.x_best, sizeof xb[pass]);
      NOTE("with the validate record %s: F_c %.8f, its mean squared residual %.4g", pass ? "c" : "b", r.x_best[0],
           r.fit.chi2[1]);
      CHECK(r.fit.ok[1] && isfinite(r.fit.chi2[1]), "the validate record is reported");
    }
    cs_study_free(st);
  }
  CHECK(memcmp(xb[0], xb[1], sizeof xb[0]) == 0, "changing a validate record leaves the fit bit-identical");
  free(t), free(v);
}

/* 4. least squares and BOBYQA on a smooth problem (the steady curve, in
 * closed form) */
static void lsq_and_bobyqa(void) {
  char path[600];
  snprintf(path, sizeof path, "%s/steady.csv", root);
  FILE *f = fopen(path, "w");
  fprintf(f, "v,F\n");
  csRig r = truth();
  unsigned long long rng = 9;
  for (int i = -30; i <= 30; i++) {
    if (!i) continue;
    double v = (i > 0 ? 1 : -1) * 1e-5 * pow(10, abs(i) / 8.0);
    fprintf(f, "%.12g,%.12g\n", v, cs_lugre_steady(&r.lugre, v) + 0.005 * cs_rng_gauss(&rng));
  }
  fclose(f);
  double xs[2][CS_MAX_VARS], se[CS_MAX_VARS] = {0};
  const char *alg[2] = {"lsq", "LN_BOBYQA"};
  for (int k = 0; k < 2; k++) {
    char text[1000], name[64];
    snprintf(text, sizeof text, "[study]\nname = s\nkind = fit\n[data]\ntarget = rig\nfile = steady.csv\nnoise = 0.005\n"
             "[variables]\nrig.sigma2 = 1.0, 0, 5\nrig.fc = 0.7, 0.1, 3\nrig.fs = 1.1, 0.1, 3\n"
             "rig.vs = 4e-3, 1e-4, 1e-1, log\n[optimize]\nalgorithm = %s\nmaxeval = 2000\nxtol_rel = 1e-12\n"
             "ftol_rel = 1e-15\n", alg[k]);
    snprintf(name, sizeof name, "steady_%d.ini", k);
    write_file(name, text);
    csStudy *st = load(name);
    csOptimReport rep;
    snprintf(name, sizeof name, "o_steady_%d", k);
    if (st && fit(st, name, &rep)) {
      memcpy(xs[k], rep.x_best, sizeof xs[k]);
      if (k == 0) memcpy(se, rep.fit.std, sizeof se);
      NOTE("%s: sigma2 %.8f, F_c %.8f, F_s %.8f, v_s %.8g in %d evaluations", alg[k], xs[k][0], xs[k][1], xs[k][2],
           xs[k][3], rep.evals);
    }
    cs_study_free(st);
  }
  double worst = 0;
  for (int j = 0; j < 4; j++) worst = fmax(worst, fabs(xs[0][j] - xs[1][j]) / se[j]);
  CHECK(worst < 0.01, "least squares and BOBYQA reach the same optimum (%.3g standard errors apart)", worst);
}

/* least squares started at their own optimum stop after one Jacobian
 * (n + 1 evaluations: the Gauss-Newton step left is below 0.05 standard
 * errors), say converged, and stay there (GSL's tests alone take more) */
static void stop_at_optimum(void) {
  const char *base = "[study]\nname = s\nkind = fit\n[data]\ntarget = rig\nfile = steady.csv\nnoise = 0.005\n";
  char text[1200];
  snprintf(text, sizeof text, "%s[variables]\nrig.sigma2 = 1.0, 0, 5\nrig.fc = 0.7, 0.1, 3\nrig.fs = 1.1, 0.1, 3\n"
           "rig.vs = 4e-3, 1e-4, 1e-1, log\n[optimize]\ninit = given\n", base);
  write_file("stop_a.ini", text);
  csStudy *st = load("stop_a.ini");
  csOptimReport a, b;
  if (!st || !fit(st, "o_stop_a", &a)) {
    cs_study_free(st);
    return;
  }
  CHECK(a.search_evals > 5, "the search from the given start took %d evaluations", a.search_evals);
  snprintf(text, sizeof text, "%s[variables]\nrig.sigma2 = %.17g, 0, 5\nrig.fc = %.17g, 0.1, 3\nrig.fs = %.17g, 0.1, 3\n"
           "rig.vs = %.17g, 1e-4, 1e-1, log\n[optimize]\ninit = given\n", base, a.x_best[0], a.x_best[1],
           a.x_best[2], a.x_best[3]);
  write_file("stop_b.ini", text);
  csStudy *st2 = load("stop_b.ini");
  if (st2 && fit(st2, "o_stop_b", &b)) {
    double worst = 0;
    for (int j = 0; j < 4; j++) worst = fmax(worst, fabs(b.x_best[j] - a.x_best[j]) / a.fit.std[j]);
    CHECK(b.search_evals == 5, "from its optimum the search took %d evaluations, not 5 (one Jacobian)",
          b.search_evals);
    CHECK(b.fit.verdict == CS_FIT_CONVERGED && worst < 0.05, "from its optimum: verdict %d, %.3g standard errors away",
          (int)b.fit.verdict, worst);
    NOTE("least squares from the given start: %d evaluations in the search; from its optimum: %d, %.2g SE away",
         a.search_evals, b.search_evals, worst);
  }
  cs_study_free(st2);
  cs_study_free(st);
}

/* 5. the spring-pulled mass: CVODE reproduces the classic experiment's
 * stick-slip period (RK4 at 1e-5 s), and the rig's CVODE against RK4 */
static int on_sample(void *user, const csRigSample *s) {
  double *prev = user; /* prev[0]: v of the last sample; prev[1..]: slip times */
  if (s->v > 0.1 && prev[0] <= 0.1 && prev[1] < 60) prev[2 + (int)prev[1]++] = s->t;
  prev[0] = s->v;
  return 0;
}

static double period(const double *slips, int n) { return n >= 3 ? (slips[n - 1] - slips[1]) / (n - 2) : NAN; }

static void spring_period(void) {
  csModel m;
  cs_model_default(&m);
  double rk[64] = {0};
  double stick;
  int nslip;
  csError err;
  CHECK(cs_rig_stickslip(&m.rig, 30.0, on_sample, rk, 1, &stick, &nslip, &err) == CS_OK, "the classic experiment");
  int n = 30001;
  double *t = malloc(sizeof(double) * n), (*o)[CS_RIG_NOUT] = malloc(sizeof *o * n);
  for (int k = 0; k < n; k++) t[k] = 1e-3 * k;
  csRigDrive d = {.experiment = CS_RIG_PULLED, .n = n, .t = t, .in = NULL};
  csRigSim *s = cs_rig_sim_create();
  m.rig.integrator = CS_RIG_CVODE;
  CHECK(cs_rig_run(s, &m.rig, &d, o, &err) == CS_OK, "the pull with CVODE: %s", err.msg);
  double cv[64] = {0};
  for (int k = 0; k < n; k++) {
    csRigSample smp = {t[k], o[k][CS_RIG_U], o[k][CS_RIG_X], o[k][CS_RIG_V], o[k][CS_RIG_F], 0};
    on_sample(cv, &smp);
  }
  double p1 = period(rk + 2, (int)rk[1]), p2 = period(cv + 2, (int)cv[1]);
  NOTE("stick-slip period: RK4 %.5f s (%d slips), CVODE %.5f s (%d slips)", p1, (int)rk[1], p2, (int)cv[1]);
  CHECK((int)rk[1] == (int)cv[1] && fabs(p2 / p1 - 1) < 2e-3, "the same stick-slip period");
  /* a run ends at its last output (a horizon stage asks for the first part
   * of a record): the first third alone gives the same outputs, and a
   * forced run whose input is NaN after its last output still runs */
  {
    int n3 = n / 3;
    double (*o3)[CS_RIG_NOUT] = malloc(sizeof *o3 * (n3 + 10)), *u = malloc(sizeof(double) * n);
    csRigDrive d3 = {.experiment = CS_RIG_PULLED, .n = n, .t = t, .nout = n3, .tout = t};
    CHECK(cs_rig_run(s, &m.rig, &d3, o3, &err) == CS_OK, "the pull's first third: %s", err.msg);
    double worst = 0;
    for (int k = 0; k < n3; k++) worst = fmax(worst, fabs(o3[k][CS_RIG_X] - o[k][CS_RIG_X]));
    CHECK(worst <= 1e-12, "the first third as in the whole run (x differs by %.3g m)", worst);
    for (int k = 0; k < n; k++) u[k] = k < n3 ? 0.5 * sin(1e-3 * k) : NAN;
    csRigDrive df = {.experiment = CS_RIG_FORCED, .n = n, .t = t, .in = u, .nout = n3 - 1, .tout = t};
    CHECK(cs_rig_run(s, &m.rig, &df, o3, &err) == CS_OK, "a forced run ends at its last output: %s", err.msg);
    df.nout = n3 + 10;
    CHECK(cs_rig_run(s, &m.rig, &df, o3, &err) != CS_OK, "... and one past the NaN input fails");
    free(o3), free(u);
  }
  /* CVODE at the default rig.rtol against RK4 at 1e-6 s on an imposed chirp */
  for (int k = 0; k < 10001; k++) t[k] = 1e-3 * k;
  double *v = malloc(sizeof(double) * 10001), (*ref)[CS_RIG_NOUT] = malloc(sizeof *ref * 10001);
  for (int k = 0; k < 10001; k++) v[k] = 5e-3 * sin(2 * CS_PI * (0.2 * t[k] + 0.12 * t[k] * t[k]));
  csRigDrive dv = {.experiment = CS_RIG_IMPOSED_V, .n = 10001, .t = t, .in = v};
  csRig rr = m.rig;
  rr.integrator = CS_RIG_RK4;
  rr.dt = 1e-6;
  CHECK(cs_rig_run(s, &rr, &dv, ref, &err) == CS_OK, "RK4 reference");
  CHECK(cs_rig_run(s, &m.rig, &dv, o, &err) == CS_OK, "CVODE");
  double e = 0;
  for (int k = 0; k < 10001; k++) e = fmax(e, fabs(o[k][CS_RIG_F] - ref[k][CS_RIG_F]));
  NOTE("rig CVODE at rig.rtol = %g against RK4 at 1e-6 s: largest |F difference| %.3g N over 10 s", m.rig.rtol, e);
  CHECK(e < 1e-5, "CVODE within 1e-5 N of RK4 (%.3g)", e);
  cs_rig_sim_free(s);
  free(t), free(o), free(v), free(ref);
}

/* 5b. the explicit pair (rig.integrator = rk8pd, the default): on the
 * classic pull it meets its tolerance against a run 1000 times tighter,
 * as CVODE does, and is its own run (not CVODE's); where a run turns stiff
 * (an imposed chirp sliding at 1 m/s on sigma0 = 1e7 N/m and F_c = 0.2 N:
 * z's rate sigma0 |v| / g near 5e7 1/s, an explicit step of 0.1 us) it
 * hands the run to CVODE, whose outputs it gives bit for bit */
static void rk8pd_pair(void) {
  csModel m;
  cs_model_default(&m);
  CHECK(m.rig.integrator == CS_RIG_RK8PD, "rk8pd is the rig's default");
  int n = 30001;
  double *t = malloc(sizeof(double) * n);
  double (*o8)[CS_RIG_NOUT] = malloc(sizeof *o8 * n), (*oc)[CS_RIG_NOUT] = malloc(sizeof *oc * n),
         (*ref)[CS_RIG_NOUT] = malloc(sizeof *ref * n);
  for (int k = 0; k < n; k++) t[k] = 1e-3 * k;
  csRigDrive d = {.experiment = CS_RIG_PULLED, .n = n, .t = t};
  csRigSim *s = cs_rig_sim_create();
  csError err;
  csRig r8 = m.rig, rc = m.rig, rf = m.rig;
  rc.integrator = CS_RIG_CVODE;
  rf.integrator = CS_RIG_CVODE, rf.rtol = rf.atol = 1e-13;
  CHECK(cs_rig_run(s, &r8, &d, o8, &err) == CS_OK, "the pull on rk8pd: %s", err.msg);
  CHECK(cs_rig_run(s, &rc, &d, oc, &err) == CS_OK, "the pull on CVODE: %s", err.msg);
  CHECK(cs_rig_run(s, &rf, &d, ref, &err) == CS_OK, "the pull on CVODE at 1e-13: %s", err.msg);
  double e8 = 0, ec = 0, d8c = 0;
  for (int k = 0; k < n; k++) {
    e8 = fmax(e8, fabs(o8[k][CS_RIG_X] - ref[k][CS_RIG_X]));
    ec = fmax(ec, fabs(oc[k][CS_RIG_X] - ref[k][CS_RIG_X]));
    d8c = fmax(d8c, fabs(o8[k][CS_RIG_X] - oc[k][CS_RIG_X]));
  }
  NOTE("30 s pull at rig.rtol %g: largest |x - x(CVODE 1e-13)| rk8pd %.3g m, CVODE %.3g m", m.rig.rtol, e8, ec);
  CHECK(e8 < 1e-7 && e8 <= 10 * ec, "rk8pd within 1e-7 m of the tight run, and no worse than 10 times CVODE (%.3g, %.3g)",
        e8, ec);
  CHECK(d8c > 0, "rk8pd's outputs are its own, not CVODE's");
  /* stiff: a 1 s chirp at 1 m/s imposed */
  int nc = 1001;
  double *v = malloc(sizeof(double) * nc);
  for (int k = 0; k < nc; k++) v[k] = sin(2 * CS_PI * (2 * t[k] + 3 * t[k] * t[k]));
  csRigDrive dv = {.experiment = CS_RIG_IMPOSED_V, .n = nc, .t = t, .in = v};
  r8.lugre.sigma0 = rc.lugre.sigma0 = 1e7;
  r8.lugre.mu_k = rc.lugre.mu_k = 0.2, r8.lugre.mu_s = rc.lugre.mu_s = 0.3;
  CHECK(cs_rig_run(s, &r8, &dv, o8, &err) == CS_OK, "the stiff chirp on rk8pd: %s", err.msg);
  CHECK(cs_rig_run(s, &rc, &dv, oc, &err) == CS_OK, "the stiff chirp on CVODE: %s", err.msg);
  int same = 1;
  for (int k = 0; k < nc; k++)
    for (int c = 0; c < CS_RIG_NOUT; c++) same &= o8[k][c] == oc[k][c];
  CHECK(same, "a stiff run handed to CVODE gives CVODE's outputs bit for bit");
  /* the same chirp slow (0.01 m/s) on the classic rig is not stiff: its own */
  for (int k = 0; k < nc; k++) v[k] *= 0.01;
  r8 = rc = m.rig;
  rc.integrator = CS_RIG_CVODE;
  CHECK(cs_rig_run(s, &r8, &dv, o8, &err) == CS_OK && cs_rig_run(s, &rc, &dv, oc, &err) == CS_OK, "the slow chirp");
  double dF = 0, Fmax = 0;
  for (int k = 0; k < nc; k++) dF = fmax(dF, fabs(o8[k][CS_RIG_F] - oc[k][CS_RIG_F])), Fmax = fmax(Fmax, fabs(oc[k][CS_RIG_F]));
  NOTE("slow chirp: rk8pd and CVODE differ by %.3g N at most (F up to %.3g N)", dF, Fmax);
  CHECK(dF > 0 && dF < 1e-6 * Fmax, "the slow chirp on rk8pd is its own run and agrees with CVODE to 1e-6 of F (%.3g)",
        dF);
  cs_rig_sim_free(s);
  free(t), free(o8), free(oc), free(ref), free(v);
}

/* 6. the force measured behind a mass: a velocity (or displacement)
 * record that sets rig.mass = m is simulated as the friction plus m a, a
 * the rate of the C1 cubic through the imposed velocities: at a sample the
 * central difference of the velocities.  For v = A sin(w t) at spacing h
 * that is A w cos(w t) sin(w h) / (w h), within A w (w h)^2 / 6 of the
 * exact acceleration; a displacement's velocities are themselves central
 * differences, so its a is the second difference of x over 2h, within
 * A w (w h)^2 / 3.  Rounding (F about 1.5 N, differences of 1e-16 of it)
 * is far below both.  A fit of a record made with a mass, saying so,
 * recovers the friction; the same record fitted as friction alone does not */
static void inertia(void) {
  const int n = 3001;
  const double h = 1e-3, A = 0.02, w = 2 * CS_PI * 2, m = 2.5;
  char path[600];
  for (int disp = 0; disp < 2; disp++) {
    snprintf(path, sizeof path, "%s/inertia_%d.csv", root, disp);
    FILE *f = fopen(path, "w");
    fprintf(f, "t,%s,F\n", disp ? "x" : "v");
    for (int k = 0; k < n; k++) {
      double t = h * k;
      fprintf(f, "%.17g,%.17g,0\n", t, disp ? -A / w * cos(w * t) : A * sin(w * t));
    }
    fclose(f);
    csStudy *st[2];
    for (int with = 0; with < 2; with++) {
      char text[600], name[64];
      snprintf(text, sizeof text, "[study]\nname = i\nkind = fit\n[data]\ntarget = rig\nfile = inertia_%d.csv\nnoise = 0.01\n"
               "%s[variables]\nrig.fc = 1, 0.1, 3\n", disp, with ? "rig.mass = 2.5\n" : "");
      snprintf(name, sizeof name, "inertia_%d_%d.ini", disp, with);
      write_file(name, text);
      st[with] = load(name);
    }
    if (!st[0] || !st[1]) continue;
    CHECK(!st[0]->record[0].inertia && st[1]->record[0].inertia, "rig.mass in the record's section turns the inertia on");
    double x[CS_MAX_VARS] = {1.0}, *sim[2];
    for (int with = 0; with < 2; with++) {
      csFitNoise noise;
      cs_fit_noise_init(&noise, st[with]);
      csFitWork *wk = cs_fit_work_create(st[with], &noise, NULL);
      double *rho = malloc(sizeof(double) * n);
      sim[with] = malloc(sizeof(double) * n);
      csError err;
      CHECK(cs_fit_record(wk, 0, x, rho, sim[with], &err) == CS_OK, "inertia record: %s", err.msg);
      free(rho);
      cs_fit_work_free(wk);
    }
    double worst = 0, big = 0, tol = A * w * pow(w * h, 2) / (disp ? 3.0 : 6.0);
    for (int k = 2; k < n - 2; k++) { /* inside: the ends' differences are one-sided */
      double a = A * w * cos(w * h * k);
      worst = fmax(worst, fabs((sim[1][k] - sim[0][k]) / m - a));
      big = fmax(big, fabs(sim[1][k] - sim[0][k]));
    }
    NOTE("%s record with rig.mass = %g kg: (F - friction) / m within %.3g m/s^2 of the acceleration (bound %.3g); "
         "m a up to %.3g N", disp ? "displacement" : "velocity", m, worst, tol, big);
    CHECK(worst <= 1.01 * tol + 1e-12 && big > 0.5, "the force is friction + m a (%s)", disp ? "displacement" : "velocity");
    free(sim[0]), free(sim[1]);
    cs_study_free(st[0]), cs_study_free(st[1]);
  }
  /* a record made behind a mass of 2.5 kg, a chirp of the velocity */
  double *t = malloc(sizeof(double) * n), *v = malloc(sizeof(double) * n), (*o)[CS_RIG_NOUT] = malloc(sizeof *o * n);
  for (int k = 0; k < n; k++) t[k] = h * k, v[k] = 8e-3 * sin(2 * CS_PI * (0.5 * t[k] + 0.4 * t[k] * t[k]));
  csRig r = truth();
  r.mass = m;
  csRigDrive d = {.experiment = CS_RIG_IMPOSED_V, .n = n, .t = t, .in = v, .inertia = 1};
  csRigSim *sim = cs_rig_sim_create();
  csError err;
  CHECK(cs_rig_run(sim, &r, &d, o, &err) == CS_OK, "the truth behind a mass: %s", err.msg);
  cs_rig_sim_free(sim);
  snprintf(path, sizeof path, "%s/massrec.csv", root);
  FILE *f = fopen(path, "w");
  fprintf(f, "t,v,F\n");
  for (int k = 0; k < n; k++) fprintf(f, "%.17g,%.17g,%.17g\n", t[k], v[k], o[k][CS_RIG_F]);
  fclose(f);
  double fc[2], fs[2];
  for (int with = 0; with < 2; with++) {
    char text[600], name[64];
    snprintf(text, sizeof text, "[study]\nname = mr\nkind = fit\n[data]\ntarget = rig\nfile = massrec.csv\nnoise = 0.01\n%s"
             "[variables]\nrig.sigma2 = 1, 0, 5\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.2, 0.1, 3\n[optimize]\nxtol_rel = 1e-10\n",
             with ? "rig.mass = 2.5\n" : "");
    snprintf(name, sizeof name, "massrec_%d.ini", with);
    write_file(name, text);
    csStudy *st = load(name);
    csOptimReport rep;
    snprintf(name, sizeof name, "o_massrec_%d", with);
    fc[with] = fs[with] = NAN;
    if (st && fit(st, name, &rep)) fc[with] = check_fitted(st, &rep, "rig.fc"), fs[with] = check_fitted(st, &rep, "rig.fs");
    cs_study_free(st);
  }
  NOTE("a record made behind 2.5 kg: F_c %.6f, F_s %.6f with rig.mass = 2.5 in the record; %.4f, %.4f as friction alone",
       fc[1], fs[1], fc[0], fs[0]);
  CHECK(fabs(fc[1] - 1) < 1e-4 && fabs(fs[1] - 1.5) < 1e-4, "with rig.mass the fit recovers F_c, F_s");
  CHECK(!(fabs(fc[0] - 1) < 1e-2 && fabs(fs[0] - 1.5) < 1e-2), "as friction alone it does not");
  free(t), free(v), free(o);
}

/* 7. the table of record kinds: every rig.* parameter is used by some rig
 * kind and by no crane record, every other parameter by the crane alone,
 * and each kind's name reads back */
static void kinds_table(void) {
  int bad = 0;
  for (int i = 0; i < cs_param_count(); i++) {
    const char *name = cs_param_at(i)->name;
    int rig = strncmp(name, "rig.", 4) == 0, used = 0;
    for (int k = CS_REC_RIG_STEADY; k < CS_REC_NKINDS; k++) used += cs_record_kind_uses(k, name);
    if (rig ? !used || cs_record_kind_uses(CS_REC_CRANE, name) : used || !cs_record_kind_uses(CS_REC_CRANE, name)) {
      CHECK(0, "parameter %s: used by %d rig kinds, crane %d", name, used, cs_record_kind_uses(CS_REC_CRANE, name));
      bad++;
    }
  }
  CHECK(!bad, "every parameter is used by the record kinds it belongs to");
  CHECK(cs_record_kind_uses(CS_REC_RIG_VELOCITY, "rig.mass") && !cs_record_kind_uses(CS_REC_RIG_STEADY, "rig.mass") &&
            !cs_record_kind_uses(CS_REC_RIG_FORCE, "rig.spring") && cs_record_kind_uses(CS_REC_RIG_SPRING, "rig.pull_speed"),
        "the rows of the kinds");
  for (int k = 0; k < CS_REC_NKINDS; k++)
    CHECK(strcmp(cs_record_kind(k)->name, cs_record_kind_name(k)) == 0, "kind %d is named", k);
  CHECK(cs_record_kind(CS_REC_NKINDS) == NULL && strcmp(cs_record_kind_name(-1), "?") == 0, "no kind beyond the table");
}

/* the spring pull of 7 and 8 from the classic generic start */
#define GENERIC_VARS                                                                             \
  "[variables]\nrig.sigma0 = 1e5, 1e3, 1e7, log\nrig.sigma1 = 316, 1, 1e4, log\nrig.sigma2 = 0.4, 0, 10\n" \
  "rig.fc = 1, 0.01, 20\nrig.fs = 1.5, 0.01, 20\nrig.vs = 1e-3, 1e-5, 1, log\n"
static const char PULL_STUDY[] =
    "[study]\nname = pull\nkind = fit\n[data]\ntarget = rig\ninput = spring\nfile = pull.csv\n"
    "channels = x\nrig.mass = 0.8\nrig.spring = 40\nrig.pull_speed = 0.03\n" GENERIC_VARS;

/* a spring pull of rig r sampled every ms for n samples, x with Gaussian
 * noise of 1e-7 m (seeded), into root/name */
static void pull_record(const char *name, const csRig *r, int n, unsigned long long seed) {
  double *t = malloc(sizeof(double) * n), (*o)[CS_RIG_NOUT] = malloc(sizeof *o * n);
  for (int k = 0; k < n; k++) t[k] = 1e-3 * k;
  csRigDrive d = {.experiment = CS_RIG_PULLED, .n = n, .t = t};
  csRigSim *s = cs_rig_sim_create();
  csError err;
  CHECK(cs_rig_run(s, r, &d, o, &err) == CS_OK, "the truth of %s: %s", name, err.msg);
  char path[600];
  snprintf(path, sizeof path, "%s/%s", root, name);
  FILE *f = fopen(path, "w");
  fprintf(f, "t,x\n");
  for (int k = 0; k < n; k++) fprintf(f, "%.12g,%.12g\n", t[k], o[k][CS_RIG_X] + 1e-7 * cs_rng_gauss(&seed));
  fclose(f);
  cs_rig_sim_free(s);
  free(t), free(o);
}

/* 7. a spring pull's start from its data: where the slips cross the
 * Stribeck region fast the curve's v_s is poor, and along the valley of
 * (F_s, v_s) that keeps every breakaway and re-stick the output error has
 * minima far narrower than that error; the law along the measured motion
 * (when its cycles, shot, follow the data better) or else the profile over
 * v_s (F_c and F_s from the features at each point) brings v_s closer to
 * the truth than the curve's, and the start says which */
static void spring_start(void) {
  csRig r = truth();
  r.lugre.sigma0 = 1.2e5, r.lugre.sigma1 = 250, r.lugre.sigma2 = 0.5;
  r.lugre.mu_k = 1.1, r.lugre.mu_s = 2.0, r.lugre.v_s = 8e-4;
  r.mass = 0.8, r.spring = 40, r.pull_speed = 0.03;
  pull_record("pull.csv", &r, 20001, 11);
  csError err;
  write_file("pull.ini", PULL_STUDY);
  csStudy *st = load("pull.ini");
  double x[CS_MAX_VARS], xc[CS_MAX_VARS];
  char note[4000];
  CHECK(st && cs_fit_data_start(st, x, xc, 2, note, sizeof note, NULL, &err) == CS_OK, "the spring pull's start: %s", err.msg);
  if (st) {
    double e_curve = fabs(log(xc[5] / r.lugre.v_s)), e_start = fabs(log(x[5] / r.lugre.v_s));
    NOTE("spring pull's v_s: truth %g, the curve's %g, the start's %g; F_s %g (truth %g)", r.lugre.v_s, xc[5], x[5],
         x[4], r.lugre.mu_s);
    CHECK(strstr(note, "a profile of") != NULL || strstr(note, "the law along the measured motion") != NULL,
          "the start profiles v_s, or takes it from the law along the measured motion: %s", note);
    /* measured: the curve's v_s 5.5e-4, the start's 1.18e-3 without the
     * profile (further than the curve's), 1.0e-3 with it, 7.07e-4 from the
     * law along the measured motion (its cycles shot: 1.51 noise) */
    CHECK(e_start < 0.75 * e_curve, "v_s nearer the truth than the curve's (%g, %g, truth %g)", x[5], xc[5],
          r.lugre.v_s);
    CHECK(fabs(x[4] / r.lugre.mu_s - 1) < 0.025 && fabs(x[3] / r.lugre.mu_k - 1) < 0.01, "F_s %g, F_c %g", x[4], x[3]);
    /* the cycles shot from their measured starts, then with the start
     * states fitted too: free, they follow the data closer (a measured
     * start state is a smoothed estimate a few noise units off) */
    const char *a = strstr(note, "cycles shot from their measured starts (RMS "),
               *b = strstr(note, "then with their start states fitted too (RMS ");
    double rms_measured = a ? atof(a + strlen("cycles shot from their measured starts (RMS ")) : NAN,
           rms_free = b ? atof(b + strlen("then with their start states fitted too (RMS ")) : NAN;
    NOTE("spring pull's cycles: RMS %g noise from the measured starts, %g with the start states free", rms_measured,
         rms_free);
    /* (the states are freed only when the measured starts leave more than
     * 1.5 noise: init.c's INV_FREE_ABOVE) */
    CHECK(b ? rms_free < rms_measured : rms_measured <= 1.5,
          "the cycles with their start states free follow the data closer: %s", note);
    cs_study_free(st);
  }
}

/* a 10 s spring pull of rig r (seed) written as NAME.csv and its study
 * NAME.ini from the generic start; the data start into x (before the
 * refinements into xc), its note and the ringing flag; the study, or NULL
 * (said) */
static csStudy *pull_start(const char *name, const csRig *r, unsigned long long seed, double *x, double *xc,
                           char *note, size_t nnote, int *ringing) {
  char csv[64], ini[64], text[1200];
  snprintf(csv, sizeof csv, "%s.csv", name), snprintf(ini, sizeof ini, "%s.ini", name);
  pull_record(csv, r, 10001, seed);
  snprintf(text, sizeof text,
           "[study]\nname = %s\nkind = fit\n[data]\ntarget = rig\ninput = spring\nfile = %s\n"
           "channels = x\nrig.mass = %.12g\nrig.spring = %.12g\nrig.pull_speed = %.12g\n" GENERIC_VARS,
           name, csv, r->mass, r->spring, r->pull_speed);
  write_file(ini, text);
  csStudy *st = load(ini);
  csError err;
  *ringing = -1;
  int ok = st && cs_fit_data_start(st, x, xc, 2, note, nnote, ringing, &err) == CS_OK;
  CHECK(ok, "the start of %s: %s", name, st ? err.msg : "no study");
  if (!ok && st) cs_study_free(st), st = NULL;
  return st;
}

/* 7b. a lightly damped spring pull (damping ratio 0.013 on the bristles):
 * after each re-stick the mass rings on them for tens of periods, and the
 * whole record's objective has minima in sigma0 a few per cent apart; the
 * start takes sigma0 and sigma1 from that ringing in windows that grow
 * (measured on the independent rig's truths 3 and 5 of set (b): sigma0
 * within 0.6 %, sigma1 within 2.5 %; before, sigma1 came out 208 and 75
 * against 11.2, and both fits ended at local minima).  Here the
 * presliding stiffness comes out 4.9e4, half the truth: the first
 * window's sigma0 factors found it (sigma0 1.0013e5, sigma1 9.964), and
 * since the ringing's period gives sigma0 (9.986e4, 2.03 times the
 * presliding one, so it replaces it) the windows give 9.997e4 and 10.04;
 * the build before the ringing had sigma0 4.8e4, sigma1 200 */
static void ringing_start(void) {
  csRig r = truth();
  r.lugre.sigma0 = 1e5, r.lugre.sigma1 = 10, r.lugre.sigma2 = 0.3;
  r.lugre.mu_k = 0.5, r.lugre.mu_s = 0.8, r.lugre.v_s = 2e-3;
  r.mass = 1.5, r.spring = 10, r.pull_speed = 0.04;
  double x[CS_MAX_VARS];
  char note[4000];
  int ringing;
  csStudy *st = pull_start("ring", &r, 5, x, NULL, note, sizeof note, &ringing);
  if (st) {
    NOTE("ringing pull's start: sigma0 %.5g (truth 1e5), sigma1 %.4g (truth 10), F_s %.5g (truth 0.8)", x[0], x[1], x[4]);
    CHECK(ringing == 1 && strstr(note, "the ringing after") != NULL, "the start takes the ringing: %s", note);
    CHECK(fabs(x[0] / 1e5 - 1) < 0.02 && fabs(x[1] / 10 - 1) < 0.1, "sigma0 %g, sigma1 %g from the ringing", x[0], x[1]);
    CHECK(fabs(x[4] / 0.8 - 1) < 0.01 && fabs(x[3] / 0.5 - 1) < 0.01, "F_s %g, F_c %g", x[4], x[3]);
    cs_study_free(st);
  }
}

/* 7c. a pull whose presliding stiffness is far off (3 times low on the
 * suite's truth 10, whose parameters these are): sigma0 then comes from
 * the ringing's period after the re-sticks (pooled autocorrelation of the
 * motion, the bilinear oscillator's period solved for sigma0), and the
 * ringing's windows from there; before, the start kept the presliding
 * 2.2e5 and the ringing was not taken */
static void ringing_period(void) {
  csRig r = truth();
  r.lugre.sigma0 = 6.82e5, r.lugre.sigma1 = 15.7, r.lugre.sigma2 = 0.64;
  r.lugre.mu_k = 2.5, r.lugre.mu_s = 3.75, r.lugre.v_s = 1.47e-3;
  r.mass = 4.47, r.spring = 45, r.pull_speed = 0.0696;
  double x[CS_MAX_VARS], xc[CS_MAX_VARS];
  char note[4000];
  int ringing;
  csStudy *st = pull_start("ringp", &r, 7, x, xc, note, sizeof note, &ringing);
  if (st) {
    NOTE("far-off pull's start: sigma0 %.5g from the period, %.5g from the ringing (truth 6.82e5), sigma1 %.4g "
         "(truth 15.7)", xc[0], x[0], x[1]);
    CHECK(strstr(note, "from the ringing's period") != NULL && fabs(xc[0] / 6.82e5 - 1) < 0.15,
          "sigma0 %g from the ringing's period: %s", xc[0], note);
    /* sigma1 loosely: at a damping ratio of 0.005 the windows span a few
     * of the 30 periods the ringing takes to decay (measured 21.1) */
    CHECK(ringing == 1 && fabs(x[0] / 6.82e5 - 1) < 0.02 && fabs(log(x[1] / 15.7)) < log(1.5),
          "the ringing taken from there: sigma0 %g, sigma1 %g", x[0], x[1]);
    cs_study_free(st);
  }
}

/* 7d. a heavily damped pull (damping ratio 0.56; the suite's truth 4,
 * whose parameters these are): the law along the measured motion follows
 * the data better by its cycles than the curve's estimate, whose v_s sits
 * at its bound, but its own sigma2 comes out near 0, and the profile
 * over v_s from there ends far from the truth; so the curve's estimate
 * is profiled and shot too, and the one whose cycles end nearer the data
 * kept (before: v_s 1.6e-4 and F_s +27 % on the suite's 40 s pull) */
static void damped_start(void) {
  csRig r = truth();
  r.lugre.sigma0 = 1.0297e5, r.lugre.sigma1 = 316.4, r.lugre.sigma2 = 0.4576;
  r.lugre.mu_k = 0.9715, r.lugre.mu_s = 1.8487, r.lugre.v_s = 7.43e-4;
  r.mass = 0.7729, r.spring = 39.43, r.pull_speed = 0.03014;
  double x[CS_MAX_VARS], xc[CS_MAX_VARS];
  char note[4000];
  int ringing;
  csStudy *st = pull_start("damped", &r, 9, x, xc, note, sizeof note, &ringing);
  if (st) {
    NOTE("damped pull's start: v_s %.4g (the curve's %.4g, truth 7.43e-4), F_s %.5g (truth 1.8487), sigma2 %.4g "
         "(truth 0.4576)", x[5], xc[5], x[4], x[2]);
    /* measured: from the curve's, the cycles end 2.63 noise from the
     * data, from the law's 7.44; v_s 1.075e-3, F_s -2.6 %, F_c -0.01 % */
    const char *k = strstr(note, "but not kept: from the curve's estimate the cycles end ");
    double rc = k ? atof(k + strlen("but not kept: from the curve's estimate the cycles end ")) : NAN;
    const char *l = k ? strstr(k, "from the law's ") : NULL;
    double rl = l ? atof(l + strlen("from the law's ")) : NAN;
    CHECK(k && l && rc < rl, "the curve's estimate profiled and shot too, and kept where its cycles end nearer the "
          "data: %s", note);
    CHECK(fabs(log(x[5] / 7.43e-4)) < log(2.0) && fabs(x[4] / 1.8487 - 1) < 0.03 && fabs(x[3] / 0.9715 - 1) < 0.01,
          "v_s %g, F_s %g, F_c %g near the truth: %s", x[5], x[4], x[3], note);
    /* no ringing here, but the cycles were shot with sigma1 free: sigma1
     * is the data's, and the fit's grid over sigma1 (whose objective is
     * the whole rugged record) is not to replace it */
    CHECK(ringing == 1 && strstr(note, "the ringing after") == NULL && strstr(note, "cycles shot") != NULL,
          "sigma1 from the cycles shot with it free (flagged %d): %s", ringing, note);
    cs_study_free(st);
  }
}

/* 8. the same pull fitted from the classic generic start: x at 1e-7 m
 * determines F_c and F_s to about 1e-7 of their values, so the fit must
 * choose a tolerance finer than the rig's default (the noise over the
 * range asks for it), take difference steps of standard errors rather
 * than of 1e-4 of the range, not stop at GSL's tests (relative to the
 * values) with many standard errors left, and follow the valley of the
 * slips' timing where it bends (curved steps) to converge */
static void spring_fit(void) {
  char text[2000];
  snprintf(text, sizeof text, "%s[optimize]\nstarts = 1\nhorizons = 1\nmaxeval = 280\n", PULL_STUDY);
  write_file("pull1.ini", text);
  csStudy *st = load("pull1.ini");
  csOptimReport r;
  if (!st || !fit(st, "o_pull", &r)) {
    cs_study_free(st);
    return;
  }
  CHECK(strstr(r.tol_note, "rig.rtol 1e-10 -> 1e-12") != NULL, "the pull's tolerance from its noise: %s", r.tol_note);
  double fc = r.x_best[3], fs = r.x_best[4], fs0 = r.x_start[4];
  /* measured (40 steps, one stage): F_s from +0.76 % at the data's start
   * to +0.64 %; GSL's tests (relative to the values) had stopped the
   * search after one step, 81 standard errors short, F_s unmoved; with
   * 150 steps and the horizon stage it reaches +0.11 % (not converged).
   * Then the search crawled along the valley of the slips' timing: F_s
   * +0.64 %, NOT converged, in 298 evaluations; with curved steps (lsq.c's
   * walk, the polish's curved_step) it converges, F_c +1.5e-6, F_s
   * -1.7e-5 relative, in 530 evaluations */
  CHECK(fabs(fc / 1.1 - 1) < 1e-4, "the pull's F_c %.8g (1.1)", fc);
  CHECK(fabs(fs - 2.0) < 0.9 * fabs(fs0 - 2.0), "the pull's F_s %.8g from %.8g (2.0): the search went on", fs, fs0);
  CHECK(r.fit.verdict == CS_FIT_CONVERGED, "the pull converges along its curved valley: %s", r.fit.verdict_text);
  if (r.fit.verdict == CS_FIT_CONVERGED)
    CHECK(fabs(fc - 1.1) < 4 * r.fit.std[3] && fabs(fs - 2.0) < 4 * r.fit.std[4],
          "the pull's F_c, F_s within 4 standard errors (%.3g, %.3g; %.3g, %.3g)", fc - 1.1, r.fit.std[3], fs - 2.0,
          r.fit.std[4]);
  NOTE("spring pull's standard errors: F_c %.3g (error %.3g), F_s %.3g (error %.3g)", r.fit.std[3], fc - 1.1,
       r.fit.std[4], fs - 2.0);
  NOTE("spring pull from the generic start: F_c %+.2g, F_s %+.2g relative, %s; %d evaluations, %.1f s", fc / 1.1 - 1,
       fs / 2.0 - 1, r.fit.verdict == CS_FIT_CONVERGED ? "converged" : "NOT converged", r.evals, r.wall);
  cs_study_free(st);
}

/* 7d. the conclusion's polish near a narrow minimum: set (b) truth 14's
 * rig (damping ratio 1.04) pulled for 30 s, the fit begun where that
 * truth's search ended (sigma1 -1.2 %, F_s -0.04 %, the rest within
 * 0.1 %; objective 54): the residuals there are the misfit's (coloured,
 * above the noise), and the standard errors they give (Newey-West,
 * scaled by s^2) many times those of the noise.  Measured: with those in
 * the polish's test of convergence it stopped after two steps at s^2 4.55,
 * NOT converged, and fit.md gave the record's mean squared residual at the
 * search's end (49.3); with the noise's, converged at s^2 0.65.  The
 * records' residuals reported are the end point's */
static void polish_near(void) {
  csRig r = truth();
  const double tr[6] = {14752.52696, 217.3250293, 1.573930936, 2.49017152, 4.733629654, 8.772608333e-4};
  const double dx[6] = {1 + 8.07e-4, 1 - 1.248e-2, 1 - 2.11e-4, 1 + 9e-6, 1 - 4.04e-4, 1 + 8.4e-4};
  r.lugre.sigma0 = tr[0], r.lugre.sigma1 = tr[1], r.lugre.sigma2 = tr[2];
  r.lugre.mu_k = tr[3], r.lugre.mu_s = tr[4], r.lugre.v_s = tr[5];
  r.mass = 0.7534180261, r.spring = 26.94998468, r.pull_speed = 0.03311546988;
  pull_record("near.csv", &r, 30001, 14);
  char text[2000];
  snprintf(text, sizeof text,
           "[study]\nname = near\nkind = fit\n[data]\ntarget = rig\ninput = spring\nfile = near.csv\n"
           "channels = x\nrig.mass = %.12g\nrig.spring = %.12g\nrig.pull_speed = %.12g\n"
           "[variables]\nrig.sigma0 = %.12g, 1e3, 1e7, log\nrig.sigma1 = %.12g, 1, 1e4, log\n"
           "rig.sigma2 = %.12g, 0, 10\nrig.fc = %.12g, 0.01, 20\nrig.fs = %.12g, 0.01, 20\n"
           "rig.vs = %.12g, 1e-5, 1, log\n[optimize]\ninit = given\nstarts = 1\nhorizons = 1\nmaxeval = 7\n",
           r.mass, r.spring, r.pull_speed, tr[0] * dx[0], tr[1] * dx[1], tr[2] * dx[2], tr[3] * dx[3], tr[4] * dx[4],
           tr[5] * dx[5]);
  write_file("near.ini", text);
  csStudy *st = load("near.ini");
  csOptimReport o;
  if (!st || !fit(st, "o_near", &o)) {
    cs_study_free(st);
    return;
  }
  NOTE("polish near truth 14's minimum: objective %.4g at the start, %.4g at the end, s^2 %.3g; %d evaluations; %s",
       o.f_start, o.f_best, o.fit.s2, o.evals, o.fit.verdict_text);
  CHECK(o.f_start > 10, "the start is well above the noise (objective %.4g)", o.f_start);
  CHECK(o.fit.verdict == CS_FIT_CONVERGED && o.fit.s2 < 1.5, "the polish reaches the minimum: s^2 %.3g, %s", o.fit.s2,
        o.fit.verdict_text);
  CHECK(fabs(o.fit.chi2[0] * o.fit.nres / o.fit.dof - o.fit.s2) < 1e-6 * o.fit.s2,
        "the record's mean squared residual is the end point's (%.6g; s^2 %.6g)", o.fit.chi2[0], o.fit.s2);
  if (o.fit.verdict == CS_FIT_CONVERGED)
    for (int j = 3; j < 5; j++)
      CHECK(fabs(o.x_best[j] - tr[j]) < 3 * o.fit.std[j], "%s %.8g within 3 standard errors of the truth %.8g (%.3g)",
            st->var[j].param->name, o.x_best[j], tr[j], o.fit.std[j]);
  cs_study_free(st);
}

int main(void) {
  CHECK(mkdtemp(root) != NULL, "temp dir");
  spring_start();
  ringing_start();
  ringing_period();
  damped_start();
  spring_fit();
  polish_near();
  rig_kinds();
  crane_kind();
  several_records();
  lsq_and_bobyqa();
  stop_at_optimum();
  spring_period();
  rk8pd_pair();
  inertia();
  kinds_table();
  char cmd[600];
  snprintf(cmd, sizeof cmd, getenv("CS_KEEP") ? "true %s" : "rm -rf %s", root);
  CHECK(system(cmd) == 0, "cleanup");
  return check_done("test_fit");
}
