/* model.c - the embedded default crane of MODEL.md and derived quantities. */
#include "cs_data.h"
#include "cs_drive.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_math.h"

static const double DEG = CS_PI / 180.0;

static void lugre_default(csLuGre *l) {
  l->sigma0 = 1e5;
  l->sigma1 = 316.0;
  l->sigma2 = 0.4;
  l->mu_s = 0.15;
  l->mu_k = 0.10;
  l->v_s = 0.01;
}

/* the chain, the load and the supports of MODEL.md's crane */
static void default_structure(csModel *m) {
  /* links: mass, centre, principal inertias about the centre */
  m->link[0] = (csLink){9000, {-1.5, 0, -0.6}, {5400, 28080, 31320}};
  m->link[1] = (csLink){500, {0, 0, 1.2}, {250, 250, 60}};
  m->link[2] = (csLink){450, {2.1, 0, 0}, {20, 661.5, 661.5}};
  m->link[3] = (csLink){350, {0, 1.8, 0}, {378, 15, 378}};
  m->link[4] = (csLink){200, {0, 0, 1.7}, {192.7, 192.7, 5}};
  m->l2 = 2.4;
  m->alpha2 = 80.0 * DEG;
  m->l3 = 4.2;
  m->l4 = 3.6;
  m->rp[0] = 0; m->rp[1] = 0; m->rp[2] = 3.4;

  /* load on an elastic rope */
  m->load_mass = 1000;
  m->rope_l0 = 3.0;
  m->rope_stiff = 2e6;
  m->rope_damp = 2e3;

  /* four wheels (+y first) and two outriggers */
  static const double E[CS_NS][3] = {{1.2, 1.0, -1.5},  {1.2, -1.0, -1.5},
                                     {-3.3, 1.0, -1.5}, {-3.3, -1.0, -1.5},
                                     {0, 2.3, -1.5},    {0, -2.3, -1.5}};
  for (int i = 0; i < CS_NS; i++) {
    csSupport *s = &m->support[i];
    int outrigger = i >= 4;
    memcpy(s->r, E[i], sizeof s->r);
    s->stiff[0] = s->stiff[1] = outrigger ? 1e6 : 4e5;
    s->stiff[2] = outrigger ? 4e6 : 8e5;
    s->damp[0] = s->damp[1] = s->damp[2] = outrigger ? 2e4 : 5e3;
  }
}

/* the drives, the default manoeuvre and the joints' friction geometry */
static void default_drives(csModel *m) {
  /* drives and the default manoeuvre: slew 90 deg, raise the boom 10 deg,
   * extend the telescope 1 m, all from t = 1 s over 8 s */
  static const double sdr[CS_ND] = {2e6, 2e7, 1e7, 5e6};
  static const double ddr[CS_ND] = {2e4, 1e5, 5e4, 2e4};
  static const double q0[CS_ND] = {0.0, -60.0 * DEG, -30.0 * DEG, 1.5};
  static const double dq[CS_ND] = {90.0 * DEG, -10.0 * DEG, 0.0, 1.0};
  for (int j = 0; j < CS_ND; j++) {
    m->drive[j].stiff = sdr[j];
    m->drive[j].damp = ddr[j];
    csProfile *r = &m->drive[j].ref;
    r->q0 = q0[j];
    r->move[0] = (csMove){CS_MOVE_QUINTIC, 1.0, 8.0, dq[j], 0.25};
    for (int k = 1; k < CS_MAX_MOVES; k++)
      r->move[k] = (csMove){CS_MOVE_NONE, 0.0, 0.0, 0.0, 0.25};
    r->shaper = (csShaper){.kind = CS_SHAPER_NONE, .frequency = 0.0, .damping = 0.0, .vtol = 0.05};
    r->spline = (csSpline){.n = 0, .t0 = 1.0, .duration = 8.0, .delta = 0.0};
    for (int k = 0; k < CS_SPLINE_MAX; k++) r->spline.c[k] = 1.0;
  }

  /* joint geometry */
  static const double ja[3] = {1.0, 0.40, 0.30}, jd[3] = {0.30, 0.08, 0.07},
                      jc[3] = {0.50, 0.12, 0.10};
  for (int j = 0; j < 3; j++) {
    m->ja[j] = ja[j];
    m->jdA[j] = m->jdB[j] = jd[j];
    m->jdC[j] = jc[j];
  }
  m->pad_x = 0.12;
  m->pad_y = 0.10;
}

/* friction, numerics, metrics and the rig */
static void default_settings(csModel *m) {
  /* friction */
  m->friction = 1;
  for (int f = 0; f < CS_NF; f++) lugre_default(&m->face[f]);
  m->thrust_face = CS_THRUST_UNIFORM;
  m->sigma1_law = CS_SIGMA1_CONSTANT;
  m->v_d = 0.01;
  m->fp_tol = 1e-10;
  m->fp_maxit = 50;

  /* simulation */
  m->gravity = 9.81;
  m->duration = 20.0;
  m->dt = 1e-5;
  m->output_dt = 0.01;
  /* the default run: CVODE within about 0.01 mm of the converged load path
   * on the default manoeuvre (docs/benchmarks.md); the paper's RK4 at dt is
   * one setting away (sim.integrator = rk4, studies/paper.ini) */
  m->integrator = CS_INTEG_CVODE;
  m->rtol = 1e-5;
  m->atol = 1e-7;
  m->hmax = 0.01;
  m->max_steps = 50000000;
  m->max_order = 5;
  m->nls_coef = 0.01;
  m->initial = CS_INIT_EQUILIBRIUM;

  /* metrics */
  m->residual_window = 5.0;
  m->settle_threshold = 0.5 * DEG;
  m->sway_limit = 30.0 * DEG;
  m->use_target = 0;

  /* the rig of Canudas de Wit et al. (1995) */
  m->rig.mass = 1.0;
  m->rig.lugre = (csLuGre){1e5, sqrt(1e5), 0.4, 1.5, 1.0, 0.001};
  m->rig.spring = 2.0;
  m->rig.pull_speed = 0.1;
  m->rig.dt = 1e-5;
  m->rig.integrator = CS_RIG_RK8PD;
  m->rig.rtol = 1e-10;
  m->rig.atol = 1e-10;
}

void cs_model_default(csModel *m) {
  memset(m, 0, sizeof *m);
  default_structure(m);
  default_drives(m);
  default_settings(m);
}

/* pseudo-inertia H = [[J, m c], [m c^T, m]], J = 1/2 tr(I_O) 1 - I_O */
static void pseudo_inertia(const csLink *L, double H[4][4]) {
  double IO[3][3], c2 = 0.0;
  for (int i = 0; i < 3; i++) c2 += L->c[i] * L->c[i];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      IO[i][j] = (i == j ? L->inertia[i] + L->mass * c2 : 0.0) -
                 L->mass * L->c[i] * L->c[j];
  double tr = IO[0][0] + IO[1][1] + IO[2][2];
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) H[i][j] = (i == j ? 0.5 * tr : 0.0) - IO[i][j];
    H[i][3] = H[3][i] = L->mass * L->c[i];
  }
  H[3][3] = L->mass;
}

static const char *const FACE_NAMES[CS_NF] = {"j2A", "j2B", "j2C", "j3A", "j3B",
                                              "j3C", "j4A", "j4B", "j4C", "j5"};

static const char *const COORD_NAMES[CS_NQ] = {
    "x1", "y1", "z1", "psi1", "theta1", "phi1", "psi2",
    "psi3", "psi4", "z5", "xl", "yl", "zl"};

const char *cs_face_name(int f) {
  return f >= 0 && f < CS_NF ? FACE_NAMES[f] : "?";
}

const char *cs_coord_name(int i) {
  return i >= 0 && i < CS_NQ ? COORD_NAMES[i] : "?";
}

/* consistency the per-parameter bounds cannot see */
static csStatus check_model(const csModel *m, csError *err) {
  /* mu_s < mu_k (F_s < F_c on the rig) is accepted: a rising Stribeck
   * curve is still a curve (g > 0), and a fit's search may cross it */
  for (int j = 0; j < 3; j++)
    if (!(m->jdC[j] > m->jdB[j]))
      return cs_error_set(err, CS_ERR_INVALID, j == 0 ? "joint2.dC" : j == 1 ? "joint3.dC" : "joint4.dC",
                          "joint %d: thrust face outer diameter d_C = %g must "
                          "exceed d_B = %g", j + 2, m->jdC[j], m->jdB[j]);
  /* the telescope reference must stay inside its guide (0, l4) */
  const csProfile *tz = &m->drive[3].ref;
  double zmax = tz->q0, zmin = tz->q0;
  if (tz->ntable > 0) {
    zmax = zmin = tz->table[1];
    for (int k = 0; k < tz->ntable; k++) {
      zmax = fmax(zmax, tz->table[3 * k + 1]);
      zmin = fmin(zmin, tz->table[3 * k + 1]);
    }
  } else {
    for (int k = 0; k < CS_MAX_MOVES; k++)
      if (tz->move[k].kind != CS_MOVE_NONE) {
        if (tz->move[k].delta > 0) zmax += tz->move[k].delta;
        else zmin += tz->move[k].delta;
      }
    if (tz->spline.n > 0) {
      if (tz->spline.delta > 0) zmax += tz->spline.delta;
      else zmin += tz->spline.delta;
    }
  }
  if (!(zmax < m->l4) || !(zmin > 0.0))
    return cs_error_set(err, CS_ERR_INVALID, "drive5.delta",
                        "the telescope reference reaches z5 = %g m, outside "
                        "its guide (0, l4 = %g m)", zmax >= m->l4 ? zmax : zmin,
                        m->l4);
  for (int j = 0; j < CS_ND; j++)
    for (int k = 0; k < CS_MAX_MOVES; k++) {
      const csMove *mv = &m->drive[j].ref.move[k];
      if (mv->kind == CS_MOVE_TRAPEZOID && !(mv->ramp > 0.0 && mv->ramp <= 0.5))
        return cs_error_set(err, CS_ERR_INVALID, "drive.ramp",
                            "drive %d move %d: a trapezoid needs 0 < ramp <= 0.5"
                            " (it is %g)", j + 2, k + 1, mv->ramp);
    }
  for (int j = 0; j < CS_ND; j++) {
    const csSpline *sp = &m->drive[j].ref.spline;
    double sc = 0.0;
    for (int k = 0; k < sp->n; k++) sc += sp->c[k];
    if (sp->n > 0 && !(sc > 0.0)) {
      char key[32]; /* the error names a registry key, as every model error does */
      snprintf(key, sizeof key, "drive%d.spline.n", j + 2);
      return cs_error_set(err, CS_ERR_INVALID, key,
                          "drive%d.spline: the weights spline.c1 ... c%d add up "
                          "to 0: the spline move has no shape", j + 2, sp->n);
    }
  }
  double ratio = m->output_dt / m->dt;
  if (m->integrator == CS_INTEG_RK4 &&
      (fabs(ratio - floor(ratio + 0.5)) > 1e-6 * ratio || ratio < 0.5))
    return cs_error_set(err, CS_ERR_INVALID, "sim.output_dt",
                        "sim.output_dt = %g s is not a whole multiple of "
                        "sim.dt = %g s", m->output_dt, m->dt);
  return CS_OK;
}

csStatus cs_model_finalize(csModel *m, csError *err) {
  csStatus s = check_model(m, err);
  if (s != CS_OK) return s;
  /* derived quantities */
  m->total_mass = m->load_mass;
  for (int p = 0; p < CS_NL; p++) {
    pseudo_inertia(&m->link[p], m->H[p]);
    m->total_mass += m->link[p].mass;
  }
  double factor = m->thrust_face == CS_THRUST_PRINTED ? 0.5 : 1.0 / 3.0;
  for (int j = 0; j < 3; j++) {
    double b = m->jdB[j], c = m->jdC[j];
    m->thrust_k[j] = factor * (c * c * c - b * b * b) / (c * c - b * b);
    m->face_r[3 * j + 0] = 0.5 * m->jdA[j];
    m->face_r[3 * j + 1] = 0.5 * m->jdB[j];
    m->face_r[3 * j + 2] = m->thrust_k[j];
  }
  m->face_r[CS_F5] = 1.0;
  /* the shapers' impulses, at the frequency given or the pendulum's */
  for (int j = 0; j < CS_ND; j++) {
    csShaper *sh = &m->drive[j].ref.shaper;
    double f = sh->frequency > 0.0 ? sh->frequency : cs_pendulum_frequency(m);
    sh->nimp = cs_shaper_impulses(sh->kind, f, sh->damping, sh->vtol, sh->imp_t, sh->imp_a);
  }
  return CS_OK;
}

double cs_pendulum_frequency(const csModel *m) {
  double L = m->rope_l0 + m->load_mass * m->gravity / m->rope_stiff;
  return sqrt(m->gravity / L) / (2.0 * CS_PI);
}

void cs_model_copy(csModel *dst, const csModel *src) {
  *dst = *src;
  for (int j = 0; j < CS_ND; j++) dst->table_own[j] = NULL;
}

void cs_model_release(csModel *m) {
  for (int j = 0; j < CS_ND; j++) {
    if (m->table_own[j]) {
      free(m->table_own[j]);
      m->drive[j].ref.table = NULL;
      m->drive[j].ref.ntable = 0;
    }
    m->table_own[j] = NULL;
  }
}

csStatus cs_model_set_table(csModel *m, int j, const double *t, const double *q,
                            int n, csError *err) {
  if (n < 2) return cs_error_set(err, CS_ERR_INVALID, "", "a table needs at least 2 points");
  if (n > CS_TABLE_MAX) return cs_error_set(err, CS_ERR_INVALID, "", "more than %d points", CS_TABLE_MAX);
  for (int k = 0; k < n; k++)
    if (!isfinite(t[k]) || !isfinite(q[k]) || (k > 0 && !(t[k] > t[k - 1])))
      return cs_error_set(err, CS_ERR_INVALID, "", "times must increase (%g after %g)", t[k],
                          k > 0 ? t[k - 1] : t[k]);
  for (int k = 0; k + 1 < n; k++) /* a table too steep for doubles: its rates overflow */
    if (!isfinite((q[k + 1] - q[k]) / (t[k + 1] - t[k])))
      return cs_error_set(err, CS_ERR_INVALID, "", "the rate between t = %g s and t = %g s is not finite (a step of %g in %g s)",
                          t[k], t[k + 1], q[k + 1] - q[k], t[k + 1] - t[k]);
  double *tab = malloc(sizeof(double) * 3 * (size_t)n);
  if (!tab) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  for (int k = 0; k < n; k++) {
    tab[3 * k] = t[k];
    tab[3 * k + 1] = q[k];
  }
  cs_drive_table_slopes(n, tab);

  free(m->table_own[j]);
  m->table_own[j] = tab;
  m->drive[j].ref.table = tab;
  m->drive[j].ref.ntable = n;
  return CS_OK;
}

csData *cs_data_create(const csModel *m) {
  (void)m;
  return calloc(1, sizeof(csData));
}

void cs_data_free(csData *d) { free(d); }
