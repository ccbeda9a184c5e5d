/**
 * @file mini_cheetah_n10_internal.h
 * @brief Declarations the sources of `mini_cheetah_n10` share: linear algebra, condensing,
 *        factorisations, the QP solver and the CasADi model. Not part of the interface.
 */
#ifndef MINI_CHEETAH_N10_INTERNAL_H
#define MINI_CHEETAH_N10_INTERNAL_H

#include "mini_cheetah_n10.h"

/* ---- Structure tables of the generated model ---- */
/** Structurally non-zero entries of A_d (rows, then columns). */
#define MINI_CHEETAH_N10_AD_NNZ 27
#define MINI_CHEETAH_N10_AD_ROWS { \
    0, 1, 2, 3, 4, 5, 0, 1, 2, 6, 0, 1, 2, 7, 0, 1, 2, 8, 3, 9, 4, 10, 5, 11, 5, 11, 12}
#define MINI_CHEETAH_N10_AD_COLS { \
    0, 1, 2, 3, 4, 5, 6, 6, 6, 6, 7, 7, 7, 7, 8, 8, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 12}
/** Non-zero rows of P1 (structure of the generated model). */
#define MINI_CHEETAH_N10_P1_ROWS {6, 7, 8, 9, 10, 11}
/** Non-zero rows of P2. */
#define MINI_CHEETAH_N10_P2_ROWS {0, 1, 2, 3, 4, 5}

/* ---- CasADi model function ---- */
#define casadi_real double

#define casadi_int int

int mini_cheetah_n10_model(const casadi_real** arg, casadi_real** res, casadi_int* iw,
                           casadi_real* w, int mem);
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
int mini_cheetah_n10_model_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw,
                                casadi_int *sz_w);
int mini_cheetah_n10_model_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw,
                                      casadi_int *sz_w);

/* ---- linalg ---- */
/*
 * Small dense linear algebra used by the mpcgen solvers.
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
void mini_cheetah_n10_trsv_upper_t(const mini_cheetah_n10_real *u,
                                   const mini_cheetah_n10_real *dinv, int n, int start,
                       mini_cheetah_n10_real *b);

/** @brief Solves U x = y in place (y becomes x); U upper triangular, n x n,
 *         row-major, dinv its reciprocal diagonal (see mini_cheetah_n10_chol_upper). */
void mini_cheetah_n10_trsv_upper(const mini_cheetah_n10_real *u, const mini_cheetah_n10_real *dinv,
                                 int n, mini_cheetah_n10_real *b);

/**
 * @brief y -= A^T x for an m x n row-major matrix A (x: m, y: n), i.e. y minus
 *        a combination of the rows of A; blocked by 4 rows.
 */
void mini_cheetah_n10_gemtv_sub(const mini_cheetah_n10_real *a, int m, int n,
                                const mini_cheetah_n10_real *x, mini_cheetah_n10_real *y);

/**
 * @brief y = A x for a symmetric n x n row-major matrix of which only the upper
 *        triangle (j >= i) is read. @p x and @p y must not overlap.
 */
void mini_cheetah_n10_symv_upper(const mini_cheetah_n10_real *a, int n,
                                 const mini_cheetah_n10_real *x, mini_cheetah_n10_real *y);

/* ---- condense ---- */
/*
 * The reduced condensed QP (swing-foot variables removed, as MIT does), built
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
 * never forms H (mini_cheetah_n10_internal.h).
 */

/**
 * @brief Builds the reduced QP of @p in into @p out (no allocation).
 * @return 0, or -1 if a weight is negative (sqrt(Q) is used).
 */
int mini_cheetah_n10_condense(const mini_cheetah_n10_condense_input *in,
                              mini_cheetah_n10_condensed *out);

/* ---- riccati ---- */
/*
 * The reduced MPC Hessian H as a stage-wise (Riccati) factorisation:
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
 * the order of mini_cheetah_n10_condense's stance feet. This is exactly the H that
 * mini_cheetah_n10_condense
 * assembles densely (A_d^k B_d = P1 + (k + c0) P2), up to rounding.
 *
 * Factorisation (backward Riccati recursion, cost-to-go 1/2 x^T P_t x):
 * @code
 *   P_N = 2 Q
 *   G_t = 2 alpha I + B_t^T P_{t+1} B_t = L_t L_t^T          (nu_t x nu_t Cholesky)
 *   K_t = L_t^-1 B_t^T P_{t+1} A                                (nu_t x 12, t >= 1)
 *   P_t = 2 Q + A^T P_{t+1} A - K_t^T K_t                       (t >= 1)
 * @endcode
 * With the states ordered [roll, pitch, yaw, p | w, v], A = [I F; 0 I] (F = dt diag(R_z^T,
 * I), exact for ZOH and Euler: A_c^2 vanishes on these states), so A^T P A costs three
 * 6 x 6 products. Products skip the exact zeros of the generated data (F's off-diagonal
 * 3 x 3 blocks, 4 of the 12 entries of each B column), keeping the dense sums' bits.
 * About 2 k multiply-adds per stage with two stance feet (3 k with a dense F and B), against
 * (3 m)^3 / 6 for a dense Cholesky of H: linear in N instead of cubic. A solve H z = v
 * is one backward and one forward sweep (about (48 + nu_t) nu_t + 72 multiply-adds per
 * stage, 24 instead of 72 with F block-diagonal) and
 * starts its backward sweep at the last stage where v is non-zero.
 *
 * Memory: static, sized by MINI_CHEETAH_N10_N; nothing allocates, prints or exits.
 */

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
int mini_cheetah_n10_ric_setup(mini_cheetah_n10_ric *r, const double *a_d, const double *b_d,
                               const double *q,
                   double alpha, const int *foot, int m);

/**
 * @brief Loads a Hessian with the model of @p full (A, Q, alpha) and other inputs: input j
 *        of stage t has the B^T row rows + 144 t + boff[12 t + j] (12 entries; boff a
 *        multiple of 12, below 144) with the non-zero list nz + 13 (12 t + boff[12 t + j] /
 *        12) (an mini_cheetah_n10_ric_bnz), j < nu[t]. With the rows T_f^T B_f^T of orthonormal
 *        bases T_f
 *        of each stance foot's forces, this is the Hessian T^T H T of the same horizon with
 *        the forces restricted to z = T y (the input weight stays 2 alpha I because
 *        T^T T = I). @p rows and @p nz are read by later calls, not copied: they must stay
 *        unchanged while @p r is used (mini_cheetah_n10_ric_refactor() may follow changes).
 * @return 0, or -1 if some nu[t] is outside 0..MINI_CHEETAH_N10_RIC_NU_MAX (r is then not usable).
 */
int mini_cheetah_n10_ric_setup_rows(mini_cheetah_n10_ric *r, const mini_cheetah_n10_ric *full,
                                    const int *nu,
                        const unsigned char *boff, const mini_cheetah_n10_real *rows,
                        const unsigned char *nz);

/**
 * @brief mini_cheetah_n10_ric_factor() that keeps the cost-to-go P_t of every stage t >= 1 in
 *        @p pst (144 reals each, P_t at pst + 144 (t - 1)) and can start at stage @p last:
 *        when only the inputs of stages 0..last changed since the previous
 *        mini_cheetah_n10_ric_refactor() on the same @p r and @p pst, the stages after @p last keep
 *        their factors and the recursion starts from the stored P_{last + 1}.
 *        last >= n - 1 (or after any other change) factorises everything.
 * @return 0 (and r->factored = 1), or -1 as mini_cheetah_n10_ric_factor().
 */
int mini_cheetah_n10_ric_refactor(mini_cheetah_n10_ric *r, int last, mini_cheetah_n10_real *pst);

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

/**
 * @brief The back sweep of mini_cheetah_n10_ric_solve() alone: v <- y = G v in place, where
 *        H^-1 = G^T G (G stage-wise triangular, from the factor), so that
 *        a^T H^-1 b = (G a)^T (G b). G v is zero on the stages after @p last (as v must be).
 *        Requires a successful mini_cheetah_n10_ric_factor().
 */
void mini_cheetah_n10_ric_solve_back(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v, int last);

/**
 * @brief The forward sweep of mini_cheetah_n10_ric_solve() alone: y <- G^T y in place (see
 *        mini_cheetah_n10_ric_solve_back(); mini_cheetah_n10_ric_solve() is the two in turn).
 */
void mini_cheetah_n10_ric_solve_fwd(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v);

/**
 * @brief mini_cheetah_n10_ric_solve_fwd() that also adds the states of its sweep to @p xs: the
 * state
 *        x_t of x_{t+1} = A x_t + B_t u_t (x_0 = 0, u = the result) is added to xs + 12 t,
 *        t = 1..n (xs holds 12 (n + 1) reals, like r->x; xs[0..11] is not touched). With
 *        the Hessian of mini_cheetah_n10_ric_setup_rows() (inputs z = T y), these are the states of
 *        the
 *        full problem's inputs T y: after mini_cheetah_n10_ric_multiply_fwd(full, a) they make
 *        full->x the states of a + T y, ready for mini_cheetah_n10_ric_multiply_adj().
 */
void mini_cheetah_n10_ric_solve_fwd_states(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v,
                                           mini_cheetah_n10_real *xs);

/** @brief out = H z (3 m entries each; out must not alias z). Needs only
 *         mini_cheetah_n10_ric_setup(). It is mini_cheetah_n10_ric_multiply_fwd() then
 *         mini_cheetah_n10_ric_multiply_adj(). */
void mini_cheetah_n10_ric_multiply(mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *z,
                                   mini_cheetah_n10_real *out);

/** @brief The first half of mini_cheetah_n10_ric_multiply(): the states of z into r->x
 *         (x_t at r->x + 12 t, t = 0..n, x_0 = 0). Needs only mini_cheetah_n10_ric_setup(). */
void mini_cheetah_n10_ric_multiply_fwd(mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *z);

/** @brief The second half of mini_cheetah_n10_ric_multiply(): out = H z from the states of z in
 * r->x
 *         (as mini_cheetah_n10_ric_multiply_fwd() leaves them; the adjoint sweep reads x_1..x_n).
 *         out must not alias z. */
void mini_cheetah_n10_ric_multiply_adj(mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *z,
                                       mini_cheetah_n10_real *out);

/* ---- exact ---- */
/*
 * Exact QP solver for the reduced MIT Cheetah MPC QP (Goldfarb-Idnani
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
 * Memory: the caller owns one ::mini_cheetah_n10_exact_work (e.g. `static
 * mini_cheetah_n10_exact_work w;`),
 * sized at compile time by MINI_CHEETAH_N10_NV_MAX (see mini_cheetah_n10_internal.h). A
 * zero-initialised
 * work struct is valid (cold, no stored active set); mini_cheetah_n10_exact_init() makes it so.
 * Nothing allocates, prints or exits; only libm is used.
 *
 * Warm start: after every solve the work keeps the final active set. With
 * settings.warm_start = 1 the next solve starts from it (ids >= 6 m, duplicates
 * and rows linearly dependent on earlier ones are skipped). The caller may also
 * replace it with mini_cheetah_n10_exact_set_active() (e.g. shifted by one MPC step) and read
 * it with mini_cheetah_n10_exact_get_active(). The minimiser z is unique (H > 0), so a warm
 * start changes the work done, never the answer.
 *
 * Large active sets (stage-wise builds): see MINI_CHEETAH_N10_EXACT_PDAS_AT. The phase changes the
 * work
 * done, not the answer or what the status guarantees.
 */

/** @brief Fills @p s with the defaults documented in ::mini_cheetah_n10_exact_settings. */
void mini_cheetah_n10_exact_default_settings(mini_cheetah_n10_exact_settings *s);

/** @brief Resets @p w to the zero state: no stored factor, empty warm-start set.
 *         Cost O(1) (only the counters are touched). */
void mini_cheetah_n10_exact_init(mini_cheetah_n10_exact_work *w);

/**
 * @brief Solves the same QP with H given by its stage-wise factorisation
 *        (mini_cheetah_n10_ric_setup() + mini_cheetah_n10_ric_factor(), see
 *        mini_cheetah_n10_internal.h) instead of a dense matrix: the same
 *        dual active-set iterations, with every H^-1 v a Riccati sweep (O(N)) instead of
 *        two dense triangular solves (O(nv^2)), and no O(nv^3) factorisation.
 *
 * Compiled instead of mini_cheetah_n10_exact_solve() when MINI_CHEETAH_N10_EXACT_RICCATI is defined
 * (generated
 * problems with the stage-wise factorisation). Arguments as mini_cheetah_n10_exact_solve(), with
 * m = H->m; settings.reuse_factor is ignored (the caller owns the factorisation).
 * INVALID_INPUT also when H is NULL or not factored (H->factored = 0). @p H keeps its
 * values (only its scratch arrays are written).
 * @return The status (::mini_cheetah_n10_exact_status), 0 = solved.
 */
int mini_cheetah_n10_exact_solve_stagewise(mini_cheetah_n10_exact_work *w, mini_cheetah_n10_ric *H,
                                           const mini_cheetah_n10_real *g,
                               mini_cheetah_n10_real mu, const mini_cheetah_n10_real *fmax,
                               const mini_cheetah_n10_exact_settings *s, mini_cheetah_n10_real *z,
                               mini_cheetah_n10_exact_info *info);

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
 * @brief Names the stance feet of the next solves, so that the warm start can add, with a
 *        row violated at the unconstrained minimiser, the same row of the same leg one step
 *        earlier or later when that row is close to binding (its slack under half the
 *        violation): friction binds along a stance phase, and that row would otherwise
 *        cost a second round. The pointer is kept, not the ids: they must stay valid and
 *        unchanged while solves use them.
 *
 * @param feet  m foot ids, 4 step + leg, in increasing order (foot k has the forces
 *              3k..3k+2), or NULL (the default after mini_cheetah_n10_exact_init()) for no
 *              neighbours.
 */
void mini_cheetah_n10_exact_set_feet(mini_cheetah_n10_exact_work *w, const int *feet);

/**
 * @brief Copies the stored warm-start set into @p ids: the active set of the
 *        last solve (at most MINI_CHEETAH_N10_EXACT_NACT_MAX ids), or the set given to
 *        mini_cheetah_n10_exact_set_active() since (room for MINI_CHEETAH_N10_EXACT_NGUESS_MAX
 *        ints).
 * @return Number of ids written.
 */
int mini_cheetah_n10_exact_get_active(const mini_cheetah_n10_exact_work *w, int *ids);

/**
 * @brief Writes the multipliers of the last solve into @p lam (6 m, indexed by
 *        id; zero for inactive rows). Valid after a solve that returned SOLVED
 *        (after MAX_ITER: those of the current active set, without the row that
 *        was being added).
 */
void mini_cheetah_n10_exact_get_dual(const mini_cheetah_n10_exact_work *w, int m,
                                     mini_cheetah_n10_real *lam);

/** @brief Short English description of a status value (never NULL). */
const char *mini_cheetah_n10_exact_status_message(int status);

#endif /* MINI_CHEETAH_N10_INTERNAL_H */
