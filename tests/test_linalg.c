/* test_linalg.c - the dense kernels on matrices whose answers are known. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "cs_linalg.h"

int main(void) {
  /* Cholesky of [[4, 2, 2], [2, 5, 3], [2, 3, 6]] = L L^T with
   * L = [[2, 0, 0], [1, 2, 0], [1, 1, 2]] */
  {
    const double a[9] = {4, 2, 2, 2, 5, 3, 2, 3, 6};
    const double want[9] = {2, 0, 0, 1, 2, 0, 1, 1, 2};
    double l[9], dinv[3];
    CHECK(cs_chol(3, a, l, dinv) == 0, "Cholesky of an SPD matrix failed");
    double w = 0;
    for (int i = 0; i < 9; i++) w = fmax(w, fabs(l[i] - want[i]));
    CHECK(w < 1e-15, "Cholesky factor off by %g", w);
    CHECK(fabs(dinv[2] - 0.5) < 1e-15, "reciprocal pivot %g", dinv[2]);
    /* A x = (8, 10, 11) has x = (1, 1, 1) */
    double x[3] = {8, 10, 11};
    cs_chol_solve(3, l, dinv, x);
    CHECK(fabs(x[0] - 1) < 1e-14 && fabs(x[1] - 1) < 1e-14 && fabs(x[2] - 1) < 1e-14,
          "Cholesky solve gave (%g %g %g)", x[0], x[1], x[2]);
    /* a column of the inverse from the skipping solve: A^-1 e_2 */
    double c[3] = {0, 0, 1}, cf[3] = {0, 0, 1};
    cs_chol_solve(3, l, dinv, c);
    cs_chol_solve_from(3, l, dinv, 2, cf);
    CHECK(fabs(c[0] - cf[0]) < 1e-16 && fabs(c[1] - cf[1]) < 1e-16 && fabs(c[2] - cf[2]) < 1e-16,
          "cs_chol_solve_from differs from the full solve");
    /* two columns of the inverse at once: A^-1 e_1, A^-1 e_2 */
    double two[2][3];
    cs_chol_solve_units(3, l, dinv, 1, 2, &two[0][0]);
    for (int k = 0; k < 2; k++) {
      double e[3] = {0, 0, 0};
      e[1 + k] = 1.0;
      cs_chol_solve(3, l, dinv, e);
      CHECK(fabs(two[k][0] - e[0]) < 1e-15 && fabs(two[k][1] - e[1]) < 1e-15 &&
                fabs(two[k][2] - e[2]) < 1e-15,
            "cs_chol_solve_units column %d differs from the full solve", 1 + k);
    }
    CHECK(fabs(4 * c[0] + 2 * c[1] + 2 * c[2]) < 1e-15 && fabs(2 * c[0] + 3 * c[1] + 6 * c[2] - 1) < 1e-15,
          "A^-1 e_2 is not the third column of the inverse");
    const double indef[4] = {1, 2, 2, 1};
    double l2[4], d2[2];
    CHECK(cs_chol(2, indef, l2, d2) == 2, "an indefinite matrix must fail at pivot 2");
  }

  /* the right-looking factor and the column-wise forward sweep subtract
   * in the order of the textbook's row-by-row sums, so they give its
   * numbers bit for bit (a 10 x 10 SPD matrix B B^T + I, B with entries of
   * all magnitudes), and the solve's residual is at rounding */
  {
    enum { N = 10 };
    double b[N][N], a[N * N], l[N * N], dinv[N], ref[N * N] = {0}, rdinv[N];
    for (int i = 0; i < N; i++)
      for (int j = 0; j < N; j++) b[i][j] = sin(1.0 + 3.7 * i + 11.3 * j) * pow(10.0, (i * j) % 5 - 2);
    for (int i = 0; i < N; i++)
      for (int j = 0; j < N; j++) {
        double s = i == j;
        for (int k = 0; k < N; k++) s += b[i][k] * b[j][k];
        a[i * N + j] = s;
      }
    for (int i = 0; i < N; i++)
      for (int j = 0; j <= i; j++) {
        double s = a[i * N + j];
        for (int k = 0; k < j; k++) s -= ref[i * N + k] * ref[j * N + k];
        if (i == j) {
          ref[i * N + i] = sqrt(s);
          rdinv[i] = 1.0 / ref[i * N + i];
        } else {
          ref[i * N + j] = s * rdinv[j];
        }
      }
    CHECK(cs_chol(N, a, l, dinv) == 0, "Cholesky of B B^T + I failed");
    CHECK(memcmp(l, ref, sizeof l) == 0 && memcmp(dinv, rdinv, sizeof dinv) == 0,
          "the Cholesky factor differs from the row-by-row one");
    double x[N], y[N], rhs[N];
    for (int i = 0; i < N; i++) rhs[i] = x[i] = y[i] = cos(0.3 * i) * (i == 2 ? 0.0 : 1.0);
    cs_chol_solve(N, l, dinv, x);
    for (int i = 0; i < N; i++) { /* the textbook forward and backward sweeps */
      double s = y[i];
      for (int k = 0; k < i; k++) s -= ref[i * N + k] * y[k];
      y[i] = s * rdinv[i];
    }
    for (int i = N - 1; i >= 0; i--) {
      double s = y[i];
      for (int k = i + 1; k < N; k++) s -= ref[k * N + i] * y[k];
      y[i] = s * rdinv[i];
    }
    CHECK(memcmp(x, y, sizeof x) == 0, "the Cholesky solve differs from the row-by-row one");
    double res = 0.0, an = 0.0;
    for (int i = 0; i < N; i++) {
      double s = -rhs[i];
      for (int j = 0; j < N; j++) s += a[i * N + j] * x[j], an = fmax(an, fabs(a[i * N + j] * x[j]));
      res = fmax(res, fabs(s));
    }
    CHECK(res <= 1e-13 * an, "Cholesky solve residual %g (terms up to %g)", res, an);
  }

  /* LU with a needed row swap: [[0, 1], [2, 3]] x = (1, 8) -> x = (2.5, 1) */
  {
    double a[4] = {0, 1, 2, 3}, b[2] = {1, 8};
    int piv[2];
    CHECK(cs_lu_factor(2, a, piv) == 0 && piv[0] == 1, "LU must pivot on row 2");
    cs_lu_apply(2, a, piv, b);
    CHECK(fabs(b[0] - 2.5) < 1e-15 && fabs(b[1] - 1) < 1e-15, "LU solve gave (%g %g)", b[0], b[1]);
    double s[4] = {1, 2, 2, 4};
    CHECK(cs_lu_factor(2, s, piv) == 2, "a singular matrix must report its zero pivot");
    /* the factor-and-apply pair agrees with the one-shot solve */
    double m[9] = {2, -1, 0, -1, 2, -1, 0, -1, 2}, m2[9], r[3] = {1, 0, 1}, r2[3] = {1, 0, 1};
    int p3[3];
    memcpy(m2, m, sizeof m);
    cs_lu_factor(3, m, p3);
    cs_lu_apply(3, m, p3, r);
    cs_lu_solve(3, m2, r2);
    CHECK(fabs(r[0] - 1) < 1e-15 && fabs(r[1] - 1) < 1e-15 && fabs(r[2] - 1) < 1e-15 &&
          fabs(r2[1] - 1) < 1e-15, "tridiagonal solve gave (%g %g %g)", r[0], r[1], r[2]);
    /* a swap in the second column, after the first stored its multipliers
     * (the case an interleaved apply gets wrong): A (1, 2, 3) = (12, 12, 10) */
    double a3[9] = {4, 1, 2, 2, 0.5, 3, 1, 3, 1}, b3[3] = {12, 12, 10};
    CHECK(cs_lu_factor(3, a3, p3) == 0 && p3[0] == 0 && p3[1] == 2, "LU must swap rows 2 and 3");
    cs_lu_apply(3, a3, p3, b3);
    CHECK(fabs(b3[0] - 1) < 1e-14 && fabs(b3[1] - 2) < 1e-14 && fabs(b3[2] - 3) < 1e-14,
          "LU with a late swap gave (%g %g %g), expected (1 2 3)", b3[0], b3[1], b3[2]);
  }
  return check_done("test_linalg");
}
