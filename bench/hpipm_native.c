#define _POSIX_C_SOURCE 199309L
/* Times HPIPM through its own C API (OCP-QP interface, stage-varying sizes) on the
 * bench's reduced sparse QPs, in the same way bench_update.c times ours.
 *
 * Usage: hpipm_native DIMS.bin DATA.bin REPEATS MODE TOL [U_OUT.bin]
 *   DIMS.bin  int32: n_problems, then per problem N, nx[0..N], nu[0..N], ng[0..N]
 *   DATA.bin  float64, per problem and stage k = 0..N (column-major matrices):
 *             k < N: A (nx[k+1] x nx[k]), B (nx[k+1] x nu[k]), b (nx[k+1]);
 *             all k: Q (nx x nx), S (nu x nx), R (nu x nu), q (nx), r (nu),
 *                    C (ng x nx), D (ng x nu), lg, ug, lg_mask, ug_mask (ng each)
 *   MODE      speed_abs | speed | balance | robust (d_ocp_qp_ipm_arg_set_default)
 *   TOL       tol_stat = tol_eq = tol_ineq = tol_comp
 *   U_OUT.bin optional: per problem the concatenated u_0 .. u_{N-1} (sum nu doubles)
 *
 * Prints one line per problem:
 *   create_us set_us solve_us iterations status cpu_us
 * each the median over REPEATS; cpu = set + solve on the thread's CPU clock (read
 * outside the wall-clock intervals); create = dim + qp + sol + arg + ws create in a buffer
 * allocated and zeroed beforehand (sizes depend on the stance pattern), set = copying the QP in
 * (d_ocp_qp_set_*), solve = d_ocp_qp_ipm_solve. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hpipm_d_ocp_qp.h"
#include "hpipm_d_ocp_qp_dim.h"
#include "hpipm_d_ocp_qp_ipm.h"
#include "hpipm_d_ocp_qp_sol.h"

#define MAXN 128
#define ITER_MAX 200

#include "bench_timing.h"

/* One problem: sizes and pointers into the data buffer. */
typedef struct {
    int n, nx[MAXN + 1], nu[MAXN + 1], ng[MAXN + 1], zero[MAXN + 1];
    double *A[MAXN], *B[MAXN], *b[MAXN];
    double *Q[MAXN + 1], *S[MAXN + 1], *R[MAXN + 1], *q[MAXN + 1], *r[MAXN + 1];
    double *C[MAXN + 1], *D[MAXN + 1], *lg[MAXN + 1], *ug[MAXN + 1], *lgm[MAXN + 1], *ugm[MAXN + 1];
} problem;

static double *take(double **cur, int count)
{
    double *p = *cur;
    *cur += count;
    return p;
}

/* Reads one problem's sizes from dims, points its arrays into data; 0 on success. */
static int parse(problem *pb, const int **dims, double **data)
{
    int k;
    const int *d = *dims;
    pb->n = *d++;
    if (pb->n < 1 || pb->n > MAXN) return 1;
    for (k = 0; k <= pb->n; ++k) pb->nx[k] = *d++;
    for (k = 0; k <= pb->n; ++k) pb->nu[k] = *d++;
    for (k = 0; k <= pb->n; ++k) pb->ng[k] = *d++;
    for (k = 0; k <= pb->n; ++k) pb->zero[k] = 0;
    *dims = d;
    for (k = 0; k <= pb->n; ++k) {
        const int nx = pb->nx[k], nu = pb->nu[k], ng = pb->ng[k];
        if (k < pb->n) {
            pb->A[k] = take(data, pb->nx[k + 1] * nx);
            pb->B[k] = take(data, pb->nx[k + 1] * nu);
            pb->b[k] = take(data, pb->nx[k + 1]);
        }
        pb->Q[k] = take(data, nx * nx);
        pb->S[k] = take(data, nu * nx);
        pb->R[k] = take(data, nu * nu);
        pb->q[k] = take(data, nx);
        pb->r[k] = take(data, nu);
        pb->C[k] = take(data, ng * nx);
        pb->D[k] = take(data, ng * nu);
        pb->lg[k] = take(data, ng);
        pb->ug[k] = take(data, ng);
        pb->lgm[k] = take(data, ng);
        pb->ugm[k] = take(data, ng);
    }
    return 0;
}

typedef struct {
    struct d_ocp_qp_dim dim;
    struct d_ocp_qp qp;
    struct d_ocp_qp_sol sol;
    struct d_ocp_qp_ipm_arg arg;
    struct d_ocp_qp_ipm_ws ws;
    enum hpipm_mode mode;
    double tol;
} solver;

/* Bytes of every HPIPM structure of one problem (sizes only). */
static size_t memory_of(problem *pb, solver *s)
{
    static char dim_mem[1 << 16];
    size_t total;
    d_ocp_qp_dim_create(pb->n, &s->dim, dim_mem);
    d_ocp_qp_dim_set_all(pb->nx, pb->nu, pb->zero, pb->zero, pb->ng, pb->zero, &s->dim);
    total = (size_t)d_ocp_qp_dim_memsize(pb->n) + (size_t)d_ocp_qp_memsize(&s->dim) +
            (size_t)d_ocp_qp_sol_memsize(&s->dim) + (size_t)d_ocp_qp_ipm_arg_memsize(&s->dim) + 5 * 64;
    {
        static char arg_mem[1 << 16];
        int iter_max = ITER_MAX; /* the workspace keeps per-iteration statistics */
        d_ocp_qp_ipm_arg_create(&s->dim, &s->arg, arg_mem);
        d_ocp_qp_ipm_arg_set_default(s->mode, &s->arg);
        d_ocp_qp_ipm_arg_set_iter_max(&iter_max, &s->arg);
        total += (size_t)d_ocp_qp_ipm_ws_memsize(&s->dim, &s->arg);
    }
    return total;
}

static char *align64(char *p)
{
    return (char *)(((size_t)p + 63) & ~(size_t)63);
}

/* Creates every structure in mem (dims, QP, solution, arguments, workspace). */
static void create(problem *pb, solver *s, char *mem)
{
    int iter_max = ITER_MAX;
    char *m = align64(mem);
    d_ocp_qp_dim_create(pb->n, &s->dim, m);
    m = align64(m + d_ocp_qp_dim_memsize(pb->n));
    d_ocp_qp_dim_set_all(pb->nx, pb->nu, pb->zero, pb->zero, pb->ng, pb->zero, &s->dim);
    d_ocp_qp_create(&s->dim, &s->qp, m);
    m = align64(m + d_ocp_qp_memsize(&s->dim));
    d_ocp_qp_sol_create(&s->dim, &s->sol, m);
    m = align64(m + d_ocp_qp_sol_memsize(&s->dim));
    d_ocp_qp_ipm_arg_create(&s->dim, &s->arg, m);
    m = align64(m + d_ocp_qp_ipm_arg_memsize(&s->dim));
    d_ocp_qp_ipm_arg_set_default(s->mode, &s->arg);
    d_ocp_qp_ipm_arg_set_tol_stat(&s->tol, &s->arg);
    d_ocp_qp_ipm_arg_set_tol_eq(&s->tol, &s->arg);
    d_ocp_qp_ipm_arg_set_tol_ineq(&s->tol, &s->arg);
    d_ocp_qp_ipm_arg_set_tol_comp(&s->tol, &s->arg);
    d_ocp_qp_ipm_arg_set_iter_max(&iter_max, &s->arg);
    d_ocp_qp_ipm_ws_create(&s->dim, &s->arg, &s->ws, m);
}

/* Copies the problem's data into the QP. */
static void set_qp(problem *pb, solver *s)
{
    int k;
    for (k = 0; k <= pb->n; ++k) {
        if (k < pb->n) {
            d_ocp_qp_set_A(k, pb->A[k], &s->qp);
            d_ocp_qp_set_B(k, pb->B[k], &s->qp);
            d_ocp_qp_set_b(k, pb->b[k], &s->qp);
        }
        d_ocp_qp_set_Q(k, pb->Q[k], &s->qp);
        d_ocp_qp_set_S(k, pb->S[k], &s->qp);
        d_ocp_qp_set_R(k, pb->R[k], &s->qp);
        d_ocp_qp_set_q(k, pb->q[k], &s->qp);
        d_ocp_qp_set_r(k, pb->r[k], &s->qp);
        if (pb->ng[k] > 0) {
            d_ocp_qp_set_C(k, pb->C[k], &s->qp);
            d_ocp_qp_set_D(k, pb->D[k], &s->qp);
            d_ocp_qp_set_lg(k, pb->lg[k], &s->qp);
            d_ocp_qp_set_ug(k, pb->ug[k], &s->qp);
            d_ocp_qp_set_lg_mask(k, pb->lgm[k], &s->qp);
            d_ocp_qp_set_ug_mask(k, pb->ugm[k], &s->qp);
        }
    }
}

static void *read_all(const char *path, long *size)
{
    FILE *f = fopen(path, "rb");
    void *buf;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    *size = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)*size + 8);
    if (buf && fread(buf, 1, (size_t)*size, f) != (size_t)*size) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    return buf;
}

static enum hpipm_mode parse_mode(const char *s)
{
    if (strcmp(s, "speed_abs") == 0) return SPEED_ABS;
    if (strcmp(s, "speed") == 0) return SPEED;
    if (strcmp(s, "balance") == 0) return BALANCE;
    return ROBUST;
}

int main(int argc, char **argv)
{
    long dsize, fsize;
    int *dims_all, n_problems, reps, c, r, k;
    const int *dims;
    double *data, *t_create, *t_set, *t_solve, *t_cpu, u[64];
    char *mem = NULL;
    size_t mem_size = 0;
    FILE *fu = NULL;
    solver s;
    if (argc < 6) {
        fprintf(stderr, "usage: %s DIMS.bin DATA.bin REPEATS MODE TOL [U_OUT.bin]\n", argv[0]);
        return 2;
    }
    dims_all = read_all(argv[1], &dsize);
    data = read_all(argv[2], &fsize);
    if (!dims_all || !data) return 2;
    reps = atoi(argv[3]);
    if (reps < 1) reps = 1;
    s.mode = parse_mode(argv[4]);
    s.tol = atof(argv[5]);
    if (argc > 6 && !(fu = fopen(argv[6], "wb"))) return 2;
    t_create = malloc(sizeof(double) * (size_t)reps);
    t_set = malloc(sizeof(double) * (size_t)reps);
    t_solve = malloc(sizeof(double) * (size_t)reps);
    t_cpu = malloc(sizeof(double) * (size_t)reps);
    n_problems = dims_all[0];
    dims = dims_all + 1;
    for (c = 0; c < n_problems; ++c) {
        problem pb;
        size_t need;
        int iters = 0, status = 0;
        if (parse(&pb, &dims, &data)) return 3;
        need = memory_of(&pb, &s);
        if (need > mem_size) {
            free(mem);
            mem_size = need;
            mem = malloc(mem_size);
            if (!mem) return 2;
        }
        for (r = 0; r < reps; ++r) {
            double t0, tc, t1, t2, t3, c0;
            memset(mem, 0, need); /* HPIPM's create functions expect zeroed memory */
            t0 = now_us();
            create(&pb, &s, mem);
            tc = now_us();
            c0 = cpu_us();
            t1 = now_us();
            set_qp(&pb, &s);
            t2 = now_us();
            d_ocp_qp_ipm_solve(&s.qp, &s.sol, &s.arg, &s.ws);
            t3 = now_us();
            t_cpu[r] = cpu_us() - c0;
            t_create[r] = tc - t0;
            t_set[r] = t2 - t1;
            t_solve[r] = t3 - t2;
        }
        d_ocp_qp_ipm_get_iter(&s.ws, &iters);
        d_ocp_qp_ipm_get_status(&s.ws, &status);
        if (fu) {
            for (k = 0; k < pb.n; ++k) {
                if (pb.nu[k] == 0) continue;
                d_ocp_qp_sol_get_u(k, &s.sol, u);
                if (fwrite(u, sizeof(double), (size_t)pb.nu[k], fu) != (size_t)pb.nu[k]) return 2;
            }
        }
        printf("%.4f %.4f %.4f %d %d %.4f\n", median(t_create, reps), median(t_set, reps), median(t_solve, reps),
               iters, status, median(t_cpu, reps));
    }
    if (fu) fclose(fu);
    return 0;
}
