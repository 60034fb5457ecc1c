/* metrics.c - sway, peaks, integrals and margins along a simulation. */
#include "cs_metrics.h"

#include <math.h>
#include <string.h>

#include "cs_drive.h"

double cs_metrics_sway(const csData *d) {
  double dx = d->tip[0] - d->y[CS_XL], dy = d->tip[1] - d->y[CS_YL],
         dz = d->tip[2] - d->y[CS_ZL];
  return atan2(sqrt(dx * dx + dy * dy), dz);
}

/* ---- peaks: time and width at half height -------------------------------- */

static void peak_init(csPeak *p) {
  memset(p, 0, sizeof *p);
  p->peak = -INFINITY;
}

/* t where the segment (t0, v0) - (t1, v1) crosses h */
static double crossing(double t0, double v0, double t1, double v1, double h) {
  return v0 == v1 ? t1 : t0 + (t1 - t0) * (v0 - h) / (v0 - v1);
}

/* the topmost stack entry below h, -1 if none (values increase upwards) */
static int stack_below(const csPeak *p, double h) {
  int lo = 0, hi = p->n; /* the first entry >= h */
  while (lo < hi) {
    int mid = (lo + hi) / 2;
    if (p->st_v[mid] < h) lo = mid + 1;
    else hi = mid;
  }
  return lo - 1;
}

static void peak_update(csPeak *p, double t, double v) {
  if (!(v == v)) return;
  int first = p->peak == -INFINITY;
  if (first || v > p->peak) {
    p->peak = v;
    p->t_peak = t;
    double h = 0.5 * v;
    int i = stack_below(p, h);
    if (i < 0) { /* never below half: from the start */
      p->left = p->n > 0 ? p->st_t[0] : t;
    } else if (p->st_t[i] == p->t_prev) { /* the last sample: its successor is this one */
      p->left = crossing(p->st_t[i], p->st_v[i], t, v, h);
    } else {
      p->left = crossing(p->st_t[i], p->st_v[i], p->nx_t[i], p->nx_v[i], h);
    }
    p->right = t;
    p->open = 1;
  } else if (p->open) {
    if (v >= 0.5 * p->peak) {
      p->right = t;
    } else {
      p->right = crossing(p->t_prev, p->v_prev, t, v, 0.5 * p->peak);
      p->open = 0;
    }
  }
  /* the stack of samples below every later one */
  if (p->n > 0 && p->st_t[p->n - 1] == p->t_prev) {
    p->nx_t[p->n - 1] = t;
    p->nx_v[p->n - 1] = v;
  }
  while (p->n > 0 && p->st_v[p->n - 1] >= v) p->n--;
  if (p->n == CS_PEAK_STACK) { /* full: keep every other entry and the top */
    int k = 0;
    for (int i = 0; i < p->n - 1; i += 2, k++) {
      p->st_t[k] = p->st_t[i], p->st_v[k] = p->st_v[i];
      p->nx_t[k] = p->nx_t[i], p->nx_v[k] = p->nx_v[i];
    }
    p->st_t[k] = p->st_t[p->n - 1], p->st_v[k] = p->st_v[p->n - 1];
    p->nx_t[k] = p->nx_t[p->n - 1], p->nx_v[k] = p->nx_v[p->n - 1];
    p->n = k + 1;
  }
  p->st_t[p->n] = p->nx_t[p->n] = t;
  p->st_v[p->n] = p->nx_v[p->n] = v;
  p->n++;
  /* entries below half the peak other than the topmost are never needed */
  int i = stack_below(p, 0.5 * p->peak);
  if (i > 0) {
    memmove(p->st_t, p->st_t + i, sizeof(double) * (size_t)(p->n - i));
    memmove(p->st_v, p->st_v + i, sizeof(double) * (size_t)(p->n - i));
    memmove(p->nx_t, p->nx_t + i, sizeof(double) * (size_t)(p->n - i));
    memmove(p->nx_v, p->nx_v + i, sizeof(double) * (size_t)(p->n - i));
    p->n -= i;
  }
  p->t_prev = t;
  p->v_prev = v;
}

double cs_peak_length(const csPeak *p) {
  return p->peak == -INFINITY ? 0.0 : p->right - p->left;
}

/* ---- the tipping margin ------------------------------------------------------ */

/* the convex hull of the supports' points in the chassis' x-y plane,
 * counter-clockwise (gift wrapping; six points) */
static void support_hull(csMetrics *mt, const csModel *m) {
  int start = 0, n = 0;
  for (int i = 1; i < CS_NS; i++)
    if (m->support[i].r[0] < m->support[start].r[0] ||
        (m->support[i].r[0] == m->support[start].r[0] && m->support[i].r[1] < m->support[start].r[1]))
      start = i;
  int cur = start;
  do {
    mt->hull[n][0] = m->support[cur].r[0];
    mt->hull[n][1] = m->support[cur].r[1];
    n++;
    int next = (cur + 1) % CS_NS;
    for (int i = 0; i < CS_NS; i++) {
      double ax = m->support[next].r[0] - m->support[cur].r[0], ay = m->support[next].r[1] - m->support[cur].r[1];
      double bx = m->support[i].r[0] - m->support[cur].r[0], by = m->support[i].r[1] - m->support[cur].r[1];
      double cr = ax * by - ay * bx;
      /* i is to the right of cur -> next, or farther on the same line */
      if (cr < 0 || (cr == 0 && bx * bx + by * by > ax * ax + ay * ay)) next = i;
    }
    cur = next;
  } while (cur != start && n < CS_NS);
  mt->nhull = n;
}

/* the signed distance of the centre of pressure of the vertical support
 * forces inside the support polygon (-inf when they do not push up) */
static double tip_distance(const csMetrics *mt, const csModel *m, const csData *d) {
  double f = 0, fx = 0, fy = 0;
  for (int i = 0; i < CS_NS; i++) {
    f += d->support_force[i][2];
    fx += d->support_force[i][2] * m->support[i].r[0];
    fy += d->support_force[i][2] * m->support[i].r[1];
  }
  if (!(f > 0) || mt->nhull < 3) return -INFINITY;
  double cx = fx / f, cy = fy / f, dist = INFINITY;
  for (int k = 0; k < mt->nhull; k++) {
    const double *a = mt->hull[k], *b = mt->hull[(k + 1) % mt->nhull];
    double ex = b[0] - a[0], ey = b[1] - a[1], len = sqrt(ex * ex + ey * ey);
    if (len > 0) dist = fmin(dist, (ex * (cy - a[1]) - ey * (cx - a[0])) / len);
  }
  return dist;
}

void cs_metrics_init(csMetrics *mt, const csModel *m) {
  memset(mt, 0, sizeof *mt);
  for (int k = 0; k < CS_NPEAK; k++) peak_init(&mt->pk[k]);
  support_hull(mt, m);
  mt->tip_margin = INFINITY;
  mt->sway_limit = m->sway_limit;
  mt->residual_window = m->residual_window;
  mt->fsz_min = INFINITY;
  mt->target_error = NAN;
  for (int j = 0; j < CS_ND; j++)
    mt->t_drive_end = fmax(mt->t_drive_end, cs_drive_end(&m->drive[j].ref));
  mt->t_last_above = -INFINITY;
}

void cs_metrics_update(csMetrics *mt, const csModel *m, const csData *d,
                       double w) {
  double sway = cs_metrics_sway(d), t = d->t;
  if (sway > mt->max_sway || mt->samples == 0) {
    mt->max_sway = sway;
    mt->t_max_sway = t;
  }
  if (t >= mt->t_drive_end && t <= mt->t_drive_end + m->residual_window) {
    mt->residual_sway = fmax(mt->residual_sway, sway);
    /* the rope's angle split along the boom's azimuth (chassis yaw + slew)
     * and across it */
    double az = d->y[CS_PSI1] + d->y[CS_PSI2], dx = d->y[CS_XL] - d->tip[0], dy = d->y[CS_YL] - d->tip[1],
           dz = d->tip[2] - d->y[CS_ZL];
    double rad = dx * cos(az) + dy * sin(az), tan_ = dy * cos(az) - dx * sin(az);
    mt->residual_radial = fmax(mt->residual_radial, fabs(atan2(rad, dz)));
    mt->residual_tangential = fmax(mt->residual_tangential, fabs(atan2(tan_, dz)));
  }
  if (sway >= m->settle_threshold) mt->t_last_above = t;
  for (int j = 0; j < CS_ND; j++) {
    mt->tdr_peak[j] = fmax(mt->tdr_peak[j], fabs(d->tdr[j]));
    mt->tdr_sq[j] += w * d->tdr[j] * d->tdr[j];
    mt->sf_peak[j] = fmax(mt->sf_peak[j], fabs(d->sf[j]));
    mt->friction_work[j] += w * d->sf[j] * d->y[CS_NQ + CS_PSI2 + j];
  }
  mt->rope_peak = fmax(mt->rope_peak, d->rope_tension);
  peak_update(&mt->pk[CS_PK_SWAY], t, sway);
  for (int j = 0; j < CS_ND; j++) {
    peak_update(&mt->pk[CS_PK_TDR + j], t, fabs(d->tdr[j]));
    peak_update(&mt->pk[CS_PK_SF + j], t, fabs(d->sf[j]));
  }
  peak_update(&mt->pk[CS_PK_ROPE], t, d->rope_tension);
  mt->tip_margin = fmin(mt->tip_margin, tip_distance(mt, m, d));
  if (d->rope_tension <= 0.0) mt->slack_time += w;
  for (int i = 0; i < CS_NS; i++)
    if (d->support_force[i][2] < mt->fsz_min) {
      mt->fsz_min = d->support_force[i][2];
      mt->fsz_min_support = i + 1;
      mt->t_fsz_min = t;
    }
  double th = d->y[CS_THETA1], ph = d->y[CS_PHI1];
  mt->max_tilt = fmax(mt->max_tilt, sqrt(th * th + ph * ph));
  mt->sway_end = sway;
  mt->tilt_end = sqrt(th * th + ph * ph);
  memcpy(mt->final_load, d->y + CS_XL, sizeof mt->final_load);
  if (m->use_target) {
    double e = 0.0;
    for (int r = 0; r < 3; r++) e += (d->y[CS_XL + r] - m->target[r]) * (d->y[CS_XL + r] - m->target[r]);
    mt->target_error = sqrt(e);
  }
  mt->t_end = t;
  mt->time += w;
  mt->samples++;
}

#define INFO_(name, unit, kind, desc, value) {#name, unit, desc, CS_MK_##kind},
static const csMetricInfo INFO[CS_METRIC_COUNT] = {CS_METRIC_LIST(INFO_)};
#undef INFO_

const csMetricInfo *cs_metric_info(int i) {
  return i >= 0 && i < CS_METRIC_COUNT ? &INFO[i] : NULL;
}

int cs_metric_find(const char *name) {
  for (int i = 0; i < CS_METRIC_COUNT; i++)
    if (strcmp(INFO[i].name, name) == 0) return i;
  return -1;
}

double cs_metric_value(const csMetrics *mt, int i) {
  double T = mt->time > 0 ? mt->time : 1.0;
  (void)T;
#define VALUE_(name, unit, kind, desc, value) \
  case CS_METRIC_##name: return (value);
  switch (i) {
    CS_METRIC_LIST(VALUE_)
    default: return NAN;
  }
#undef VALUE_
}
