#include "mini_cheetah_n10_internal.h"
/**
 * @file mini_cheetah_n10_linalg.c
 * @brief Dense Cholesky factorisation and triangular solves (row-major).
 */

#include <math.h>

int mini_cheetah_n10_chol(mini_cheetah_n10_real *a, int n)
{
    int i, j, k;
    for (j = 0; j < n; ++j) {
        mini_cheetah_n10_real *rj = a + j * n;
        mini_cheetah_n10_real d = rj[j];
        for (k = 0; k < j; ++k) {
            d -= rj[k] * rj[k];
        }
        if (!(d > (mini_cheetah_n10_real)0)) {
            return 1 + j;
        }
        d = (mini_cheetah_n10_real)sqrt((double)d);
        rj[j] = d;
        {
            const mini_cheetah_n10_real inv = (mini_cheetah_n10_real)1 / d;
            for (i = j + 1; i < n; ++i) {
                mini_cheetah_n10_real *ri = a + i * n;
                mini_cheetah_n10_real s = ri[j];
                for (k = 0; k < j; ++k) {
                    s -= ri[k] * rj[k];
                }
                ri[j] = s * inv;
            }
        }
    }
    return 0;
}

void mini_cheetah_n10_trsv_lower(const mini_cheetah_n10_real *l, int n, mini_cheetah_n10_real *b)
{
    int i, k;
    for (i = 0; i < n; ++i) {
        const mini_cheetah_n10_real *ri = l + i * n;
        mini_cheetah_n10_real s = b[i];
        for (k = 0; k < i; ++k) {
            s -= ri[k] * b[k];
        }
        b[i] = s / ri[i];
    }
}

void mini_cheetah_n10_trsv_lower_t(const mini_cheetah_n10_real *l, int n, mini_cheetah_n10_real *b)
{
    int i, k;
    for (i = n - 1; i >= 0; --i) {
        const mini_cheetah_n10_real bi = b[i] / l[i * n + i];
        b[i] = bi;
        for (k = 0; k < i; ++k) {
            b[k] -= l[i * n + k] * bi;
        }
    }
}

void mini_cheetah_n10_chol_solve(const mini_cheetah_n10_real *l, int n, mini_cheetah_n10_real *b)
{
    mini_cheetah_n10_trsv_lower(l, n, b);
    mini_cheetah_n10_trsv_lower_t(l, n, b);
}

/* ------------------------------------------------------------------------ */
/* Upper-triangular (U^T U) variants.                                        */
/* Inner loops are written two elements at a time, each pair loaded before   */
/* it is stored, so that GCC's SLP vectoriser turns them into 2-wide SIMD    */
/* even at -O2 (whose cost model never vectorises a loop of unknown length). */
/* ------------------------------------------------------------------------ */

#ifdef MINI_CHEETAH_N10_USE_FLOAT
#define MINI_CHEETAH_N10_LINALG_SQRT(x) sqrtf(x)
#else
#define MINI_CHEETAH_N10_LINALG_SQRT(x) sqrt(x)
#endif

/* x[k] -= f0 r0[k] + f1 r1[k] + f2 r2[k] + f3 r3[k], k in [k0, n). */
static void mini_cheetah_n10_linalg_axpy4(mini_cheetah_n10_real *x,
                                          const mini_cheetah_n10_real *r0,
                                              const mini_cheetah_n10_real *r1,
                              const mini_cheetah_n10_real *r2, const mini_cheetah_n10_real *r3,
                                  mini_cheetah_n10_real f0,
                              mini_cheetah_n10_real f1, mini_cheetah_n10_real f2,
                                  mini_cheetah_n10_real f3, int k0, int n)
{
    int k = k0;
    for (; k + 2 <= n; k += 2) {
        const mini_cheetah_n10_real a0 = x[k]
            - ((f0 * r0[k] + f1 * r1[k]) + (f2 * r2[k] + f3 * r3[k]));
        const mini_cheetah_n10_real a1 = x[k + 1] - ((f0 * r0[k + 1] + f1 * r1[k + 1])
                                         + (f2 * r2[k + 1] + f3 * r3[k + 1]));
        x[k] = a0;
        x[k + 1] = a1;
    }
    if (k < n) {
        x[k] -= (f0 * r0[k] + f1 * r1[k]) + (f2 * r2[k] + f3 * r3[k]);
    }
}

/* x[k] -= f r[k], k in [k0, n). */
static void mini_cheetah_n10_linalg_axpy1(mini_cheetah_n10_real *x, const mini_cheetah_n10_real *r,
                                          mini_cheetah_n10_real f, int k0, int n)
{
    int k = k0;
    for (; k + 2 <= n; k += 2) {
        const mini_cheetah_n10_real a0 = x[k] - f * r[k];
        const mini_cheetah_n10_real a1 = x[k + 1] - f * r[k + 1];
        x[k] = a0;
        x[k + 1] = a1;
    }
    if (k < n) {
        x[k] -= f * r[k];
    }
}

/* x[k] *= f, k in [k0, n). */
static void mini_cheetah_n10_linalg_scal(mini_cheetah_n10_real *x, mini_cheetah_n10_real f, int k0,
                                         int n)
{
    int k = k0;
    for (; k + 2 <= n; k += 2) {
        const mini_cheetah_n10_real a0 = x[k] * f;
        const mini_cheetah_n10_real a1 = x[k + 1] * f;
        x[k] = a0;
        x[k + 1] = a1;
    }
    if (k < n) {
        x[k] *= f;
    }
}

/* x[k] -= sum_{t < 8} r_t[i] r_t[k] for k in [i, n), r_t = r + t * n. */
static void mini_cheetah_n10_linalg_axpy8(mini_cheetah_n10_real *x, const mini_cheetah_n10_real *r,
                                          int i, int n)
{
    const mini_cheetah_n10_real *r0 = r;
    const mini_cheetah_n10_real *r1 = r0 + n;
    const mini_cheetah_n10_real *r2 = r1 + n;
    const mini_cheetah_n10_real *r3 = r2 + n;
    const mini_cheetah_n10_real *r4 = r3 + n;
    const mini_cheetah_n10_real *r5 = r4 + n;
    const mini_cheetah_n10_real *r6 = r5 + n;
    const mini_cheetah_n10_real *r7 = r6 + n;
    const mini_cheetah_n10_real f0 = r0[i], f1 = r1[i], f2 = r2[i], f3 = r3[i];
    const mini_cheetah_n10_real f4 = r4[i], f5 = r5[i], f6 = r6[i], f7 = r7[i];
    int k = i;
    for (; k + 2 <= n; k += 2) {
        const mini_cheetah_n10_real a0 = x[k]
            - (((f0 * r0[k] + f1 * r1[k]) + (f2 * r2[k] + f3 * r3[k]))
                                     + ((f4 * r4[k] + f5 * r5[k]) + (f6 * r6[k] + f7 * r7[k])));
        const mini_cheetah_n10_real a1 = x[k + 1]
                             - (((f0 * r0[k + 1] + f1 * r1[k + 1])
                                 + (f2 * r2[k + 1] + f3 * r3[k + 1]))
                                + ((f4 * r4[k + 1] + f5 * r5[k + 1])
                                   + (f6 * r6[k + 1] + f7 * r7[k + 1])));
        x[k] = a0;
        x[k + 1] = a1;
    }
    if (k < n) {
        x[k] -= ((f0 * r0[k] + f1 * r1[k]) + (f2 * r2[k] + f3 * r3[k]))
                + ((f4 * r4[k] + f5 * r5[k]) + (f6 * r6[k] + f7 * r7[k]));
    }
}

/*
 * Factors the pivot rows j .. j+nb-1 (nb <= 4), which already carry the
 * updates of every row above j, and applies them to rows j+nb .. last-1.
 * Returns 0 or 1 + the failing pivot.
 */
static int mini_cheetah_n10_linalg_panel4(mini_cheetah_n10_real *a, int n, int j, int nb, int last,
                                          mini_cheetah_n10_real *dinv)
{
    int t, s, i;
    for (t = 0; t < nb; ++t) {
        const int p = j + t;
        mini_cheetah_n10_real *rp = a + p * n;
        mini_cheetah_n10_real d;
        for (s = j; s < p; ++s) {
            const mini_cheetah_n10_real *rs = a + s * n;
            mini_cheetah_n10_linalg_axpy1(rp, rs, rs[p], p, n);
        }
        d = rp[p];
        if (!(d > (mini_cheetah_n10_real)0) || !(d - d == (mini_cheetah_n10_real)0)) {
            return 1 + p; /* not positive, NaN or +inf */
        }
        d = MINI_CHEETAH_N10_LINALG_SQRT(d);
        rp[p] = d;
        dinv[p] = (mini_cheetah_n10_real)1 / d;
        mini_cheetah_n10_linalg_scal(rp, dinv[p], p + 1, n);
    }
    if (nb == 4) {
        const mini_cheetah_n10_real *r0 = a + j * n;
        const mini_cheetah_n10_real *r1 = r0 + n;
        const mini_cheetah_n10_real *r2 = r1 + n;
        const mini_cheetah_n10_real *r3 = r2 + n;
        for (i = j + 4; i < last; ++i) {
            mini_cheetah_n10_linalg_axpy4(a + i * n, r0, r1, r2, r3, r0[i], r1[i], r2[i], r3[i], i,
                                          n);
        }
    }
    return 0;
}

int mini_cheetah_n10_chol_upper(mini_cheetah_n10_real *a, int n, mini_cheetah_n10_real *dinv)
{
    int j, i, e;
    /* Panels of 8 rows (two sub-panels of 4), rank-8 trailing updates. */
    for (j = 0; j + 8 <= n; j += 8) {
        if ((e = mini_cheetah_n10_linalg_panel4(a, n, j, 4, j + 8, dinv)) != 0) {
            return e;
        }
        if ((e = mini_cheetah_n10_linalg_panel4(a, n, j + 4, 4, j + 8, dinv)) != 0) {
            return e;
        }
        for (i = j + 8; i < n; ++i) {
            mini_cheetah_n10_linalg_axpy8(a + i * n, a + j * n, i, n);
        }
    }
    /* The last n % 8 rows. */
    for (; j < n; j += 4) {
        const int nb = (n - j < 4) ? n - j : 4;
        if ((e = mini_cheetah_n10_linalg_panel4(a, n, j, nb, n, dinv)) != 0) {
            return e;
        }
    }
    return 0;
}

void mini_cheetah_n10_trsv_upper_t(const mini_cheetah_n10_real *u,
                                   const mini_cheetah_n10_real *dinv, int n, int start,
                       mini_cheetah_n10_real *b)
{
    int i;
    for (i = start; i + 4 <= n; i += 4) {
        const mini_cheetah_n10_real *r0 = u + i * n;
        const mini_cheetah_n10_real *r1 = r0 + n;
        const mini_cheetah_n10_real *r2 = r1 + n;
        const mini_cheetah_n10_real *r3 = r2 + n;
        const mini_cheetah_n10_real y0 = b[i] * dinv[i];
        const mini_cheetah_n10_real y1 = (b[i + 1] - r0[i + 1] * y0) * dinv[i + 1];
        const mini_cheetah_n10_real y2 = (b[i + 2] - r0[i + 2] * y0 - r1[i + 2] * y1) * dinv[i + 2];
        const mini_cheetah_n10_real y3 = (b[i + 3] - r0[i + 3] * y0 - r1[i + 3] * y1
                              - r2[i + 3] * y2) * dinv[i + 3];
        b[i] = y0;
        b[i + 1] = y1;
        b[i + 2] = y2;
        b[i + 3] = y3;
        mini_cheetah_n10_linalg_axpy4(b, r0, r1, r2, r3, y0, y1, y2, y3, i + 4, n);
    }
    for (; i < n; ++i) {
        const mini_cheetah_n10_real *ri = u + i * n;
        const mini_cheetah_n10_real yi = b[i] * dinv[i];
        b[i] = yi;
        mini_cheetah_n10_linalg_axpy1(b, ri, yi, i + 1, n);
    }
}

void mini_cheetah_n10_trsv_upper(const mini_cheetah_n10_real *u, const mini_cheetah_n10_real *dinv,
                                 int n, mini_cheetah_n10_real *b)
{
    int i, k;
    const int rem = n % 4;
    /* The last n % 4 rows one at a time, then blocks of 4 rows. */
    for (i = n - 1; i >= n - rem; --i) {
        const mini_cheetah_n10_real *ri = u + i * n;
        mini_cheetah_n10_real acc = b[i];
        for (k = i + 1; k < n; ++k) {
            acc -= ri[k] * b[k];
        }
        b[i] = acc * dinv[i];
    }
    for (i = n - rem - 4; i >= 0; i -= 4) {
        const mini_cheetah_n10_real *r0 = u + i * n;
        const mini_cheetah_n10_real *r1 = r0 + n;
        const mini_cheetah_n10_real *r2 = r1 + n;
        const mini_cheetah_n10_real *r3 = r2 + n;
        /* Two accumulators per row (pairs of k): ILP, and pairs for SIMD. The
         * dots run from the end, so the newest entries of x (just solved by
         * the previous block) are needed last and the blocks overlap. */
        mini_cheetah_n10_real s0a = 0, s0b = 0, s1a = 0, s1b = 0;
        mini_cheetah_n10_real s2a = 0, s2b = 0, s3a = 0, s3b = 0;
        mini_cheetah_n10_real x0, x1, x2, x3;
        for (k = n - 2; k >= i + 4; k -= 2) {
            const mini_cheetah_n10_real xa = b[k];
            const mini_cheetah_n10_real xb = b[k + 1];
            s0a += r0[k] * xa;
            s0b += r0[k + 1] * xb;
            s1a += r1[k] * xa;
            s1b += r1[k + 1] * xb;
            s2a += r2[k] * xa;
            s2b += r2[k + 1] * xb;
            s3a += r3[k] * xa;
            s3b += r3[k + 1] * xb;
        }
        if ((n - i) & 1) {
            const mini_cheetah_n10_real xa = b[i + 4];
            s0a += r0[i + 4] * xa;
            s1a += r1[i + 4] * xa;
            s2a += r2[i + 4] * xa;
            s3a += r3[i + 4] * xa;
        }
        x3 = (b[i + 3] - (s3a + s3b)) * dinv[i + 3];
        x2 = (b[i + 2] - (s2a + s2b) - r2[i + 3] * x3) * dinv[i + 2];
        x1 = (b[i + 1] - (s1a + s1b) - r1[i + 2] * x2 - r1[i + 3] * x3) * dinv[i + 1];
        x0 = (b[i] - (s0a + s0b) - r0[i + 1] * x1 - r0[i + 2] * x2
              - r0[i + 3] * x3) * dinv[i];
        b[i] = x0;
        b[i + 1] = x1;
        b[i + 2] = x2;
        b[i + 3] = x3;
    }
}

void mini_cheetah_n10_gemtv_sub(const mini_cheetah_n10_real *a, int m, int n,
                                const mini_cheetah_n10_real *x, mini_cheetah_n10_real *y)
{
    int i = 0;
    for (; i + 4 <= m; i += 4) {
        const mini_cheetah_n10_real *r0 = a + i * n;
        mini_cheetah_n10_linalg_axpy4(y, r0, r0 + n, r0 + 2 * n, r0 + 3 * n, x[i], x[i + 1],
                                      x[i + 2],
                          x[i + 3], 0, n);
    }
    for (; i < m; ++i) {
        mini_cheetah_n10_linalg_axpy1(y, a + i * n, x[i], 0, n);
    }
}

void mini_cheetah_n10_symv_upper(const mini_cheetah_n10_real *a, int n,
                                 const mini_cheetah_n10_real *x, mini_cheetah_n10_real *y)
{
    int i, j;
    for (i = 0; i < n; ++i) {
        y[i] = 0;
    }
    for (i = 0; i < n; ++i) {
        const mini_cheetah_n10_real *ri = a + i * n;
        const mini_cheetah_n10_real xi = x[i];
        mini_cheetah_n10_real acc = ri[i] * xi;
        for (j = i + 1; j < n; ++j) {
            acc += ri[j] * x[j];
            y[j] += ri[j] * xi;
        }
        y[i] += acc;
    }
}
