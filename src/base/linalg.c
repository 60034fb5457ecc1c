/* linalg.c - Cholesky and LU for the small matrices of the model. */
#include "cs_linalg.h"

#include <math.h>

/* right-looking: column k is finished, then subtracted from the columns
 * to its right.  Each entry still gets a_ij - l_i0 l_j0 - l_i1 l_j1 - ...
 * in the order of k (the numbers of the row-by-row form), but the updates
 * of one k are independent, so they overlap instead of waiting for each
 * other */
int cs_chol(int n, const double *a, double *l, double *dinv) {
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) l[i * n + j] = j <= i ? a[i * n + j] : 0.0;
  for (int k = 0; k < n; k++) {
    double s = l[k * n + k];
    if (!(s > 0.0)) return k + 1;
    l[k * n + k] = sqrt(s);
    dinv[k] = 1.0 / l[k * n + k];
    for (int i = k + 1; i < n; i++) l[i * n + k] *= dinv[k];
    for (int i = k + 1; i < n; i++) {
      double lik = l[i * n + k];
      for (int j = k + 1; j <= i; j++) l[i * n + j] -= lik * l[j * n + k];
    }
  }
  return 0;
}

void cs_chol_solve(int n, const double *l, const double *dinv, double *x) {
  cs_chol_solve_from(n, l, dinv, 0, x);
}

void cs_chol_solve_units(int n, const double *l, const double *dinv, int first,
                         int nv, double *x) {
  for (int k = 0; k < nv * n; k++) x[k] = 0.0;
  for (int k = 0; k < nv; k++) x[k * n + first + k] = 1.0;
  /* forward: rows above first + k of x_k stay zero; the nv columns go
   * through each row together (independent chains of products) */
  for (int i = first; i < n; i++)
    for (int k = 0; k < nv && k <= i - first; k++) {
      double *xk = x + k * n, s = xk[i];
      for (int c = first + k; c < i; c++) s -= l[i * n + c] * xk[c];
      xk[i] = s * dinv[i];
    }
  for (int i = n - 1; i >= 0; i--)
    for (int k = 0; k < nv; k++) {
      double *xk = x + k * n, s = xk[i];
      for (int c = i + 1; c < n; c++) s -= l[c * n + i] * xk[c];
      xk[i] = s * dinv[i];
    }
}

void cs_chol_solve_from(int n, const double *l, const double *dinv, int first,
                        double *x) {
  /* forward by columns: x_i - l_i,first x_first - ... in the order of
   * the rows' sums, but the subtractions of one x_k overlap */
  for (int k = first; k < n; k++) {
    x[k] *= dinv[k];
    for (int i = k + 1; i < n; i++) x[i] -= l[i * n + k] * x[k];
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = x[i];
    for (int k = i + 1; k < n; k++) s -= l[k * n + i] * x[k];
    x[i] = s * dinv[i];
  }
}

int cs_lu_solve(int n, double *a, double *b) {
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(a[r * n + c]) > fabs(a[p * n + c])) p = r;
    if (a[p * n + c] == 0.0) return 1;
    if (p != c) {
      for (int k = 0; k < n; k++) {
        double t = a[c * n + k];
        a[c * n + k] = a[p * n + k];
        a[p * n + k] = t;
      }
      double t = b[c];
      b[c] = b[p];
      b[p] = t;
    }
    for (int r = c + 1; r < n; r++) {
      double f = a[r * n + c] / a[c * n + c];
      for (int k = c; k < n; k++) a[r * n + k] -= f * a[c * n + k];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; r--) {
    double s = b[r];
    for (int k = r + 1; k < n; k++) s -= a[r * n + k] * b[k];
    b[r] = s / a[r * n + r];
  }
  return 0;
}

int cs_lu_factor(int n, double *a, int *piv) {
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(a[r * n + c]) > fabs(a[p * n + c])) p = r;
    piv[c] = p;
    if (a[p * n + c] == 0.0) return c + 1;
    if (p != c)
      for (int k = 0; k < n; k++) {
        double t = a[c * n + k];
        a[c * n + k] = a[p * n + k];
        a[p * n + k] = t;
      }
    double inv = 1.0 / a[c * n + c];
    for (int r = c + 1; r < n; r++) {
      double f = a[r * n + c] * inv;
      a[r * n + c] = f;
      for (int k = c + 1; k < n; k++) a[r * n + k] -= f * a[c * n + k];
    }
  }
  return 0;
}

void cs_lu_apply(int n, const double *lu, const int *piv, double *b) {
  /* the factor swapped whole rows, multipliers included (P A = L U), so
   * all the interchanges come first, then the two triangular solves */
  for (int c = 0; c < n; c++)
    if (piv[c] != c) {
      double t = b[c];
      b[c] = b[piv[c]];
      b[piv[c]] = t;
    }
  for (int c = 0; c < n; c++)
    for (int r = c + 1; r < n; r++) b[r] -= lu[r * n + c] * b[c];
  for (int r = n - 1; r >= 0; r--) {
    double s = b[r];
    for (int k = r + 1; k < n; k++) s -= lu[r * n + k] * b[k];
    b[r] = s / lu[r * n + r];
  }
}

void cs_sym_eigen(int n, double *a, double *vec, double *val) {
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) vec[i * n + j] = i == j;
  for (int sweep = 0; sweep < 100; sweep++) {
    double off = 0;
    for (int i = 0; i < n; i++)
      for (int j = i + 1; j < n; j++) off += a[i * n + j] * a[i * n + j];
    if (off < 1e-30) break;
    for (int p = 0; p < n; p++)
      for (int q = p + 1; q < n; q++) {
        if (fabs(a[p * n + q]) < 1e-300) continue;
        double th = 0.5 * (a[q * n + q] - a[p * n + p]) / a[p * n + q];
        double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1)), c = 1 / sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < n; k++) {
          double akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; k++) {
          double apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
        for (int k = 0; k < n; k++) {
          double vkp = vec[k * n + p], vkq = vec[k * n + q];
          vec[k * n + p] = c * vkp - s * vkq;
          vec[k * n + q] = s * vkp + c * vkq;
        }
      }
  }
  for (int i = 0; i < n; i++) val[i] = a[i * n + i];
}
