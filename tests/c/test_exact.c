/*
 * Unit test and timing harness for the exact QP solver (mpcg_exact.c).
 *
 *   cc $(.venv/bin/python -m mpcgen.build --print-cflags) -O2 \
 *      -Impcgen/csrc tests/c/test_exact.c mpcgen/csrc/mpcg_exact.c \
 *      mpcgen/csrc/mpcg_linalg.c -lm -o test_exact
 *   ./test_exact          # unit tests, exit status 0 on success
 *   ./test_exact bench    # microseconds per solve, trot (nv = 60), standing (nv = 120)
 *
 * Problems are the reduced MIT condensed QP (docs/FORMULATION.md), built here
 * in double precision from random states. Optimality is certified by the KKT
 * conditions with the solver's multipliers (sufficient for a convex QP).
 * Needs MPCG_NV_MAX >= 120 (the default).
 */
#define _POSIX_C_SOURCE 199309L

#include "mpcg_exact.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NX 13
#define NU 12
#define NMAX 10
#define NVQ (NU * NMAX)
#define MAXNV (MPCG_NV_MAX < NVQ ? MPCG_NV_MAX : NVQ)

static int g_failures = 0;
static int g_checks = 0;

#define CHECK(cond, ...)                                                       \
    do {                                                                       \
        ++g_checks;                                                            \
        if (!(cond)) {                                                         \
            ++g_failures;                                                      \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                      \
            fprintf(stderr, "\n");                                             \
        }                                                                      \
    } while (0)

/* ---- random numbers (xorshift64*, reproducible) ---- */
static unsigned long long g_rng = 88172645463325252ULL;

static double urand(void)
{
    g_rng ^= g_rng >> 12;
    g_rng ^= g_rng << 25;
    g_rng ^= g_rng >> 27;
    return (double)((g_rng * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static double nrand(void)
{
    const double u1 = urand() + 1e-300;
    const double u2 = urand();
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* ---- the reduced MPC QP ---- */

typedef struct qp {
    int m;                   /* stance feet */
    int nv;                  /* 3 m */
    double H[NVQ * NVQ];     /* nv x nv row-major */
    double g[NVQ];           /* nv */
    double mu;
    double fmax[NVQ / 3];    /* m */
} qp;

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

/*
 * Builds the reduced condensed QP for horizon N (<= NMAX). stand = 1: all feet
 * in stance; else MIT trot. dev scales the state / reference errors.
 */
static void build_mpc(qp *out, int N, int stand, double dev)
{
    static const double hips[4][2] = { { 0.19, -0.11 }, { 0.19, 0.11 },
                                       { -0.19, -0.11 }, { -0.19, 0.11 } };
    static const double qw[NX] = { 0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1, 0 };
    static const double ib[3] = { 0.07, 0.26, 0.242 };
    static double Bqp[NX * NMAX * NU * NMAX];
    static double P[(NMAX + 1) * NX * NX];
    static double Hf[NVQ * NVQ];
    static double gf[NVQ];
    double Ac[NX * NX], Bc[NX * NU], Ad[NX * NX], Bd[NX * NU], A2[NX * NX], T[NX * NX];
    double Rz[9], Iw[9], Iwi[9], r[4][3], x0[NX], err[NX * NMAX];
    const double mass = 9.0, dt = 0.026, alpha = 4e-5;
    const double yaw = (2 * urand() - 1) * 3.14159;
    const int seg = (int)(urand() * 10);
    int keep[NVQ], nk = 0;
    int i, j, k, b, a;
    const int nx = NX * N, nu = NU * N;

    memset(Ac, 0, sizeof Ac);
    memset(Bc, 0, sizeof Bc);
    Rz[0] = cos(yaw); Rz[1] = -sin(yaw); Rz[2] = 0;
    Rz[3] = sin(yaw); Rz[4] = cos(yaw); Rz[5] = 0;
    Rz[6] = 0; Rz[7] = 0; Rz[8] = 1;
    /* I_w = Rz diag(ib) Rz^T (rotation about z: inverse is easy too). */
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            double s = 0, si = 0;
            for (k = 0; k < 3; ++k) {
                s += Rz[i * 3 + k] * ib[k] * Rz[j * 3 + k];
                si += Rz[i * 3 + k] / ib[k] * Rz[j * 3 + k];
            }
            Iw[i * 3 + j] = s;
            Iwi[i * 3 + j] = si;
        }
    }
    (void)Iw; /* kept for clarity: Iwi is its inverse */
    for (b = 0; b < 4; ++b) {
        const double p[3] = { hips[b][0] + 0.03 * nrand(), hips[b][1] + 0.03 * nrand(),
                              -0.29 + 0.02 * nrand() };
        for (i = 0; i < 3; ++i) {
            r[b][i] = Rz[i * 3 + 0] * p[0] + Rz[i * 3 + 1] * p[1] + Rz[i * 3 + 2] * p[2];
        }
    }
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            Ac[i * NX + 6 + j] = Rz[j * 3 + i]; /* R_z^T */
        }
        Ac[(3 + i) * NX + 9 + i] = 1;
    }
    Ac[11 * NX + 12] = 1;
    for (b = 0; b < 4; ++b) {
        const double sk[9] = { 0, -r[b][2], r[b][1], r[b][2], 0, -r[b][0],
                               -r[b][1], r[b][0], 0 };
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                double s = 0;
                for (k = 0; k < 3; ++k) {
                    s += Iwi[i * 3 + k] * sk[k * 3 + j];
                }
                Bc[(6 + i) * NU + 3 * b + j] = s;
            }
            Bc[(9 + i) * NU + 3 * b + i] = 1.0 / mass;
        }
    }
    matmul(Ac, Ac, A2, NX, NX, NX);
    for (i = 0; i < NX * NX; ++i) {
        Ad[i] = Ac[i] * dt + A2[i] * dt * dt / 2;
        T[i] = Ac[i] * dt * dt / 2 + A2[i] * dt * dt * dt / 6;
    }
    for (i = 0; i < NX; ++i) {
        Ad[i * NX + i] += 1;
        T[i * NX + i] += dt;
    }
    matmul(T, Bc, Bd, NX, NX, NU);
    /* P_i = Ad^i */
    memset(P, 0, sizeof(double) * NX * NX);
    for (i = 0; i < NX; ++i) {
        P[i * NX + i] = 1;
    }
    for (i = 1; i <= N; ++i) {
        matmul(Ad, P + (i - 1) * NX * NX, P + i * NX * NX, NX, NX, NX);
    }
    memset(Bqp, 0, sizeof(double) * (size_t)(nx * nu));
    for (i = 0; i < N; ++i) {
        for (j = 0; j <= i; ++j) {
            matmul(P + (i - j) * NX * NX, Bd, T, NX, NX, NU);
            for (a = 0; a < NX; ++a) {
                for (k = 0; k < NU; ++k) {
                    Bqp[(NX * i + a) * nu + NU * j + k] = T[a * NU + k];
                }
            }
        }
    }
    /* State and reference: err = A_qp x0 - X_ref. */
    memset(x0, 0, sizeof x0);
    x0[0] = 0.05 * dev * nrand();
    x0[1] = 0.05 * dev * nrand();
    x0[2] = yaw;
    x0[3] = 0.02 * nrand();
    x0[4] = 0.02 * nrand();
    x0[5] = 0.29 + 0.02 * dev * nrand();
    for (i = 6; i < 12; ++i) {
        x0[i] = 0.3 * dev * nrand();
    }
    x0[12] = -9.81;
    {
        const double vx = 0.8 * dev * nrand(), vy = 0.8 * dev * nrand();
        const double wz = 0.5 * dev * nrand();
        for (i = 0; i < N; ++i) {
            double ref[NX] = { 0 };
            ref[2] = yaw + dt * (i + 1) * wz;
            ref[3] = x0[3] + dt * (i + 1) * vx;
            ref[4] = x0[4] + dt * (i + 1) * vy;
            ref[5] = 0.29;
            ref[8] = wz;
            ref[9] = vx;
            ref[10] = vy;
            for (a = 0; a < NX; ++a) {
                double s = 0;
                for (k = 0; k < NX; ++k) {
                    s += P[(i + 1) * NX * NX + a * NX + k] * x0[k];
                }
                err[NX * i + a] = s - ref[a];
            }
        }
    }
    /* H = 2 (Bqp^T S Bqp + alpha I), g = 2 Bqp^T S err. */
    for (i = 0; i < nu; ++i) {
        for (j = 0; j < nu; ++j) {
            Hf[i * nu + j] = (i == j) ? 2 * alpha : 0;
        }
        gf[i] = 0;
    }
    for (a = 0; a < nx; ++a) {
        const double s = 2 * qw[a % NX];
        const double *br = Bqp + a * nu;
        if (s == 0) {
            continue;
        }
        for (i = 0; i < nu; ++i) {
            const double bi = s * br[i];
            if (bi == 0) {
                continue;
            }
            for (j = 0; j < nu; ++j) {
                Hf[i * nu + j] += bi * br[j];
            }
            gf[i] += bi * err[a];
        }
    }
    /* Keep the stance feet (MIT trot: offsets 0 5 5 0, durations 5). */
    for (i = 0; i < N; ++i) {
        static const int off[4] = { 0, 5, 5, 0 };
        for (b = 0; b < 4; ++b) {
            const int st = stand || (((seg + i + 1) % 10 - off[b] + 10) % 10 < 5);
            if (st) {
                for (a = 0; a < 3; ++a) {
                    keep[nk++] = NU * i + 3 * b + a;
                }
            }
        }
    }
    out->nv = nk;
    out->m = nk / 3;
    for (i = 0; i < nk; ++i) {
        for (j = 0; j < nk; ++j) {
            out->H[i * nk + j] = Hf[keep[i] * nu + keep[j]];
        }
        out->g[i] = gf[keep[i]];
    }
    out->mu = 0.4;
    for (k = 0; k < out->m; ++k) {
        out->fmax[k] = 120.0;
    }
}

/* ---- solving and checking ---- */

static mpcg_real g_H[MAXNV * MAXNV];
static mpcg_real g_g[MAXNV];
static mpcg_real g_fmax[MAXNV / 3];
static mpcg_real g_z[MAXNV];
static mpcg_real g_lam[2 * MAXNV];
static mpcg_exact_work g_work;

static void to_real(const qp *p)
{
    int i;
    for (i = 0; i < p->nv * p->nv; ++i) {
        g_H[i] = (mpcg_real)p->H[i];
    }
    for (i = 0; i < p->nv; ++i) {
        g_g[i] = (mpcg_real)p->g[i];
    }
    for (i = 0; i < p->m; ++i) {
        g_fmax[i] = (mpcg_real)p->fmax[i];
    }
}

static int solve(const qp *p, mpcg_exact_work *w, int warm, mpcg_exact_info *info)
{
    mpcg_exact_settings s;
    mpcg_exact_default_settings(&s);
    s.warm_start = warm;
    to_real(p);
    return mpcg_exact_solve(w, p->m, g_H, g_g, (mpcg_real)p->mu, g_fmax, &s, g_z, info);
}

/* Worst KKT errors of (g_z, multipliers from w) in double precision. */
static void kkt(const qp *p, const mpcg_exact_work *w, double *stat, double *dual,
                double *comp, double *feas)
{
    const double c = 1.0 / p->mu;
    double r[NVQ];
    int i, j, k, row;
    *stat = *dual = *comp = *feas = 0;
    mpcg_exact_get_dual(w, p->m, g_lam);
    for (i = 0; i < p->nv; ++i) {
        double s = p->g[i];
        for (j = 0; j < p->nv; ++j) {
            s += p->H[i * p->nv + j] * (double)g_z[j];
        }
        r[i] = s;
    }
    for (k = 0; k < p->m; ++k) {
        const double fx = (double)g_z[3 * k], fy = (double)g_z[3 * k + 1];
        const double fz = (double)g_z[3 * k + 2];
        const double n[6][3] = { { c, 0, 1 }, { -c, 0, 1 }, { 0, c, 1 },
                                 { 0, -c, 1 }, { 0, 0, 1 }, { 0, 0, -1 } };
        for (row = 0; row < 6; ++row) {
            const double l = (double)g_lam[6 * k + row];
            const double b = row == 5 ? -p->fmax[k] : 0.0;
            const double slack = n[row][0] * fx + n[row][1] * fy + n[row][2] * fz - b;
            r[3 * k] -= l * n[row][0];
            r[3 * k + 1] -= l * n[row][1];
            r[3 * k + 2] -= l * n[row][2];
            if (-l > *dual) {
                *dual = -l;
            }
            if (fabs(l * slack) > *comp) {
                *comp = fabs(l * slack);
            }
            if (-slack > *feas) {
                *feas = -slack;
            }
        }
    }
    for (i = 0; i < p->nv; ++i) {
        if (fabs(r[i]) > *stat) {
            *stat = fabs(r[i]);
        }
    }
}

static double max_abs_diff(const mpcg_real *a, const mpcg_real *b, int n)
{
    double d = 0;
    int i;
    for (i = 0; i < n; ++i) {
        const double e = fabs((double)a[i] - (double)b[i]);
        if (e > d) {
            d = e;
        }
    }
    return d;
}

#ifdef MPCG_USE_FLOAT
#define TOL_KKT 5e-2 /* float: forces ~100 N, eps 1.2e-7, cond(H) ~ 1e3 */
#define TOL_SAME 1e-2
#define WARM_ITERS 5
#else
#define WARM_ITERS 1
#define TOL_KKT 1e-8
#define TOL_SAME 1e-9
#endif

static void test_random(void)
{
    static qp p;
    static mpcg_real zc[MAXNV];
    mpcg_exact_info info, info2;
    double stat, dual, comp, feas, wst = 0, wcomp = 0, wfeas = 0;
    int t, st, max_act = 0;
    for (t = 0; t < 300; ++t) {
        const int stand = (t % 3 == 2);
        const double dev = (t % 2) ? 1.0 : 2.0 + 4.0 * urand();
        int k;
        build_mpc(&p, stand ? 10 : 10, stand, dev);
        if (p.nv > MAXNV) {
            continue;
        }
        if (t % 4 == 1) {
            p.mu = 0.15 + 0.8 * urand();
            for (k = 0; k < p.m; ++k) {
                p.fmax[k] = 5.0 + 35.0 * urand();
            }
        }
        if (t % 5 == 3) {
            for (k = 0; k < p.nv; ++k) {
                p.g[k] = -p.g[k];
            }
        }
        mpcg_exact_init(&g_work);
        st = solve(&p, &g_work, 0, &info);
        CHECK(st == MPCG_EXACT_SOLVED, "case %d status %d", t, st);
        CHECK(info.status == st, "case %d", t);
        kkt(&p, &g_work, &stat, &dual, &comp, &feas);
        CHECK(stat < TOL_KKT && dual <= 0 && comp < TOL_KKT * 100 && feas < TOL_KKT,
              "case %d: kkt %g %g %g %g", t, stat, dual, comp, feas);
        if (stat > wst) wst = stat;
        if (comp > wcomp) wcomp = comp;
        if (feas > wfeas) wfeas = feas;
        if (info.n_active > max_act) max_act = info.n_active;
        CHECK(info.dual_residual >= 0 && info.dual_residual < TOL_KKT, "case %d", t);
        memcpy(zc, g_z, sizeof(mpcg_real) * (size_t)p.nv);
        /* Warm from the stored active set: same z, one iteration. */
        st = solve(&p, &g_work, 1, &info2);
        CHECK(st == MPCG_EXACT_SOLVED, "case %d warm status %d", t, st);
        CHECK(max_abs_diff(zc, g_z, p.nv) < TOL_SAME * 100, "case %d warm differs by %g", t,
              max_abs_diff(zc, g_z, p.nv));
        /* (float: a degenerate vertex may trade one row for another.) */
        CHECK(info.n_active == 0 || info2.iterations <= WARM_ITERS, "case %d warm iterations %d",
              t, info2.iterations);
    }
    printf("random MPC: worst stationarity %.2e, complementarity %.2e, feasibility %.2e, "
           "most active rows %d\n", wst, wcomp, wfeas, max_act);
    CHECK(max_act > 0, "no active constraints in the random set");
}

static void test_unconstrained_is_z0(void)
{
    static qp p;
    mpcg_exact_info info;
    int st, tries = 0;
    do {
        build_mpc(&p, 10, 1, 0.2);
        st = solve(&p, &g_work, 0, &info);
    } while (info.n_active != 0 && ++tries < 20);
    CHECK(st == MPCG_EXACT_SOLVED && info.n_active == 0 && info.iterations == 0,
          "status %d active %d iterations %d", st, info.n_active, info.iterations);
    /* Standing with small errors: vertical forces near m g / feet. */
    {
        double sum = 0;
        int k;
        for (k = 0; k < 4; ++k) {
            sum += (double)g_z[3 * k + 2];
        }
        CHECK(sum > 60 && sum < 130, "first-step vertical force sum %g", sum);
    }
}

static void test_vertex(void)
{
    static qp p;
    mpcg_exact_info info;
    double stat, dual, comp, feas;
    int st, k;
    int all[6 * (MAXNV / 3)];
    build_mpc(&p, 10, 1, 1.0);
    /* g = -H zt with zt pulling on every foot: optimum z = 0, 3 rows per foot. */
    for (k = 0; k < p.nv; ++k) {
        int j;
        p.g[k] = 0;
        for (j = 0; j < p.nv; ++j) {
            const double ztj = (j % 3 == 2) ? -50.0 : 0.0;
            p.g[k] -= p.H[k * p.nv + j] * ztj;
        }
    }
    st = solve(&p, &g_work, 0, &info);
    CHECK(st == MPCG_EXACT_SOLVED, "status %d", st);
    CHECK(info.n_active == p.nv, "active %d of %d", info.n_active, p.nv);
    kkt(&p, &g_work, &stat, &dual, &comp, &feas);
    CHECK(stat < TOL_KKT && dual <= 0 && comp < TOL_KKT && feas < TOL_KKT,
          "kkt %g %g %g %g", stat, dual, comp, feas);
    {
        double zmax = 0;
        for (k = 0; k < p.nv; ++k) {
            if (fabs((double)g_z[k]) > zmax) zmax = fabs((double)g_z[k]);
        }
        CHECK(zmax < TOL_SAME * 10, "z not 0: %g", zmax);
    }
    /* Warm start with all 6 rows of every foot (4-5 dependent ones per foot). */
    for (k = 0; k < 6 * p.m; ++k) {
        all[k] = k;
    }
    CHECK(mpcg_exact_set_active(&g_work, all, 6 * p.m) == 6 * p.m, "set_active count");
    st = solve(&p, &g_work, 1, &info);
    CHECK(st == MPCG_EXACT_SOLVED, "warm status %d", st);
    kkt(&p, &g_work, &stat, &dual, &comp, &feas);
    CHECK(stat < TOL_KKT && dual <= 0 && comp < TOL_KKT && feas < TOL_KKT,
          "warm kkt %g %g %g %g", stat, dual, comp, feas);
}

static void test_invalid(void)
{
    static qp p;
    mpcg_exact_info info;
    mpcg_exact_settings s;
    int st, i;
    build_mpc(&p, 2, 1, 1.0); /* nv = 24 */
    to_real(&p);
    mpcg_exact_default_settings(&s);
    g_H[1] = (mpcg_real)NAN;
    for (i = 0; i < p.nv; ++i) g_z[i] = (mpcg_real)1;
    st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT && info.status == st, "NaN H: %d", st);
    for (i = 0; i < p.nv; ++i) CHECK(g_z[i] == 0, "z not zeroed");
    to_real(&p);
    st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)0, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT, "mu = 0: %d", st);
    g_fmax[1] = (mpcg_real)-1;
    st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT, "fmax < 0: %d", st);
    to_real(&p);
    g_g[3] = (mpcg_real)INFINITY;
    st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT, "inf g: %d", st);
    to_real(&p);
    st = mpcg_exact_solve(&g_work, 0, g_H, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT, "m = 0: %d", st);
    st = mpcg_exact_solve(&g_work, MPCG_EXACT_M_MAX + 1, g_H, g_g, (mpcg_real)0.4, g_fmax,
                          &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT, "m too big: %d", st);
    st = mpcg_exact_solve(0, p.m, g_H, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT, "NULL work: %d", st);
    st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, 0);
    CHECK(st == MPCG_EXACT_SOLVED, "NULL info is allowed: %d", st);
    for (i = 0; i < p.nv * p.nv; ++i) g_H[i] = -g_H[i];
    st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_NUMERICAL_ERROR, "-H: %d", st);
    for (i = 0; i < p.nv; ++i) CHECK(g_z[i] == 0, "z not zeroed");
}

/* Worst row violation of z as a distance (b - n^T f) / |n|, written without c = 1/mu. */
static double row_violation(const mpcg_real *z, int m, double mu, const mpcg_real *fmax)
{
    double worst = 0.0;
    int k;
    for (k = 0; k < m; ++k) {
        const double fx = (double)z[3 * k], fy = (double)z[3 * k + 1], fz = (double)z[3 * k + 2];
        const double s = 1.0 / sqrt(1.0 + mu * mu);
        const double v[6] = {-(mu * fz + fx) * s, -(mu * fz - fx) * s, -(mu * fz + fy) * s,
                             -(mu * fz - fy) * s, -fz, fz - (double)fmax[k]};
        int r;
        for (r = 0; r < 6; ++r) {
            if (!(v[r] <= worst)) worst = v[r];
        }
    }
    return worst;
}

/* Issue 10, finding 1: a huge but finite g (a state of 1e31..1e50 upstream) made the step
 * search keep t1 = big with no blocking row and drop row -1 (out of bounds). Every status
 * must be a documented one, the active set within 0..nv, z finite, and "solved" must hold
 * every row within MPCG_EXACT_TOL_SOLVED; mu too small for 1/mu^2 is invalid input. */
static void test_huge(void)
{
    static qp p;
    static const double scales[] = {1e20, 1e28, 1e31, 1e33, 1e35, 1e40, 1e45, 1e50, -1e34, -1e50};
    mpcg_exact_info info;
    mpcg_exact_settings s;
    unsigned k;
    int st, i, rep, dir;
    mpcg_exact_default_settings(&s);
    for (dir = 0; dir < 3; ++dir) {
        build_mpc(&p, 2, dir == 2, 1.0);
        for (k = 0; k < sizeof scales / sizeof scales[0]; ++k) {
            mpcg_exact_init(&g_work);
            for (rep = 0; rep < 10; ++rep) { /* warm starts from the previous answer */
                to_real(&p);
                for (i = 0; i < p.nv; ++i) {
                    const double gi = (dir == 1 && i % 3 != 2) ? 0.0 : p.g[i];
                    g_g[i] = (mpcg_real)(gi * scales[k] + (double)(i % 3 == 2) * scales[k]);
                }
                st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)p.mu, g_fmax, &s, g_z, &info);
                CHECK(st >= 0 && st <= 3 && st == info.status, "status %d", st);
                CHECK(info.n_active >= 0 && info.n_active <= p.nv, "n_active %d", info.n_active);
                for (i = 0; i < p.nv; ++i) CHECK(isfinite((double)g_z[i]), "z[%d] = %g", i, (double)g_z[i]);
                if (st == MPCG_EXACT_SOLVED) {
                    const double v = row_violation(g_z, p.m, p.mu, g_fmax);
                    CHECK(v <= (double)MPCG_EXACT_TOL_SOLVED(s.tol_primal, (mpcg_real)p.fmax[0]),
                          "solved with violation %g (g scale %g)", v, scales[k]);
                }
            }
        }
    }
    to_real(&p);
    st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)1e-200, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT, "mu = 1e-200: %d", st);
    st = mpcg_exact_solve(&g_work, p.m, g_H, g_g, (mpcg_real)1e7, g_fmax, &s, g_z, &info);
    CHECK(st == MPCG_EXACT_INVALID_INPUT, "mu = 1e7: %d", st);
}

/* ---- timing ---- */

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

#define NBENCH 200
#define NPROB 16
#define NREP (50 * NPROB)

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median of n samples (sorts them). */
static double median(double *t, int n)
{
    qsort(t, (size_t)n, sizeof(double), cmp_double);
    return t[n / 2];
}

/*
 * Median and mean time per solve over NPROB random problems cycled (so caches
 * see different data, as when H changes every MPC tick). dev = 0.3 gives the
 * typical distribution of the reduced QP (median 0 active rows, as measured in
 * docs/FORMULATION.md); dev = 1 is harder.
 */
static void bench_set(int stand, double dev, const char *name)
{
    static qp probs[NPROB];
    static mpcg_real Hs[NPROB][MAXNV * MAXNV], gs[NPROB][MAXNV], fm[NPROB][MAXNV / 3];
    static mpcg_exact_work w;
    static double tc[NREP], tn[NREP], tw[NREP];
    mpcg_exact_settings s;
    mpcg_exact_info info;
    double t0, mc = 0;
    int i, j, rep, iters = 0, act = 0, nv = 0, max_act = 0, it_warm = 0;
    for (i = 0; i < NPROB; ++i) {
        build_mpc(&probs[i], 10, stand, dev);
        nv = probs[i].nv;
        for (j = 0; j < nv * nv; ++j) Hs[i][j] = (mpcg_real)probs[i].H[j];
        for (j = 0; j < nv; ++j) gs[i][j] = (mpcg_real)probs[i].g[j];
        for (j = 0; j < nv / 3; ++j) fm[i][j] = (mpcg_real)probs[i].fmax[j];
    }
    mpcg_exact_default_settings(&s);
    mpcg_exact_init(&w);
    for (rep = 0; rep < NREP; ++rep) {
        const int k = rep % NPROB;
        s.warm_start = 0;
        s.compute_residuals = 1;
        t0 = now_us();
        mpcg_exact_solve(&w, probs[k].m, Hs[k], gs[k], (mpcg_real)0.4, fm[k], &s, g_z, &info);
        tc[rep] = now_us() - t0;
        mc += tc[rep];
        iters += info.iterations;
        act += info.n_active;
        if (info.n_active > max_act) max_act = info.n_active;
        s.compute_residuals = 0;
        t0 = now_us();
        mpcg_exact_solve(&w, probs[k].m, Hs[k], gs[k], (mpcg_real)0.4, fm[k], &s, g_z, &info);
        tn[rep] = now_us() - t0;
        /* Warm start from the same problem's own active set (what a perfect
         * guess saves). */
        s.warm_start = 1;
        s.compute_residuals = 1;
        t0 = now_us();
        mpcg_exact_solve(&w, probs[k].m, Hs[k], gs[k], (mpcg_real)0.4, fm[k], &s, g_z, &info);
        tw[rep] = now_us() - t0;
        it_warm += info.iterations;
    }
    printf("%-8s nv=%3d dev=%.1f: median cold %6.2f us (mean %6.2f), no residuals %6.2f us, "
           "warm(own set) %6.2f us | active mean %.1f max %d, iterations cold %.1f warm %.1f\n",
           name, nv, dev, median(tc, NREP), mc / NREP, median(tn, NREP), median(tw, NREP),
           (double)act / NREP, max_act, (double)iters / NREP, (double)it_warm / NREP);
}

/* A slowly varying sequence (an MPC trajectory): cold vs warm from the previous tick. */
static void bench_sequence(int stand, const char *name)
{
    static qp base;
    static mpcg_exact_work wc, ww;
    static mpcg_real gt[MAXNV];
    mpcg_exact_settings s;
    mpcg_exact_info info;
    static double tc[NBENCH], tw[NBENCH];
    double t0;
    int j, tick, ic = 0, iw = 0, ac = 0;
    mpcg_exact_default_settings(&s);
    mpcg_exact_init(&wc);
    mpcg_exact_init(&ww);
    build_mpc(&base, 10, stand, 1.0);
    for (j = 0; j < base.m; ++j) base.fmax[j] = 40.0;
    to_real(&base);
    for (tick = 0; tick < NBENCH; ++tick) {
        const double sc = 1.0 + 0.05 * sin(0.1 * tick);
        for (j = 0; j < base.nv; ++j) gt[j] = (mpcg_real)(base.g[j] * sc);
        s.warm_start = 0;
        t0 = now_us();
        mpcg_exact_solve(&wc, base.m, g_H, gt, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
        tc[tick] = now_us() - t0;
        ic += info.iterations;
        ac += info.n_active;
        s.warm_start = 1;
        t0 = now_us();
        mpcg_exact_solve(&ww, base.m, g_H, gt, (mpcg_real)0.4, g_fmax, &s, g_z, &info);
        tw[tick] = now_us() - t0;
        iw += info.iterations;
    }
    printf("%-8s nv=%3d sequence (fmax 40, active mean %.1f): median cold %7.2f us (%.1f it), "
           "warm %7.2f us (%.1f it)\n", name, base.nv, (double)ac / NBENCH, median(tc, NBENCH),
           (double)ic / NBENCH, median(tw, NBENCH), (double)iw / NBENCH);
}

static void bench(void)
{
    bench_set(0, 0.3, "trot");
    bench_set(0, 1.0, "trot");
    bench_set(1, 0.3, "standing");
    bench_set(1, 1.0, "standing");
    bench_sequence(0, "trot");
    bench_sequence(1, "standing");
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "bench") == 0) {
        bench();
        return 0;
    }
    printf("sizeof(mpcg_exact_work) = %lu bytes (MPCG_NV_MAX = %d)\n",
           (unsigned long)sizeof(mpcg_exact_work), MPCG_NV_MAX);
    test_invalid();
    test_huge();
    test_unconstrained_is_z0();
    test_vertex();
    test_random();
    printf("%d checks, %d failures\n", g_checks, g_failures);
    return g_failures != 0;
}
