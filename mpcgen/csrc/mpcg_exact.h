/**
 * @file mpcg_exact.h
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
 * Memory: the caller owns one ::mpcg_exact_work (e.g. `static mpcg_exact_work w;`),
 * sized at compile time by MPCG_NV_MAX (see mpcg_config.h). A zero-initialised
 * work struct is valid (cold, no stored active set); mpcg_exact_init() makes it so.
 * Nothing allocates, prints or exits; only libm is used.
 *
 * Warm start: after every solve the work keeps the final active set. With
 * settings.warm_start = 1 the next solve starts from it (ids >= 6 m, duplicates
 * and rows linearly dependent on earlier ones are skipped). The caller may also
 * replace it with mpcg_exact_set_active() (e.g. shifted by one MPC step) and read
 * it with mpcg_exact_get_active(). The minimiser z is unique (H > 0), so a warm
 * start changes the work done, never the answer.
 *
 * Large active sets (stage-wise builds): see MPCG_EXACT_PDAS_AT. The phase changes the work
 * done, not the answer or what the status guarantees.
 */
#ifndef MPCG_EXACT_H
#define MPCG_EXACT_H

#include "mpcg_config.h"
#ifdef MPCG_EXACT_RICCATI
#include "mpcg_riccati.h"
#endif

/** Constraint rows per foot (4 pyramid faces, fz >= 0, fz <= fmax). */
#define MPCG_EXACT_ROWS_PER_FOOT 6
/** Most feet a workspace holds (nv = 3 m <= MPCG_NV_MAX). */
#define MPCG_EXACT_M_MAX (MPCG_NV_MAX / 3)
/** Most active constraints: the active set is kept linearly independent (at
 *  most 3 rows per foot), so it never exceeds nv. */
#define MPCG_EXACT_NACT_MAX (3 * MPCG_EXACT_M_MAX)
/** Most ids a warm-start guess holds (every row of every foot). */
#define MPCG_EXACT_NGUESS_MAX (MPCG_EXACT_ROWS_PER_FOOT * MPCG_EXACT_M_MAX)
/**
 * Rows of W = H^-1 N_A the workspace keeps (`wa`, nv reals each): the first
 * min(q, MPCG_EXACT_W_ROWS) active rows. Products with the other rows cost one more solve
 * with H (stage-wise: O(N)) each, so fewer stored rows trade speed on large active sets for
 * RAM: 0 keeps none (the least RAM, for microcontrollers), MPCG_EXACT_NACT_MAX (the
 * default) every one. The answer does not depend on it (up to rounding). Generated
 * problems fix it (`mpcgen generate --exact-w-rows`); in the source tree, -D sets it.
 */
#ifndef MPCG_EXACT_W_ROWS
#define MPCG_EXACT_W_ROWS MPCG_EXACT_NACT_MAX
#endif
#if MPCG_EXACT_W_ROWS < 0 \
    || MPCG_EXACT_W_ROWS > MPCG_EXACT_NACT_MAX
#error "MPCG_EXACT_W_ROWS must be in 0..MPCG_EXACT_NACT_MAX"
#endif
/**
 * 1 when `wa` keeps a row for every active row (MPCG_EXACT_W_ROWS = MPCG_EXACT_NACT_MAX).
 * Then a warm start whose first batch has at least MPCG_EXACT_GROWS_AT rows keeps
 * G n_i in `wa` instead of H^-1 n_i, where H^-1 = G^T G: G n is the back sweep of a
 * stage-wise solve (mpcg_ric_solve_back(), from the row's stage down to 0) or U^-T n in
 * dense builds, about a third of a whole solve. S = N_A^T H^-1 N_A is then built from
 * dot products of G rows, and z = z0 + G^T (sum_i lambda_i G n_i) costs one forward sweep
 * per round. The rows become H^-1 n (one forward sweep each) only if the dual loop takes
 * a step after the warm start; a start that ends at the minimiser or hands its set to
 * the PDAS phase never pays for them.
 */
#define MPCG_EXACT_GROWS (MPCG_EXACT_W_ROWS == MPCG_EXACT_NACT_MAX)
/** Smallest first batch of a warm start kept as G rows (see MPCG_EXACT_GROWS): below it the
 *  two forward sweeps of the final z and its refinement cost more than the forward sweeps
 *  saved (measured on the recorded hard sets, bench/README.md). */
#define MPCG_EXACT_GROWS_AT 4

/**
 * Stage-wise builds: when the dual loop meets a large active set (its active rows plus the
 * rows violated at its iterate reach this many; at the start the guess stands for the
 * active rows, and a warm start stops its rounds once its active rows plus the next
 * round's batch would reach it), it switches to a primal-dual active-set
 * (PDAS) phase: each iteration solves the QP with the guessed rows as equalities by one
 * Riccati factorisation of the forces restricted to those rows (T^T H T, T an orthonormal
 * basis per foot, mpcg_ric_setup_rows()), or a dense one when few directions stay free
 * (MPCG_EXACT_PDAS_DENSE_NY), reads the multipliers from the gradient, then
 * drops the rows with a negative multiplier and adds every violated row. It stops at the
 * KKT point (the same unique minimiser) or after MPCG_EXACT_PDAS_MAX_ITER iterations, when
 * the dual loop goes on from where it was. 0 disables it (and its workspace). Generated
 * problems fix it; in the source tree, -D sets it.
 */
#ifndef MPCG_EXACT_PDAS_AT
#define MPCG_EXACT_PDAS_AT 36
#endif
/** Most iterations of one PDAS phase (see MPCG_EXACT_PDAS_AT). */
#define MPCG_EXACT_PDAS_MAX_ITER 30
/** Active sets the PDAS phase remembers: an iteration that meets one of them again (a
 *  cycle) changes one row only (the most violated joins, else the most negative leaves). */
#define MPCG_EXACT_PDAS_HISTORY 8
#if defined(MPCG_EXACT_RICCATI) && MPCG_EXACT_PDAS_AT > 0
#define MPCG_EXACT_HAVE_PDAS 1
#else
#define MPCG_EXACT_HAVE_PDAS 0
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
#ifndef MPCG_EXACT_PDAS_DENSE_NY
#define MPCG_EXACT_PDAS_DENSE_NY 16
#endif

#if MPCG_EXACT_HAVE_PDAS
/** @brief PDAS workspace (stage-wise builds with MPCG_EXACT_PDAS_AT > 0); part of
 *         ::mpcg_exact_work. */
typedef struct mpcg_exact_pdas {
    mpcg_ric ric;                            /**< T^T H T (restricted forces) */
    mpcg_real rows[MPCG_N * MPCG_RIC_NU_MAX * MPCG_RIC_NX]; /**< its B^T rows, T_f^T B_f^T */
    mpcg_ric_bnz nz[MPCG_N * MPCG_RIC_NU_MAX]; /**< their non-zero lists */
    mpcg_real t[MPCG_EXACT_M_MAX][9];        /**< per foot: null basis T, T(a, j) at 3 a + j */
    mpcg_real q[MPCG_EXACT_M_MAX][9];        /**< per foot: orthonormal basis of the active
                                                  normals, q_l at 3 l */
    mpcg_real rr[MPCG_EXACT_M_MAX][9];       /**< per foot: N_A = Q R, R(l, i) at 3 l + i */
    mpcg_real fp[MPCG_EXACT_M_MAX][3];       /**< per foot: particular forces, N_A^T f = b_A */
    unsigned char rid[MPCG_EXACT_M_MAX][3];  /**< per foot: its active rows */
    unsigned char nr[MPCG_EXACT_M_MAX];      /**< per foot: how many (the rank) */
    unsigned char boff[MPCG_N * MPCG_RIC_NU_MAX]; /**< input j of stage t: its row's offset
                                                  (slots 3 p + c for the p-th foot of t) */
    mpcg_real pst[MPCG_N * MPCG_RIC_NX * MPCG_RIC_NX]; /**< P_t of the last factorisation */
    unsigned char dirty[MPCG_EXACT_M_MAX];   /**< per foot: rows changed since they were loaded */
    int last;                                /**< latest stage whose rows changed since the
                                                  last factorisation (-1: none) */
    unsigned long seen[MPCG_EXACT_PDAS_HISTORY]; /**< hashes of the latest active sets */
    unsigned char best_rid[MPCG_EXACT_M_MAX][3]; /**< the active set with the fewest negative
                                                  multipliers plus violated rows so far */
    unsigned char best_nr[MPCG_EXACT_M_MAX]; /**< its rows per foot */
    int best_e;                              /**< its count */
    mpcg_real y[MPCG_NV_MAX];                /**< restricted unknowns; scratch */
    mpcg_real z[MPCG_NV_MAX];                /**< PDAS iterate */
    mpcg_real grad[MPCG_NV_MAX];             /**< H z (then + g); scratch */
    mpcg_real lam[MPCG_EXACT_M_MAX][3];      /**< per foot: multipliers of rid */
#if MPCG_EXACT_PDAS_DENSE_NY > 0
    /** per unknown of the dense factor: its force direction's state columns weighted by
     *  sqrt(2 Q): U = pose rows of B T, V = pose rows of F (velocity rows of B T), W =
     *  velocity rows of B T (6 each, in that order) */
    mpcg_real dcol[MPCG_EXACT_PDAS_DENSE_NY][18];
    /** Cholesky factor L of the dense T^T H T (unknowns of the feet in order), lower,
     *  row-major with row stride MPCG_EXACT_PDAS_DENSE_NY */
    mpcg_real dl[MPCG_EXACT_PDAS_DENSE_NY * MPCG_EXACT_PDAS_DENSE_NY];
    mpcg_real sq[MPCG_RIC_NX];               /**< sqrt(2 Q) */
    int dstage[MPCG_EXACT_PDAS_DENSE_NY];    /**< per unknown of L: its stage */
    int dkmin;                               /**< first foot whose rows changed since L was
                                                  made (m: none) */
#endif
} mpcg_exact_pdas;
#endif

#ifdef MPCG_USE_FLOAT
#define MPCG_EXACT_TOL_PRIMAL_DEFAULT ((mpcg_real)1e-3) /**< Default settings.tol_primal (N). */
#else
#define MPCG_EXACT_TOL_PRIMAL_DEFAULT ((mpcg_real)1e-9) /**< Default settings.tol_primal (N). */
#endif
/**
 * What ::MPCG_EXACT_SOLVED guarantees: every row of every foot holds, at the returned z,
 * to within this tolerance as a Euclidean distance, (b - n^T f) / |n| <= tol, with
 * tol = 10 tol_primal + 100 eps max(1, max_k fmax_k) (N), and the residuals are finite
 * (checked on the returned z before saying so; else ::MPCG_EXACT_NUMERICAL_ERROR).
 * Double, defaults: 1e-8 N + 2.2e-14 max(1, f_max); float: 1e-2 N + 1.2e-5 max(1, f_max).
 */
#define MPCG_EXACT_TOL_SOLVED(tol_primal, fmax_max) \
    ((mpcg_real)10 * (tol_primal) + (mpcg_real)100 * MPCG_EPS * (fmax_max))
/** Friction coefficients accepted by the solver: MPCG_EXACT_MU_MIN <= mu <= MPCG_EXACT_MU_MAX
 *  (the pyramid normals carry c = 1/mu and |n| = sqrt(1 + c^2) must stay finite). */
#define MPCG_EXACT_MU_MIN ((mpcg_real)1e-6)
/** See MPCG_EXACT_MU_MIN. */
#define MPCG_EXACT_MU_MAX ((mpcg_real)1e6)

/**
 * @brief Solver status, also the return value of mpcg_exact_solve()
 *        (0 = no error).
 */
typedef enum mpcg_exact_status {
    MPCG_EXACT_SOLVED = 0,          /**< z is the minimiser (KKT within tolerance): every
                                         row holds within MPCG_EXACT_TOL_SOLVED. */
    MPCG_EXACT_MAX_ITER = 1,        /**< Iteration budget used up; z is the last
                                         iterate: optimal for the current active set,
                                         lambda >= 0, but some row still violated. */
    MPCG_EXACT_NUMERICAL_ERROR = 2, /**< Cholesky of H failed (H not numerically
                                         positive definite), a step broke down (no
                                         finite step length, or no blocking row where
                                         one is needed), or the final z misses a row by
                                         more than MPCG_EXACT_TOL_SOLVED; z = 0 if H
                                         could not be factored or z was not finite,
                                         else the last iterate. */
    MPCG_EXACT_INVALID_INPUT = 3    /**< Bad argument (NULL pointer, m out of
                                         1..MPCG_EXACT_M_MAX, non-finite H or g,
                                         mu outside [MPCG_EXACT_MU_MIN,
                                         MPCG_EXACT_MU_MAX], fmax <= 0 or non-finite);
                                         z = 0
                                         (z is not written when m is out of range,
                                         as its length is then unknown). */
} mpcg_exact_status;

/** @brief Solver settings; fill with mpcg_exact_default_settings(). */
typedef struct mpcg_exact_settings {
    int max_iter;          /**< Most iterations (active-set changes) of the dual loop.
                                The warm start's rounds count toward it: a round starts
                                only while iterations remain, and its drops complete.
                                Default 1000 (>= 3 nv for nv <= 333). */
    int warm_start;        /**< 1: start in rounds from the rows violated at the
                                unconstrained minimiser z0 and the active set stored in
                                the work (previous solve or mpcg_exact_set_active(); taken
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
    mpcg_real tol_primal;  /**< A row counts as violated when its violation, as a
                                Euclidean distance n^T f - b < -tol_primal |n|, in
                                force units (N). Default 1e-9 (double), 1e-3 (float). */
} mpcg_exact_settings;

/** @brief What a solve did. */
typedef struct mpcg_exact_info {
    int status;               /**< ::mpcg_exact_status. */
    int iterations;           /**< Iterations used: one per constraint added or dropped
                                   in the dual active-set loop; a warm start counts one
                                   per round (building a batch of rows) plus one per row
                                   it drops; the PDAS phase (MPCG_EXACT_PDAS_AT) one per
                                   equality-constrained solve. */
    int n_active;             /**< Rows in the final active set. */
    mpcg_real primal_residual;/**< max over rows of max(0, b - n^T f) (N). */
    mpcg_real dual_residual;  /**< max_i |(H z + g - sum lambda_id n_id)_i|, or -1 if
                                   settings.compute_residuals = 0. */
    mpcg_real objective;      /**< 1/2 z^T H z + g^T z. */
} mpcg_exact_info;

/**
 * @brief Workspace. Declare one per problem (static is fine); no other memory
 *        is used. q = number of active rows (<= nv), nv = 3 m.
 *
 * Size, with NV = MPCG_NV_MAX (a multiple of 3)
 * and W = MPCG_EXACT_W_ROWS:
 *   (W NV + NV (NV + 1) / 2 + 9 NV + 1) sizeof(mpcg_real)
 *   + (NV^2 + NV) sizeof(mpcg_real)    (dense builds only: U and 1 / diag U)
 *   + (3 NV + NV / 3 + 3) sizeof(int) + sizeof(int *)   (plus alignment padding)
 *   + sizeof(int)                      (W = MPCG_EXACT_NACT_MAX: the `grows` flag)
 *   + sizeof(mpcg_exact_pdas)          (stage-wise builds with the PDAS phase on: 65,008 bytes
 *                                       in double at N = 10, 64-bit, 4,520 of them the dense
 *                                       factor's (MPCG_EXACT_PDAS_DENSE_NY); linear in N)
 * e.g. NV = 120 (N = 10), stage-wise, double, 64-bit, PDAS off: 183,552 bytes with W = NV,
 * 68,352 with W = 0 (half in float); on a 32-bit MCU a pointer is an int's size.
 * sizeof(mpcg_exact_work) is authoritative.
 */
typedef struct mpcg_exact_work {
#ifndef MPCG_EXACT_RICCATI
    mpcg_real u[MPCG_NV_MAX * MPCG_NV_MAX];  /**< nv x nv, row-major, leading dim nv:
                                                  Cholesky factor, H = U^T U (upper).
                                                  (Stage-wise builds keep H's factor in
                                                  an ::mpcg_ric instead.) */
#endif
#if MPCG_EXACT_W_ROWS > 0
    /** min(q, MPCG_EXACT_W_ROWS) x nv, row-major, leading dim nv:
     *  row i = H^-1 n_{active[i]} (or G n_{active[i]} while `grows`). */
    mpcg_real wa[MPCG_EXACT_W_ROWS * MPCG_NV_MAX];
#endif
    mpcg_real r[MPCG_EXACT_NACT_MAX * (MPCG_EXACT_NACT_MAX + 1) / 2];
                                             /**< q x q upper triangular, packed by
                                                  columns (R(i,j) at j(j+1)/2 + i):
                                                  N_A^T H^-1 N_A = R^T R. */
#ifndef MPCG_EXACT_RICCATI
    mpcg_real udinv[MPCG_NV_MAX];            /**< nv: 1 / U(i, i). */
#endif
    mpcg_real z0[MPCG_NV_MAX];               /**< nv: unconstrained minimiser -H^-1 g. */
    mpcg_real wp[MPCG_NV_MAX];               /**< nv: H^-1 n_p of the row being added. */
    mpcg_real step[MPCG_NV_MAX];             /**< nv: primal step direction; scratch. */
    mpcg_real lam[MPCG_EXACT_NACT_MAX];      /**< q: multipliers of the active rows. */
    mpcg_real y[MPCG_EXACT_NACT_MAX];        /**< q: R^-T N_A^T H^-1 n_p; scratch. */
    mpcg_real rdir[MPCG_EXACT_NACT_MAX];     /**< q: dual step direction; scratch. */
    mpcg_real gc[MPCG_EXACT_NACT_MAX];       /**< q: Givens cosines; scratch. */
    mpcg_real gs[MPCG_EXACT_NACT_MAX];       /**< q: Givens sines; scratch. */
    mpcg_real col[MPCG_EXACT_NACT_MAX + 1];  /**< q + 1: one column of R; scratch. */
    int active[MPCG_EXACT_NACT_MAX];         /**< q: ids (6 k + row) of the active rows,
                                                  in the order of R's columns. */
    int guess[MPCG_EXACT_NGUESS_MAX];        /**< n_guess: warm-start ids. */
    int amask[MPCG_EXACT_M_MAX];             /**< m: bit `row` set when id 6 k + row is
                                                  active. */
    int n_active;                            /**< q. */
    int n_guess;                             /**< Number of ids in guess. */
#if MPCG_EXACT_GROWS
    int grows;                               /**< 1 while `wa` holds G n_{active[i]}
                                                  (H^-1 = G^T G, see MPCG_EXACT_GROWS)
                                                  rather than H^-1 n; else 0. */
#endif
    int factor_nv;                           /**< nv of the stored factor, 0 if none. */
    const int *feet;                         /**< m foot ids (4 step + leg) or NULL: see
                                                  mpcg_exact_set_feet(). */
#if MPCG_EXACT_HAVE_PDAS
    mpcg_exact_pdas pd;                      /**< the PDAS phase (MPCG_EXACT_PDAS_AT) */
#endif
} mpcg_exact_work;

/** @brief Fills @p s with the defaults documented in ::mpcg_exact_settings. */
void mpcg_exact_default_settings(mpcg_exact_settings *s);

/** @brief Resets @p w to the zero state: no stored factor, empty warm-start set.
 *         Cost O(1) (only the counters are touched). */
void mpcg_exact_init(mpcg_exact_work *w);

#ifndef MPCG_EXACT_RICCATI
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
 * @param m     Number of feet, 1 <= m <= MPCG_EXACT_M_MAX; nv = 3 m.
 * @param H     nv x nv row-major, symmetric positive definite (upper triangle read).
 * @param g     nv.
 * @param mu    Friction coefficient, in [MPCG_EXACT_MU_MIN, MPCG_EXACT_MU_MAX].
 * @param fmax  m, per-foot bound on fz, each > 0.
 * @param s     Settings, or NULL for the defaults.
 * @param z     Output, nv: the minimiser (never NaN; 0 on invalid input, not
 *              written if m is out of range).
 * @param info  Output, may be NULL.
 * @return The status (::mpcg_exact_status), 0 = solved.
 */
int mpcg_exact_solve(mpcg_exact_work *w, int m, const mpcg_real *H,
                     const mpcg_real *g, mpcg_real mu, const mpcg_real *fmax,
                     const mpcg_exact_settings *s, mpcg_real *z,
                     mpcg_exact_info *info);
#endif

#ifdef MPCG_EXACT_RICCATI
/**
 * @brief Solves the same QP with H given by its stage-wise factorisation
 *        (mpcg_ric_setup() + mpcg_ric_factor(), see mpcg_riccati.h) instead of a dense matrix: the same
 *        dual active-set iterations, with every H^-1 v a Riccati sweep (O(N)) instead of
 *        two dense triangular solves (O(nv^2)), and no O(nv^3) factorisation.
 *
 * Compiled instead of mpcg_exact_solve() when MPCG_EXACT_RICCATI is defined (generated
 * problems with the stage-wise factorisation). Arguments as mpcg_exact_solve(), with
 * m = H->m; settings.reuse_factor is ignored (the caller owns the factorisation).
 * INVALID_INPUT also when H is NULL or not factored (H->factored = 0). @p H keeps its
 * values (only its scratch arrays are written).
 * @return The status (::mpcg_exact_status), 0 = solved.
 */
int mpcg_exact_solve_stagewise(mpcg_exact_work *w, mpcg_ric *H, const mpcg_real *g,
                               mpcg_real mu, const mpcg_real *fmax,
                               const mpcg_exact_settings *s, mpcg_real *z,
                               mpcg_exact_info *info);
#endif

/**
 * @brief Sets the warm-start active set used by the next solve with
 *        settings.warm_start = 1.
 *
 * @param ids  n ids (6 k + row), in the order they should be tried. Negative
 *             ids, ids >= MPCG_EXACT_NGUESS_MAX and repeats are dropped (so at
 *             most MPCG_EXACT_NGUESS_MAX are kept). ids NULL or n = 0 clears it.
 * @return Number of ids stored.
 */
int mpcg_exact_set_active(mpcg_exact_work *w, const int *ids, int n);

/**
 * @brief Names the stance feet of the next solves, so that the warm start can add, with a
 *        row violated at the unconstrained minimiser, the same row of the same leg one step
 *        earlier or later when that row is close to binding (its slack under half the
 *        violation): friction binds along a stance phase, and that row would otherwise
 *        cost a second round. The pointer is kept, not the ids: they must stay valid and
 *        unchanged while solves use them.
 *
 * @param feet  m foot ids, 4 step + leg, in increasing order (foot k has the forces
 *              3k..3k+2), or NULL (the default after mpcg_exact_init()) for no neighbours.
 */
void mpcg_exact_set_feet(mpcg_exact_work *w, const int *feet);

/**
 * @brief Copies the stored warm-start set into @p ids: the active set of the
 *        last solve (at most MPCG_EXACT_NACT_MAX ids), or the set given to
 *        mpcg_exact_set_active() since (room for MPCG_EXACT_NGUESS_MAX ints).
 * @return Number of ids written.
 */
int mpcg_exact_get_active(const mpcg_exact_work *w, int *ids);

/**
 * @brief Writes the multipliers of the last solve into @p lam (6 m, indexed by
 *        id; zero for inactive rows). Valid after a solve that returned SOLVED
 *        (after MAX_ITER: those of the current active set, without the row that
 *        was being added).
 */
void mpcg_exact_get_dual(const mpcg_exact_work *w, int m, mpcg_real *lam);

/** @brief Short English description of a status value (never NULL). */
const char *mpcg_exact_status_message(int status);

#endif /* MPCG_EXACT_H */
