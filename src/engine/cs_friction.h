/* cs_friction.h - the LuGre friction element and the joint friction models
 * of the paper (Fig. 2a revolute joint, Fig. 2b prismatic joint).
 *
 * LuGre, for a dimensionless friction coefficient (Canudas de Wit et al. 1995):
 *   zdot = v - sigma0 |v| z / g(v),  g(v) = mu_k + (mu_s - mu_k) exp(-(v/v_s)^2)
 *   mu   = sigma0 z + sigma1(v) zdot + sigma2 v
 * sigma1(v) = sigma1 (constant) or sigma1 exp(-(v/v_d)^2).  With a normal
 * force of 1 N the same element is the force law of the single-mass rig. */
#ifndef CS_FRICTION_H
#define CS_FRICTION_H

#include "cs_model.h"

/* Stribeck curve g(v) */
double cs_lugre_g(const csLuGre *p, double v);

/* the largest value of g: mu_s for the usual falling curve, mu_k for a
 * rising one (mu_s < mu_k is accepted: g stays positive, and a fit may
 * pass through it); the bristle state's bound is this over sigma0 */
static inline double cs_lugre_gmax(const csLuGre *p) { return p->mu_s > p->mu_k ? p->mu_s : p->mu_k; }

/* friction coefficient at sliding velocity v and bristle state z; the
 * bristle rate goes to *zdot */
double cs_lugre_eval(const csLuGre *p, int sigma1_law, double v_d, double v,
                     double z, double *zdot);

/* steady-state coefficient at constant v: g(v) sgn(v) + sigma2 v */
double cs_lugre_steady(const csLuGre *p, double v);

/* normal forces of faces A, B (radial bearings) and C (thrust face) of
 * revolute joint p (0 = joint 2) from its reaction f, n (frame p) */
void cs_friction_revolute(const csModel *m, int p, const double f[3],
                          const double n[3], double normal[3]);

/* the eight pad forces of the prismatic joint at extension z5 from its
 * reaction f, n (telescope frame); returns their sum */
double cs_friction_pads(const csModel *m, double z5, const double f[3],
                        const double n[3], double pad[8]);

#endif
