/**
 * @file mpcg_linalg.h
 * @brief Small dense linear algebra used by the mpcgen solvers.
 *
 * Layout: every matrix is dense, row-major, with leading dimension equal to its
 * column count n (element (i, j) at a[i * n + j]). Nothing allocates.
 */
#ifndef MPCG_LINALG_H
#define MPCG_LINALG_H

#include "mpcg_config.h"

/**
 * @brief In-place Cholesky factorisation A = L L^T of a symmetric positive
 *        definite n x n matrix.
 *
 * Reads the lower triangle of @p a and overwrites it with L; the strict upper
 * triangle is left untouched.
 * @return 0 on success, or 1 + k if the k-th pivot is not positive (or not finite).
 */
int mpcg_chol(mpcg_real *a, int n);

/** @brief Solves L y = b in place (b becomes y); L lower triangular, n x n. */
void mpcg_trsv_lower(const mpcg_real *l, int n, mpcg_real *b);

/** @brief Solves L^T x = y in place (y becomes x); L lower triangular, n x n. */
void mpcg_trsv_lower_t(const mpcg_real *l, int n, mpcg_real *b);

/** @brief Solves (L L^T) x = b in place with the factor from mpcg_chol. */
void mpcg_chol_solve(const mpcg_real *l, int n, mpcg_real *b);

/* ---- Upper-triangular (U^T U) variants, added for the exact QP solver. ----
 * These store the factor as U = L^T in the upper triangle of a row-major
 * matrix, so that every inner loop of the factorisation and of the forward
 * solve is a contiguous axpy over a row of U (cache-friendly, vectorisable
 * without reassociation), and the back solve is a set of contiguous row dot
 * products. Loops are blocked by 4 or 8 rows to cut memory traffic, and the
 * solves multiply by the reciprocal diagonal (kept from the factorisation) to
 * keep divisions off their critical path. */

/**
 * @brief In-place Cholesky factorisation A = U^T U of a symmetric positive
 *        definite n x n matrix, U upper triangular (U = L^T).
 *
 * Reads the upper triangle (j >= i) of the row-major @p a and overwrites it
 * with U; the strict lower triangle is neither read nor written. Also writes
 * dinv[i] = 1 / U(i, i) (n entries), used by the triangular solves below.
 * Right-looking (outer-product) form with rank-8 trailing updates.
 * Cost: n^3 / 6 multiply-adds.
 * A NaN or infinity anywhere in the upper triangle reaches a later pivot
 * (or is one), so it is reported as a failed pivot: no separate check needed.
 * @return 0 on success, or 1 + k if the k-th pivot is not positive (or not finite).
 */
int mpcg_chol_upper(mpcg_real *a, int n, mpcg_real *dinv);

/**
 * @brief Solves U^T y = b in place (b becomes y); U upper triangular, n x n,
 *        row-major, and dinv its reciprocal diagonal, as from mpcg_chol_upper.
 *
 * The first @p start entries of @p b must be zero on entry (they stay zero) and
 * are skipped, so a right-hand side whose non-zeros start at index @p start
 * costs (n - start)^2 / 2 multiply-adds instead of n^2 / 2. Use start = 0 for a
 * dense right-hand side.
 */
void mpcg_trsv_upper_t(const mpcg_real *u, const mpcg_real *dinv, int n, int start,
                       mpcg_real *b);

/** @brief Solves U x = y in place (y becomes x); U upper triangular, n x n,
 *         row-major, dinv its reciprocal diagonal (see mpcg_chol_upper). */
void mpcg_trsv_upper(const mpcg_real *u, const mpcg_real *dinv, int n, mpcg_real *b);

/**
 * @brief y -= A^T x for an m x n row-major matrix A (x: m, y: n), i.e. y minus
 *        a combination of the rows of A; blocked by 4 rows.
 */
void mpcg_gemtv_sub(const mpcg_real *a, int m, int n, const mpcg_real *x, mpcg_real *y);

/**
 * @brief y = A x for a symmetric n x n row-major matrix of which only the upper
 *        triangle (j >= i) is read. @p x and @p y must not overlap.
 */
void mpcg_symv_upper(const mpcg_real *a, int n, const mpcg_real *x, mpcg_real *y);

#endif /* MPCG_LINALG_H */
