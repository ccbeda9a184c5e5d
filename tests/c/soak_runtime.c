/**
 * @file soak_runtime.c
 * @brief Soak test of the C runtime: many consecutive MPC updates on one runtime
 *        with a deterministic pseudo-random walk of the state, feet, commands,
 *        robot parameters and gaits (all eight named ones and custom ones), user
 *        contact tables and references, and invalid inputs mixed in.
 *
 * Usage: soak_runtime [solves] (default 1000). Exits 0 when every update returned
 * the expected status with finite forces that are exactly zero on swing feet and
 * inside the friction pyramid and force limit, and every invalid input was rejected
 * with its documented code; 1 otherwise (each failure is printed). Built and run
 * under ASan + UBSan and under valgrind memcheck by tests/c/Makefile.
 */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mpc_clock_posix.h"

#include "mpc_runtime.h"

#if MPC_M_(SOLVER_ADMM) || MPC_M_(USE_FLOAT)
#define FORCE_TOL 0.5 /* [N], ADMM / float: the solver's tolerance */
#else
#define FORCE_TOL 1e-6
#endif
#if MPC_M_(SOLVER_ADMM)
#define SOLVER_NAME "admm"
#else
#define SOLVER_NAME "exact"
#endif

#define PI 3.14159265358979323846

static mpc_runtime g_rt;
static int g_failures, g_solve_failed;
static long g_tick;

static void failure(int solve, const char *what, int got, int expected)
{
    ++g_failures;
    g_solve_failed = 1;
    if (g_failures <= 50) {
        fprintf(stderr, "soak: solve %d: %s: got %d, expected %d\n", solve, what, got, expected);
    }
}

/* ---- deterministic pseudo-random numbers (xorshift64*) ---- */
static uint64_t g_rng = 0x2545F4914F6CDD1DULL;

static uint64_t rng_next(void)
{
    g_rng ^= g_rng >> 12;
    g_rng ^= g_rng << 25;
    g_rng ^= g_rng >> 27;
    return g_rng * 0x2545F4914F6CDD1DULL;
}

static double urand(void) { return (double)(rng_next() >> 11) * (1.0 / 9007199254740992.0); } /* [0, 1) */
static double srand_sym(double a) { return a * (2.0 * urand() - 1.0); }                      /* [-a, a) */
static int irand(int n) { return (int)(rng_next() % (uint64_t)n); }                           /* [0, n) */
static int chance(double p) { return urand() < p; }

static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

/* ---- the simulated robot (a random walk, not physics) ---- */
typedef struct walk {
    double p[3], v[3], rpy[3], w[3];
    double feet[12];
} walk;

static const double k_hips[8] = {0.19, -0.11, 0.19, 0.11, -0.19, -0.11, -0.19, 0.11};

static void quat_from_rpy(const double rpy[3], double q[4])
{
    const double cr = cos(0.5 * rpy[0]), sr = sin(0.5 * rpy[0]);
    const double cp = cos(0.5 * rpy[1]), sp = sin(0.5 * rpy[1]);
    const double cy = cos(0.5 * rpy[2]), sy = sin(0.5 * rpy[2]);
    q[0] = cr * cp * cy + sr * sp * sy;
    q[1] = sr * cp * cy - cr * sp * sy;
    q[2] = cr * sp * cy + sr * cp * sy;
    q[3] = cr * cp * sy - sr * sp * cy;
}

static void walk_step(walk *s, double dt)
{
    int i;
    for (i = 0; i < 3; ++i) {
        s->v[i] = clampd(s->v[i] + srand_sym(0.15), -1.5, 1.5);
        s->w[i] = clampd(s->w[i] + srand_sym(0.2), -2.0, 2.0);
    }
    s->v[2] = clampd(s->v[2], -0.3, 0.3);
    for (i = 0; i < 3; ++i) s->p[i] += dt * s->v[i];
    s->p[2] = clampd(s->p[2], 0.2, 0.36);
    s->rpy[0] = clampd(s->rpy[0] + srand_sym(0.03), -0.3, 0.3);
    s->rpy[1] = clampd(s->rpy[1] + srand_sym(0.03), -0.3, 0.3);
    s->rpy[2] += dt * s->w[2] + srand_sym(0.05) + 0.03; /* drifts, so it crosses +-pi many times */
    s->rpy[2] = atan2(sin(s->rpy[2]), cos(s->rpy[2]));
    for (i = 0; i < 4; ++i) {
        s->feet[3 * i] = k_hips[2 * i] + srand_sym(0.06);
        s->feet[3 * i + 1] = k_hips[2 * i + 1] + srand_sym(0.04);
        s->feet[3 * i + 2] = -s->p[2] + srand_sym(0.02);
    }
}

static void random_spd(double I[9])
{
    const double a = 0.03 + 0.1 * urand(), b = 0.1 + 0.3 * urand(), c = 0.1 + 0.3 * urand();
    const double xy = srand_sym(0.01), xz = srand_sym(0.01), yz = srand_sym(0.01);
    I[0] = a;  I[1] = xy; I[2] = xz;
    I[3] = xy; I[4] = b;  I[5] = yz;
    I[6] = xz; I[7] = yz; I[8] = c;
}

/* ---- invalid inputs: each must be rejected with its documented code ---- */
#define N_INVALID_KINDS 24

static void try_invalid(int solve, const walk *s)
{
    static const double w_ok[12] = {0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1};
    static const double I_ok[9] = {0.07, 0, 0, 0, 0.26, 0, 0, 0, 0.242};
    static const int off_ok[4] = {0, 5, 5, 0}, dur_ok[4] = {5, 5, 5, 5};
    static double big[12 * MPC_N];
    static int table[4 * MPC_N];
    double q[4], tmp[12], I[9];
    int i, rc = 0, expected = 0;
    const int kind = irand(N_INVALID_KINDS);
    quat_from_rpy(s->rpy, q);
    switch (kind) {
    case 0: memcpy(tmp, s->p, sizeof s->p); tmp[irand(3)] = NAN;
        rc = mpc_set_state(&g_rt, tmp, s->v, q, s->w); expected = MPC_ERR_NONFINITE; break;
    case 1: memcpy(tmp, s->v, sizeof s->v); tmp[irand(3)] = chance(0.5) ? INFINITY : -INFINITY;
        rc = mpc_set_state(&g_rt, s->p, tmp, q, s->w); expected = MPC_ERR_NONFINITE; break;
    case 2: tmp[4] = chance(0.5) ? 1.05 : 0.9; /* one scale: the norm is 1.05 or 0.9 */
        for (i = 0; i < 4; ++i) tmp[i] = q[i] * tmp[4];
        rc = mpc_set_state(&g_rt, s->p, s->v, tmp, s->w); expected = MPC_ERR_RANGE; break;
    case 3: memcpy(tmp, s->feet, sizeof s->feet); tmp[irand(12)] = NAN;
        rc = mpc_set_feet(&g_rt, tmp); expected = MPC_ERR_NONFINITE; break;
    case 4: rc = mpc_set_robot(&g_rt, chance(0.5) ? 0.0 : -3.0, I_ok); expected = MPC_ERR_RANGE; break;
    case 5: memcpy(I, I_ok, sizeof I); I[1] = 0.02;
        rc = mpc_set_robot(&g_rt, 9.0, I); expected = MPC_ERR_RANGE; break;
    case 6: memcpy(I, I_ok, sizeof I); I[4] = -0.1;
        rc = mpc_set_robot(&g_rt, 9.0, I); expected = MPC_ERR_RANGE; break;
    case 7: rc = mpc_set_friction(&g_rt, chance(0.5) ? 0.0 : NAN);
        expected = rc == MPC_ERR_NONFINITE ? MPC_ERR_NONFINITE : MPC_ERR_RANGE; break;
    case 8: rc = mpc_set_force_limit(&g_rt, -1.0); expected = MPC_ERR_RANGE; break;
    case 9: memcpy(tmp, w_ok, sizeof w_ok); tmp[irand(12)] = -0.5;
        rc = mpc_set_weights(&g_rt, tmp, 4e-5); expected = MPC_ERR_RANGE; break;
    case 10: rc = mpc_set_weights(&g_rt, w_ok, 0.0); expected = MPC_ERR_RANGE; break;
    case 11: rc = mpc_set_dt(&g_rt, NAN); expected = MPC_ERR_NONFINITE; break;
    case 12: rc = mpc_set_gravity(&g_rt, -INFINITY); expected = MPC_ERR_NONFINITE; break;
    case 13: rc = mpc_set_command(&g_rt, 0.5, 0.0, 0.0, 0.0); expected = MPC_ERR_RANGE; break;
    case 14: rc = mpc_set_command(&g_rt, NAN, 0.0, 0.0, 0.29); expected = MPC_ERR_NONFINITE; break;
    case 15: for (i = 0; i < 4 * MPC_N; ++i) table[i] = 1;
        table[irand(4 * MPC_N)] = chance(0.5) ? 2 : -1;
        rc = mpc_set_contacts(&g_rt, table); expected = MPC_ERR_RANGE; break;
    case 16: rc = mpc_set_gait(&g_rt, chance(0.5) ? -1 : MPC_GAIT_COUNT + irand(200)); expected = MPC_ERR_RANGE; break;
    case 17: { int off[4], dur[4]; memcpy(off, off_ok, sizeof off); memcpy(dur, dur_ok, sizeof dur);
        if (chance(0.5)) off[irand(4)] = 10; else dur[irand(4)] = 11;
        rc = mpc_set_custom_gait(&g_rt, 10, off, dur); expected = MPC_ERR_RANGE; } break;
    case 18: rc = mpc_set_iterations_per_step(&g_rt, -irand(3)); expected = MPC_ERR_RANGE; break;
    case 19: for (i = 0; i < 12 * MPC_N; ++i) big[i] = s->feet[i % 12];
#if MPC_N_FEET_SETS == MPC_N
        big[irand(12 * MPC_N)] = INFINITY; expected = MPC_ERR_NONFINITE;
#else
        expected = MPC_ERR_SIZE;
#endif
        rc = mpc_set_feet_horizon(&g_rt, big); break;
    case 20: for (i = 0; i < 12 * MPC_N; ++i) big[i] = 0.0;
        big[irand(12 * MPC_N)] = NAN;
        rc = mpc_set_reference(&g_rt, big); expected = MPC_ERR_NONFINITE; break;
    case 21: rc = mpc_set_solver(&g_rt, -1, 1); expected = MPC_ERR_RANGE; break;
    case 22: rc = mpc_set_state(&g_rt, s->p, NULL, q, s->w); expected = MPC_ERR_NULL; break;
    default: rc = mpc_set_custom_gait(&g_rt, 0, off_ok, dur_ok); expected = MPC_ERR_RANGE; break;
    }
    if (rc != expected) {
        char what[40];
        snprintf(what, sizeof what, "invalid input of kind %d", kind);
        failure(solve, what, rc, expected);
    }
}

/* ---- checks of one solve ---- */
static void check_solution(int solve, int status, int max_iter_limited)
{
    static double u[MPC_NU];
    static int table[4 * MPC_N];
    mpc_info info;
    const double mu = g_rt.p[MPC_M_(P_MU)], f_max = g_rt.p[MPC_M_(P_F_MAX)];
    int i, stance = 0;
    if (!(status == MPC_SOLVED || (max_iter_limited && status == MPC_MAX_ITER))) {
        failure(solve, "status", status, MPC_SOLVED);
    }
    mpc_get_solution(&g_rt, u);
    mpc_get_reference(&g_rt, NULL, table);
    mpc_get_info(&g_rt, &info);
    if (info.status != status) failure(solve, "info.status", info.status, status);
    for (i = 0; i < 4 * MPC_N; ++i) {
        const double fx = u[3 * i], fy = u[3 * i + 1], fz = u[3 * i + 2];
        stance += table[i];
        if (!isfinite(fx) || !isfinite(fy) || !isfinite(fz)) {
            failure(solve, "non-finite force at foot", i, -1);
            continue;
        }
        if (!table[i]) {
            if (fx != 0.0 || fy != 0.0 || fz != 0.0) failure(solve, "force on a swing foot", i, -1);
        } else if (status == MPC_SOLVED) {
            if (fz < -FORCE_TOL || fz > f_max + FORCE_TOL) failure(solve, "fz out of [0, f_max] at foot", i, -1);
            if (fabs(fx) > mu * fz + FORCE_TOL || fabs(fy) > mu * fz + FORCE_TOL) {
                failure(solve, "force outside the friction pyramid at foot", i, -1);
            }
        }
    }
    if (info.n_stance != stance) failure(solve, "info.n_stance", info.n_stance, stance);
    if (!isfinite(info.objective) || !isfinite(info.primal_residual)) failure(solve, "non-finite info", 0, 1);
}

int main(int argc, char **argv)
{
    static const double w_mit[12] = {0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1};
    static const double I_mit[9] = {0.07, 0, 0, 0, 0.26, 0, 0, 0, 0.242};
    static double ref[12 * MPC_N], feet_h[12 * MPC_N];
    static int table[4 * MPC_N];
    walk s;
    double q[4], dt = 0.026;
    int n = 1000, k, i, rc, rejected = 0, solved = 0, max_iter = 0, failed = 0, gait_uses[MPC_GAIT_COUNT + 1] = {0};
    double time_us = 0.0;

    if (argc > 1) {
        n = atoi(argv[1]);
        if (n < 1) {
            fprintf(stderr, "usage: soak_runtime [solves >= 1]\n");
            return 2;
        }
    }
    memset(&s, 0, sizeof s);
    s.p[2] = 0.29;
    walk_step(&s, dt);
    if (mpc_init(&g_rt) != MPC_OK) return 1;
    if (mpc_set_clock(&g_rt, mpc_clock_posix_us) != MPC_OK) return 1;

    for (k = 0; k < n; ++k) {
        int limited = 0, status, ticks;
        mpc_info info;
        g_solve_failed = 0;

        /* now and then start over: not ready until state and feet are set again */
        if (k > 0 && k % 397 == 0) {
            mpc_init(&g_rt);
            mpc_set_clock(&g_rt, mpc_clock_posix_us);
            dt = 0.026;
            rc = mpc_solve(&g_rt);
            if (rc != MPC_ERR_NOT_READY) failure(k, "solve right after init", rc, MPC_ERR_NOT_READY);
        }
        /* gaits: every named one in turn, a custom one in between */
        if (k % 40 == 0) {
            const int id = (k / 40) % (MPC_GAIT_COUNT + 1);
            if (id < MPC_GAIT_COUNT) {
                rc = mpc_set_gait(&g_rt, id);
            } else {
                int off[4], dur[4], segs = 4 + irand(17);
                for (i = 0; i < 4; ++i) {
                    off[i] = irand(segs);
                    dur[i] = irand(segs + 1);
                }
                rc = mpc_set_custom_gait(&g_rt, segs, off, dur);
            }
            if (rc != MPC_OK) failure(k, "set gait", rc, MPC_OK);
            gait_uses[id] += 1;
        }
        if (k % 23 == 0 || chance(0.02)) {
            rc = mpc_set_command(&g_rt, srand_sym(1.2) + 0.3, srand_sym(0.5), srand_sym(1.5), 0.22 + 0.1 * urand());
            if (rc != MPC_OK) failure(k, "set command", rc, MPC_OK);
        }
        if (chance(0.01)) {
            rc = mpc_set_iterations_per_step(&g_rt, chance(0.5) ? 13 : 1 + irand(30));
            if (rc != MPC_OK) failure(k, "set iterations", rc, MPC_OK);
        }
        /* robot and cost parameters */
        if (chance(0.04)) {
            double I[9], w[12];
            random_spd(I);
            for (i = 0; i < 12; ++i) w[i] = w_mit[i] * (0.2 + 3.0 * urand());
            rc = mpc_set_robot(&g_rt, 6.0 + 9.0 * urand(), I);
            rc |= mpc_set_friction(&g_rt, 0.2 + 0.8 * urand());
            rc |= mpc_set_force_limit(&g_rt, 60.0 + 140.0 * urand());
            rc |= mpc_set_weights(&g_rt, w, 1e-5 * (1.0 + 99.0 * urand()));
            dt = 0.015 + 0.025 * urand();
            rc |= mpc_set_dt(&g_rt, dt);
            rc |= mpc_set_gravity(&g_rt, 9.0 + urand());
            if (rc != MPC_OK) failure(k, "set parameters", rc, MPC_OK);
        } else if (chance(0.01)) { /* back to MIT's */
            rc = mpc_set_robot(&g_rt, 9.0, I_mit) | mpc_set_friction(&g_rt, 0.4) | mpc_set_force_limit(&g_rt, 120.0) |
                 mpc_set_weights(&g_rt, w_mit, 4e-5) | mpc_set_dt(&g_rt, 0.026) | mpc_set_gravity(&g_rt, 9.81);
            dt = 0.026;
            if (rc != MPC_OK) failure(k, "reset parameters", rc, MPC_OK);
        }
        /* user contact tables and references, then back to the generators */
        if (chance(0.03)) {
            for (i = 0; i < 4 * MPC_N; ++i) table[i] = chance(0.6);
            if ((rc = mpc_set_contacts(&g_rt, table)) != MPC_OK) failure(k, "set contacts", rc, MPC_OK);
        } else if (g_rt.contact_source == MPC_FROM_USER && chance(0.3)) {
            if ((rc = mpc_set_gait(&g_rt, irand(MPC_GAIT_COUNT))) != MPC_OK) failure(k, "set gait", rc, MPC_OK);
        }
        if (chance(0.03)) {
            for (i = 0; i < MPC_N; ++i) {
                int j;
                for (j = 0; j < 12; ++j) ref[12 * i + j] = srand_sym(0.05);
                ref[12 * i + 2] = s.rpy[2] + srand_sym(0.1);
                ref[12 * i + 3] = s.p[0] + 0.02 * i;
                ref[12 * i + 4] = s.p[1];
                ref[12 * i + 5] = 0.29;
            }
            if ((rc = mpc_set_reference(&g_rt, ref)) != MPC_OK) failure(k, "set reference", rc, MPC_OK);
        }
        /* invalid inputs: rejected, the runtime keeps going */
        if (chance(0.15)) {
            try_invalid(k, &s);
            ++rejected;
        }
        /* the measured state */
        walk_step(&s, dt);
        quat_from_rpy(s.rpy, q);
        if ((rc = mpc_set_state(&g_rt, s.p, s.v, q, s.w)) != MPC_OK) failure(k, "set state", rc, MPC_OK);
#if MPC_N_FEET_SETS == MPC_N
        if (chance(0.5)) {
            for (i = 0; i < 12 * MPC_N; ++i) feet_h[i] = s.feet[i % 12] + (i % 3 == 0 ? -0.01 * (i / 12) : 0.0);
            rc = mpc_set_feet_horizon(&g_rt, feet_h);
        } else {
            rc = mpc_set_feet(&g_rt, s.feet);
        }
#else
        (void)feet_h;
        rc = mpc_set_feet(&g_rt, s.feet);
#endif
        if (rc != MPC_OK) failure(k, "set feet", rc, MPC_OK);
        /* an iteration budget now and then */
        if (chance(0.03)) {
            limited = 1;
            rc = mpc_set_solver(&g_rt, 1 + irand(3), irand(2));
        } else {
            rc = mpc_set_solver(&g_rt, 0, !chance(0.05));
        }
        if (rc != MPC_OK) failure(k, "set solver", rc, MPC_OK);

        status = mpc_solve(&g_rt);
        check_solution(k, status, limited);
        solved += status == MPC_SOLVED;
        max_iter += status == MPC_MAX_ITER;
        mpc_get_info(&g_rt, &info);
        time_us += info.solve_time_us;

        /* the control ticks until the next update: usually one MPC step */
        ticks = chance(0.8) ? 13 : 1 + irand(30);
        for (i = 0; i < ticks; ++i) {
            mpc_gait_state gs;
            mpc_advance(&g_rt);
            ++g_tick;
            if (mpc_get_gait_state(&g_rt, &gs) != MPC_OK || !isfinite(gs.cycle_phase)) {
                failure(k, "gait state", 0, 1);
            }
        }
        failed += g_solve_failed;
    }
    printf("soak: %d updates on %s (N = %d, %s feet, %s), %d solved, %d max_iter (budget 1-3), "
           "%d invalid inputs rejected, %ld ticks, mean update %.1f us\n",
           n, MPC_STR_(MPC_PROBLEM), MPC_N, MPC_N_FEET_SETS == MPC_N ? "per-step" : "fixed",
           SOLVER_NAME, solved, max_iter, rejected, g_tick, time_us / n);
    printf("gaits used:");
    for (i = 0; i <= MPC_GAIT_COUNT; ++i) {
        printf(" %s %d", i < MPC_GAIT_COUNT ? mpc_gait_name(i) : "custom", gait_uses[i]);
    }
    printf("\n");
    if (g_failures) fprintf(stderr, "soak: %d failed checks in %d updates\n", g_failures, failed);
    printf("soak: %d passed, %d failed\n", n - failed, failed);
    return g_failures ? 1 : 0;
}
