/**
 * @file mpcg_admm.h
 * @brief OSQP-style ADMM QP solver for the reduced MIT Cheetah MPC QP, with
 *        Ruiz scaling, adaptive rho, warm start and an exact polishing step.
 *
 * Problem (swing-foot variables already removed, m stance feet over the horizon):
 * @code
 *   min_z  1/2 z^T H z + g^T z,     z = [f_0; f_1; ...; f_{m-1}],  nv = 3 m
 *   f_k = (fx, fy, fz) = z[3k], z[3k+1], z[3k+2]
 *   for every foot k, with c = 1/mu, five rows a_r^T f_k in [l_r, u_r]:
 *     row 0:  fz + c fx  in [0, +inf)
 *     row 1:  fz - c fx  in [0, +inf)
 *     row 2:  fz + c fy  in [0, +inf)
 *     row 3:  fz - c fy  in [0, +inf)
 *     row 4:  fz         in [0, fmax_k]
 * @endcode
 * Constraint row i = 5 k + r (0 <= i < 5 m). Rows are in force units (N), as
 * written above (not normalised).
 *
 * Algorithm: ADMM of Stellato et al. (OSQP) on this condensed form, on the Ruiz-
 * scaled problem. A is block diagonal (5 x 3 per foot), so the ADMM matrix
 * H + sigma I + rho A^T A is H plus a 3 x 3 block per foot; it is factored once by
 * a dense Cholesky (again only when rho is re-estimated) and every iteration costs
 * two triangular solves plus O(nv). Polishing guesses the active set from the
 * duals (a row is active iff its dual is non-zero, which for ADMM iterates is
 * OSQP's rule), solves the equality-constrained QP on it exactly (null-space
 * form: one Cholesky of the reduced Hessian, duals per foot from the gradient,
 * the degenerate apex f = 0 handled exactly), corrects the guess a few times
 * (primal-dual active-set steps) if the result is not optimal, and accepts a
 * polished point only if its KKT residuals are below settings.polish_tol.
 * See DESIGN_admm.md. Dense kernels come from mpcg_linalg (mpcg_chol_upper,
 * mpcg_trsv_upper_t, mpcg_trsv_upper, mpcg_symv_upper).
 *
 * Duals (OSQP convention): y (5 m) with H z + g + A^T y = 0 at the optimum,
 * y_i <= 0 when row i is at its lower bound, y_i >= 0 at its upper bound, 0 when
 * inactive (rows 0..3 never have y_i > 0). mpcg_admm_get_y() returns them;
 * mpcg_admm_get_dual() converts them to the convention of mpcg_exact.h (6 rows
 * per foot, lambda >= 0).
 *
 * Residuals of a returned pair (z, y), recomputable from z and mpcg_admm_get_y():
 * @code
 *   primal_residual = max_i  p_i   (N), with v_i = a_i^T z:
 *       p_i = |v_i - l_i|                        if y_i < 0 (row held at lower bound)
 *       p_i = |v_i - u_i|                        if y_i > 0 (row held at upper bound)
 *       p_i = max(0, l_i - v_i, v_i - u_i)       if y_i = 0 (plain violation)
 *   dual_residual   = || H z + g + A^T y ||_inf
 *   eps_primal      = eps_abs + eps_rel ||A z||_inf
 *   eps_dual        = eps_abs + eps_rel max(||H z||_inf, ||A^T y||_inf, ||g||_inf)
 * @endcode
 * p_i measures feasibility and complementarity together; with the dual residual
 * it is a full KKT residual (the sign conditions on y hold exactly by
 * construction). ADMM terminates on these two (unscaled) residuals.
 *
 * What ::MPCG_ADMM_SOLVED guarantees: primal_residual <= eps_primal and
 * dual_residual <= eps_dual for the returned z and y, evaluated in the build's
 * precision on exactly the returned data (never estimated or extrapolated).
 * That alone does not bound the force error: H's eigenvalues go down to ~1e-4 on
 * this problem class, so a dual residual of eps allows a force error of up to
 * ~eps / lambda_min(H) (eps = 1e-4 -> up to ~1 N, and unpolished ADMM "solved" at
 * the default tolerances was measured up to 50% off on stress cases).
 * When in addition info.polish_status == ::MPCG_ADMM_POLISH_SUCCESS, both
 * residuals are below polish_tol times their scale (see ::mpcg_admm_settings):
 * z is the exact minimiser up to round-off. Measured against daqp over ~2300
 * random and stress problems (nv 3..600): <= 5e-12 relative (||dz||_inf /
 * max(1, ||z||_inf)) in double; in float the error is set by the conditioning of
 * H, <= 3e-5 for horizons N <= 16 (nv <= 192) and up to ~2e-3 (N = 20) and
 * ~7e-3 (N = 50). With the default settings every one of those problems was
 * polished.
 *
 * Array layouts (all row-major, no padding):
 *  - H: nv x nv, element (i, j) at H[i * nv + j]. Only the upper triangle
 *    (j >= i) is read; the full symmetric matrix may be passed.
 *  - g, z: nv, foot-major [k][axis], axis = x, y, z (world frame).
 *  - fmax: m, one bound per foot.
 *  - duals: 5 m, [k][row] (rows as above); get_dual: 6 m, [k][row] as in mpcg_exact.h.
 *
 * Memory: the caller owns one ::mpcg_admm_work (e.g. `static mpcg_admm_work w;`),
 * sized at compile time by MPCG_NV_MAX (see mpcg_config.h). A zero-initialised
 * work struct is valid (cold, nothing stored); mpcg_admm_init() resets one to
 * that state.
 * Nothing allocates, prints or exits; only libm is used.
 */
#ifndef MPCG_ADMM_H
#define MPCG_ADMM_H

#include "mpcg_config.h"

/** Constraint rows per foot (4 pyramid faces, 0 <= fz <= fmax). */
#define MPCG_ADMM_ROWS_PER_FOOT 5
/** Most feet a workspace holds (nv = 3 m <= MPCG_NV_MAX). */
#define MPCG_ADMM_M_MAX (MPCG_NV_MAX / 3)
/** Most constraint rows (5 per foot). */
#define MPCG_ADMM_NC_MAX (MPCG_ADMM_ROWS_PER_FOOT * MPCG_ADMM_M_MAX)
/** Friction coefficients accepted: MPCG_ADMM_MU_MIN <= mu <= MPCG_ADMM_MU_MAX (the rows
 *  carry c = 1/mu; outside, c or c^2 overflows and the problem is meaningless). */
#define MPCG_ADMM_MU_MIN ((mpcg_real)1e-6)
/** See MPCG_ADMM_MU_MIN. */
#define MPCG_ADMM_MU_MAX ((mpcg_real)1e6)

/**
 * @brief Solver status, also the return value of mpcg_admm_solve()
 *        (0 = solved, no error). Same values as ::mpcg_exact_status.
 */
typedef enum mpcg_admm_status {
    MPCG_ADMM_SOLVED = 0,          /**< Residuals of (z, y) within eps_primal and
                                        eps_dual (see the file comment). */
    MPCG_ADMM_MAX_ITER = 1,        /**< max_iter ADMM iterations used and the
                                        residuals still above tolerance; z is the
                                        last iterate (finite). */
    MPCG_ADMM_NUMERICAL_ERROR = 2, /**< Cholesky of the ADMM matrix failed (H not
                                        numerically positive definite) or an
                                        iterate became non-finite; z = 0. */
    MPCG_ADMM_INVALID_INPUT = 3    /**< Bad argument: NULL pointer, m out of
                                        1..MPCG_ADMM_M_MAX, non-finite H or g, mu
                                        outside [MPCG_ADMM_MU_MIN, MPCG_ADMM_MU_MAX],
                                        fmax <= 0 or non-finite, or a
                                        setting out of its range; z = 0. */
} mpcg_admm_status;

/** @brief Outcome of polishing (info.polish_status). */
typedef enum mpcg_admm_polish_status {
    MPCG_ADMM_POLISH_FAILED = -1,  /**< Attempted, never accepted; z is the ADMM
                                        iterate. */
    MPCG_ADMM_POLISH_NOT_RUN = 0,  /**< Disabled, or the solve stopped before an
                                        attempt (error). */
    MPCG_ADMM_POLISH_SUCCESS = 1   /**< z is the polished, KKT-verified minimiser. */
} mpcg_admm_polish_status;

/**
 * @brief Solver settings; fill with mpcg_admm_default_settings(), then change
 *        fields. rho and sigma act on the scaled problem, as in OSQP.
 */
typedef struct mpcg_admm_settings {
    mpcg_real rho;        /**< Initial ADMM penalty (scaled problem), > 0. Default
                               1e-3 (OSQP: 0.1; this problem's scaled Hessian is
                               small). A warm start reuses the last rho instead. */
    mpcg_real sigma;      /**< Proximal term on z, > 0. Default 1e-6. */
    mpcg_real alpha;      /**< Over-relaxation, in (0, 2). Default 1.6. */
    mpcg_real eps_abs;    /**< Absolute tolerance, >= 0. Default 1e-4. */
    mpcg_real eps_rel;    /**< Relative tolerance, >= 0. Default 1e-4. */
    int max_iter;         /**< Most ADMM iterations, >= 1. Default 4000. */
    int check_termination;/**< Residuals (and polish attempts) every this many
                               iterations, >= 1. Default 5. */
    int scaling;          /**< Ruiz equilibration passes, 0..50 (0 = off).
                               Default 1 (more passes change nothing here). */
    int adaptive_rho;     /**< 1: re-estimate rho from the residual ratio (OSQP rule)
                               and refactor when it moves by more than
                               adaptive_rho_tolerance. Default 1. */
    int adaptive_rho_interval; /**< Iterations between rho estimates, >= 1.
                               Default 10. */
    mpcg_real adaptive_rho_tolerance; /**< Refactor only if the estimate differs by
                               more than this factor, >= 1. Default 5. */
    int warm_start;       /**< 1: start from the x, z, y (and rho) stored by the last
                               solve with the same m; 0: cold start. Default 1. */
    int polish;           /**< 1: polish (guess the active set from y, solve the
                               equality-constrained QP exactly, accept if its KKT
                               residuals pass polish_tol). Default 1. */
    int polish_early;     /**< Most early polish attempts per solve, >= 0 (needs
                               polish). Early attempts are made before the first
                               iteration (warm: on the stored duals' active set;
                               cold: on the empty set) and at every termination check
                               whose guessed active set differs from the last one
                               tried; the solve stops as soon as one is accepted.
                               0: polish only once ADMM has converged (OSQP
                               behaviour). Default 10. */
    int polish_refine;    /**< After a polished point is rejected: correct the guess
                               (drop rows whose multiplier has the wrong sign, add
                               rows the point violates) and polish again, at most this
                               many times per guess, >= 0. Default 2. */
    int polish_retries;   /**< When ADMM converged but polishing failed: tighten
                               eps_abs and eps_rel internally by 10 (not below 10
                               machine epsilons) and go on iterating, at most this
                               many times, >= 0. The returned status is still judged
                               on the caller's eps_abs, eps_rel. Default 3. */
    mpcg_real polish_tol; /**< A polished point is accepted iff
                               primal_residual <= polish_tol max(1, ||A z||_inf) and
                               dual_residual <= polish_tol max(||H z||, ||A^T y||,
                               ||g||)_inf (and both are within eps_primal, eps_dual).
                               In (0, 1). Default 1e-9 (double), 1e-5 (float). */
} mpcg_admm_settings;

/** @brief What a solve did. */
typedef struct mpcg_admm_info {
    int status;                /**< ::mpcg_admm_status. */
    int polish_status;         /**< ::mpcg_admm_polish_status. */
    int iterations;            /**< ADMM iterations run (0 if the first polish was
                                    accepted). */
    int rho_updates;           /**< Times rho was changed (each one refactors). */
    int polish_attempts;       /**< Polished points computed (reduced Hessians
                                    factored), accepted or not. */
    int warm_started;          /**< 1 if the stored iterates were used. */
    mpcg_real rho;             /**< Final rho (scaled problem). */
    mpcg_real primal_residual; /**< See the file comment (N). */
    mpcg_real dual_residual;   /**< || H z + g + A^T y ||_inf. */
    mpcg_real eps_primal;      /**< eps_abs + eps_rel ||A z||_inf of the returned z. */
    mpcg_real eps_dual;        /**< eps_abs + eps_rel max(||H z||, ||A^T y||, ||g||). */
    mpcg_real objective;       /**< 1/2 z^T H z + g^T z. */
} mpcg_admm_info;

/**
 * @brief Workspace. Declare one per problem (static is fine); no other memory is
 *        used. nv = 3 m, nc = 5 m; vectors with a bar live in the scaled problem.
 *
 * Size: (2 NV^2 + 16 NV + 11 NC + M + 3) sizeof(mpcg_real) + (4 M + 2) sizeof(int)
 * with NV = MPCG_NV_MAX, NC = MPCG_ADMM_NC_MAX, M = MPCG_ADMM_M_MAX (plus padding);
 * use sizeof. NV = 120: 264 kB (double), 133 kB (float).
 */
typedef struct mpcg_admm_work {
    mpcg_real kkt[MPCG_NV_MAX * MPCG_NV_MAX]; /**< nv x nv, ld nv: Cholesky factor U
                                               (upper, U^T U) of
                                               Hbar + sigma I + rho Abar^T Abar. */
    mpcg_real red[MPCG_NV_MAX * MPCG_NV_MAX]; /**< nr x nr, ld nr: upper Cholesky factor
                                               of the polish reduced Hessian T^T H T. */
    mpcg_real kkt_dinv[MPCG_NV_MAX]; /**< nv: 1 / diagonal of the factor in kkt. */
    mpcg_real red_dinv[MPCG_NV_MAX]; /**< nr: 1 / diagonal of the factor in red. */
    mpcg_real d[MPCG_NV_MAX];      /**< nv: variable scaling D (z = D xbar). */
    mpcg_real gbar[MPCG_NV_MAX];   /**< nv: scaled linear cost c D g. */
    mpcg_real xbar[MPCG_NV_MAX];   /**< nv: ADMM x iterate (scaled). */
    mpcg_real xt[MPCG_NV_MAX];     /**< nv: scratch (KKT right-hand side, x tilde). */
    mpcg_real zu[MPCG_NV_MAX];     /**< nv: scratch, unscaled ADMM primal point. */
    mpcg_real hz[MPCG_NV_MAX];     /**< nv: H z of the last residual evaluation. */
    mpcg_real aty[MPCG_NV_MAX];    /**< nv: A^T y of the last residual evaluation. */
    mpcg_real xs[MPCG_NV_MAX];     /**< nv: stored solution z (warm start). */
    mpcg_real zp[MPCG_NV_MAX];     /**< nv: polished point. */
    mpcg_real gr[MPCG_NV_MAX];     /**< nr: polish reduced gradient, then phi. */
    mpcg_real pbasis[3 * MPCG_NV_MAX]; /**< m x 3 x 3: polish basis T_k, [k][column][axis]. */
    mpcg_real pfix[MPCG_NV_MAX];   /**< m x 3: polish offsets t_k, [k][axis]. */
    mpcg_real e[MPCG_ADMM_NC_MAX]; /**< nc: constraint scaling E. */
    mpcg_real abar[MPCG_ADMM_NC_MAX * 3]; /**< nc x 3: scaled rows E A D, [k][row][axis]. */
    mpcg_real zbar[MPCG_ADMM_NC_MAX]; /**< nc: ADMM z iterate (scaled, in bounds). */
    mpcg_real ybar[MPCG_ADMM_NC_MAX]; /**< nc: ADMM dual iterate (scaled). */
    mpcg_real az[MPCG_ADMM_NC_MAX];   /**< nc: A z of the last residual evaluation. */
    mpcg_real yu[MPCG_ADMM_NC_MAX];   /**< nc: scratch, unscaled ADMM duals. */
    mpcg_real zs[MPCG_ADMM_NC_MAX];   /**< nc: stored slack A z, in bounds (warm start). */
    mpcg_real ys[MPCG_ADMM_NC_MAX];   /**< nc: stored duals y (warm start, get_dual). */
    mpcg_real yp[MPCG_ADMM_NC_MAX];   /**< nc: polished duals. */
    mpcg_real ubar[MPCG_ADMM_M_MAX];  /**< m: scaled upper bound of row 4. */
    mpcg_real c;                   /**< Cost scaling. */
    mpcg_real rho;                 /**< Current rho. */
    mpcg_real rho_stored;          /**< rho of the last solve (warm start). */
    int poff[MPCG_ADMM_M_MAX];     /**< m: offset of foot k in the reduced variables. */
    int prank[MPCG_ADMM_M_MAX];    /**< m: reduced variables of foot k (0..3). */
    int try_code[MPCG_ADMM_M_MAX]; /**< m: active-set code per foot of the last ADMM
                                        guess polished (see mpcg_admm.c). */
    int pcode[MPCG_ADMM_M_MAX];    /**< m: active-set codes being polished. */
    int last_try_valid;            /**< 1 if try_code is set for this solve. */
    int n_stored;                  /**< m of the stored solution, 0 if none. */
} mpcg_admm_work;

/** @brief Fills @p s with the defaults documented in ::mpcg_admm_settings. */
void mpcg_admm_default_settings(mpcg_admm_settings *s);

/** @brief Resets @p w to the cold state (no stored solution). Cost O(1). */
void mpcg_admm_init(mpcg_admm_work *w);

/**
 * @brief Solves the QP described in this file's header.
 *
 * Cost: O(nv^2) for scaling, one Cholesky (nv^3 / 6) of the ADMM matrix plus one
 * per rho update, nv^2 per iteration (two triangular solves) plus nv^2 per
 * residual evaluation (H z, every check_termination iterations); each polish
 * attempt costs a Cholesky of the reduced Hessian (nr^3 / 6, nr <= nv the free
 * variables of the guessed active set) plus O(nv^2). With polish_early, a problem
 * whose unconstrained minimiser is feasible (the common case) costs one Cholesky
 * of H and no ADMM iteration.
 *
 * @param w     Workspace; keeps the last solution for warm starts.
 * @param m     Number of stance feet, 1 <= m <= MPCG_ADMM_M_MAX; nv = 3 m.
 * @param H     nv x nv row-major, symmetric positive definite (upper triangle read).
 * @param g     nv.
 * @param mu    Friction coefficient, > 0, finite.
 * @param fmax  m, per-foot bound on fz, each > 0, finite.
 * @param s     Settings, or NULL for the defaults.
 * @param z     Output, nv: the solution (never NaN; 0 on invalid input or
 *              numerical error).
 * @param info  Output, may be NULL.
 * @return The status (::mpcg_admm_status), 0 = solved.
 */
int mpcg_admm_solve(mpcg_admm_work *w, int m, const mpcg_real *H,
                    const mpcg_real *g, mpcg_real mu, const mpcg_real *fmax,
                    const mpcg_admm_settings *s, mpcg_real *z,
                    mpcg_admm_info *info);

/**
 * @brief Writes the duals of the last solve in the convention of mpcg_exact.h:
 *        @p lam (6 m), lam[6 k + r] >= 0 for rows r = 0..3 (pyramid), 4 (fz >= 0)
 *        and 5 (fz <= fmax), with H z + g = sum lam_id n_id. Writes zeros if no
 *        solution with this m is stored.
 */
void mpcg_admm_get_dual(const mpcg_admm_work *w, int m, mpcg_real *lam);

/**
 * @brief Copies the raw duals of the last solve, y (5 m, OSQP convention, see the
 *        file comment). Writes zeros if no solution with this m is stored.
 */
void mpcg_admm_get_y(const mpcg_admm_work *w, int m, mpcg_real *y);

/** @brief Short English description of a status value (never NULL). */
const char *mpcg_admm_status_message(int status);

#endif /* MPCG_ADMM_H */
