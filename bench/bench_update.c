#define _POSIX_C_SOURCE 199309L
/* Times whole MPC updates (QP build + solve) of one generated problem on recorded
 * parameter vectors.
 *
 * Usage: bench_update PARAMS.bin REPEATS MODE [U_OUT.bin [EVICT_BYTES [EVICT_EVERY]]]
 *        bench_update --sizes
 *   PARAMS.bin  n_cases x NP doubles (native endianness), one parameter vector a case
 *   MODE        cold: every timed update starts cold (settings.warm_start = 0)
 *               warm: before every timed repetition the previous case is solved, so the
 *                     timed update is warm-started from it (warm_shift = 1, as on
 *                     consecutive MPC ticks); case 0 is cold
 *               seq:  one pass over the cases in order, warm-started, each timed once
 *                     (REPEATS ignored): a closed loop's sequence (used under callgrind)
 *   U_OUT.bin   optional: the forces U (n_cases x NU doubles) of each case's last update
 *               ("-": none)
 *   EVICT_BYTES optional, > 0: cold-cache timing: before every timed update (after the
 *               warm mode's re-seeding solve) write one byte per 64-byte line of a
 *               buffer of this size (more than the last-level cache) and read it back,
 *               so the update starts with the solver's data and code out of the data
 *               caches, as in a closed loop that runs a simulator between MPC ticks
 *   EVICT_EVERY optional: evict only before the updates of cases 0, k, 2k, ... (an
 *               eviction costs milliseconds); the other cases are timed hot
 *
 * Prints one line per case:
 *   median_us p99_us min_us build_us iterations status n_active cpu_median_us cpu_min_us
 * median/p99/min over REPEATS timed updates (solve = check + model + condense + QP), taken in
 * REPEATS passes over the cases in order (one update of each case a pass, so that a burst
 * of machine noise touches one sample of many cases rather than every sample of a few);
 * cpu_*: the same updates on the thread's CPU clock (CLOCK_THREAD_CPUTIME_ID: time the
 * scheduler gave the thread, so preemption by other processes is not counted; read
 * outside the wall-clock interval);
 * build_us: <name>_build_qp, the build of <name>_solve (check + model + condense, mean).
 * --sizes prints sizeof(workspace), sizeof(settings), sizeof(info).
 *
 * Compile with -DPROBLEM_HEADER='"name.h"' -DPFX(x)=name_##x -DPROBLEM_UPPER=NAME. */
#include PROBLEM_HEADER

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)
#define UP(x) CAT(PROBLEM_UPPER, x)

static PFX(workspace) ws;       /* the timed updates */
static PFX(workspace) ws_build; /* builds only */
static volatile unsigned char *evict_buf;
static size_t evict_bytes;
static int evict_every = 1;

/* Pushes the caches' contents out: touch every line of a buffer larger than the LLC. */
static void evict(void)
{
    size_t i;
    unsigned sum = 0;
    for (i = 0; i < evict_bytes; i += 64) evict_buf[i] = (unsigned char)(evict_buf[i] + 1u);
    for (i = 0; i < evict_bytes; i += 64) sum += evict_buf[i];
    evict_buf[0] = (unsigned char)sum;
}

#include "bench_timing.h"

/* The parameter vectors of PARAMS.bin (n_cases x NP doubles); NULL on failure. */
static double *read_params(const char *path, int *n)
{
    FILE *f = fopen(path, "rb");
    long size;
    double *params;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    *n = (int)(size / (long)(sizeof(double) * UP(_NP)));
    params = malloc((size_t)size + 1);
    if (params && fread(params, 1, (size_t)size, f) != (size_t)size) {
        free(params);
        params = NULL;
    }
    fclose(f);
    return params;
}

/* EVICT_BYTES and EVICT_EVERY from the command line; 1 if the buffer cannot be had. */
static int setup_evict(int argc, char **argv)
{
    if (argc > 5 && atol(argv[5]) > 0) {
        evict_bytes = (size_t)atol(argv[5]);
        evict_buf = calloc(evict_bytes, 1);
        if (!evict_buf) return 1;
        if (argc > 6 && atoi(argv[6]) > 1) evict_every = atoi(argv[6]);
    }
    return 0;
}

/* What each case keeps of the passes: its timings (REPEATS each), build time, report and
 * forces of its last update. */
typedef struct {
    int n, reps, mode;
    double *times, *cpu_times, *build_us, *u;
    int *iters, *status, *n_active;
} runs;

/* The arrays of r for n cases of reps updates; 1 if memory is short. */
static int runs_alloc(runs *r, int n, int reps, int mode, int keep_u)
{
    const size_t nr = (size_t)n * (size_t)reps;
    r->n = n;
    r->reps = reps;
    r->mode = mode;
    r->times = malloc(sizeof(double) * nr + 1);
    r->cpu_times = malloc(sizeof(double) * nr + 1);
    r->build_us = calloc((size_t)n + 1, sizeof(double));
    r->u = keep_u ? malloc(sizeof(double) * (size_t)n * UP(_NU) + 1) : NULL;
    r->iters = malloc(sizeof(int) * (size_t)n * 3 + 1);
    r->status = r->iters ? r->iters + n : NULL;
    r->n_active = r->iters ? r->iters + 2 * n : NULL;
    return !r->times || !r->cpu_times || !r->build_us || (keep_u && !r->u) || !r->iters;
}

static void runs_free(runs *r)
{
    free(r->times);
    free(r->cpu_times);
    free(r->build_us);
    free(r->u);
    free(r->iters);
}

/* One timed update of case c, rep k: in warm mode first the previous case (case 0: a fresh
 * workspace), so that the update starts from its solution; then the eviction if asked. */
static void timed_update(runs *r, const double *params, const PFX(settings) *s, int c, int k)
{
    const double *p = params + (size_t)c * UP(_NP);
    double u[UP(_NU)], t0, c0;
    PFX(info) info;
    const size_t at = (size_t)c * (size_t)r->reps + (size_t)k;
    if (r->mode == 1) {
        if (c > 0) {
            PFX(solve)(&ws, p - UP(_NP), s, u, &info);
        } else {
            PFX(init)(&ws);
        }
    }
    if (evict_bytes && c % evict_every == 0) evict();
    c0 = cpu_us();
    t0 = now_us();
    PFX(solve)(&ws, p, s, u, &info);
    r->times[at] = now_us() - t0;
    r->cpu_times[at] = cpu_us() - c0;
    if (k == r->reps - 1) {
        r->iters[c] = info.iterations;
        r->status[c] = info.status;
        r->n_active[c] = info.n_active;
        if (r->u) memcpy(r->u + (size_t)c * UP(_NU), u, sizeof u);
    }
}

/* The build time of every case (mean of reps builds; not in seq mode), then reps passes
 * over the cases in order, one timed update of each case a pass: a burst of noise on the
 * machine (another process, the host of a VM) then costs one sample of many cases, not
 * all samples of one, and a case's median is its own time. */
static void run_passes(runs *r, const double *params, const PFX(settings) *s)
{
    int c, k;
    if (r->mode != 2) { /* <name>_build_qp is the build of <name>_solve */
        for (c = 0; c < r->n; ++c) {
            const double t0 = now_us();
            for (k = 0; k < r->reps; ++k) PFX(build_qp)(&ws_build, params + (size_t)c * UP(_NP));
            r->build_us[c] = (now_us() - t0) / r->reps;
        }
    }
    for (k = 0; k < r->reps; ++k) {
        for (c = 0; c < r->n; ++c) timed_update(r, params, s, c, k);
    }
}

/* One line per case (see the top of the file); the forces to fu. 1 if writing fails. */
static int report(runs *r, FILE *fu)
{
    int c;
    for (c = 0; c < r->n; ++c) {
        double *t = r->times + (size_t)c * (size_t)r->reps, *ct = r->cpu_times + (size_t)c * (size_t)r->reps;
        const int reps = r->reps;
        if (fu && fwrite(r->u + (size_t)c * UP(_NU), sizeof(double), UP(_NU), fu) != UP(_NU)) return 1;
        qsort(t, (size_t)reps, sizeof(double), cmp);
        qsort(ct, (size_t)reps, sizeof(double), cmp);
        printf("%.4f %.4f %.4f %.4f %d %d %d %.4f %.4f\n", t[reps / 2], t[(reps * 99) / 100], t[0],
               r->build_us[c], r->iters[c], r->status[c], r->n_active[c], ct[reps / 2], ct[0]);
    }
    return 0;
}

/* PARAMS.bin REPEATS MODE [U_OUT.bin [EVICT_BYTES [EVICT_EVERY]]]: 0, 2 on bad use, 3 if the
 * workspace size disagrees (--sizes). */
int main(int argc, char **argv)
{
    FILE *fu = NULL;
    int n, reps, mode, bad;
    double *params;
    PFX(settings) s;
    runs r;
    if (argc == 2 && strcmp(argv[1], "--sizes") == 0) {
        printf("%lu %lu %lu\n", (unsigned long)sizeof(PFX(workspace)), (unsigned long)sizeof(PFX(settings)),
               (unsigned long)sizeof(PFX(info)));
        return PFX(workspace_size)() == sizeof(PFX(workspace)) ? 0 : 3;
    }
    if (argc < 4) {
        fprintf(stderr, "usage: %s PARAMS.bin REPEATS cold|warm|seq [U_OUT.bin]\n", argv[0]);
        return 2;
    }
    reps = atoi(argv[2]);
    if (reps < 1) reps = 1;
    if (strcmp(argv[3], "cold") == 0) mode = 0;
    else if (strcmp(argv[3], "warm") == 0) mode = 1;
    else if (strcmp(argv[3], "seq") == 0) mode = 2;
    else {
        fprintf(stderr, "mode must be cold, warm or seq\n");
        return 2;
    }
    if (mode == 2) reps = 1;
    params = read_params(argv[1], &n);
    if (argc > 4 && strcmp(argv[4], "-") != 0) {
        fu = fopen(argv[4], "wb");
        if (!fu) return 2;
    }
    if (!params || runs_alloc(&r, n, reps, mode, fu != NULL) || setup_evict(argc, argv)) return 2;
    PFX(default_settings)(&s);
    s.warm_start = mode != 0;
    s.warm_shift = 1;
    PFX(init)(&ws);
    PFX(init)(&ws_build);
    run_passes(&r, params, &s);
    bad = report(&r, fu);
    if (fu) fclose(fu);
    runs_free(&r);
    free(params);
    free((void *)evict_buf);
    return bad ? 2 : 0;
}
