#include "mini_cheetah_n10_internal.h"
/**
 * @file mini_cheetah_n10_condense.c
 * @brief Structured construction of the reduced condensed MPC QP (see mini_cheetah_n10_internal.h).
 */

#include <math.h>

#define NXS MINI_CHEETAH_N10_NX

static const int p1_rows[MINI_CHEETAH_N10_P1_NROWS] = MINI_CHEETAH_N10_P1_ROWS;
static const int p2_rows[MINI_CHEETAH_N10_P2_NROWS] = MINI_CHEETAH_N10_P2_ROWS;
#ifndef MINI_CHEETAH_N10_AD_DENSE
static const int ad_rows[MINI_CHEETAH_N10_AD_NNZ] = MINI_CHEETAH_N10_AD_ROWS;
static const int ad_cols[MINI_CHEETAH_N10_AD_NNZ] = MINI_CHEETAH_N10_AD_COLS;
#endif

/* Column of P (13 x 12 S, column-major) for foot set s and axis c. */
static const double *pcol(const double *p, int set, int leg, int axis)
{
    return p + (12 * set + 3 * leg + axis) * NXS;
}

#ifndef MINI_CHEETAH_N10_EXACT_RICCATI
/* 3 x 3 block a' b of two [row][axis] weighted factors with nrows rows. */
static void kblock(const mini_cheetah_n10_real *a, const mini_cheetah_n10_real *b, int nrows,
                   mini_cheetah_n10_real *out)
{
    int r, c, k;
    for (r = 0; r < 3; ++r) {
        for (c = 0; c < 3; ++c) {
            mini_cheetah_n10_real s = 0;
            for (k = 0; k < nrows; ++k) {
                s += a[3 * k + r] * b[3 * k + c];
            }
            out[3 * r + c] = s;
        }
    }
}

#endif

#if MINI_CHEETAH_N10_P_CROSS && !defined(MINI_CHEETAH_N10_EXACT_RICCATI)
/* 3 x 3 block P1_a' Q P2_b from raw columns. */
static void cross_block(const double *p1, int set_a, int leg_a, const double *p2, int set_b,
                        int leg_b, const double *q, mini_cheetah_n10_real *out)
{
    int r, c, k;
    for (r = 0; r < 3; ++r) {
        for (c = 0; c < 3; ++c) {
            const double *ca = pcol(p1, set_a, leg_a, r);
            const double *cb = pcol(p2, set_b, leg_b, c);
            double s = 0;
            for (k = 0; k < NXS; ++k) {
                s += ca[k] * q[k] * cb[k];
            }
            out[3 * r + c] = (mini_cheetah_n10_real)s;
        }
    }
}
#endif

#ifndef MINI_CHEETAH_N10_EXACT_RICCATI
/* Weighted factors sqrt(Q) P1, sqrt(Q) P2 ([row][axis], non-zero rows) of every foot set (leg,
 * or step and leg with per-step feet). */
static void weighted_factors(const mini_cheetah_n10_condense_input *in,
                             mini_cheetah_n10_condensed *out)
{
    const int nsets = 4 * MINI_CHEETAH_N10_N_FEET_SETS;
    int k, r, set;
    mini_cheetah_n10_real sq[NXS]; /* sqrt(Q) */
    for (k = 0; k < NXS; ++k) {
        sq[k] = (mini_cheetah_n10_real)sqrt(in->q[k]);
    }
    for (set = 0; set < nsets; ++set) {
        for (k = 0; k < 3; ++k) {
            const double *c1 = pcol(in->p1, set / 4, set % 4, k);
            const double *c2 = pcol(in->p2, set / 4, set % 4, k);
            for (r = 0; r < MINI_CHEETAH_N10_P1_NROWS; ++r) {
                out->w1[set][3 * r + k] = sq[p1_rows[r]] * (mini_cheetah_n10_real)c1[p1_rows[r]];
            }
            for (r = 0; r < MINI_CHEETAH_N10_P2_NROWS; ++r) {
                out->w2[set][3 * r + k] = sq[p2_rows[r]] * (mini_cheetah_n10_real)c2[p2_rows[r]];
            }
        }
    }
}

#if MINI_CHEETAH_N10_N_FEET_SETS == 1
/* Gram blocks K11 = W1_a' W1_b and K22 = W2_a' W2_b of every leg pair (fixed feet: one set). */
static void leg_pair_blocks(mini_cheetah_n10_condensed *out)
{
    int fa, fb;
    for (fa = 0; fa < 4; ++fa) {
        for (fb = 0; fb < 4; ++fb) {
            kblock(out->w1[fa], out->w1[fb], MINI_CHEETAH_N10_P1_NROWS, out->k11[4 * fa + fb]);
            kblock(out->w2[fa], out->w2[fb], MINI_CHEETAH_N10_P2_NROWS, out->k22[4 * fa + fb]);
        }
    }
}
#endif

/* 3 x 3 block (fa, fb), fa <= fb, of H without the 2 alpha I: the sums over the steps the two
 * feet share (1, s, s^2: integers) times K11, K22 (and the P1-P2 cross blocks if rows are
 * shared). */
static void hessian_block(const mini_cheetah_n10_condense_input *in,
                          mini_cheetah_n10_condensed *out, int fa, int fb)
{
    const int n = MINI_CHEETAH_N10_N;
    const double c0 = MINI_CHEETAH_N10_ZOH_OFFSET;
    const int nv = 3 * out->m;
    const int ia = out->foot[fa] / 4, la = out->foot[fa] % 4;
    const int sa = MINI_CHEETAH_N10_N_FEET_SETS == 1 ? la : out->foot[fa];
    const int jb = out->foot[fb] / 4, lb = out->foot[fb] % 4;
    const int sb = MINI_CHEETAH_N10_N_FEET_SETS == 1 ? lb : out->foot[fb];
    const int cnt = n - jb, d = jb - ia;
    /* sums over s < cnt of 1, s, s^2 (integers) */
    const double nn = (double)cnt;
    const double s_lin = (double)((cnt - 1) * cnt / 2);
    const double s_sq = (double)((cnt - 1) * cnt * (2 * cnt - 1) / 6);
    const double e = (double)d + c0;
    const mini_cheetah_n10_real s11 = (mini_cheetah_n10_real)(2.0 * nn);
    const mini_cheetah_n10_real s22
        = (mini_cheetah_n10_real)(2.0 * (s_sq + (e + c0) * s_lin + nn * e * c0));
    mini_cheetah_n10_real b11[9], b22[9];
    const mini_cheetah_n10_real *k11, *k22;
    int r, c;
#if MINI_CHEETAH_N10_P_CROSS
    mini_cheetah_n10_real b12[9], b21[9];
    const mini_cheetah_n10_real s12 = (mini_cheetah_n10_real)(2.0 * (s_lin + nn * c0));
    const mini_cheetah_n10_real s21 = (mini_cheetah_n10_real)(2.0 * (s_lin + nn * e));
    cross_block(in->p1, sa / 4, sa % 4, in->p2, sb / 4, sb % 4, in->q, b12);
    cross_block(in->p2, sa / 4, sa % 4, in->p1, sb / 4, sb % 4, in->q, b21);
#else
    (void)in;
#endif
    if (MINI_CHEETAH_N10_N_FEET_SETS == 1) {
        k11 = out->k11[4 * sa + sb];
        k22 = out->k22[4 * sa + sb];
    } else {
        kblock(out->w1[sa], out->w1[sb], MINI_CHEETAH_N10_P1_NROWS, b11);
        kblock(out->w2[sa], out->w2[sb], MINI_CHEETAH_N10_P2_NROWS, b22);
        k11 = b11;
        k22 = b22;
    }
    for (r = 0; r < 3; ++r) {
        mini_cheetah_n10_real *row = out->h + (3 * fa + r) * nv + 3 * fb;
        for (c = 0; c < 3; ++c) {
            mini_cheetah_n10_real v = s11 * k11[3 * r + c] + s22 * k22[3 * r + c];
#if MINI_CHEETAH_N10_P_CROSS
            v += s12 * b12[3 * r + c] + s21 * b21[3 * r + c];
#endif
            row[c] = v;
        }
    }
}

/* H (upper block triangle, mirrored if in->full) of the stance feet already listed in out. */
static void build_hessian(const mini_cheetah_n10_condense_input *in,
                          mini_cheetah_n10_condensed *out)
{
    const int m = out->m;
    const int nv = 3 * m;
    const mini_cheetah_n10_real two_alpha = (mini_cheetah_n10_real)(2.0 * in->alpha);
    int i, j, r, fa, fb;
    weighted_factors(in, out);
#if MINI_CHEETAH_N10_N_FEET_SETS == 1
    leg_pair_blocks(out);
#endif
    for (fa = 0; fa < m; ++fa) {
        for (fb = fa; fb < m; ++fb) {
            hessian_block(in, out, fa, fb);
            if (fa == fb) {
                for (r = 0; r < 3; ++r) {
                    out->h[(3 * fa + r) * nv + 3 * fa + r] += two_alpha;
                }
            }
        }
    }
    for (i = 0; in->full && i < nv; ++i) {
        for (j = 0; j < i; ++j) {
            out->h[i * nv + j] = out->h[j * nv + i];
        }
    }
}
#endif

/* x_next = A_d x over A_d's structural non-zeros. Unrolled, the scatter over the table runs
 * in registers; each row's sum still takes its columns in the table's (increasing) order. */
static void ad_multiply(const double *a_d, const double *x, double *xn)
{
#ifdef MINI_CHEETAH_N10_AD_DENSE
    int r, k;
    for (r = 0; r < NXS; ++r) {
        double s = 0.0;
        for (k = 0; k < NXS; ++k) {
            s += a_d[NXS * k + r] * x[k];
        }
        xn[r] = s;
    }
#else
    int r, k;
    for (r = 0; r < NXS; ++r) {
        xn[r] = 0.0;
    }
    MINI_CHEETAH_N10_UNROLL
    for (k = 0; k < MINI_CHEETAH_N10_AD_NNZ; ++k) { /* only A_d's structural non-zeros */
        xn[ad_rows[k]] += a_d[NXS * ad_cols[k] + ad_rows[k]] * x[ad_cols[k]];
    }
#endif
}

/* Free response from x0, then the backward sums E_j = sum_{i >= j} Q e_i and
 * F_j = sum_{i > j} E_i (e_i: free-response error at step i + 1). */
static void free_response_sums(const mini_cheetah_n10_condense_input *in,
                               mini_cheetah_n10_condensed *out)
{
    const int n = MINI_CHEETAH_N10_N;
    double x[NXS], xn[NXS];
    int i, r;
    for (r = 0; r < NXS; ++r) {
        x[r] = in->x0[r];
        out->e_sum[n][r] = 0;
        out->f_sum[n][r] = 0;
    }
    for (i = 0; i < n; ++i) { /* e_sum[i] temporarily holds Q e_i */
        ad_multiply(in->a_d, x, xn);
        for (r = 0; r < NXS; ++r) {
            x[r] = xn[r];
            out->e_sum[i][r] = (mini_cheetah_n10_real)(in->q[r] * (xn[r] - in->x_ref[NXS * i + r]));
        }
    }
    for (i = n - 1; i >= 0; --i) {
        for (r = 0; r < NXS; ++r) {
            out->f_sum[i][r] = out->f_sum[i + 1][r] + out->e_sum[i + 1][r];
            out->e_sum[i][r] += out->e_sum[i + 1][r];
        }
    }
}

/* The two vectors of step i on the non-zero rows of P1 and P2: E_i and F_i + c0 E_i. */
static void stage_sums(const mini_cheetah_n10_condensed *out, int i, double *e1, double *e2)
{
    const double c0 = MINI_CHEETAH_N10_ZOH_OFFSET;
    int r;
    MINI_CHEETAH_N10_UNROLL
    for (r = 0; r < MINI_CHEETAH_N10_P1_NROWS; ++r) {
        e1[r] = (double)out->e_sum[i][p1_rows[r]];
    }
    MINI_CHEETAH_N10_UNROLL
    for (r = 0; r < MINI_CHEETAH_N10_P2_NROWS; ++r) {
        const int rr = p2_rows[r];
        e2[r] = (double)out->f_sum[i][rr] + c0 * (double)out->e_sum[i][rr];
    }
}

/* g = 2 [P1_f' E_i + P2_f' (F_i + c0 E_i)] for every stance foot f at step i. The feet come
 * in step order, so the two step vectors are formed once per step, not once per foot and
 * axis. */
static void gradient(const mini_cheetah_n10_condense_input *in, mini_cheetah_n10_condensed *out)
{
    double e1[MINI_CHEETAH_N10_P1_NROWS], e2[MINI_CHEETAH_N10_P2_NROWS];
    int i, fa = 0, k, r;
    for (i = 0; i < MINI_CHEETAH_N10_N && fa < out->m; ++i) {
        stage_sums(out, i, e1, e2);
        for (; fa < out->m && out->foot[fa] / 4 == i; ++fa) {
            const int sa = MINI_CHEETAH_N10_N_FEET_SETS == 1 ? out->foot[fa] % 4 : out->foot[fa];
            for (k = 0; k < 3; ++k) {
                const double *c1 = pcol(in->p1, sa / 4, sa % 4, k);
                const double *c2 = pcol(in->p2, sa / 4, sa % 4, k);
                double s = 0.0;
                MINI_CHEETAH_N10_UNROLL
                for (r = 0; r < MINI_CHEETAH_N10_P1_NROWS; ++r) {
                    s += c1[p1_rows[r]] * e1[r];
                }
                MINI_CHEETAH_N10_UNROLL
                for (r = 0; r < MINI_CHEETAH_N10_P2_NROWS; ++r) {
                    s += c2[p2_rows[r]] * e2[r];
                }
                out->g[3 * fa + k] = (mini_cheetah_n10_real)(2.0 * s);
            }
        }
    }
}

int mini_cheetah_n10_condense(const mini_cheetah_n10_condense_input *in,
                              mini_cheetah_n10_condensed *out)
{
    const int n = MINI_CHEETAH_N10_N;
    int i, k, leg, m = 0;
    const int nv_guard = MINI_CHEETAH_N10_NV_MAX;

    for (k = 0; k < NXS; ++k) {
        if (!(in->q[k] >= 0.0)) {
            return -1;
        }
    }
    /* Stance feet, in (step, leg) order. */
    for (i = 0; i < n; ++i) {
        for (leg = 0; leg < 4; ++leg) {
            if (in->contacts[4 * i + leg] > 0.5 && 3 * (m + 1) <= nv_guard) {
                out->foot[m] = 4 * i + leg;
                out->fmax[m] = (mini_cheetah_n10_real)in->f_max;
                ++m;
            }
        }
    }
    out->m = m;
/* stage-wise builds never form H (mini_cheetah_n10_internal.h)
 * */
#ifndef MINI_CHEETAH_N10_EXACT_RICCATI
    build_hessian(in, out);
#endif
    free_response_sums(in, out);
    gradient(in, out);
    return 0;
}
