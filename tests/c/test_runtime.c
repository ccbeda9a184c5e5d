/**
 * @file test_runtime.c
 * @brief cmocka unit tests of the C runtime (runtime/mpc_runtime.h, mpc_gait.h,
 *        mpc_reference.h) over one generated problem.
 *
 * Build (see tests/c/Makefile): compile with -DMPC_PROBLEM=<name>
 * -DMPC_PROBLEM_UPPER=<NAME> -I<problem folder> -Iruntime, link the runtime, the
 * problem's .c files, -lcmocka -lm. The tests adapt to the problem's horizon, feet
 * mode (fixed / per-step) and solver (exact / ADMM) through its header.
 *
 * What is checked:
 *  - the gait scheduler against a literal transcription of MIT's
 *    OffsetDurationGait (getMpcTable, setIterations, getContactState,
 *    getSwingState, getCurrentStance/SwingTime), at every control tick of two
 *    cycles, for the eight named gaits, custom gaits and several horizons;
 *  - every setter rejects each kind of bad input with the documented code and
 *    leaves the runtime byte-for-byte unchanged (then solves exactly as an
 *    untouched copy does);
 *  - standing and trotting solves, and the reference generator's rows
 *    (FORMULATION.md, "Reference trajectory").
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <limits.h>
#include <math.h>
#include <string.h>

#include "mpc_runtime.h"

/* ---- what the problem is (from its generated header) ---- */
#if MPC_M_(SOLVER_ADMM)
#define TEST_ADMM 1
#else
#define TEST_ADMM 0
#endif
#if MPC_M_(USE_FLOAT)
#define TEST_FLOAT 1
#else
#define TEST_FLOAT 0
#endif
#define TEST_PER_STEP_FEET (MPC_N_FEET_SETS == MPC_N)

/* Force accuracy [N] a solve is held to: exact double solver, else the solver's tolerance. */
#if TEST_ADMM || TEST_FLOAT
#define FORCE_TOL 0.5
#else
#define FORCE_TOL 1e-6
#endif

#define PI 3.14159265358979323846
#define MIT_DT 0.026
#define MIT_ITERATIONS 13 /* control ticks per MPC step */
#define GRAVITY 9.81
#define MASS 9.0
#define HEIGHT 0.29

/* ---- small helpers ---- */

#define CHECK(cond, ...)                                                                                              \
    do {                                                                                                              \
        if (!(cond)) {                                                                                                \
            print_error("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);                                      \
            print_error(__VA_ARGS__);                                                                                 \
            print_error("\n");                                                                                        \
            fail();                                                                                                   \
        }                                                                                                             \
    } while (0)

#define CHECK_CLOSE(a, b, tol)                                                                                        \
    do {                                                                                                              \
        const double a_ = (a), b_ = (b);                                                                              \
        CHECK(fabs(a_ - b_) <= (tol), "%s = %.17g, %s = %.17g, tol %g", #a, a_, #b, b_, (double)(tol));               \
    } while (0)

/* Scratch runtimes (large: static storage, zero-initialised so memcmp sees no indeterminate bytes). */
static mpc_runtime g_a, g_b, g_c;

static const double k_feet_stand[12] = {
    0.19, -0.11, -HEIGHT, 0.19, 0.11, -HEIGHT, -0.19, -0.11, -HEIGHT, -0.19, 0.11, -HEIGHT,
};
static const double k_zero3[3] = {0.0, 0.0, 0.0};
static const double k_quat_identity[4] = {1.0, 0.0, 0.0, 0.0};

/* Unit quaternion (w, x, y, z) of Z-Y-X Euler angles (yaw, pitch, roll). */
static void quat_from_rpy(double roll, double pitch, double yaw, double q[4])
{
    const double cr = cos(0.5 * roll), sr = sin(0.5 * roll);
    const double cp = cos(0.5 * pitch), sp = sin(0.5 * pitch);
    const double cy = cos(0.5 * yaw), sy = sin(0.5 * yaw);
    q[0] = cr * cp * cy + sr * sp * sy;
    q[1] = sr * cp * cy - cr * sp * sy;
    q[2] = cr * sp * cy + sr * cp * sy;
    q[3] = cr * cp * sy - sr * sp * cy;
}

static void set_state_yaw(mpc_runtime *m, const double pos[3], double yaw)
{
    double q[4];
    quat_from_rpy(0.0, 0.0, yaw, q);
    assert_int_equal(mpc_set_state(m, pos, k_zero3, q, k_zero3), MPC_OK);
}

/* Standing at the nominal height, zero error, all feet under the hips. */
static void setup_standing(mpc_runtime *m)
{
    const double pos[3] = {0.0, 0.0, HEIGHT};
    assert_int_equal(mpc_init(m), MPC_OK);
    assert_int_equal(mpc_set_state(m, pos, k_zero3, k_quat_identity, k_zero3), MPC_OK);
    assert_int_equal(mpc_set_feet(m, k_feet_stand), MPC_OK);
}

/*
 * A trotting case with errors in every state component and asymmetric feet, so
 * that the forces depend on every parameter. One solve done (warm start exists).
 */
static void setup_trot(mpc_runtime *m)
{
    const double pos[3] = {0.02, -0.01, 0.27}, vel[3] = {0.2, -0.1, 0.05}, omega[3] = {0.1, -0.05, 0.2};
    const double feet[12] = {0.20, -0.12, -0.27, 0.18, 0.10, -0.28, -0.17, -0.11, -0.27, -0.20, 0.12, -0.26};
    double q[4];
    assert_int_equal(mpc_init(m), MPC_OK);
    quat_from_rpy(0.03, -0.04, 0.3, q);
    assert_int_equal(mpc_set_state(m, pos, vel, q, omega), MPC_OK);
    assert_int_equal(mpc_set_feet(m, feet), MPC_OK);
    assert_int_equal(mpc_set_gait(m, MPC_GAIT_TROTTING), MPC_OK);
    assert_int_equal(mpc_set_command(m, 0.8, 0.2, 0.4, HEIGHT), MPC_OK);
    {
        int t;
        for (t = 0; t < 20; ++t) assert_int_equal(mpc_advance(m), MPC_OK);
    }
    assert_int_equal(mpc_solve(m), MPC_SOLVED);
}

/* What a solve produced, for comparisons. */
typedef struct outcome {
    int status;
    double u[MPC_NU];
    double ref[12 * MPC_N];
    int table[4 * MPC_N];
} outcome;

static void solve_outcome(mpc_runtime *m, outcome *o)
{
    o->status = mpc_solve(m);
    assert_int_equal(mpc_get_solution(m, o->u), MPC_OK);
    assert_int_equal(mpc_get_reference(m, o->ref, o->table), MPC_OK);
}

static int same_outcome(const outcome *a, const outcome *b)
{
    return a->status == b->status && memcmp(a->u, b->u, sizeof a->u) == 0 &&
           memcmp(a->ref, b->ref, sizeof a->ref) == 0 && memcmp(a->table, b->table, sizeof a->table) == 0;
}

/*
 * g_b holds a copy of g_a taken just before `what` ran on g_a and returned `rc`.
 * Checks the code, that g_a is byte-for-byte unchanged, and that g_a and the copy
 * then solve to identical results.
 */
static void check_rejected(int expected, int rc, const char *what, int line)
{
    static outcome oa, ob;
    if (rc != expected) {
        print_error("line %d: %s returned %d, expected %d\n", line, what, rc, expected);
        fail();
    }
    if (memcmp(&g_a, &g_b, sizeof g_a) != 0) {
        print_error("line %d: %s was rejected but changed the runtime\n", line, what);
        fail();
    }
    solve_outcome(&g_a, &oa);
    solve_outcome(&g_b, &ob);
    if (!same_outcome(&oa, &ob)) {
        print_error("line %d: after rejected %s the solve differs from an untouched copy\n", line, what);
        fail();
    }
    if (g_a.have_state && g_a.have_feet && oa.status != MPC_SOLVED) {
        print_error("line %d: after rejected %s the solve returned %d\n", line, what, oa.status);
        fail();
    }
}

/* Runs `call` (which must act on &g_a) and checks it is rejected with `code`, nothing changed. */
#define REJECTS(code, call)                                                                                           \
    do {                                                                                                              \
        int rc_;                                                                                                      \
        memcpy(&g_b, &g_a, sizeof g_a);                                                                               \
        rc_ = (call);                                                                                                 \
        check_rejected((code), rc_, #call, __LINE__);                                                                 \
    } while (0)

/* Runs the valid `call` (which must act on &g_c, a copy of g_a) and checks it changes the solve. */
#define CHANGES(call)                                                                                                 \
    do {                                                                                                              \
        static outcome oc_, ob_;                                                                                      \
        memcpy(&g_c, &g_a, sizeof g_a);                                                                               \
        memcpy(&g_b, &g_a, sizeof g_a);                                                                               \
        assert_int_equal((call), MPC_OK);                                                                             \
        solve_outcome(&g_c, &oc_);                                                                                    \
        solve_outcome(&g_b, &ob_);                                                                                    \
        CHECK(!same_outcome(&oc_, &ob_), "valid %s did not change the solve (the check would be blind)", #call);      \
    } while (0)

/* ======================================================================== */
/* MIT OffsetDurationGait, transcribed literally from the MIT Cheetah-Software */
/* controller (user/MIT_Controller/Controllers/convexMPC/Gait.cpp). MIT uses   */
/* float; this is in double, as the runtime computes. Eigen 4-arrays become    */
/* loops over the legs; getMpcTable's loop bound `_nIterations` (the horizon   */
/* equals the number of segments, 10, in MIT) becomes `horizon`.               */
/* ======================================================================== */

#define MIT_MAX_HORIZON 64

typedef struct mit_gait {
    int _offsets[4];          /* offset in mpc segments */
    int _durations[4];        /* duration of step in mpc segments */
    double _offsetsFloat[4];  /* offsets in phase (0 to 1) */
    double _durationsFloat[4]; /* durations in phase (0 to 1) */
    int _stance;
    int _swing;
    int _iteration;
    int _nIterations;
    double _phase;
    int _mpc_table[4 * MIT_MAX_HORIZON];
} mit_gait;

/* OffsetDurationGait::OffsetDurationGait(int nSegment, Vec4<int> offsets, Vec4<int> durations, name) */
static void mit_OffsetDurationGait(mit_gait *g, int nSegment, const int offsets[4], const int durations[4])
{
    int i;
    for (i = 0; i < 4; ++i) {
        g->_offsets[i] = offsets[i];
        g->_durations[i] = durations[i];
    }
    g->_nIterations = nSegment;
    for (i = 0; i < 4; ++i) {
        g->_offsetsFloat[i] = (double)offsets[i] / (double)nSegment;
        g->_durationsFloat[i] = (double)durations[i] / (double)nSegment;
    }
    g->_stance = durations[0];
    g->_swing = nSegment - durations[0];
    g->_iteration = 0;
    g->_phase = 0.0;
}

/* void OffsetDurationGait::setIterations(int iterationsPerMPC, int currentIteration) */
static void mit_setIterations(mit_gait *g, int iterationsPerMPC, int currentIteration)
{
    g->_iteration = (currentIteration / iterationsPerMPC) % g->_nIterations;
    g->_phase = (double)(currentIteration % (iterationsPerMPC * g->_nIterations)) /
                (double)(iterationsPerMPC * g->_nIterations);
}

/* int* OffsetDurationGait::getMpcTable() (loop bound generalised to `horizon`) */
static const int *mit_getMpcTable(mit_gait *g, int horizon)
{
    int i, j;
    for (i = 0; i < horizon; i++) {
        int iter = (i + g->_iteration + 1) % g->_nIterations;
        int progress[4];
        for (j = 0; j < 4; j++) progress[j] = iter - g->_offsets[j]; /* Array4i progress = iter - _offsets; */
        for (j = 0; j < 4; j++) {
            if (progress[j] < 0) progress[j] += g->_nIterations;
            if (progress[j] < g->_durations[j])
                g->_mpc_table[i * 4 + j] = 1;
            else
                g->_mpc_table[i * 4 + j] = 0;
        }
    }
    return g->_mpc_table;
}

/* Vec4<float> OffsetDurationGait::getContactState() */
static void mit_getContactState(const mit_gait *g, double out[4])
{
    double progress[4];
    int i;
    for (i = 0; i < 4; i++) progress[i] = g->_phase - g->_offsetsFloat[i];
    for (i = 0; i < 4; i++) {
        if (progress[i] < 0) progress[i] += 1.;
        if (progress[i] > g->_durationsFloat[i]) {
            progress[i] = 0.;
        } else {
            progress[i] = progress[i] / g->_durationsFloat[i];
        }
    }
    for (i = 0; i < 4; i++) out[i] = progress[i];
}

/* Vec4<float> OffsetDurationGait::getSwingState() */
static void mit_getSwingState(const mit_gait *g, double out[4])
{
    double swing_offset[4], swing_duration[4], progress[4];
    int i;
    for (i = 0; i < 4; i++) swing_offset[i] = g->_offsetsFloat[i] + g->_durationsFloat[i];
    for (i = 0; i < 4; i++)
        if (swing_offset[i] > 1) swing_offset[i] -= 1.;
    for (i = 0; i < 4; i++) swing_duration[i] = 1. - g->_durationsFloat[i];
    for (i = 0; i < 4; i++) progress[i] = g->_phase - swing_offset[i];
    for (i = 0; i < 4; i++) {
        if (progress[i] < 0) progress[i] += 1.f;
        if (progress[i] > swing_duration[i]) {
            progress[i] = 0.;
        } else {
            progress[i] = progress[i] / swing_duration[i];
        }
    }
    for (i = 0; i < 4; i++) out[i] = progress[i];
}

/* float OffsetDurationGait::getCurrentStanceTime(float dtMPC, int leg) (leg unused in MIT) */
static double mit_getCurrentStanceTime(const mit_gait *g, double dtMPC) { return dtMPC * g->_stance; }
/* float OffsetDurationGait::getCurrentSwingTime(float dtMPC, int leg) (leg unused in MIT) */
static double mit_getCurrentSwingTime(const mit_gait *g, double dtMPC) { return dtMPC * g->_swing; }

/* MIT's gait table (FORMULATION.md, "Gaits"), legs FR, FL, HR, HL, typed in here independently. */
typedef struct named_gait {
    int id;
    const char *name;
    int offsets[4];
    int durations[4];
} named_gait;

static const named_gait k_mit_gaits[8] = {
    {MPC_GAIT_TROTTING, "trotting", {0, 5, 5, 0}, {5, 5, 5, 5}},
    {MPC_GAIT_TROT_RUNNING, "trot_running", {0, 5, 5, 0}, {4, 4, 4, 4}},
    {MPC_GAIT_BOUNDING, "bounding", {5, 5, 0, 0}, {4, 4, 4, 4}},
    {MPC_GAIT_PRONKING, "pronking", {0, 0, 0, 0}, {4, 4, 4, 4}},
    {MPC_GAIT_PACING, "pacing", {5, 0, 5, 0}, {5, 5, 5, 5}},
    {MPC_GAIT_GALLOPING, "galloping", {0, 2, 7, 9}, {4, 4, 4, 4}},
    {MPC_GAIT_WALKING, "walking", {0, 3, 5, 8}, {5, 5, 5, 5}},
    {MPC_GAIT_STANDING, "standing", {0, 0, 0, 0}, {10, 10, 10, 10}},
};

/* MIT's phases divide 0 by 0 for a zero-length stance or swing (NaN); the runtime reports 0 there. */
static double mit_phase_or_zero(double v) { return isnan(v) ? 0.0 : v; }

/*
 * Compares a scheduler state (its table for `horizon` steps and its per-leg timing)
 * with MIT's at control tick `tick` (MIT: setIterations(ips, tick) then the getters).
 */
static void compare_tick(const mpc_gait_state *s, const int *table, mit_gait *mit, int ips, int tick, int horizon,
                         double dt, const char *what)
{
    const int *mt;
    double cs[4], ss[4];
    int i, leg;
    mit_setIterations(mit, ips, tick);
    mt = mit_getMpcTable(mit, horizon);
    for (i = 0; i < 4 * horizon; ++i) {
        CHECK(table[i] == mt[i], "%s: tick %d horizon %d: table[step %d][leg %d] = %d, MIT %d", what, tick, horizon,
              i / 4, i % 4, table[i], mt[i]);
    }
    mit_getContactState(mit, cs);
    mit_getSwingState(mit, ss);
    CHECK(s->segment == mit->_iteration, "%s: tick %d: segment %d, MIT _iteration %d", what, tick, s->segment,
          mit->_iteration);
    CHECK(fabs(s->cycle_phase - mit->_phase) <= 1e-12, "%s: tick %d: cycle_phase %.17g, MIT _phase %.17g", what, tick,
          s->cycle_phase, mit->_phase);
    for (leg = 0; leg < 4; ++leg) {
        const int n = mit->_nIterations;
        /* stance now: the MPC-table rule at the current segment (step i = -1) */
        const int stance_now = ((mit->_iteration - mit->_offsets[leg]) % n + n) % n < mit->_durations[leg];
        const double stance_time = dt * mit->_durations[leg], swing_time = dt * (n - mit->_durations[leg]);
        CHECK(fabs(s->stance_phase[leg] - mit_phase_or_zero(cs[leg])) <= 1e-12,
              "%s: tick %d leg %d: stance_phase %.17g, MIT getContactState %.17g", what, tick, leg,
              s->stance_phase[leg], cs[leg]);
        CHECK(fabs(s->swing_phase[leg] - mit_phase_or_zero(ss[leg])) <= 1e-12,
              "%s: tick %d leg %d: swing_phase %.17g, MIT getSwingState %.17g", what, tick, leg, s->swing_phase[leg],
              ss[leg]);
        CHECK(s->contact[leg] == stance_now, "%s: tick %d leg %d: contact %d, expected %d", what, tick, leg,
              s->contact[leg], stance_now);
        CHECK(fabs(s->stance_duration[leg] - stance_time) <= 1e-12, "%s: leg %d stance_duration %.17g vs %.17g", what,
              leg, s->stance_duration[leg], stance_time);
        CHECK(fabs(s->swing_duration[leg] - swing_time) <= 1e-12, "%s: leg %d swing_duration %.17g vs %.17g", what,
              leg, s->swing_duration[leg], swing_time);
        if (mit->_durations[0] == mit->_durations[leg]) { /* MIT's scalar stance/swing time (leg ignored) */
            CHECK_CLOSE(s->stance_duration[leg], mit_getCurrentStanceTime(mit, dt), 1e-12);
            CHECK_CLOSE(s->swing_duration[leg], mit_getCurrentSwingTime(mit, dt), 1e-12);
        }
        /* time left = (1 - phase) x duration of the current stance or swing */
        {
            const double left = s->contact[leg] ? (1.0 - s->stance_phase[leg]) * stance_time
                                                : (1.0 - s->swing_phase[leg]) * swing_time;
            CHECK(fabs(s->time_remaining[leg] - left) <= 1e-12 && s->time_remaining[leg] >= 0.0,
                  "%s: tick %d leg %d (contact %d, stance phase %.17g, swing phase %.17g, cycle phase %.17g): "
                  "time_remaining %.17g, expected %.17g",
                  what, tick, leg, s->contact[leg], s->stance_phase[leg], s->swing_phase[leg], s->cycle_phase,
                  s->time_remaining[leg], left);
        }
    }
}

/* Runs a scheduler through `cycles` full cycles, comparing with MIT at every tick. */
static void run_gait_vs_mit(mpc_gait *g, const int offsets[4], const int durations[4], int segments, int ips,
                            int horizon, int cycles, const char *what)
{
    static int table[4 * MIT_MAX_HORIZON];
    static mit_gait mit;
    mpc_gait_state s;
    int tick;
    const int ticks = cycles * ips * segments;
    assert_true(horizon <= MIT_MAX_HORIZON);
    mit_OffsetDurationGait(&mit, segments, offsets, durations);
    for (tick = 0; tick < ticks; ++tick) {
        assert_int_equal((int)g->iteration, tick);
        mpc_gait_table(g, horizon, table);
        mpc_gait_get_state(g, MIT_DT, &s);
        compare_tick(&s, table, &mit, ips, tick, horizon, MIT_DT, what);
        assert_int_equal(mpc_gait_segment(g), mit._iteration);
        mpc_gait_advance(g);
    }
}

/* ---- gait tests ---- */

static void test_gait_named_mit_horizon10(void **state)
{
    int k;
    (void)state;
    for (k = 0; k < 8; ++k) {
        mpc_gait g;
        const named_gait *ng = &k_mit_gaits[k];
        assert_int_equal(mpc_gait_init(&g, ng->id, MIT_ITERATIONS), 0);
        assert_int_equal(g.segments, 10);
        assert_string_equal(mpc_gait_name(ng->id), ng->name);
        /* MIT: horizon = segments = 10, 13 ticks per segment, two full cycles */
        run_gait_vs_mit(&g, ng->offsets, ng->durations, 10, MIT_ITERATIONS, 10, 2, ng->name);
    }
}

static void test_gait_named_other_horizons(void **state)
{
    static const int horizons[] = {1, 2, 5, 9, 11, 16, 23, 40, MIT_MAX_HORIZON};
    static const int ips_list[] = {1, 7, 13};
    size_t h, k, j;
    (void)state;
    for (h = 0; h < sizeof horizons / sizeof horizons[0]; ++h) {
        for (j = 0; j < sizeof ips_list / sizeof ips_list[0]; ++j) {
            for (k = 0; k < 8; ++k) {
                mpc_gait g;
                const named_gait *ng = &k_mit_gaits[k];
                assert_int_equal(mpc_gait_init(&g, ng->id, ips_list[j]), 0);
                run_gait_vs_mit(&g, ng->offsets, ng->durations, 10, ips_list[j], horizons[h], 2, ng->name);
            }
        }
    }
}

typedef struct custom_gait {
    int segments;
    int offsets[4];
    int durations[4];
} custom_gait;

static const custom_gait k_custom[] = {
    {10, {0, 5, 5, 0}, {5, 5, 5, 5}},     /* trotting as a custom gait */
    {16, {0, 8, 8, 0}, {8, 8, 8, 8}},     /* slower trot */
    {7, {0, 1, 3, 6}, {3, 0, 7, 2}},      /* zero and full durations, unequal per leg */
    {1, {0, 0, 0, 0}, {1, 0, 1, 0}},      /* one segment */
    {20, {19, 0, 10, 5}, {1, 19, 20, 10}},
    {12, {11, 11, 0, 6}, {12, 6, 0, 11}},
};

static void test_gait_custom(void **state)
{
    static const int horizons[] = {1, 3, 10, 16, 25};
    static const int ips_list[] = {1, 5, 13};
    size_t c, h, j;
    (void)state;
    for (c = 0; c < sizeof k_custom / sizeof k_custom[0]; ++c) {
        for (h = 0; h < sizeof horizons / sizeof horizons[0]; ++h) {
            for (j = 0; j < sizeof ips_list / sizeof ips_list[0]; ++j) {
                const custom_gait *cg = &k_custom[c];
                mpc_gait g;
                assert_int_equal(mpc_gait_custom(&g, cg->segments, cg->offsets, cg->durations, ips_list[j]), 0);
                assert_int_equal(g.id, MPC_GAIT_CUSTOM);
                run_gait_vs_mit(&g, cg->offsets, cg->durations, cg->segments, ips_list[j], horizons[h], 2, "custom");
            }
        }
    }
    { /* the largest allowed gait, one tick per segment */
        static const int off[4] = {MPC_GAIT_MAX_SEGMENTS - 1, 0, 500, 1};
        static const int dur[4] = {1, MPC_GAIT_MAX_SEGMENTS - 1, MPC_GAIT_MAX_SEGMENTS, 0};
        mpc_gait g;
        assert_int_equal(mpc_gait_custom(&g, MPC_GAIT_MAX_SEGMENTS, off, dur, 1), 0);
        run_gait_vs_mit(&g, off, dur, MPC_GAIT_MAX_SEGMENTS, 1, 16, 2, "custom 1000");
    }
    assert_string_equal(mpc_gait_name(MPC_GAIT_CUSTOM), "custom");
    assert_string_equal(mpc_gait_name(-1), "unknown");
    assert_string_equal(mpc_gait_name(MPC_GAIT_COUNT), "unknown");
}

static void test_gait_rejects_bad(void **state)
{
    static const int ok_off[4] = {0, 5, 5, 0}, ok_dur[4] = {5, 5, 5, 5};
    static const int bad_ids[] = {-1, MPC_GAIT_COUNT, MPC_GAIT_CUSTOM, 42, INT_MIN, INT_MAX};
    mpc_gait g, before;
    size_t k;
    int leg;
    (void)state;
    assert_int_equal(mpc_gait_init(&g, MPC_GAIT_WALKING, MIT_ITERATIONS), 0);
    mpc_gait_advance(&g);
    mpc_gait_advance(&g);
    before = g;
    for (k = 0; k < sizeof bad_ids / sizeof bad_ids[0]; ++k) {
        assert_int_equal(mpc_gait_init(&g, bad_ids[k], MIT_ITERATIONS), -1);
        assert_memory_equal(&g, &before, sizeof g);
    }
    assert_int_equal(mpc_gait_init(&g, MPC_GAIT_TROTTING, 0), -1);
    assert_int_equal(mpc_gait_init(&g, MPC_GAIT_TROTTING, -13), -1);
    assert_int_equal(mpc_gait_init(NULL, MPC_GAIT_TROTTING, MIT_ITERATIONS), -1);
    assert_memory_equal(&g, &before, sizeof g);
    /* custom: segments, offsets, durations, ticks per segment, NULL */
    assert_int_equal(mpc_gait_custom(&g, 0, ok_off, ok_dur, 1), -1);
    assert_int_equal(mpc_gait_custom(&g, -10, ok_off, ok_dur, 1), -1);
    assert_int_equal(mpc_gait_custom(&g, MPC_GAIT_MAX_SEGMENTS + 1, ok_off, ok_dur, 1), -1);
    assert_int_equal(mpc_gait_custom(&g, 10, ok_off, ok_dur, 0), -1);
    assert_int_equal(mpc_gait_custom(&g, 10, NULL, ok_dur, 1), -1);
    assert_int_equal(mpc_gait_custom(&g, 10, ok_off, NULL, 1), -1);
    assert_int_equal(mpc_gait_custom(NULL, 10, ok_off, ok_dur, 1), -1);
    for (leg = 0; leg < 4; ++leg) {
        int off[4], dur[4];
        memcpy(off, ok_off, sizeof off);
        memcpy(dur, ok_dur, sizeof dur);
        off[leg] = -1;
        assert_int_equal(mpc_gait_custom(&g, 10, off, dur, 1), -1);
        off[leg] = 10; /* offsets < segments */
        assert_int_equal(mpc_gait_custom(&g, 10, off, dur, 1), -1);
        memcpy(off, ok_off, sizeof off);
        dur[leg] = -1;
        assert_int_equal(mpc_gait_custom(&g, 10, off, dur, 1), -1);
        dur[leg] = 11; /* durations <= segments */
        assert_int_equal(mpc_gait_custom(&g, 10, off, dur, 1), -1);
    }
    assert_memory_equal(&g, &before, sizeof g);
    /* the edges that are allowed */
    {
        const int off[4] = {9, 0, 0, 0}, dur[4] = {0, 10, 0, 10};
        assert_int_equal(mpc_gait_custom(&g, 10, off, dur, 1), 0);
    }
}

/* The runtime's own scheduler (mpc_set_gait, mpc_advance, mpc_get_gait_state, and the
 * contact table of mpc_solve) against MIT at every tick, for the problem's horizon. */
static void run_runtime_vs_mit(const int offsets[4], const int durations[4], int segments, const char *what)
{
    static mit_gait mit;
    static double u[MPC_NU];
    static int table[4 * MPC_N];
    mpc_gait_state s;
    int tick, i;
    mit_OffsetDurationGait(&mit, segments, offsets, durations);
    for (tick = 0; tick < 2 * MIT_ITERATIONS * segments; ++tick) {
        const int st = mpc_solve(&g_a);
        CHECK(st == MPC_SOLVED, "%s: tick %d: status %d", what, tick, st);
        assert_int_equal(mpc_get_gait_state(&g_a, &s), MPC_OK);
        assert_int_equal(mpc_get_reference(&g_a, NULL, table), MPC_OK);
        assert_int_equal(mpc_get_solution(&g_a, u), MPC_OK);
        compare_tick(&s, table, &mit, MIT_ITERATIONS, tick, MPC_N, MIT_DT, what);
        for (i = 0; i < 4 * MPC_N; ++i) {
            CHECK(isfinite(u[3 * i]) && isfinite(u[3 * i + 1]) && isfinite(u[3 * i + 2]), "%s: non-finite force",
                  what);
            if (!table[i]) {
                CHECK(u[3 * i] == 0.0 && u[3 * i + 1] == 0.0 && u[3 * i + 2] == 0.0,
                      "%s: tick %d: swing foot (step %d, leg %d) has a force", what, tick, i / 4, i % 4);
            }
        }
        assert_int_equal(mpc_advance(&g_a), MPC_OK);
    }
}

static void test_runtime_gait_matches_mit(void **state)
{
    int k;
    (void)state;
    setup_standing(&g_a);
    for (k = 0; k < 8; ++k) {
        const named_gait *ng = &k_mit_gaits[k];
        assert_int_equal(mpc_set_gait(&g_a, ng->id), MPC_OK);
        run_runtime_vs_mit(ng->offsets, ng->durations, 10, ng->name);
    }
    {
        const custom_gait *cg = &k_custom[2];
        assert_int_equal(mpc_set_custom_gait(&g_a, cg->segments, cg->offsets, cg->durations), MPC_OK);
        run_runtime_vs_mit(cg->offsets, cg->durations, cg->segments, "custom");
    }
    /* a restart with another tick count */
    assert_int_equal(mpc_set_iterations_per_step(&g_a, 5), MPC_OK);
    {
        static mit_gait mit;
        static int table[4 * MPC_N];
        mpc_gait_state s;
        int tick;
        mit_OffsetDurationGait(&mit, k_custom[2].segments, k_custom[2].offsets, k_custom[2].durations);
        for (tick = 0; tick < 2 * 5 * k_custom[2].segments; ++tick) {
            assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
            assert_int_equal(mpc_get_gait_state(&g_a, &s), MPC_OK);
            assert_int_equal(mpc_get_reference(&g_a, NULL, table), MPC_OK);
            compare_tick(&s, table, &mit, 5, tick, MPC_N, MIT_DT, "custom, 5 ticks per step");
            assert_int_equal(mpc_advance(&g_a), MPC_OK);
        }
    }
}

/* ---- not ready, NULL ---- */

static void test_solve_not_ready(void **state)
{
    double f[12];
    mpc_info info;
    int i;
    const double pos[3] = {0.0, 0.0, HEIGHT};
    (void)state;
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_ERR_NOT_READY);
    assert_int_equal(mpc_get_info(&g_a, &info), MPC_OK);
    assert_int_equal(info.status, -1);
    assert_int_equal(mpc_get_forces(&g_a, f), MPC_OK);
    for (i = 0; i < 12; ++i) assert_true(f[i] == 0.0);
    /* a rejected state does not count as set */
    {
        const double bad_pos[3] = {0.0, NAN, HEIGHT};
        assert_int_equal(mpc_set_state(&g_a, bad_pos, k_zero3, k_quat_identity, k_zero3), MPC_ERR_NONFINITE);
        assert_int_equal(mpc_set_feet(&g_a, k_feet_stand), MPC_OK);
        assert_int_equal(mpc_solve(&g_a), MPC_ERR_NOT_READY);
    }
    /* state only */
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    assert_int_equal(mpc_set_state(&g_a, pos, k_zero3, k_quat_identity, k_zero3), MPC_OK);
    REJECTS(MPC_ERR_NOT_READY, mpc_solve(&g_a));
    /* a rejected feet vector does not count as set */
    {
        double bad[12];
        memcpy(bad, k_feet_stand, sizeof bad);
        bad[7] = INFINITY;
        REJECTS(MPC_ERR_NONFINITE, mpc_set_feet(&g_a, bad));
        REJECTS(MPC_ERR_NOT_READY, mpc_solve(&g_a));
    }
    /* feet only */
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    assert_int_equal(mpc_set_feet(&g_a, k_feet_stand), MPC_OK);
    REJECTS(MPC_ERR_NOT_READY, mpc_solve(&g_a));
    /* both: ready */
    assert_int_equal(mpc_set_state(&g_a, pos, k_zero3, k_quat_identity, k_zero3), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_info(&g_a, &info), MPC_OK);
    assert_int_equal(info.status, MPC_SOLVED);
    /* mpc_init starts over */
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_ERR_NOT_READY);
}

static void test_null_arguments(void **state)
{
    static double buf[12 * MPC_N * 4];
    static int ibuf[4 * MPC_N];
    static const int off[4] = {0, 5, 5, 0}, dur[4] = {5, 5, 5, 5};
    const double I[9] = {0.07, 0, 0, 0, 0.26, 0, 0, 0, 0.242};
    mpc_gait_state gs;
    mpc_info info;
    (void)state;
    assert_int_equal(mpc_init(NULL), MPC_ERR_NULL);
    assert_int_equal(mpc_set_clock(NULL, NULL), MPC_ERR_NULL);
    assert_int_equal(mpc_set_robot(NULL, 9.0, I), MPC_ERR_NULL);
    assert_int_equal(mpc_set_friction(NULL, 0.4), MPC_ERR_NULL);
    assert_int_equal(mpc_set_force_limit(NULL, 120.0), MPC_ERR_NULL);
    assert_int_equal(mpc_set_weights(NULL, buf, 4e-5), MPC_ERR_NULL);
    assert_int_equal(mpc_set_dt(NULL, 0.026), MPC_ERR_NULL);
    assert_int_equal(mpc_set_gravity(NULL, 9.81), MPC_ERR_NULL);
    assert_int_equal(mpc_set_state(NULL, k_zero3, k_zero3, k_quat_identity, k_zero3), MPC_ERR_NULL);
    assert_int_equal(mpc_set_feet(NULL, k_feet_stand), MPC_ERR_NULL);
    assert_int_equal(mpc_set_feet_horizon(NULL, buf), MPC_ERR_NULL);
    assert_int_equal(mpc_set_reference(NULL, buf), MPC_ERR_NULL);
    assert_int_equal(mpc_set_command(NULL, 0.0, 0.0, 0.0, HEIGHT), MPC_ERR_NULL);
    assert_int_equal(mpc_set_contacts(NULL, ibuf), MPC_ERR_NULL);
    assert_int_equal(mpc_set_gait(NULL, MPC_GAIT_TROTTING), MPC_ERR_NULL);
    assert_int_equal(mpc_set_custom_gait(NULL, 10, off, dur), MPC_ERR_NULL);
    assert_int_equal(mpc_set_iterations_per_step(NULL, 13), MPC_ERR_NULL);
    assert_int_equal(mpc_advance(NULL), MPC_ERR_NULL);
    assert_int_equal(mpc_get_gait_state(NULL, &gs), MPC_ERR_NULL);
    assert_int_equal(mpc_set_solver(NULL, 0, 1), MPC_ERR_NULL);
    assert_int_equal(mpc_solve(NULL), MPC_ERR_NULL);
    assert_int_equal(mpc_get_forces(NULL, buf), MPC_ERR_NULL);
    assert_int_equal(mpc_get_solution(NULL, buf), MPC_ERR_NULL);
    assert_int_equal(mpc_get_reference(NULL, buf, ibuf), MPC_ERR_NULL);
    assert_int_equal(mpc_get_info(NULL, &info), MPC_ERR_NULL);
    /* NULL outputs of the getters */
    setup_trot(&g_a);
    assert_int_equal(mpc_get_forces(&g_a, NULL), MPC_ERR_NULL);
    assert_int_equal(mpc_get_solution(&g_a, NULL), MPC_ERR_NULL);
    assert_int_equal(mpc_get_info(&g_a, NULL), MPC_ERR_NULL);
    assert_int_equal(mpc_get_gait_state(&g_a, NULL), MPC_ERR_NULL);
    assert_int_equal(mpc_get_reference(&g_a, NULL, NULL), MPC_OK); /* both optional */
    assert_int_equal(mpc_horizon(), MPC_N);
    assert_true(mpc_runtime_size() == (unsigned long)sizeof(mpc_runtime));
}

/* ---- setters: each kind of bad input, the documented code, nothing changed ---- */

static const double k_bad_values[3] = {NAN, INFINITY, -INFINITY};

static void test_reject_robot(void **state)
{
    const double I[9] = {0.07, 0.001, -0.002, 0.001, 0.26, 0.003, -0.002, 0.003, 0.242};
    double bad[9];
    int i, k;
    (void)state;
    setup_trot(&g_a);
    CHANGES(mpc_set_robot(&g_c, 12.0, I));
    REJECTS(MPC_ERR_NULL, mpc_set_robot(&g_a, 9.0, NULL));
    for (k = 0; k < 3; ++k) REJECTS(MPC_ERR_NONFINITE, mpc_set_robot(&g_a, k_bad_values[k], I));
    REJECTS(MPC_ERR_RANGE, mpc_set_robot(&g_a, 0.0, I));
    REJECTS(MPC_ERR_RANGE, mpc_set_robot(&g_a, -9.0, I));
    REJECTS(MPC_ERR_RANGE, mpc_set_robot(&g_a, -0.0, I));
    for (i = 0; i < 9; ++i) {
        for (k = 0; k < 3; ++k) {
            memcpy(bad, I, sizeof bad);
            bad[i] = k_bad_values[k];
            REJECTS(MPC_ERR_NONFINITE, mpc_set_robot(&g_a, 9.0, bad));
        }
    }
    /* not symmetric: each off-diagonal pair */
    {
        static const int pairs[3][2] = {{1, 3}, {2, 6}, {5, 7}};
        for (k = 0; k < 3; ++k) {
            memcpy(bad, I, sizeof bad);
            bad[pairs[k][0]] += 0.01;
            REJECTS(MPC_ERR_RANGE, mpc_set_robot(&g_a, 9.0, bad));
            memcpy(bad, I, sizeof bad);
            bad[pairs[k][1]] -= 1e-6;
            REJECTS(MPC_ERR_RANGE, mpc_set_robot(&g_a, 9.0, bad));
        }
    }
    /* symmetric but not positive definite */
    {
        static const double not_pd[][9] = {
            {0.07, 0, 0, 0, -0.26, 0, 0, 0, 0.242},      /* negative diagonal */
            {0.0, 0, 0, 0, 0.26, 0, 0, 0, 0.242},        /* singular */
            {0.07, 0, 0, 0, 0.26, 0, 0, 0, 0.0},         /* singular, last pivot */
            {-0.07, 0, 0, 0, -0.26, 0, 0, 0, -0.242},    /* negative definite */
            {1.0, 2.0, 0, 2.0, 1.0, 0, 0, 0, 1.0},       /* indefinite, positive diagonal */
            {1.0, 0.9, 0.9, 0.9, 1.0, -0.9, 0.9, -0.9, 1.0}, /* leading 2x2 PD, det < 0 */
            {0, 0, 0, 0, 0, 0, 0, 0, 0},
        };
        for (k = 0; k < (int)(sizeof not_pd / sizeof not_pd[0]); ++k) {
            REJECTS(MPC_ERR_RANGE, mpc_set_robot(&g_a, 9.0, not_pd[k]));
        }
    }
    /* valid values are taken */
    assert_int_equal(mpc_set_robot(&g_a, 12.0, I), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
}

typedef int (*scalar_setter)(mpc_runtime *, double);

static void check_positive_scalar(scalar_setter set, double valid_other, const char *name)
{
    int k;
    setup_trot(&g_a);
    memcpy(&g_c, &g_a, sizeof g_a);
    memcpy(&g_b, &g_a, sizeof g_a);
    {
        static outcome oc, ob;
        assert_int_equal(set(&g_c, valid_other), MPC_OK);
        solve_outcome(&g_c, &oc);
        solve_outcome(&g_b, &ob);
        CHECK(!same_outcome(&oc, &ob), "valid %s = %g did not change the solve", name, valid_other);
    }
    for (k = 0; k < 3; ++k) REJECTS(MPC_ERR_NONFINITE, set(&g_a, k_bad_values[k]));
    REJECTS(MPC_ERR_RANGE, set(&g_a, 0.0));
    REJECTS(MPC_ERR_RANGE, set(&g_a, -0.0));
    REJECTS(MPC_ERR_RANGE, set(&g_a, -1e-300));
    REJECTS(MPC_ERR_RANGE, set(&g_a, -1.0));
    assert_int_equal(set(NULL, valid_other), MPC_ERR_NULL);
    assert_int_equal(set(&g_a, valid_other), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
}

static void test_reject_friction(void **state)
{
    (void)state;
    check_positive_scalar(mpc_set_friction, 0.02, "mu");
}

static void test_reject_force_limit(void **state)
{
    (void)state;
    check_positive_scalar(mpc_set_force_limit, 20.0, "f_max");
}

static void test_reject_dt(void **state)
{
    (void)state;
    check_positive_scalar(mpc_set_dt, 0.05, "dt");
}

static void test_reject_gravity(void **state)
{
    (void)state;
    check_positive_scalar(mpc_set_gravity, 5.0, "gravity");
}

static void test_reject_weights(void **state)
{
    static const double w[12] = {0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1};
    double bad[12];
    int i, k;
    (void)state;
    setup_trot(&g_a);
    {
        double other[12];
        for (i = 0; i < 12; ++i) other[i] = 3.0 * w[i] + 0.1;
        CHANGES(mpc_set_weights(&g_c, other, 4e-5));
        CHANGES(mpc_set_weights(&g_c, w, 1e-3));
    }
    REJECTS(MPC_ERR_NULL, mpc_set_weights(&g_a, NULL, 4e-5));
    for (i = 0; i < 12; ++i) {
        for (k = 0; k < 3; ++k) {
            memcpy(bad, w, sizeof bad);
            bad[i] = k_bad_values[k];
            REJECTS(MPC_ERR_NONFINITE, mpc_set_weights(&g_a, bad, 4e-5));
        }
        memcpy(bad, w, sizeof bad);
        bad[i] = -1e-3;
        REJECTS(MPC_ERR_RANGE, mpc_set_weights(&g_a, bad, 4e-5));
    }
    for (k = 0; k < 3; ++k) REJECTS(MPC_ERR_NONFINITE, mpc_set_weights(&g_a, w, k_bad_values[k]));
    REJECTS(MPC_ERR_RANGE, mpc_set_weights(&g_a, w, 0.0));
    REJECTS(MPC_ERR_RANGE, mpc_set_weights(&g_a, w, -4e-5));
    /* zero weights are allowed (>= 0) */
    {
        double zero_w[12];
        memcpy(zero_w, w, sizeof zero_w);
        zero_w[0] = 0.0;
        zero_w[11] = 0.0;
        assert_int_equal(mpc_set_weights(&g_a, zero_w, 4e-5), MPC_OK);
        assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    }
}

static void test_reject_state(void **state)
{
    const double pos[3] = {0.05, 0.02, 0.26}, vel[3] = {0.3, 0.1, -0.05}, omega[3] = {0.2, 0.1, -0.3};
    double q[4], bad[4];
    int i, k, which;
    (void)state;
    setup_trot(&g_a);
    quat_from_rpy(-0.05, 0.06, -0.2, q);
    CHANGES(mpc_set_state(&g_c, pos, vel, q, omega));
    REJECTS(MPC_ERR_NULL, mpc_set_state(&g_a, NULL, vel, q, omega));
    REJECTS(MPC_ERR_NULL, mpc_set_state(&g_a, pos, NULL, q, omega));
    REJECTS(MPC_ERR_NULL, mpc_set_state(&g_a, pos, vel, NULL, omega));
    REJECTS(MPC_ERR_NULL, mpc_set_state(&g_a, pos, vel, q, NULL));
    for (which = 0; which < 4; ++which) {
        const int n = which == 2 ? 4 : 3;
        for (i = 0; i < n; ++i) {
            for (k = 0; k < 3; ++k) {
                double p2[3], v2[3], w2[3], q2[4];
                memcpy(p2, pos, sizeof p2);
                memcpy(v2, vel, sizeof v2);
                memcpy(w2, omega, sizeof w2);
                memcpy(q2, q, sizeof q2);
                (which == 0 ? p2 : which == 1 ? v2 : which == 2 ? q2 : w2)[i] = k_bad_values[k];
                REJECTS(MPC_ERR_NONFINITE, mpc_set_state(&g_a, p2, v2, q2, w2));
            }
        }
    }
    /* quaternion norm far from 1 (tolerance 1e-2) */
    {
        static const double scales[] = {1.02, 0.98, 1.011, 0.989, 2.0, 0.5, 0.0, -1.5};
        for (k = 0; k < (int)(sizeof scales / sizeof scales[0]); ++k) {
            for (i = 0; i < 4; ++i) bad[i] = q[i] * scales[k];
            REJECTS(MPC_ERR_RANGE, mpc_set_state(&g_a, pos, vel, bad, omega));
        }
    }
    /* within the tolerance, and -q (the same rotation), are accepted */
    for (i = 0; i < 4; ++i) bad[i] = q[i] * 1.005;
    assert_int_equal(mpc_set_state(&g_a, pos, vel, bad, omega), MPC_OK);
    for (i = 0; i < 4; ++i) bad[i] = -q[i];
    assert_int_equal(mpc_set_state(&g_a, pos, vel, bad, omega), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
}

static void test_reject_feet(void **state)
{
    double feet[12], bad[12];
    static double horizon_feet[12 * MPC_N];
    int i, k, s;
    (void)state;
    setup_trot(&g_a);
    for (i = 0; i < 12; ++i) feet[i] = k_feet_stand[i] + 0.02 * (i % 3 == 0 ? 1.0 : -1.0);
    CHANGES(mpc_set_feet(&g_c, feet));
    REJECTS(MPC_ERR_NULL, mpc_set_feet(&g_a, NULL));
    for (i = 0; i < 12; ++i) {
        for (k = 0; k < 3; ++k) {
            memcpy(bad, feet, sizeof bad);
            bad[i] = k_bad_values[k];
            REJECTS(MPC_ERR_NONFINITE, mpc_set_feet(&g_a, bad));
        }
    }
    for (s = 0; s < MPC_N; ++s) {
        for (i = 0; i < 12; ++i) horizon_feet[12 * s + i] = feet[i] + 0.01 * s * (i % 3 == 0);
    }
    REJECTS(MPC_ERR_NULL, mpc_set_feet_horizon(&g_a, NULL));
#if TEST_PER_STEP_FEET
    CHANGES(mpc_set_feet_horizon(&g_c, horizon_feet));
    for (k = 0; k < 3; ++k) {
        horizon_feet[12 * (MPC_N - 1) + 5] = k_bad_values[k];
        REJECTS(MPC_ERR_NONFINITE, mpc_set_feet_horizon(&g_a, horizon_feet));
    }
    /* mpc_set_feet copies one set to every step: the same as passing it N times */
    {
        static outcome o1, o2;
        for (s = 0; s < MPC_N; ++s) memcpy(horizon_feet + 12 * s, feet, sizeof feet);
        memcpy(&g_b, &g_a, sizeof g_a);
        assert_int_equal(mpc_set_feet(&g_a, feet), MPC_OK);
        assert_int_equal(mpc_set_feet_horizon(&g_b, horizon_feet), MPC_OK);
        solve_outcome(&g_a, &o1);
        solve_outcome(&g_b, &o2);
        assert_true(same_outcome(&o1, &o2));
    }
#else
    /* per-step feet on a fixed-feet problem */
    REJECTS(MPC_ERR_SIZE, mpc_set_feet_horizon(&g_a, horizon_feet));
    horizon_feet[3] = NAN;
    REJECTS(MPC_ERR_SIZE, mpc_set_feet_horizon(&g_a, horizon_feet));
    /* not even before the first mpc_set_feet */
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    set_state_yaw(&g_a, k_zero3, 0.0);
    REJECTS(MPC_ERR_SIZE, mpc_set_feet_horizon(&g_a, horizon_feet));
    REJECTS(MPC_ERR_NOT_READY, mpc_solve(&g_a));
#endif
}

static void test_reject_reference(void **state)
{
    static double ref[12 * MPC_N], bad[12 * MPC_N];
    int i, k;
    (void)state;
    setup_trot(&g_a);
    for (i = 0; i < MPC_N; ++i) {
        ref[12 * i + 3] = 0.01 * i;
        ref[12 * i + 5] = 0.3;
        ref[12 * i + 9] = 0.4;
    }
    CHANGES(mpc_set_reference(&g_c, ref));
    REJECTS(MPC_ERR_NULL, mpc_set_reference(&g_a, NULL));
    for (i = 0; i < 12 * MPC_N; i += 7) {
        for (k = 0; k < 3; ++k) {
            memcpy(bad, ref, sizeof bad);
            bad[i] = k_bad_values[k];
            REJECTS(MPC_ERR_NONFINITE, mpc_set_reference(&g_a, bad));
        }
    }
    /* the last entry too */
    memcpy(bad, ref, sizeof bad);
    bad[12 * MPC_N - 1] = NAN;
    REJECTS(MPC_ERR_NONFINITE, mpc_set_reference(&g_a, bad));
    /* a rejected reference does not switch the source: the generator still runs */
    assert_int_equal(g_a.reference_source, MPC_FROM_GENERATOR);
}

static void test_reject_command(void **state)
{
    int k;
    (void)state;
    setup_trot(&g_a);
    CHANGES(mpc_set_command(&g_c, -0.5, 0.3, -0.2, 0.25));
    for (k = 0; k < 3; ++k) {
        const double b = k_bad_values[k];
        REJECTS(MPC_ERR_NONFINITE, mpc_set_command(&g_a, b, 0.0, 0.0, HEIGHT));
        REJECTS(MPC_ERR_NONFINITE, mpc_set_command(&g_a, 0.0, b, 0.0, HEIGHT));
        REJECTS(MPC_ERR_NONFINITE, mpc_set_command(&g_a, 0.0, 0.0, b, HEIGHT));
        REJECTS(MPC_ERR_NONFINITE, mpc_set_command(&g_a, 0.0, 0.0, 0.0, b));
    }
    REJECTS(MPC_ERR_RANGE, mpc_set_command(&g_a, 0.5, 0.0, 0.0, 0.0));
    REJECTS(MPC_ERR_RANGE, mpc_set_command(&g_a, 0.5, 0.0, 0.0, -0.29));
    /* a rejected command does not take the reference back from the user */
    {
        static double ref[12 * MPC_N];
        int i;
        for (i = 0; i < MPC_N; ++i) ref[12 * i + 5] = 0.3;
        assert_int_equal(mpc_set_reference(&g_a, ref), MPC_OK);
        REJECTS(MPC_ERR_RANGE, mpc_set_command(&g_a, 0.5, 0.0, 0.0, 0.0));
        REJECTS(MPC_ERR_NONFINITE, mpc_set_command(&g_a, NAN, 0.0, 0.0, HEIGHT));
        assert_int_equal(g_a.reference_source, MPC_FROM_USER);
    }
}

static void test_reject_contacts(void **state)
{
    static int table[4 * MPC_N], bad[4 * MPC_N];
    static const int bad_values[] = {2, -1, INT_MAX, INT_MIN};
    int i, k;
    (void)state;
    setup_trot(&g_a);
    for (i = 0; i < 4 * MPC_N; ++i) table[i] = 1;
    CHANGES(mpc_set_contacts(&g_c, table));
    REJECTS(MPC_ERR_NULL, mpc_set_contacts(&g_a, NULL));
    for (i = 0; i < 4 * MPC_N; i += 3) {
        for (k = 0; k < 4; ++k) {
            memcpy(bad, table, sizeof bad);
            bad[i] = bad_values[k];
            REJECTS(MPC_ERR_RANGE, mpc_set_contacts(&g_a, bad));
        }
    }
    memcpy(bad, table, sizeof bad);
    bad[4 * MPC_N - 1] = 3;
    REJECTS(MPC_ERR_RANGE, mpc_set_contacts(&g_a, bad));
    assert_int_equal(g_a.contact_source, MPC_FROM_GENERATOR);
}

static void test_reject_gait(void **state)
{
    static const int bad_ids[] = {-1, MPC_GAIT_COUNT, MPC_GAIT_CUSTOM, 99, INT_MIN, INT_MAX};
    static const int ok_off[4] = {0, 2, 4, 6}, ok_dur[4] = {6, 6, 6, 6};
    size_t k;
    int leg;
    (void)state;
    setup_trot(&g_a);
    CHANGES(mpc_set_gait(&g_c, MPC_GAIT_BOUNDING));
    CHANGES(mpc_set_custom_gait(&g_c, 8, ok_off, ok_dur));
    for (k = 0; k < sizeof bad_ids / sizeof bad_ids[0]; ++k) REJECTS(MPC_ERR_RANGE, mpc_set_gait(&g_a, bad_ids[k]));
    /* custom */
    REJECTS(MPC_ERR_NULL, mpc_set_custom_gait(&g_a, 8, NULL, ok_dur));
    REJECTS(MPC_ERR_NULL, mpc_set_custom_gait(&g_a, 8, ok_off, NULL));
    REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, 0, ok_off, ok_dur));
    REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, -8, ok_off, ok_dur));
    REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, MPC_GAIT_MAX_SEGMENTS + 1, ok_off, ok_dur));
    REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, 6, ok_off, ok_dur)); /* offset 6 >= 6 segments */
    REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, 5, ok_off, ok_dur)); /* durations 6 > 5 */
    for (leg = 0; leg < 4; ++leg) {
        int off[4], dur[4];
        memcpy(off, ok_off, sizeof off);
        memcpy(dur, ok_dur, sizeof dur);
        off[leg] = -1;
        REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, 8, off, dur));
        off[leg] = 8;
        REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, 8, off, dur));
        memcpy(off, ok_off, sizeof off);
        dur[leg] = -1;
        REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, 8, off, dur));
        dur[leg] = 9;
        REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, 8, off, dur));
    }
    /* ticks per step */
    CHANGES(mpc_set_iterations_per_step(&g_c, 5));
    REJECTS(MPC_ERR_RANGE, mpc_set_iterations_per_step(&g_a, 0));
    REJECTS(MPC_ERR_RANGE, mpc_set_iterations_per_step(&g_a, -13));
    REJECTS(MPC_ERR_RANGE, mpc_set_iterations_per_step(&g_a, INT_MIN));
    /* the scheduler went on: a rejected gait does not restart it */
    assert_true(g_a.gait.iteration == 20);
    assert_int_equal(g_a.gait.id, MPC_GAIT_TROTTING);
    /* user contacts stay the source after a rejected gait */
    {
        static int table[4 * MPC_N];
        int i;
        for (i = 0; i < 4 * MPC_N; ++i) table[i] = (i / 4) % 2;
        assert_int_equal(mpc_set_contacts(&g_a, table), MPC_OK);
        REJECTS(MPC_ERR_RANGE, mpc_set_gait(&g_a, -1));
        REJECTS(MPC_ERR_RANGE, mpc_set_custom_gait(&g_a, 0, ok_off, ok_dur));
        assert_int_equal(g_a.contact_source, MPC_FROM_USER);
    }
}

static void test_reject_solver(void **state)
{
    (void)state;
    setup_trot(&g_a);
    REJECTS(MPC_ERR_RANGE, mpc_set_solver(&g_a, -1, 1));
    REJECTS(MPC_ERR_RANGE, mpc_set_solver(&g_a, INT_MIN, 0));
    assert_int_equal(mpc_set_solver(&g_a, 0, 0), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_set_solver(&g_a, 0, 1), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
}

/* ---- solves ---- */

static void check_forces(const mpc_runtime *m, const char *what)
{
    static double u[MPC_NU];
    static int table[4 * MPC_N];
    const double mu = m->p[MPC_M_(P_MU)], f_max = m->p[MPC_M_(P_F_MAX)];
    int i;
    assert_int_equal(mpc_get_solution(m, u), MPC_OK);
    assert_int_equal(mpc_get_reference(m, NULL, table), MPC_OK);
    for (i = 0; i < 4 * MPC_N; ++i) {
        const double fx = u[3 * i], fy = u[3 * i + 1], fz = u[3 * i + 2];
        CHECK(isfinite(fx) && isfinite(fy) && isfinite(fz), "%s: non-finite force at step %d leg %d", what, i / 4,
              i % 4);
        if (!table[i]) {
            CHECK(fx == 0.0 && fy == 0.0 && fz == 0.0, "%s: swing foot step %d leg %d: (%g, %g, %g)", what, i / 4,
                  i % 4, fx, fy, fz);
        } else {
            CHECK(fz >= -FORCE_TOL && fz <= f_max + FORCE_TOL, "%s: fz %g out of [0, %g]", what, fz, f_max);
            CHECK(fabs(fx) <= mu * fz + FORCE_TOL && fabs(fy) <= mu * fz + FORCE_TOL,
                  "%s: step %d leg %d (%g, %g, %g) outside the friction pyramid", what, i / 4, i % 4, fx, fy, fz);
        }
    }
}

static void test_solve_standing(void **state)
{
    static double u[MPC_NU];
    double f[12], sum_prev = 1e300;
    const double mg = MASS * GRAVITY;
    mpc_info info;
    int i, k;
    (void)state;
    setup_standing(&g_a);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_info(&g_a, &info), MPC_OK);
    assert_int_equal(info.status, MPC_SOLVED);
    assert_int_equal(info.n_stance, 4 * MPC_N);
    check_forces(&g_a, "standing");
    assert_int_equal(mpc_get_forces(&g_a, f), MPC_OK);
    assert_int_equal(mpc_get_solution(&g_a, u), MPC_OK);
    assert_memory_equal(f, u, sizeof f);
    /* alpha = 4e-5 is not small: fz sums to a bit more than m g, falling along the horizon */
    for (k = 0; k < MPC_N; ++k) {
        double sum = 0.0, fx = 0.0, fy = 0.0;
        for (i = 0; i < 4; ++i) {
            sum += u[12 * k + 3 * i + 2];
            fx += fabs(u[12 * k + 3 * i]);
            fy += fabs(u[12 * k + 3 * i + 1]);
            /* symmetric feet: the four feet carry the same load, no tangential force */
            CHECK_CLOSE(u[12 * k + 3 * i + 2], u[12 * k + 2], 4.0 * FORCE_TOL);
        }
        CHECK(fx <= 4.0 * FORCE_TOL && fy <= 4.0 * FORCE_TOL, "step %d: tangential forces %g %g", k, fx, fy);
        if (k == 0) {
            CHECK(sum > mg && sum < 1.15 * mg, "first-step fz sum %.6f N, m g = %.6f N", sum, mg);
        }
        CHECK(sum <= sum_prev + FORCE_TOL, "step %d: fz sum %.6f rose from %.6f", k, sum, sum_prev);
        sum_prev = sum;
    }
    /* with MIT's numbers at N = 10 the first step carries 96.5 N (FORMULATION, g = 9.8) */
    if (MPC_N == 10) {
        double sum = u[2] + u[5] + u[8] + u[11];
        CHECK(sum > 95.0 && sum < 98.5, "first-step fz sum %.4f N, expected about 96.5", sum);
    }
    /* alpha -> 0: every step tends to m g */
    {
        static const double w[12] = {0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1};
        assert_int_equal(mpc_set_weights(&g_a, w, 1e-9), MPC_OK);
        assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
        assert_int_equal(mpc_get_solution(&g_a, u), MPC_OK);
        for (k = 0; k < MPC_N; ++k) {
            double sum = 0.0;
            for (i = 0; i < 4; ++i) sum += u[12 * k + 3 * i + 2];
            CHECK(fabs(sum - mg) < 0.01 * mg, "alpha 1e-9, step %d: fz sum %.6f, m g %.6f", k, sum, mg);
        }
    }
}

static void test_solve_trot(void **state)
{
    static double u[MPC_NU];
    static int table[4 * MPC_N];
    mpc_info info;
    int i, k, stance = 0, swing_seen = 0;
    (void)state;
    setup_trot(&g_a);
    for (k = 0; k < 3 * MIT_ITERATIONS * 10; ++k) {
        if (k % MIT_ITERATIONS == 0) {
            assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
            check_forces(&g_a, "trot");
        }
        assert_int_equal(mpc_advance(&g_a), MPC_OK);
    }
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_info(&g_a, &info), MPC_OK);
    assert_int_equal(mpc_get_solution(&g_a, u), MPC_OK);
    assert_int_equal(mpc_get_reference(&g_a, NULL, table), MPC_OK);
    for (i = 0; i < 4 * MPC_N; ++i) {
        stance += table[i];
        if (!table[i]) {
            ++swing_seen;
            assert_true(u[3 * i] == 0.0 && u[3 * i + 1] == 0.0 && u[3 * i + 2] == 0.0);
        }
    }
    assert_true(swing_seen > 0);
    assert_int_equal(info.n_stance, stance);
    assert_true(info.iterations >= 0);
    assert_true(isfinite(info.objective) && isfinite(info.solve_time_us) && info.solve_time_us >= 0.0);
    /* a trot carries the robot: first-step fz within a factor 2 of m g */
    {
        const double sum = u[2] + u[5] + u[8] + u[11];
        CHECK(sum > 0.5 * MASS * GRAVITY && sum < 2.0 * MASS * GRAVITY, "trot first-step fz sum %g", sum);
    }
    /* every named gait at several phases */
    for (k = 0; k < MPC_GAIT_COUNT; ++k) {
        int t;
        assert_int_equal(mpc_set_gait(&g_a, k), MPC_OK);
        for (t = 0; t < 10; ++t) {
            assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
            check_forces(&g_a, mpc_gait_name(k));
            for (i = 0; i < 17; ++i) assert_int_equal(mpc_advance(&g_a), MPC_OK);
        }
    }
}

static void test_user_contacts_and_reference(void **state)
{
    static int table[4 * MPC_N], got_table[4 * MPC_N];
    static double ref[12 * MPC_N], got_ref[12 * MPC_N], u[MPC_NU];
    int i;
    (void)state;
    setup_trot(&g_a);
    /* all feet in swing: nothing to decide, zero forces, solved */
    for (i = 0; i < 4 * MPC_N; ++i) table[i] = 0;
    assert_int_equal(mpc_set_contacts(&g_a, table), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_solution(&g_a, u), MPC_OK);
    for (i = 0; i < MPC_NU; ++i) assert_true(u[i] == 0.0);
    /* a user table is used as given, also after the gait advances */
    for (i = 0; i < 4 * MPC_N; ++i) table[i] = (i * 7 + i / 4) % 3 != 0;
    assert_int_equal(mpc_set_contacts(&g_a, table), MPC_OK);
    for (i = 0; i < 30; ++i) assert_int_equal(mpc_advance(&g_a), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, NULL, got_table), MPC_OK);
    assert_memory_equal(table, got_table, sizeof table);
    check_forces(&g_a, "user contacts");
    /* a user reference is used literally */
    for (i = 0; i < 12 * MPC_N; ++i) ref[i] = 0.001 * (i % 12) + (i % 12 == 5 ? 0.3 : 0.0);
    assert_int_equal(mpc_set_reference(&g_a, ref), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, got_ref, NULL), MPC_OK);
    assert_memory_equal(ref, got_ref, sizeof ref);
    /* back to the gait and the command */
    assert_int_equal(mpc_set_gait(&g_a, MPC_GAIT_PACING), MPC_OK);
    assert_int_equal(mpc_set_command(&g_a, 0.3, 0.0, 0.0, HEIGHT), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, got_ref, got_table), MPC_OK);
    {
        mit_gait mit;
        const int *mt;
        mit_OffsetDurationGait(&mit, 10, k_mit_gaits[MPC_GAIT_PACING].offsets, k_mit_gaits[MPC_GAIT_PACING].durations);
        mit_setIterations(&mit, MIT_ITERATIONS, 0);
        mt = mit_getMpcTable(&mit, MPC_N);
        assert_memory_equal(mt, got_table, sizeof got_table);
    }
    CHECK_CLOSE(got_ref[9], 0.3 * cos(0.3), 1e-12); /* vx_world from the command at yaw 0.3 */
}

/* ---- reference generator (FORMULATION.md, "Reference trajectory") ---- */

/* Rows of a walking reference: row 0 as given, each later row advances x, y, yaw. */
static void check_walking_rows(const double *ref, double yaw0, double x0, double y0, double vxw, double vyw,
                               double yaw_rate, double height, double dt)
{
    int i;
    for (i = 0; i < MPC_N; ++i) {
        const double *r = ref + 12 * i;
        CHECK_CLOSE(r[0], 0.0, 0.0);
        CHECK_CLOSE(r[1], 0.0, 0.0);
        CHECK_CLOSE(r[2], yaw0 + i * dt * yaw_rate, 1e-12);
        CHECK_CLOSE(r[3], x0 + i * dt * vxw, 1e-12);
        CHECK_CLOSE(r[4], y0 + i * dt * vyw, 1e-12);
        CHECK_CLOSE(r[5], height, 0.0);
        CHECK_CLOSE(r[6], 0.0, 0.0);
        CHECK_CLOSE(r[7], 0.0, 0.0);
        CHECK_CLOSE(r[8], yaw_rate, 0.0);
        CHECK_CLOSE(r[9], vxw, 1e-15);
        CHECK_CLOSE(r[10], vyw, 1e-15);
        CHECK_CLOSE(r[11], 0.0, 0.0);
    }
}

static void test_reference_rows(void **state)
{
    static double ref[12 * MPC_N];
    const double pos[3] = {1.0, 2.0, 0.3}, yaw = 0.7, vx = 0.8, vy = -0.2, rate = 0.5, h = 0.31, dt = 0.03;
    const double vxw = cos(yaw) * vx - sin(yaw) * vy, vyw = sin(yaw) * vx + cos(yaw) * vy;
    (void)state;
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    set_state_yaw(&g_a, pos, yaw);
    assert_int_equal(mpc_set_feet(&g_a, k_feet_stand), MPC_OK);
    assert_int_equal(mpc_set_gait(&g_a, MPC_GAIT_TROTTING), MPC_OK);
    assert_int_equal(mpc_set_dt(&g_a, dt), MPC_OK);
    assert_int_equal(mpc_set_command(&g_a, vx, vy, rate, h), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    /* the desired position starts at the measured one and advances dt v_world per update */
    check_walking_rows(ref, yaw, pos[0] + dt * vxw, pos[1] + dt * vyw, vxw, vyw, rate, h, dt);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    check_walking_rows(ref, yaw, pos[0] + 2 * dt * vxw, pos[1] + 2 * dt * vyw, vxw, vyw, rate, h, dt);
    /* yaw row 0 is the measured yaw, whatever the command integrated before */
    set_state_yaw(&g_a, pos, -2.0);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    {
        const double vxw2 = cos(-2.0) * vx - sin(-2.0) * vy, vyw2 = sin(-2.0) * vx + cos(-2.0) * vy;
        check_walking_rows(ref, -2.0, pos[0] + 2 * dt * vxw + dt * vxw2, pos[1] + 2 * dt * vyw + dt * vyw2, vxw2,
                           vyw2, rate, h, dt);
    }
    /* the direct API, for other horizons */
    {
        static double r2[12 * 25];
        mpc_reference_state rs;
        mpc_command cmd;
        int i;
        cmd.vx = vx;
        cmd.vy = vy;
        cmd.yaw_rate = rate;
        cmd.height = h;
        cmd.roll = 0.02;
        cmd.pitch = -0.01;
        mpc_reference_reset(&rs);
        mpc_reference_update(&rs, &cmd, pos, yaw, 0, dt, 25, r2);
        for (i = 0; i < 25; ++i) {
            CHECK_CLOSE(r2[12 * i + 0], 0.02, 0.0);
            CHECK_CLOSE(r2[12 * i + 1], -0.01, 0.0);
            CHECK_CLOSE(r2[12 * i + 2], yaw + i * dt * rate, 1e-12);
            CHECK_CLOSE(r2[12 * i + 3], pos[0] + (i + 1) * dt * vxw, 1e-12);
            CHECK_CLOSE(r2[12 * i + 4], pos[1] + (i + 1) * dt * vyw, 1e-12);
        }
    }
}

static void test_reference_clamp(void **state)
{
    static double ref[12 * MPC_N];
    double pos[3] = {0.5, -0.3, HEIGHT};
    const double dt = MIT_DT;
    int k;
    (void)state;
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    set_state_yaw(&g_a, pos, 0.0);
    assert_int_equal(mpc_set_feet(&g_a, k_feet_stand), MPC_OK);
    assert_int_equal(mpc_set_gait(&g_a, MPC_GAIT_TROTTING), MPC_OK);
    /* the robot does not move: the desired position runs ahead by dt v per update until 0.1 m */
    assert_int_equal(mpc_set_command(&g_a, 1.0, -0.5, 0.0, HEIGHT), MPC_OK);
    for (k = 1; k <= 10; ++k) {
        const double x = fmin(k * dt * 1.0, 0.1), y = fmax(-k * dt * 0.5, -0.1);
        assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
        assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
        CHECK_CLOSE(ref[3], pos[0] + x, 1e-12);
        CHECK_CLOSE(ref[4], pos[1] + y, 1e-12);
        CHECK(fabs(ref[3] - pos[0]) <= 0.1 + 1e-15 && fabs(ref[4] - pos[1]) <= 0.1 + 1e-15, "clamp exceeded");
    }
    /* the robot jumps ahead (+x, +y): the desired position is pulled to within 0.1 m behind */
    pos[0] += 0.5;
    pos[1] += 0.5;
    set_state_yaw(&g_a, pos, 0.0);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    CHECK_CLOSE(ref[3], pos[0] - 0.1, 1e-12);
    CHECK_CLOSE(ref[4], pos[1] - 0.1, 1e-12);
    /* and behind (-x, -y) with no command: pulled to within 0.1 m ahead */
    assert_int_equal(mpc_set_command(&g_a, 0.0, 0.0, 0.0, HEIGHT), MPC_OK);
    pos[0] -= 1.0;
    pos[1] -= 1.0;
    set_state_yaw(&g_a, pos, 0.0);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    CHECK_CLOSE(ref[3], pos[0] + 0.1, 1e-12);
    CHECK_CLOSE(ref[4], pos[1] + 0.1, 1e-12);
    /* within the clamp nothing is pulled: small moves keep the desired position */
    {
        const double x_des = ref[3], y_des = ref[4];
        pos[0] += 0.05;
        pos[1] += 0.15;
        set_state_yaw(&g_a, pos, 0.0);
        assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
        assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
        CHECK_CLOSE(ref[3], x_des, 1e-12);
        CHECK_CLOSE(ref[4], y_des, 1e-12);
        for (k = 1; k < MPC_N; ++k) {
            CHECK_CLOSE(ref[12 * k + 3], x_des, 1e-12);
            CHECK_CLOSE(ref[12 * k + 4], y_des, 1e-12);
        }
    }
}

static void test_reference_yaw_continuity(void **state)
{
    static double ref[12 * MPC_N];
    const double pos[3] = {0.0, 0.0, HEIGHT}, rate = 2.0, dt = MIT_DT;
    static const double yaws[] = {PI - 0.02, PI - 0.001, -PI + 0.001, -PI + 0.03, -PI + 0.2};
    size_t k;
    int i;
    (void)state;
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    assert_int_equal(mpc_set_feet(&g_a, k_feet_stand), MPC_OK);
    assert_int_equal(mpc_set_gait(&g_a, MPC_GAIT_TROTTING), MPC_OK);
    assert_int_equal(mpc_set_command(&g_a, 0.0, 0.0, rate, HEIGHT), MPC_OK);
    for (k = 0; k < sizeof yaws / sizeof yaws[0]; ++k) {
        double q[4], meas;
        set_state_yaw(&g_a, pos, yaws[k]);
        assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
        assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
        quat_from_rpy(0.0, 0.0, yaws[k], q);
        meas = mpc_quat_yaw(q);
        CHECK_CLOSE(meas, yaws[k], 1e-12);
        /* from the measured yaw, advancing dt yaw_rate, never wrapped to (-pi, pi] */
        for (i = 0; i < MPC_N; ++i) {
            CHECK_CLOSE(ref[12 * i + 2], meas + i * dt * rate, 1e-12);
            CHECK(fabs(ref[12 * i + 2] - meas) < PI, "row %d yaw %g, measured %g", i, ref[12 * i + 2], meas);
        }
        check_forces(&g_a, "yaw across pi");
    }
}

static void test_reference_standing_yaw_unwrap(void **state)
{
    static double ref[12 * MPC_N];
    const double pos[3] = {0.3, -0.2, 0.28};
    double pos2[3];
    int i;
    (void)state;
    assert_int_equal(mpc_init(&g_a), MPC_OK);
    assert_int_equal(mpc_set_feet(&g_a, k_feet_stand), MPC_OK);
    assert_int_equal(mpc_set_command(&g_a, 0.7, 0.2, 1.0, 0.3), MPC_OK); /* ignored while standing */
    set_state_yaw(&g_a, pos, PI - 0.01);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    /* every row is the standing pose */
    for (i = 0; i < MPC_N; ++i) {
        const double *r = ref + 12 * i;
        int j;
        CHECK_CLOSE(r[2], PI - 0.01, 1e-12);
        CHECK_CLOSE(r[3], pos[0], 0.0);
        CHECK_CLOSE(r[4], pos[1], 0.0);
        CHECK_CLOSE(r[5], 0.3, 0.0);
        CHECK_CLOSE(r[0], 0.0, 0.0);
        CHECK_CLOSE(r[1], 0.0, 0.0);
        for (j = 6; j < 12; ++j) CHECK_CLOSE(r[j], 0.0, 0.0);
    }
    /* the robot turns across +pi and drifts: the pose is held, its yaw unwrapped to the measured one */
    pos2[0] = pos[0] + 0.3;
    pos2[1] = pos[1] - 0.2;
    pos2[2] = pos[2];
    set_state_yaw(&g_a, pos2, -PI + 0.01);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    for (i = 0; i < MPC_N; ++i) {
        CHECK_CLOSE(ref[12 * i + 2], -PI - 0.01, 1e-12);
        CHECK_CLOSE(ref[12 * i + 3], pos[0], 0.0);
        CHECK_CLOSE(ref[12 * i + 4], pos[1], 0.0);
    }
    check_forces(&g_a, "standing across pi");
    /* and back */
    set_state_yaw(&g_a, pos2, PI - 0.05);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    CHECK_CLOSE(ref[2], PI - 0.01, 1e-12);
    /* many turns: always within pi of the measured yaw */
    for (i = 0; i < 40; ++i) {
        const double yaw = -3.0 + 0.15 * i;
        const double wrapped = atan2(sin(yaw), cos(yaw));
        set_state_yaw(&g_a, pos2, wrapped);
        assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
        assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
        CHECK(fabs(ref[2] - wrapped) <= PI, "standing yaw %g, measured %g", ref[2], wrapped);
        CHECK_CLOSE(remainder(ref[2] - (PI - 0.01), 2.0 * PI), 0.0, 1e-9);
    }
    /* leaving standing then standing again captures the new pose */
    assert_int_equal(mpc_set_gait(&g_a, MPC_GAIT_TROTTING), MPC_OK);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_set_gait(&g_a, MPC_GAIT_STANDING), MPC_OK);
    set_state_yaw(&g_a, pos2, 0.4);
    assert_int_equal(mpc_solve(&g_a), MPC_SOLVED);
    assert_int_equal(mpc_get_reference(&g_a, ref, NULL), MPC_OK);
    CHECK_CLOSE(ref[2], 0.4, 1e-12);
    CHECK_CLOSE(ref[3], pos2[0], 0.0);
    CHECK_CLOSE(ref[4], pos2[1], 0.0);
}

static void test_quat_yaw(void **state)
{
    static const double yaws[] = {0.0, 0.3, -0.3, 1.5707963267948966, -2.5, 3.0, -3.0, PI - 1e-9};
    size_t k;
    double q[4];
    (void)state;
    for (k = 0; k < sizeof yaws / sizeof yaws[0]; ++k) {
        quat_from_rpy(0.0, 0.0, yaws[k], q);
        CHECK_CLOSE(mpc_quat_yaw(q), yaws[k], 1e-12);
        quat_from_rpy(0.1, -0.2, yaws[k], q); /* Z-Y-X: yaw unaffected by roll and pitch */
        CHECK_CLOSE(mpc_quat_yaw(q), yaws[k], 1e-12);
    }
    /* a half turn is +pi (the range is (-pi, pi]) */
    q[0] = 0.0;
    q[1] = 0.0;
    q[2] = 0.0;
    q[3] = 1.0;
    CHECK_CLOSE(mpc_quat_yaw(q), PI, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gait_named_mit_horizon10),
        cmocka_unit_test(test_gait_named_other_horizons),
        cmocka_unit_test(test_gait_custom),
        cmocka_unit_test(test_gait_rejects_bad),
        cmocka_unit_test(test_runtime_gait_matches_mit),
        cmocka_unit_test(test_solve_not_ready),
        cmocka_unit_test(test_null_arguments),
        cmocka_unit_test(test_reject_robot),
        cmocka_unit_test(test_reject_friction),
        cmocka_unit_test(test_reject_force_limit),
        cmocka_unit_test(test_reject_dt),
        cmocka_unit_test(test_reject_gravity),
        cmocka_unit_test(test_reject_weights),
        cmocka_unit_test(test_reject_state),
        cmocka_unit_test(test_reject_feet),
        cmocka_unit_test(test_reject_reference),
        cmocka_unit_test(test_reject_command),
        cmocka_unit_test(test_reject_contacts),
        cmocka_unit_test(test_reject_gait),
        cmocka_unit_test(test_reject_solver),
        cmocka_unit_test(test_solve_standing),
        cmocka_unit_test(test_solve_trot),
        cmocka_unit_test(test_user_contacts_and_reference),
        cmocka_unit_test(test_reference_rows),
        cmocka_unit_test(test_reference_clamp),
        cmocka_unit_test(test_reference_yaw_continuity),
        cmocka_unit_test(test_reference_standing_yaw_unwrap),
        cmocka_unit_test(test_quat_yaw),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
