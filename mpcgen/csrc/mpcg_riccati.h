/**
 * @file mpcg_riccati.h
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
 * the order of mpcg_condense's stance feet. This is exactly the H that mpcg_condense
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
 * Memory: static, sized by MPCG_N; nothing allocates, prints or exits.
 */
#ifndef MPCG_RICCATI_H
#define MPCG_RICCATI_H

#include "mpcg_config.h"
#include "mpcg_condense.h"

#define MPCG_RIC_NX 12       /**< physical states (gravity state dropped) */
#define MPCG_RIC_NU_MAX 12   /**< inputs of one stage (four stance feet) */
#define MPCG_RIC_NF 6        /**< F is NF x NF (the velocity-to-pose block of A) */
/** Entries of F. */
#define MPCG_RIC_F_SIZE (MPCG_RIC_NF * MPCG_RIC_NF)
/** Entries of a packed lower-triangular L_t. */
#define MPCG_RIC_L_SIZE (MPCG_RIC_NU_MAX * (MPCG_RIC_NU_MAX + 1) / 2)
/** The non-zero entries of one row of B^T: their count, then their indices. */
typedef unsigned char mpcg_ric_bnz[MPCG_RIC_NX + 1];

/** @brief A factorised stage-wise Hessian. Declare one (static is fine). */
typedef struct mpcg_ric {
    int n;                                  /**< stages (MPCG_N) */
    int factored;                           /**< 1 after a successful mpcg_ric_factor() */
    int m;                                  /**< stance feet; H is 3 m x 3 m */
    int nu[MPCG_N];                         /**< inputs of stage t (3 x stance feet) */
    int off[MPCG_N + 1];                    /**< offset of stage t in z; off[n] = 3 m */
    int fstage[MPCG_NFEET_MAX];             /**< stage of each stance foot */
    mpcg_real f[MPCG_RIC_F_SIZE];           /**< F, 6 x 6 row-major: A = [I F; 0 I] */
    int fblock;                             /**< 1 if F = diag(F1, D) exactly (F1 3 x 3, D
                                                 diagonal): products skip its zero blocks */
    mpcg_real q2[MPCG_RIC_NX];              /**< 2 Q (diagonal) */
    mpcg_real alpha2;                       /**< 2 alpha */
    mpcg_real bt[MPCG_N_FEET_SETS][MPCG_RIC_NU_MAX * MPCG_RIC_NX]; /**< B^T of every leg, one per
                                                 foot set: row 3 leg + axis, 12 row-major */
    mpcg_ric_bnz bnz[MPCG_N_FEET_SETS][MPCG_RIC_NU_MAX]; /**< non-zero entries of each row of bt */
    unsigned char boff[MPCG_N][MPCG_RIC_NU_MAX]; /**< offset of input j of stage t in that
                                                 stage's rows (brow + bstride t): 12 (3 leg +
                                                 axis), or the caller's (mpcg_ric_setup_rows()) */
    const mpcg_real *brow;                  /**< the B^T rows stage t reads start at
                                                 brow + bstride t: bt[set of t], or the
                                                 caller's rows (mpcg_ric_setup_rows()) */
    const unsigned char *bnzrow;            /**< their non-zero lists (mpcg_ric_bnz, 13 bytes
                                                 each): list boff / 12 of stage t at
                                                 bnzrow + nzstride t + 13 (boff / 12) */
    int bstride;                            /**< see brow */
    int nzstride;                           /**< see bnzrow */
    mpcg_real l[MPCG_N][MPCG_RIC_L_SIZE];   /**< L_t, lower, packed by rows: L(j, e) at
                                                 j (j + 1) / 2 + e, e <= j */
    mpcg_real ldinv[MPCG_N][MPCG_RIC_NU_MAX];  /**< 1 / L_t(i, i) */
    mpcg_real k[MPCG_N][MPCG_RIC_NU_MAX * MPCG_RIC_NX]; /**< K_t, nu_t x 12 row-major (t >= 1:
                                                 K_0 would multiply x_0 = 0 only) */
    /* scratch */
    mpcg_real x[(MPCG_N + 1) * MPCG_RIC_NX];           /**< states of a product */
} mpcg_ric;

/**
 * @brief Loads the stage data of the reduced Hessian of the stance feet @p foot (m
 *        entries, 4 t + leg, ascending, as mpcg_condense lists them): enough for
 *        mpcg_ric_multiply(); mpcg_ric_factor() then factorises it.
 * @param a_d   13 x 13 column-major discrete A (the generated model's output).
 * @param b_d   13 x 12 S column-major discrete B, S = MPCG_N_FEET_SETS foot sets
 *              (column 12 s + 3 leg + axis; step t uses set t when S = N, else 0).
 * @param q     13 state weights (the last, gravity, is ignored).
 * @param alpha input weight.
 * @return 0, or -1 (and m = 0) if m is out of 0..MPCG_NFEET_MAX or @p foot is not
 *         ascending within 0..4 N - 1.
 */
int mpcg_ric_setup(mpcg_ric *r, const double *a_d, const double *b_d, const double *q,
                   double alpha, const int *foot, int m);

/**
 * @brief Loads a Hessian with the model of @p full (A, Q, alpha) and other inputs: input j
 *        of stage t has the B^T row rows + 144 t + boff[12 t + j] (12 entries; boff a
 *        multiple of 12, below 144) with the non-zero list nz + 13 (12 t + boff[12 t + j] /
 *        12) (an mpcg_ric_bnz), j < nu[t]. With the rows T_f^T B_f^T of orthonormal bases T_f
 *        of each stance foot's forces, this is the Hessian T^T H T of the same horizon with
 *        the forces restricted to z = T y (the input weight stays 2 alpha I because
 *        T^T T = I). @p rows and @p nz are read by later calls, not copied: they must stay
 *        unchanged while @p r is used (mpcg_ric_refactor() may follow changes).
 * @return 0, or -1 if some nu[t] is outside 0..MPCG_RIC_NU_MAX (r is then not usable).
 */
int mpcg_ric_setup_rows(mpcg_ric *r, const mpcg_ric *full, const int *nu,
                        const unsigned char *boff, const mpcg_real *rows,
                        const unsigned char *nz);

/**
 * @brief mpcg_ric_factor() that keeps the cost-to-go P_t of every stage t >= 1 in
 *        @p pst (144 reals each, P_t at pst + 144 (t - 1)) and can start at stage @p last:
 *        when only the inputs of stages 0..last changed since the previous
 *        mpcg_ric_refactor() on the same @p r and @p pst, the stages after @p last keep
 *        their factors and the recursion starts from the stored P_{last + 1}.
 *        last >= n - 1 (or after any other change) factorises everything.
 * @return 0 (and r->factored = 1), or -1 as mpcg_ric_factor().
 */
int mpcg_ric_refactor(mpcg_ric *r, int last, mpcg_real *pst);

/**
 * @brief The backward Riccati recursion on the data of mpcg_ric_setup().
 * @return 0 (and r->factored = 1), or -1 if a pivot of some G_t is not positive and
 *         finite: H is not numerically positive definite, or the data is not finite
 *         (tell the two apart with mpcg_ric_finite()).
 */
int mpcg_ric_factor(mpcg_ric *r);

/** @brief 1 if every datum loaded by mpcg_ric_setup() is finite, else 0. */
int mpcg_ric_finite(const mpcg_ric *r);

/**
 * @brief Solves H z = v in place (3 m entries, stage-major like z).
 * @param last the last stage whose entries of v may be non-zero (n - 1 for a general
 *             right-hand side; larger values are taken as n - 1); entries of later
 *             stages must be zero on entry. Requires a successful mpcg_ric_factor().
 */
void mpcg_ric_solve(mpcg_ric *r, mpcg_real *v, int last);

/**
 * @brief The back sweep of mpcg_ric_solve() alone: v <- y = G v in place, where
 *        H^-1 = G^T G (G stage-wise triangular, from the factor), so that
 *        a^T H^-1 b = (G a)^T (G b). G v is zero on the stages after @p last (as v must be).
 *        Requires a successful mpcg_ric_factor().
 */
void mpcg_ric_solve_back(mpcg_ric *r, mpcg_real *v, int last);

/**
 * @brief The forward sweep of mpcg_ric_solve() alone: y <- G^T y in place (see
 *        mpcg_ric_solve_back(); mpcg_ric_solve() is the two in turn).
 */
void mpcg_ric_solve_fwd(mpcg_ric *r, mpcg_real *v);

/**
 * @brief mpcg_ric_solve_fwd() that also adds the states of its sweep to @p xs: the state
 *        x_t of x_{t+1} = A x_t + B_t u_t (x_0 = 0, u = the result) is added to xs + 12 t,
 *        t = 1..n (xs holds 12 (n + 1) reals, like r->x; xs[0..11] is not touched). With
 *        the Hessian of mpcg_ric_setup_rows() (inputs z = T y), these are the states of the
 *        full problem's inputs T y: after mpcg_ric_multiply_fwd(full, a) they make
 *        full->x the states of a + T y, ready for mpcg_ric_multiply_adj().
 */
void mpcg_ric_solve_fwd_states(mpcg_ric *r, mpcg_real *v, mpcg_real *xs);

/** @brief out = H z (3 m entries each; out must not alias z). Needs only
 *         mpcg_ric_setup(). It is mpcg_ric_multiply_fwd() then mpcg_ric_multiply_adj(). */
void mpcg_ric_multiply(mpcg_ric *r, const mpcg_real *z, mpcg_real *out);

/** @brief The first half of mpcg_ric_multiply(): the states of z into r->x
 *         (x_t at r->x + 12 t, t = 0..n, x_0 = 0). Needs only mpcg_ric_setup(). */
void mpcg_ric_multiply_fwd(mpcg_ric *r, const mpcg_real *z);

/** @brief The second half of mpcg_ric_multiply(): out = H z from the states of z in r->x
 *         (as mpcg_ric_multiply_fwd() leaves them; the adjoint sweep reads x_1..x_n).
 *         out must not alias z. */
void mpcg_ric_multiply_adj(mpcg_ric *r, const mpcg_real *z, mpcg_real *out);

#endif /* MPCG_RICCATI_H */
