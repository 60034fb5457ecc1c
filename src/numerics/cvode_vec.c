/* cvode_vec.c - the serial vector kernels CVODE spends its own time in.
 * Debian's SUNDIALS is compiled without optimisation: its kernels keep
 * every partial sum in memory, and its vector operations took a fifth of
 * CVODE's time on the crane's 36 states.  These are compiled here instead,
 * with the same operations in the same order and the same special cases
 * (so the same numbers to the bit: nvector_serial.c picks, say, c (x + y)
 * over a x + b y when a = b, and the roundings differ); the vectors stay
 * SUNDIALS' serial ones.  cs_cvode_vec_ops() installs them on a vector,
 * and CVODE's vectors, clones of it, inherit them. */
#include "cvode_impl.h"

#include <math.h>

#define LEN(v) NV_LENGTH_S(v)
#define DATA(v) NV_DATA_S(v)

/* sum of (x_i w_i)^2 */
static sunrealtype vec_wsqrsum(N_Vector xv, N_Vector wv) {
  const double *x = DATA(xv), *w = DATA(wv);
  sunindextype n = LEN(xv);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; i++) {
    double p = x[i] * w[i];
    sum += p * p;
  }
  return sum;
}

static sunrealtype vec_wrmsnorm(N_Vector x, N_Vector w) {
  return sqrt(vec_wsqrsum(x, w) / LEN(x));
}

/* y <- a x + y, with SUNDIALS' cases a = 1, -1 */
static void axpy(double a, N_Vector xv, N_Vector yv) {
  const double *x = DATA(xv);
  double *y = DATA(yv);
  sunindextype n = LEN(xv);
  if (a == 1.0)
    for (sunindextype i = 0; i < n; i++) y[i] += x[i];
  else if (a == -1.0)
    for (sunindextype i = 0; i < n; i++) y[i] -= x[i];
  else
    for (sunindextype i = 0; i < n; i++) y[i] += a * x[i];
}

/* z = a x + s y for s = +1 or -1 */
static void lin(double a, N_Vector xv, double s, N_Vector yv, N_Vector zv) {
  const double *x = DATA(xv), *y = DATA(yv);
  double *z = DATA(zv);
  sunindextype n = LEN(xv);
  if (s > 0)
    for (sunindextype i = 0; i < n; i++) z[i] = a * x[i] + y[i];
  else
    for (sunindextype i = 0; i < n; i++) z[i] = a * x[i] - y[i];
}

/* z = c (x + s y) for s = +1 or -1 */
static void scale_sum(double c, N_Vector xv, double s, N_Vector yv, N_Vector zv) {
  const double *x = DATA(xv), *y = DATA(yv);
  double *z = DATA(zv);
  sunindextype n = LEN(xv);
  if (s > 0)
    for (sunindextype i = 0; i < n; i++) z[i] = c * (x[i] + y[i]);
  else
    for (sunindextype i = 0; i < n; i++) z[i] = c * (x[i] - y[i]);
}

/* z = a x + b y, by SUNDIALS' cases in its order */
static void vec_linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  if (b == 1.0 && z == y) axpy(a, x, y);
  else if (a == 1.0 && z == x) axpy(b, y, x);
  else if (a == 1.0 && b == 1.0) scale_sum(1.0, x, 1.0, y, z); /* x + y: times 1 is exact */
  else if (a == 1.0 && b == -1.0) scale_sum(1.0, x, -1.0, y, z);
  else if (a == -1.0 && b == 1.0) scale_sum(1.0, y, -1.0, x, z);
  else if (a == 1.0) lin(b, y, 1.0, x, z);
  else if (b == 1.0) lin(a, x, 1.0, y, z);
  else if (a == -1.0) lin(b, y, -1.0, x, z);
  else if (b == -1.0) lin(a, x, -1.0, y, z);
  else if (a == b) scale_sum(a, x, 1.0, y, z);
  else if (a == -b) scale_sum(a, x, -1.0, y, z);
  else {
    const double *xd = DATA(x), *yd = DATA(y);
    double *zd = DATA(z);
    for (sunindextype i = 0; i < LEN(x); i++) zd[i] = (a * xd[i]) + (b * yd[i]);
  }
}

/* z = c x */
static void vec_scale(sunrealtype c, N_Vector xv, N_Vector zv) {
  const double *x = DATA(xv);
  double *z = DATA(zv);
  sunindextype n = LEN(xv);
  if (zv == xv)
    for (sunindextype i = 0; i < n; i++) z[i] *= c;
  else if (c == 1.0)
    for (sunindextype i = 0; i < n; i++) z[i] = x[i];
  else if (c == -1.0)
    for (sunindextype i = 0; i < n; i++) z[i] = -x[i];
  else
    for (sunindextype i = 0; i < n; i++) z[i] = c * x[i];
}

static void vec_const(sunrealtype c, N_Vector zv) {
  double *z = DATA(zv);
  for (sunindextype i = 0; i < LEN(zv); i++) z[i] = c;
}

static void vec_prod(N_Vector xv, N_Vector yv, N_Vector zv) {
  const double *x = DATA(xv), *y = DATA(yv);
  double *z = DATA(zv);
  for (sunindextype i = 0; i < LEN(xv); i++) z[i] = x[i] * y[i];
}

static void vec_div(N_Vector xv, N_Vector yv, N_Vector zv) {
  const double *x = DATA(xv), *y = DATA(yv);
  double *z = DATA(zv);
  for (sunindextype i = 0; i < LEN(xv); i++) z[i] = x[i] / y[i];
}

static void vec_abs(N_Vector xv, N_Vector zv) {
  const double *x = DATA(xv);
  double *z = DATA(zv);
  for (sunindextype i = 0; i < LEN(xv); i++) z[i] = fabs(x[i]);
}

static void vec_inv(N_Vector xv, N_Vector zv) {
  const double *x = DATA(xv);
  double *z = DATA(zv);
  for (sunindextype i = 0; i < LEN(xv); i++) z[i] = 1.0 / x[i];
}

static void vec_addconst(N_Vector xv, sunrealtype b, N_Vector zv) {
  const double *x = DATA(xv);
  double *z = DATA(zv);
  for (sunindextype i = 0; i < LEN(xv); i++) z[i] = x[i] + b;
}

static sunrealtype vec_maxnorm(N_Vector xv) {
  const double *x = DATA(xv);
  double mx = 0.0;
  for (sunindextype i = 0; i < LEN(xv); i++)
    if (fabs(x[i]) > mx) mx = fabs(x[i]);
  return mx;
}

/* z = sum c_j X_j, with SUNDIALS' cases (one or two vectors, z = X_0) */
static int vec_linearcombination(int nv, sunrealtype *c, N_Vector *X, N_Vector zv) {
  if (nv < 1) return -1;
  if (nv == 1) {
    vec_scale(c[0], X[0], zv);
    return 0;
  }
  if (nv == 2) {
    vec_linearsum(c[0], X[0], c[1], X[1], zv);
    return 0;
  }
  double *z = DATA(zv);
  sunindextype n = LEN(zv);
  if (X[0] != zv) {
    const double *x = DATA(X[0]);
    for (sunindextype i = 0; i < n; i++) z[i] = c[0] * x[i];
  } else if (c[0] != 1.0) {
    for (sunindextype i = 0; i < n; i++) z[i] *= c[0];
  }
  for (int j = 1; j < nv; j++) {
    const double *x = DATA(X[j]);
    for (sunindextype i = 0; i < n; i++) z[i] += c[j] * x[i];
  }
  return 0;
}

/* Z_j = a_j x + Y_j (one vector: SUNDIALS' linear sum, the same bits) */
static int vec_scaleaddmulti(int nv, sunrealtype *a, N_Vector xv, N_Vector *Y, N_Vector *Z) {
  const double *x = DATA(xv);
  sunindextype n = LEN(xv);
  for (int j = 0; j < nv; j++) {
    const double *y = DATA(Y[j]);
    double *z = DATA(Z[j]), aj = a[j];
    for (sunindextype i = 0; i < n; i++) z[i] = aj * x[i] + y[i];
  }
  return 0;
}

void cs_cvode_vec_ops(N_Vector v) {
  N_VEnableFusedOps_Serial(v, 1);
  v->ops->nvwsqrsumlocal = vec_wsqrsum;
  v->ops->nvwrmsnorm = vec_wrmsnorm;
  v->ops->nvlinearsum = vec_linearsum;
  v->ops->nvscale = vec_scale;
  v->ops->nvconst = vec_const;
  v->ops->nvprod = vec_prod;
  v->ops->nvdiv = vec_div;
  v->ops->nvabs = vec_abs;
  v->ops->nvinv = vec_inv;
  v->ops->nvaddconst = vec_addconst;
  v->ops->nvmaxnorm = vec_maxnorm;
  v->ops->nvlinearcombination = vec_linearcombination;
  v->ops->nvscaleaddmulti = vec_scaleaddmulti;
}
