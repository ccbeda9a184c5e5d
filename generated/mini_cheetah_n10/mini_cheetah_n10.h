/**
 * @file mini_cheetah_n10.h
 * @brief Public header of the generated MPC problem `mini_cheetah_n10` (mpcgen 0.1.0).
 *
 * Horizon N = 10, discretization zoh, feet fixed, scalar double,
 * solver exact (riccati factorisation).
 *
 * One MPC update of the generated problem: parameters in, first-step and
 *        whole-horizon forces out (build the reduced QP, solve it, scatter).
 *
 * Parameters: double p[MINI_CHEETAH_N10_NP], laid out at the MINI_CHEETAH_N10_P_* offsets
 * (row-major arrays).
 * Forces: double u[MINI_CHEETAH_N10_NU], u[12 i + 3 leg + axis], world frame, ground on robot;
 * swing feet get exactly 0. Nothing allocates, prints or exits.
 * Use: `static mini_cheetah_n10_workspace ws;`, mini_cheetah_n10_init(&ws),
 * mini_cheetah_n10_default_settings(&s),
 * then mini_cheetah_n10_solve(&ws, p, &s, u, &info) once per MPC tick. Everything else the
 * sources share is in mini_cheetah_n10_internal.h (not part of the interface).
 */
#ifndef MINI_CHEETAH_N10_H
#define MINI_CHEETAH_N10_H

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Problem options and dimensions ---- */
#define MINI_CHEETAH_N10_EXACT_RICCATI 1 /**< H factorised stage-wise, never formed */
/** rows of W = H^-1 N_A kept (the rest: one more solve each)
 * */
#define MINI_CHEETAH_N10_EXACT_W_ROWS 120
/** active-set size that starts the PDAS phase (0: never)
 * */
#define MINI_CHEETAH_N10_EXACT_PDAS_AT 36
/** most unknowns a PDAS iteration factors densely (0: never)
 * */
#define MINI_CHEETAH_N10_EXACT_PDAS_DENSE_NY 16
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

/* ---- Default parameter values ---- */
/** 1: this header carries the problem's defaults (mpc_init starts from them). */
#define MINI_CHEETAH_N10_HAS_DEFAULTS 1
/** Default body mass [kg]. */
#define MINI_CHEETAH_N10_DEFAULT_MASS 9.0
/** Default friction coefficient. */
#define MINI_CHEETAH_N10_DEFAULT_MU 0.4
/** Default force limit on fz of a stance foot [N]. */
#define MINI_CHEETAH_N10_DEFAULT_F_MAX 120.0
/** Default input weight (force regularisation). */
#define MINI_CHEETAH_N10_DEFAULT_ALPHA 4e-05
/** Default gravity magnitude [m/s^2]. */
#define MINI_CHEETAH_N10_DEFAULT_GRAVITY 9.81
/** Default MPC step [s]. */
#define MINI_CHEETAH_N10_DEFAULT_DT 0.026
/** Default CoM height when standing [m] (reference). */
#define MINI_CHEETAH_N10_DEFAULT_STANDING_HEIGHT 0.28999999999538134
/** Default body inertia about the CoM, body frame, row-major 3 x 3 [kg m^2]. */
#define MINI_CHEETAH_N10_DEFAULT_INERTIA {0.07, 0.0, 0.0, 0.0, 0.26, 0.0, 0.0, 0.0, 0.242}
/** Default state weights (12): roll, pitch, yaw, p (3), w (3), v (3). */
#define MINI_CHEETAH_N10_DEFAULT_WEIGHTS { \
    0.25, 0.25, 10.0, 2.0, 2.0, 50.0, 0.0, 0.0, 0.3, 0.2, 0.2, 0.1}

/* ---- Parameter vector layout ---- */
/* Offsets in the runtime parameter vector (double[MINI_CHEETAH_N10_NP], row-major arrays). */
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

/* ---- Accepted parameter ranges and constants ---- */
/** Entries of b_d, p1 and p2 (NX x 12 S, S = N_FEET_SETS). */
#define MINI_CHEETAH_N10_B_SIZE \
    (MINI_CHEETAH_N10_NX * MINI_CHEETAH_N10_NU_STEP * MINI_CHEETAH_N10_N_FEET_SETS)

/* Accepted parameter ranges (mini_cheetah_n10_check_params; anything outside is invalid input, u =
 * 0).
 * Physical plausibility with wide margins, and what keeps every QP the model builds
 * finite and solvable in double: outside them (e.g. mu = 1e-200, states of 1e30) the
 * problem is meaningless, not hard. */
#define MINI_CHEETAH_N10_MASS_MIN 1e-2            /**< mass [kg]: 0.01 .. 1e4 */
#define MINI_CHEETAH_N10_MASS_MAX 1e4             /**< see MINI_CHEETAH_N10_MASS_MIN */
#define MINI_CHEETAH_N10_INERTIA_MIN 1e-6 /**< inertia diagonal [kg m^2]: 1e-6 .. 1e4 (and SPD) */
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
#define MINI_CHEETAH_N10_POSITION_MAX 1e4 /**< |CoM position|, |reference position| [m] per axis */
/** |CoM velocity|, |reference velocity| [m/s] per axis
 * */
#define MINI_CHEETAH_N10_VELOCITY_MAX 1e2
/** |angular velocity|, |reference| [rad/s] per axis
 * */
#define MINI_CHEETAH_N10_ANGULAR_VELOCITY_MAX 1e3
#define MINI_CHEETAH_N10_ANGLE_MAX 1e3 /**< |reference roll, pitch, yaw| [rad] (yaw may wind up) */
#define MINI_CHEETAH_N10_FOOT_MAX 10.0            /**< |foot - CoM| [m] per axis */

/* ---- Status, settings and information ---- */
/** @brief Outcome of an update (also the return value of mini_cheetah_n10_solve, 0 = solved). */
typedef enum mini_cheetah_n10_status {
    MINI_CHEETAH_N10_SOLVED = 0, /**< u is the minimiser (exact) or within tolerance (admm), and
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
    int warm_start; /**< 1 (default): seed the solver from the previous update's active set,
                         shifted by warm_shift; the solver keeps its rows violated at the
                         new unconstrained minimiser and adds violated rows in rounds
                         (mini_cheetah_n10_exact_settings.warm_start). On every recorded hard set of
                         the bench it takes fewer iterations in total than cold and the
                         same forces (bench/README.md). 0: cold; use it when consecutive
                         problems are unrelated (there the rounds cost about 2x cold's
                         work: docs/FORMULATION.md, warm start). */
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

/* ---- Workspace ---- */
#include "mini_cheetah_n10_types.h" /* solver types the workspace holds */

/** @brief Everything an update needs; declare one (static is fine). */
typedef struct mini_cheetah_n10_workspace {
    double x0[MINI_CHEETAH_N10_NX];                         /**< NX */
    double a_d[MINI_CHEETAH_N10_NX * MINI_CHEETAH_N10_NX]; /**< NX x NX, column-major */
    double b_d[MINI_CHEETAH_N10_B_SIZE];                    /**< NX x 12 S, column-major */
    double p1[MINI_CHEETAH_N10_B_SIZE];                     /**< NX x 12 S */
    double p2[MINI_CHEETAH_N10_B_SIZE];                     /**< NX x 12 S */
    double q[MINI_CHEETAH_N10_NX];                          /**< NX */
    double x_ref[MINI_CHEETAH_N10_NX * MINI_CHEETAH_N10_N];             /**< NX x N */
    double model_w[MINI_CHEETAH_N10_MODEL_SZ_W + 1];        /**< CasADi work */
    int model_iw[MINI_CHEETAH_N10_MODEL_SZ_IW + 1];         /**< CasADi int work */
    mini_cheetah_n10_condensed qp;                          /**< reduced QP of the last update */
    mini_cheetah_n10_real z[MINI_CHEETAH_N10_NV_MAX];                   /**< reduced solution */
    mini_cheetah_n10_exact_work solver;                     /**< active-set workspace */
    mini_cheetah_n10_ric ric;                               /**< stage-wise factorisation of H */
    int act[MINI_CHEETAH_N10_NV_MAX];                       /**< scratch: active ids */
    int prev_m;                                 /**< stance feet of the previous update, 0 none */
    int prev_foot[MINI_CHEETAH_N10_NFEET_MAX];              /**< their 4 i + leg */
} mini_cheetah_n10_workspace;

/* ---- Functions ---- */
/** @brief Fills @p s with the defaults documented in ::mini_cheetah_n10_settings. */
void mini_cheetah_n10_default_settings(mini_cheetah_n10_settings *s);

/** @brief Resets @p ws to the cold state (no warm start). Always returns 0. */
int mini_cheetah_n10_init(mini_cheetah_n10_workspace *ws);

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
int mini_cheetah_n10_solve(mini_cheetah_n10_workspace *ws, const double *p,
                           const mini_cheetah_n10_settings *s, double *u,
                               mini_cheetah_n10_info *info);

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
int mini_cheetah_n10_get_reduced_qp(mini_cheetah_n10_workspace *ws, int *foot, double *h,
                                    double *g);

/** @brief Short English description of a status (never NULL). */
const char *mini_cheetah_n10_status_message(int status);

/** @brief sizeof(mini_cheetah_n10_workspace), for bindings that allocate it themselves. */
unsigned long mini_cheetah_n10_workspace_size(void);

/** @brief sizeof(mini_cheetah_n10_info), for bindings that mirror the struct (checked at load). */
unsigned long mini_cheetah_n10_info_size(void);

/** @brief sizeof(mini_cheetah_n10_settings), for bindings that mirror the struct (checked at load).
 * */
unsigned long mini_cheetah_n10_settings_size(void);

#ifdef __cplusplus
}
#endif

#endif /* MINI_CHEETAH_N10_H */
