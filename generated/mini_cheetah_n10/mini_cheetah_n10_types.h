/**
 * @file mini_cheetah_n10_types.h
 * @brief Solver-internal types held by mini_cheetah_n10_workspace; included by mini_cheetah_n10.h
 *        (do not include it alone, do not use its members).
 */
#ifndef MINI_CHEETAH_N10_TYPES_H
#define MINI_CHEETAH_N10_TYPES_H

/* ---- Structure of the generated model ---- */
#define MINI_CHEETAH_N10_ZOH_OFFSET 0.5 /**< c0 in A_d^k B_d = P1 + (k + c0) P2 */
#define MINI_CHEETAH_N10_P1_NROWS 6 /**< non-zero rows of P1 */
#define MINI_CHEETAH_N10_P2_NROWS 6 /**< non-zero rows of P2 */
#define MINI_CHEETAH_N10_P_CROSS 0 /**< 1 if P1 and P2 share rows (cross terms needed) */
#define MINI_CHEETAH_N10_MODEL_SZ_ARG 1 /**< arg pointers of mini_cheetah_n10_model */
#define MINI_CHEETAH_N10_MODEL_SZ_RES 7 /**< res pointers of mini_cheetah_n10_model */
#define MINI_CHEETAH_N10_MODEL_SZ_IW 0 /**< int work of mini_cheetah_n10_model */
#define MINI_CHEETAH_N10_MODEL_SZ_W 54 /**< real work of mini_cheetah_n10_model */

/* ---- config ---- */
typedef double mini_cheetah_n10_real;         /**< Scalar type of every array (double build). */
#define MINI_CHEETAH_N10_EPS 2.220446049250313e-16 /**< Machine epsilon of mini_cheetah_n10_real. */

/** Placed before a loop whose trip count is a compile-time size of the model (12 states, the
 *  6 x 6 blocks of F, the structure tables): asks GCC and Clang to unroll it completely, so
 *  its index loads fold to constants. The order of every sum stays the loop's order, so the
 *  results are the same bits. Empty under -Os (__OPTIMIZE_SIZE__: code size first) and for
 *  other compilers. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define MINI_CHEETAH_N10_UNROLL _Pragma("GCC unroll 32")
#else
#define MINI_CHEETAH_N10_UNROLL
#endif

/** Keeps a static function out of line (GCC, Clang): for a body with two callers, so that
 *  its own helpers keep a single call site each and stay inlined into it. */
#if defined(__GNUC__)
#define MINI_CHEETAH_N10_NOINLINE __attribute__((noinline))
#else
#define MINI_CHEETAH_N10_NOINLINE
#endif

/* ---- condense ---- */
/** stance feet in a horizon, at most
 * */
#define MINI_CHEETAH_N10_NFEET_MAX (4 * MINI_CHEETAH_N10_N)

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
    int foot[MINI_CHEETAH_N10_NFEET_MAX]; /**< m: 4 i + leg of each stance foot, ascending */
    mini_cheetah_n10_real g[MINI_CHEETAH_N10_NV_MAX];          /**< 3m */
    /** m: fz upper bound per stance foot
     * */
    mini_cheetah_n10_real fmax[MINI_CHEETAH_N10_NFEET_MAX];
    /* scratch */
    mini_cheetah_n10_real e_sum[MINI_CHEETAH_N10_N + 1][MINI_CHEETAH_N10_NX];   /**< E_j */
    mini_cheetah_n10_real f_sum[MINI_CHEETAH_N10_N + 1][MINI_CHEETAH_N10_NX];   /**< F_j */
} mini_cheetah_n10_condensed;

/* ---- riccati ---- */
#define MINI_CHEETAH_N10_RIC_NX 12       /**< physical states (gravity state dropped) */
#define MINI_CHEETAH_N10_RIC_NU_MAX 12   /**< inputs of one stage (four stance feet) */
#define MINI_CHEETAH_N10_RIC_NF 6        /**< F is NF x NF (the velocity-to-pose block of A) */
/** Entries of F. */
#define MINI_CHEETAH_N10_RIC_F_SIZE (MINI_CHEETAH_N10_RIC_NF * MINI_CHEETAH_N10_RIC_NF)
/** Entries of a packed lower-triangular L_t. */
#define MINI_CHEETAH_N10_RIC_L_SIZE \
    (MINI_CHEETAH_N10_RIC_NU_MAX * (MINI_CHEETAH_N10_RIC_NU_MAX + 1) / 2)
/** The non-zero entries of one row of B^T: their count, then their indices. */
typedef unsigned char mini_cheetah_n10_ric_bnz[MINI_CHEETAH_N10_RIC_NX + 1];

/** @brief A factorised stage-wise Hessian. Declare one (static is fine). */
typedef struct mini_cheetah_n10_ric {
    int n;                                  /**< stages (MINI_CHEETAH_N10_N) */
    int factored; /**< 1 after a successful mini_cheetah_n10_ric_factor() */
    int m;                                  /**< stance feet; H is 3 m x 3 m */
    int nu[MINI_CHEETAH_N10_N];                         /**< inputs of stage t (3 x stance feet) */
    int off[MINI_CHEETAH_N10_N + 1];                    /**< offset of stage t in z; off[n] = 3 m */
    int fstage[MINI_CHEETAH_N10_NFEET_MAX];             /**< stage of each stance foot */
    mini_cheetah_n10_real f[MINI_CHEETAH_N10_RIC_F_SIZE]; /**< F, 6 x 6 row-major: A = [I F; 0 I] */
    int fblock;                             /**< 1 if F = diag(F1, D) exactly (F1 3 x 3, D
                                                 diagonal): products skip its zero blocks */
    mini_cheetah_n10_real q2[MINI_CHEETAH_N10_RIC_NX];              /**< 2 Q (diagonal) */
    mini_cheetah_n10_real alpha2;                       /**< 2 alpha */
    mini_cheetah_n10_real bt[MINI_CHEETAH_N10_N_FEET_SETS][MINI_CHEETAH_N10_RIC_NU_MAX
                                                           * MINI_CHEETAH_N10_RIC_NX];
        /**< B^T of every leg, one
            per
                                                 foot set: row 3 leg + axis, 12 row-major */
    /** non-zero entries of each row of bt
     * */
    mini_cheetah_n10_ric_bnz bnz[MINI_CHEETAH_N10_N_FEET_SETS][MINI_CHEETAH_N10_RIC_NU_MAX];
    unsigned char boff[MINI_CHEETAH_N10_N][MINI_CHEETAH_N10_RIC_NU_MAX];
        /**< offset of input j of stage t in
            that
                                                 stage's rows (brow + bstride t): 12 (3 leg +
                                                 axis), or the caller's
                                                 (mini_cheetah_n10_ric_setup_rows()) */
    const mini_cheetah_n10_real *brow;                  /**< the B^T rows stage t reads start at
                                                 brow + bstride t: bt[set of t], or the
                                                 caller's rows (mini_cheetah_n10_ric_setup_rows())
                                                 */
    const unsigned char *bnzrow; /**< their non-zero lists (mini_cheetah_n10_ric_bnz, 13 bytes
                                                 each): list boff / 12 of stage t at
                                                 bnzrow + nzstride t + 13 (boff / 12) */
    int bstride;                            /**< see brow */
    int nzstride;                           /**< see bnzrow */
    mini_cheetah_n10_real l[MINI_CHEETAH_N10_N][MINI_CHEETAH_N10_RIC_L_SIZE];
        /**< L_t, lower, packed by rows: L(j, e)
            at
                                                 j (j + 1) / 2 + e, e <= j */
    /** 1 / L_t(i, i)
     * */
    mini_cheetah_n10_real ldinv[MINI_CHEETAH_N10_N][MINI_CHEETAH_N10_RIC_NU_MAX];
    mini_cheetah_n10_real k[MINI_CHEETAH_N10_N][MINI_CHEETAH_N10_RIC_NU_MAX
                                                * MINI_CHEETAH_N10_RIC_NX];
        /**< K_t, nu_t x 12 row-major (t >=
            1:
                                                 K_0 would multiply x_0 = 0 only) */
    /* scratch */
    /** states of a product
     * */
    mini_cheetah_n10_real x[(MINI_CHEETAH_N10_N + 1)
                            * MINI_CHEETAH_N10_RIC_NX];
} mini_cheetah_n10_ric;

/* ---- exact ---- */
/** Constraint rows per foot (4 pyramid faces, fz >= 0, fz <= fmax). */
#define MINI_CHEETAH_N10_EXACT_ROWS_PER_FOOT 6
/** Most feet a workspace holds (nv = 3 m <= MINI_CHEETAH_N10_NV_MAX). */
#define MINI_CHEETAH_N10_EXACT_M_MAX (MINI_CHEETAH_N10_NV_MAX / 3)
/** Most active constraints: the active set is kept linearly independent (at
 *  most 3 rows per foot), so it never exceeds nv. */
#define MINI_CHEETAH_N10_EXACT_NACT_MAX (3 * MINI_CHEETAH_N10_EXACT_M_MAX)
/** Most ids a warm-start guess holds (every row of every foot). */
#define MINI_CHEETAH_N10_EXACT_NGUESS_MAX \
    (MINI_CHEETAH_N10_EXACT_ROWS_PER_FOOT * MINI_CHEETAH_N10_EXACT_M_MAX)
/**
 * Rows of W = H^-1 N_A the workspace keeps (`wa`, nv reals each): the first
 * min(q, MINI_CHEETAH_N10_EXACT_W_ROWS) active rows. Products with the other rows cost one more
 * solve
 * with H (stage-wise: O(N)) each, so fewer stored rows trade speed on large active sets for
 * RAM: 0 keeps none (the least RAM, for microcontrollers), MINI_CHEETAH_N10_EXACT_NACT_MAX (the
 * default) every one. The answer does not depend on it (up to rounding). Generated
 * problems fix it (`mpcgen generate --exact-w-rows`); in the source tree, -D sets it.
 */
#if MINI_CHEETAH_N10_EXACT_W_ROWS < 0 \
    || MINI_CHEETAH_N10_EXACT_W_ROWS > MINI_CHEETAH_N10_EXACT_NACT_MAX
#error "MINI_CHEETAH_N10_EXACT_W_ROWS must be in 0..MINI_CHEETAH_N10_EXACT_NACT_MAX"
#endif
/**
 * 1 when `wa` keeps a row for every active row (MINI_CHEETAH_N10_EXACT_W_ROWS =
 * MINI_CHEETAH_N10_EXACT_NACT_MAX).
 * Then a warm start whose first batch has at least MINI_CHEETAH_N10_EXACT_GROWS_AT rows keeps
 * G n_i in `wa` instead of H^-1 n_i, where H^-1 = G^T G: G n is the back sweep of a
 * stage-wise solve (mini_cheetah_n10_ric_solve_back(), from the row's stage down to 0) or U^-T n in
 * dense builds, about a third of a whole solve. S = N_A^T H^-1 N_A is then built from
 * dot products of G rows, and z = z0 + G^T (sum_i lambda_i G n_i) costs one forward sweep
 * per round. The rows become H^-1 n (one forward sweep each) only if the dual loop takes
 * a step after the warm start; a start that ends at the minimiser or hands its set to
 * the PDAS phase never pays for them.
 */
#define MINI_CHEETAH_N10_EXACT_GROWS \
    (MINI_CHEETAH_N10_EXACT_W_ROWS == MINI_CHEETAH_N10_EXACT_NACT_MAX)
/** Smallest first batch of a warm start kept as G rows (see MINI_CHEETAH_N10_EXACT_GROWS): below it
 * the
 *  two forward sweeps of the final z and its refinement cost more than the forward sweeps
 *  saved (measured on the recorded hard sets, bench/README.md). */
#define MINI_CHEETAH_N10_EXACT_GROWS_AT 4

/**
 * Stage-wise builds: when the dual loop meets a large active set (its active rows plus the
 * rows violated at its iterate reach this many; at the start the guess stands for the
 * active rows, and a warm start stops its rounds once its active rows plus the next
 * round's batch would reach it), it switches to a primal-dual active-set
 * (PDAS) phase: each iteration solves the QP with the guessed rows as equalities by one
 * Riccati factorisation of the forces restricted to those rows (T^T H T, T an orthonormal
 * basis per foot, mini_cheetah_n10_ric_setup_rows()), or a dense one when few directions stay free
 * (MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY), reads the multipliers from the gradient, then
 * drops the rows with a negative multiplier and adds every violated row. It stops at the
 * KKT point (the same unique minimiser) or after MINI_CHEETAH_N10_EXACT_PDAS_MAX_ITER iterations,
 * when
 * the dual loop goes on from where it was. 0 disables it (and its workspace). Generated
 * problems fix it; in the source tree, -D sets it.
 */
/** Most iterations of one PDAS phase (see MINI_CHEETAH_N10_EXACT_PDAS_AT). */
#define MINI_CHEETAH_N10_EXACT_PDAS_MAX_ITER 30
/** Active sets the PDAS phase remembers: an iteration that meets one of them again (a
 *  cycle) changes one row only (the most violated joins, else the most negative leaves). */
#define MINI_CHEETAH_N10_EXACT_PDAS_HISTORY 8
#if defined(MINI_CHEETAH_N10_EXACT_RICCATI) && MINI_CHEETAH_N10_EXACT_PDAS_AT > 0
#define MINI_CHEETAH_N10_EXACT_HAVE_PDAS 1
#else
#define MINI_CHEETAH_N10_EXACT_HAVE_PDAS 0
#endif
/**
 * A PDAS iteration whose restricted problem has at most this many unknowns (ny, the forces'
 * free directions: 3 per foot minus its active rows) solves it densely instead of by a
 * Riccati refactorisation: T^T H T is assembled from the stage structure (A^k B =
 * [B1 + k F B2; B2], so each entry is one 18-entry dot product of per-unknown columns) and
 * factored by Cholesky, about 9 ny^2 + ny^3 / 6 multiply-adds against a refactorisation's
 * O(N) with a 12-state constant; the rows of the feet before the first one whose active
 * rows changed are kept from the iteration before. Large active sets leave few unknowns.
 * Costs (D^2 + 18 D + 12) reals and D + 1 ints of workspace (D = this value); 0
 * disables it. Generated problems fix it (`ProblemSpec.exact_pdas_dense`); in the source
 * tree, -D sets it.
 */

#if MINI_CHEETAH_N10_EXACT_HAVE_PDAS
/** @brief PDAS workspace (stage-wise builds with MINI_CHEETAH_N10_EXACT_PDAS_AT > 0); part of
 *         ::mini_cheetah_n10_exact_work. */
typedef struct mini_cheetah_n10_exact_pdas {
    mini_cheetah_n10_ric ric;                            /**< T^T H T (restricted forces) */
    /** its B^T rows, T_f^T B_f^T
     * */
    mini_cheetah_n10_real rows[MINI_CHEETAH_N10_N * MINI_CHEETAH_N10_RIC_NU_MAX
                               * MINI_CHEETAH_N10_RIC_NX];
    /** their non-zero lists
     * */
    mini_cheetah_n10_ric_bnz nz[MINI_CHEETAH_N10_N
                                * MINI_CHEETAH_N10_RIC_NU_MAX];
    /** per foot: null basis T, T(a, j) at 3 a + j
     * */
    mini_cheetah_n10_real t[MINI_CHEETAH_N10_EXACT_M_MAX][9];
    mini_cheetah_n10_real q[MINI_CHEETAH_N10_EXACT_M_MAX][9];
        /**< per foot: orthonormal basis of the
            active
                                                  normals, q_l at 3 l */
    /** per foot: N_A = Q R, R(l, i) at 3 l + i
     * */
    mini_cheetah_n10_real rr[MINI_CHEETAH_N10_EXACT_M_MAX][9];
    /** per foot: particular forces, N_A^T f = b_A
     * */
    mini_cheetah_n10_real fp[MINI_CHEETAH_N10_EXACT_M_MAX][3];
    unsigned char rid[MINI_CHEETAH_N10_EXACT_M_MAX][3];  /**< per foot: its active rows */
    unsigned char nr[MINI_CHEETAH_N10_EXACT_M_MAX];      /**< per foot: how many (the rank) */
    unsigned char boff[MINI_CHEETAH_N10_N
                       * MINI_CHEETAH_N10_RIC_NU_MAX];
        /**< input j of stage t: its row's
            offset
                                                  (slots 3 p + c for the p-th foot of t) */
    /** P_t of the last factorisation
     * */
    mini_cheetah_n10_real pst[MINI_CHEETAH_N10_N * MINI_CHEETAH_N10_RIC_NX
                              * MINI_CHEETAH_N10_RIC_NX];
    /** per foot: rows changed since they were loaded
     * */
    unsigned char dirty[MINI_CHEETAH_N10_EXACT_M_MAX];
    int last;                                /**< latest stage whose rows changed since the
                                                  last factorisation (-1: none) */
    /** hashes of the latest active sets
     * */
    unsigned long seen[MINI_CHEETAH_N10_EXACT_PDAS_HISTORY];
    unsigned char best_rid[MINI_CHEETAH_N10_EXACT_M_MAX][3];
        /**< the active set with the fewest
            negative
                                                  multipliers plus violated rows so far */
    unsigned char best_nr[MINI_CHEETAH_N10_EXACT_M_MAX]; /**< its rows per foot */
    int best_e;                              /**< its count */
    mini_cheetah_n10_real y[MINI_CHEETAH_N10_NV_MAX]; /**< restricted unknowns; scratch */
    mini_cheetah_n10_real z[MINI_CHEETAH_N10_NV_MAX];                /**< PDAS iterate */
    mini_cheetah_n10_real grad[MINI_CHEETAH_N10_NV_MAX];             /**< H z (then + g); scratch */
    mini_cheetah_n10_real lam[MINI_CHEETAH_N10_EXACT_M_MAX][3]; /**< per foot: multipliers of rid */
#if MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY > 0
    /** per unknown of the dense factor: its force direction's state columns weighted by
     *  sqrt(2 Q): U = pose rows of B T, V = pose rows of F (velocity rows of B T), W =
     *  velocity rows of B T (6 each, in that order) */
    mini_cheetah_n10_real dcol[MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY][18];
    /** Cholesky factor L of the dense T^T H T (unknowns of the feet in order), lower,
     *  row-major with row stride MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY */
    mini_cheetah_n10_real dl[MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY
                             * MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY];
    mini_cheetah_n10_real sq[MINI_CHEETAH_N10_RIC_NX];               /**< sqrt(2 Q) */
    int dstage[MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY];    /**< per unknown of L: its stage */
    int dkmin;                               /**< first foot whose rows changed since L was
                                                  made (m: none) */
#endif
} mini_cheetah_n10_exact_pdas;
#endif

/** Default settings.tol_primal (N).
 * */
#define MINI_CHEETAH_N10_EXACT_TOL_PRIMAL_DEFAULT ((mini_cheetah_n10_real)1e-9)
/**
 * What ::MINI_CHEETAH_N10_EXACT_SOLVED guarantees: every row of every foot holds, at the returned
 * z,
 * to within this tolerance as a Euclidean distance, (b - n^T f) / |n| <= tol, with
 * tol = 10 tol_primal + 100 eps max(1, max_k fmax_k) (N), and the residuals are finite
 * (checked on the returned z before saying so; else ::MINI_CHEETAH_N10_EXACT_NUMERICAL_ERROR).
 * Double, defaults: 1e-8 N + 2.2e-14 max(1, f_max); float: 1e-2 N + 1.2e-5 max(1, f_max).
 */
#define MINI_CHEETAH_N10_EXACT_TOL_SOLVED(tol_primal, fmax_max) \
    ((mini_cheetah_n10_real)10 * (tol_primal) + (mini_cheetah_n10_real)100 * MINI_CHEETAH_N10_EPS \
        * (fmax_max))
/** Friction coefficients accepted by the solver: MINI_CHEETAH_N10_EXACT_MU_MIN <= mu <=
 * MINI_CHEETAH_N10_EXACT_MU_MAX
 *  (the pyramid normals carry c = 1/mu and |n| = sqrt(1 + c^2) must stay finite). */
#define MINI_CHEETAH_N10_EXACT_MU_MIN ((mini_cheetah_n10_real)1e-6)
/** See MINI_CHEETAH_N10_EXACT_MU_MIN. */
#define MINI_CHEETAH_N10_EXACT_MU_MAX ((mini_cheetah_n10_real)1e6)

/**
 * @brief Solver status, also the return value of mini_cheetah_n10_exact_solve()
 *        (0 = no error).
 */
typedef enum mini_cheetah_n10_exact_status {
    MINI_CHEETAH_N10_EXACT_SOLVED = 0, /**< z is the minimiser (KKT within tolerance): every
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
                                The warm start's rounds count toward it: a round starts
                                only while iterations remain, and its drops complete.
                                Default 1000 (>= 3 nv for nv <= 333). */
    int warm_start;        /**< 1: start in rounds from the rows violated at the
                                unconstrained minimiser z0 and the active set stored in
                                the work (previous solve or mini_cheetah_n10_exact_set_active();
                                taken
                                whole if it is this solver's own last active set, else
                                only its rows violated at z0), each round adding the rows
                                violated at its start as one batch. 0: cold. Default 1. */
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
                                   per round (building a batch of rows) plus one per row
                                   it drops; the PDAS phase (MINI_CHEETAH_N10_EXACT_PDAS_AT) one per
                                   equality-constrained solve. */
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
 * Size, with NV = MINI_CHEETAH_N10_NV_MAX (a multiple of 3)
 * and W = MINI_CHEETAH_N10_EXACT_W_ROWS:
 *   (W NV + NV (NV + 1) / 2 + 9 NV + 1) sizeof(mini_cheetah_n10_real)
 *   + (NV^2 + NV) sizeof(mini_cheetah_n10_real)    (dense builds only: U and 1 / diag U)
 *   + (3 NV + NV / 3 + 3) sizeof(int) + sizeof(int *)   (plus alignment padding)
 *   + sizeof(int)                      (W = MINI_CHEETAH_N10_EXACT_NACT_MAX: the `grows` flag)
 *   + sizeof(mini_cheetah_n10_exact_pdas)          (stage-wise builds with the PDAS phase on:
 *   65,008 bytes
 *                                       in double at N = 10, 64-bit, 4,520 of them the dense
 *                                       factor's (MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY); linear in
 *                                       N)
 * e.g. NV = 120 (N = 10), stage-wise, double, 64-bit, PDAS off: 183,552 bytes with W = NV,
 * 68,352 with W = 0 (half in float); on a 32-bit MCU a pointer is an int's size.
 * sizeof(mini_cheetah_n10_exact_work) is authoritative.
 */
typedef struct mini_cheetah_n10_exact_work {
#if MINI_CHEETAH_N10_EXACT_W_ROWS > 0
    /** min(q, MINI_CHEETAH_N10_EXACT_W_ROWS) x nv, row-major, leading dim nv:
     *  row i = H^-1 n_{active[i]} (or G n_{active[i]} while `grows`). */
    mini_cheetah_n10_real wa[MINI_CHEETAH_N10_EXACT_W_ROWS * MINI_CHEETAH_N10_NV_MAX];
#endif
    mini_cheetah_n10_real r[MINI_CHEETAH_N10_EXACT_NACT_MAX * (MINI_CHEETAH_N10_EXACT_NACT_MAX + 1)
                            / 2];
                                             /**< q x q upper triangular, packed by
                                                  columns (R(i,j) at j(j+1)/2 + i):
                                                  N_A^T H^-1 N_A = R^T R. */
    mini_cheetah_n10_real z0[MINI_CHEETAH_N10_NV_MAX]; /**< nv: unconstrained minimiser -H^-1 g. */
    mini_cheetah_n10_real wp[MINI_CHEETAH_N10_NV_MAX]; /**< nv: H^-1 n_p of the row being added. */
    mini_cheetah_n10_real step[MINI_CHEETAH_N10_NV_MAX]; /**< nv: primal step direction; scratch. */
    /** q: multipliers of the active rows.
     * */
    mini_cheetah_n10_real lam[MINI_CHEETAH_N10_EXACT_NACT_MAX];
    /** q: R^-T N_A^T H^-1 n_p; scratch.
     * */
    mini_cheetah_n10_real y[MINI_CHEETAH_N10_EXACT_NACT_MAX];
    /** q: dual step direction; scratch.
     * */
    mini_cheetah_n10_real rdir[MINI_CHEETAH_N10_EXACT_NACT_MAX];
    mini_cheetah_n10_real gc[MINI_CHEETAH_N10_EXACT_NACT_MAX]; /**< q: Givens cosines; scratch. */
    mini_cheetah_n10_real gs[MINI_CHEETAH_N10_EXACT_NACT_MAX]; /**< q: Givens sines; scratch. */
    /** q + 1: one column of R; scratch.
     * */
    mini_cheetah_n10_real col[MINI_CHEETAH_N10_EXACT_NACT_MAX
                              + 1];
    int active[MINI_CHEETAH_N10_EXACT_NACT_MAX];         /**< q: ids (6 k + row) of the active rows,
                                                  in the order of R's columns. */
    int guess[MINI_CHEETAH_N10_EXACT_NGUESS_MAX];        /**< n_guess: warm-start ids. */
    int amask[MINI_CHEETAH_N10_EXACT_M_MAX];             /**< m: bit `row` set when id 6 k + row is
                                                  active. */
    int n_active;                            /**< q. */
    int n_guess;                             /**< Number of ids in guess. */
#if MINI_CHEETAH_N10_EXACT_GROWS
    int grows;                               /**< 1 while `wa` holds G n_{active[i]}
                                                  (H^-1 = G^T G, see MINI_CHEETAH_N10_EXACT_GROWS)
                                                  rather than H^-1 n; else 0. */
#endif
    int factor_nv;                           /**< nv of the stored factor, 0 if none. */
    const int *feet;                         /**< m foot ids (4 step + leg) or NULL: see
                                                  mini_cheetah_n10_exact_set_feet(). */
#if MINI_CHEETAH_N10_EXACT_HAVE_PDAS
    mini_cheetah_n10_exact_pdas pd; /**< the PDAS phase (MINI_CHEETAH_N10_EXACT_PDAS_AT) */
#endif
} mini_cheetah_n10_exact_work;

#endif /* MINI_CHEETAH_N10_TYPES_H */
