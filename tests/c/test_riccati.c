/* mpcg_riccati against a dense Hessian built independently here (unit responses of the
 * dynamics x_{t+1} = A x_t + B_t u_t), on random data: both products with F (the
 * block-diagonal F of the generated models and a dense F, which they never produce) and a
 * dense B. Checks H e_j (mpcg_ric_multiply), the residual of H z = v (mpcg_ric_factor,
 * mpcg_ric_solve) and the solve's `last` shortcut; then the restricted Hessian T^T H T of
 * random orthonormal bases T_f per foot (mpcg_ric_setup_rows, mpcg_ric_refactor: the residual
 * of T^T H T y = v, and a refactorisation from a stage after the rows of stages 0..s changed,
 * bit for bit the full one). Prints one line a case; exit 0 if all pass.
 *
 * Build: -DMPCG_N=4 -DMPCG_N_FEET_SETS=1 -DMPCG_NX=13 -DMPCG_NU_STEP=12 (-I mpcgen/csrc)
 * with mpcg_riccati.c (and mpcg_condense.c for its header's sizes). */
#include "mpcg_riccati.h"

#include <math.h>
#include <stdio.h>

#define NS 13 /* rows of a_d / b_d */
#define NP 12 /* physical states */
#define NZ (12 * MPCG_N)

#ifdef MPCG_USE_FLOAT
#define TOL 2e-4
#else
#define TOL 1e-11
#endif

static unsigned long rng_state = 12345u;

/* Uniform in [-1, 1) (a 31-bit LCG: deterministic on every platform). */
static double urand(void)
{
    rng_state = (rng_state * 1103515245u + 12345u) & 0x7fffffffu;
    return (double)rng_state / 1073741824.0 - 1.0;
}

static mpcg_ric ric;
static double a_d[NS * NS], b_d[NS * 12], q[NS], h[NZ * NZ], resp[(MPCG_N + 1) * NP];

/* A = [I F; 0 I] (+ the gravity state's identity), F block-diagonal (3 x 3 and diagonal) or
 * dense; B dense random (rows 0..11). */
static void make_model(int dense_f, double dt)
{
    int i, c;
    for (i = 0; i < NS * NS; ++i) a_d[i] = 0.0;
    for (i = 0; i < NS; ++i) a_d[NS * i + i] = 1.0;
    for (i = 0; i < 6; ++i) {
        for (c = 0; c < 6; ++c) {
            const int in_block = (i < 3 && c < 3) || i == c;
            a_d[NS * (6 + c) + i] = (dense_f || in_block) ? dt * (in_block ? 1.0 + 0.3 * urand() : 0.2 * urand()) : 0.0;
        }
    }
    for (c = 0; c < 12; ++c) {
        for (i = 0; i < NP; ++i) b_d[NS * c + i] = 0.05 * urand();
        b_d[NS * c + 12] = 0.0;
    }
    for (i = 0; i < NS; ++i) q[i] = 0.5 + urand() * 0.4;
}

/* A x in place (physical states). */
static void apply_a(double *x)
{
    double y[NP];
    int i, c;
    for (i = 0; i < NP; ++i) {
        y[i] = x[i];
        for (c = 0; c < NP; ++c) {
            if (c != i) y[i] += a_d[NS * c + i] * x[c];
        }
    }
    for (i = 0; i < NP; ++i) x[i] = y[i];
}

/* Dense H (nz x nz) of the stance feet foot[0..m): column j from the unit response of input j. */
static void dense_h(const int *foot, int m, double alpha)
{
    const int nz = 3 * m;
    double col[NZ];
    int j, k, t, i;
    for (j = 0; j < nz; ++j) {
        const int fj = foot[j / 3], tj = fj / 4, cj = 3 * (fj % 4) + j % 3;
        for (i = 0; i < (MPCG_N + 1) * NP; ++i) resp[i] = 0.0;
        for (i = 0; i < NP; ++i) resp[NP * (tj + 1) + i] = b_d[NS * cj + i];
        for (t = tj + 1; t < MPCG_N; ++t) {
            for (i = 0; i < NP; ++i) resp[NP * (t + 1) + i] = resp[NP * t + i];
            apply_a(resp + NP * (t + 1));
        }
        /* H e_j = 2 sum_t S_t^T Q x_t(e_j) + 2 alpha e_j, S_t^T from the responses of input k */
        for (k = 0; k < nz; ++k) col[k] = (k == j) ? 2.0 * alpha : 0.0;
        for (k = 0; k < nz; ++k) {
            const int fk = foot[k / 3], tk = fk / 4, ck = 3 * (fk % 4) + k % 3;
            double xk[NP];
            for (i = 0; i < NP; ++i) xk[i] = b_d[NS * ck + i];
            for (t = tk + 1; t <= MPCG_N; ++t) {
                for (i = 0; i < NP; ++i) col[k] += 2.0 * q[i] * xk[i] * resp[NP * t + i];
                apply_a(xk);
            }
        }
        for (k = 0; k < nz; ++k) h[nz * k + j] = col[k];
    }
}

/* Random stance feet, ascending, at least one. */
static int make_feet(int *foot)
{
    int t, leg, m = 0;
    for (t = 0; t < MPCG_N; ++t) {
        for (leg = 0; leg < 4; ++leg) {
            if (urand() > -0.2) foot[m++] = 4 * t + leg;
        }
    }
    if (m == 0) foot[m++] = 1;
    return m;
}

static double max_abs(const double *x, int n)
{
    double a = 0.0;
    int i;
    for (i = 0; i < n; ++i) a = fabs(x[i]) > a ? fabs(x[i]) : a;
    return a;
}

/* H e_j against the dense column; relative to max |H|. */
static double check_multiply(int nz)
{
    mpcg_real e[NZ], out[NZ];
    double worst = 0.0, hmax = max_abs(h, nz * nz);
    int i, j;
    for (j = 0; j < nz; ++j) {
        for (i = 0; i < nz; ++i) e[i] = (mpcg_real)(i == j);
        mpcg_ric_multiply(&ric, e, out);
        for (i = 0; i < nz; ++i) {
            const double d = fabs((double)out[i] - h[nz * i + j]) / hmax;
            worst = d > worst ? d : worst;
        }
    }
    return worst;
}

/* Relative max-norm difference of two vectors (to max |b|). */
static double rel_diff(const mpcg_real *a, const mpcg_real *b, int n)
{
    double d = 0.0, bmax = 0.0;
    int i;
    for (i = 0; i < n; ++i) {
        d = fabs((double)(a[i] - b[i])) > d ? fabs((double)(a[i] - b[i])) : d;
        bmax = fabs((double)b[i]) > bmax ? fabs((double)b[i]) : bmax;
    }
    return d / (bmax > 0.0 ? bmax : 1.0);
}

/* |H z - v| / (|H| |z|) for z = H^-1 v, v random; and the `last` shortcut (v zero after the
 * stage of the first foot) against the full solve. */
static double check_solve(const int *foot, int m, double *last_diff)
{
    const int nz = 3 * m, s = foot[0] / 4;
    mpcg_real v[NZ], z[NZ], zl[NZ];
    double r, worst = 0.0, zmax = 0.0;
    int i, k;
    for (i = 0; i < nz; ++i) v[i] = z[i] = (mpcg_real)urand();
    mpcg_ric_solve(&ric, z, MPCG_N - 1);
    for (i = 0; i < nz; ++i) {
        r = -(double)v[i];
        for (k = 0; k < nz; ++k) r += h[nz * i + k] * (double)z[k];
        worst = fabs(r) > worst ? fabs(r) : worst;
        zmax = fabs((double)z[i]) > zmax ? fabs((double)z[i]) : zmax;
    }
    for (i = 0; i < nz; ++i) zl[i] = z[i] = (mpcg_real)((foot[i / 3] / 4 <= s) ? v[i] : 0.0);
    mpcg_ric_solve(&ric, z, MPCG_N - 1);
    mpcg_ric_solve(&ric, zl, s);
    *last_diff = rel_diff(zl, z, nz);
    return worst / (max_abs(h, nz * nz) * zmax);
}

static mpcg_ric rred, rfull;
static mpcg_real rows[MPCG_N * MPCG_RIC_NU_MAX * MPCG_RIC_NX];
static mpcg_ric_bnz rnz[MPCG_N * MPCG_RIC_NU_MAX];
static mpcg_real pst[MPCG_N * MPCG_RIC_NX * MPCG_RIC_NX], pst2[MPCG_N * MPCG_RIC_NX * MPCG_RIC_NX];
static double tb[4 * MPCG_N][9];  /* per foot: orthonormal columns, T(a, j) at 3 a + j */
static int dof[4 * MPCG_N];

/* A random orthonormal basis of d columns (Gram-Schmidt of random vectors) for foot f. */
static void make_basis(int f, int d)
{
    int j, l, a;
    dof[f] = d;
    for (j = 0; j < d; ++j) {
        double v[3], nn;
        for (a = 0; a < 3; ++a) v[a] = urand();
        for (l = 0; l < j; ++l) {
            const double dd = v[0] * tb[f][l] + v[1] * tb[f][3 + l] + v[2] * tb[f][6 + l];
            for (a = 0; a < 3; ++a) v[a] -= dd * tb[f][3 * a + l];
        }
        nn = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        for (a = 0; a < 3; ++a) tb[f][3 * a + j] = v[a] / nn;
    }
}

/* The rows T_f^T B_f^T of every foot into its slots (3 p + j, p its place in its stage),
 * with boff, nu and the non-zero lists; then mpcg_ric_setup_rows on r. */
static int load_rows(mpcg_ric *r, const int *foot, int m, unsigned char *boff)
{
    int nu[MPCG_N], f, j, i, a, t;
    for (t = 0; t < MPCG_N; ++t) nu[t] = 0;
    for (f = 0; f < m; ++f) {
        const int st = foot[f] / 4, slot0 = 3 * (f - ric.off[st] / 3);
        for (j = 0; j < dof[f]; ++j) {
            const int row = MPCG_RIC_NU_MAX * st + slot0 + j;
            unsigned char *nz = rnz[row];
            int cnt = 0;
            for (i = 0; i < NP; ++i) {
                double sum = 0.0;
                for (a = 0; a < 3; ++a) sum += tb[f][3 * a + j] * b_d[NS * (3 * (foot[f] % 4) + a) + i];
                rows[MPCG_RIC_NX * row + i] = (mpcg_real)sum;
                if (rows[MPCG_RIC_NX * row + i] != (mpcg_real)0) nz[++cnt] = (unsigned char)i;
            }
            nz[0] = (unsigned char)cnt;
            boff[MPCG_RIC_NU_MAX * st + nu[st]++] = (unsigned char)(MPCG_RIC_NX * (slot0 + j));
        }
    }
    return mpcg_ric_setup_rows(r, &ric, nu, boff, rows, rnz[0]);
}

/* |T^T H T y - v| / (|H| |y|) for y = (T^T H T)^-1 v, v random (T^T H T from the dense H). */
static double check_restricted(int m, int ny)
{
    static double tht[NZ * NZ], tfull[NZ * NZ];
    mpcg_real v[NZ], y[NZ];
    double worst = 0.0, ymax = 0.0;
    int f, j, a, i, k, col = 0;
    const int nz = 3 * m;
    for (i = 0; i < nz * ny; ++i) tfull[i] = 0.0;
    for (f = 0; f < m; ++f) {
        for (j = 0; j < dof[f]; ++j, ++col) {
            for (a = 0; a < 3; ++a) tfull[ny * (3 * f + a) + col] = tb[f][3 * a + j];
        }
    }
    for (i = 0; i < ny; ++i) {
        for (k = 0; k < ny; ++k) {
            double sum = 0.0;
            int r1, r2;
            for (r1 = 0; r1 < nz; ++r1) {
                if (tfull[ny * r1 + i] == 0.0) continue;
                for (r2 = 0; r2 < nz; ++r2) sum += tfull[ny * r1 + i] * h[nz * r1 + r2] * tfull[ny * r2 + k];
            }
            tht[ny * i + k] = sum;
        }
    }
    for (i = 0; i < ny; ++i) v[i] = y[i] = (mpcg_real)urand();
    mpcg_ric_solve(&rred, y, MPCG_N - 1);
    for (i = 0; i < ny; ++i) {
        double r = -(double)v[i];
        for (k = 0; k < ny; ++k) r += tht[ny * i + k] * (double)y[k];
        worst = fabs(r) > worst ? fabs(r) : worst;
        ymax = fabs((double)y[i]) > ymax ? fabs((double)y[i]) : ymax;
    }
    return worst / (max_abs(h, nz * nz) * (ymax > 0.0 ? ymax : 1.0));
}

/* The states of the restricted solve's forward sweep (mpcg_ric_solve_fwd_states) against
 * those of its inputs z = T y in the full problem (mpcg_ric_multiply_fwd), and H (a + z)
 * from the states of a plus those of the sweep (mpcg_ric_multiply_adj) against
 * mpcg_ric_multiply; relative to the largest state / entry. */
static double check_states(int m)
{
    static mpcg_real xs[(MPCG_N + 1) * MPCG_RIC_NX];
    mpcg_real y[NZ], z[NZ], a[NZ], az[NZ], h1[NZ], h2[NZ];
    double worst = 0.0, xmax;
    int f, j, i, ny = 0, col;
    const int nz = 3 * m;
    for (f = 0; f < m; ++f) ny += dof[f];
    for (i = 0; i < ny; ++i) y[i] = (mpcg_real)urand();
    for (i = 0; i < (MPCG_N + 1) * MPCG_RIC_NX; ++i) xs[i] = 0;
    mpcg_ric_solve_back(&rred, y, MPCG_N - 1);
    mpcg_ric_solve_fwd_states(&rred, y, xs);
    for (f = 0, col = 0; f < m; ++f) { /* z = T y */
        for (i = 0; i < 3; ++i) {
            double s = 0.0;
            for (j = 0; j < dof[f]; ++j) s += tb[f][3 * i + j] * (double)y[col + j];
            z[3 * f + i] = (mpcg_real)s;
        }
        col += dof[f];
    }
    mpcg_ric_multiply_fwd(&ric, z);
    xmax = 0.0;
    for (i = MPCG_RIC_NX; i < (MPCG_N + 1) * MPCG_RIC_NX; ++i) {
        xmax = fabs((double)ric.x[i]) > xmax ? fabs((double)ric.x[i]) : xmax;
    }
    for (i = MPCG_RIC_NX; i < (MPCG_N + 1) * MPCG_RIC_NX; ++i) {
        const double d = fabs((double)xs[i] - (double)ric.x[i]) / (xmax > 0.0 ? xmax : 1.0);
        worst = d > worst ? d : worst;
    }
    for (i = 0; i < nz; ++i) {
        a[i] = (mpcg_real)urand();
        az[i] = a[i] + z[i];
    }
    mpcg_ric_multiply(&ric, az, h1);
    mpcg_ric_multiply_fwd(&ric, a);
    for (i = MPCG_RIC_NX; i < (MPCG_N + 1) * MPCG_RIC_NX; ++i) ric.x[i] += xs[i];
    mpcg_ric_multiply_adj(&ric, az, h2);
    xmax = 0.0;
    for (i = 0; i < nz; ++i) xmax = fabs((double)h1[i]) > xmax ? fabs((double)h1[i]) : xmax;
    for (i = 0; i < nz; ++i) {
        const double d = fabs((double)h1[i] - (double)h2[i]) / (xmax > 0.0 ? xmax : 1.0);
        worst = d > worst ? d : worst;
    }
    return worst;
}

/* The restricted Hessian of random bases; then the feet of stages 0..s get new bases and a
 * refactorisation from s must equal a full one exactly (solutions compared bit for bit).
 * Returns the residual of check_restricted, or -1 on a failure; *states: check_states. */
static double check_rows(const int *foot, int m, double *states)
{
    static unsigned char boff[MPCG_N * MPCG_RIC_NU_MAX], boff2[MPCG_N * MPCG_RIC_NU_MAX];
    mpcg_real y1[NZ], y2[NZ];
    int f, i, ny = 0, s;
    double res;
    for (f = 0; f < m; ++f) {
        make_basis(f, (int)((urand() + 1.0) * 2.0)); /* 0..3 columns */
        ny += dof[f];
    }
    if (load_rows(&rred, foot, m, boff) != 0 || mpcg_ric_refactor(&rred, MPCG_N - 1, pst) != 0) return -1.0;
    res = check_restricted(m, ny);
    *states = check_states(m);
    s = foot[0] / 4; /* change every foot of the first stance stage */
    for (f = 0, ny = 0; f < m; ++f) {
        if (foot[f] / 4 == s) make_basis(f, (int)((urand() + 1.0) * 2.0));
        ny += dof[f];
    }
    if (load_rows(&rred, foot, m, boff) != 0 || mpcg_ric_refactor(&rred, s, pst) != 0) return -1.0;
    if (load_rows(&rfull, foot, m, boff2) != 0 || mpcg_ric_refactor(&rfull, MPCG_N - 1, pst2) != 0) return -1.0;
    for (i = 0; i < ny; ++i) y1[i] = y2[i] = (mpcg_real)urand();
    mpcg_ric_solve(&rred, y1, MPCG_N - 1);
    mpcg_ric_solve(&rfull, y2, MPCG_N - 1);
    for (i = 0; i < ny; ++i) {
        if (y1[i] != y2[i]) return -1.0;
    }
    return res;
}

int main(void)
{
    int c, fails = 0;
    for (c = 0; c < 40; ++c) {
        const int dense_f = c % 2;
        const double alpha = (c % 4 < 2) ? 1e-3 : 4e-5;
        int foot[4 * MPCG_N], m;
        double em, es, el, er, ex = -1.0;
        make_model(dense_f, 0.026 + 0.01 * urand());
        m = make_feet(foot);
        if (mpcg_ric_setup(&ric, a_d, b_d, q, alpha, foot, m) != 0 || ric.fblock != !dense_f) {
            printf("case %d: setup failed or F's structure misread (fblock %d)\n", c, ric.fblock);
            ++fails;
            continue;
        }
        dense_h(foot, m, alpha);
        em = check_multiply(3 * m);
        if (mpcg_ric_factor(&ric) != 0) {
            printf("case %d: factor failed\n", c);
            ++fails;
            continue;
        }
        es = check_solve(foot, m, &el);
        er = check_rows(foot, m, &ex);
        printf("case %2d: %s F, m = %2d, multiply %.1e, solve residual %.1e, last shortcut %.1e, "
               "restricted residual %.1e, restricted states %.1e%s\n", c, dense_f ? "dense" : "block",
               m, em, es, el, er, ex, er < 0.0 ? " (setup, refactor or partial refactor failed)" : "");
        printf("case %2d digest %a %a %a %a %a\n", c, em, es, el, er, ex); /* the bits, for build-to-build checks */
        if (!(em <= TOL && es <= TOL * 100 && el <= TOL * 100 && er >= 0.0 && er <= TOL * 100
              && ex >= 0.0 && ex <= TOL * 100)) ++fails;
    }
    printf("%s (%d failed)\n", fails ? "FAILED" : "ok", fails);
    return fails != 0;
}
