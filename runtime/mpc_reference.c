/**
 * @file mpc_reference.c
 * @brief Reference trajectory from a command (see mpc_reference.h).
 */
#include "mpc_reference.h"

#include <math.h>

#define MPC_PI 3.14159265358979323846

void mpc_reference_reset(mpc_reference_state *r)
{
    r->initialized = 0;
    r->standing = 0;
    r->p_des[0] = r->p_des[1] = 0.0;
    r->stand_yaw = 0.0;
}

double mpc_quat_yaw(const double *q)
{
    return atan2(2.0 * (q[1] * q[2] + q[0] * q[3]), q[0] * q[0] + q[1] * q[1] - q[2] * q[2] - q[3] * q[3]);
}

static double clamp_near(double v, double centre, double half)
{
    if (v - centre > half) return centre + half;
    if (centre - v > half) return centre - half;
    return v;
}

void mpc_reference_update(mpc_reference_state *r, const mpc_command *cmd, const double *position, double yaw,
                          int standing, double dt, int horizon, double *ref)
{
    const double c = cos(yaw), s = sin(yaw);
    const double vxw = c * cmd->vx - s * cmd->vy, vyw = s * cmd->vx + c * cmd->vy;
    int i, j;
    if (!r->initialized) {
        r->p_des[0] = position[0];
        r->p_des[1] = position[1];
        r->initialized = 1;
        r->standing = 0;
    }
    if (standing) {
        if (!r->standing) { /* capture the pose when standing begins */
            r->p_des[0] = position[0];
            r->p_des[1] = position[1];
            r->stand_yaw = yaw;
            r->standing = 1;
        }
        while (r->stand_yaw - yaw > MPC_PI) r->stand_yaw -= 2.0 * MPC_PI;
        while (yaw - r->stand_yaw > MPC_PI) r->stand_yaw += 2.0 * MPC_PI;
        for (i = 0; i < horizon; ++i) {
            double *row = ref + 12 * i;
            for (j = 0; j < 12; ++j) row[j] = 0.0;
            row[0] = cmd->roll;
            row[1] = cmd->pitch;
            row[2] = r->stand_yaw;
            row[3] = r->p_des[0];
            row[4] = r->p_des[1];
            row[5] = cmd->height;
        }
        return;
    }
    r->standing = 0;
    r->p_des[0] = clamp_near(r->p_des[0] + dt * vxw, position[0], MPC_REFERENCE_MAX_POS_ERROR);
    r->p_des[1] = clamp_near(r->p_des[1] + dt * vyw, position[1], MPC_REFERENCE_MAX_POS_ERROR);
    for (i = 0; i < horizon; ++i) {
        double *row = ref + 12 * i;
        for (j = 0; j < 12; ++j) row[j] = 0.0;
        row[0] = cmd->roll;
        row[1] = cmd->pitch;
        row[5] = cmd->height;
        row[8] = cmd->yaw_rate;
        row[9] = vxw;
        row[10] = vyw;
        if (i == 0) {
            row[2] = yaw;
            row[3] = r->p_des[0];
            row[4] = r->p_des[1];
        } else {
            row[2] = ref[12 * (i - 1) + 2] + dt * cmd->yaw_rate;
            row[3] = ref[12 * (i - 1) + 3] + dt * vxw;
            row[4] = ref[12 * (i - 1) + 4] + dt * vyw;
        }
    }
}
