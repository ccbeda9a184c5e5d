/**
 * @file mpcg_condense.c
 * @brief Structured construction of the reduced condensed MPC QP (see mpcg_condense.h).
 */
#include "mpcg_condense.h"

#include <math.h>

#define NXS MPCG_NX

static const int p1_rows[MPCG_P1_NROWS] = MPCG_P1_ROWS;
static const int p2_rows[MPCG_P2_NROWS] = MPCG_P2_ROWS;
#ifndef MPCG_AD_DENSE
static const int ad_rows[MPCG_AD_NNZ] = MPCG_AD_ROWS;
static const int ad_cols[MPCG_AD_NNZ] = MPCG_AD_COLS;
#endif

/* Column of P (13 x 12 S, column-major) for foot set s and axis c. */
static const double *pcol(const double *p, int set, int leg, int axis)
{
    return p + (12 * set + 3 * leg + axis) * NXS;
}

#ifndef MPCG_EXACT_RICCATI
/* 3 x 3 block a' b of two [row][axis] weighted factors with nrows rows. */
static void kblock(const mpcg_real *a, const mpcg_real *b, int nrows, mpcg_real *out)
{
    int r, c, k;
    for (r = 0; r < 3; ++r) {
        for (c = 0; c < 3; ++c) {
            mpcg_real s = 0;
            for (k = 0; k < nrows; ++k) {
                s += a[3 * k + r] * b[3 * k + c];
            }
            out[3 * r + c] = s;
        }
    }
}

#endif

#if MPCG_P_CROSS && !defined(MPCG_EXACT_RICCATI)
/* 3 x 3 block P1_a' Q P2_b from raw columns. */
static void cross_block(const double *p1, int set_a, int leg_a, const double *p2, int set_b,
                        int leg_b, const double *q, mpcg_real *out)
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
            out[3 * r + c] = (mpcg_real)s;
        }
    }
}
#endif

#ifndef MPCG_EXACT_RICCATI
/* Weighted factors sqrt(Q) P1, sqrt(Q) P2 ([row][axis], non-zero rows) of every foot set (leg,
 * or step and leg with per-step feet). */
static void weighted_factors(const mpcg_condense_input *in, mpcg_condensed *out)
{
    const int nsets = 4 * MPCG_N_FEET_SETS;
    int k, r, set;
    mpcg_real sq[NXS]; /* sqrt(Q) */
    for (k = 0; k < NXS; ++k) {
        sq[k] = (mpcg_real)sqrt(in->q[k]);
    }
    for (set = 0; set < nsets; ++set) {
        for (k = 0; k < 3; ++k) {
            const double *c1 = pcol(in->p1, set / 4, set % 4, k);
            const double *c2 = pcol(in->p2, set / 4, set % 4, k);
            for (r = 0; r < MPCG_P1_NROWS; ++r) {
                out->w1[set][3 * r + k] = sq[p1_rows[r]] * (mpcg_real)c1[p1_rows[r]];
            }
            for (r = 0; r < MPCG_P2_NROWS; ++r) {
                out->w2[set][3 * r + k] = sq[p2_rows[r]] * (mpcg_real)c2[p2_rows[r]];
            }
        }
    }
}

#if MPCG_N_FEET_SETS == 1
/* Gram blocks K11 = W1_a' W1_b and K22 = W2_a' W2_b of every leg pair (fixed feet: one set). */
static void leg_pair_blocks(mpcg_condensed *out)
{
    int fa, fb;
    for (fa = 0; fa < 4; ++fa) {
        for (fb = 0; fb < 4; ++fb) {
            kblock(out->w1[fa], out->w1[fb], MPCG_P1_NROWS, out->k11[4 * fa + fb]);
            kblock(out->w2[fa], out->w2[fb], MPCG_P2_NROWS, out->k22[4 * fa + fb]);
        }
    }
}
#endif

/* 3 x 3 block (fa, fb), fa <= fb, of H without the 2 alpha I: the sums over the steps the two
 * feet share (1, s, s^2: integers) times K11, K22 (and the P1-P2 cross blocks if rows are
 * shared). */
static void hessian_block(const mpcg_condense_input *in, mpcg_condensed *out, int fa, int fb)
{
    const int n = MPCG_N;
    const double c0 = MPCG_ZOH_OFFSET;
    const int nv = 3 * out->m;
    const int ia = out->foot[fa] / 4, la = out->foot[fa] % 4;
    const int sa = MPCG_N_FEET_SETS == 1 ? la : out->foot[fa];
    const int jb = out->foot[fb] / 4, lb = out->foot[fb] % 4;
    const int sb = MPCG_N_FEET_SETS == 1 ? lb : out->foot[fb];
    const int cnt = n - jb, d = jb - ia;
    /* sums over s < cnt of 1, s, s^2 (integers) */
    const double nn = (double)cnt;
    const double s_lin = (double)((cnt - 1) * cnt / 2);
    const double s_sq = (double)((cnt - 1) * cnt * (2 * cnt - 1) / 6);
    const double e = (double)d + c0;
    const mpcg_real s11 = (mpcg_real)(2.0 * nn);
    const mpcg_real s22 = (mpcg_real)(2.0 * (s_sq + (e + c0) * s_lin + nn * e * c0));
    mpcg_real b11[9], b22[9];
    const mpcg_real *k11, *k22;
    int r, c;
#if MPCG_P_CROSS
    mpcg_real b12[9], b21[9];
    const mpcg_real s12 = (mpcg_real)(2.0 * (s_lin + nn * c0));
    const mpcg_real s21 = (mpcg_real)(2.0 * (s_lin + nn * e));
    cross_block(in->p1, sa / 4, sa % 4, in->p2, sb / 4, sb % 4, in->q, b12);
    cross_block(in->p2, sa / 4, sa % 4, in->p1, sb / 4, sb % 4, in->q, b21);
#else
    (void)in;
#endif
    if (MPCG_N_FEET_SETS == 1) {
        k11 = out->k11[4 * sa + sb];
        k22 = out->k22[4 * sa + sb];
    } else {
        kblock(out->w1[sa], out->w1[sb], MPCG_P1_NROWS, b11);
        kblock(out->w2[sa], out->w2[sb], MPCG_P2_NROWS, b22);
        k11 = b11;
        k22 = b22;
    }
    for (r = 0; r < 3; ++r) {
        mpcg_real *row = out->h + (3 * fa + r) * nv + 3 * fb;
        for (c = 0; c < 3; ++c) {
            mpcg_real v = s11 * k11[3 * r + c] + s22 * k22[3 * r + c];
#if MPCG_P_CROSS
            v += s12 * b12[3 * r + c] + s21 * b21[3 * r + c];
#endif
            row[c] = v;
        }
    }
}

/* H (upper block triangle, mirrored if in->full) of the stance feet already listed in out. */
static void build_hessian(const mpcg_condense_input *in, mpcg_condensed *out)
{
    const int m = out->m;
    const int nv = 3 * m;
    const mpcg_real two_alpha = (mpcg_real)(2.0 * in->alpha);
    int i, j, r, fa, fb;
    weighted_factors(in, out);
#if MPCG_N_FEET_SETS == 1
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
#ifdef MPCG_AD_DENSE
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
    MPCG_UNROLL
    for (k = 0; k < MPCG_AD_NNZ; ++k) { /* only A_d's structural non-zeros */
        xn[ad_rows[k]] += a_d[NXS * ad_cols[k] + ad_rows[k]] * x[ad_cols[k]];
    }
#endif
}

/* Free response from x0, then the backward sums E_j = sum_{i >= j} Q e_i and
 * F_j = sum_{i > j} E_i (e_i: free-response error at step i + 1). */
static void free_response_sums(const mpcg_condense_input *in, mpcg_condensed *out)
{
    const int n = MPCG_N;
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
            out->e_sum[i][r] = (mpcg_real)(in->q[r] * (xn[r] - in->x_ref[NXS * i + r]));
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
static void stage_sums(const mpcg_condensed *out, int i, double *e1, double *e2)
{
    const double c0 = MPCG_ZOH_OFFSET;
    int r;
    MPCG_UNROLL
    for (r = 0; r < MPCG_P1_NROWS; ++r) {
        e1[r] = (double)out->e_sum[i][p1_rows[r]];
    }
    MPCG_UNROLL
    for (r = 0; r < MPCG_P2_NROWS; ++r) {
        const int rr = p2_rows[r];
        e2[r] = (double)out->f_sum[i][rr] + c0 * (double)out->e_sum[i][rr];
    }
}

/* g = 2 [P1_f' E_i + P2_f' (F_i + c0 E_i)] for every stance foot f at step i. The feet come
 * in step order, so the two step vectors are formed once per step, not once per foot and
 * axis. */
static void gradient(const mpcg_condense_input *in, mpcg_condensed *out)
{
    double e1[MPCG_P1_NROWS], e2[MPCG_P2_NROWS];
    int i, fa = 0, k, r;
    for (i = 0; i < MPCG_N && fa < out->m; ++i) {
        stage_sums(out, i, e1, e2);
        for (; fa < out->m && out->foot[fa] / 4 == i; ++fa) {
            const int sa = MPCG_N_FEET_SETS == 1 ? out->foot[fa] % 4 : out->foot[fa];
            for (k = 0; k < 3; ++k) {
                const double *c1 = pcol(in->p1, sa / 4, sa % 4, k);
                const double *c2 = pcol(in->p2, sa / 4, sa % 4, k);
                double s = 0.0;
                MPCG_UNROLL
                for (r = 0; r < MPCG_P1_NROWS; ++r) {
                    s += c1[p1_rows[r]] * e1[r];
                }
                MPCG_UNROLL
                for (r = 0; r < MPCG_P2_NROWS; ++r) {
                    s += c2[p2_rows[r]] * e2[r];
                }
                out->g[3 * fa + k] = (mpcg_real)(2.0 * s);
            }
        }
    }
}

int mpcg_condense(const mpcg_condense_input *in, mpcg_condensed *out)
{
    const int n = MPCG_N;
    int i, k, leg, m = 0;
    const int nv_guard = MPCG_NV_MAX;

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
                out->fmax[m] = (mpcg_real)in->f_max;
                ++m;
            }
        }
    }
    out->m = m;
#ifndef MPCG_EXACT_RICCATI /* stage-wise builds never form H (mpcg_riccati.h) */
    build_hessian(in, out);
#endif
    free_response_sums(in, out);
    gradient(in, out);
    return 0;
}
