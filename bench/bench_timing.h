/**
 * @file bench_timing.h
 * @brief Clocks and the median shared by the bench's C harnesses (bench_update.c,
 *        hpipm_native.c, daqp_native.c). Host-only (POSIX clocks): include after
 *        <time.h> and <stdlib.h> with _POSIX_C_SOURCE >= 199309L defined.
 */
#ifndef BENCH_TIMING_H
#define BENCH_TIMING_H

/** Wall time on the monotonic clock, microseconds. */
static inline double now_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec * 1e-3;
}

/** CPU time of the calling thread, microseconds. */
static inline double cpu_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec * 1e-3;
}

/** qsort comparison of doubles, ascending. */
static inline int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/** Median of v[0..n) (sorts v in place). */
static inline double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof(double), cmp);
    return v[n / 2];
}

#endif /* BENCH_TIMING_H */
