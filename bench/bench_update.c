#define _POSIX_C_SOURCE 199309L
/* Times whole MPC updates (QP build + solve) of one generated problem on recorded
 * parameter vectors. Usage: bench_update PARAMS.bin REPEATS [cold|warm] > times
 * PARAMS.bin holds n_cases x NP doubles. Prints one line per case:
 *   median_us p99_us build_us iterations status
 * Compile with -DPROBLEM_HEADER='"name.h"' -DPFX(x)=name_##x. */
#include PROBLEM_HEADER

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CAT2(a, b) a##b
#define NP_OF(u) CAT2(u, _NP)
#define NU_OF(u) CAT2(u, _NU)

static PFX(workspace) ws;

static double now_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec * 1e-3;
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    FILE *f;
    long size;
    int n, reps, warm, c, r;
    double *params, *times, u[NU_OF(PROBLEM_UPPER)];
    PFX(settings) s;
    PFX(info) info;
    if (argc < 3) {
        fprintf(stderr, "usage: %s PARAMS.bin REPEATS [cold|warm]\n", argv[0]);
        return 2;
    }
    reps = atoi(argv[2]);
    warm = argc > 3 && strcmp(argv[3], "warm") == 0;
    f = fopen(argv[1], "rb");
    if (!f) return 2;
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    n = (int)(size / (long)(sizeof(double) * NP_OF(PROBLEM_UPPER)));
    params = malloc((size_t)size);
    times = malloc(sizeof(double) * (size_t)reps);
    if (!params || !times || fread(params, 1, (size_t)size, f) != (size_t)size) return 2;
    fclose(f);
    PFX(default_settings)(&s);
    s.warm_start = warm;
    s.warm_shift = 1;
    PFX(init)(&ws);
    for (c = 0; c < n; ++c) {
        const double *p = params + (size_t)c * NP_OF(PROBLEM_UPPER);
        double tb0, tb1, build_us;
        for (r = 0; r < reps; ++r) {
            double t0;
            if (warm && c > 0) { /* re-seed from the previous case each repetition */
                PFX(solve)(&ws, params + (size_t)(c - 1) * NP_OF(PROBLEM_UPPER), &s, u, &info);
            }
            t0 = now_us();
            PFX(solve)(&ws, p, &s, u, &info);
            times[r] = now_us() - t0;
        }
        tb0 = now_us();
        for (r = 0; r < reps; ++r) {
            PFX(build_qp)(&ws, p);
        }
        tb1 = now_us();
        build_us = (tb1 - tb0) / reps;
        PFX(solve)(&ws, p, &s, u, &info);
        qsort(times, (size_t)reps, sizeof(double), cmp);
        printf("%.3f %.3f %.3f %d %d\n", times[reps / 2], times[(reps * 99) / 100], build_us, info.iterations,
               info.status);
    }
    free(params);
    free(times);
    return 0;
}
