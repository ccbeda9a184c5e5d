/**
 * @file mini_cheetah_n10.h
 * @brief Public header of the generated MPC problem `mini_cheetah_n10` (mpcgen 0.1.0).
 *
 * Horizon N = 10, discretization zoh, feet fixed, scalar double, solver exact (riccati factorisation).
 * Layouts: the parameter vector is double[NP] with row-major arrays at the P_*
 * offsets below; forces U are leg-major, [step][leg][axis], world frame, ground on
 * robot; CasADi matrices are dense column-major unless a sparsity is given.
 */
#ifndef MINI_CHEETAH_N10_H
#define MINI_CHEETAH_N10_H

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Dimensions and parameter layout ---- */
#define MINI_CHEETAH_N10_EXACT_RICCATI 1 /**< H factorised stage-wise, never formed */
#define MINI_CHEETAH_N10_N 10 /**< horizon length */
#define MINI_CHEETAH_N10_NX 13 /**< state size */
#define MINI_CHEETAH_N10_NU_STEP 12 /**< forces per step (4 legs x 3, leg-major) */
#define MINI_CHEETAH_N10_NU 120 /**< condensed QP variables (12 N) */
#define MINI_CHEETAH_N10_NC 200 /**< constraint rows (20 N) */
#define MINI_CHEETAH_N10_N_LEGS 4 /**< legs: FR, FL, HR, HL */
#define MINI_CHEETAH_N10_ROWS_PER_FOOT 5 /**< friction rows per foot */
#define MINI_CHEETAH_N10_NP 212 /**< runtime parameters */
#define MINI_CHEETAH_N10_NV_MAX 120 /**< most reduced QP variables (all feet in stance) */
#define MINI_CHEETAH_N10_N_FEET_SETS 1 /**< foot-position sets: 1 (fixed) or N (per step) */
#define MINI_CHEETAH_N10_ZOH_OFFSET 0.5 /**< c0 in A_d^k B_d = P1 + (k + c0) P2 */
#define MINI_CHEETAH_N10_P1_NROWS 6 /**< non-zero rows of P1 */
#define MINI_CHEETAH_N10_P2_NROWS 6 /**< non-zero rows of P2 */
#define MINI_CHEETAH_N10_P_CROSS 0 /**< 1 if P1 and P2 share rows (cross terms needed) */

/* Offsets of the runtime parameter vector (double[MINI_CHEETAH_N10_NP], row-major arrays). */
#define MINI_CHEETAH_N10_P_POSITION 0 /**< position: 3 */
#define MINI_CHEETAH_N10_P_VELOCITY 3 /**< velocity: 3 */
#define MINI_CHEETAH_N10_P_QUATERNION 6 /**< quaternion: 4 */
#define MINI_CHEETAH_N10_P_ANGULAR_VELOCITY 10 /**< angular_velocity: 3 */
#define MINI_CHEETAH_N10_P_FEET 13 /**< feet: 4 x 3 */
#define MINI_CHEETAH_N10_P_REFERENCE 25 /**< reference: 10 x 12 */
#define MINI_CHEETAH_N10_P_CONTACTS 145 /**< contacts: 10 x 4 */
#define MINI_CHEETAH_N10_P_MASS 185 /**< mass: 1 */
#define MINI_CHEETAH_N10_P_INERTIA 186 /**< inertia: 3 x 3 */
#define MINI_CHEETAH_N10_P_MU 195 /**< mu: 1 */
#define MINI_CHEETAH_N10_P_F_MAX 196 /**< f_max: 1 */
#define MINI_CHEETAH_N10_P_WEIGHTS 197 /**< weights: 12 */
#define MINI_CHEETAH_N10_P_ALPHA 209 /**< alpha: 1 */
#define MINI_CHEETAH_N10_P_GRAVITY 210 /**< gravity: 1 */
#define MINI_CHEETAH_N10_P_DT 211 /**< dt: 1 */

#define MINI_CHEETAH_N10_MODEL_SZ_ARG 1 /**< arg pointers of mini_cheetah_n10_model */
#define MINI_CHEETAH_N10_MODEL_SZ_RES 7 /**< res pointers of mini_cheetah_n10_model */
#define MINI_CHEETAH_N10_MODEL_SZ_IW 0 /**< int work of mini_cheetah_n10_model */
#define MINI_CHEETAH_N10_MODEL_SZ_W 54 /**< real work of mini_cheetah_n10_model */

/** Structurally non-zero entries of A_d (rows, then columns). */
#define MINI_CHEETAH_N10_AD_NNZ 27
#define MINI_CHEETAH_N10_AD_ROWS {0, 1, 2, 3, 4, 5, 0, 1, 2, 6, 0, 1, 2, 7, 0, 1, 2, 8, 3, 9, 4, 10, 5, 11, 5, 11, 12}
#define MINI_CHEETAH_N10_AD_COLS {0, 1, 2, 3, 4, 5, 6, 6, 6, 6, 7, 7, 7, 7, 8, 8, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 12}
/** Non-zero rows of P1 (structure of the generated model). */
#define MINI_CHEETAH_N10_P1_ROWS {6, 7, 8, 9, 10, 11}
/** Non-zero rows of P2. */
#define MINI_CHEETAH_N10_P2_ROWS {0, 1, 2, 3, 4, 5}

/* ---- CasADi functions: model ---- */
#ifndef casadi_real
#define casadi_real double
#endif

#ifndef casadi_int
#define casadi_int int
#endif

int mini_cheetah_n10_model(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int mini_cheetah_n10_model_checkout(void);
void mini_cheetah_n10_model_release(int mem);
void mini_cheetah_n10_model_incref(void);
void mini_cheetah_n10_model_decref(void);
casadi_int mini_cheetah_n10_model_n_in(void);
casadi_int mini_cheetah_n10_model_n_out(void);
casadi_real mini_cheetah_n10_model_default_in(casadi_int i);
const char* mini_cheetah_n10_model_name_in(casadi_int i);
const char* mini_cheetah_n10_model_name_out(casadi_int i);
const casadi_int* mini_cheetah_n10_model_sparsity_in(casadi_int i);
const casadi_int* mini_cheetah_n10_model_sparsity_out(casadi_int i);
int mini_cheetah_n10_model_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
int mini_cheetah_n10_model_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w);
#define mini_cheetah_n10_model_SZ_ARG 1
#define mini_cheetah_n10_model_SZ_RES 7
#define mini_cheetah_n10_model_SZ_IW 0
#define mini_cheetah_n10_model_SZ_W 0

/* ---- config ---- */
/**
 * @file mini_cheetah_n10_config.h
 * @brief Scalar type and size limits shared by the mpcgen solver sources.
 *
 * In the source tree this header carries defaults (overridable with -D) so the
 * solver sources can be compiled and unit tested on their own. Each generated
 * problem folder gets its own copy with the problem's prefix and sizes.
 */

#ifdef MINI_CHEETAH_N10_USE_FLOAT
typedef float mini_cheetah_n10_real;          /**< Scalar type of every array (float build). */
#define MINI_CHEETAH_N10_EPS 1.1920929e-07f   /**< Machine epsilon of mini_cheetah_n10_real. */
#else
typedef double mini_cheetah_n10_real;         /**< Scalar type of every array (double build). */
#define MINI_CHEETAH_N10_EPS 2.220446049250313e-16 /**< Machine epsilon of mini_cheetah_n10_real. */
#endif

#ifndef MINI_CHEETAH_N10_NV_MAX
#define MINI_CHEETAH_N10_NV_MAX 120           /**< Most QP variables a workspace holds (12 N). */
#endif

/* ---- linalg ---- */
/**
 * @file mini_cheetah_n10_linalg.h
 * @brief Small dense linear algebra used by the mpcgen solvers.
 *
 * Layout: every matrix is dense, row-major, with leading dimension equal to its
 * column count n (element (i, j) at a[i * n + j]). Nothing allocates.
 */


/**
 * @brief In-place Cholesky factorisation A = L L^T of a symmetric positive
 *        definite n x n matrix.
 *
 * Reads the lower triangle of @p a and overwrites it with L; the strict upper
 * triangle is left untouched.
 * @return 0 on success, or 1 + k if the k-th pivot is not positive (or not finite).
 */
int mini_cheetah_n10_chol(mini_cheetah_n10_real *a, int n);

/** @brief Solves L y = b in place (b becomes y); L lower triangular, n x n. */
void mini_cheetah_n10_trsv_lower(const mini_cheetah_n10_real *l, int n, mini_cheetah_n10_real *b);

/** @brief Solves L^T x = y in place (y becomes x); L lower triangular, n x n. */
void mini_cheetah_n10_trsv_lower_t(const mini_cheetah_n10_real *l, int n, mini_cheetah_n10_real *b);

/** @brief Solves (L L^T) x = b in place with the factor from mini_cheetah_n10_chol. */
void mini_cheetah_n10_chol_solve(const mini_cheetah_n10_real *l, int n, mini_cheetah_n10_real *b);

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
int mini_cheetah_n10_chol_upper(mini_cheetah_n10_real *a, int n, mini_cheetah_n10_real *dinv);

/**
 * @brief Solves U^T y = b in place (b becomes y); U upper triangular, n x n,
 *        row-major, and dinv its reciprocal diagonal, as from mini_cheetah_n10_chol_upper.
 *
 * The first @p start entries of @p b must be zero on entry (they stay zero) and
 * are skipped, so a right-hand side whose non-zeros start at index @p start
 * costs (n - start)^2 / 2 multiply-adds instead of n^2 / 2. Use start = 0 for a
 * dense right-hand side.
 */
void mini_cheetah_n10_trsv_upper_t(const mini_cheetah_n10_real *u, const mini_cheetah_n10_real *dinv, int n, int start,
                       mini_cheetah_n10_real *b);

/** @brief Solves U x = y in place (y becomes x); U upper triangular, n x n,
 *         row-major, dinv its reciprocal diagonal (see mini_cheetah_n10_chol_upper). */
void mini_cheetah_n10_trsv_upper(const mini_cheetah_n10_real *u, const mini_cheetah_n10_real *dinv, int n, mini_cheetah_n10_real *b);

/**
 * @brief y -= A^T x for an m x n row-major matrix A (x: m, y: n), i.e. y minus
 *        a combination of the rows of A; blocked by 4 rows.
 */
void mini_cheetah_n10_gemtv_sub(const mini_cheetah_n10_real *a, int m, int n, const mini_cheetah_n10_real *x, mini_cheetah_n10_real *y);

/**
 * @brief y = A x for a symmetric n x n row-major matrix of which only the upper
 *        triangle (j >= i) is read. @p x and @p y must not overlap.
 */
void mini_cheetah_n10_symv_upper(const mini_cheetah_n10_real *a, int n, const mini_cheetah_n10_real *x, mini_cheetah_n10_real *y);

/* ---- condense ---- */
/**
 * @file mini_cheetah_n10_condense.h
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
 * Stage-wise builds (MINI_CHEETAH_N10_EXACT_RICCATI) build only g and the stance list: their solver
 * never forms H (mini_cheetah_n10_riccati.h).
 */


#ifndef MINI_CHEETAH_N10_N
#define MINI_CHEETAH_N10_N 10 /**< horizon (the generated header sets it) */
#endif
#ifndef MINI_CHEETAH_N10_N_FEET_SETS
#define MINI_CHEETAH_N10_N_FEET_SETS 1
#endif
#ifndef MINI_CHEETAH_N10_ZOH_OFFSET
#define MINI_CHEETAH_N10_ZOH_OFFSET 0.5
#endif
#ifndef MINI_CHEETAH_N10_P1_NROWS
#define MINI_CHEETAH_N10_P1_NROWS 6
#define MINI_CHEETAH_N10_P1_ROWS {6, 7, 8, 9, 10, 11}
#define MINI_CHEETAH_N10_P2_NROWS 6
#define MINI_CHEETAH_N10_P2_ROWS {0, 1, 2, 3, 4, 5}
#define MINI_CHEETAH_N10_P_CROSS 0
#endif

#ifndef MINI_CHEETAH_N10_AD_NNZ /* dense fallback when compiled outside a problem folder */
#define MINI_CHEETAH_N10_AD_DENSE 1
#endif

#define MINI_CHEETAH_N10_NFEET_MAX (4 * MINI_CHEETAH_N10_N) /**< stance feet in a horizon, at most */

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
} mini_cheetah_n10_condense_input;

/** @brief The reduced QP: min 1/2 z'Hz + g'z over the forces of the m stance feet. */
typedef struct {
    int m;                             /**< stance feet; the QP has 3 m variables */
    int foot[MINI_CHEETAH_N10_NFEET_MAX];          /**< m: 4 i + leg of each stance foot, ascending */
#ifndef MINI_CHEETAH_N10_EXACT_RICCATI
    mini_cheetah_n10_real h[MINI_CHEETAH_N10_NV_MAX * MINI_CHEETAH_N10_NV_MAX]; /**< 3m x 3m row-major; upper triangle, or full if asked */
#endif
    mini_cheetah_n10_real g[MINI_CHEETAH_N10_NV_MAX];          /**< 3m */
    mini_cheetah_n10_real fmax[MINI_CHEETAH_N10_NFEET_MAX];    /**< m: fz upper bound per stance foot */
    /* scratch */
#ifndef MINI_CHEETAH_N10_EXACT_RICCATI
    mini_cheetah_n10_real w1[4 * MINI_CHEETAH_N10_N_FEET_SETS][3 * MINI_CHEETAH_N10_P1_NROWS];
    /**< per foot set: sqrt(Q) P1 on the P1 rows, [row][axis] */
    mini_cheetah_n10_real w2[4 * MINI_CHEETAH_N10_N_FEET_SETS][3 * MINI_CHEETAH_N10_P2_NROWS];
    /**< per foot set: sqrt(Q) P2 on the P2 rows */
    mini_cheetah_n10_real k11[16][9];              /**< fixed feet: K11 per leg pair, row-major 3 x 3 */
    mini_cheetah_n10_real k22[16][9];              /**< fixed feet: K22 per leg pair */
#endif
    mini_cheetah_n10_real e_sum[MINI_CHEETAH_N10_N + 1][13];   /**< E_j */
    mini_cheetah_n10_real f_sum[MINI_CHEETAH_N10_N + 1][13];   /**< F_j */
} mini_cheetah_n10_condensed;

/**
 * @brief Builds the reduced QP of @p in into @p out (no allocation).
 * @return 0, or -1 if a weight is negative (sqrt(Q) is used).
 */
int mini_cheetah_n10_condense(const mini_cheetah_n10_condense_input *in, mini_cheetah_n10_condensed *out);

/* ---- riccati ---- */
/**
 * @file mini_cheetah_n10_riccati.h
 * @brief The reduced MPC Hessian H as a stage-wise (Riccati) factorisation:
 *        solves with H and products with H in O(N), without forming H.
 *
 * The reduced QP's Hessian is that of a linear-quadratic control problem over the
 * horizon (swing-foot inputs removed, as MIT does):
 * @code
 *   1/2 z^T H z = sum_{t=1..N} x_t^T Q x_t + alpha sum_{t=0..N-1} u_t^T u_t,
 *   x_{t+1} = A x_t + B_t u_t,  x_0 = 0,  z = [u_0; u_1; ...; u_{N-1}]
 * @endcode
 * with A the generated A_d and B_t the stance-leg columns of B_d, both restricted to
 * the 12 physical states (the gravity state is constant and carries no weight), and
 * u_t the forces of the stance feet of step t (3 per foot, legs ascending), so z is in
 * the order of mini_cheetah_n10_condense's stance feet. This is exactly the H that mini_cheetah_n10_condense
 * assembles densely (A_d^k B_d = P1 + (k + c0) P2), up to rounding.
 *
 * Factorisation (backward Riccati recursion, cost-to-go 1/2 x^T P_t x):
 * @code
 *   P_N = 2 Q
 *   G_t = 2 alpha I + B_t^T P_{t+1} B_t = L_t L_t^T          (nu_t x nu_t Cholesky)
 *   K_t = L_t^-1 B_t^T P_{t+1} A                                (nu_t x 12)
 *   P_t = 2 Q + A^T P_{t+1} A - K_t^T K_t                       (t >= 1)
 * @endcode
 * With the states ordered [roll, pitch, yaw, p | w, v], A = [I F; 0 I] (F = dt diag(R_z^T,
 * I), exact for ZOH and Euler: A_c^2 vanishes on these states), so A^T P A costs three
 * 6 x 6 products. About 3 k multiply-adds per stage with two stance feet, against
 * (3 m)^3 / 6 for a dense Cholesky of H: linear in N instead of cubic. A solve H z = v
 * is one backward and one forward sweep (about (48 + nu_t) nu_t + 72 multiply-adds per
 * stage) and
 * starts its backward sweep at the last stage where v is non-zero.
 *
 * Memory: static, sized by MINI_CHEETAH_N10_N; nothing allocates, prints or exits.
 */


#define MINI_CHEETAH_N10_RIC_NX 12       /**< physical states (gravity state dropped) */
#define MINI_CHEETAH_N10_RIC_NU_MAX 12   /**< inputs of one stage (four stance feet) */

/** @brief A factorised stage-wise Hessian. Declare one (static is fine). */
typedef struct mini_cheetah_n10_ric {
    int n;                                  /**< stages (MINI_CHEETAH_N10_N) */
    int factored;                           /**< 1 after a successful mini_cheetah_n10_ric_factor() */
    int m;                                  /**< stance feet; H is 3 m x 3 m */
    int nu[MINI_CHEETAH_N10_N];                         /**< inputs of stage t (3 x stance feet) */
    int off[MINI_CHEETAH_N10_N + 1];                    /**< offset of stage t in z; off[n] = 3 m */
    int fstage[MINI_CHEETAH_N10_NFEET_MAX];             /**< stage of each stance foot */
    mini_cheetah_n10_real f[36];                        /**< F, 6 x 6 row-major: A = [I F; 0 I] */
    mini_cheetah_n10_real q2[MINI_CHEETAH_N10_RIC_NX];              /**< 2 Q (diagonal) */
    mini_cheetah_n10_real alpha2;                       /**< 2 alpha */
    mini_cheetah_n10_real bt[MINI_CHEETAH_N10_N][MINI_CHEETAH_N10_RIC_NU_MAX * MINI_CHEETAH_N10_RIC_NX]; /**< B_t^T, nu_t x 12 row-major */
    mini_cheetah_n10_real l[MINI_CHEETAH_N10_N][MINI_CHEETAH_N10_RIC_NU_MAX * MINI_CHEETAH_N10_RIC_NU_MAX]; /**< L_t, row-major, lower */
    mini_cheetah_n10_real ldinv[MINI_CHEETAH_N10_N][MINI_CHEETAH_N10_RIC_NU_MAX];  /**< 1 / L_t(i, i) */
    mini_cheetah_n10_real k[MINI_CHEETAH_N10_N][MINI_CHEETAH_N10_RIC_NU_MAX * MINI_CHEETAH_N10_RIC_NX]; /**< K_t, nu_t x 12 row-major */
    /* scratch */
    mini_cheetah_n10_real x[(MINI_CHEETAH_N10_N + 1) * MINI_CHEETAH_N10_RIC_NX];           /**< states of a product */
} mini_cheetah_n10_ric;

/**
 * @brief Loads the stage data of the reduced Hessian of the stance feet @p foot (m
 *        entries, 4 t + leg, ascending, as mini_cheetah_n10_condense lists them): enough for
 *        mini_cheetah_n10_ric_multiply(); mini_cheetah_n10_ric_factor() then factorises it.
 * @param a_d   13 x 13 column-major discrete A (the generated model's output).
 * @param b_d   13 x 12 S column-major discrete B, S = MINI_CHEETAH_N10_N_FEET_SETS foot sets
 *              (column 12 s + 3 leg + axis; step t uses set t when S = N, else 0).
 * @param q     13 state weights (the last, gravity, is ignored).
 * @param alpha input weight.
 * @return 0, or -1 (and m = 0) if m is out of 0..MINI_CHEETAH_N10_NFEET_MAX or @p foot is not
 *         ascending within 0..4 N - 1.
 */
int mini_cheetah_n10_ric_setup(mini_cheetah_n10_ric *r, const double *a_d, const double *b_d, const double *q,
                   double alpha, const int *foot, int m);

/**
 * @brief The backward Riccati recursion on the data of mini_cheetah_n10_ric_setup().
 * @return 0 (and r->factored = 1), or -1 if a pivot of some G_t is not positive and
 *         finite: H is not numerically positive definite, or the data is not finite
 *         (tell the two apart with mini_cheetah_n10_ric_finite()).
 */
int mini_cheetah_n10_ric_factor(mini_cheetah_n10_ric *r);

/** @brief 1 if every datum loaded by mini_cheetah_n10_ric_setup() is finite, else 0. */
int mini_cheetah_n10_ric_finite(const mini_cheetah_n10_ric *r);

/**
 * @brief Solves H z = v in place (3 m entries, stage-major like z).
 * @param last the last stage whose entries of v may be non-zero (n - 1 for a general
 *             right-hand side; larger values are taken as n - 1); entries of later
 *             stages must be zero on entry. Requires a successful mini_cheetah_n10_ric_factor().
 */
void mini_cheetah_n10_ric_solve(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v, int last);

/** @brief out = H z (3 m entries each; out must not alias z). Needs only
 *         mini_cheetah_n10_ric_setup(). */
void mini_cheetah_n10_ric_multiply(mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *z, mini_cheetah_n10_real *out);

/* ---- exact ---- */
/**
 * @file mini_cheetah_n10_exact.h
 * @brief Exact QP solver for the reduced MIT Cheetah MPC QP (Goldfarb-Idnani
 *        dual active set, range-space form, structure-exploiting).
 *
 * Problem (swing-foot variables already removed, m stance feet over the horizon):
 * @code
 *   min_z  1/2 z^T H z + g^T z,     z = [f_0; f_1; ...; f_{m-1}],  nv = 3 m
 *   f_k = (fx, fy, fz) = z[3k], z[3k+1], z[3k+2]
 *   for every foot k, with c = 1/mu:
 *     row 0:  fz + c fx >= 0          normal n = ( c, 0, 1), b = 0
 *     row 1:  fz - c fx >= 0          normal n = (-c, 0, 1), b = 0
 *     row 2:  fz + c fy >= 0          normal n = (0,  c, 1), b = 0
 *     row 3:  fz - c fy >= 0          normal n = (0, -c, 1), b = 0
 *     row 4:  fz >= 0                 normal n = (0, 0,  1), b = 0
 *     row 5:  fz <= fmax_k            normal n = (0, 0, -1), b = -fmax_k
 * @endcode
 * Every row is written n^T f_k >= b. A constraint id is 6 k + row
 * (0 <= id < 6 m). Multipliers lambda_id >= 0 satisfy the KKT conditions
 * H z + g = sum_id lambda_id n_id, lambda_id (n_id^T f_k - b_id) = 0.
 *
 * Array layouts (all row-major, no padding):
 *  - H: nv x nv, element (i, j) at H[i * nv + j]. Only the upper triangle
 *    (j >= i) is read; the full symmetric matrix may be passed.
 *  - g, z: nv, leg/foot-major as above ([k][axis], axis = x, y, z).
 *  - fmax: m, one bound per foot.
 *  - active-set ids: int, 6 k + row; multipliers: 6 m, indexed by id.
 *
 * Memory: the caller owns one ::mini_cheetah_n10_exact_work (e.g. `static mini_cheetah_n10_exact_work w;`),
 * sized at compile time by MINI_CHEETAH_N10_NV_MAX (see mini_cheetah_n10_config.h). A zero-initialised
 * work struct is valid (cold, no stored active set); mini_cheetah_n10_exact_init() makes it so.
 * Nothing allocates, prints or exits; only libm is used.
 *
 * Warm start: after every solve the work keeps the final active set. With
 * settings.warm_start = 1 the next solve starts from it (ids >= 6 m, duplicates
 * and rows linearly dependent on earlier ones are skipped). The caller may also
 * replace it with mini_cheetah_n10_exact_set_active() (e.g. shifted by one MPC step) and read
 * it with mini_cheetah_n10_exact_get_active(). The minimiser z is unique (H > 0), so a warm
 * start changes the work done, never the answer.
 */

#ifdef MINI_CHEETAH_N10_EXACT_RICCATI
#endif

/** Constraint rows per foot (4 pyramid faces, fz >= 0, fz <= fmax). */
#define MINI_CHEETAH_N10_EXACT_ROWS_PER_FOOT 6
/** Most feet a workspace holds (nv = 3 m <= MINI_CHEETAH_N10_NV_MAX). */
#define MINI_CHEETAH_N10_EXACT_M_MAX (MINI_CHEETAH_N10_NV_MAX / 3)
/** Most active constraints: the active set is kept linearly independent (at
 *  most 3 rows per foot), so it never exceeds nv. */
#define MINI_CHEETAH_N10_EXACT_NACT_MAX (3 * MINI_CHEETAH_N10_EXACT_M_MAX)
/** Most ids a warm-start guess holds (every row of every foot). */
#define MINI_CHEETAH_N10_EXACT_NGUESS_MAX (MINI_CHEETAH_N10_EXACT_ROWS_PER_FOOT * MINI_CHEETAH_N10_EXACT_M_MAX)

#ifdef MINI_CHEETAH_N10_USE_FLOAT
#define MINI_CHEETAH_N10_EXACT_TOL_PRIMAL_DEFAULT ((mini_cheetah_n10_real)1e-3) /**< Default settings.tol_primal (N). */
#else
#define MINI_CHEETAH_N10_EXACT_TOL_PRIMAL_DEFAULT ((mini_cheetah_n10_real)1e-9) /**< Default settings.tol_primal (N). */
#endif
/**
 * What ::MINI_CHEETAH_N10_EXACT_SOLVED guarantees: every row of every foot holds, at the returned z,
 * to within this tolerance as a Euclidean distance, (b - n^T f) / |n| <= tol, with
 * tol = 10 tol_primal + 100 eps max(1, max_k fmax_k) (N), and the residuals are finite
 * (checked on the returned z before saying so; else ::MINI_CHEETAH_N10_EXACT_NUMERICAL_ERROR).
 * Double, defaults: 1e-8 N + 2.2e-14 max(1, f_max); float: 1e-2 N + 1.2e-5 max(1, f_max).
 */
#define MINI_CHEETAH_N10_EXACT_TOL_SOLVED(tol_primal, fmax_max) \
    ((mini_cheetah_n10_real)10 * (tol_primal) + (mini_cheetah_n10_real)100 * MINI_CHEETAH_N10_EPS * (fmax_max))
/** Friction coefficients accepted by the solver: MINI_CHEETAH_N10_EXACT_MU_MIN <= mu <= MINI_CHEETAH_N10_EXACT_MU_MAX
 *  (the pyramid normals carry c = 1/mu and |n| = sqrt(1 + c^2) must stay finite). */
#define MINI_CHEETAH_N10_EXACT_MU_MIN ((mini_cheetah_n10_real)1e-6)
/** See MINI_CHEETAH_N10_EXACT_MU_MIN. */
#define MINI_CHEETAH_N10_EXACT_MU_MAX ((mini_cheetah_n10_real)1e6)

/**
 * @brief Solver status, also the return value of mini_cheetah_n10_exact_solve()
 *        (0 = no error).
 */
typedef enum mini_cheetah_n10_exact_status {
    MINI_CHEETAH_N10_EXACT_SOLVED = 0,          /**< z is the minimiser (KKT within tolerance): every
                                         row holds within MINI_CHEETAH_N10_EXACT_TOL_SOLVED. */
    MINI_CHEETAH_N10_EXACT_MAX_ITER = 1,        /**< Iteration budget used up; z is the last
                                         iterate: optimal for the current active set,
                                         lambda >= 0, but some row still violated. */
    MINI_CHEETAH_N10_EXACT_NUMERICAL_ERROR = 2, /**< Cholesky of H failed (H not numerically
                                         positive definite), a step broke down (no
                                         finite step length, or no blocking row where
                                         one is needed), or the final z misses a row by
                                         more than MINI_CHEETAH_N10_EXACT_TOL_SOLVED; z = 0 if H
                                         could not be factored or z was not finite,
                                         else the last iterate. */
    MINI_CHEETAH_N10_EXACT_INVALID_INPUT = 3    /**< Bad argument (NULL pointer, m out of
                                         1..MINI_CHEETAH_N10_EXACT_M_MAX, non-finite H or g,
                                         mu outside [MINI_CHEETAH_N10_EXACT_MU_MIN,
                                         MINI_CHEETAH_N10_EXACT_MU_MAX], fmax <= 0 or non-finite);
                                         z = 0
                                         (z is not written when m is out of range,
                                         as its length is then unknown). */
} mini_cheetah_n10_exact_status;

/** @brief Solver settings; fill with mini_cheetah_n10_exact_default_settings(). */
typedef struct mini_cheetah_n10_exact_settings {
    int max_iter;          /**< Most iterations (active-set changes) of the dual loop.
                                The warm start's own iterations always run (at most
                                1 + the number of guessed rows) and count toward it.
                                Default 1000 (>= 3 nv for nv <= 333). */
    int warm_start;        /**< 1: start from the active set stored in the work
                                (previous solve or mini_cheetah_n10_exact_set_active()). 0: cold.
                                Default 1. */
    int reuse_factor;      /**< 1: H is unchanged since the last call that factored
                                it with the same m, so the stored Cholesky factor is
                                reused (H is then read only for the residuals).
                                Ignored if no valid factor is stored. Default 0. */
    int compute_residuals; /**< 1: compute info.dual_residual and info.objective from
                                one product H z (nv^2 multiply-adds). 0: skip it;
                                dual_residual = -1 and the objective comes from the
                                multipliers. Default 1. */
    mini_cheetah_n10_real tol_primal;  /**< A row counts as violated when its violation, as a
                                Euclidean distance n^T f - b < -tol_primal |n|, in
                                force units (N). Default 1e-9 (double), 1e-3 (float). */
} mini_cheetah_n10_exact_settings;

/** @brief What a solve did. */
typedef struct mini_cheetah_n10_exact_info {
    int status;               /**< ::mini_cheetah_n10_exact_status. */
    int iterations;           /**< Iterations used: one per constraint added or dropped
                                   in the dual active-set loop; a warm start counts one
                                   for building the start plus one per row it drops. */
    int n_active;             /**< Rows in the final active set. */
    mini_cheetah_n10_real primal_residual;/**< max over rows of max(0, b - n^T f) (N). */
    mini_cheetah_n10_real dual_residual;  /**< max_i |(H z + g - sum lambda_id n_id)_i|, or -1 if
                                   settings.compute_residuals = 0. */
    mini_cheetah_n10_real objective;      /**< 1/2 z^T H z + g^T z. */
} mini_cheetah_n10_exact_info;

/**
 * @brief Workspace. Declare one per problem (static is fine); no other memory
 *        is used. q = number of active rows (<= nv), nv = 3 m.
 *
 * Size, with NV = MINI_CHEETAH_N10_NV_MAX a multiple of 3:
 *   (2 NV^2 + NV (NV + 1) / 2 + 10 NV + 1) sizeof(mini_cheetah_n10_real)
 *   + (3 NV + NV / 3 + 4) sizeof(int)
 * e.g. NV = 60: 78 KB, NV = 120: 300 KB, NV = 600: 7.3 MB in double (about half
 * in float); sizeof(mini_cheetah_n10_exact_work) is authoritative.
 */
typedef struct mini_cheetah_n10_exact_work {
#ifndef MINI_CHEETAH_N10_EXACT_RICCATI
    mini_cheetah_n10_real u[MINI_CHEETAH_N10_NV_MAX * MINI_CHEETAH_N10_NV_MAX];  /**< nv x nv, row-major, leading dim nv:
                                                  Cholesky factor, H = U^T U (upper).
                                                  (Stage-wise builds keep H's factor in
                                                  an ::mini_cheetah_n10_ric instead.) */
#endif
    mini_cheetah_n10_real wa[MINI_CHEETAH_N10_EXACT_NACT_MAX * MINI_CHEETAH_N10_NV_MAX]; /**< q x nv, row-major, leading dim
                                                  nv: row i = H^-1 n_{active[i]}. */
    mini_cheetah_n10_real r[MINI_CHEETAH_N10_EXACT_NACT_MAX * (MINI_CHEETAH_N10_EXACT_NACT_MAX + 1) / 2];
                                             /**< q x q upper triangular, packed by
                                                  columns (R(i,j) at j(j+1)/2 + i):
                                                  N_A^T H^-1 N_A = R^T R. */
#ifndef MINI_CHEETAH_N10_EXACT_RICCATI
    mini_cheetah_n10_real udinv[MINI_CHEETAH_N10_NV_MAX];            /**< nv: 1 / U(i, i). */
#endif
    mini_cheetah_n10_real z0[MINI_CHEETAH_N10_NV_MAX];               /**< nv: unconstrained minimiser -H^-1 g. */
    mini_cheetah_n10_real wp[MINI_CHEETAH_N10_NV_MAX];               /**< nv: H^-1 n_p of the row being added. */
    mini_cheetah_n10_real step[MINI_CHEETAH_N10_NV_MAX];             /**< nv: primal step direction; scratch. */
    mini_cheetah_n10_real lam[MINI_CHEETAH_N10_EXACT_NACT_MAX];      /**< q: multipliers of the active rows. */
    mini_cheetah_n10_real y[MINI_CHEETAH_N10_EXACT_NACT_MAX];        /**< q: R^-T N_A^T H^-1 n_p; scratch. */
    mini_cheetah_n10_real rdir[MINI_CHEETAH_N10_EXACT_NACT_MAX];     /**< q: dual step direction; scratch. */
    mini_cheetah_n10_real gc[MINI_CHEETAH_N10_EXACT_NACT_MAX];       /**< q: Givens cosines; scratch. */
    mini_cheetah_n10_real gs[MINI_CHEETAH_N10_EXACT_NACT_MAX];       /**< q: Givens sines; scratch. */
    mini_cheetah_n10_real col[MINI_CHEETAH_N10_EXACT_NACT_MAX + 1];  /**< q + 1: one column of R; scratch. */
    int active[MINI_CHEETAH_N10_EXACT_NACT_MAX];         /**< q: ids (6 k + row) of the active rows,
                                                  in the order of R's columns. */
    int guess[MINI_CHEETAH_N10_EXACT_NGUESS_MAX];        /**< n_guess: warm-start ids. */
    int amask[MINI_CHEETAH_N10_EXACT_M_MAX];             /**< m: bit `row` set when id 6 k + row is
                                                  active. */
    int n_active;                            /**< q. */
    int n_guess;                             /**< Number of ids in guess. */
    int factor_nv;                           /**< nv of the stored factor, 0 if none. */
    int reserved;                            /**< Padding, unused. */
} mini_cheetah_n10_exact_work;

/** @brief Fills @p s with the defaults documented in ::mini_cheetah_n10_exact_settings. */
void mini_cheetah_n10_exact_default_settings(mini_cheetah_n10_exact_settings *s);

/** @brief Resets @p w to the zero state: no stored factor, empty warm-start set.
 *         Cost O(1) (only the counters are touched). */
void mini_cheetah_n10_exact_init(mini_cheetah_n10_exact_work *w);

#ifndef MINI_CHEETAH_N10_EXACT_RICCATI
/**
 * @brief Solves the QP described in this file's header.
 *
 * Cost when no row is violated at the unconstrained minimiser: one Cholesky of H
 * (nv^3 / 6), two triangular solves, one O(nv) constraint sweep (plus one H z
 * product if settings.compute_residuals). Each row added costs two triangular
 * solves (the forward one starts at the row's foot) plus O(q nv); each row
 * dropped O(q nv).
 *
 * @param w     Workspace (keeps the factor and the final active set).
 * @param m     Number of feet, 1 <= m <= MINI_CHEETAH_N10_EXACT_M_MAX; nv = 3 m.
 * @param H     nv x nv row-major, symmetric positive definite (upper triangle read).
 * @param g     nv.
 * @param mu    Friction coefficient, in [MINI_CHEETAH_N10_EXACT_MU_MIN, MINI_CHEETAH_N10_EXACT_MU_MAX].
 * @param fmax  m, per-foot bound on fz, each > 0.
 * @param s     Settings, or NULL for the defaults.
 * @param z     Output, nv: the minimiser (never NaN; 0 on invalid input, not
 *              written if m is out of range).
 * @param info  Output, may be NULL.
 * @return The status (::mini_cheetah_n10_exact_status), 0 = solved.
 */
int mini_cheetah_n10_exact_solve(mini_cheetah_n10_exact_work *w, int m, const mini_cheetah_n10_real *H,
                     const mini_cheetah_n10_real *g, mini_cheetah_n10_real mu, const mini_cheetah_n10_real *fmax,
                     const mini_cheetah_n10_exact_settings *s, mini_cheetah_n10_real *z,
                     mini_cheetah_n10_exact_info *info);
#endif

#ifdef MINI_CHEETAH_N10_EXACT_RICCATI
/**
 * @brief Solves the same QP with H given by its stage-wise factorisation
 *        (mini_cheetah_n10_ric_setup() + mini_cheetah_n10_ric_factor(), see mini_cheetah_n10_riccati.h) instead of a dense matrix: the same
 *        dual active-set iterations, with every H^-1 v a Riccati sweep (O(N)) instead of
 *        two dense triangular solves (O(nv^2)), and no O(nv^3) factorisation.
 *
 * Compiled instead of mini_cheetah_n10_exact_solve() when MINI_CHEETAH_N10_EXACT_RICCATI is defined (generated
 * problems with the stage-wise factorisation). Arguments as mini_cheetah_n10_exact_solve(), with
 * m = H->m; settings.reuse_factor is ignored (the caller owns the factorisation).
 * INVALID_INPUT also when H is NULL or not factored (H->factored = 0). @p H keeps its
 * values (only its scratch arrays are written).
 * @return The status (::mini_cheetah_n10_exact_status), 0 = solved.
 */
int mini_cheetah_n10_exact_solve_stagewise(mini_cheetah_n10_exact_work *w, mini_cheetah_n10_ric *H, const mini_cheetah_n10_real *g,
                               mini_cheetah_n10_real mu, const mini_cheetah_n10_real *fmax,
                               const mini_cheetah_n10_exact_settings *s, mini_cheetah_n10_real *z,
                               mini_cheetah_n10_exact_info *info);
#endif

/**
 * @brief Sets the warm-start active set used by the next solve with
 *        settings.warm_start = 1.
 *
 * @param ids  n ids (6 k + row), in the order they should be tried. Negative
 *             ids, ids >= MINI_CHEETAH_N10_EXACT_NGUESS_MAX and repeats are dropped (so at
 *             most MINI_CHEETAH_N10_EXACT_NGUESS_MAX are kept). ids NULL or n = 0 clears it.
 * @return Number of ids stored.
 */
int mini_cheetah_n10_exact_set_active(mini_cheetah_n10_exact_work *w, const int *ids, int n);

/**
 * @brief Copies the stored warm-start set into @p ids: the active set of the
 *        last solve (at most MINI_CHEETAH_N10_EXACT_NACT_MAX ids), or the set given to
 *        mini_cheetah_n10_exact_set_active() since (room for MINI_CHEETAH_N10_EXACT_NGUESS_MAX ints).
 * @return Number of ids written.
 */
int mini_cheetah_n10_exact_get_active(const mini_cheetah_n10_exact_work *w, int *ids);

/**
 * @brief Writes the multipliers of the last solve into @p lam (6 m, indexed by
 *        id; zero for inactive rows). Valid after a solve that returned SOLVED
 *        (after MAX_ITER: those of the current active set, without the row that
 *        was being added).
 */
void mini_cheetah_n10_exact_get_dual(const mini_cheetah_n10_exact_work *w, int m, mini_cheetah_n10_real *lam);

/** @brief Short English description of a status value (never NULL). */
const char *mini_cheetah_n10_exact_status_message(int status);

/* ---- mpc ---- */
/**
 * @file mini_cheetah_n10_mpc.h
 * @brief One MPC update of the generated problem: parameters in, first-step and
 *        whole-horizon forces out (build the reduced QP, solve it, scatter).
 *
 * Parameters: double p[MINI_CHEETAH_N10_NP], laid out at the MINI_CHEETAH_N10_P_* offsets (row-major arrays).
 * Forces: double u[MINI_CHEETAH_N10_NU], u[12 i + 3 leg + axis], world frame, ground on robot;
 * swing feet get exactly 0. Nothing allocates, prints or exits.
 */


/** @brief Outcome of an update (also the return value of mini_cheetah_n10_solve, 0 = solved). */
typedef enum mini_cheetah_n10_status {
    MINI_CHEETAH_N10_SOLVED = 0,          /**< u is the minimiser (exact) or within tolerance (admm), and
                                   every constraint row holds within the solver's stated
                                   tolerance (checked on the returned forces): exact,
                                   MINI_CHEETAH_N10_EXACT_TOL_SOLVED as a distance (1e-8 N + 2.2e-14
                                   max(1, f_max) in double); ADMM, eps_primal on its rows. */
    MINI_CHEETAH_N10_MAX_ITER = 1,        /**< iteration budget used up; u is the last iterate made
                                   feasible foot by foot (fz clamped to [0, f_max], then fx,
                                   fy to [-mu fz, mu fz]): every friction-pyramid and force-
                                   limit row holds (to rounding), but u is not optimal. */
    MINI_CHEETAH_N10_NUMERICAL_ERROR = 2, /**< factorisation failed or non-finite result; u = 0. */
    MINI_CHEETAH_N10_INVALID_INPUT = 3    /**< a parameter is non-finite or out of range; u = 0. */
} mini_cheetah_n10_status;

/** @brief Settings of one update; fill with mini_cheetah_n10_default_settings(). */
typedef struct mini_cheetah_n10_settings {
    int max_iter;   /**< iteration budget of the QP solver, 0 = its default. */
    int warm_start; /**< 1: seed the solver from the previous update's active set, shifted by
                         warm_shift. Default 0. Measured on MuJoCo trots: where lateral
                         pushes on a mu = 0.3 floor make friction rows bind across the
                         horizon, 13% fewer iterations (1431 vs 1639 over 251 ticks); where
                         only step-0 rows bind (2.5 m/s) the shifted guess is wrong and costs
                         more (160 vs 82); the smooth 1 m/s trot binds nothing. */
    int warm_shift; /**< MPC steps the horizon advanced since that update: the active
                         set of foot (step i, leg) seeds (i - warm_shift, leg). Default 1
                         (consecutive MPC ticks); 0 for the same problem again. */
} mini_cheetah_n10_settings;

/** @brief What an update did. */
typedef struct mini_cheetah_n10_info {
    int status;                /**< ::mini_cheetah_n10_status */
    int iterations;            /**< QP solver iterations */
    int n_stance;              /**< stance feet over the horizon (3 x this QP variables) */
    int n_active;              /**< active constraints at the solution (exact solver) */
    int bad_param;             /**< offset of the first rejected parameter, -1 if none */
    double primal_residual;    /**< max constraint violation [N] */
    double dual_residual;      /**< stationarity residual of the reduced QP */
    double objective;          /**< 1/2 z'Hz + g'z of the reduced QP */
} mini_cheetah_n10_info;

#define MINI_CHEETAH_N10_MODEL_NOUT 7 /**< outputs of the generated model function */

/** @brief Everything an update needs; declare one (static is fine). */
typedef struct mini_cheetah_n10_workspace {
    double x0[13];                              /**< 13 */
    double a_d[13 * 13];                        /**< 13 x 13, column-major */
    double b_d[13 * 12 * MINI_CHEETAH_N10_N_FEET_SETS];     /**< 13 x 12 S, column-major */
    double p1[13 * 12 * MINI_CHEETAH_N10_N_FEET_SETS];      /**< 13 x 12 S */
    double p2[13 * 12 * MINI_CHEETAH_N10_N_FEET_SETS];      /**< 13 x 12 S */
    double q[13];                               /**< 13 */
    double x_ref[13 * MINI_CHEETAH_N10_N];                  /**< 13 x N */
    double model_w[MINI_CHEETAH_N10_MODEL_SZ_W + 1];        /**< CasADi work */
    int model_iw[MINI_CHEETAH_N10_MODEL_SZ_IW + 1];         /**< CasADi int work */
    mini_cheetah_n10_condensed qp;                          /**< reduced QP of the last update */
    mini_cheetah_n10_real z[MINI_CHEETAH_N10_NV_MAX];                   /**< reduced solution */
#ifdef MINI_CHEETAH_N10_SOLVER_ADMM
    mini_cheetah_n10_admm_work solver;                      /**< ADMM workspace */
#else
    mini_cheetah_n10_exact_work solver;                     /**< active-set workspace */
#ifdef MINI_CHEETAH_N10_EXACT_RICCATI
    mini_cheetah_n10_ric ric;                               /**< stage-wise factorisation of H */
#endif
    int act[MINI_CHEETAH_N10_NV_MAX];                       /**< scratch: active ids */
#endif
    int prev_m;                                 /**< stance feet of the previous update, 0 none */
    int prev_foot[MINI_CHEETAH_N10_NFEET_MAX];              /**< their 4 i + leg */
} mini_cheetah_n10_workspace;

/** @brief Fills @p s with the defaults documented in ::mini_cheetah_n10_settings. */
void mini_cheetah_n10_default_settings(mini_cheetah_n10_settings *s);

/** @brief Resets @p ws to the cold state (no warm start). Always returns 0. */
int mini_cheetah_n10_init(mini_cheetah_n10_workspace *ws);

/* Accepted parameter ranges (mini_cheetah_n10_check_params; anything outside is invalid input, u = 0).
 * Physical plausibility with wide margins, and what keeps every QP the model builds
 * finite and solvable in double: outside them (e.g. mu = 1e-200, states of 1e30) the
 * problem is meaningless, not hard. */
#define MINI_CHEETAH_N10_MASS_MIN 1e-2            /**< mass [kg]: 0.01 .. 1e4 */
#define MINI_CHEETAH_N10_MASS_MAX 1e4             /**< see MINI_CHEETAH_N10_MASS_MIN */
#define MINI_CHEETAH_N10_INERTIA_MIN 1e-6         /**< inertia diagonal [kg m^2]: 1e-6 .. 1e4 (and SPD) */
#define MINI_CHEETAH_N10_INERTIA_MAX 1e4          /**< see MINI_CHEETAH_N10_INERTIA_MIN */
#define MINI_CHEETAH_N10_MU_MIN 1e-3              /**< friction coefficient: 0.001 .. 100 */
#define MINI_CHEETAH_N10_MU_MAX 1e2               /**< see MINI_CHEETAH_N10_MU_MIN */
#define MINI_CHEETAH_N10_F_MAX_MIN 1e-3           /**< f_max [N]: 0.001 .. 1e6 */
#define MINI_CHEETAH_N10_F_MAX_MAX 1e6            /**< see MINI_CHEETAH_N10_F_MAX_MIN */
#define MINI_CHEETAH_N10_DT_MIN 1e-4              /**< dt [s]: 1e-4 .. 1 */
#define MINI_CHEETAH_N10_DT_MAX 1.0               /**< see MINI_CHEETAH_N10_DT_MIN */
#define MINI_CHEETAH_N10_ALPHA_MIN 1e-10          /**< force weight alpha: 1e-10 .. 100 */
#define MINI_CHEETAH_N10_ALPHA_MAX 1e2            /**< see MINI_CHEETAH_N10_ALPHA_MIN */
#define MINI_CHEETAH_N10_GRAVITY_MIN 0.1          /**< gravity [m/s^2]: 0.1 .. 100 */
#define MINI_CHEETAH_N10_GRAVITY_MAX 1e2          /**< see MINI_CHEETAH_N10_GRAVITY_MIN */
#define MINI_CHEETAH_N10_WEIGHT_MAX 1e6           /**< state weights: 0 .. 1e6 */
#define MINI_CHEETAH_N10_POSITION_MAX 1e4         /**< |CoM position|, |reference position| [m] per axis */
#define MINI_CHEETAH_N10_VELOCITY_MAX 1e2         /**< |CoM velocity|, |reference velocity| [m/s] per axis */
#define MINI_CHEETAH_N10_ANGULAR_VELOCITY_MAX 1e3 /**< |angular velocity|, |reference| [rad/s] per axis */
#define MINI_CHEETAH_N10_ANGLE_MAX 1e3            /**< |reference roll, pitch, yaw| [rad] (yaw may wind up) */
#define MINI_CHEETAH_N10_FOOT_MAX 10.0            /**< |foot - CoM| [m] per axis */

/**
 * @brief Checks a parameter vector: every entry finite; mass, mu, f_max, dt, alpha,
 *        gravity > 0; weights >= 0; every entry within the ranges above (MINI_CHEETAH_N10_*_MIN,
 *        MINI_CHEETAH_N10_*_MAX); inertia symmetric positive definite; quaternion norm within
 *        1e-2 of 1; contacts 0 or 1.
 * @return -1 if valid, else the offset of the first bad entry.
 */
int mini_cheetah_n10_check_params(const double *p);

/**
 * @brief One MPC update: checks @p p, builds the reduced QP from the generated model,
 *        solves it and writes all forces to @p u (MINI_CHEETAH_N10_NU doubles).
 * @param s settings, or NULL for the defaults. @param info may be NULL.
 * @return ::mini_cheetah_n10_status (0 = solved). On invalid input or numerical error u is all 0.
 */
int mini_cheetah_n10_solve(mini_cheetah_n10_workspace *ws, const double *p, const mini_cheetah_n10_settings *s, double *u, mini_cheetah_n10_info *info);

/**
 * @brief The first half of mini_cheetah_n10_solve, exactly as it runs there: checks @p p and builds
 *        the reduced QP into the workspace (g, and H as its upper triangle or, in
 *        stage-wise builds, as the stage data the Riccati factorisation starts from);
 *        read it with mini_cheetah_n10_get_reduced_qp. Also what benchmarks time as "build"; the
 *        rest of mini_cheetah_n10_solve (factorisation of H, dual active set) is the "solve".
 * @return 0, or MINI_CHEETAH_N10_INVALID_INPUT / MINI_CHEETAH_N10_NUMERICAL_ERROR.
 */
int mini_cheetah_n10_build_qp(mini_cheetah_n10_workspace *ws, const double *p);

/**
 * @brief Copies the reduced QP of the last build: @p foot (m ints, 4 i + leg of each
 *        stance foot), @p h (3m x 3m row-major, full symmetric) and @p g (3m); any may
 *        be NULL. Stage-wise builds never form H: @p h is then computed column by
 *        column from the factorisation (H e_j, O(N) each), so it is exactly the H the
 *        solver used; the solver's scratch vectors are overwritten.
 * @return m, the number of stance feet.
 */
int mini_cheetah_n10_get_reduced_qp(mini_cheetah_n10_workspace *ws, int *foot, double *h, double *g);

/** @brief Short English description of a status (never NULL). */
const char *mini_cheetah_n10_status_message(int status);

/** @brief sizeof(mini_cheetah_n10_workspace), for bindings that allocate it themselves. */
unsigned long mini_cheetah_n10_workspace_size(void);

#ifdef __cplusplus
}
#endif

#endif /* MINI_CHEETAH_N10_H */
