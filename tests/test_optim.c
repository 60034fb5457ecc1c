/* test_optim.c - NLopt tune and fit: parameters recovered from synthetic
 * data with noise from a start away from them, tuning that removes residual
 * sway under a torque constraint, failed evaluations handled, results the
 * same for 1 and 2 threads, bad settings refused with file, line and key. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "study_check.h"
#include "cs_friction.h"
#include "cs_optim.h"
#include "cs_csv.h"
#include "cs_record.h"
#include "cs_sys.h"
#include "cs_timeseries.h"
#include "cs_rig.h"
#include "cs_rng.h"
#include "cs_sim.h"
#include "optim_impl.h"

static char root[] = "/tmp/cs_test_optimXXXXXX";

/* the stick-slip recorder of test 2: (t, v, F) with 0.01 N of noise on F */
typedef struct { FILE *f, *fx; unsigned long long rng; } recorder;

static int record(void *user, const csRigSample *s) {
  recorder *r = user;
  double F = s->F + 0.01 * cs_rng_gauss(&r->rng);
  fprintf(r->f, "%.10g,%.10g,%.10g\n", s->t, s->v, F);
  fprintf(r->fx, "%.10g,%.12g,%.10g\n", s->t, s->x, F); /* the same record as (t, x, F) */
  return 0;
}

static int index_of(const csStudy *st, const char *name) {
  for (int k = 0; k < st->nvars; k++)
    if (strcmp(st->var[k].param->name, name) == 0) return k;
  return -1;
}

/* simulate model m into root/name and read the time series back into t */
static void reference_run(const csModel *m, const char *name, csTable *t) {
  char path[600];
  csError err;
  snprintf(path, sizeof path, "%s/%s", root, name);
  csTsWriter *w = cs_ts_open(path, &err);
  csSim *sim = cs_sim_create(m);
  cs_sim_set_sampler(sim, cs_ts_sample, w);
  CHECK(cs_sim_run(sim, &err) == CS_OK, "reference run %s: %s", name, err.msg);
  cs_ts_close(w, 1, &err);
  cs_sim_free(sim);
  csCsvOptions co = {0, 0, 0, 2, "the series"};
  CHECK(cs_csv_read(path, 1 << 30, &co, t, &err) == CS_OK, "read back %s", name);
}

int main(void) {
  CHECK(mkdtemp(root) != NULL, "temp dir");
  char path[700], study[512], out[512];
  static csModel m;
  cs_model_default(&m);
  cs_model_finalize(&m, NULL);
  unsigned long long rng = 42;

  /* 1. the rig's steady state: F_c, F_s, v_s, sigma2 come back; sigma0 and
   * sigma1 are not determined by steady data */
  {
    snprintf(path, sizeof path, "%s/steady.csv", root);
    FILE *f = fopen(path, "w");
    fprintf(f, "v,F\n");
    for (int i = -30; i <= 30; i++) {
      if (!i) continue;
      double v = (i > 0 ? 1 : -1) * 1e-5 * pow(10, abs(i) / 8.0);
      fprintf(f, "%.10g,%.10g\n", v, cs_lugre_steady(&m.rig.lugre, v) + 0.005 * cs_rng_gauss(&rng));
    }
    fclose(f);
    snprintf(study, sizeof study, "%s/fit_steady.ini", root);
    check_write_text(study, "[study]\nname = s\nkind = fit\n[data]\ntarget = rig\nfile = steady.csv\n"
                      "[variables]\nrig.sigma0 = 3e4, 1e4, 1e6, log\nrig.sigma1 = 100, 10, 3000, log\n"
                      "rig.sigma2 = 1.0, 0, 5\nrig.fc = 0.7, 0.1, 3\nrig.fs = 1.1, 0.1, 3\nrig.vs = 4e-3, 1e-4, 1e-1, log\n"
                      "[optimize]\nalgorithm = LN_BOBYQA\nmaxeval = 600\nxtol_rel = 1e-9\nftol_rel = 1e-13\nstarts = 3\nseed = 3\n");
    csStudy *st = check_load_study(study);
    csOptimOptions o = {0};
    snprintf(out, sizeof out, "%s/o_steady", root);
    o.out = out;
    csOptimReport r;
    csError err;
    CHECK(st && cs_optim_run(st, &o, &r, &err) == CS_OK, "steady fit: %s", err.msg);
    if (st) {
      double fc = check_fitted(st, &r, "rig.fc"), fs = check_fitted(st, &r, "rig.fs"), vs = check_fitted(st, &r, "rig.vs");
      NOTE("steady fit: F_c %.4f (1), F_s %.4f (1.5), v_s %.3e (1e-3), %d evaluations; sigma0 %s, sigma1 %s",
           fc, fs, vs, r.evals, r.fit.determined[index_of(st, "rig.sigma0")] ? "determined" : "not determined",
           r.fit.determined[index_of(st, "rig.sigma1")] ? "determined" : "not determined");
      CHECK(fabs(fc - 1) < 0.01 && fabs(fs - 1.5) < 0.01 && fabs(vs / 1e-3 - 1) < 0.05, "steady recovery");
      CHECK(!r.fit.determined[index_of(st, "rig.sigma0")] && !r.fit.determined[index_of(st, "rig.sigma1")],
            "sigma0 and sigma1 must be reported as not determined by steady data");
      CHECK(r.fit.determined[index_of(st, "rig.fc")] && r.fit.determined[index_of(st, "rig.fs")] &&
            r.fit.determined[index_of(st, "rig.vs")], "F_c, F_s, v_s determined");
      int k = index_of(st, "rig.fs");
      CHECK(fabs(fs - 1.5) < 4 * r.fit.std[k], "F_s within 4 standard errors (%g +- %g)", fs, r.fit.std[k]);
      CHECK(fabs(r.fit.rms[0][0] - 0.005) < 0.002, "RMS residual at the noise level (%g)", r.fit.rms[0][0]);
      snprintf(path, sizeof path, "%s/fit.md", out);
      FILE *fm = fopen(path, "r");
      CHECK(fm != NULL, "fit.md written");
      if (fm) fclose(fm);
      cs_study_free(st);
    }
  }

  /* 1b. starts = auto's stopping rules on made-up outcomes (the steady
   * study of 1: one fit record of weight 1): a later start that fits to
   * the noise ends the starts (the crane suite's truth 2 ran 6 starts when
   * only the first was asked); two later starts both 100 times above the
   * first end them (a spring pull's Latin hypercube starts, 1e6-1e10
   * against the first's 56); one that comes near does not */
  {
    csStudy *st = check_load_study(study);
    if (st) {
      csStartOutcome o[3];
      memset(o, 0, sizeof o);
      for (int k = 0; k < 3; k++) {
        o[k].have_best = 1;
        for (int j = 0; j < st->nvars; j++) o[k].best_u[j] = 0.1 * (k + 1) * (j + 1);
      }
      char note[600];
      o[0].best_f = 0.95;
      CHECK(cs_starts_enough(st, o, 0, note, sizeof note) == 1 && strstr(note, "the first start fits to the noise"),
            "a first start at the noise ends the starts: %s", note);
      o[0].best_f = 50, o[1].best_f = 0.9;
      CHECK(cs_starts_enough(st, o, 1, note, sizeof note) == 1 && strstr(note, "start 2 fits to the noise"),
            "a second start at the noise ends the starts: %s", note);
      note[0] = '\0';
      o[1].best_f = 1e8;
      CHECK(cs_starts_enough(st, o, 1, note, sizeof note) == 0, "one far start does not end them: %s", note);
      o[2].best_f = 3e9;
      CHECK(cs_starts_enough(st, o, 2, note, sizeof note) == 0,
            "two far starts do not end them after a first far from the noise (a local minimum): %s", note);
      o[0].best_f = 1.5;
      CHECK(cs_starts_enough(st, o, 2, note, sizeof note) == 1 && strstr(note, "more than 100 times above"),
            "two far starts end them after a first near the noise: %s", note);
      note[0] = '\0';
      o[2].best_f = 30;
      CHECK(cs_starts_enough(st, o, 2, note, sizeof note) == 0, "a start near the first does not: %s", note);
      o[0].best_f = 50, o[2].best_f = 50.5;
      memcpy(o[2].best_u, o[0].best_u, sizeof o[2].best_u);
      CHECK(cs_starts_enough(st, o, 2, note, sizeof note) == 1 && strstr(note, "starts 1 and 3 agree"),
            "two that agree end them: %s", note);
      cs_study_free(st);
    }
  }

  /* 1c. the first start's end polished before more starts are drawn
   * (cs_fit_polish_start): from the steady fit's optimum moved by 1 % in
   * F_s and 5 % in v_s, the polish comes back to it; from the optimum
   * itself it does not move */
  {
    snprintf(study, sizeof study, "%s/fit_steady_lsq.ini", root);
    check_write_text(study, "[study]\nname = s\nkind = fit\n[data]\ntarget = rig\nfile = steady.csv\nnoise = 0.005\n"
                      "[variables]\nrig.sigma2 = 1.0, 0, 5\nrig.fc = 0.7, 0.1, 3\nrig.fs = 1.1, 0.1, 3\n"
                      "rig.vs = 4e-3, 1e-4, 1e-1, log\n");
    csStudy *st = check_load_study(study);
    csOptimOptions o = {0};
    snprintf(out, sizeof out, "%s/o_steady_lsq", root);
    o.out = out;
    csOptimReport r;
    csError err;
    CHECK(st && cs_optim_run(st, &o, &r, &err) == CS_OK, "steady least squares: %s", err.msg);
    if (st) {
      csFitNoise noise;
      cs_fit_noise_init(&noise, st);
      csFitWork *w = cs_fit_work_create(st, &noise, NULL);
      int N = cs_fit_size(st), ks = index_of(st, "rig.fs"), kv = index_of(st, "rig.vs");
      double *R = malloc(sizeof(double) * (size_t)N), x[CS_MAX_VARS], u[CS_MAX_VARS], f0 = 0;
      memcpy(x, r.x_best, sizeof x);
      x[ks] *= 1.01, x[kv] *= 1.05;
      CHECK(w && R && cs_fit_vector(w, x, R, &err) == CS_OK, "the moved point simulates: %s", err.msg);
      for (int i = 0; R && i < N; i++) f0 += R[i] * R[i];
      for (int j = 0; j < st->nvars; j++) u[j] = cs_var_u(&st->var[j], x[j]);
      csTally all = {.best = INFINITY};
      csStartOutcome so;
      memset(&so, 0, sizeof so);
      csLogger lg = {st, &o, NULL, 0, CS_PHASE_SEARCH, &so, &all, 1, 0};
      csFitWork *const works[1] = {w};
      double f = f0;
      int moved = w && cs_fit_polish_start(st, &o, works, 1, &lg, &all, u, &f);
      NOTE("polish of a start's end: objective %.6g -> %.6g (the optimum's %.6g); F_s %.6g (the optimum's %.6g)", f0,
           f, r.f_best, cs_var_x(&st->var[ks], u[ks]), r.x_best[ks]);
      CHECK(moved && f < f0 && f <= r.f_best + 1.0 && fabs(cs_var_x(&st->var[ks], u[ks]) / r.x_best[ks] - 1) < 1e-3,
            "the polish comes back to the optimum: %g -> %g (%g)", f0, f, r.f_best);
      for (int j = 0; j < st->nvars; j++) u[j] = cs_var_u(&st->var[j], r.x_best[j]);
      f = r.f_best;
      CHECK(w && cs_fit_polish_start(st, &o, works, 1, &lg, &all, u, &f) == 0, "at the optimum the polish stays");
      free(R);
      if (w) cs_fit_work_free(w);
      cs_study_free(st);
    }
  }

  /* 2. the rig's stick-slip record (t, v, F): the dynamic parameters too */
  {
    static csModel mr;
    cs_model_default(&mr);
    mr.rig.dt = 2e-5;
    snprintf(path, sizeof path, "%s/slip.csv", root);
    char xpath[720];
    snprintf(xpath, sizeof xpath, "%s/slipx.csv", root);
    recorder rec = {fopen(path, "w"), fopen(xpath, "w"), 99};
    fprintf(rec.f, "t,v,F\n");
    fprintf(rec.fx, "t,x,F\n");
    /* the spring-pulled mass for 9 s (the first slip comes at about 7.5 s),
     * sampled every 2 ms */
    double stick;
    int slips;
    csError err;
    CHECK(cs_rig_stickslip(&mr.rig, 9.0, record, &rec, 100, &stick, &slips, &err) == CS_OK, "record");
    fclose(rec.f);
    fclose(rec.fx);
    snprintf(study, sizeof study, "%s/fit_slip.ini", root);
    check_write_text(study, "[study]\nname = slip\nkind = fit\n[data]\ntarget = rig\nfile = slip.csv\n"
                      "[rig]\ndt = 2e-5\n"
                      "[variables]\nrig.sigma0 = 4e4, 1e4, 1e6, log\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.2, 0.1, 3\n"
                      "[optimize]\nalgorithm = LN_BOBYQA\nmaxeval = 200\nxtol_rel = 1e-6\n");
    csStudy *st = check_load_study(study);
    csOptimOptions o = {0};
    snprintf(out, sizeof out, "%s/o_slip", root);
    o.out = out;
    csOptimReport r;
    CHECK(st && cs_optim_run(st, &o, &r, &err) == CS_OK, "slip fit: %s", err.msg);
    if (st) {
      double s0 = check_fitted(st, &r, "rig.sigma0"), fc = check_fitted(st, &r, "rig.fc"), fs = check_fitted(st, &r, "rig.fs");
      NOTE("stick-slip fit: sigma0 %.4g (1e5), F_c %.4f (1), F_s %.4f (1.5), %d evaluations, RMS %.4f N",
           s0, fc, fs, r.evals, r.fit.rms[0][0]);
      CHECK(fabs(s0 / 1e5 - 1) < 0.03 && fabs(fc - 1) < 0.02 && fabs(fs - 1.5) < 0.02, "stick-slip recovery");
      cs_study_free(st);
    }
    /* the same record as displacements (t, x, F): the velocity by central
     * differences of x */
    snprintf(study, sizeof study, "%s/fit_slipx.ini", root);
    check_write_text(study, "[study]\nname = slipx\nkind = fit\n[data]\ntarget = rig\nfile = slipx.csv\n"
                      "[rig]\ndt = 2e-5\n"
                      "[variables]\nrig.sigma0 = 4e4, 1e4, 1e6, log\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.2, 0.1, 3\n"
                      "[optimize]\nalgorithm = LN_BOBYQA\nmaxeval = 200\nxtol_rel = 1e-6\n");
    st = check_load_study(study);
    snprintf(out, sizeof out, "%s/o_slipx", root);
    o.out = out;
    CHECK(st && st->record[0].kind == CS_REC_RIG_DISPLACEMENT, "(t, x, F) data are a displacement record");
    CHECK(st && cs_optim_run(st, &o, &r, &err) == CS_OK, "slip fit from x: %s", err.msg);
    if (st) {
      double s0 = check_fitted(st, &r, "rig.sigma0"), fc = check_fitted(st, &r, "rig.fc"), fs = check_fitted(st, &r, "rig.fs");
      NOTE("stick-slip fit from (t, x, F): sigma0 %.4g, F_c %.4f, F_s %.4f, %d evaluations", s0, fc, fs, r.evals);
      CHECK(fabs(s0 / 1e5 - 1) < 0.05 && fabs(fc - 1) < 0.03 && fabs(fs - 1.5) < 0.03, "recovery from displacements");
      cs_study_free(st);
    }
  }

  /* 3. the crane (no friction): rope stiffness and slew drive damping from
   * measured psi2, xl, yl; the same for 1 and 2 threads */
  {
    static csModel mc;
    cs_model_default(&mc);
    mc.friction = 0;
    mc.dt = 1e-3;
    mc.duration = 4;
    mc.output_dt = 0.01;
    mc.rope_stiff = 1.3e6;
    mc.drive[0].damp = 3e4;
    for (int j = 0; j < CS_ND; j++) { mc.drive[j].ref.move[0].t0 = 0.2; mc.drive[j].ref.move[0].duration = 2; }
    mc.drive[0].ref.move[0].delta = 0.5;
    mc.drive[1].ref.move[0].delta = -0.05;
    mc.drive[3].ref.move[0].delta = 0.3;
    cs_model_finalize(&mc, NULL);
    csError err;
    csTable t;
    reference_run(&mc, "crane_ts.csv", &t);
    /* noisy psi2, xl, yl, zl every 20 ms */
    snprintf(path, sizeof path, "%s/crane.csv", root);
    FILE *f = fopen(path, "w");
    fprintf(f, "t,psi2,xl,yl,zl\n");
    int ct = cs_table_col(&t, "t"), cp = cs_table_col(&t, "psi2"), cx = cs_table_col(&t, "xl"),
        cy = cs_table_col(&t, "yl"), cz = cs_table_col(&t, "zl");
    for (int r = 0; r < t.nrows; r += 2)
      fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g\n", t.v[r * t.ncols + ct], t.v[r * t.ncols + cp] + 1e-4 * cs_rng_gauss(&rng),
              t.v[r * t.ncols + cx] + 1e-3 * cs_rng_gauss(&rng), t.v[r * t.ncols + cy] + 1e-3 * cs_rng_gauss(&rng),
              t.v[r * t.ncols + cz] + 1e-4 * cs_rng_gauss(&rng));
    fclose(f);
    cs_table_free(&t);
    snprintf(study, sizeof study, "%s/fit_crane.ini", root);
    check_write_text(study, "friction = off\n[study]\nname = c\nkind = fit\n[sim]\nduration = 4\ndt = 1e-3\n"
                      "[drive2]\nt0 = 0.2\nduration = 2\ndelta = 0.5\n[drive3]\nt0 = 0.2\nduration = 2\ndelta = -0.05\n"
                      "[drive4]\nt0 = 0.2\nduration = 2\n[drive5]\nt0 = 0.2\nduration = 2\ndelta = 0.3\n"
                      "[data]\nfile = crane.csv\nchannels = psi2, xl, yl, zl\n"
                      "[variables]\nrope.stiffness = 3e6, 3e5, 1e7, log\ndrive2.damping = 1e4, 1e3, 1e5, log\n"
                      "[optimize]\nalgorithm = LN_BOBYQA\nmaxeval = 120\nxtol_rel = 1e-6\nstarts = 2\n");
    csStudy *st = check_load_study(study);
    csOptimReport r1, r2;
    csOptimOptions o = {0};
    o.threads = 1;
    snprintf(out, sizeof out, "%s/o_crane1", root);
    o.out = out;
    CHECK(st && cs_optim_run(st, &o, &r1, &err) == CS_OK, "crane fit: %s", err.msg);
    o.threads = 2;
    char out2[512];
    snprintf(out2, sizeof out2, "%s/o_crane2", root);
    o.out = out2;
    CHECK(st && cs_optim_run(st, &o, &r2, &err) == CS_OK, "crane fit, 2 threads: %s", err.msg);
    if (st) {
      double ks = check_fitted(st, &r1, "rope.stiffness"), dd = check_fitted(st, &r1, "drive2.damping");
      NOTE("crane fit: rope stiffness %.4g (1.3e6), slew damping %.4g (3e4), %d evaluations, %.1f s",
           ks, dd, r1.evals, r1.wall);
      CHECK(fabs(ks / 1.3e6 - 1) < 0.05 && fabs(dd / 3e4 - 1) < 0.05, "crane recovery");
      CHECK(memcmp(r1.x_best, r2.x_best, sizeof r1.x_best) == 0 && r1.evals == r2.evals,
            "the same optimum for 1 and 2 threads");
      char a[1200], b[700];
      snprintf(a, sizeof a, "cmp -s %s/history.csv %s/history.csv", out, out2);
      CHECK(system(a) == 0, "history.csv identical for 1 and 2 threads");
      snprintf(b, sizeof b, "%s/fit.md", out);
      FILE *fc = fopen(b, "r");
      CHECK(fc != NULL, "fit.md written");
      if (fc) fclose(fc);
      cs_study_free(st);
    }
  }

  /* 3b. the crane with friction, fitted with the stiff integrator: mu_k
   * and mu_s of the slew bearing from psi2 and tdr2 of a 1.5 s slew made
   * by RK4 at 1e-5 s, searched with CVODE at rtol 1e-6 */
  {
    static csModel mf;
    cs_model_default(&mf);
    mf.duration = 1.5;
    mf.output_dt = 0.01;
    for (int j = 0; j < CS_ND; j++) mf.drive[j].ref.move[0].delta = 0.0;
    mf.drive[0].ref.move[0].t0 = 0.2;
    mf.drive[0].ref.move[0].duration = 1.0;
    mf.drive[0].ref.move[0].delta = 0.35;
    cs_model_finalize(&mf, NULL);
    csError err;
    csTable t;
    reference_run(&mf, "slew_ts.csv", &t);
    snprintf(path, sizeof path, "%s/slew.csv", root);
    FILE *f = fopen(path, "w");
    fprintf(f, "t,psi2,tdr2\n");
    int ct = cs_table_col(&t, "t"), cp = cs_table_col(&t, "psi2"), cq = cs_table_col(&t, "tdr2");
    for (int r = 0; r < t.nrows; r++)
      fprintf(f, "%.10g,%.10g,%.10g\n", t.v[r * t.ncols + ct],
              t.v[r * t.ncols + cp] + 1e-5 * cs_rng_gauss(&rng),
              t.v[r * t.ncols + cq] + 20.0 * cs_rng_gauss(&rng));
    fclose(f);
    cs_table_free(&t);
    snprintf(study, sizeof study, "%s/fit_slew.ini", root);
    check_write_text(study, "[study]\nname = fs\nkind = fit\n"
                      "[sim]\nduration = 1.5\nintegrator = cvode\nrtol = 1e-6\natol = 1e-7\n"
                      "[drive2]\nt0 = 0.2\nduration = 1\ndelta = 0.35\n[drive3]\ndelta = 0\n"
                      "[drive4]\ndelta = 0\n[drive5]\ndelta = 0\n"
                      "[data]\nfile = slew.csv\nchannels = psi2, tdr2\n"
                      "[variables]\nlugre.j2.mu_k = 0.12, 0.05, 0.3\nlugre.j2.mu_s = 0.18, 0.05, 0.4\n"
                      "[optimize]\nalgorithm = LN_BOBYQA\nlocal = LN_NELDERMEAD\nmaxeval = 200\n"
                      "xtol_rel = 1e-5\nstarts = 1\n");
    csStudy *st = check_load_study(study);
    csOptimReport r;
    csOptimOptions o = {0};
    snprintf(out, sizeof out, "%s/o_slew", root);
    o.out = out;
    CHECK(st && cs_optim_run(st, &o, &r, &err) == CS_OK, "friction fit: %s", err.msg);
    if (st) {
      double mk = check_fitted(st, &r, "lugre.j2.mu_k"), ms = check_fitted(st, &r, "lugre.j2.mu_s");
      NOTE("slew-bearing friction fitted with cvode from RK4 data: mu_k %.5f (0.10), mu_s %.5f "
           "(0.15), %d evaluations, %.1f s", mk, ms, r.evals, r.wall);
      CHECK(fabs(mk / 0.10 - 1) < 0.01 && fabs(ms / 0.15 - 1) < 0.01, "friction recovery: %g %g", mk, ms);
      cs_study_free(st);
    }
  }

  /* 4. tuning: residual sway of a short slew down by a large factor while
   * the torque constraint holds */
  {
    snprintf(study, sizeof study, "%s/tune.ini", root);
    check_write_text(study, "friction = off\n[study]\nname = t\nkind = tune\n[sim]\nduration = 14\ndt = 2e-3\n"
                      "[drive2]\nt0 = 0.5\nduration = 5\ndelta = 30 deg\nmove2.kind = quintic\nmove2.t0 = 0.5\n"
                      "move2.duration = 5\nmove2.delta = 30 deg\n[drive3]\ndelta = 0\n[drive5]\ndelta = 0\n"
                      "[metrics]\nresidual_window = 5\n"
                      "[variables]\ndrive2.duration = 5, 2, 6\ndrive2.move2.t0 = 0.5, 0.5, 5\ndrive2.move2.duration = 5, 2, 6\n"
                      "[objective]\nresidual_sway = 1\nt_drive_end = 0.001\n[constraints]\ntdr2_peak = <= 9000\n"
                      "[optimize]\nalgorithm = LN_COBYLA\nmaxeval = 100\nstarts = 2\nseed = 4\n");
    csStudy *st = check_load_study(study);
    csOptimOptions o = {0};
    snprintf(out, sizeof out, "%s/o_tune", root);
    o.out = out;
    csOptimReport r;
    csError err;
    CHECK(st && cs_optim_run(st, &o, &r, &err) == CS_OK, "tune: %s", err.msg);
    if (st) {
      snprintf(path, sizeof path, "%s/compare.csv", out);
      FILE *f = fopen(path, "r");
      char line[512];
      double rs0 = 0, rs1 = 0, tq = 1e9;
      while (f && fgets(line, sizeof line, f)) {
        if (strncmp(line, "residual_sway,", 14) == 0) sscanf(line + 18, "%lf,%lf", &rs0, &rs1);
        if (strncmp(line, "tdr2_peak,", 10) == 0) sscanf(strchr(line + 10, ',') + 1, "%*f,%lf", &tq);
      }
      if (f) fclose(f);
      NOTE("tuning: residual sway %.4g -> %.4g rad (factor %.0f), peak slew torque %.0f N m <= 9000, %d evaluations",
           rs0, rs1, rs0 / rs1, tq, r.evals);
      CHECK(r.feasible && tq <= 9000 * (1 + 1e-6), "the constraint holds at the optimum");
      CHECK(rs0 > 10 * rs1, "residual sway must fall by a large factor (%g -> %g)", rs0, rs1);
      snprintf(path, sizeof path, "%s/optimum.ini", out);
      csStudy *opt = check_load_study(path);
      CHECK(opt != NULL && opt->kind == CS_KIND_SWEEP, "optimum.ini is a ready-to-run study");
      if (opt) {
        CHECK(fabs(opt->base->drive[0].ref.move[1].t0 - check_fitted(st, &r, "drive2.move2.t0")) < 1e-8,
              "optimum.ini holds the optimum");
        cs_study_free(opt);
      }
      cs_study_free(st);
    }
  }

  /* 5. a simulation that fails during the search: recorded, the search goes on */
  {
    snprintf(study, sizeof study, "%s/tune_fail.ini", root);
    check_write_text(study, "[study]\nname = f\nkind = tune\n[sim]\nintegrator = rk4\nduration = 0.05\n"
                      "[variables]\nsim.dt = 1e-5, 1e-5, 2e-4, log\n[objective]\nrope_tension_peak = 1\n"
                      "[optimize]\nalgorithm = LN_SBPLX\nmaxeval = 12\n");
    csStudy *st = check_load_study(study);
    csOptimOptions o = {0};
    snprintf(out, sizeof out, "%s/o_fail", root);
    o.out = out;
    csOptimReport r;
    csError err;
    csStatus s = st ? cs_optim_run(st, &o, &r, &err) : CS_ERR_ARG;
    NOTE("with failing evaluations: %s, %d of %d evaluations failed", cs_status_name(s), r.failed, r.evals);
    CHECK(s == CS_OK && r.failed > 0 && r.failed < r.evals, "failed evaluations are survived (%d of %d)", r.failed, r.evals);
    snprintf(path, sizeof path, "%s/history.csv", out);
    FILE *f = fopen(path, "r");
    char line[2048];
    int nfail = 0;
    while (f && fgets(line, sizeof line, f)) nfail += strstr(line, ",failed,\"") != NULL;
    if (f) fclose(f);
    CHECK(nfail == r.failed, "history.csv says which failed (%d)", nfail);
    if (st) cs_study_free(st);
  }

  /* 6. bad settings */
  check_study_bad("tests/data/optim/bad_algorithm.ini", NULL, CS_ERR_PARSE, 10, "optimize.algorithm", NULL);
  check_study_bad("tests/data/optim/bad_bounds.ini", NULL, CS_ERR_INVALID, 8, "rig.fc", NULL);
  check_study_bad("tests/data/optim/bad_start.ini", NULL, CS_ERR_INVALID, 8, "rig.fc", NULL);
  check_study_bad("tests/data/optim/bad_missing.ini", "tests/data/optim/nothere.csv", CS_ERR_IO, 0, NULL, NULL);
  check_study_bad("tests/data/optim/bad_malformed.ini", "tests/data/optim/malformed.csv", CS_ERR_PARSE, 3, NULL, NULL);
  check_study_bad("tests/data/optim/bad_channel.ini", NULL, CS_ERR_INVALID, 6, "data.channels", NULL);
  check_study_bad("tests/data/optim/bad_constrained.ini", NULL, CS_ERR_INVALID, 0, "optimize.algorithm", NULL);
  check_study_bad("tests/data/optim/bad_metric.ini", NULL, CS_ERR_UNKNOWN_KEY, 7, "objective.residual_swing", "did you mean 'residual_sway'");
  check_study_bad("tests/data/optim/bad_noobjective.ini", NULL, CS_ERR_INVALID, 0, "objective", NULL);
  check_study_bad("tests/data/optim/bad_constraint_syntax.ini", NULL, CS_ERR_PARSE, 9, "tdr2_peak", NULL);
  check_study_bad("tests/data/optim/bad_horizons_order.ini", NULL, CS_ERR_INVALID, 10, "optimize.horizons", NULL);
  check_study_bad("tests/data/optim/bad_horizons_one.ini", NULL, CS_ERR_BOUNDS, 10, "optimize.horizons", NULL);
  check_study_bad("tests/data/optim/bad_horizons_range.ini", NULL, CS_ERR_BOUNDS, 10, "optimize.horizons", NULL);
  check_study_bad("tests/data/optim/bad_horizons_text.ini", NULL, CS_ERR_PARSE, 10, "optimize.horizons", NULL);
  check_study_bad("tests/data/optim/bad_horizons_nlopt.ini", NULL, CS_ERR_INVALID, 0, "optimize.horizons", NULL);

  /* 7. the verdict at a point the simulation's accuracy cannot improve: a
   * Gauss-Newton step within the standard errors along which the objective
   * does not decrease is converged; a larger one, or one not yet tried, is not */
  {
    static csStudy vst;
    static csOptimReport vr;
    static csRecord vrec;
    snprintf(vrec.name, sizeof vrec.name, "spring");
    vrec.role = CS_ROLE_FIT;
    vst.record = &vrec, vst.nrecords = 1;
    struct { int flat; double step, s2; int verdict; } cases[] = {
        {1, 0.48, 1.0, CS_FIT_CONVERGED},       {1, CS_FIT_FLAT_STEP * 1.5, 1.0, CS_FIT_NOT_CONVERGED},
        {0, 0.48, 1.0, CS_FIT_NOT_CONVERGED},   {1, 0.48, 5.0, CS_FIT_NOT_CONVERGED}};
    for (int k = 0; k < (int)(sizeof cases / sizeof cases[0]); k++) {
      memset(&vr, 0, sizeof vr);
      vr.have_best = 1, vr.f_start = INFINITY, vr.f_best = 1.0;
      vr.fit.have_jacobian = 1, vr.fit.dof = 100, vr.fit.step_var = -1;
      vr.fit.converged = cases[k].step <= 0.25, vr.fit.flat = cases[k].flat;
      vr.fit.step = cases[k].step, vr.fit.s2 = cases[k].s2;
      vr.fit.ok[0] = 1, vr.fit.chi2[0] = cases[k].s2;
      cs_fit_verdict(&vst, &vr, NULL);
      CHECK(vr.fit.verdict == cases[k].verdict, "verdict case %d (flat %d, step %g SE, s^2 %g): %s", k, cases[k].flat,
            cases[k].step, cases[k].s2, vr.fit.verdict_text);
    }
    CHECK(strstr(vr.fit.verdict_text, "NOT converged") != NULL, "a misfit is not converged: %s", vr.fit.verdict_text);

    /* a search that ends at its start (a start from the data at the
     * optimum) has the start's objective only to the simulations'
     * accuracy: 1.3e-8 above it (set (a) truth 14's chirp, called failed
     * before) is the same; a point that moved and is 1e-3 worse is failed */
    vst.nvars = 2;
    struct { double dx, df; int verdict; } same[] = {
        {0, 1.3e-8, CS_FIT_CONVERGED}, {1e-16, 5e-7, CS_FIT_CONVERGED}, {1e-3, 1e-3, CS_FIT_FAILED}};
    for (int k = 0; k < 3; k++) {
      memset(&vr, 0, sizeof vr);
      vr.have_best = 1, vr.f_start = 100.0, vr.f_best = 100.0 * (1 + same[k].df);
      vr.x_start[0] = 14755.77876, vr.x_start[1] = 2.49;
      vr.x_best[0] = vr.x_start[0] * (1 + same[k].dx), vr.x_best[1] = vr.x_start[1];
      vr.fit.have_jacobian = 1, vr.fit.dof = 100, vr.fit.step_var = -1;
      vr.fit.converged = 1, vr.fit.flat = 1, vr.fit.step = 0.03, vr.fit.s2 = 1.0;
      vr.fit.ok[0] = 1, vr.fit.chi2[0] = 1.0;
      cs_fit_verdict(&vst, &vr, NULL);
      CHECK(vr.fit.verdict == same[k].verdict, "a best point %g away, %g above its start: %s", same[k].dx, same[k].df,
            vr.fit.verdict_text);
    }
  }

  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf %s", root);
  CHECK(system(cmd) == 0, "cleanup");
  return check_done("test_optim");
}

