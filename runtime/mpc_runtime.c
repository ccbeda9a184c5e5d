/**
 * @file mpc_runtime.c
 * @brief The mpcgen runtime (see mpc_runtime.h).
 */
#include "mpc_runtime.h"

#include <math.h>

#define OFF(name) MPC_M_(MPC_CAT_(P_, name))

#if MPC_M_(HAS_DEFAULTS)
#define MPC_DEFAULT_(x) MPC_M_(MPC_CAT_(DEFAULT_, x)) /**< the problem's default x */
#else
/* Transitional: headers generated before the defaults block get MIT's Mini Cheetah values. */
#define MPC_DEFAULT_MASS 9.0
#define MPC_DEFAULT_INERTIA {0.07, 0.0, 0.0, 0.0, 0.26, 0.0, 0.0, 0.0, 0.242}
#define MPC_DEFAULT_MU 0.4
#define MPC_DEFAULT_F_MAX 120.0
#define MPC_DEFAULT_WEIGHTS {0.25, 0.25, 10.0, 2.0, 2.0, 50.0, 0.0, 0.0, 0.3, 0.2, 0.2, 0.1}
#define MPC_DEFAULT_ALPHA 4e-05
#define MPC_DEFAULT_GRAVITY 9.81
#define MPC_DEFAULT_DT 0.026
#define MPC_DEFAULT_STANDING_HEIGHT 0.29
#define MPC_DEFAULT_(x) MPC_CAT_(MPC_DEFAULT_, x)
#endif

#define MIT_TICKS_PER_STEP 13 /**< control ticks per MPC step in the MIT controller */

static int finite_all(const double *v, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(v[i])) return 0;
    }
    return 1;
}


static int positive_scalar(double v)
{
    if (!isfinite(v)) return MPC_ERR_NONFINITE;
    return v > 0.0 ? MPC_OK : MPC_ERR_RANGE;
}

int mpc_init(mpc_runtime *m)
{
    static const double inertia[9] = MPC_DEFAULT_(INERTIA);
    static const double weights[12] = MPC_DEFAULT_(WEIGHTS);
    int i;
    if (!m) return MPC_ERR_NULL;
    for (i = 0; i < MPC_NP; ++i) m->p[i] = 0.0;
    for (i = 0; i < MPC_NU; ++i) m->u[i] = 0.0;
    m->p[OFF(QUATERNION)] = 1.0;
    m->p[OFF(MASS)] = MPC_DEFAULT_(MASS);
    for (i = 0; i < 9; ++i) m->p[OFF(INERTIA) + i] = inertia[i];
    m->p[OFF(MU)] = MPC_DEFAULT_(MU);
    m->p[OFF(F_MAX)] = MPC_DEFAULT_(F_MAX);
    for (i = 0; i < 12; ++i) m->p[OFF(WEIGHTS) + i] = weights[i];
    m->p[OFF(ALPHA)] = MPC_DEFAULT_(ALPHA);
    m->p[OFF(GRAVITY)] = MPC_DEFAULT_(GRAVITY);
    m->p[OFF(DT)] = MPC_DEFAULT_(DT);
    MPC_P_(init)(&m->ws);
    MPC_P_(default_settings)(&m->settings);
    mpc_gait_init(&m->gait, MPC_GAIT_STANDING, MIT_TICKS_PER_STEP);
    m->command.vx = m->command.vy = m->command.yaw_rate = 0.0;
    m->command.height = MPC_DEFAULT_(STANDING_HEIGHT);
    m->command.roll = m->command.pitch = 0.0;
    mpc_reference_reset(&m->ref_state);
    m->reference_source = MPC_FROM_GENERATOR;
    m->contact_source = MPC_FROM_GENERATOR;
    m->have_state = m->have_feet = 0;
    m->solved_once = 0;
    m->last_segment_tick = 0;
    for (i = 0; i < 4 * MPC_N; ++i) m->table[i] = 1;
    m->info.status = -1;
    m->info.iterations = m->info.n_stance = m->info.n_active = 0;
    m->info.bad_param = -1;
    m->info.solve_time_us = m->info.primal_residual = m->info.dual_residual = m->info.objective = 0.0;
    m->clock_us = (mpc_clock_us_fn)0;
    return MPC_OK;
}

int mpc_set_clock(mpc_runtime *m, mpc_clock_us_fn now_us)
{
    if (!m) return MPC_ERR_NULL;
    m->clock_us = now_us;
    return MPC_OK;
}

int mpc_set_robot(mpc_runtime *m, double mass, const double inertia[9])
{
    int e, i;
    const double *I = inertia;
    double scale, m2, det;
    if (!m || !inertia) return MPC_ERR_NULL;
    if ((e = positive_scalar(mass)) != MPC_OK) return e;
    if (!finite_all(inertia, 9)) return MPC_ERR_NONFINITE;
    scale = fabs(I[0]) + fabs(I[4]) + fabs(I[8]);
    m2 = I[0] * I[4] - I[1] * I[3];
    det = I[0] * (I[4] * I[8] - I[5] * I[7]) - I[1] * (I[3] * I[8] - I[5] * I[6]) + I[2] * (I[3] * I[7] - I[4] * I[6]);
    if (fabs(I[1] - I[3]) > 1e-9 * scale || fabs(I[2] - I[6]) > 1e-9 * scale || fabs(I[5] - I[7]) > 1e-9 * scale ||
        !(I[0] > 0.0) || !(m2 > 0.0) || !(det > 0.0)) {
        return MPC_ERR_RANGE;
    }
    m->p[OFF(MASS)] = mass;
    for (i = 0; i < 9; ++i) m->p[OFF(INERTIA) + i] = inertia[i];
    return MPC_OK;
}

static int set_positive(mpc_runtime *m, int off, double v)
{
    int e;
    if (!m) return MPC_ERR_NULL;
    if ((e = positive_scalar(v)) != MPC_OK) return e;
    m->p[off] = v;
    return MPC_OK;
}

int mpc_set_friction(mpc_runtime *m, double mu) { return set_positive(m, OFF(MU), mu); }
int mpc_set_force_limit(mpc_runtime *m, double f_max) { return set_positive(m, OFF(F_MAX), f_max); }
int mpc_set_dt(mpc_runtime *m, double dt) { return set_positive(m, OFF(DT), dt); }
int mpc_set_gravity(mpc_runtime *m, double gravity) { return set_positive(m, OFF(GRAVITY), gravity); }

int mpc_set_weights(mpc_runtime *m, const double weights[12], double alpha)
{
    int i, e;
    if (!m || !weights) return MPC_ERR_NULL;
    if (!finite_all(weights, 12)) return MPC_ERR_NONFINITE;
    if ((e = positive_scalar(alpha)) != MPC_OK) return e;
    for (i = 0; i < 12; ++i) {
        if (weights[i] < 0.0) return MPC_ERR_RANGE;
    }
    for (i = 0; i < 12; ++i) m->p[OFF(WEIGHTS) + i] = weights[i];
    m->p[OFF(ALPHA)] = alpha;
    return MPC_OK;
}

int mpc_set_state(mpc_runtime *m, const double position[3], const double velocity[3], const double quat_wxyz[4],
                  const double omega_world[3])
{
    int i;
    double nrm;
    if (!m || !position || !velocity || !quat_wxyz || !omega_world) return MPC_ERR_NULL;
    if (!finite_all(position, 3) || !finite_all(velocity, 3) || !finite_all(quat_wxyz, 4) ||
        !finite_all(omega_world, 3)) {
        return MPC_ERR_NONFINITE;
    }
    nrm = sqrt(quat_wxyz[0] * quat_wxyz[0] + quat_wxyz[1] * quat_wxyz[1] + quat_wxyz[2] * quat_wxyz[2] +
               quat_wxyz[3] * quat_wxyz[3]);
    if (fabs(nrm - 1.0) > 1e-2) return MPC_ERR_RANGE;
    for (i = 0; i < 3; ++i) {
        m->p[OFF(POSITION) + i] = position[i];
        m->p[OFF(VELOCITY) + i] = velocity[i];
        m->p[OFF(ANGULAR_VELOCITY) + i] = omega_world[i];
    }
    for (i = 0; i < 4; ++i) m->p[OFF(QUATERNION) + i] = quat_wxyz[i];
    m->have_state = 1;
    return MPC_OK;
}

int mpc_set_feet(mpc_runtime *m, const double feet[12])
{
    int s, i;
    if (!m || !feet) return MPC_ERR_NULL;
    if (!finite_all(feet, 12)) return MPC_ERR_NONFINITE;
    for (s = 0; s < MPC_N_FEET_SETS; ++s) {
        for (i = 0; i < 12; ++i) m->p[OFF(FEET) + 12 * s + i] = feet[i];
    }
    m->have_feet = 1;
    return MPC_OK;
}

int mpc_set_feet_horizon(mpc_runtime *m, const double *feet)
{
    int i;
    if (!m || !feet) return MPC_ERR_NULL;
    if (MPC_N_FEET_SETS != MPC_N) return MPC_ERR_SIZE;
    if (!finite_all(feet, 12 * MPC_N)) return MPC_ERR_NONFINITE;
    for (i = 0; i < 12 * MPC_N; ++i) m->p[OFF(FEET) + i] = feet[i];
    m->have_feet = 1;
    return MPC_OK;
}

int mpc_set_reference(mpc_runtime *m, const double *reference)
{
    int i;
    if (!m || !reference) return MPC_ERR_NULL;
    if (!finite_all(reference, 12 * MPC_N)) return MPC_ERR_NONFINITE;
    for (i = 0; i < 12 * MPC_N; ++i) m->p[OFF(REFERENCE) + i] = reference[i];
    m->reference_source = MPC_FROM_USER;
    return MPC_OK;
}

int mpc_set_command(mpc_runtime *m, double vx, double vy, double yaw_rate, double height)
{
    if (!m) return MPC_ERR_NULL;
    if (!isfinite(vx) || !isfinite(vy) || !isfinite(yaw_rate) || !isfinite(height)) return MPC_ERR_NONFINITE;
    if (!(height > 0.0)) return MPC_ERR_RANGE;
    m->command.vx = vx;
    m->command.vy = vy;
    m->command.yaw_rate = yaw_rate;
    m->command.height = height;
    m->reference_source = MPC_FROM_GENERATOR;
    return MPC_OK;
}

int mpc_set_contacts(mpc_runtime *m, const int *table)
{
    int i;
    if (!m || !table) return MPC_ERR_NULL;
    for (i = 0; i < 4 * MPC_N; ++i) {
        if (table[i] != 0 && table[i] != 1) return MPC_ERR_RANGE;
    }
    for (i = 0; i < 4 * MPC_N; ++i) m->table[i] = table[i];
    m->contact_source = MPC_FROM_USER;
    return MPC_OK;
}

int mpc_set_gait(mpc_runtime *m, int gait_id)
{
    mpc_gait g;
    if (!m) return MPC_ERR_NULL;
    if (mpc_gait_init(&g, gait_id, m->gait.iterations_per_segment) != 0) return MPC_ERR_RANGE;
    m->gait = g;
    m->contact_source = MPC_FROM_GENERATOR;
    m->last_segment_tick = 0; /* the scheduler restarted: no shifted warm start across it */
    return MPC_OK;
}

int mpc_set_custom_gait(mpc_runtime *m, int segments, const int offsets[4], const int durations[4])
{
    mpc_gait g;
    if (!m || !offsets || !durations) return MPC_ERR_NULL;
    if (mpc_gait_custom(&g, segments, offsets, durations, m->gait.iterations_per_segment) != 0) return MPC_ERR_RANGE;
    m->gait = g;
    m->contact_source = MPC_FROM_GENERATOR;
    m->last_segment_tick = 0; /* the scheduler restarted: no shifted warm start across it */
    return MPC_OK;
}

int mpc_set_iterations_per_step(mpc_runtime *m, int iterations)
{
    if (!m) return MPC_ERR_NULL;
    if (iterations < 1) return MPC_ERR_RANGE;
    m->gait.iterations_per_segment = iterations;
    m->gait.iteration = 0;
    m->last_segment_tick = 0;
    return MPC_OK;
}

int mpc_advance(mpc_runtime *m)
{
    if (!m) return MPC_ERR_NULL;
    mpc_gait_advance(&m->gait);
    return MPC_OK;
}

int mpc_get_gait_state(const mpc_runtime *m, mpc_gait_state *s)
{
    if (!m || !s) return MPC_ERR_NULL;
    mpc_gait_get_state(&m->gait, m->p[OFF(DT)], s);
    return MPC_OK;
}

int mpc_set_solver(mpc_runtime *m, int max_iter, int warm_start)
{
    if (!m) return MPC_ERR_NULL;
    if (max_iter < 0) return MPC_ERR_RANGE;
    m->settings.max_iter = max_iter;
    m->settings.warm_start = warm_start ? 1 : 0;
    return MPC_OK;
}

int mpc_solve(mpc_runtime *m)
{
    MPC_P_(info) pi;
    uint32_t t0;
    int i, status, shift;
    if (!m) return MPC_ERR_NULL;
    if (!m->have_state || !m->have_feet) return MPC_ERR_NOT_READY;
    t0 = m->clock_us ? m->clock_us() : 0u;
    if (m->contact_source == MPC_FROM_GENERATOR) {
        mpc_gait_table(&m->gait, MPC_N, m->table);
    }
    for (i = 0; i < 4 * MPC_N; ++i) m->p[OFF(CONTACTS) + i] = (double)m->table[i];
    if (m->reference_source == MPC_FROM_GENERATOR) {
        mpc_reference_update(&m->ref_state, &m->command, m->p + OFF(POSITION), mpc_quat_yaw(m->p + OFF(QUATERNION)),
                             m->gait.id == MPC_GAIT_STANDING, m->p[OFF(DT)], MPC_N, m->p + OFF(REFERENCE));
    }
    /* warm start: how many MPC steps the horizon moved since the last solve */
    shift = (int)(m->gait.iteration / m->gait.iterations_per_segment -
                  m->last_segment_tick / m->gait.iterations_per_segment);
    m->settings.warm_shift = m->contact_source == MPC_FROM_GENERATOR ? shift : 0;
    status = MPC_P_(solve)(&m->ws, m->p, &m->settings, m->u, &pi);
    m->last_segment_tick = m->gait.iteration;
    m->info.status = status;
    m->info.iterations = pi.iterations;
    m->info.n_stance = pi.n_stance;
    m->info.n_active = pi.n_active;
    m->info.bad_param = pi.bad_param;
    m->info.primal_residual = pi.primal_residual;
    m->info.dual_residual = pi.dual_residual;
    m->info.objective = pi.objective;
    /* unsigned subtraction: right across one wrap of the 32-bit clock */
    m->info.solve_time_us = m->clock_us ? (double)(uint32_t)(m->clock_us() - t0) : 0.0;
    m->solved_once = 1;
    return status;
}

int mpc_get_forces(const mpc_runtime *m, double forces[12])
{
    int i;
    if (!m || !forces) return MPC_ERR_NULL;
    for (i = 0; i < 12; ++i) forces[i] = m->u[i];
    return MPC_OK;
}

int mpc_get_solution(const mpc_runtime *m, double *u)
{
    int i;
    if (!m || !u) return MPC_ERR_NULL;
    for (i = 0; i < MPC_NU; ++i) u[i] = m->u[i];
    return MPC_OK;
}

int mpc_get_reference(const mpc_runtime *m, double *reference, int *contacts)
{
    int i;
    if (!m) return MPC_ERR_NULL;
    for (i = 0; reference && i < 12 * MPC_N; ++i) reference[i] = m->p[OFF(REFERENCE) + i];
    for (i = 0; contacts && i < 4 * MPC_N; ++i) contacts[i] = m->table[i];
    return MPC_OK;
}

int mpc_get_params(const mpc_runtime *m, double *params)
{
    int i;
    if (!m || !params) return MPC_ERR_NULL;
    for (i = 0; i < MPC_NP; ++i) params[i] = m->p[i];
    return MPC_OK;
}

int mpc_get_info(const mpc_runtime *m, mpc_info *info)
{
    if (!m || !info) return MPC_ERR_NULL;
    *info = m->info;
    return MPC_OK;
}

int mpc_horizon(void) { return MPC_N; }

unsigned long mpc_runtime_size(void) { return (unsigned long)sizeof(mpc_runtime); }

unsigned long mpc_info_size(void) { return (unsigned long)sizeof(mpc_info); }

unsigned long mpc_gait_state_size(void) { return (unsigned long)sizeof(mpc_gait_state); }
