/**
 * @file mpc_runtime.h
 * @brief The mpcgen runtime: a stable C API around one generated MPC problem.
 *
 * Build: compile mpc_runtime.c, mpc_gait.c, mpc_reference.c and the problem folder's
 * .c files with -DMPC_PROBLEM=<name> -DMPC_PROBLEM_UPPER=<NAME> -I<problem folder>.
 * The runtime knows the problem only through its header. Nothing allocates or prints;
 * declare `static mpc_runtime mpc;` and call mpc_init() once.
 *
 * Frames and layouts (all arrays row-major, doubles):
 *  - legs FR, FL, HR, HL (0..3); forces world frame, ground on robot, [leg][axis];
 *  - feet: foot contact point minus CoM, world frame, [leg][axis] (4 x 3), or
 *    [step][leg][axis] (N x 4 x 3) for problems generated with per-step feet;
 *  - state: position and velocity of the CoM (world), quaternion w, x, y, z (body to
 *    world), angular velocity in the world frame;
 *  - reference: N x 12 targets of steps 1..N, [roll, pitch, yaw, p, w, v];
 *  - contacts: N x 4 ints, 1 = stance; U: N x 4 x 3.
 *
 * Every setter validates its input (finite, in range) and on failure returns an error
 * code and keeps the previous valid data.
 *
 * Timing: the runtime reads no clock of its own (no OS in microcontroller builds). Give it
 * one with mpc_set_clock() (e.g. mpc_clock_posix_us() of mpc_clock_posix.c on a hosted
 * system, a hardware timer on a board); without one mpc_info.solve_time_us stays 0.
 *
 * Several problems in one program: compile mpc_runtime.c once per problem with
 * -DMPC_PREFIX=<prefix> (and that problem's MPC_PROBLEM / MPC_PROBLEM_UPPER); every
 * function below is then named <prefix>_mpc_... (a user's file that includes this header
 * with the same defines calls them by their plain names). One problem per translation
 * unit. mpc_gait.c, mpc_reference.c and mpc_clock_posix.c do not depend on the problem:
 * link them once. Without MPC_PREFIX the names are the plain mpc_... ones.
 */
#ifndef MPC_RUNTIME_H
#define MPC_RUNTIME_H

#ifndef MPC_PROBLEM
#error "define MPC_PROBLEM (the generated problem's name) and MPC_PROBLEM_UPPER"
#endif

#define MPC_STR2_(x) #x
#define MPC_STR_(x) MPC_STR2_(x)
#include MPC_STR_(MPC_PROBLEM.h)

#include <stdint.h>

#include "mpc_gait.h"
#include "mpc_reference.h"

#define MPC_CAT2_(a, b) a##b
#define MPC_CAT_(a, b) MPC_CAT2_(a, b)
#define MPC_P_(x) MPC_CAT_(MPC_PROBLEM, MPC_CAT_(_, x))      /**< problem symbol */
#define MPC_M_(x) MPC_CAT_(MPC_PROBLEM_UPPER, MPC_CAT_(_, x)) /**< problem macro */

#ifdef MPC_PREFIX
#define MPC_API_(x) MPC_CAT_(MPC_PREFIX, MPC_CAT_(_, x)) /**< per-problem runtime symbol */
#define mpc_init MPC_API_(mpc_init)
#define mpc_set_clock MPC_API_(mpc_set_clock)
#define mpc_set_robot MPC_API_(mpc_set_robot)
#define mpc_set_friction MPC_API_(mpc_set_friction)
#define mpc_set_force_limit MPC_API_(mpc_set_force_limit)
#define mpc_set_weights MPC_API_(mpc_set_weights)
#define mpc_set_dt MPC_API_(mpc_set_dt)
#define mpc_set_gravity MPC_API_(mpc_set_gravity)
#define mpc_set_state MPC_API_(mpc_set_state)
#define mpc_set_feet MPC_API_(mpc_set_feet)
#define mpc_set_feet_horizon MPC_API_(mpc_set_feet_horizon)
#define mpc_set_reference MPC_API_(mpc_set_reference)
#define mpc_set_command MPC_API_(mpc_set_command)
#define mpc_set_contacts MPC_API_(mpc_set_contacts)
#define mpc_set_gait MPC_API_(mpc_set_gait)
#define mpc_set_custom_gait MPC_API_(mpc_set_custom_gait)
#define mpc_set_iterations_per_step MPC_API_(mpc_set_iterations_per_step)
#define mpc_advance MPC_API_(mpc_advance)
#define mpc_get_gait_state MPC_API_(mpc_get_gait_state)
#define mpc_set_solver MPC_API_(mpc_set_solver)
#define mpc_solve MPC_API_(mpc_solve)
#define mpc_get_forces MPC_API_(mpc_get_forces)
#define mpc_get_solution MPC_API_(mpc_get_solution)
#define mpc_get_reference MPC_API_(mpc_get_reference)
#define mpc_get_params MPC_API_(mpc_get_params)
#define mpc_get_info MPC_API_(mpc_get_info)
#define mpc_horizon MPC_API_(mpc_horizon)
#define mpc_runtime_size MPC_API_(mpc_runtime_size)
#define mpc_info_size MPC_API_(mpc_info_size)
#define mpc_gait_state_size MPC_API_(mpc_gait_state_size)
#endif

#define MPC_N MPC_M_(N)                      /**< horizon */
#define MPC_NP MPC_M_(NP)                    /**< runtime parameters */
#define MPC_NU MPC_M_(NU)                    /**< forces over the horizon (12 N) */
#define MPC_N_FEET_SETS MPC_M_(N_FEET_SETS)  /**< 1, or N with per-step feet */

/** @brief Error codes of the setters and getters (0 = no error). */
typedef enum mpc_error {
    MPC_OK = 0,
    MPC_ERR_NULL = -1,      /**< a NULL pointer */
    MPC_ERR_NONFINITE = -2, /**< NaN or infinity */
    MPC_ERR_RANGE = -3,     /**< out of range (mass <= 0, mu <= 0, inertia not SPD, ...) */
    MPC_ERR_NOT_READY = -4, /**< solve before state and feet were set */
    MPC_ERR_SIZE = -5       /**< wrong size for this problem (e.g. per-step feet) */
} mpc_error;

/** @brief Outcome of mpc_solve (its return value; same values as the problem's status). */
typedef enum mpc_status {
    MPC_SOLVED = 0,
    MPC_MAX_ITER = 1,
    MPC_NUMERICAL_ERROR = 2,
    MPC_INVALID_INPUT = 3
} mpc_status;

/** @brief Where the reference and the contact table come from. */
typedef enum mpc_source { MPC_FROM_USER = 0, MPC_FROM_GENERATOR = 1 } mpc_source;

/** @brief What the last solve did. */
typedef struct mpc_info {
    int status;             /**< ::mpc_status, or -1 before the first solve */
    int iterations;         /**< QP solver iterations */
    int n_stance;           /**< stance feet over the horizon */
    int n_active;           /**< active constraints */
    int bad_param;          /**< offset of a rejected parameter, -1 */
    double solve_time_us;   /**< whole update (reference, QP build, solve) on the clock of
                                 mpc_set_clock(), in whole microseconds; 0 without a clock */
    double primal_residual; /**< [N] */
    double dual_residual;   /**< stationarity residual */
    double objective;       /**< reduced QP objective */
} mpc_info;

/**
 * @brief A monotonic clock in microseconds (any origin). It may wrap around 2^32: the
 *        runtime takes differences modulo 2^32, so one update may last up to ~71 minutes.
 */
typedef uint32_t (*mpc_clock_us_fn)(void);

/** @brief Runtime state; declare one (static is fine). Fields are private. */
typedef struct mpc_runtime {
    double p[MPC_NP];               /**< the problem's parameter vector (valid data) */
    double u[MPC_NU];               /**< last solution, N x 4 x 3 */
    int table[4 * MPC_N];           /**< contact table used by the last solve */
    MPC_P_(workspace) ws;           /**< problem workspace */
    MPC_P_(settings) settings;      /**< solver settings */
    mpc_gait gait;                  /**< gait scheduler */
    mpc_command command;            /**< velocity command */
    mpc_reference_state ref_state;  /**< reference generator memory */
    int reference_source;           /**< ::mpc_source */
    int contact_source;             /**< ::mpc_source */
    int have_state, have_feet;      /**< set once each */
    int solved_once;                /**< a previous solve exists (warm start) */
    long last_segment_tick;         /**< gait iteration at the last solve */
    mpc_info info;                  /**< of the last solve */
    mpc_clock_us_fn clock_us;       /**< times mpc_solve, or NULL (no timing) */
} mpc_runtime;

/**
 * @brief Initialises @p m with the problem's own defaults, emitted into its header by the
 *        generator (<NAME>_DEFAULT_MASS, _INERTIA, _MU, _F_MAX, _WEIGHTS, _ALPHA, _GRAVITY,
 *        _DT, _STANDING_HEIGHT; a header without them gets MIT's Mini Cheetah values):
 *        standing gait with 13 ticks per MPC step, reference from the command (zero
 *        velocity, the standing height), no clock. State and feet must be set.
 */
int mpc_init(mpc_runtime *m);

/**
 * @brief Clock that times mpc_solve (mpc_info.solve_time_us); NULL (the default after
 *        mpc_init) turns timing off.
 */
int mpc_set_clock(mpc_runtime *m, mpc_clock_us_fn now_us);

/** @brief Mass [kg] (> 0) and body inertia about the CoM (3 x 3, symmetric positive definite). */
int mpc_set_robot(mpc_runtime *m, double mass, const double inertia[9]);
/** @brief Friction coefficient mu > 0. */
int mpc_set_friction(mpc_runtime *m, double mu);
/** @brief Force limit f_max > 0 [N] on fz of a stance foot. */
int mpc_set_force_limit(mpc_runtime *m, double f_max);
/** @brief State weights (12, >= 0) and input weight alpha (> 0). */
int mpc_set_weights(mpc_runtime *m, const double weights[12], double alpha);
/** @brief MPC step dt > 0 [s] (one gait segment). */
int mpc_set_dt(mpc_runtime *m, double dt);
/** @brief Gravity magnitude > 0 [m/s^2]. */
int mpc_set_gravity(mpc_runtime *m, double gravity);

/**
 * @brief Measured state: CoM position (3) and velocity (3) in world, quaternion
 *        (w, x, y, z, norm within 1e-2 of 1) and angular velocity in world (3).
 */
int mpc_set_state(mpc_runtime *m, const double position[3], const double velocity[3], const double quat_wxyz[4],
                  const double omega_world[3]);

/** @brief Foot vectors (4 x 3): used at every step (or copied to every step of a per-step problem). */
int mpc_set_feet(mpc_runtime *m, const double feet[12]);
/** @brief Per-step foot vectors (N x 4 x 3); MPC_ERR_SIZE unless generated with per-step feet. */
int mpc_set_feet_horizon(mpc_runtime *m, const double *feet);

/** @brief Explicit reference (N x 12); switches the reference source to the user. */
int mpc_set_reference(mpc_runtime *m, const double *reference);
/**
 * @brief Velocity command (body-frame vx, vy [m/s], yaw rate [rad/s], height > 0 [m]);
 *        switches the reference source to the generator (see mpc_reference.h).
 */
int mpc_set_command(mpc_runtime *m, double vx, double vy, double yaw_rate, double height);

/** @brief Explicit contact table (N x 4, 0 or 1); switches the contact source to the user. */
int mpc_set_contacts(mpc_runtime *m, const int *table);
/** @brief Named gait (::mpc_gait_id), restarting the scheduler; contacts from the gait. */
int mpc_set_gait(mpc_runtime *m, int gait_id);
/** @brief Custom gait (see mpc_gait_custom); contacts from the gait. */
int mpc_set_custom_gait(mpc_runtime *m, int segments, const int offsets[4], const int durations[4]);
/** @brief Control ticks per MPC step (> 0, MIT 13); restarts the scheduler. */
int mpc_set_iterations_per_step(mpc_runtime *m, int iterations);

/** @brief Advances the gait scheduler by one control tick. */
int mpc_advance(mpc_runtime *m);
/** @brief Per-leg gait timing at the current tick. */
int mpc_get_gait_state(const mpc_runtime *m, mpc_gait_state *s);

/** @brief Solver settings: iteration budget (0 = default) and warm start on/off. */
int mpc_set_solver(mpc_runtime *m, int max_iter, int warm_start);

/**
 * @brief One MPC update: reference (from the command) and contacts (from the gait)
 *        if so configured, then the generated problem's build and solve.
 * @return ::mpc_status (0 = solved), or MPC_ERR_NOT_READY / MPC_ERR_NULL. On anything
 *         but solved or max_iter the forces are all zero.
 */
int mpc_solve(mpc_runtime *m);

/** @brief First-step forces (4 x 3, world, ground on robot). */
int mpc_get_forces(const mpc_runtime *m, double forces[12]);
/** @brief Whole solution U (N x 4 x 3). */
int mpc_get_solution(const mpc_runtime *m, double *u);
/** @brief The reference (N x 12) and contact table (N x 4) of the last solve. */
int mpc_get_reference(const mpc_runtime *m, double *reference, int *contacts);
/** @brief The problem's parameter vector of the last solve (MPC_NP doubles, layout of the
 *         problem header): to record MPC problems, e.g. for benchmarks. */
int mpc_get_params(const mpc_runtime *m, double *params);
/** @brief Info of the last solve. */
int mpc_get_info(const mpc_runtime *m, mpc_info *info);

/** @brief Horizon N of the problem this runtime was built for. */
int mpc_horizon(void);
/** @brief sizeof(mpc_runtime), for bindings that allocate it. */
unsigned long mpc_runtime_size(void);
/** @brief sizeof(mpc_info), for bindings that mirror it. */
unsigned long mpc_info_size(void);
/** @brief sizeof(mpc_gait_state), for bindings that mirror it. */
unsigned long mpc_gait_state_size(void);

#endif /* MPC_RUNTIME_H */
