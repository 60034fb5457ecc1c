/* cs_linalg.h - the few dense kernels the engine needs (n <= 16). */
#ifndef CS_LINALG_H
#define CS_LINALG_H

/* Cholesky factor L (lower, row-major n x n) of symmetric a and the
 * reciprocals of its diagonal (dinv, n); returns 0 on success, the 1-based
 * failing pivot when a is not positive definite */
int cs_chol(int n, const double *a, double *l, double *dinv);

/* solve L L^T x = b in place (x holds b on entry) */
void cs_chol_solve(int n, const double *l, const double *dinv, double *x);

/* the same for a b whose entries before `first` are zero (a column of the
 * inverse, say): the forward sweep skips them */
void cs_chol_solve_from(int n, const double *l, const double *dinv, int first,
                        double *x);

/* the nv columns first, ..., first + nv - 1 of the inverse of L L^T into
 * x (nv rows of n, row k = column first + k), solved together */
void cs_chol_solve_units(int n, const double *l, const double *dinv, int first,
                         int nv, double *x);

/* solve a x = b by LU with partial pivoting; a and b are overwritten, x in b;
 * returns 0, or 1 when a is singular */
int cs_lu_solve(int n, double *a, double *b);

/* LU factors of a (row-major n x n, overwritten: unit-lower multipliers
 * below the diagonal, U on and above it) with the row swaps in piv (n);
 * returns 0, or the 1-based column of a zero pivot */
int cs_lu_factor(int n, double *a, int *piv);

/* solve with the factors of cs_lu_factor(): x in b */
void cs_lu_apply(int n, const double *lu, const int *piv, double *b);

/* eigenvalues val (n) and eigenvectors (columns of vec, row-major n x n)
 * of the symmetric n x n matrix a, which is destroyed (Jacobi rotations:
 * exact to rounding for the small matrices of fits) */
void cs_sym_eigen(int n, double *a, double *vec, double *val);

#endif
