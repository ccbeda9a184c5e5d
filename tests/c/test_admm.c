/*
 * Unit tests (and, with --bench, a timing harness) for mpcg_admm.c.
 *
 * Build and run, from the repository root:
 *   cc $(.venv/bin/python -m mpcgen.build --print-cflags) -O2 \
 *      -DMPCG_NV_MAX=192 -Impcgen/csrc tests/c/test_admm.c mpcgen/csrc/mpcg_admm.c \
 *      mpcgen/csrc/mpcg_linalg.c -o /tmp/test_admm -lm && /tmp/test_admm
 *   (add -DMPCG_USE_FLOAT for the float build; /tmp/test_admm --bench for timings)
 *
 * Problems are the reduced MIT Cheetah MPC QP, built here in double from docs
 * FORMULATION.md (Mini Cheetah numbers, zero-order-hold discretisation, swing
 * feet removed). A solution is checked against its own KKT conditions, computed
 * independently from z and the duals: feasibility, lambda >= 0, complementarity,
 * stationarity. Exit status 0 iff every check passed.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mpcg_admm.h"

#define NSTEP_MAX 16
#define NX 13
#define NU 12
#define NVF_MAX (NU * NSTEP_MAX)

static int g_failures = 0;
static int g_checks = 0;

#define CHECK(cond, ...)                                                   \
    do {                                                                   \
        ++g_checks;                                                        \
        if (!(cond)) {                                                     \
            ++g_failures;                                                  \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);           \
            fprintf(stderr, __VA_ARGS__);                                  \
            fprintf(stderr, "\n");                                         \
        }                                                                  \
    } while (0)

/* ------------------------------------------------------------------------ */
/* Random numbers                                                           */
/* ------------------------------------------------------------------------ */
static unsigned long long g_rng = 88172645463325252ULL;

static double urand(double lo, double hi)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return lo + (hi - lo) * ((double)(g_rng >> 11) / 9007199254740992.0);
}

/* ------------------------------------------------------------------------ */
/* The reduced MPC QP (double)                                              */
/* ------------------------------------------------------------------------ */
typedef struct problem {
    int m;                           /* stance feet */
    int nv;                          /* 3 m */
    double mu;
    double fmax[NVF_MAX / 3];        /* m */
    double h[NVF_MAX * NVF_MAX];     /* nv x nv row-major */
    double g[NVF_MAX];               /* nv */
} problem;

static void matmul(const double *a, const double *b, double *c, int n, int k, int p)
{
    int i, j, l;
    for (i = 0; i < n; ++i) {
        for (j = 0; j < p; ++j) {
            double s = 0;
            for (l = 0; l < k; ++l) {
                s += a[i * k + l] * b[l * p + j];
            }
            c[i * p + j] = s;
        }
    }
}

static void inv3(const double *a, double *r)
{
    const double det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
                       a[2] * (a[3] * a[7] - a[4] * a[6]);
    r[0] = (a[4] * a[8] - a[5] * a[7]) / det;
    r[1] = (a[2] * a[7] - a[1] * a[8]) / det;
    r[2] = (a[1] * a[5] - a[2] * a[4]) / det;
    r[3] = (a[5] * a[6] - a[3] * a[8]) / det;
    r[4] = (a[0] * a[8] - a[2] * a[6]) / det;
    r[5] = (a[2] * a[3] - a[0] * a[5]) / det;
    r[6] = (a[3] * a[7] - a[4] * a[6]) / det;
    r[7] = (a[1] * a[6] - a[0] * a[7]) / det;
    r[8] = (a[0] * a[4] - a[1] * a[3]) / det;
}

/* gait[i * 4 + b] for the named MIT gait (0 trot, 1 stand, 2 gallop, 3 bound). */
static void gait_table(int gait, int segment, int n_steps, int *tab)
{
    static const int off[4][4] = {{0, 5, 5, 0}, {0, 0, 0, 0}, {0, 2, 7, 9}, {5, 5, 0, 0}};
    static const int dur[4][4] = {{5, 5, 5, 5}, {10, 10, 10, 10}, {4, 4, 4, 4}, {4, 4, 4, 4}};
    int i, b;
    for (i = 0; i < n_steps; ++i) {
        for (b = 0; b < 4; ++b) {
            tab[i * 4 + b] = (((segment + i + 1) % 10 - off[gait][b]) % 10 + 10) % 10 <
                             dur[gait][b];
        }
    }
}

/*
 * Builds H, g for state x0 (13), reference xref (n_steps x 12), feet r (4 x 3,
 * world, relative to the CoM) and contact table; keeps the stance feet only.
 */
static void build_qp(const double *x0, const double *xref, const double *r, const int *gait,
                     int n_steps, problem *p)
{
    static const double q[12] = {0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1};
    static double bpow[NSTEP_MAX][NX * NU]; /* A_d^k B_d */
    static double xfree[NSTEP_MAX][NX];     /* A_d^(i+1) x0 - xref_i */
    static double hfull[NVF_MAX * NVF_MAX];
    static double gfull[NVF_MAX];
    const double dt = 0.026, mass = 9.0, alpha = 4e-5;
    const double ib[9] = {0.07, 0, 0, 0, 0.26, 0, 0, 0, 0.242};
    double ac[NX * NX], ac2[NX * NX], ad[NX * NX], bc[NX * NU], m1[NX * NX], bd[NX * NU];
    double rz[9], tmp[9], iw[9], iwinv[9], x[NX], xn[NX];
    const double cy = cos(x0[2]), sy = sin(x0[2]);
    const int nvf = NU * n_steps;
    int i, j, k, b, col[NVF_MAX], nv = 0;

    rz[0] = cy; rz[1] = -sy; rz[2] = 0;
    rz[3] = sy; rz[4] = cy;  rz[5] = 0;
    rz[6] = 0;  rz[7] = 0;   rz[8] = 1;
    memset(ac, 0, sizeof ac);
    memset(bc, 0, sizeof bc);
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            ac[i * NX + 6 + j] = rz[j * 3 + i]; /* R_z^T */
        }
        ac[(3 + i) * NX + 9 + i] = 1;
    }
    ac[11 * NX + 12] = 1;
    matmul(rz, ib, tmp, 3, 3, 3);
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            double s = 0;
            for (k = 0; k < 3; ++k) {
                s += tmp[i * 3 + k] * rz[j * 3 + k];
            }
            iw[i * 3 + j] = s;
        }
    }
    inv3(iw, iwinv);
    for (b = 0; b < 4; ++b) {
        const double *rb = r + 3 * b;
        const double sk[9] = {0, -rb[2], rb[1], rb[2], 0, -rb[0], -rb[1], rb[0], 0};
        matmul(iwinv, sk, tmp, 3, 3, 3);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                bc[(6 + i) * NU + 3 * b + j] = tmp[i * 3 + j];
            }
            bc[(9 + i) * NU + 3 * b + i] = 1.0 / mass;
        }
    }
    matmul(ac, ac, ac2, NX, NX, NX);
    for (i = 0; i < NX * NX; ++i) {
        const double id = (i % (NX + 1) == 0) ? 1.0 : 0.0;
        ad[i] = id + ac[i] * dt + ac2[i] * dt * dt / 2;
        m1[i] = id * dt + ac[i] * dt * dt / 2 + ac2[i] * dt * dt * dt / 6;
    }
    matmul(m1, bc, bd, NX, NX, NU);
    memcpy(bpow[0], bd, sizeof bd);
    for (k = 1; k < n_steps; ++k) {
        matmul(ad, bpow[k - 1], bpow[k], NX, NX, NU);
    }
    memcpy(x, x0, sizeof x);
    for (i = 0; i < n_steps; ++i) {
        matmul(ad, x, xn, NX, NX, 1);
        memcpy(x, xn, sizeof x);
        for (j = 0; j < NX; ++j) {
            xfree[i][j] = x[j] - (j < 12 ? xref[12 * i + j] : 0.0);
        }
    }
    /* H(j1, j2) = 2 sum_i Bpow[i-j1]^T S Bpow[i-j2] + 2 alpha I; g likewise. */
    for (i = 0; i < nvf * nvf; ++i) {
        hfull[i] = 0;
    }
    for (i = 0; i < nvf; ++i) {
        gfull[i] = 0;
        hfull[i * nvf + i] = 2 * alpha;
    }
    for (i = 0; i < n_steps; ++i) {
        int j1, j2, a, c, s;
        for (j1 = 0; j1 <= i; ++j1) {
            const double *b1 = bpow[i - j1];
            for (a = 0; a < NU; ++a) {
                double gs = 0;
                for (s = 0; s < 12; ++s) {
                    gs += b1[s * NU + a] * q[s] * xfree[i][s];
                }
                gfull[NU * j1 + a] += 2 * gs;
            }
            for (j2 = 0; j2 <= i; ++j2) {
                const double *b2 = bpow[i - j2];
                for (a = 0; a < NU; ++a) {
                    for (c = 0; c < NU; ++c) {
                        double hs = 0;
                        for (s = 0; s < 12; ++s) {
                            hs += b1[s * NU + a] * q[s] * b2[s * NU + c];
                        }
                        hfull[(NU * j1 + a) * nvf + NU * j2 + c] += 2 * hs;
                    }
                }
            }
        }
    }
    for (i = 0; i < n_steps * 4; ++i) {
        if (gait[i]) {
            for (j = 0; j < 3; ++j) {
                col[nv++] = 3 * i + j;
            }
        }
    }
    p->nv = nv;
    p->m = nv / 3;
    for (i = 0; i < nv; ++i) {
        p->g[i] = gfull[col[i]];
        for (j = 0; j < nv; ++j) {
            p->h[i * nv + j] = 0.5 * (hfull[col[i] * nvf + col[j]] + hfull[col[j] * nvf + col[i]]);
        }
    }
}

/* stress: 0 realistic, 1 big tracking error, 2 body rising (many f = 0), 3 tight fmax */
static void random_problem(int gait, int n_steps, int stress, problem *p)
{
    static const double hip[4][2] = {{0.19, -0.11}, {0.19, 0.11}, {-0.19, -0.11}, {-0.19, 0.11}};
    double x0[NX], xref[12 * NSTEP_MAX], r[12];
    int tab[4 * NSTEP_MAX], i, b, any = 0;
    const double yaw = urand(-3.14159, 3.14159);
    double vx = urand(-1.5, 1.5), vy = urand(-0.5, 0.5), wz = urand(-1, 1);
    double href = 0.29;
    double vwx, vwy;
    gait_table(gait, (int)urand(0, 9.999), n_steps, tab);
    for (i = 0; i < 4 * n_steps; ++i) {
        any |= tab[i];
    }
    if (!any) {
        tab[0] = 1;
    }
    x0[0] = urand(-0.05, 0.05);
    x0[1] = urand(-0.05, 0.05);
    x0[2] = yaw;
    x0[3] = urand(-1, 1);
    x0[4] = urand(-1, 1);
    x0[5] = 0.29 + urand(-0.015, 0.015);
    x0[6] = urand(-0.3, 0.3);
    x0[7] = urand(-0.3, 0.3);
    x0[8] = wz + urand(-0.2, 0.2);
    x0[9] = cos(yaw) * vx - sin(yaw) * vy + urand(-0.25, 0.25);
    x0[10] = sin(yaw) * vx + cos(yaw) * vy + urand(-0.25, 0.25);
    x0[11] = urand(-0.1, 0.1);
    x0[12] = -9.81;
    p->mu = 0.4;
    if (stress == 1) {
        for (i = 6; i < 12; ++i) {
            x0[i] = urand(-3, 3);
        }
        x0[0] = urand(-0.4, 0.4);
        x0[1] = urand(-0.4, 0.4);
        vx = urand(-4, 4);
        vy = urand(-4, 4);
        href += urand(-0.15, 0.15);
        p->mu = urand(0.2, 0.8);
    } else if (stress == 2) {
        x0[11] = urand(0.5, 2.0);
        href -= urand(0.05, 0.2);
    }
    vwx = cos(yaw) * vx - sin(yaw) * vy;
    vwy = sin(yaw) * vx + cos(yaw) * vy;
    for (i = 0; i < n_steps; ++i) {
        const double t = 0.026 * (i + 1);
        double *xr = xref + 12 * i;
        memset(xr, 0, 12 * sizeof(double));
        xr[2] = yaw + wz * t;
        xr[3] = x0[3] + vwx * t;
        xr[4] = x0[4] + vwy * t;
        xr[5] = href;
        xr[8] = wz;
        xr[9] = vwx;
        xr[10] = vwy;
    }
    for (b = 0; b < 4; ++b) {
        r[3 * b] = cos(yaw) * hip[b][0] - sin(yaw) * hip[b][1] + urand(-0.06, 0.06);
        r[3 * b + 1] = sin(yaw) * hip[b][0] + cos(yaw) * hip[b][1] + urand(-0.06, 0.06);
        r[3 * b + 2] = -x0[5] + urand(-0.02, 0.02);
    }
    build_qp(x0, xref, r, tab, n_steps, p);
    for (i = 0; i < p->m; ++i) {
        p->fmax[i] = stress == 3 ? urand(5, 40) : 120.0;
    }
}

/* ------------------------------------------------------------------------ */
/* Independent KKT check                                                    */
/* ------------------------------------------------------------------------ */
static mpcg_real g_h[MPCG_NV_MAX * MPCG_NV_MAX];
static mpcg_real g_g[MPCG_NV_MAX];
static mpcg_real g_fmax[MPCG_NV_MAX / 3];
static mpcg_real g_z[MPCG_NV_MAX];
static mpcg_real g_z2[MPCG_NV_MAX];
static mpcg_real g_lam[6 * (MPCG_NV_MAX / 3)];
static mpcg_admm_work g_work;
static mpcg_admm_work g_work2;

static void to_real(const problem *p)
{
    int i;
    for (i = 0; i < p->nv * p->nv; ++i) {
        g_h[i] = (mpcg_real)p->h[i];
    }
    for (i = 0; i < p->nv; ++i) {
        g_g[i] = (mpcg_real)p->g[i];
    }
    for (i = 0; i < p->m; ++i) {
        g_fmax[i] = (mpcg_real)p->fmax[i];
    }
}

/*
 * KKT residual of (z, lam) in double, on the problem as passed in mpcg_real:
 * returns the largest of (violation, complementarity, stationarity), each
 * relative to its scale; lam from mpcg_admm_get_dual (exact solver's rows).
 */
static double kkt_error(const problem *p, const mpcg_real *z, const mpcg_real *lam)
{
    const double c = 1.0 / (double)(mpcg_real)p->mu;
    double worst_p = 0, worst_c = 0, worst_d = 0, fscale = 1, gscale = 0;
    int i, j, k, r;
    double grad[NVF_MAX];
    for (i = 0; i < p->nv; ++i) {
        double s = (double)g_g[i];
        for (j = 0; j < p->nv; ++j) {
            s += (double)g_h[i * p->nv + j] * (double)z[j];
        }
        grad[i] = s;
        gscale = fmax(gscale, fabs(s - (double)g_g[i]));
        gscale = fmax(gscale, fabs((double)g_g[i]));
        fscale = fmax(fscale, fabs((double)z[i]));
    }
    for (k = 0; k < p->m; ++k) {
        const double fx = (double)z[3 * k], fy = (double)z[3 * k + 1], fz = (double)z[3 * k + 2];
        const double n[6][3] = {{c, 0, 1}, {-c, 0, 1}, {0, c, 1}, {0, -c, 1}, {0, 0, 1}, {0, 0, -1}};
        const double b[6] = {0, 0, 0, 0, 0, -(double)g_fmax[k]};
        for (r = 0; r < 6; ++r) {
            const double l = (double)lam[6 * k + r];
            const double slack = n[r][0] * fx + n[r][1] * fy + n[r][2] * fz - b[r];
            worst_p = fmax(worst_p, -slack);
            if (l < 0) {
                worst_d = INFINITY;
            }
            worst_c = fmax(worst_c, fabs(l * slack));
            for (j = 0; j < 3; ++j) {
                grad[3 * k + j] -= l * n[r][j];
            }
        }
    }
    for (i = 0; i < p->nv; ++i) {
        worst_d = fmax(worst_d, fabs(grad[i]));
    }
    return fmax(fmax(worst_p / fscale, worst_c / (fscale * fmax(gscale, 1e-30))),
                worst_d / fmax(gscale, 1e-30));
}

static double max_rel_diff(const mpcg_real *a, const mpcg_real *b, int n)
{
    double d = 0, s = 1;
    int i;
    for (i = 0; i < n; ++i) {
        d = fmax(d, fabs((double)a[i] - (double)b[i]));
        s = fmax(s, fabs((double)b[i]));
    }
    return d / s;
}

#ifdef MPCG_USE_FLOAT
#define KKT_TOL 1e-4
#else
#define KKT_TOL 1e-9
#endif

/* ------------------------------------------------------------------------ */
/* Tests                                                                    */
/* ------------------------------------------------------------------------ */
static problem g_prob;

static void test_random_problems(void)
{
    static const int gaits[4] = {0, 1, 2, 3};
    static const int steps[4] = {1, 10, 10, 16};
    mpcg_admm_settings s;
    mpcg_admm_info info;
#ifndef MPCG_USE_FLOAT
    mpcg_admm_settings s_tight;
    mpcg_admm_info info2;
#endif
    int t, solved = 0, polished = 0, total = 0, iters = 0;
    double worst_kkt = 0, worst_admm = 0;
    mpcg_admm_default_settings(&s);
    s.warm_start = 0;
#ifndef MPCG_USE_FLOAT
    s_tight = s;
    s_tight.polish = 0;
    s_tight.eps_abs = (mpcg_real)1e-10;
    s_tight.eps_rel = (mpcg_real)1e-10;
    s_tight.max_iter = 50000;
#endif
    for (t = 0; t < 240; ++t) {
        const int stress = t % 6 < 3 ? 0 : t % 6 - 2;
        const int n_steps = steps[(t / 6) % 4];
        double e;
        random_problem(gaits[(t / 24) % 4], n_steps, stress, &g_prob);
        if (g_prob.nv > MPCG_NV_MAX) {
            continue;
        }
        to_real(&g_prob);
        ++total;
        mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)g_prob.mu, g_fmax, &s, g_z, &info);
        solved += info.status == MPCG_ADMM_SOLVED;
        polished += info.polish_status == MPCG_ADMM_POLISH_SUCCESS;
        iters += info.iterations;
        CHECK(info.status == MPCG_ADMM_SOLVED, "case %d: status %d", t, info.status);
        CHECK(info.primal_residual <= info.eps_primal && info.dual_residual <= info.eps_dual,
              "case %d: residuals %g %g above %g %g", t, (double)info.primal_residual,
              (double)info.dual_residual, (double)info.eps_primal, (double)info.eps_dual);
        mpcg_admm_get_dual(&g_work, g_prob.m, g_lam);
        e = kkt_error(&g_prob, g_z, g_lam);
        worst_kkt = fmax(worst_kkt, e);
        CHECK(info.polish_status != MPCG_ADMM_POLISH_SUCCESS || e <= KKT_TOL,
              "case %d: polished but KKT error %g", t, e);
#ifndef MPCG_USE_FLOAT
        if (t % 4 == 0) {
            /* Plain ADMM to tight tolerances agrees with the polished point. */
            mpcg_admm_init(&g_work2);
            mpcg_admm_solve(&g_work2, g_prob.m, g_h, g_g, (mpcg_real)g_prob.mu, g_fmax,
                            &s_tight, g_z2, &info2);
            CHECK(info2.status == MPCG_ADMM_SOLVED, "case %d: tight ADMM status %d", t,
                  info2.status);
            e = max_rel_diff(g_z2, g_z, g_prob.nv);
            worst_admm = fmax(worst_admm, e);
            CHECK(e <= 1e-4, "case %d: tight ADMM differs by %g", t, e);
        }
#endif
    }
    CHECK(polished == total, "polished %d of %d", polished, total);
    printf("random problems: %d, solved %d, polished %d, mean iterations %.1f, worst KKT "
           "error %.2e, tight-ADMM difference %.2e\n", total, solved, polished,
           (double)iters / total, worst_kkt, worst_admm);
}

static void test_warm_start(void)
{
    mpcg_admm_settings s;
    mpcg_admm_info info, info_c;
    double x0[NX] = {0, 0, 0.3, 0, 0, 0.28, 0, 0, 0, 0.3, 0, 0, -9.81};
    double xref[12 * 10], r[12];
    int tab[40], tick, i, b, cold_it = 0, warm_it = 0, cold_att = 0, warm_att = 0;
    gait_table(1, 0, 10, tab);
    for (b = 0; b < 4; ++b) {
        static const double hip[4][2] = {{0.19, -0.11}, {0.19, 0.11}, {-0.19, -0.11},
                                         {-0.19, 0.11}};
        r[3 * b] = cos(0.3) * hip[b][0] - sin(0.3) * hip[b][1];
        r[3 * b + 1] = sin(0.3) * hip[b][0] + cos(0.3) * hip[b][1];
        r[3 * b + 2] = -0.29;
    }
    mpcg_admm_default_settings(&s);
    mpcg_admm_init(&g_work);
    for (tick = 0; tick < 20; ++tick) {
        for (i = 0; i < 12; ++i) {
            if (i != 2 && i != 3 && i != 4 && i != 8) {
                x0[i] += urand(-0.004, 0.004);
            }
        }
        for (i = 0; i < 10; ++i) {
            double *xr = xref + 12 * i;
            memset(xr, 0, 12 * sizeof(double));
            xr[2] = 0.3;
            xr[3] = x0[3] + 0.3 * 0.026 * (i + 1);
            xr[4] = x0[4];
            xr[5] = 0.33;
            xr[9] = 0.3;
        }
        build_qp(x0, xref, r, tab, 10, &g_prob);
        for (i = 0; i < g_prob.m; ++i) {
            g_prob.fmax[i] = 40.0;
        }
        if (g_prob.nv > MPCG_NV_MAX) {
            return;
        }
        to_real(&g_prob);
        s.warm_start = 1;
        s.polish_early = (tick % 2) ? 10 : 0;
        mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)g_prob.mu, g_fmax, &s, g_z, &info);
        s.warm_start = 0;
        mpcg_admm_init(&g_work2);
        mpcg_admm_solve(&g_work2, g_prob.m, g_h, g_g, (mpcg_real)g_prob.mu, g_fmax, &s, g_z2,
                        &info_c);
        CHECK(info.status == MPCG_ADMM_SOLVED && info_c.status == MPCG_ADMM_SOLVED,
              "tick %d: status %d %d", tick, info.status, info_c.status);
        CHECK(info.warm_started == (tick > 0), "tick %d: warm_started %d", tick,
              info.warm_started);
        CHECK(max_rel_diff(g_z, g_z2, g_prob.nv) <= 100 * KKT_TOL,
              "tick %d: warm and cold differ by %g", tick, max_rel_diff(g_z, g_z2, g_prob.nv));
        if (tick > 0) {
            if (tick % 2 == 0) {
                warm_it += info.iterations;
                cold_it += info_c.iterations;
            } else {
                warm_att += info.polish_attempts;
                cold_att += info_c.polish_attempts;
            }
        }
    }
    CHECK(warm_it < cold_it, "warm start: %d iterations, cold %d", warm_it, cold_it);
    CHECK(warm_att < cold_att, "warm start: %d polish attempts, cold %d", warm_att, cold_att);
    printf("warm start: ADMM iterations %d warm vs %d cold; polish attempts %d vs %d\n",
           warm_it, cold_it, warm_att, cold_att);
}

static void test_invalid_inputs(void)
{
    mpcg_admm_settings s;
    mpcg_admm_info info;
    int i, st;
    random_problem(0, 10, 0, &g_prob);
    to_real(&g_prob);
    mpcg_admm_default_settings(&s);

#define EXPECT_INVALID(call, what)                                                  \
    do {                                                                            \
        for (i = 0; i < g_prob.nv; ++i) {                                           \
            g_z[i] = (mpcg_real)1;                                                  \
        }                                                                           \
        st = (call);                                                                \
        CHECK(st == MPCG_ADMM_INVALID_INPUT && info.status == MPCG_ADMM_INVALID_INPUT, \
              "%s: status %d", what, st);                                           \
        for (i = 0; i < g_prob.nv; ++i) {                                           \
            CHECK(g_z[i] == (mpcg_real)0, "%s: z[%d] = %g", what, i, (double)g_z[i]); \
        }                                                                           \
    } while (0)

    g_h[5] = (mpcg_real)NAN;
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "NaN H");
    g_h[5] = (mpcg_real)INFINITY;
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "inf H");
    to_real(&g_prob);
    g_g[3] = (mpcg_real)NAN;
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "NaN g");
    to_real(&g_prob);
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0, g_fmax, &s, g_z, &info), "mu = 0");
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)-1, g_fmax, &s, g_z, &info), "mu < 0");
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)NAN, g_fmax, &s, g_z, &info), "mu NaN");
    g_fmax[1] = 0;
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "fmax = 0");
    g_fmax[1] = (mpcg_real)INFINITY;
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "fmax inf");
    to_real(&g_prob);
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, 0, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "H NULL");
    EXPECT_INVALID(mpcg_admm_solve(0, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "work NULL");
    s.alpha = 2;
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "alpha = 2");
    mpcg_admm_default_settings(&s);
    s.polish_tol = 0;
    EXPECT_INVALID(mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info), "polish_tol = 0");
    mpcg_admm_default_settings(&s);
    st = mpcg_admm_solve(&g_work, 0, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_ADMM_INVALID_INPUT, "m = 0: status %d", st);
    st = mpcg_admm_solve(&g_work, MPCG_ADMM_M_MAX + 1, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, 0, &info);
    CHECK(st == MPCG_ADMM_INVALID_INPUT, "m too large: status %d", st);
    st = mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, 0, g_z, 0);
    CHECK(st == MPCG_ADMM_SOLVED, "NULL settings and info: status %d", st);
    for (st = -1; st <= 4; ++st) {
        CHECK(mpcg_admm_status_message(st) != 0, "message %d", st);
    }
#undef EXPECT_INVALID
}

static void test_not_positive_definite(void)
{
    mpcg_admm_info info;
    int i, st;
    random_problem(0, 10, 0, &g_prob);
    to_real(&g_prob);
    for (i = 0; i < g_prob.nv; ++i) {
        g_h[i * g_prob.nv + i] = -g_h[i * g_prob.nv + i];
    }
    mpcg_admm_init(&g_work);
    st = mpcg_admm_solve(&g_work, g_prob.m, g_h, g_g, (mpcg_real)0.4, g_fmax, 0, g_z, &info);
    CHECK(st == MPCG_ADMM_NUMERICAL_ERROR, "negative definite H: status %d", st);
    for (i = 0; i < g_prob.nv; ++i) {
        CHECK(g_z[i] == (mpcg_real)0, "numerical error: z[%d] = %g", i, (double)g_z[i]);
    }
}

/* ------------------------------------------------------------------------ */
/* Timing harness                                                           */
/* ------------------------------------------------------------------------ */
static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : (x > y ? 1 : 0);
}

#define BENCH_TICKS 200
static problem g_seq[BENCH_TICKS];

/*
 * A closed-loop-like sequence: the state drifts by small random steps and the
 * gait advances one segment per MPC solve, so consecutive problems are close.
 */
static void make_sequence(int gait, int stress)
{
    static const double hip[4][2] = {{0.19, -0.11}, {0.19, 0.11}, {-0.19, -0.11}, {-0.19, 0.11}};
    double x0[NX] = {0, 0, 0.1, 0, 0, 0.29, 0, 0, 0, 0.5, 0, 0, -9.81};
    double xref[12 * 10], r[12];
    int tab[40], t, i, b;
    for (t = 0; t < BENCH_TICKS; ++t) {
        for (i = 0; i < 12; ++i) {
            if (i != 2 && i != 3 && i != 4) {
                x0[i] += urand(-0.01, 0.01);
            }
        }
        x0[0] *= 0.9;
        x0[1] *= 0.9;
        x0[5] = 0.29 + 0.9 * (x0[5] - 0.29);
        x0[9] = 0.5 + 0.9 * (x0[9] - 0.5);
        x0[10] *= 0.9;
        x0[11] *= 0.9;
        for (i = 0; i < 10; ++i) {
            double *xr = xref + 12 * i;
            memset(xr, 0, 12 * sizeof(double));
            xr[2] = 0.1;
            xr[3] = x0[3] + 0.5 * 0.026 * (i + 1);
            xr[4] = x0[4];
            xr[5] = stress ? 0.36 : 0.29;
            xr[9] = 0.5;
        }
        for (b = 0; b < 4; ++b) {
            r[3 * b] = cos(0.1) * hip[b][0] - sin(0.1) * hip[b][1] + urand(-0.02, 0.02);
            r[3 * b + 1] = sin(0.1) * hip[b][0] + cos(0.1) * hip[b][1] + urand(-0.02, 0.02);
            r[3 * b + 2] = -x0[5];
        }
        gait_table(gait, t % 10, 10, tab);
        build_qp(x0, xref, r, tab, 10, &g_seq[t]);
        for (i = 0; i < g_seq[t].m; ++i) {
            g_seq[t].fmax[i] = stress ? 60.0 : 120.0;
        }
    }
}

static void bench_one(const char *name, int warm, int early)
{
    static double times[BENCH_TICKS];
    mpcg_admm_settings s;
    mpcg_admm_info info;
    double sum = 0;
    int t, rep, iters = 0, polished = 0, nv = g_seq[0].nv, attempts = 0;
    const int reps = 5;
    mpcg_admm_default_settings(&s);
    s.warm_start = warm;
    s.polish_early = early ? 10 : 0;
    for (t = 0; t < BENCH_TICKS; ++t) {
        double best = 1e30;
        to_real(&g_seq[t]);
        for (rep = 0; rep < reps; ++rep) {
            double t0, t1;
            if (warm) {
                /* restore the previous tick's solution: solve it again (untimed) */
                if (t > 0 && rep > 0) {
                    to_real(&g_seq[t - 1]);
                    mpcg_admm_solve(&g_work, g_seq[t - 1].m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
                    to_real(&g_seq[t]);
                }
            } else {
                mpcg_admm_init(&g_work);
            }
            t0 = now_us();
            mpcg_admm_solve(&g_work, g_seq[t].m, g_h, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
            t1 = now_us();
            best = t1 - t0 < best ? t1 - t0 : best;
        }
        CHECK(info.status == MPCG_ADMM_SOLVED, "bench %s tick %d: status %d", name, t, info.status);
        times[t] = best;
        sum += best;
        iters += info.iterations;
        attempts += info.polish_attempts;
        polished += info.polish_status == MPCG_ADMM_POLISH_SUCCESS;
    }
    qsort(times, BENCH_TICKS, sizeof(double), cmp_double);
    printf("  %-34s nv=%3d  %s  mean %7.1f us  median %7.1f  p90 %7.1f  max %7.1f  "
           "(iters %.1f, polish tries %.2f, polished %d/%d)\n",
           name, nv, warm ? "warm" : "cold", sum / BENCH_TICKS, times[BENCH_TICKS / 2],
           times[(BENCH_TICKS * 9) / 10], times[BENCH_TICKS - 1], (double)iters / BENCH_TICKS,
           (double)attempts / BENCH_TICKS, polished, BENCH_TICKS);
}

static void bench(void)
{
    static const struct { const char *name; int gait, stress; } seqs[4] = {
        {"trot N=10", 0, 0}, {"stand N=10", 1, 0},
        {"trot N=10, jump ref, fmax 60", 0, 1}, {"stand N=10, jump ref, fmax 60", 1, 1}};
    int q, warm, early;
    printf("timing (best of 5 per problem, %d problems per line)\n", BENCH_TICKS);
    for (q = 0; q < 4; ++q) {
        make_sequence(seqs[q].gait, seqs[q].stress);
        if (g_seq[0].nv > MPCG_NV_MAX) {
            continue;
        }
        for (early = 1; early >= 0; --early) {
            for (warm = 0; warm <= 1; ++warm) {
                char label[96];
                snprintf(label, sizeof label, "%s%s", seqs[q].name,
                         early ? "" : " (polish at end)");
                bench_one(label, warm, early);
            }
        }
    }
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--bench") == 0) {
        bench();
        return g_failures != 0;
    }
    test_random_problems();
    test_warm_start();
    test_invalid_inputs();
    test_not_positive_definite();
    printf("%d checks, %d failures (%s build, MPCG_NV_MAX %d)\n", g_checks, g_failures,
           sizeof(mpcg_real) == sizeof(float) ? "float" : "double", MPCG_NV_MAX);
    return g_failures != 0;
}
