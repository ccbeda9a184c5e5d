/**
 * @file mpcg_mpc.h
 * @brief One MPC update of the generated problem: parameters in, first-step and
 *        whole-horizon forces out (build the reduced QP, solve it, scatter).
 *
 * Parameters: double p[MPCG_NP], laid out at the MPCG_P_* offsets (row-major arrays).
 * Forces: double u[MPCG_NU], u[12 i + 3 leg + axis], world frame, ground on robot;
 * swing feet get exactly 0. Nothing allocates, prints or exits.
 */
#ifndef MPCG_MPC_H
#define MPCG_MPC_H

#include "mpcg_config.h"
#include "mpcg_condense.h"
#include "mpcg_exact.h"
#include "mpcg_admm.h"

/** @brief Outcome of an update (also the return value of mpcg_solve, 0 = solved). */
typedef enum mpcg_status {
    MPCG_SOLVED = 0,          /**< u is the minimiser (exact) or within tolerance (admm), and
                                   every constraint row holds within the solver's stated
                                   tolerance (checked on the returned forces): exact,
                                   MPCG_EXACT_TOL_SOLVED as a distance (1e-8 N + 2.2e-14
                                   max(1, f_max) in double); ADMM, eps_primal on its rows. */
    MPCG_MAX_ITER = 1,        /**< iteration budget used up; u is the last iterate made
                                   feasible foot by foot (fz clamped to [0, f_max], then fx,
                                   fy to [-mu fz, mu fz]): every friction-pyramid and force-
                                   limit row holds (to rounding), but u is not optimal. */
    MPCG_NUMERICAL_ERROR = 2, /**< factorisation failed or non-finite result; u = 0. */
    MPCG_INVALID_INPUT = 3    /**< a parameter is non-finite or out of range; u = 0. */
} mpcg_status;

/** @brief Settings of one update; fill with mpcg_default_settings(). */
typedef struct mpcg_settings {
    int max_iter;   /**< iteration budget of the QP solver, 0 = its default. */
    int warm_start; /**< 1 (default): seed the solver from the previous update's active set,
                         shifted by warm_shift; the solver keeps its rows violated at the
                         new unconstrained minimiser and adds violated rows in rounds
                         (mpcg_exact_settings.warm_start). On every recorded hard set of
                         the bench it takes fewer iterations in total than cold and the
                         same forces (bench/README.md). 0: cold; use it when consecutive
                         problems are unrelated (there the rounds cost about 2x cold's
                         work: docs/FORMULATION.md, warm start). */
    int warm_shift; /**< MPC steps the horizon advanced since that update: the active
                         set of foot (step i, leg) seeds (i - warm_shift, leg). Default 1
                         (consecutive MPC ticks); 0 for the same problem again. */
} mpcg_settings;

/** @brief What an update did. */
typedef struct mpcg_info {
    int status;                /**< ::mpcg_status */
    int iterations;            /**< QP solver iterations */
    int n_stance;              /**< stance feet over the horizon (3 x this QP variables) */
    int n_active;              /**< active constraints at the solution (exact solver) */
    int bad_param;             /**< offset of the first rejected parameter, -1 if none */
    double primal_residual;    /**< max constraint violation [N] */
    double dual_residual;      /**< stationarity residual of the reduced QP */
    double objective;          /**< 1/2 z'Hz + g'z of the reduced QP */
} mpcg_info;

/** Entries of b_d, p1 and p2 (NX x 12 S, S = N_FEET_SETS). */
#define MPCG_B_SIZE (MPCG_NX * MPCG_NU_STEP * MPCG_N_FEET_SETS)

/** @brief Everything an update needs; declare one (static is fine). */
typedef struct mpcg_workspace {
    double x0[MPCG_NX];                         /**< NX */
    double a_d[MPCG_NX * MPCG_NX];              /**< NX x NX, column-major */
    double b_d[MPCG_B_SIZE];                    /**< NX x 12 S, column-major */
    double p1[MPCG_B_SIZE];                     /**< NX x 12 S */
    double p2[MPCG_B_SIZE];                     /**< NX x 12 S */
    double q[MPCG_NX];                          /**< NX */
    double x_ref[MPCG_NX * MPCG_N];             /**< NX x N */
    double model_w[MPCG_MODEL_SZ_W + 1];        /**< CasADi work */
    int model_iw[MPCG_MODEL_SZ_IW + 1];         /**< CasADi int work */
    mpcg_condensed qp;                          /**< reduced QP of the last update */
    mpcg_real z[MPCG_NV_MAX];                   /**< reduced solution */
#ifdef MPCG_SOLVER_ADMM
    mpcg_admm_work solver;                      /**< ADMM workspace */
#else
    mpcg_exact_work solver;                     /**< active-set workspace */
#ifdef MPCG_EXACT_RICCATI
    mpcg_ric ric;                               /**< stage-wise factorisation of H */
#endif
    int act[MPCG_NV_MAX];                       /**< scratch: active ids */
#endif
    int prev_m;                                 /**< stance feet of the previous update, 0 none */
    int prev_foot[MPCG_NFEET_MAX];              /**< their 4 i + leg */
} mpcg_workspace;

/** @brief Fills @p s with the defaults documented in ::mpcg_settings. */
void mpcg_default_settings(mpcg_settings *s);

/** @brief Resets @p ws to the cold state (no warm start). Always returns 0. */
int mpcg_init(mpcg_workspace *ws);

/* Accepted parameter ranges (mpcg_check_params; anything outside is invalid input, u = 0).
 * Physical plausibility with wide margins, and what keeps every QP the model builds
 * finite and solvable in double: outside them (e.g. mu = 1e-200, states of 1e30) the
 * problem is meaningless, not hard. */
#define MPCG_MASS_MIN 1e-2            /**< mass [kg]: 0.01 .. 1e4 */
#define MPCG_MASS_MAX 1e4             /**< see MPCG_MASS_MIN */
#define MPCG_INERTIA_MIN 1e-6         /**< inertia diagonal [kg m^2]: 1e-6 .. 1e4 (and SPD) */
#define MPCG_INERTIA_MAX 1e4          /**< see MPCG_INERTIA_MIN */
#define MPCG_MU_MIN 1e-3              /**< friction coefficient: 0.001 .. 100 */
#define MPCG_MU_MAX 1e2               /**< see MPCG_MU_MIN */
#define MPCG_F_MAX_MIN 1e-3           /**< f_max [N]: 0.001 .. 1e6 */
#define MPCG_F_MAX_MAX 1e6            /**< see MPCG_F_MAX_MIN */
#define MPCG_DT_MIN 1e-4              /**< dt [s]: 1e-4 .. 1 */
#define MPCG_DT_MAX 1.0               /**< see MPCG_DT_MIN */
#define MPCG_ALPHA_MIN 1e-10          /**< force weight alpha: 1e-10 .. 100 */
#define MPCG_ALPHA_MAX 1e2            /**< see MPCG_ALPHA_MIN */
#define MPCG_GRAVITY_MIN 0.1          /**< gravity [m/s^2]: 0.1 .. 100 */
#define MPCG_GRAVITY_MAX 1e2          /**< see MPCG_GRAVITY_MIN */
#define MPCG_WEIGHT_MAX 1e6           /**< state weights: 0 .. 1e6 */
#define MPCG_POSITION_MAX 1e4         /**< |CoM position|, |reference position| [m] per axis */
#define MPCG_VELOCITY_MAX 1e2         /**< |CoM velocity|, |reference velocity| [m/s] per axis */
#define MPCG_ANGULAR_VELOCITY_MAX 1e3 /**< |angular velocity|, |reference| [rad/s] per axis */
#define MPCG_ANGLE_MAX 1e3            /**< |reference roll, pitch, yaw| [rad] (yaw may wind up) */
#define MPCG_FOOT_MAX 10.0            /**< |foot - CoM| [m] per axis */

/**
 * @brief Checks a parameter vector: every entry finite; mass, mu, f_max, dt, alpha,
 *        gravity > 0; weights >= 0; every entry within the ranges above (MPCG_*_MIN,
 *        MPCG_*_MAX); inertia symmetric positive definite; quaternion norm within
 *        1e-2 of 1; contacts 0 or 1.
 * @return -1 if valid, else the offset of the first bad entry.
 */
int mpcg_check_params(const double *p);

/**
 * @brief One MPC update: checks @p p, builds the reduced QP from the generated model,
 *        solves it and writes all forces to @p u (MPCG_NU doubles).
 * @param s settings, or NULL for the defaults. @param info may be NULL.
 * @return ::mpcg_status (0 = solved). On invalid input or numerical error u is all 0.
 */
int mpcg_solve(mpcg_workspace *ws, const double *p, const mpcg_settings *s, double *u, mpcg_info *info);

/**
 * @brief The first half of mpcg_solve, exactly as it runs there: checks @p p and builds
 *        the reduced QP into the workspace (g, and H as its upper triangle or, in
 *        stage-wise builds, as the stage data the Riccati factorisation starts from);
 *        read it with mpcg_get_reduced_qp. Also what benchmarks time as "build"; the
 *        rest of mpcg_solve (factorisation of H, dual active set) is the "solve".
 * @return 0, or MPCG_INVALID_INPUT / MPCG_NUMERICAL_ERROR.
 */
int mpcg_build_qp(mpcg_workspace *ws, const double *p);

/**
 * @brief Copies the reduced QP of the last build: @p foot (m ints, 4 i + leg of each
 *        stance foot), @p h (3m x 3m row-major, full symmetric) and @p g (3m); any may
 *        be NULL. Stage-wise builds never form H: @p h is then computed column by
 *        column from the factorisation (H e_j, O(N) each), so it is exactly the H the
 *        solver used; the solver's scratch vectors are overwritten.
 * @return m, the number of stance feet.
 */
int mpcg_get_reduced_qp(mpcg_workspace *ws, int *foot, double *h, double *g);

/** @brief Short English description of a status (never NULL). */
const char *mpcg_status_message(int status);

/** @brief sizeof(mpcg_workspace), for bindings that allocate it themselves. */
unsigned long mpcg_workspace_size(void);

/** @brief sizeof(mpcg_info), for bindings that mirror the struct (checked at load). */
unsigned long mpcg_info_size(void);

/** @brief sizeof(mpcg_settings), for bindings that mirror the struct (checked at load). */
unsigned long mpcg_settings_size(void);

#endif /* MPCG_MPC_H */
