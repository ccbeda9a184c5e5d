/**
 * @file mpc_reference.h
 * @brief Reference trajectory from a velocity command (MIT ConvexMPCLocomotion).
 *
 * Row i of the reference (targets of steps 1..N, 12 entries in state order
 * [roll, pitch, yaw, px, py, pz, wx, wy, wz, vx, vy, vz]):
 * row 0 = [roll_c, pitch_c, yaw_meas, x_start, y_start, height, 0, 0, yaw_rate,
 * vx_w, vy_w, 0], x_start/y_start the desired position (integrated from the
 * command, clamped to within 0.1 m of the measured one); each later row advances x, y
 * by dt v_world and yaw by dt yaw_rate. Starting from the measured yaw keeps the
 * reference continuous with the state across +-pi. Standing: every row is the pose
 * held since standing began (yaw unwrapped to within pi of the measured yaw).
 */
#ifndef MPC_REFERENCE_H
#define MPC_REFERENCE_H

/** @brief A body-frame velocity command. */
typedef struct mpc_command {
    double vx;       /**< forward velocity, body frame [m/s] */
    double vy;       /**< lateral velocity, body frame [m/s] */
    double yaw_rate; /**< [rad/s] */
    double height;   /**< body height [m] */
    double roll;     /**< desired roll [rad] (MIT: 0) */
    double pitch;    /**< desired pitch [rad] (MIT: 0) */
} mpc_command;

/** @brief What the generator remembers between updates. */
typedef struct mpc_reference_state {
    int initialized;      /**< 0 until the first update */
    int standing;         /**< 1 while holding a standing pose */
    double p_des[2];      /**< desired x, y (world) */
    double stand_yaw;     /**< yaw held while standing */
} mpc_reference_state;

#define MPC_REFERENCE_MAX_POS_ERROR 0.1 /**< clamp of the desired position [m] */

/** @brief Forgets the desired position (the next update starts at the measured one). */
void mpc_reference_reset(mpc_reference_state *r);

/**
 * @brief One update: advances the desired position by dt v_world and writes
 *        @p horizon rows of 12 to @p ref.
 * @param position measured CoM position (3, world). @param yaw measured yaw.
 * @param standing 1 for the standing gait (hold a pose). @param dt MPC step [s].
 */
void mpc_reference_update(mpc_reference_state *r, const mpc_command *cmd, const double *position, double yaw,
                          int standing, double dt, int horizon, double *ref);

/** @brief Yaw (rad, in (-pi, pi]) of a unit quaternion (w, x, y, z), as MIT computes it. */
double mpc_quat_yaw(const double *q_wxyz);

#endif /* MPC_REFERENCE_H */
