/* bench_integrators.c - figures, not a test: the accuracy and the cost of
 * every integrator on the default 20 s manoeuvre, with friction and
 * without.  Accuracy = the largest distance of the load from a converged
 * reference along the whole run (sampled every millisecond); cost = the
 * wall time per simulated second on one core (the best of a few repeats
 * and, for the short runs, of two more passes over the table later on,
 * sampled at the default sim.output_dt as a study's run is, no output
 * written; the error comes from a run of the same steps sampled every
 * millisecond) and the right-hand sides per second.
 *   bench_integrators [--quick]      (make bench runs it)
 * The reference with friction is RK4 at 1e-5 s, checked against CVODE at
 * rtol 1e-10 (an independent method); without friction RK4 at 1e-4 s,
 * checked against RK4 at 5e-5 s. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_dyn.h"
#include "cs_csv.h"
#include "cs_sys.h"
#include "cs_timeseries.h"
#include "cs_sim.h"

/* the load path of one run, every millisecond (RK4 with a longer step:
 * every step) */
typedef struct {
  double (*p)[4]; /* t, xl, yl, zl */
  long n, cap;
} Path;

static int path_sample(void *user, const csModel *m, const csData *d) {
  (void)m;
  Path *p = user;
  if (p->n == p->cap) {
    long cap = p->cap ? 2 * p->cap : 32768;
    void *q = realloc(p->p, (size_t)cap * sizeof *p->p);
    if (!q) return 1;
    p->p = q;
    p->cap = cap;
  }
  p->p[p->n][0] = d->t;
  memcpy(&p->p[p->n++][1], d->y + CS_XL, 3 * sizeof(double));
  return 0;
}

/* the largest distance at the sample times the two paths share (a is the
 * finer one, every millisecond) */
static double path_distance(const Path *a, const Path *b) {
  double w = 0.0;
  long shared = 0;
  for (long i = 0, j = 0; i < a->n && j < b->n;) {
    double ta = a->p[i][0], tb = b->p[j][0];
    if (fabs(ta - tb) < 1e-9) {
      double s = 0.0;
      for (int r = 1; r < 4; r++) s += (a->p[i][r] - b->p[j][r]) * (a->p[i][r] - b->p[j][r]);
      w = fmax(w, sqrt(s));
      shared++;
      i++;
      j++;
    } else if (ta < tb) {
      i++;
    } else {
      j++;
    }
  }
  return shared >= 1000 ? w : INFINITY;
}

typedef struct {
  const char *name;  /* integrator */
  int integ;         /* csIntegrator */
  double setting;    /* rk4: dt; others: rtol (atol = rtol / 10) */
  double hmax;       /* s, largest step of the adaptive ones (0: default) */
  int order;         /* cvode: highest BDF order (0: default 5) */
  double nls;        /* cvode: sim.nls_coef (0: default) */
} Config;

/* the setting of a row: "dt 1e-05 s", "rtol 0.0001, order 2, nls 0.1" */
static void label(const Config *c, char *set, size_t n) {
  char ord[24] = "", nls[24] = "";
  if (c->order > 0) snprintf(ord, sizeof ord, ", order %d", c->order);
  if (c->nls > 0) snprintf(nls, sizeof nls, ", nls %g", c->nls);
  if (c->integ == CS_INTEG_RK4) snprintf(set, n, "dt %g s", c->setting);
  else if (c->hmax > 0) snprintf(set, n, "rtol %g, hmax %g s%s%s", c->setting, c->hmax, ord, nls);
  else snprintf(set, n, "rtol %g%s%s", c->setting, ord, nls);
}

typedef struct {
  csStatus st;
  char why[512];
  double wall;       /* s, best of the repeats */
  long steps, rhs;
} Outcome;

/* run one configuration: the path once (path NULL: not), then repeats for
 * the timing */
static Outcome run(const csModel *base, int friction, const Config *c, Path *path) {
  static csModel m;
  m = *base;
  m.friction = friction;
  m.integrator = c->integ;
  if (c->integ == CS_INTEG_RK4) {
    m.dt = c->setting;
  } else {
    m.rtol = c->setting;
    m.atol = fmax(0.1 * c->setting, 1e-12);
    m.dt = 1e-5;
    if (c->hmax > 0) m.hmax = c->hmax;
    if (c->order > 0) m.max_order = c->order;
    if (c->nls > 0) m.nls_coef = c->nls;
  }
  /* the path once, sampled every millisecond for the error; the timing
   * then at the sampling of a study's run (sim.output_dt of the default
   * crane, 0.01 s, or the next multiple of an RK4 step), which leaves the
   * steps as they were (checked) */
  double out_run = base->output_dt;
  if (c->integ == CS_INTEG_RK4) out_run = ceil(out_run / m.dt - 1e-9) * m.dt;
  m.output_dt = c->integ == CS_INTEG_RK4 ? fmax(1e-3, m.dt) : 1e-3;
  Outcome o = {0};
  csError err;
  csSim *s = NULL;
  for (int pass = path ? 0 : 1; pass < 2; pass++) {
    if (pass == 1) m.output_dt = out_run;
    if ((o.st = cs_model_finalize(&m, &err)) != CS_OK) {
      snprintf(o.why, sizeof o.why, "%s", err.msg);
      return o;
    }
    cs_sim_free(s);
    if (!(s = cs_sim_create(&m))) {
      o.st = CS_ERR_NOMEM;
      return o;
    }
    if (pass == 0) {
      path->n = 0;
      cs_sim_set_state_sampler(s, path_sample, path);
      if ((o.st = cs_sim_run(s, &err)) != CS_OK) {
        snprintf(o.why, sizeof o.why, "%s", err.msg);
        break;
      }
      o.steps = cs_sim_steps(s);
      o.rhs = cs_sim_rhs_calls(s);
      continue;
    }
    o.wall = INFINITY;
    double total = 0.0;
    for (int rep = 0; rep < 5 && (rep == 0 || total < 1.0); rep++) {
      double t0 = cs_wall_clock();
      o.st = cs_sim_run(s, &err);
      double w = cs_wall_clock() - t0;
      total += w;
      o.wall = fmin(o.wall, w);
      if (o.st != CS_OK) {
        snprintf(o.why, sizeof o.why, "%s", err.msg);
        break;
      }
    }
    if (!path) {
      o.steps = cs_sim_steps(s);
      o.rhs = cs_sim_rhs_calls(s);
    }
    if (o.st == CS_OK && (cs_sim_steps(s) != o.steps || cs_sim_rhs_calls(s) != o.rhs)) {
      o.st = CS_ERR_ARG;
      snprintf(o.why, sizeof o.why, "the sampling changed the steps (%ld against %ld)",
               cs_sim_steps(s), o.steps);
    }
  }
  cs_sim_free(s);
  return o;
}

static void row(const char *fr, const Config *c, const Outcome *o, double err,
                const char *note) {
  char set[80];
  label(c, set, sizeof set);
  if (o->st != CS_OK) {
    printf("| %-3s | %-6s | %-11s | failed: %.90s | | | | |\n", fr, c->name, set, o->why);
    return;
  }
  double per = o->wall / 20.0;
  char e[128];
  if (note[0]) snprintf(e, sizeof e, "%s", note);
  else snprintf(e, sizeof e, "%.3g", err);
  printf("| %-3s | %-6s | %-11s | %9ld | %10ld | %10.4g | %9.3g | %11s |\n", fr, c->name, set,
         o->steps, o->rhs, 1e3 * per, o->rhs / o->wall, e);
}

/* the cost of one right-hand side at a state of the default manoeuvre
 * (t = 3 s, slewing): full with and without friction, and the Jacobian's
 * cheaper columns (cs_rhs_cached: q-dot changed, z changed) */
static void rhs_costs(const csModel *base) {
  static csModel m;
  m = *base;
  m.duration = 3.0;
  m.integrator = CS_INTEG_CVODE;
  m.rtol = 1e-7;
  m.atol = 1e-8;
  csError err;
  if (cs_model_finalize(&m, &err) != CS_OK) return;
  csSim *s = cs_sim_create(&m);
  if (!s || cs_sim_run(s, &err) != CS_OK) {
    cs_sim_free(s);
    return;
  }
  csData *d = cs_data_create(&m);
  memcpy(d->drive_offset, cs_sim_data(s)->drive_offset, sizeof d->drive_offset);
  double y[CS_NY], yp[CS_NY], f[CS_NY], best[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
  memcpy(y, cs_sim_data(s)->y, sizeof y);
  const int n = 20000;
  long iters = 0;
  for (int rep = 0; rep < 5; rep++)
    for (int kind = 0; kind < 4; kind++) {
      m.friction = kind != 1;
      memcpy(yp, y, sizeof yp);
      cs_rhs(&m, d, 3.0, y, f);
      double t0 = cs_wall_clock();
      for (int i = 0; i < n; i++) {
        if (kind == 2) yp[CS_NQ + CS_PSI2] = y[CS_NQ + CS_PSI2] + 1e-9 * (i & 1);
        if (kind == 3) yp[2 * CS_NQ] = y[2 * CS_NQ] + 1e-12 * (i & 1);
        if (kind < 2) cs_rhs(&m, d, 3.0, y, f);
        else cs_rhs_cached(&m, d, 3.0, yp, f);
        if (kind == 0) iters += d->fp_iter;
      }
      best[kind] = fmin(best[kind], (cs_wall_clock() - t0) / n);
    }
  printf("one right-hand side at t = 3 s of the default manoeuvre (best of 5 x %d): "
         "%.2f us with friction (%.1f friction-loop iterations), %.2f us without; "
         "Jacobian columns of qdot %.2f us, of z %.2f us\n\n", n, 1e6 * best[0],
         (double)iters / (5.0 * n), 1e6 * best[1], 1e6 * best[2], 1e6 * best[3]);
  cs_data_free(d);
  cs_sim_free(s);
}

int main(int argc, char **argv) {
  int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
  static csModel base;
  cs_model_default(&base);
  base.duration = 20.0;

  static const Config on_cfg[] = {
      {"rk4", CS_INTEG_RK4, 2e-5, 0, 0, 0},
      {"dopri5", CS_INTEG_DOPRI5, 1e-3, 0, 0, 0}, {"dopri5", CS_INTEG_DOPRI5, 1e-5, 0, 0, 0},
      {"dopri5", CS_INTEG_DOPRI5, 1e-7, 0, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-2, 0, 0, 0},   {"cvode", CS_INTEG_CVODE, 1e-3, 0, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-4, 0, 0, 0},   {"cvode", CS_INTEG_CVODE, 3e-5, 0, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-5, 0, 0, 0},   {"cvode", CS_INTEG_CVODE, 1e-5, 0.05, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-6, 0, 0, 0},   {"cvode", CS_INTEG_CVODE, 1e-7, 0, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-8, 0, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-4, 0, 0, 0.1}, {"cvode", CS_INTEG_CVODE, 1e-6, 0, 0, 0.1},
      {"cvode", CS_INTEG_CVODE, 1e-3, 0, 2, 0.1},  {"cvode", CS_INTEG_CVODE, 2e-4, 0, 2, 0.1},
      {"cvode", CS_INTEG_CVODE, 1e-4, 0, 2, 0.1},  {"cvode", CS_INTEG_CVODE, 5e-5, 0, 2, 0.1},
      {"cvode", CS_INTEG_CVODE, 3e-5, 0, 2, 0.1},  {"cvode", CS_INTEG_CVODE, 1e-5, 0, 2, 0.1},
      {"cvode", CS_INTEG_CVODE, 1e-6, 0, 2, 0.1}};
  static const Config off_cfg[] = {
      {"rk4", CS_INTEG_RK4, 4e-3, 0, 0, 0},       {"rk4", CS_INTEG_RK4, 2e-3, 0, 0, 0},
      {"rk4", CS_INTEG_RK4, 1e-3, 0, 0, 0},       {"rk4", CS_INTEG_RK4, 5e-4, 0, 0, 0},
      {"dopri5", CS_INTEG_DOPRI5, 1e-2, 0, 0, 0}, {"dopri5", CS_INTEG_DOPRI5, 1e-3, 0, 0, 0},
      {"dopri5", CS_INTEG_DOPRI5, 1e-4, 0, 0, 0}, {"dopri5", CS_INTEG_DOPRI5, 1e-5, 0, 0, 0},
      {"dopri5", CS_INTEG_DOPRI5, 1e-6, 0, 0, 0}, {"dopri5", CS_INTEG_DOPRI5, 1e-7, 0, 0, 0},
      {"dopri5", CS_INTEG_DOPRI5, 1e-4, 0.05, 0, 0}, {"dopri5", CS_INTEG_DOPRI5, 1e-4, 0.2, 0, 0},
      {"dopri5", CS_INTEG_DOPRI5, 1e-6, 0.2, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-5, 0.05, 0, 0}, {"cvode", CS_INTEG_CVODE, 1e-6, 0.2, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-3, 0, 0, 0},   {"cvode", CS_INTEG_CVODE, 1e-4, 0, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-5, 0, 0, 0},   {"cvode", CS_INTEG_CVODE, 1e-6, 0, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-7, 0, 0, 0},   {"cvode", CS_INTEG_CVODE, 1e-8, 0, 0, 0},
      {"cvode", CS_INTEG_CVODE, 1e-5, 0, 2, 0.1}, {"cvode", CS_INTEG_CVODE, 1e-6, 0, 2, 0.1}};

  printf("accuracy and cost of the integrators, default 20 s manoeuvre, one core\n"
         "(error = largest distance of the load from the reference, sampled "
         "every 1 ms; adaptive integrators: atol = rtol / 10)\n\n");
  rhs_costs(&base);
  printf("| friction | integrator | setting | steps | right-hand sides | ms wall per "
         "simulated s | RHS/s | load error (m) |\n");
  printf("|---|---|---|---:|---:|---:|---:|---:|\n");
  char summary[2][200];
  for (int fr = 1; fr >= 0; fr--) {
    const Config ref_cfg = fr ? (Config){"rk4", CS_INTEG_RK4, 1e-5, 0, 0, 0}
                              : (Config){"rk4", CS_INTEG_RK4, 1e-4, 0, 0, 0};
    const Config chk_cfg = fr ? (Config){"cvode", CS_INTEG_CVODE, 1e-10, 0, 0, 0}
                              : (Config){"rk4", CS_INTEG_RK4, 5e-5, 0, 0, 0};
    Path ref = {0}, chk = {0}, p = {0};
    Outcome o = run(&base, fr, &ref_cfg, &ref);
    if (o.st != CS_OK) {
      fprintf(stderr, "bench: the reference failed: %s\n", o.why);
      return 1;
    }
    Outcome oc = run(&base, fr, &chk_cfg, &chk);
    double conv = oc.st == CS_OK ? path_distance(&ref, &chk) : INFINITY;
    char note[96];
    snprintf(note, sizeof note, "reference (%s %g: %.2g m from it)", chk_cfg.name,
             chk_cfg.setting, conv);
    row(fr ? "on" : "off", &ref_cfg, &o, 0.0, note);
    row(fr ? "on" : "off", &chk_cfg, &oc, conv, "");
    const Config *cfg = fr ? on_cfg : off_cfg;
    int n = fr ? (int)(sizeof on_cfg / sizeof *on_cfg) : (int)(sizeof off_cfg / sizeof *off_cfg);
    double best = INFINITY;
    const Config *bestc = NULL;
    Outcome out[64];
    double err[64];
    if (n > 64) return 1;
    for (int i = 0; i < n; i++) {
      if (quick && fr && cfg[i].integ != CS_INTEG_CVODE) continue; /* the slow ones */
      out[i] = run(&base, fr, &cfg[i], &p);
      err[i] = out[i].st == CS_OK ? path_distance(&ref, &p) : INFINITY;
    }
    /* this machine's speed wanders over seconds: the short runs are timed
     * again in two more passes over the table, and the fastest counts */
    for (int pass = 0; pass < 2; pass++)
      for (int i = 0; i < n; i++) {
        if ((quick && fr && cfg[i].integ != CS_INTEG_CVODE) || out[i].st != CS_OK ||
            out[i].wall > 0.5)
          continue;
        Outcome again = run(&base, fr, &cfg[i], NULL);
        if (again.st != CS_OK || again.steps != out[i].steps) {
          out[i] = again;
          if (again.st == CS_OK) {
            out[i].st = CS_ERR_ARG;
            snprintf(out[i].why, sizeof out[i].why, "a repeated run took other steps");
          }
          continue;
        }
        out[i].wall = fmin(out[i].wall, again.wall);
      }
    for (int i = 0; i < n; i++) {
      if (quick && fr && cfg[i].integ != CS_INTEG_CVODE) continue;
      row(fr ? "on" : "off", &cfg[i], &out[i], err[i], "");
      if (out[i].st == CS_OK && err[i] <= 1e-3 && out[i].wall / 20.0 < best) {
        best = out[i].wall / 20.0;
        bestc = &cfg[i];
      }
    }
    fflush(stdout);
    if (bestc) {
      char set[80];
      label(bestc, set, sizeof set);
      snprintf(summary[fr], sizeof summary[fr],
               "friction %s: the cheapest run within 1 mm of the reference is %s "
               "%s: %.3g ms wall per simulated second", fr ? "on" : "off",
               bestc->name, set, 1e3 * best);
    }
    else
      snprintf(summary[fr], sizeof summary[fr], "friction %s: no run within 1 mm",
               fr ? "on" : "off");
    free(ref.p);
    free(chk.p);
    free(p.p);
  }
  printf("\n%s\n%s\n", summary[1], summary[0]);
  return 0;
}
