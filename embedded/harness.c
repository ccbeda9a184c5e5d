/**
 * @file harness.c
 * @brief Bare-metal harness: solves every compiled-in case through the mpcgen runtime
 *        (setters, then mpc_solve, cold start) and prints one line per case.
 *
 * Output lines (parsed by embedded/emb.py; numbers in hex, doubles as their IEEE bits):
 *   H <N> <NP> <sizeof workspace> <sizeof mpc_runtime> <cases> <scalar bytes>
 *   K <timer ticks of a 2 n + 1 instruction loop> <n>
 *   C <case> <setter error> <status> <iterations> <n_active> <ticks> <params equal> <build ticks>
 *     <12 forces>   (build ticks: <problem>_build_qp alone on the same parameters, run after
 *     the update: the model, condensing and QP build share of an update) <solve us>
 *     (mpc_info.solve_time_us: the runtime timing itself through its clock hook, board_clock_us)
 *   S <stack bytes used> <stack bytes reserved>
 *   E
 */
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "emb_cases.h"

#define OFFP(name) MPC_M_(MPC_CAT_(P_, name))
#define CALIBRATION_LOOPS 1000000u

static mpc_runtime mpc;
static char line[32 + 17 * 24];
static double params_back[MPC_NP];

static char *put_hex(char *out, uint64_t v, int digits)
{
    static const char k_digits[] = "0123456789abcdef";
    int i;
    for (i = digits - 1; i >= 0; --i) *out++ = k_digits[(v >> (4 * i)) & 0xFu];
    *out++ = ' ';
    return out;
}

static char *put_u32(char *out, uint32_t v) { return put_hex(out, v, 8); }

static char *put_double(char *out, double d)
{
    uint64_t bits;
    memcpy(&bits, &d, sizeof bits);
    return put_hex(out, bits, 16);
}

static void end_line(char *out)
{
    out[-1] = '\n';
    *out = '\0';
    board_puts(line);
}

/** Loads parameter vector @p p into the runtime through its setters; 0 or the first error. */
static int load_case(const double *p)
{
    int contacts[4 * MPC_N];
    int i, e = 0;
    for (i = 0; i < 4 * MPC_N; ++i) contacts[i] = p[OFFP(CONTACTS) + i] > 0.5 ? 1 : 0;
    if (!e) e = mpc_set_robot(&mpc, p[OFFP(MASS)], p + OFFP(INERTIA));
    if (!e) e = mpc_set_friction(&mpc, p[OFFP(MU)]);
    if (!e) e = mpc_set_force_limit(&mpc, p[OFFP(F_MAX)]);
    if (!e) e = mpc_set_weights(&mpc, p + OFFP(WEIGHTS), p[OFFP(ALPHA)]);
    if (!e) e = mpc_set_gravity(&mpc, p[OFFP(GRAVITY)]);
    if (!e) e = mpc_set_dt(&mpc, p[OFFP(DT)]);
    if (!e) e = mpc_set_state(&mpc, p + OFFP(POSITION), p + OFFP(VELOCITY), p + OFFP(QUATERNION),
                              p + OFFP(ANGULAR_VELOCITY));
    if (!e) e = MPC_N_FEET_SETS == 1 ? mpc_set_feet(&mpc, p + OFFP(FEET)) : mpc_set_feet_horizon(&mpc, p + OFFP(FEET));
    if (!e) e = mpc_set_reference(&mpc, p + OFFP(REFERENCE));
    if (!e) e = mpc_set_contacts(&mpc, contacts);
    if (!e) e = mpc_set_solver(&mpc, 0, 0);
    return e;
}

static void solve_case(int k)
{
    const double *p = emb_cases[k];
    double forces[12];
    mpc_info info;
    uint32_t t0, t1, t2, t3;
    int i, err, status = -1;
    char *out = line;
    (void)mpc_init(&mpc);
    (void)mpc_set_clock(&mpc, board_clock_us);
    err = load_case(p);
    t0 = board_timer_now();
    if (!err) status = mpc_solve(&mpc);
    t1 = board_timer_now();
    (void)mpc_get_info(&mpc, &info);
    (void)mpc_get_forces(&mpc, forces);
    (void)mpc_get_params(&mpc, params_back);
    t2 = board_timer_now();
    (void)MPC_P_(build_qp)(&mpc.ws, params_back);
    t3 = board_timer_now();
    *out++ = 'C';
    *out++ = ' ';
    out = put_u32(out, (uint32_t)k);
    out = put_u32(out, (uint32_t)err);
    out = put_u32(out, (uint32_t)status);
    out = put_u32(out, (uint32_t)info.iterations);
    out = put_u32(out, (uint32_t)info.n_active);
    out = put_u32(out, t0 - t1);
    out = put_u32(out, memcmp(params_back, p, sizeof params_back) == 0 ? 1u : 0u);
    out = put_u32(out, t2 - t3);
    for (i = 0; i < 12; ++i) out = put_double(out, forces[i]);
    out = put_u32(out, (uint32_t)info.solve_time_us);
    end_line(out);
}

int main(void)
{
    char *out = line;
    uint32_t t0, t1;
    int k;
    board_timer_start();
    *out++ = 'H';
    *out++ = ' ';
    out = put_u32(out, (uint32_t)MPC_N);
    out = put_u32(out, (uint32_t)MPC_NP);
    out = put_u32(out, (uint32_t)sizeof(MPC_P_(workspace)));
    out = put_u32(out, (uint32_t)sizeof(mpc_runtime));
    out = put_u32(out, (uint32_t)emb_n_cases);
    out = put_u32(out, (uint32_t)sizeof(MPC_P_(real)));
    end_line(out);
    t0 = board_timer_now();
    board_spin(CALIBRATION_LOOPS);
    t1 = board_timer_now();
    out = line;
    *out++ = 'K';
    *out++ = ' ';
    out = put_u32(out, t0 - t1);
    out = put_u32(out, CALIBRATION_LOOPS);
    end_line(out);
    for (k = 0; k < emb_n_cases; ++k) solve_case(k);
    out = line;
    *out++ = 'S';
    *out++ = ' ';
    out = put_u32(out, board_stack_used());
    out = put_u32(out, board_stack_size());
    end_line(out);
    board_puts("E\n");
    return 0;
}
