/**
 * @file mpcg_condense.h
 * @brief The reduced condensed QP (swing-foot variables removed, as MIT does), built
 *        from the stage structure of the generated model instead of dense products.
 *
 * With the generated model's factors P1, P2 (A_d^k B_d = P1 + (k + c0) P2) the block of
 * H for stance foot a at step i and stance foot b at step j >= i is
 *   2 [ n K11(a,b) + s22 K22(a,b) + s12 P1_a' Q P2_b + s21 P2_a' Q P1_b ] (+ 2 alpha I),
 * n = N - j, s22 = sum_{s<n} (s + j - i + c0)(s + c0), s12 = sum_{s<n} (s + c0),
 * s21 = sum_{s<n} (s + j - i + c0), K11 = P1_a' Q P1_b, K22 = P2_a' Q P2_b; the gradient
 * g_j = 2 [P1' E_j + P2' (F_j + c0 E_j)] with E_j = sum_{t>=j} Q e_t, F_j = sum_{t>=j} (t-j) Q e_t
 * and e_t = A_d^{t+1} x0 - x_ref_{t+1}. Cost: O(m^2) for H, m the number of stance feet.
 * Stage-wise builds (MPCG_EXACT_RICCATI) build only g and the stance list: their solver
 * never forms H (mpcg_riccati.h).
 */
#ifndef MPCG_CONDENSE_H
#define MPCG_CONDENSE_H

#include "mpcg_config.h"

#ifndef MPCG_N
#define MPCG_N 10 /**< horizon (the generated header sets it) */
#endif
#ifndef MPCG_N_FEET_SETS
#define MPCG_N_FEET_SETS 1
#endif
#ifndef MPCG_NX
#define MPCG_NX 13 /**< state size: 12 states + gravity (the generated header sets it) */
#endif
#ifndef MPCG_NU_STEP
#define MPCG_NU_STEP 12 /**< forces per step (the generated header sets it) */
#endif
#ifndef MPCG_ZOH_OFFSET
#define MPCG_ZOH_OFFSET 0.5
#endif
#ifndef MPCG_P1_NROWS
#define MPCG_P1_NROWS 6
#define MPCG_P1_ROWS {6, 7, 8, 9, 10, 11}
#define MPCG_P2_NROWS 6
#define MPCG_P2_ROWS {0, 1, 2, 3, 4, 5}
#define MPCG_P_CROSS 0
#endif

#ifndef MPCG_AD_NNZ /* dense fallback when compiled outside a problem folder */
#define MPCG_AD_DENSE 1
#endif

#define MPCG_NFEET_MAX (4 * MPCG_N) /**< stance feet in a horizon, at most */

/** @brief Inputs of the condensing: the generated model's outputs (double, column-major). */
typedef struct {
    const double *x0;    /**< 13: initial state */
    const double *a_d;   /**< 13 x 13: discrete A */
    const double *p1;    /**< 13 x 12 N_FEET_SETS: dt B_c */
    const double *p2;    /**< 13 x 12 N_FEET_SETS: dt^2 A_c B_c */
    const double *q;     /**< 13: state weights (last 0) */
    const double *x_ref; /**< 13 x N: targets of steps 1..N */
    const double *contacts; /**< N x 4 row-major, 0 or 1 */
    double alpha;        /**< input weight */
    double f_max;        /**< fz bound of a stance foot */
    int full;            /**< 1: fill both triangles of H; 0: only the upper one */
} mpcg_condense_input;

/** @brief The reduced QP: min 1/2 z'Hz + g'z over the forces of the m stance feet. */
typedef struct {
    int m;                             /**< stance feet; the QP has 3 m variables */
    int foot[MPCG_NFEET_MAX];          /**< m: 4 i + leg of each stance foot, ascending */
#ifndef MPCG_EXACT_RICCATI
    mpcg_real h[MPCG_NV_MAX * MPCG_NV_MAX]; /**< 3m x 3m row-major; upper triangle, or full if asked */
#endif
    mpcg_real g[MPCG_NV_MAX];          /**< 3m */
    mpcg_real fmax[MPCG_NFEET_MAX];    /**< m: fz upper bound per stance foot */
    /* scratch */
#ifndef MPCG_EXACT_RICCATI
    mpcg_real w1[4 * MPCG_N_FEET_SETS][3 * MPCG_P1_NROWS];
    /**< per foot set: sqrt(Q) P1 on the P1 rows, [row][axis] */
    mpcg_real w2[4 * MPCG_N_FEET_SETS][3 * MPCG_P2_NROWS];
    /**< per foot set: sqrt(Q) P2 on the P2 rows */
    mpcg_real k11[16][9];              /**< fixed feet: K11 per leg pair, row-major 3 x 3 */
    mpcg_real k22[16][9];              /**< fixed feet: K22 per leg pair */
#endif
    mpcg_real e_sum[MPCG_N + 1][MPCG_NX];   /**< E_j */
    mpcg_real f_sum[MPCG_N + 1][MPCG_NX];   /**< F_j */
} mpcg_condensed;

/**
 * @brief Builds the reduced QP of @p in into @p out (no allocation).
 * @return 0, or -1 if a weight is negative (sqrt(Q) is used).
 */
int mpcg_condense(const mpcg_condense_input *in, mpcg_condensed *out);

#endif /* MPCG_CONDENSE_H */
