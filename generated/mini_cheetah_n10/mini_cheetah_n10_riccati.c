#include "mini_cheetah_n10_internal.h"
/**
 * @file mini_cheetah_n10_riccati.c
 * @brief Stage-wise (Riccati) factorisation of the reduced MPC Hessian (see
 * mini_cheetah_n10_internal.h).
 */

#include <math.h>

#ifdef MINI_CHEETAH_N10_USE_FLOAT
#define MINI_CHEETAH_N10_RIC_SQRT(x) sqrtf(x)
#else
#define MINI_CHEETAH_N10_RIC_SQRT(x) sqrt(x)
#endif
#define NX MINI_CHEETAH_N10_RIC_NX
#define NXS MINI_CHEETAH_N10_NX /* rows of the generated a_d / b_d (12 states + gravity) */

/* The 12 states split as [first-order (roll, pitch, yaw, p) | their rates (w, v)]:
 * A = [I F; 0 I] with F = dt [R_z^T 0; 0 I] (6 x 6), exactly, for both discretisations
 * (A_c^2 vanishes on the physical states; codegen checks the structure of A_d). */
#define NH MINI_CHEETAH_N10_RIC_NF
/* F (row-major, NH x NH): entry (i, c) at NH i + c. The generated models have
 * F = dt diag(R, I) with R 3 x 3 (structural zeros, exact 0 values): then r->fblock = 1 and
 * the products with F below skip the zero blocks. Skipping a term 0 x (x finite) does not
 * change a sum, and the remaining terms are added in the same order, so both paths give
 * the same bits; the dense path serves any other F. */
#define NB 3                       /* the 3 x 3 blocks of F */
#define RIC_FD(f, i) ((f)[(NH + 1) * (i)]) /* F(i, i) */

/* acc[0..11] += a x[0..11] (or 0..5), written out with constant indices so that the
 * accumulator stays in registers (scalar replacement) and GCC's SLP vectoriser pairs
 * the statements even at -O2; a loop over c would keep acc in memory. */
#define RIC_AXPY6(acc, a, x)                                                              \
    do {                                                                                 \
        const mini_cheetah_n10_real a_ = (a); \
        const mini_cheetah_n10_real *x_ = (x); \
        (acc)[0] += a_ * x_[0]; (acc)[1] += a_ * x_[1];                                  \
        (acc)[2] += a_ * x_[2]; (acc)[3] += a_ * x_[3];                                  \
        (acc)[4] += a_ * x_[4]; (acc)[5] += a_ * x_[5];                                  \
    } while (0)
/* acc[0..2] += a x[0..2]. */
#define RIC_AXPY3(acc, a, x)                                                              \
    do {                                                                                 \
        const mini_cheetah_n10_real a3_ = (a); \
        const mini_cheetah_n10_real *x3_ = (x); \
        (acc)[0] += a3_ * x3_[0]; (acc)[1] += a3_ * x3_[1]; (acc)[2] += a3_ * x3_[2];     \
    } while (0)
/* x[0..11] . y[0..11] with four independent partial sums (short dependency chains). */
static mini_cheetah_n10_real ric_dot12(const mini_cheetah_n10_real *x,
                                       const mini_cheetah_n10_real *y)
{
    const mini_cheetah_n10_real s0 = x[0] * y[0] + x[4] * y[4] + x[8] * y[8];
    const mini_cheetah_n10_real s1 = x[1] * y[1] + x[5] * y[5] + x[9] * y[9];
    const mini_cheetah_n10_real s2 = x[2] * y[2] + x[6] * y[6] + x[10] * y[10];
    const mini_cheetah_n10_real s3 = x[3] * y[3] + x[7] * y[7] + x[11] * y[11];
    return (s0 + s1) + (s2 + s3);
}
#define RIC_AXPY12(acc, a, x)                                                             \
    do {                                                                                 \
        RIC_AXPY6(acc, a, x);                                                            \
        RIC_AXPY6((acc) + 6, a, (x) + 6);                                                \
    } while (0)
/* L_t packed by rows: entry (j, e), e <= j. */
#define RIC_L(j, e) ((j) * ((j) + 1) / 2 + (e))

/* B^T of every leg for stage t's foot set; row j of B_t^T is at ric_bt(r, t) + boff[t][j]. */
static const mini_cheetah_n10_real *ric_bt(const mini_cheetah_n10_ric *r, int t)
{
    return r->bt[MINI_CHEETAH_N10_N_FEET_SETS == 1 ? 0 : t];
}

/* b[j] = row j of B_t^T (the input j of stage t), j < nu_t. */
static void ric_rows(const mini_cheetah_n10_ric *r, int t, const mini_cheetah_n10_real **b)
{
    const mini_cheetah_n10_real *bt = ric_bt(r, t);
    int j;
    for (j = 0; j < r->nu[t]; ++j) {
        b[j] = bt + r->boff[t][j];
    }
}

/* 1 if F = diag(F1, D), F1 3 x 3 and D diagonal, exactly (all other entries are 0). */
static int ric_f_is_block(const mini_cheetah_n10_real *f)
{
    int i, c;
    for (i = 0; i < NH; ++i) {
        for (c = 0; c < NH; ++c) {
            if (!((i < NB && c < NB) || i == c) && f[NH * i + c] != (mini_cheetah_n10_real)0) {
                return 0;
            }
        }
    }
    return 1;
}

int mini_cheetah_n10_ric_setup(mini_cheetah_n10_ric *r, const double *a_d, const double *b_d,
                               const double *q,
                   double alpha, const int *foot, int m)
{
    const int n = MINI_CHEETAH_N10_N;
    int t, i, c, f;

    r->factored = 0;
    r->n = n;
    r->m = 0;
    if (m < 0 || m > MINI_CHEETAH_N10_NFEET_MAX) {
        return -1;
    }
    for (f = 0; f < m; ++f) { /* ascending, in range: at most 4 feet a stage */
        if (foot[f] < 0 || foot[f] >= 4 * n || (f > 0 && foot[f] <= foot[f - 1])) {
            return -1;
        }
    }

    r->m = m;
    r->alpha2 = (mini_cheetah_n10_real)(2.0 * alpha);
    for (i = 0; i < NX; ++i) {
        r->q2[i] = (mini_cheetah_n10_real)(2.0 * q[i]);
    }
    for (i = 0; i < NH; ++i) {
        for (c = 0; c < NH; ++c) {
            r->f[NH * i + c] = (mini_cheetah_n10_real)a_d[NXS * (NH + c) + i];
        }
    }
    r->fblock = ric_f_is_block(r->f);
    /* Stages and offsets from the stance list. */
    for (t = 0; t < n; ++t) {
        r->nu[t] = 0;
    }
    for (f = 0; f < m; ++f) {
        r->fstage[f] = foot[f] / 4;
        r->nu[foot[f] / 4] += 3;
    }
    r->off[0] = 0;
    for (t = 0; t < n; ++t) {
        r->off[t + 1] = r->off[t] + r->nu[t];
    }
    /* B^T of every leg per foot set, and which row each stance input reads. */
    for (t = 0; t < MINI_CHEETAH_N10_N_FEET_SETS; ++t) {
        for (c = 0; c < MINI_CHEETAH_N10_RIC_NU_MAX; ++c) {
            const double *col = b_d + NXS * (12 * t + c);
            for (i = 0; i < NX; ++i) {
                r->bt[t][NX * c + i] = (mini_cheetah_n10_real)col[i];
            }
        }
    }
    for (f = 0; f < m; ++f) {
        const int st = foot[f] / 4, leg = foot[f] % 4;
        const int j0 = 3 * f - r->off[st];
        int axis;
        for (axis = 0; axis < 3; ++axis) {
            r->boff[st][j0 + axis] = (unsigned char)(NX * (3 * leg + axis));
        }
    }
    return 0;
}

/* P = 2 Q: the terminal cost-to-go P_N (full symmetric). */
static void ric_terminal_cost(const mini_cheetah_n10_ric *r, mini_cheetah_n10_real *P)
{
    int i;
    for (i = 0; i < NX * NX; ++i) {
        P[i] = 0;
    }
    for (i = 0; i < NX; ++i) {
        P[NX * i + i] = r->q2[i];
    }
}

/* bp = B_j^T P (P symmetric): row j of B^T P. */
static void ric_bp_row(const mini_cheetah_n10_real *bj, const mini_cheetah_n10_real *P,
                       mini_cheetah_n10_real *bp)
{
    int i, c;
    for (c = 0; c < NX; ++c) {
        bp[c] = 0;
    }
    for (i = 0; i < NX; ++i) {
        RIC_AXPY12(bp, bj[i], P + NX * i);
    }
}

/* Row j (columns 0..j) of the Cholesky factor L of the stage Gram matrix G = 2 alpha I + B^T P B,
 * with 1 / L_jj in ld[j], from bp = B_j^T P; -1 if the pivot is <= 0, inf or NaN. */
static int ric_gram_row(mini_cheetah_n10_real alpha2, const mini_cheetah_n10_real *const *b,
                        const mini_cheetah_n10_real *bp, int j,
                        mini_cheetah_n10_real *l, mini_cheetah_n10_real *ld)
{
    mini_cheetah_n10_real *lj = l + RIC_L(j, 0);
    int c, e;
    for (c = 0; c <= j; ++c) {
        const mini_cheetah_n10_real *lc = l + RIC_L(c, 0);
        mini_cheetah_n10_real s = ric_dot12(bp,
                                            b[c]) + ((j == c) ? alpha2 : (mini_cheetah_n10_real)0);
        for (e = 0; e < c; ++e) {
            s -= lj[e] * lc[e];
        }
        if (j == c) {
            /* <= 0, inf or NaN
             * */
            if (!(s > (mini_cheetah_n10_real)0)
                || !(s - s == (mini_cheetah_n10_real)0)) {
                return -1;
            }
            ld[j] = (mini_cheetah_n10_real)1 / MINI_CHEETAH_N10_RIC_SQRT(s);
            lj[j] = s * ld[j];
        } else {
            lj[c] = s * ld[c];
        }
    }
    return 0;
}

/* Row j of the gain K = L^-1 B^T P A: K_j = (bp A - sum_{e<j} L_je K_e) / L_jj, where
 * bp A = [bp1, bp1 F + bp2]; lj is row j of L, ldj = 1 / L_jj. */
static void ric_gain_row(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *bp,
                         const mini_cheetah_n10_real *lj,
                         mini_cheetah_n10_real ldj, int j, mini_cheetah_n10_real *kt)
{
    const mini_cheetah_n10_real *f = r->f;
    mini_cheetah_n10_real mk[NX];
    int i, c, e;
    for (c = 0; c < NH; ++c) {
        mk[c] = bp[c];
        mk[NH + c] = bp[NH + c];
    }
    if (r->fblock) {
        for (i = 0; i < NB; ++i) {
            RIC_AXPY3(mk + NH, bp[i], f + NH * i);
        }
        for (i = NB; i < NH; ++i) {
            mk[NH + i] += bp[i] * RIC_FD(f, i);
        }
    } else {
        for (i = 0; i < NH; ++i) {
            RIC_AXPY6(mk + NH, bp[i], f + NH * i);
        }
    }
    for (e = 0; e < j; ++e) {
        RIC_AXPY12(mk, -lj[e], kt + NX * e);
    }
    for (c = 0; c < NX; ++c) {
        kt[NX * j + c] = mk[c] * ldj;
    }
}

/* Stage t from P = P_{t+1}: L_t, 1 / diag(L_t) and the gain K_t, row by row; -1 if G_t is
 * not positive definite. */
static int ric_stage_factor(mini_cheetah_n10_ric *r, int t, const mini_cheetah_n10_real *P)
{
    const int nu = r->nu[t];
    const mini_cheetah_n10_real *b[MINI_CHEETAH_N10_RIC_NU_MAX];
    mini_cheetah_n10_real *l = r->l[t], *kt = r->k[t], *ld = r->ldinv[t];
    int j;
    ric_rows(r, t, b);
    for (j = 0; j < nu; ++j) {
        mini_cheetah_n10_real bp[NX];
        ric_bp_row(b[j], P, bp);
        if (ric_gram_row(r->alpha2, b, bp, j, l, ld) != 0) {
            return -1;
        }
        ric_gain_row(r, bp, l + RIC_L(j, 0), ld[j], j, kt);
    }
    return 0;
}

/* n12 = (A^T P A)_12 = P11 F + P12. */
static void ric_atpa_12(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *P,
                        mini_cheetah_n10_real *n12)
{
    int i, c, e;
    for (i = 0; i < NH; ++i) {
        mini_cheetah_n10_real acc[NH];
        for (c = 0; c < NH; ++c) {
            acc[c] = P[NX * i + NH + c];
        }
        if (r->fblock) {
            for (e = 0; e < NB; ++e) {
                RIC_AXPY3(acc, P[NX * i + e], r->f + NH * e);
            }
            for (e = NB; e < NH; ++e) {
                acc[e] += P[NX * i + e] * RIC_FD(r->f, e);
            }
        } else {
            for (e = 0; e < NH; ++e) {
                RIC_AXPY6(acc, P[NX * i + e], r->f + NH * e);
            }
        }
        for (c = 0; c < NH; ++c) {
            n12[NH * i + c] = acc[c];
        }
    }
}

/* acc += row i of F^T n12 + P21 F for a block-diagonal F (pi = row 6 + i of P, so P21(i, e)
 * = pi[e]): the dense sum's terms that are not 0 x, in its order (e ascending, the F^T n12
 * term before the P21 F term). */
static void ric_atpa_22_blk(const mini_cheetah_n10_real *f, const mini_cheetah_n10_real *pi,
                            const mini_cheetah_n10_real *n12, int i,
                            mini_cheetah_n10_real *acc)
{
    int e, c;
    if (i < NB) {
        for (e = 0; e < NB; ++e) {
            const mini_cheetah_n10_real fei = f[NH * e + i];
            RIC_AXPY3(acc, fei, n12 + NH * e);
            RIC_AXPY3(acc, pi[e], f + NH * e);
            RIC_AXPY3(acc + NB, fei, n12 + NH * e + NB);
        }
        for (c = NB; c < NH; ++c) {
            acc[c] += pi[c] * RIC_FD(f, c);
        }
    } else {
        const mini_cheetah_n10_real fii = RIC_FD(f, i);
        for (e = 0; e < NB; ++e) {
            RIC_AXPY3(acc, pi[e], f + NH * e);
        }
        RIC_AXPY3(acc, fii, n12 + NH * i);
        for (c = NB; c < NH; ++c) { /* F^T n12 at e = i, P21 F at e = c */
            if (c < i) {
                acc[c] += pi[c] * RIC_FD(f, c);
                acc[c] += fii * n12[NH * i + c];
            } else {
                acc[c] += fii * n12[NH * i + c];
                acc[c] += pi[c] * RIC_FD(f, c);
            }
        }
    }
}

/* n22 = (A^T P A)_22 = F^T n12 + P21 F + P22. */
static void ric_atpa_22(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *P,
                        const mini_cheetah_n10_real *n12, mini_cheetah_n10_real *n22)
{
    int i, c, e;
    for (i = 0; i < NH; ++i) {
        const mini_cheetah_n10_real *pi = P + NX * (NH + i);
        mini_cheetah_n10_real acc[NH];
        for (c = 0; c < NH; ++c) {
            acc[c] = pi[NH + c];
        }
        if (r->fblock) {
            ric_atpa_22_blk(r->f, pi, n12, i, acc);
        } else {
            for (e = 0; e < NH; ++e) {
                RIC_AXPY6(acc, r->f[NH * e + i], n12 + NH * e); /* F^T (i, e) */
                RIC_AXPY6(acc, pi[e], r->f + NH * e);           /* P21 (i, e) */
            }
        }
        for (c = 0; c < NH; ++c) {
            n22[NH * i + c] = acc[c];
        }
    }
}

/* P <- A^T P A with A = [I F; 0 I]: _11 = P11 (unchanged), _12 = P11 F + P12 (mirrored to _21),
 * _22 = F^T (P11 F + P12) + P21 F + P22 (its rounding symmetrised). */
static void ric_atpa(const mini_cheetah_n10_ric *r, mini_cheetah_n10_real *P)
{
    mini_cheetah_n10_real n12[NH * NH], n22[NH * NH];
    int i, c;
    ric_atpa_12(r, P, n12);
    ric_atpa_22(r, P, n12, n22);
    for (i = 0; i < NH; ++i) {
        for (c = 0; c < NH; ++c) {
            P[NX * i + NH + c] = n12[NH * i + c];
            P[NX * (NH + c) + i] = n12[NH * i + c];
            P[NX * (NH + i) + NH + c] = (mini_cheetah_n10_real)0.5
                * (n22[NH * i + c] + n22[NH * c + i]);
        }
    }
}

/* Cost-to-go update P <- P - K_t^T K_t + 2 Q (P = A^T P_{t+1} A on entry, P_t on return):
 * upper triangle only (row i from column i; rows 6..11 from column 6), then mirrored. */
static void ric_cost_to_go(const mini_cheetah_n10_ric *r, int t, mini_cheetah_n10_real *P)
{
    const int nu = r->nu[t];
    const mini_cheetah_n10_real *kt = r->k[t];
    int i, j, c;
    for (i = 0; i < NX; ++i) {
        const int c0 = (i < NH) ? 0 : NH;
        mini_cheetah_n10_real acc[NX];
        for (c = c0; c < NX; ++c) {
            acc[c] = P[NX * i + c];
        }
        if (i < NH) {
            for (j = 0; j < nu; ++j) {
                RIC_AXPY12(acc, -kt[NX * j + i], kt + NX * j);
            }
        } else {
            for (j = 0; j < nu; ++j) {
                RIC_AXPY6(acc + NH, -kt[NX * j + i], kt + NX * j + NH);
            }
        }
        acc[i] += r->q2[i];
        for (c = i; c < NX; ++c) {
            P[NX * i + c] = acc[c];
            P[NX * c + i] = acc[c];
        }
    }
}

int mini_cheetah_n10_ric_factor(mini_cheetah_n10_ric *r)
{
    const int n = r->n;
    mini_cheetah_n10_real P[NX * NX]; /* P_{t+1}, full symmetric; local, so it aliases nothing */
    int t;
    r->factored = 0;
    ric_terminal_cost(r, P);
    for (t = n - 1; t >= 0; --t) {
        if (ric_stage_factor(r, t, P) != 0) {
            return -1;
        }
        if (t == 0) {
            break;
        }
        ric_atpa(r, P);
        ric_cost_to_go(r, t, P);
    }
    r->factored = 1;
    return 0;
}

/* y = A x = [x1 + F x2; x2]. */
static void ric_ax(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *x,
                   mini_cheetah_n10_real *y)
{
    int i, c;
    if (r->fblock) {
        const mini_cheetah_n10_real *f = r->f;
        for (i = 0; i < NB; ++i) {
            y[i] = x[i] + f[NH * i] * x[NH] + f[NH * i + 1] * x[NH + 1] + f[NH * i + 2] * x[NH + 2];
            y[NB + i] = x[NB + i] + RIC_FD(f, NB + i) * x[NH + NB + i];
        }
        for (i = NH; i < NX; ++i) {
            y[i] = x[i];
        }
        return;
    }
    for (i = 0; i < NH; ++i) {
        const mini_cheetah_n10_real *fi = r->f + NH * i;
        mini_cheetah_n10_real s = x[i];
        for (c = 0; c < NH; ++c) {
            s += fi[c] * x[NH + c];
        }
        y[i] = s;
        y[NH + i] = x[NH + i];
    }
}

/* y = A^T x = [x1; F^T x1 + x2]. */
static void ric_atx(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *x,
                    mini_cheetah_n10_real *y)
{
    int i, c;
    for (c = 0; c < NH; ++c) {
        y[c] = x[c];
        y[NH + c] = x[NH + c];
    }
    if (r->fblock) {
        const mini_cheetah_n10_real *f = r->f;
        for (c = 0; c < NB; ++c) {
            y[NH + c] = y[NH + c] + f[c] * x[0] + f[NH + c] * x[1] + f[2 * NH + c] * x[2];
            y[NH + NB + c] += RIC_FD(f, NB + c) * x[NB + c];
        }
        return;
    }
    for (i = 0; i < NH; ++i) {
        const mini_cheetah_n10_real *fi = r->f + NH * i;
        const mini_cheetah_n10_real xi = x[i];
        for (c = 0; c < NH; ++c) {
            y[NH + c] += fi[c] * xi;
        }
    }
}
void mini_cheetah_n10_ric_solve(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v, int last)
{
    mini_cheetah_n10_real p[NX], pn[NX], x[NX], xn[NX];
    int t, i, j, e;
    if (last >= r->n) {
        last = r->n - 1;
    }
    for (i = 0; i < NX; ++i) {
        p[i] = 0;
        x[i] = 0;
    }
    /* Backward: y_t = L_t^-1 (B_t^T p_{t+1} - v_t) into v_t; p_t = A^T p_{t+1} - K_t^T y_t. */
    for (t = last; t >= 0; --t) {
        const int nu = r->nu[t];
        const mini_cheetah_n10_real *l = r->l[t], *ld = r->ldinv[t], *kt = r->k[t],
            *bt = ric_bt(r, t);
        const unsigned char *bo = r->boff[t];
        mini_cheetah_n10_real *vt = v + r->off[t];
        for (j = 0; j < nu; ++j) {
            const mini_cheetah_n10_real *lj = l + RIC_L(j, 0);
            mini_cheetah_n10_real s = ric_dot12(bt + bo[j], p) - vt[j];
            for (e = 0; e < j; ++e) {
                s -= lj[e] * vt[e];
            }
            vt[j] = s * ld[j];
        }
        if (t == 0) {
            break;
        }
        ric_atx(r, p, pn);
        for (j = 0; j < nu; ++j) {
            RIC_AXPY12(pn, -vt[j], kt + NX * j);
        }
        for (i = 0; i < NX; ++i) {
            p[i] = pn[i];
        }
    }
    /* Forward: u_t = -L_t^-T (K_t x_t + y_t); x_{t+1} = A x_t + B_t u_t. */
    for (t = 0; t < r->n; ++t) {
        const int nu = r->nu[t];
        const mini_cheetah_n10_real *l = r->l[t], *ld = r->ldinv[t], *kt = r->k[t],
            *bt = ric_bt(r, t);
        const unsigned char *bo = r->boff[t];
        mini_cheetah_n10_real *vt = v + r->off[t];
        if (nu > 0) {
            for (j = 0; j < nu; ++j) { /* stages after `last` hold y = 0 already */
                vt[j] += ric_dot12(kt + NX * j, x);
            }
            for (j = nu - 1; j >= 0; --j) {
                mini_cheetah_n10_real s = vt[j];
                int le = RIC_L(j + 1, j); /* L(e, j), e = j + 1 ...: steps of e + 1 */
                for (e = j + 1; e < nu; ++e) {
                    s -= l[le] * vt[e];
                    le += e + 1;
                }
                vt[j] = s * ld[j];
            }
            for (j = 0; j < nu; ++j) {
                vt[j] = -vt[j];
            }
        }
        if (t == r->n - 1) {
            break;
        }
        ric_ax(r, x, xn);
        for (j = 0; j < nu; ++j) {
            RIC_AXPY12(xn, vt[j], bt + bo[j]);
        }
        for (i = 0; i < NX; ++i) {
            x[i] = xn[i];
        }
    }
}

void mini_cheetah_n10_ric_multiply(mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *z,
                                   mini_cheetah_n10_real *out)
{
    const int n = r->n;
    mini_cheetah_n10_real lam[NX], ln[NX];
    int t, i, j;
    /* Forward: x_{t+1} = A x_t + B_t z_t, x_0 = 0. */
    for (i = 0; i < NX; ++i) {
        r->x[i] = 0;
    }
    for (t = 0; t < n; ++t) {
        const mini_cheetah_n10_real *zt = z + r->off[t], *bt = ric_bt(r, t);
        const unsigned char *bo = r->boff[t];
        mini_cheetah_n10_real *xn = r->x + NX * (t + 1);
        ric_ax(r, r->x + NX * t, xn);
        for (j = 0; j < r->nu[t]; ++j) {
            RIC_AXPY12(xn, zt[j], bt + bo[j]);
        }
    }
    /* Backward (adjoint): lam_{t+1} = 2 Q x_{t+1} + A^T lam_{t+2};
     * out_t = 2 alpha z_t + B_t^T lam_{t+1}. */
    for (i = 0; i < NX; ++i) {
        lam[i] = r->q2[i] * r->x[NX * n + i];
    }
    for (t = n - 1; t >= 0; --t) {
        const mini_cheetah_n10_real *zt = z + r->off[t], *bt = ric_bt(r, t);
        const unsigned char *bo = r->boff[t];
        mini_cheetah_n10_real *ot = out + r->off[t];
        for (j = 0; j < r->nu[t]; ++j) {
            ot[j] = r->alpha2 * zt[j] + ric_dot12(bt + bo[j], lam);
        }
        if (t == 0) {
            break;
        }
        ric_atx(r, lam, ln);
        for (i = 0; i < NX; ++i) {
            lam[i] = ln[i] + r->q2[i] * r->x[NX * t + i];
        }
    }
}

int mini_cheetah_n10_ric_finite(const mini_cheetah_n10_ric *r)
{
    int t, i;
    mini_cheetah_n10_real acc = r->alpha2 - r->alpha2;
    for (i = 0; i < NX; ++i) {
        acc += r->q2[i] - r->q2[i];
    }
    for (i = 0; i < NH * NH; ++i) {
        acc += r->f[i] - r->f[i];
    }
    for (t = 0; t < MINI_CHEETAH_N10_N_FEET_SETS; ++t) {
        for (i = 0; i < MINI_CHEETAH_N10_RIC_NU_MAX * NX; ++i) {
            acc += r->bt[t][i] - r->bt[t][i];
        }
    }
    return acc == (mini_cheetah_n10_real)0; /* x - x is NaN exactly when x is not finite */
}
