/* friction.c - LuGre element and the normal forces of the joint faces. */
#include "cs_friction.h"

#include <math.h>

/* exp(-e), 0 where it is 0 in doubles (e >= 746: below half the least
 * subnormal) without the library's underflow path, which costs more than
 * exp itself (measured: 10 % of a spring-pull fit's time, where |v| / v_s
 * reaches 600 in the slips); NaN stays NaN */
static inline double exp_neg(double e) { return e >= 746.0 ? 0.0 : exp(-e); }

double cs_lugre_g(const csLuGre *p, double v) {
  double r = v / p->v_s;
  return p->mu_k + (p->mu_s - p->mu_k) * exp_neg(r * r);
}

double cs_lugre_eval(const csLuGre *p, int sigma1_law, double v_d, double v,
                     double z, double *zdot) {
  double g = cs_lugre_g(p, v);
  if (!(g > 0.0)) { /* no dry friction at all: only the viscous part */
    *zdot = 0.0;
    return p->sigma2 * v;
  }
  double zd = v - p->sigma0 * fabs(v) * z / g;
  double s1 = p->sigma1;
  if (sigma1_law == CS_SIGMA1_EXPONENTIAL) {
    double r = v / v_d;
    s1 *= exp_neg(r * r);
  }
  *zdot = zd;
  return p->sigma0 * z + s1 * zd + p->sigma2 * v;
}

double cs_lugre_steady(const csLuGre *p, double v) {
  double s = v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
  return cs_lugre_g(p, v) * s + p->sigma2 * v;
}

void cs_friction_revolute(const csModel *m, int p, const double f[3],
                          const double n[3], double normal[3]) {
  double a = m->ja[p];
  double fnx = n[0] / a, fny = n[1] / a;
  double ax = 0.5 * f[0] - fny, ay = 0.5 * f[1] + fnx; /* face A */
  double bx = 0.5 * f[0] + fny, by = 0.5 * f[1] - fnx; /* face B */
  normal[0] = sqrt(ax * ax + ay * ay); /* (no overflow at forces < 1e150 N) */
  normal[1] = sqrt(bx * bx + by * by);
  normal[2] = fabs(f[2]);
}

double cs_friction_pads(const csModel *m, double z5, const double f[3],
                        const double n[3], double pad[8]) {
  double lo = m->l4 - fabs(z5); /* overlap of telescope and jib */
  double nax = n[0] + 0.5 * f[1] * lo;
  double nay = n[1] - 0.5 * f[0] * lo;
  double naz = n[2];
  double fnx = 0.5 * nax / lo, fny = 0.5 * nay / lo;
  double rr = m->pad_x * m->pad_x + m->pad_y * m->pad_y;
  double fzx = 0.5 * m->pad_y / rr * naz; /* symmetric form, see MODEL.md */
  double fzy = 0.5 * m->pad_x / rr * naz;
  double qx = 0.25 * f[0], qy = 0.25 * f[1];
  pad[0] = fabs(qx - fny + fzx);
  pad[1] = fabs(qy + fnx + fzy);
  pad[2] = fabs(qx - fny - fzx);
  pad[3] = fabs(qy + fnx - fzy);
  pad[4] = fabs(qx + fny + fzx);
  pad[5] = fabs(qy - fnx + fzy);
  pad[6] = fabs(qx + fny - fzx);
  pad[7] = fabs(qy - fnx - fzy);
  double s = 0.0;
  for (int i = 0; i < 8; i++) s += pad[i];
  return s;
}
