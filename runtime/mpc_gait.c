/**
 * @file mpc_gait.c
 * @brief MIT OffsetDurationGait scheduler (see mpc_gait.h).
 */
#include "mpc_gait.h"

#include <stddef.h>

static const int k_offsets[MPC_GAIT_COUNT][4] = {
    {0, 5, 5, 0}, {0, 5, 5, 0}, {5, 5, 0, 0}, {0, 0, 0, 0},
    {5, 0, 5, 0}, {0, 2, 7, 9}, {0, 3, 5, 8}, {0, 0, 0, 0},
};
static const int k_durations[MPC_GAIT_COUNT][4] = {
    {5, 5, 5, 5}, {4, 4, 4, 4}, {4, 4, 4, 4}, {4, 4, 4, 4},
    {5, 5, 5, 5}, {4, 4, 4, 4}, {5, 5, 5, 5}, {10, 10, 10, 10},
};
static const char *const k_names[MPC_GAIT_COUNT] = {
    "trotting", "trot_running", "bounding", "pronking", "pacing", "galloping", "walking", "standing",
};

int mpc_gait_custom(mpc_gait *g, int segments, const int offsets[4], const int durations[4],
                    int iterations_per_segment)
{
    int leg;
    if (!g || !offsets || !durations || segments < 1 || segments > MPC_GAIT_MAX_SEGMENTS ||
        iterations_per_segment < 1) {
        return -1;
    }
    for (leg = 0; leg < 4; ++leg) {
        if (offsets[leg] < 0 || offsets[leg] >= segments || durations[leg] < 0 || durations[leg] > segments) {
            return -1;
        }
    }
    g->id = MPC_GAIT_CUSTOM;
    g->segments = segments;
    for (leg = 0; leg < 4; ++leg) {
        g->offsets[leg] = offsets[leg];
        g->durations[leg] = durations[leg];
    }
    g->iterations_per_segment = iterations_per_segment;
    g->iteration = 0;
    return 0;
}

int mpc_gait_init(mpc_gait *g, int id, int iterations_per_segment)
{
    if (id < 0 || id >= MPC_GAIT_COUNT) {
        return -1;
    }
    if (mpc_gait_custom(g, 10, k_offsets[id], k_durations[id], iterations_per_segment) != 0) {
        return -1;
    }
    g->id = id;
    return 0;
}

void mpc_gait_advance(mpc_gait *g)
{
    g->iteration += 1;
}

int mpc_gait_segment(const mpc_gait *g)
{
    return (int)((g->iteration / g->iterations_per_segment) % g->segments);
}

void mpc_gait_table(const mpc_gait *g, int horizon, int *table)
{
    const int k = mpc_gait_segment(g);
    int i, leg;
    for (i = 0; i < horizon; ++i) {
        const int iter = (k + i + 1) % g->segments;
        for (leg = 0; leg < 4; ++leg) {
            int progress = iter - g->offsets[leg];
            if (progress < 0) {
                progress += g->segments;
            }
            table[4 * i + leg] = progress < g->durations[leg] ? 1 : 0;
        }
    }
}

void mpc_gait_get_state(const mpc_gait *g, double dt_mpc, mpc_gait_state *s)
{
    const long ips = g->iterations_per_segment;
    const long cycle = ips * g->segments;
    const long tick = g->iteration % cycle;
    const double phase = (double)tick / (double)cycle;
    const double cycle_time = dt_mpc * g->segments;
    const double dt_tick = dt_mpc / (double)ips;
    int leg;
    s->cycle_phase = phase;
    s->segment = mpc_gait_segment(g);
    for (leg = 0; leg < 4; ++leg) {
        const double off = (double)g->offsets[leg] / g->segments;
        const double dur = (double)g->durations[leg] / g->segments;
        const long stance_ticks = (long)g->durations[leg] * ips;
        long since = tick - (long)g->offsets[leg] * ips; /* ticks since this leg's stance began */
        double st = phase - off, sw_off = off + dur, sw;
        const double sw_dur = 1.0 - dur;
        if (st < 0.0) st += 1.0;
        /* MIT getContactState */
        s->stance_phase[leg] = (st > dur || dur <= 0.0) ? 0.0 : st / dur;
        if (sw_off > 1.0) sw_off -= 1.0;
        sw = phase - sw_off;
        if (sw < 0.0) sw += 1.0;
        /* MIT getSwingState */
        s->swing_phase[leg] = (sw > sw_dur || sw_dur <= 0.0) ? 0.0 : sw / sw_dur;
        /* contact and time left in whole ticks: exact, and the same rule as mpc_gait_table */
        if (since < 0) since += cycle;
        s->contact[leg] = since < stance_ticks ? 1 : 0;
        s->stance_duration[leg] = dur * cycle_time;
        s->swing_duration[leg] = sw_dur * cycle_time;
        s->time_remaining[leg] = (double)(s->contact[leg] ? stance_ticks - since : cycle - since) * dt_tick;
    }
}

const char *mpc_gait_name(int id)
{
    if (id >= 0 && id < MPC_GAIT_COUNT) {
        return k_names[id];
    }
    return id == MPC_GAIT_CUSTOM ? "custom" : "unknown";
}
