#define _POSIX_C_SOURCE 199309L
/* Times DAQP's own C library (daqp_quadprog: setup, which factorises H, then solve) on
 * the bench's dense reduced QPs, in the same way bench_update.c times ours.
 *
 * Usage: daqp_native QPS.bin REPEATS [X_OUT.bin]
 *   QPS.bin   float64: n_problems, then per problem n, m, H (n x n), f (n),
 *             A (m x n, row-major), bupper (m), blower (m)
 *   X_OUT.bin optional: per problem the solution x (n doubles)
 *
 * Prints one line per problem:
 *   wall_us own_us iterations exitflag cpu_us
 * each the median over REPEATS (cpu: the wall interval's call on the thread's CPU clock): wall = clock_gettime around daqp_quadprog (which also
 * allocates and frees its workspace), own = DAQP's setup_time + solve_time. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "daqp/api.h"

#include "bench_timing.h"

int main(int argc, char **argv)
{
    FILE *f, *fx = NULL;
    long size;
    double *all, *cur, *t_wall, *t_own, *t_cpu, *x, *lam;
    int n_problems, reps, c, r, i;
    if (argc < 3) {
        fprintf(stderr, "usage: %s QPS.bin REPEATS [X_OUT.bin]\n", argv[0]);
        return 2;
    }
    f = fopen(argv[1], "rb");
    if (!f) return 2;
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    all = malloc((size_t)size);
    if (!all || fread(all, 1, (size_t)size, f) != (size_t)size) return 2;
    fclose(f);
    reps = atoi(argv[2]);
    if (reps < 1) reps = 1;
    if (argc > 3 && !(fx = fopen(argv[3], "wb"))) return 2;
    t_wall = malloc(sizeof(double) * (size_t)reps);
    t_own = malloc(sizeof(double) * (size_t)reps);
    t_cpu = malloc(sizeof(double) * (size_t)reps);
    x = malloc(sizeof(double) * 4096);
    lam = malloc(sizeof(double) * 8192);
    n_problems = (int)all[0];
    cur = all + 1;
    for (c = 0; c < n_problems; ++c) {
        DAQPProblem qp;
        DAQPSettings settings;
        DAQPResult res;
        int *sense;
        qp.n = (int)cur[0];
        qp.m = (int)cur[1];
        qp.ms = 0;
        cur += 2;
        qp.H = cur;
        cur += qp.n * qp.n;
        qp.f = cur;
        cur += qp.n;
        qp.A = cur;
        cur += qp.m * qp.n;
        qp.bupper = cur;
        cur += qp.m;
        qp.blower = cur;
        cur += qp.m;
        sense = calloc((size_t)qp.m + 1, sizeof(int));
        qp.sense = sense;
        res.x = x;
        res.lam = lam;
        for (r = 0; r < reps; ++r) {
            double t0, c0;
            for (i = 0; i < qp.m; ++i) sense[i] = 0;
            daqp_default_settings(&settings);
            c0 = cpu_us();
            t0 = now_us();
            daqp_quadprog(&res, &qp, &settings);
            t_wall[r] = now_us() - t0;
            t_cpu[r] = cpu_us() - c0;
            t_own[r] = (res.setup_time + res.solve_time) * 1e6;
        }
        if (fx && fwrite(x, sizeof(double), (size_t)qp.n, fx) != (size_t)qp.n) return 2;
        printf("%.4f %.4f %d %d %.4f\n", median(t_wall, reps), median(t_own, reps), res.iter, res.exitflag,
               median(t_cpu, reps));
        free(sense);
    }
    if (fx) fclose(fx);
    return 0;
}
