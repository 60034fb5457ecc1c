/* cs_dyn.h - the equations of motion A qddot = e + f_s + t_dr - s_f, the
 * friction loop, the total energy and the initial states.
 *
 * cs_rhs() follows the CVODE convention: it returns 0 on success, > 0 for a
 * recoverable problem (the friction loop did not converge: a smaller step
 * may help) and < 0 for a fatal one (A not positive definite, a non-finite
 * value).  It never allocates. */
#ifndef CS_DYN_H
#define CS_DYN_H

#include <stddef.h>

#include "cs_data.h"

enum { CS_RHS_OK = 0, CS_RHS_FRICTION = 1, CS_RHS_NOT_SPD = -1,
       CS_RHS_NONFINITE = -2 };

/* kinematics and applied forces (supports, rope, drives) at (t, q, qd) */
void cs_forces(const csModel *m, csData *d, double t, const double *q,
               const double *qd);

/* ydot = f(t, y); fills every result field of d for this state */
int cs_rhs(const csModel *m, csData *d, double t, const double *y,
           double *ydot);

/* a sentence on what failed in a right-hand side that returned rc != 0 at
 * (t, y), read from the fields it left in d: the friction loop (the joint,
 * its face, normal force and mu), a support, the rope, and the state */
void cs_rhs_describe(const csModel *m, const csData *d, double t, const double *y, int rc,
                     char *buf, size_t n);

/* the same numbers as cs_rhs(), cheaper when y shares t and q with the
 * last cs_rhs() or cs_rhs_cached() call: then the position kinematics, A,
 * its factor and the reactions' gains are reused, and when qdot is the
 * same too only the friction loop runs again (the Jacobian's columns use
 * it); any other y is a full cs_rhs(). */
int cs_rhs_cached(const csModel *m, csData *d, double t, const double *y,
                  double *ydot);

/* total mechanical energy of state y: kinetic, gravity, supports, rope and
 * drive springs (about the current reference); bristles left out.  d must
 * describe y: call cs_forces() or cs_rhs() at y first. */
double cs_energy(const csModel *m, const csData *d, const double *y);

/* generalised static force (gravity, supports, rope, drives) at q with zero
 * velocities at t; out has CS_NQ entries */
void cs_static_residual(const csModel *m, csData *d, double t, const double *q,
                        double *out);

/* set d->t = 0 and d->y, d->drive_offset to the start that m->initial asks:
 * the static equilibrium (drives preloaded to hold their references) or the
 * unloaded state of MODEL.md */
csStatus cs_initial_state(const csModel *m, csData *d, csError *err);

#endif
