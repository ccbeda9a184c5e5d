#include "mini_cheetah_n10_internal.h"
/**
 * @file mini_cheetah_n10_riccati.c
 * @brief Stage-wise (Riccati) factorisation of the reduced MPC Hessian (see
 * mini_cheetah_n10_internal.h).
 */

#include <math.h>
#include <string.h>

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
/* x[0..11] . y[0..11] with four independent partial sums (short dependency chains):
 * s_c = x_c y_c + x_{c+4} y_{c+4} + x_{c+8} y_{c+8}, then (s0 + s2) + (s1 + s3). With SSE2
 * (double builds) the pairs (s0, s1) and (s2, s3) are two-lane vectors, so the 12 products
 * take 6 packed multiplies (GCC does not pair these statements itself at -O2); both forms
 * round the same operations in the same order, so they give the same bits (-DMPCG_NO_SIMD
 * selects the plain form; tests/test_riccati.py compares the two). */
#if defined(__GNUC__) && defined(__SSE2__) && !defined(MINI_CHEETAH_N10_USE_FLOAT) \
    && !defined(MINI_CHEETAH_N10_NO_SIMD)
typedef double ric_v2 __attribute__((vector_size(16)));
static ric_v2 ric_load2(const mini_cheetah_n10_real *x)
{
    ric_v2 v;
    memcpy(&v, x, sizeof v);
    return v;
}
static mini_cheetah_n10_real ric_dot12(const mini_cheetah_n10_real *x,
                                       const mini_cheetah_n10_real *y)
{
    ric_v2 s01 = ric_load2(x) * ric_load2(y), s23 = ric_load2(x + 2) * ric_load2(y + 2);
    s01 += ric_load2(x + 4) * ric_load2(y + 4);
    s23 += ric_load2(x + 6) * ric_load2(y + 6);
    s01 += ric_load2(x + 8) * ric_load2(y + 8);
    s23 += ric_load2(x + 10) * ric_load2(y + 10);
    s01 += s23;
    return s01[0] + s01[1];
}
#else
static mini_cheetah_n10_real ric_dot12(const mini_cheetah_n10_real *x,
                                       const mini_cheetah_n10_real *y)
{
    const mini_cheetah_n10_real s0 = x[0] * y[0] + x[4] * y[4] + x[8] * y[8];
    const mini_cheetah_n10_real s1 = x[1] * y[1] + x[5] * y[5] + x[9] * y[9];
    const mini_cheetah_n10_real s2 = x[2] * y[2] + x[6] * y[6] + x[10] * y[10];
    const mini_cheetah_n10_real s3 = x[3] * y[3] + x[7] * y[7] + x[11] * y[11];
    return (s0 + s2) + (s1 + s3);
}
#endif
#define RIC_AXPY12(acc, a, x)                                                             \
    do {                                                                                 \
        RIC_AXPY6(acc, a, x);                                                            \
        RIC_AXPY6((acc) + 6, a, (x) + 6);                                                \
    } while (0)
/* L_t packed by rows: entry (j, e), e <= j. */
#define RIC_L(j, e) ((j) * ((j) + 1) / 2 + (e))

/* The B^T rows of stage t; row j of B_t^T is at ric_bt(r, t) + boff[t][j]. */
static const mini_cheetah_n10_real *ric_bt(const mini_cheetah_n10_ric *r, int t)
{
    return r->brow + r->bstride * t;
}

/* b[j] = row j of B_t^T (the input j of stage t), j < nu_t; nz[j] its non-zero entries. */
static void ric_rows(const mini_cheetah_n10_ric *r, int t, const mini_cheetah_n10_real **b,
                     const unsigned char **nz)
{
    const mini_cheetah_n10_real *bt = ric_bt(r, t);
    const unsigned char *nzt = r->bnzrow + r->nzstride * t;
    int j;
    for (j = 0; j < r->nu[t]; ++j) {
        b[j] = bt + r->boff[t][j];
        nz[j] = nzt + (NX + 1) * (r->boff[t][j] / NX);
    }
}

/* Row c of B^T in foot set s from column col of b_d, with its non-zero entries (B_d's
 * structural zeros are exact). */
static void ric_load_column(mini_cheetah_n10_ric *r, int s, int c, const double *col)
{
    mini_cheetah_n10_real *bt = r->bt[s] + NX * c;
    unsigned char *nz = r->bnz[s][c];
    int i, n = 0;
    MINI_CHEETAH_N10_UNROLL
    for (i = 0; i < NX; ++i) {
        bt[i] = (mini_cheetah_n10_real)col[i];
        if (bt[i] != (mini_cheetah_n10_real)0) {
            nz[++n] = (unsigned char)i;
        }
    }
    nz[0] = (unsigned char)n;
}

/* 1 if F = diag(F1, D), F1 3 x 3 and D diagonal, exactly (all other entries are 0). */
static int ric_f_is_block(const mini_cheetah_n10_real *f)
{
    int i, c;
    for (i = 0; i < NH; ++i) {
        MINI_CHEETAH_N10_UNROLL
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
    MINI_CHEETAH_N10_UNROLL
    for (i = 0; i < NX; ++i) {
        r->q2[i] = (mini_cheetah_n10_real)(2.0 * q[i]);
    }
    for (i = 0; i < NH; ++i) {
        MINI_CHEETAH_N10_UNROLL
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
            ric_load_column(r, t, c, b_d + NXS * (12 * t + c));
        }
    }
    r->brow = r->bt[0];
    r->bnzrow = r->bnz[0][0];
    /* set t or 0
     * */
    r->bstride = (MINI_CHEETAH_N10_N_FEET_SETS == 1) ? 0 : MINI_CHEETAH_N10_RIC_NU_MAX
        * NX;
    r->nzstride = (MINI_CHEETAH_N10_N_FEET_SETS == 1) ? 0 : MINI_CHEETAH_N10_RIC_NU_MAX * (NX + 1);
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

int mini_cheetah_n10_ric_setup_rows(mini_cheetah_n10_ric *r, const mini_cheetah_n10_ric *full,
                                    const int *nu,
                        const unsigned char *boff, const mini_cheetah_n10_real *rows,
                        const unsigned char *nz)
{
    int t, j, i;
    r->factored = 0;
    r->n = full->n;
    r->m = full->m;
    r->alpha2 = full->alpha2;
    r->fblock = full->fblock;
    for (i = 0; i < NX; ++i) {
        r->q2[i] = full->q2[i];
    }
    for (i = 0; i < MINI_CHEETAH_N10_RIC_F_SIZE; ++i) {
        r->f[i] = full->f[i];
    }
    r->brow = rows;
    r->bnzrow = nz;
    r->bstride = MINI_CHEETAH_N10_RIC_NU_MAX * NX;
    r->nzstride = MINI_CHEETAH_N10_RIC_NU_MAX * (NX + 1);
    r->off[0] = 0;
    for (t = 0; t < r->n; ++t) {
        if (nu[t] < 0 || nu[t] > MINI_CHEETAH_N10_RIC_NU_MAX) {
            return -1;
        }
        r->nu[t] = nu[t];
        r->off[t + 1] = r->off[t] + nu[t];
        for (j = 0; j < nu[t]; ++j) {
            r->boff[t][j] = boff[MINI_CHEETAH_N10_RIC_NU_MAX * t + j];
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
    MINI_CHEETAH_N10_UNROLL
    for (i = 0; i < NX; ++i) {
        P[NX * i + i] = r->q2[i];
    }
}

/* bp = B_j^T P (P symmetric): row j of B^T P, from the non-zero entries nz[1..nz[0]] of B_j
 * (a skipped term 0 P_i adds nothing, so the sum is the dense one's). */
static void ric_bp_row(const mini_cheetah_n10_real *bj, const unsigned char *nz,
                       const mini_cheetah_n10_real *P,
                       mini_cheetah_n10_real *bp)
{
    int k, c;
    if (nz[0] == 0) {
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NX; ++c) {
            bp[c] = 0;
        }
        return;
    }
    for (c = 0; c < NX; ++c) { /* the first term (0 + x is x) */
        bp[c] = bj[nz[1]] * P[NX * nz[1] + c];
    }
    for (k = 2; k <= nz[0]; ++k) {
        RIC_AXPY12(bp, bj[nz[k]], P + NX * nz[k]);
    }
}

/* Row j (columns 0..j) of the Cholesky factor L of the stage Gram matrix G = 2 alpha I + B^T P B,
 * with 1 / L_jj in ld[j], from bp = B_j^T P; -1 if the pivot is <= 0, inf or NaN. */
static int ric_gram_row(mini_cheetah_n10_real alpha2, const mini_cheetah_n10_real *const *b,
                        const mini_cheetah_n10_real *bp, int j,
                        mini_cheetah_n10_real *l, mini_cheetah_n10_real *ld)
{
    mini_cheetah_n10_real *lj = l + RIC_L(j, 0);
    const mini_cheetah_n10_real *lc = l; /* row c of L */
    mini_cheetah_n10_real s;
    int c, e;
    for (c = 0; c < j; ++c) {
        s = ric_dot12(bp, b[c]);
        for (e = 0; e < c; ++e) {
            s -= lj[e] * lc[e];
        }
        lj[c] = s * ld[c];
        lc += c + 1;
    }
    s = ric_dot12(bp, b[j]) + alpha2;
    for (e = 0; e < j; ++e) {
        s -= lj[e] * lj[e];
    }
    /* <= 0, inf or NaN
     * */
    if (!(s > (mini_cheetah_n10_real)0)
        || !(s - s == (mini_cheetah_n10_real)0)) {
        return -1;
    }
    ld[j] = (mini_cheetah_n10_real)1 / MINI_CHEETAH_N10_RIC_SQRT(s);
    lj[j] = s * ld[j];
    return 0;
}

/* acc[0..5] += x[0..5]^T F (row vector times F), e ascending; a block-diagonal F skips its
 * zero blocks (the same bits). */
static void ric_add_xf(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *x,
                       mini_cheetah_n10_real *acc)
{
    const mini_cheetah_n10_real *f = r->f;
    int e;
    if (r->fblock) {
        MINI_CHEETAH_N10_UNROLL
        for (e = 0; e < NB; ++e) {
            RIC_AXPY3(acc, x[e], f + NH * e);
        }
        MINI_CHEETAH_N10_UNROLL
        for (e = NB; e < NH; ++e) {
            acc[e] += x[e] * RIC_FD(f, e);
        }
    } else {
        MINI_CHEETAH_N10_UNROLL
        for (e = 0; e < NH; ++e) {
            RIC_AXPY6(acc, x[e], f + NH * e);
        }
    }
}

/* Row j of the gain K = L^-1 B^T P A: K_j = (bp A - sum_{e<j} L_je K_e) / L_jj, where
 * bp A = [bp1, bp1 F + bp2]; lj is row j of L, ldj = 1 / L_jj. */
static void ric_gain_row(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *bp,
                         const mini_cheetah_n10_real *lj,
                         mini_cheetah_n10_real ldj, int j, mini_cheetah_n10_real *kt)
{
    mini_cheetah_n10_real mk[NX];
    int c, e;
    MINI_CHEETAH_N10_UNROLL
    for (c = 0; c < NH; ++c) {
        mk[c] = bp[c];
        mk[NH + c] = bp[NH + c];
    }
    ric_add_xf(r, bp, mk + NH);
    for (e = 0; e < j; ++e) {
        RIC_AXPY12(mk, -lj[e], kt + NX * e);
    }
    MINI_CHEETAH_N10_UNROLL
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
    const unsigned char *nz[MINI_CHEETAH_N10_RIC_NU_MAX];
    mini_cheetah_n10_real *l = r->l[t], *kt = r->k[t], *ld = r->ldinv[t];
    int j;
    ric_rows(r, t, b, nz);
    for (j = 0; j < nu; ++j) {
        mini_cheetah_n10_real bp[NX];
        ric_bp_row(b[j], nz[j], P, bp);
        if (ric_gram_row(r->alpha2, b, bp, j, l, ld) != 0) {
            return -1;
        }
        if (t > 0) { /* K_0 would multiply x_0 = 0 only: not formed */
            ric_gain_row(r, bp, l + RIC_L(j, 0), ld[j], j, kt);
        }
    }
    return 0;
}

/* P12 <- (A^T P A)_12 = P11 F + P12, in place (row i reads row i of P12 only). */
static void ric_atpa_12(const mini_cheetah_n10_ric *r, mini_cheetah_n10_real *P)
{
    int i, c;
    for (i = 0; i < NH; ++i) {
        mini_cheetah_n10_real acc[NH];
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            acc[c] = P[NX * i + NH + c];
        }
        ric_add_xf(r, P + NX * i, acc);
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            P[NX * i + NH + c] = acc[c];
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
        MINI_CHEETAH_N10_UNROLL
        for (e = 0; e < NB; ++e) {
            const mini_cheetah_n10_real fei = f[NH * e + i];
            RIC_AXPY3(acc, fei, n12 + NX * e);
            RIC_AXPY3(acc, pi[e], f + NH * e);
            RIC_AXPY3(acc + NB, fei, n12 + NX * e + NB);
        }
        MINI_CHEETAH_N10_UNROLL
        for (c = NB; c < NH; ++c) {
            acc[c] += pi[c] * RIC_FD(f, c);
        }
    } else {
        const mini_cheetah_n10_real fii = RIC_FD(f, i);
        MINI_CHEETAH_N10_UNROLL
        for (e = 0; e < NB; ++e) {
            RIC_AXPY3(acc, pi[e], f + NH * e);
        }
        RIC_AXPY3(acc, fii, n12 + NX * i);
        for (c = NB; c < NH; ++c) { /* F^T n12 at e = i, P21 F at e = c */
            if (c < i) {
                acc[c] += pi[c] * RIC_FD(f, c);
                acc[c] += fii * n12[NX * i + c];
            } else {
                acc[c] += fii * n12[NX * i + c];
                acc[c] += pi[c] * RIC_FD(f, c);
            }
        }
    }
}

/* n22 = (A^T P A)_22 = F^T n12 + P21 F + P22 (n12 is P12 already updated: row e at
 * n12 + NX e; P21 still the old one). */
static void ric_atpa_22(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *P,
                        const mini_cheetah_n10_real *n12, mini_cheetah_n10_real *n22)
{
    int i, c, e;
    for (i = 0; i < NH; ++i) {
        const mini_cheetah_n10_real *pi = P + NX * (NH + i);
        mini_cheetah_n10_real acc[NH];
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            acc[c] = pi[NH + c];
        }
        if (r->fblock) {
            ric_atpa_22_blk(r->f, pi, n12, i, acc);
        } else {
            MINI_CHEETAH_N10_UNROLL
            for (e = 0; e < NH; ++e) {
                RIC_AXPY6(acc, r->f[NH * e + i], n12 + NX * e); /* F^T (i, e) */
                RIC_AXPY6(acc, pi[e], r->f + NH * e);           /* P21 (i, e) */
            }
        }
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            n22[NH * i + c] = acc[c];
        }
    }
}

/* P <- A^T P A with A = [I F; 0 I]: _11 = P11 (unchanged), _12 = P11 F + P12 (mirrored to _21),
 * _22 = F^T (P11 F + P12) + P21 F + P22 (its rounding symmetrised). */
static void ric_atpa(const mini_cheetah_n10_ric *r, mini_cheetah_n10_real *P)
{
    mini_cheetah_n10_real n22[NH * NH];
    int i, c;
    ric_atpa_12(r, P);
    ric_atpa_22(r, P, P + NH, n22);
    for (i = 0; i < NH; ++i) {
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            P[NX * (NH + c) + i] = P[NX * i + NH + c];
            P[NX * (NH + i) + NH + c] = (mini_cheetah_n10_real)0.5
                * (n22[NH * i + c] + n22[NH * c + i]);
        }
    }
}

/* Cost-to-go update P <- P - K_t^T K_t + 2 Q (P = A^T P_{t+1} A on entry, P_t on return):
 * rows 0..5 in full, rows 6..11 from column 6, each stored as a row; then P_12 is mirrored
 * to P_21. The entries below the diagonal of the two diagonal blocks come out with the
 * bits of their mirror (same start, products -K_ji K_jc = -K_jc K_ji in the same order). */
static void ric_cost_to_go(const mini_cheetah_n10_ric *r, int t, mini_cheetah_n10_real *P)
{
    const int nu = r->nu[t];
    const mini_cheetah_n10_real *kt = r->k[t];
    int i, j, c;
    for (i = 0; i < NH; ++i) { /* rows 0..5, all 12 columns */
        mini_cheetah_n10_real acc[NX];
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NX; ++c) {
            acc[c] = P[NX * i + c];
        }
        for (j = 0; j < nu; ++j) {
            RIC_AXPY12(acc, -kt[NX * j + i], kt + NX * j);
        }
        acc[i] += r->q2[i];
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NX; ++c) {
            P[NX * i + c] = acc[c];
        }
    }
    for (i = NH; i < NX; ++i) { /* rows 6..11 from column 6 */
        mini_cheetah_n10_real acc[NH];
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            acc[c] = P[NX * i + NH + c];
        }
        for (j = 0; j < nu; ++j) {
            RIC_AXPY6(acc, -kt[NX * j + i], kt + NX * j + NH);
        }
        acc[i - NH] += r->q2[i];
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            P[NX * i + NH + c] = acc[c];
        }
    }
    for (i = 0; i < NH; ++i) {
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            P[NX * (NH + c) + i] = P[NX * i + NH + c];
        }
    }
}

/* The recursion for stages last..0 from P_{last + 1} = p1 (NULL: P_N = 2 Q, last = n - 1);
 * with pst, each P_t (t >= 1) is kept at pst + 144 (t - 1). The one body of
 * mini_cheetah_n10_ric_factor() and mini_cheetah_n10_ric_refactor() (kept out of line so that its
 * helpers, called
 * only here, stay inlined; P is local, so it aliases nothing). */
MINI_CHEETAH_N10_NOINLINE static int ric_factor_stages(mini_cheetah_n10_ric *r, int last,
                                                       const mini_cheetah_n10_real *p1,
                                           mini_cheetah_n10_real *pst)
{
    mini_cheetah_n10_real P[NX * NX]; /* P_{t+1}, full symmetric */
    int t, i;
    r->factored = 0;
    if (p1 == 0) {
        ric_terminal_cost(r, P);
    } else {
        for (i = 0; i < NX * NX; ++i) {
            P[i] = p1[i];
        }
    }
    for (t = last; t >= 0; --t) {
        if (ric_stage_factor(r, t, P) != 0) {
            return -1;
        }
        if (t == 0) {
            break;
        }
        ric_atpa(r, P);
        ric_cost_to_go(r, t, P);
        if (pst != 0) {
            for (i = 0; i < NX * NX; ++i) {
                pst[NX * NX * (t - 1) + i] = P[i];
            }
        }
    }
    r->factored = 1;
    return 0;
}

int mini_cheetah_n10_ric_refactor(mini_cheetah_n10_ric *r, int last, mini_cheetah_n10_real *pst)
{
    if (last >= r->n - 1 || last < 0) {
        return ric_factor_stages(r, r->n - 1, 0, pst);
    }
    return ric_factor_stages(r, last, pst + NX * NX * last, pst); /* from P_{last + 1} */
}

int mini_cheetah_n10_ric_factor(mini_cheetah_n10_ric *r)
{
    return ric_factor_stages(r, r->n - 1, 0, 0);
}

/* F(e, c) of a block-diagonal F, written out with constant indices below. */
#define RIC_F(e, c) f[NH * (e) + (c)]

/* y = A x for a block-diagonal F (the dense sums' non-zero terms, in their order). */
static void ric_ax_blk(const mini_cheetah_n10_real *f, const mini_cheetah_n10_real *x,
                       mini_cheetah_n10_real *y)
{
    y[0] = x[0] + RIC_F(0, 0) * x[6] + RIC_F(0, 1) * x[7] + RIC_F(0, 2) * x[8];
    y[1] = x[1] + RIC_F(1, 0) * x[6] + RIC_F(1, 1) * x[7] + RIC_F(1, 2) * x[8];
    y[2] = x[2] + RIC_F(2, 0) * x[6] + RIC_F(2, 1) * x[7] + RIC_F(2, 2) * x[8];
    y[3] = x[3] + RIC_F(3, 3) * x[9];
    y[4] = x[4] + RIC_F(4, 4) * x[10];
    y[5] = x[5] + RIC_F(5, 5) * x[11];
    y[6] = x[6]; y[7] = x[7]; y[8] = x[8]; y[9] = x[9]; y[10] = x[10]; y[11] = x[11];
}

/* y = A^T x for a block-diagonal F (the dense sums' non-zero terms, in their order). */
static void ric_atx_blk(const mini_cheetah_n10_real *f, const mini_cheetah_n10_real *x,
                        mini_cheetah_n10_real *y)
{
    y[0] = x[0]; y[1] = x[1]; y[2] = x[2]; y[3] = x[3]; y[4] = x[4]; y[5] = x[5];
    y[6] = x[6] + RIC_F(0, 0) * x[0] + RIC_F(1, 0) * x[1] + RIC_F(2, 0) * x[2];
    y[7] = x[7] + RIC_F(0, 1) * x[0] + RIC_F(1, 1) * x[1] + RIC_F(2, 1) * x[2];
    y[8] = x[8] + RIC_F(0, 2) * x[0] + RIC_F(1, 2) * x[1] + RIC_F(2, 2) * x[2];
    y[9] = x[9] + RIC_F(3, 3) * x[3];
    y[10] = x[10] + RIC_F(4, 4) * x[4];
    y[11] = x[11] + RIC_F(5, 5) * x[5];
}

/* y = A x = [x1 + F x2; x2]; y may be x (each entry is written after its last read). */
static void ric_ax(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *x,
                   mini_cheetah_n10_real *y)
{
    int i, c;
    if (r->fblock) {
        ric_ax_blk(r->f, x, y);
        return;
    }
    for (i = 0; i < NH; ++i) {
        const mini_cheetah_n10_real *fi = r->f + NH * i;
        mini_cheetah_n10_real s = x[i];
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            s += fi[c] * x[NH + c];
        }
        y[i] = s;
        y[NH + i] = x[NH + i];
    }
}

/* y = A^T x = [x1; F^T x1 + x2]; y may be x (x1 is only read, and copied onto itself). */
static void ric_atx(const mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *x,
                    mini_cheetah_n10_real *y)
{
    int i, c;
    if (r->fblock) {
        ric_atx_blk(r->f, x, y);
        return;
    }
    MINI_CHEETAH_N10_UNROLL
    for (c = 0; c < NH; ++c) {
        y[c] = x[c];
        y[NH + c] = x[NH + c];
    }
    for (i = 0; i < NH; ++i) {
        const mini_cheetah_n10_real *fi = r->f + NH * i;
        const mini_cheetah_n10_real xi = x[i];
        MINI_CHEETAH_N10_UNROLL
        for (c = 0; c < NH; ++c) {
            y[NH + c] += fi[c] * xi;
        }
    }
}
void mini_cheetah_n10_ric_solve_back(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v, int last)
{
    mini_cheetah_n10_real p[NX];
    int t, i, j, e;
    if (last >= r->n) {
        last = r->n - 1;
    }
    MINI_CHEETAH_N10_UNROLL
    for (i = 0; i < NX; ++i) {
        p[i] = 0;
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
        ric_atx(r, p, p);
        for (j = 0; j < nu; ++j) {
            RIC_AXPY12(p, -vt[j], kt + NX * j);
        }
    }
}

/* The forward sweep; with xs, also x_{t+1} (t = 0..n - 1, the last one included) added to
 * xs + 12 (t + 1). */
static void ric_fwd_sweep(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v,
                          mini_cheetah_n10_real *xs)
{
    mini_cheetah_n10_real x[NX];
    int t, i, j, e;
    MINI_CHEETAH_N10_UNROLL
    for (i = 0; i < NX; ++i) {
        x[i] = 0;
    }
    /* Forward: u_t = -L_t^-T (K_t x_t + y_t); x_{t+1} = A x_t + B_t u_t. */
    for (t = 0; t < r->n; ++t) {
        const int nu = r->nu[t];
        const mini_cheetah_n10_real *l = r->l[t], *ld = r->ldinv[t], *kt = r->k[t],
            *bt = ric_bt(r, t);
        const unsigned char *bo = r->boff[t];
        mini_cheetah_n10_real *vt = v + r->off[t];
        if (nu > 0) {
            /* The sweep runs on -(K x + y), so that u comes out directly (negation is exact:
             * the same bits as negating L^-T (K x + y)). */
            for (j = 0; j < nu; ++j) { /* stages after the back sweep's `last` hold y = 0 */
                vt[j] = (t == 0) ? -vt[j] : -(vt[j] + ric_dot12(kt + NX * j, x)); /* x_0 = 0 */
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
        }
        if (t == r->n - 1 && xs == 0) {
            break;
        }
        ric_ax(r, x, x);
        for (j = 0; j < nu; ++j) {
            RIC_AXPY12(x, vt[j], bt + bo[j]);
        }
        if (xs != 0) {
            MINI_CHEETAH_N10_UNROLL
            for (i = 0; i < NX; ++i) {
                xs[NX * (t + 1) + i] += x[i];
            }
        }
    }
}

void mini_cheetah_n10_ric_solve_fwd(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v)
{
    ric_fwd_sweep(r, v, 0);
}

void mini_cheetah_n10_ric_solve_fwd_states(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v,
                                           mini_cheetah_n10_real *xs)
{
    ric_fwd_sweep(r, v, xs);
}

void mini_cheetah_n10_ric_solve(mini_cheetah_n10_ric *r, mini_cheetah_n10_real *v, int last)
{
    mini_cheetah_n10_ric_solve_back(r, v, last);
    mini_cheetah_n10_ric_solve_fwd(r, v);
}

void mini_cheetah_n10_ric_multiply_fwd(mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *z)
{
    int t, i, j;
    /* Forward: x_{t+1} = A x_t + B_t z_t, x_0 = 0, each x_{t+1} summed in a local array (kept
     * in registers: summed in r->x, which might alias the B rows for the compiler, every
     * term was a load and a store; the same sums, so the same bits). */
    MINI_CHEETAH_N10_UNROLL
    for (i = 0; i < NX; ++i) {
        r->x[i] = 0;
    }
    for (t = 0; t < r->n; ++t) {
        const mini_cheetah_n10_real *zt = z + r->off[t], *bt = ric_bt(r, t);
        const unsigned char *bo = r->boff[t];
        mini_cheetah_n10_real *xn = r->x + NX * (t + 1), acc[NX];
        ric_ax(r, r->x + NX * t, acc);
        for (j = 0; j < r->nu[t]; ++j) {
            RIC_AXPY12(acc, zt[j], bt + bo[j]);
        }
        MINI_CHEETAH_N10_UNROLL
        for (i = 0; i < NX; ++i) {
            xn[i] = acc[i];
        }
    }
}

void mini_cheetah_n10_ric_multiply_adj(mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *z,
                                       mini_cheetah_n10_real *out)
{
    const int n = r->n;
    mini_cheetah_n10_real lam[NX];
    int t, i, j;
    /* Backward (adjoint): lam_{t+1} = 2 Q x_{t+1} + A^T lam_{t+2};
     * out_t = 2 alpha z_t + B_t^T lam_{t+1}. */
    MINI_CHEETAH_N10_UNROLL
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
        ric_atx(r, lam, lam);
        MINI_CHEETAH_N10_UNROLL
        for (i = 0; i < NX; ++i) {
            lam[i] += r->q2[i] * r->x[NX * t + i];
        }
    }
}

void mini_cheetah_n10_ric_multiply(mini_cheetah_n10_ric *r, const mini_cheetah_n10_real *z,
                                   mini_cheetah_n10_real *out)
{
    mini_cheetah_n10_ric_multiply_fwd(r, z);
    mini_cheetah_n10_ric_multiply_adj(r, z, out);
}

int mini_cheetah_n10_ric_finite(const mini_cheetah_n10_ric *r)
{
    int t, i;
    mini_cheetah_n10_real acc = r->alpha2 - r->alpha2;
    MINI_CHEETAH_N10_UNROLL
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
