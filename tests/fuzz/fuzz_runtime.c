/**
 * @file fuzz_runtime.c
 * @brief libFuzzer target: arbitrary sequences of runtime (runtime/mpc_runtime.h)
 *        setter, advance and solve calls on one mpc_runtime.
 *
 * Input: byte 0 bit 0 = start with the nominal state and feet set (else the first
 * solves are "not ready"); then operations, one byte each (op mod 18) followed by its
 * arguments: 0 robot (mass, inertia diagonal, off-diagonal: 7 doubles), 1 friction,
 * 2 force limit, 3 dt, 4 gravity (1 double), 5 one weight (u8 index, double) and
 * alpha (double), 6 one state entry (u8 index mod 13, double), 7 one foot entry
 * (u8, double), 8 one reference entry (u16, double), 9 command (4 doubles),
 * 10 one contact entry (u16, u8 value: 0, 1, 2 or -1), 11 gait (u8 id - 1),
 * 12 custom gait (u8 segments, 4 + 4 u8 offsets and durations), 13 iterations per
 * step (u8 - 8), 14 advance (u8 ticks), 15 solver (u8 budget - 2, u8 warm),
 * 16-17 solve (at most 10 per input). Every setter's code must be a documented one;
 * every solve is checked by fz_check_solve() on the parameters and forces the
 * runtime reports.
 */
#include "fuzz_common.h"

#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FZ_MAX_SOLVES 10

static mpc_runtime fz_rt;

typedef struct fz_state {
    double x[13];            /* position, velocity, quaternion, angular velocity */
    double feet[12];
    double ref[12 * MPC_N];
    int table[4 * MPC_N];
} fz_state;

static void fz_code(int rc)
{
    if (rc > 0 || rc < MPC_ERR_SIZE) {
        fprintf(stderr, "fuzz invariant violated: setter returned %d\n", rc);
        abort();
    }
}

static void fz_state_init(fz_state *st, const double *p)
{
    int i;
    for (i = 0; i < 13; ++i) st->x[i] = p[i]; /* position .. angular velocity come first */
    for (i = 0; i < 12; ++i) st->feet[i] = p[FZ_OFF(FEET) + i];
    for (i = 0; i < 12 * MPC_N; ++i) st->ref[i] = p[FZ_OFF(REFERENCE) + i];
    for (i = 0; i < 4 * MPC_N; ++i) st->table[i] = 1;
}

static int fz_set_state(fz_state *st)
{
    return mpc_set_state(&fz_rt, st->x, st->x + 3, st->x + 6, st->x + 10);
}

static void fz_solve(void)
{
    static double p[MPC_NP], u[MPC_NU];
    mpc_info info;
    const int rc = mpc_solve(&fz_rt);
    fz_code(rc < 0 ? rc : 0);
    if (rc < 0) return;
    mpc_get_params(&fz_rt, p);
    mpc_get_solution(&fz_rt, u);
    mpc_get_info(&fz_rt, &info);
    if (info.status != rc) fz_check_solve(-1, p, u, 0.0);
    fz_check_solve(rc, p, u, info.primal_residual);
}

static int fz_robot(fz_reader *r)
{
    double inertia[9] = {0};
    const double mass = fz_f64(r);
    int i;
    for (i = 0; i < 3; ++i) inertia[4 * i] = fz_f64(r);
    inertia[1] = inertia[3] = fz_f64(r);
    inertia[2] = inertia[6] = fz_f64(r);
    inertia[5] = inertia[7] = fz_f64(r);
    return mpc_set_robot(&fz_rt, mass, inertia);
}

static int fz_gait(fz_reader *r, unsigned op)
{
    int off[4], dur[4], i;
    if (op == 11u) return mpc_set_gait(&fz_rt, (int)fz_u8(r) - 1);
    if (op == 13u) return mpc_set_iterations_per_step(&fz_rt, (int)fz_u8(r) - 8);
    if (op == 14u) {
        const unsigned n = fz_u8(r);
        unsigned t;
        for (t = 0; t < n; ++t) fz_code(mpc_advance(&fz_rt));
        return 0;
    }
    {
        const int seg = (int)fz_u8(r);
        for (i = 0; i < 4; ++i) off[i] = (int)fz_u8(r);
        for (i = 0; i < 4; ++i) dur[i] = (int)fz_u8(r);
        return mpc_set_custom_gait(&fz_rt, seg, off, dur);
    }
}

static int fz_op(fz_reader *r, fz_state *st, unsigned op)
{
    double w[12] = {0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1};
    double a, b, c, d;
    unsigned i;
    switch (op) {
    case 0: return fz_robot(r);
    case 1: return mpc_set_friction(&fz_rt, fz_f64(r));
    case 2: return mpc_set_force_limit(&fz_rt, fz_f64(r));
    case 3: return mpc_set_dt(&fz_rt, fz_f64(r));
    case 4: return mpc_set_gravity(&fz_rt, fz_f64(r));
    case 5:
        i = fz_u8(r) % 12u;
        w[i] = fz_f64(r);
        return mpc_set_weights(&fz_rt, w, fz_f64(r));
    case 6:
        i = fz_u8(r) % 13u;
        st->x[i] = fz_f64(r);
        return fz_set_state(st);
    case 7:
        i = fz_u8(r) % 12u;
        st->feet[i] = fz_f64(r);
        return mpc_set_feet(&fz_rt, st->feet);
    case 8:
        i = fz_u16(r) % (12u * MPC_N);
        st->ref[i] = fz_f64(r);
        return mpc_set_reference(&fz_rt, st->ref);
    case 9:
        a = fz_f64(r);
        b = fz_f64(r);
        c = fz_f64(r);
        d = fz_f64(r);
        return mpc_set_command(&fz_rt, a, b, c, d);
    case 10:
        i = fz_u16(r) % (4u * MPC_N);
        st->table[i] = (int)(fz_u8(r) % 4u);
        st->table[i] = st->table[i] == 3 ? -1 : st->table[i];
        return mpc_set_contacts(&fz_rt, st->table);
    case 15:
        a = (double)fz_u8(r);
        return mpc_set_solver(&fz_rt, (int)a - 2, (int)(fz_u8(r) & 1u));
    default: return fz_gait(r, op);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static double p0[MPC_NP];
    fz_reader r;
    fz_state st;
    int solves = 0;
    r.data = data;
    r.size = size;
    r.pos = 0;
    fz_code(mpc_init(&fz_rt));
    fz_nominal_params(p0);
    fz_state_init(&st, p0);
    if (fz_u8(&r) & 1u) {
        fz_code(fz_set_state(&st));
        fz_code(mpc_set_feet(&fz_rt, st.feet));
    }
    while (!fz_short(&r, 1)) {
        const unsigned op = fz_u8(&r) % 18u;
        if (op >= 16u) {
            if (solves++ < FZ_MAX_SOLVES) fz_solve();
            continue;
        }
        fz_code(fz_op(&r, &st, op));
    }
    return 0;
}
