/**
 * @file mpcg_exact.c
 * @brief Goldfarb-Idnani dual active-set solver for the reduced MIT Cheetah
 *        MPC QP (see mpcg_exact.h for the problem and DESIGN_exact.md for the
 *        reasoning).
 *
 * Range-space form: with H = U^T U (or, in stage-wise builds, H^-1 v from the
 * Riccati factorisation of mpcg_riccati.h), the solver keeps, for the active rows A
 * (ordered), W = H^-1 N_A (one row of `wa` per active row) and the Cholesky
 * factor R of the q x q matrix S = N_A^T H^-1 N_A = R^T R (a warm start may keep G N_A
 * instead, H^-1 = G^T G: see MPCG_EXACT_GROWS in mpcg_exact.h). Because every
 * constraint normal touches only the 3 forces of one foot, an entry of S costs
 * O(1) (S_ij = n_i^T w_j reads 2 entries of w_j), so S itself is never stored.
 *
 * Invariants between iterations:
 *   z = z0 + W^T lambda,  lambda >= 0,  n_i^T z = b_i for i in A   (dual feasible).
 * Each iteration adds the most violated row p (primal + dual step) or, when a
 * multiplier would turn negative first, drops that row (partial step).
 *
 * Linear dependence: the active set is kept linearly independent. Rows of
 * different feet are always independent; inside a foot, dependence is decided
 * structurally: the normals for friction c = 1/mu are diag(c, c, 1) times the
 * normals for c = 1, so rank and the expansion coefficients do not depend on mu
 * and are computed exactly from the c = 1 normals (the smallest non-zero
 * distance to a span is 0.577, so the test has a wide margin). A dependent row
 * takes a pure dual step (z unchanged) that frees one of the rows it depends on.
 */
#include "mpcg_exact.h"

#include "mpcg_linalg.h"

#include <math.h>

#ifdef MPCG_USE_FLOAT
#define MPCG_EXACT_SQRT(x) sqrtf(x) /* single precision all the way (MCU FPUs) */
#define MPCG_EXACT_FABS(x) fabsf(x)
#else
#define MPCG_EXACT_SQRT(x) sqrt(x)
#define MPCG_EXACT_FABS(x) fabs(x)
#endif
#define MPCG_EXACT_ROWS MPCG_EXACT_ROWS_PER_FOOT

/** A structurally independent row whose new pivot d^2 of S falls below this
 *  fraction of S_pp is treated as numerically dependent. */
#define MPCG_EXACT_TOL_PIVOT ((mpcg_real)1000 * MPCG_EPS)
/** Warm start: multipliers above -MPCG_EXACT_TOL_LAM max(lambda) count as zero. */
#define MPCG_EXACT_TOL_LAM ((mpcg_real)100 * MPCG_EPS)
#define MPCG_EXACT_BIG ((mpcg_real)1e30)

/* Constraint normals for c = 1 (row-major [row][axis]); see mpcg_exact.h. */
static const mpcg_real exact_normal1[MPCG_EXACT_ROWS][3] = {
    { 1, 0, 1 }, { -1, 0, 1 }, { 0, 1, 1 }, { 0, -1, 1 }, { 0, 0, 1 }, { 0, 0, -1 }
};

/** Problem data shared by the helpers during one solve. */
typedef struct exact_prob {
    int m;                 /* feet */
    int nv;                /* 3 m */
    mpcg_real c;           /* 1 / mu */
    mpcg_real pscale;      /* 1 / |pyramid normal| = 1 / sqrt(1 + c^2) */
    const mpcg_real *fmax; /* m */
#ifdef MPCG_EXACT_RICCATI
    mpcg_ric *ric;         /* stage-wise factorisation of H (stage-wise builds) */
#endif
} exact_prob;

static int exact_is_finite(mpcg_real x)
{
    return (x - x) == (mpcg_real)0;
}

/** n_row^T f for the 3 forces f of one foot. */
static mpcg_real exact_row_dot(int row, mpcg_real c, const mpcg_real *f)
{
    switch (row) {
    case 0:
        return f[2] + c * f[0];
    case 1:
        return f[2] - c * f[0];
    case 2:
        return f[2] + c * f[1];
    case 3:
        return f[2] - c * f[1];
    case 4:
        return f[2];
    default:
        return -f[2];
    }
}

/** f += a n_row for the 3 forces f of one foot. */
static void exact_row_axpy(int row, mpcg_real c, mpcg_real a, mpcg_real *f)
{
    switch (row) {
    case 0:
        f[0] += a * c;
        f[2] += a;
        break;
    case 1:
        f[0] -= a * c;
        f[2] += a;
        break;
    case 2:
        f[1] += a * c;
        f[2] += a;
        break;
    case 3:
        f[1] -= a * c;
        f[2] += a;
        break;
    case 4:
        f[2] += a;
        break;
    default:
        f[2] -= a;
        break;
    }
}

/** n_id^T x for a full nv vector x. */
static mpcg_real exact_cdot(const exact_prob *p, int id, const mpcg_real *x)
{
    return exact_row_dot(id % MPCG_EXACT_ROWS, p->c, x + 3 * (id / MPCG_EXACT_ROWS));
}

/** b_id. */
static mpcg_real exact_rhs(const exact_prob *p, int id)
{
    return (id % MPCG_EXACT_ROWS == 5) ? -p->fmax[id / MPCG_EXACT_ROWS] : (mpcg_real)0;
}

/** v <- G v in place (H^-1 = G^T G), v non-zero only on the forces of feet kf..kl: the
 *  backward sweep of a stage-wise solve from foot kl's stage (zero on later stages), or
 *  U^-T v from foot kf's first index (zero before it). */
static void exact_g(const mpcg_exact_work *w, const exact_prob *p, int kf, int kl,
                    mpcg_real *v)
{
#ifdef MPCG_EXACT_RICCATI
    (void)w;
    (void)kf;
    mpcg_ric_solve_back(p->ric, v, p->ric->fstage[kl]);
#else
    (void)kl;
    mpcg_trsv_upper_t(w->u, w->udinv, p->nv, 3 * kf, v);
#endif
}

/** v <- G^T v in place: the forward sweep (stage-wise) or U^-1 v. */
static void exact_g_t(const mpcg_exact_work *w, const exact_prob *p, mpcg_real *v)
{
#ifdef MPCG_EXACT_RICCATI
    (void)w;
    mpcg_ric_solve_fwd(p->ric, v);
#else
    mpcg_trsv_upper(w->u, w->udinv, p->nv, v);
#endif
}

/** v <- H^-1 v = G^T (G v) in place, v non-zero only on the forces of feet kf..kl. */
static void exact_hinv(const mpcg_exact_work *w, const exact_prob *p, int kf, int kl,
                       mpcg_real *v)
{
    exact_g(w, p, kf, kl, v);
    exact_g_t(w, p, v);
}

/** out = n_id (nv entries). Returns its foot. */
static int exact_normal(const exact_prob *p, int id, mpcg_real *out)
{
    const int k = id / MPCG_EXACT_ROWS;
    int i;
    for (i = 0; i < p->nv; ++i) {
        out[i] = 0;
    }
    exact_row_axpy(id % MPCG_EXACT_ROWS, p->c, (mpcg_real)1, out + 3 * k);
    return k;
}

/** out = H^-1 n_id. */
static void exact_hinv_normal(const mpcg_exact_work *w, const exact_prob *p, int id,
                              mpcg_real *out)
{
    const int k = exact_normal(p, id, out);
    exact_hinv(w, p, k, k, out);
}

/**
 * The part of W^T x that `wa` does not hold (active rows qs..q-1, see MPCG_EXACT_W_ROWS), by
 * one solve: out = H^-1 (n_pid - sum_{i >= qs} x_i n_active[i]); pid < 0: no n_pid term.
 */
static void exact_hinv_rest(const mpcg_exact_work *w, const exact_prob *p, const mpcg_real *x,
                            int qs, int pid, mpcg_real *out)
{
    int i, kf = p->m, kl = 0;
    for (i = 0; i < p->nv; ++i) {
        out[i] = 0;
    }
    if (pid >= 0) {
        kf = kl = pid / MPCG_EXACT_ROWS;
        exact_row_axpy(pid % MPCG_EXACT_ROWS, p->c, (mpcg_real)1, out + 3 * kf);
    }
    for (i = qs; i < w->n_active && i < MPCG_EXACT_NACT_MAX; ++i) {
        const int id = w->active[i], k = id / MPCG_EXACT_ROWS;
        exact_row_axpy(id % MPCG_EXACT_ROWS, p->c, -x[i], out + 3 * k);
        kf = (k < kf) ? k : kf;
        kl = (k > kl) ? k : kl;
    }
    exact_hinv(w, p, kf, kl, out);
}

/** y -= W^T x over the active rows whose W row is stored (the first min(q, W_ROWS)). */
static void exact_sub_wstored(const mpcg_exact_work *w, int nv, const mpcg_real *x,
                              mpcg_real *y)
{
#if MPCG_EXACT_W_ROWS > 0
    const int q = w->n_active;
    mpcg_gemtv_sub(w->wa, (q < MPCG_EXACT_W_ROWS) ? q : MPCG_EXACT_W_ROWS, nv, x, y);
#else
    (void)w;
    (void)nv;
    (void)x;
    (void)y;
#endif
}

/** Stores H^-1 n_id (in v) as row q of W if `wa` has room for it. */
static void exact_store_w(mpcg_exact_work *w, int q, int nv, const mpcg_real *v)
{
#if MPCG_EXACT_W_ROWS > 0
    int i;
    if (q < MPCG_EXACT_W_ROWS) {
        for (i = 0; i < nv; ++i) {
            w->wa[q * nv + i] = v[i];
        }
    }
#else
    (void)w;
    (void)q;
    (void)nv;
    (void)v;
#endif
}

/** a[0..n) . b[0..n) with four partial sums (short dependency chains; the R solves'
 * inner loop). */
static mpcg_real exact_dot(const mpcg_real *a, const mpcg_real *b, int n)
{
    mpcg_real s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        s0 += a[i] * b[i];
        s1 += a[i + 1] * b[i + 1];
        s2 += a[i + 2] * b[i + 2];
        s3 += a[i + 3] * b[i + 3];
    }
    for (; i < n; ++i) {
        s0 += a[i] * b[i];
    }
    return (s0 + s1) + (s2 + s3);
}

#if MPCG_EXACT_GROWS
/* ---- G rows (the warm start's, see MPCG_EXACT_GROWS): H^-1 = G^T G ------------------ */

/** out = G n_id (see exact_g()). */
static void exact_g_normal(const mpcg_exact_work *w, const exact_prob *p, int id,
                           mpcg_real *out)
{
    const int k = exact_normal(p, id, out);
    exact_g(w, p, k, k, out);
}

/** n_a^T H^-1 n_b = (G n_a)^T (G n_b), over the entries where both can be non-zero. */
static mpcg_real exact_gdot(const exact_prob *p, int ida, const mpcg_real *ga, int idb,
                            const mpcg_real *gb)
{
    const int ka = ida / MPCG_EXACT_ROWS, kb = idb / MPCG_EXACT_ROWS;
#ifdef MPCG_EXACT_RICCATI
    const int k = (ka < kb) ? ka : kb;
    return exact_dot(ga, gb, p->ric->off[p->ric->fstage[k] + 1]);
#else
    const int lo = 3 * ((ka > kb) ? ka : kb);
    return exact_dot(ga + lo, gb + lo, p->nv - lo);
#endif
}

/** out -= W^T x, W^T x = G^T (sum_i x_i G n_active[i]), while `wa` holds G rows (uses
 *  step; the G-row form of exact_sub_wstored()). */
static void exact_sub_wt_g(mpcg_exact_work *w, const exact_prob *p, const mpcg_real *x,
                           mpcg_real *out)
{
    int i;
    if (w->n_active == 0) {
        return;
    }
    for (i = 0; i < p->nv; ++i) {
        w->step[i] = 0;
    }
    mpcg_gemtv_sub(w->wa, w->n_active, p->nv, x, w->step);
    exact_g_t(w, p, w->step); /* -W^T x */
    for (i = 0; i < p->nv; ++i) {
        out[i] += w->step[i];
    }
}

/** Turns the G rows of `wa` into W = H^-1 N_A rows (one forward sweep each), before the
 *  dual loop's first step. */
static void exact_w_from_g(mpcg_exact_work *w, const exact_prob *p)
{
    int i;
    if (w->grows) {
        for (i = 0; i < w->n_active; ++i) {
            exact_g_t(w, p, w->wa + i * p->nv);
        }
        w->grows = 0;
    }
}
#endif

static void exact_copy(mpcg_real *dst, const mpcg_real *src, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        dst[i] = src[i];
    }
}

/** z = z0 + W^T lambda (uses rdir as scratch). */
static void exact_z_from_lam(mpcg_exact_work *w, const exact_prob *p, mpcg_real *z)
{
    const int q = w->n_active, nv = p->nv;
    int i;
    for (i = 0; i < q; ++i) {
        w->rdir[i] = -w->lam[i];
    }
#if MPCG_EXACT_GROWS
    if (w->grows) {
        exact_copy(z, w->z0, nv);
        exact_sub_wt_g(w, p, w->rdir, z);
        return;
    }
#endif
    if (q > MPCG_EXACT_W_ROWS) {
        exact_hinv_rest(w, p, w->rdir, MPCG_EXACT_W_ROWS, -1, z);
        for (i = 0; i < nv; ++i) {
            z[i] += w->z0[i];
        }
    } else {
        exact_copy(z, w->z0, nv);
    }
    exact_sub_wstored(w, nv, w->rdir, z);
}

/* ---- R (packed by columns): R^T R = S ---------------------------------- */

#define MPCG_EXACT_COL(j) ((j) * ((j) + 1) / 2)

/** Solves R^T x = b in place (first q entries). */
static void exact_r_solve_t(const mpcg_exact_work *w, int q, mpcg_real *b)
{
    int j;
    for (j = 0; j < q; ++j) {
        const mpcg_real *col = w->r + MPCG_EXACT_COL(j);
        b[j] = (b[j] - exact_dot(col, b, j)) / col[j];
    }
}

/** Solves R x = b in place (first q entries): column axpys, two entries a statement pair
 * (the SLP vectoriser's form). */
static void exact_r_solve(const mpcg_exact_work *w, int q, mpcg_real *b)
{
    int i, j;
    for (j = q - 1; j >= 0; --j) {
        const mpcg_real *col = w->r + MPCG_EXACT_COL(j);
        const mpcg_real xj = b[j] / col[j];
        b[j] = xj;
        for (i = 0; i + 2 <= j; i += 2) {
            const mpcg_real b0 = b[i] - col[i] * xj;
            const mpcg_real b1 = b[i + 1] - col[i + 1] * xj;
            b[i] = b0;
            b[i + 1] = b1;
        }
        if (i < j) {
            b[i] -= col[i] * xj;
        }
    }
}

/**
 * Appends row @p id at position q = w->n_active: R gets the column [y; d],
 * `wa` row q must already hold H^-1 n_id (if q < MPCG_EXACT_W_ROWS).
 */
static int exact_push(mpcg_exact_work *w, int id, mpcg_real lam, const mpcg_real *y,
                      mpcg_real d)
{
    const int q = w->n_active;
    mpcg_real *col = w->r + MPCG_EXACT_COL(q);
    int i;
    if (q < 0 || q >= MPCG_EXACT_NACT_MAX) {
        return -1; /* cannot happen (at most 3 independent rows per foot): refuse, never overrun */
    }
    for (i = 0; i < q; ++i) {
        col[i] = y[i];
    }
    col[q] = d;
    w->active[q] = id;
    w->lam[q] = lam;
    w->amask[id / MPCG_EXACT_ROWS] |= 1 << (id % MPCG_EXACT_ROWS);
    w->n_active = q + 1;
    return 0;
}

/**
 * Removes the active row at position @p kd: shifts ids, multipliers and the
 * rows of `wa`, and re-triangularises R with Givens rotations (O(q^2)). A row that
 * moves into the last stored row of `wa` gets its H^-1 n (one solve).
 * Returns -1 (and changes nothing) unless 0 <= kd < q.
 */
static int exact_drop(mpcg_exact_work *w, const exact_prob *p, int kd)
{
    const int q = w->n_active;
    int id, j, l, i;
    mpcg_real *col = w->col;

    if (kd < 0 || kd >= q) {
        return -1;
    }
    id = w->active[kd];
    w->amask[id / MPCG_EXACT_ROWS] &= ~(1 << (id % MPCG_EXACT_ROWS));
    for (j = kd + 1; j < q; ++j) {
        /* Old column j becomes column c = j - 1 (j + 1 entries, one below the
         * diagonal); apply the rotations found so far, then zero entry c + 1. */
        const int c = j - 1;
        const mpcg_real *src = w->r + MPCG_EXACT_COL(j);
        mpcg_real *dst = w->r + MPCG_EXACT_COL(c);
        mpcg_real a, b, rr;
        for (i = 0; i <= j; ++i) {
            col[i] = src[i];
        }
        for (l = kd; l < c; ++l) {
            const mpcg_real x0 = col[l];
            const mpcg_real x1 = col[l + 1];
            col[l] = w->gc[l] * x0 + w->gs[l] * x1;
            col[l + 1] = w->gc[l] * x1 - w->gs[l] * x0;
        }
        a = col[c];
        b = col[c + 1];
        rr = MPCG_EXACT_SQRT(a * a + b * b);
        if (rr > (mpcg_real)0) {
            w->gc[c] = a / rr;
            w->gs[c] = b / rr;
        } else {
            w->gc[c] = 1;
            w->gs[c] = 0;
        }
        col[c] = rr;
        for (i = 0; i <= c; ++i) {
            dst[i] = col[i];
        }
        /* Shift the matching id, multiplier and row of W. */
        w->active[c] = w->active[j];
        w->lam[c] = w->lam[j];
#if MPCG_EXACT_W_ROWS > 0
        if (j < MPCG_EXACT_W_ROWS) {
            exact_copy(w->wa + c * p->nv, w->wa + j * p->nv, p->nv);
        } else if (c == MPCG_EXACT_W_ROWS - 1) {
            exact_hinv_normal(w, p, w->active[c], w->wa + c * p->nv);
        }
#else
        (void)p;
#endif
    }
    w->n_active = q - 1;
    return 0;
}

/**
 * lambda <- max(0, lambda - t rdir) (rounding must not make a multiplier
 * negative); the blocking row kd (if >= 0) gets exactly 0.
 */
static void exact_dual_update(mpcg_exact_work *w, int q, mpcg_real t, int kd)
{
    int i;
    for (i = 0; i < q; ++i) {
        const mpcg_real l = w->lam[i] - t * w->rdir[i];
        w->lam[i] = (l > (mpcg_real)0) ? l : (mpcg_real)0;
    }
    if (kd >= 0) {
        w->lam[kd] = 0;
    }
}

/* ---- structural linear dependence inside one foot ----------------------- */

/**
 * Decides whether row @p id is a linear combination of the active rows of its
 * foot. If so, writes the coefficients into rdir[0..q) (zero for rows of other
 * feet), so that n_id = sum_i rdir[i] n_active[i], and returns 1; else 0.
 */
static int exact_dependent(const mpcg_exact_work *w, int id, mpcg_real *rdir)
{
    const int q = w->n_active;
    const int foot = id / MPCG_EXACT_ROWS;
    const mpcg_real *np = exact_normal1[id % MPCG_EXACT_ROWS];
    int pos[3];
    mpcg_real gm[3][3];
    mpcg_real x[3];
    mpcg_real res[3];
    int nf = 0;
    int i, j, k;

    if (w->amask[foot] == 0) {
        return 0;
    }
    for (i = 0; i < q && nf < 3; ++i) {
        if (w->active[i] / MPCG_EXACT_ROWS == foot) {
            pos[nf++] = i;
        }
    }
    /* Normal equations G x = F^T n_p with the c = 1 normals (F: 3 x nf). */
    for (i = 0; i < nf; ++i) {
        const mpcg_real *ni = exact_normal1[w->active[pos[i]] % MPCG_EXACT_ROWS];
        for (j = 0; j <= i; ++j) {
            const mpcg_real *nj = exact_normal1[w->active[pos[j]] % MPCG_EXACT_ROWS];
            gm[i][j] = ni[0] * nj[0] + ni[1] * nj[1] + ni[2] * nj[2];
        }
        x[i] = ni[0] * np[0] + ni[1] * np[1] + ni[2] * np[2];
    }
    /* Cholesky of the (positive definite, at most 3 x 3) Gram matrix in place. */
    for (j = 0; j < nf; ++j) {
        mpcg_real d = gm[j][j];
        for (k = 0; k < j; ++k) {
            d -= gm[j][k] * gm[j][k];
        }
        d = MPCG_EXACT_SQRT(d);
        gm[j][j] = d;
        for (i = j + 1; i < nf; ++i) {
            mpcg_real s = gm[i][j];
            for (k = 0; k < j; ++k) {
                s -= gm[i][k] * gm[j][k];
            }
            gm[i][j] = s / d;
        }
    }
    for (i = 0; i < nf; ++i) {
        for (k = 0; k < i; ++k) {
            x[i] -= gm[i][k] * x[k];
        }
        x[i] /= gm[i][i];
    }
    for (i = nf - 1; i >= 0; --i) {
        for (k = i + 1; k < nf; ++k) {
            x[i] -= gm[k][i] * x[k];
        }
        x[i] /= gm[i][i];
    }
    res[0] = np[0];
    res[1] = np[1];
    res[2] = np[2];
    for (i = 0; i < nf; ++i) {
        const mpcg_real *ni = exact_normal1[w->active[pos[i]] % MPCG_EXACT_ROWS];
        res[0] -= x[i] * ni[0];
        res[1] -= x[i] * ni[1];
        res[2] -= x[i] * ni[2];
    }
    if (res[0] * res[0] + res[1] * res[1] + res[2] * res[2] > (mpcg_real)0.01) {
        return 0;
    }
    for (i = 0; i < q; ++i) {
        rdir[i] = 0;
    }
    for (i = 0; i < nf; ++i) {
        rdir[pos[i]] = x[i];
    }
    return 1;
}

/* ---- public API ---------------------------------------------------------- */

void mpcg_exact_default_settings(mpcg_exact_settings *s)
{
    if (s == 0) {
        return;
    }
    s->max_iter = 1000;
    s->warm_start = 1;
    s->reuse_factor = 0;
    s->compute_residuals = 1;
    s->tol_primal = MPCG_EXACT_TOL_PRIMAL_DEFAULT;
}

void mpcg_exact_init(mpcg_exact_work *w)
{
    if (w == 0) {
        return;
    }
    w->n_active = 0;
    w->n_guess = 0;
#if MPCG_EXACT_GROWS
    w->grows = 0;
#endif
    w->factor_nv = 0;
    w->feet = 0;
}

void mpcg_exact_set_feet(mpcg_exact_work *w, const int *feet)
{
    if (w != 0) {
        w->feet = feet;
    }
}

int mpcg_exact_set_active(mpcg_exact_work *w, const int *ids, int n)
{
    int i, cnt = 0;
    if (w == 0) {
        return 0;
    }
    if (ids == 0 || n < 0) {
        n = 0;
    }
    /* amask (rebuilt by every solve) serves as the "seen" bitmap here. */
    for (i = 0; i < MPCG_EXACT_M_MAX; ++i) {
        w->amask[i] = 0;
    }
    for (i = 0; i < n; ++i) {
        const int id = ids[i];
        int bit;
        if (id < 0 || id >= MPCG_EXACT_NGUESS_MAX) {
            continue;
        }
        bit = 1 << (id % MPCG_EXACT_ROWS);
        if (w->amask[id / MPCG_EXACT_ROWS] & bit) {
            continue;
        }
        w->amask[id / MPCG_EXACT_ROWS] |= bit;
        w->guess[cnt++] = id;
    }
    w->n_guess = cnt;
    return cnt;
}

int mpcg_exact_get_active(const mpcg_exact_work *w, int *ids)
{
    int i;
    if (w == 0 || ids == 0) {
        return 0;
    }
    for (i = 0; i < w->n_guess; ++i) {
        ids[i] = w->guess[i];
    }
    return w->n_guess;
}

void mpcg_exact_get_dual(const mpcg_exact_work *w, int m, mpcg_real *lam)
{
    int i;
    if (w == 0 || lam == 0 || m < 0 || m > MPCG_EXACT_M_MAX) {
        return;
    }
    for (i = 0; i < MPCG_EXACT_ROWS * m; ++i) {
        lam[i] = 0;
    }
    for (i = 0; i < w->n_active; ++i) {
        if (w->active[i] < MPCG_EXACT_ROWS * m) {
            lam[w->active[i]] = w->lam[i];
        }
    }
}

const char *mpcg_exact_status_message(int status)
{
    switch (status) {
    case MPCG_EXACT_SOLVED:
        return "solved";
    case MPCG_EXACT_MAX_ITER:
        return "iteration budget reached";
    case MPCG_EXACT_NUMERICAL_ERROR:
        return "numerical error (H not positive definite or step breakdown)";
    case MPCG_EXACT_INVALID_INPUT:
        return "invalid input";
    default:
        return "unknown status";
    }
}

/** Fills info for an early exit; z = 0. */
static int exact_fail(int status, int nv, mpcg_real *z, mpcg_exact_info *info)
{
    int i;
    if (z != 0) {
        for (i = 0; i < nv; ++i) {
            z[i] = 0;
        }
    }
    if (info != 0) {
        info->status = status;
        info->iterations = 0;
        info->n_active = 0;
        info->primal_residual = 0;
        info->dual_residual = -1;
        info->objective = 0;
    }
    return status;
}

/* Warm start, add the guess: each stored row (filtered: in range, not yet active,
 * independent) joins the active set with multiplier 0. */
static void exact_warm_add_guess(mpcg_exact_work *w, const exact_prob *p)
{
    int gi, i;
    for (gi = 0; gi < w->n_guess; ++gi) {
        const int id = w->guess[gi];
        const int q = w->n_active;
        mpcg_real *wrow = w->step; /* H^-1 n_id, then kept as row q of W if there is room */
        mpcg_real spp, d2;
        if (id >= MPCG_EXACT_ROWS * p->m) {
            continue;
        }
        if ((w->amask[id / MPCG_EXACT_ROWS] >> (id % MPCG_EXACT_ROWS)) & 1) {
            continue;
        }
        if (exact_dependent(w, id, w->rdir)) {
            continue;
        }
#if MPCG_EXACT_GROWS
        if (w->grows) {
            exact_g_normal(w, p, id, wrow);
            for (i = 0; i < q; ++i) {
                w->y[i] = exact_gdot(p, w->active[i], w->wa + i * p->nv, id, wrow);
            }
            spp = exact_gdot(p, id, wrow, id, wrow);
        } else
#endif
        {
            exact_hinv_normal(w, p, id, wrow);
            for (i = 0; i < q; ++i) {
                w->y[i] = exact_cdot(p, w->active[i], wrow);
            }
            spp = exact_cdot(p, id, wrow);
        }
        exact_r_solve_t(w, q, w->y);
        d2 = spp;
        for (i = 0; i < q; ++i) {
            d2 -= w->y[i] * w->y[i];
        }
        if (!(d2 > MPCG_EXACT_TOL_PIVOT * spp)) {
            continue; /* numerically dependent: leave it out */
        }
        exact_store_w(w, q, p->nv, wrow);
        if (exact_push(w, id, (mpcg_real)0, w->y, MPCG_EXACT_SQRT(d2)) != 0) {
            break;
        }
    }
}

/* Warm start, drop negative multipliers: solve S lambda = b_A - N_A z0 and drop the most
 * negative row until lambda >= 0 (rounding-negative ones set to 0). Returns the
 * iterations used. */
static int exact_warm_drop_negative(mpcg_exact_work *w, const exact_prob *p)
{
    int i, iters = 1;
    for (;;) {
        const int q = w->n_active;
        int kmin = -1;
        mpcg_real lmin, lmax = 0;
        for (i = 0; i < q; ++i) {
            const int id = w->active[i];
            w->lam[i] = exact_rhs(p, id) - exact_cdot(p, id, w->z0);
        }
        exact_r_solve_t(w, q, w->lam);
        exact_r_solve(w, q, w->lam);
        for (i = 0; i < q; ++i) {
            if (w->lam[i] > lmax) {
                lmax = w->lam[i];
            }
        }
        /* Multipliers that are negative only by rounding are set to 0, not dropped
         * (else a re-solve of the same problem would drop and re-add them). */
        lmin = -MPCG_EXACT_TOL_LAM * lmax;
        for (i = 0; i < q; ++i) {
            if (w->lam[i] < lmin) {
                lmin = w->lam[i];
                kmin = i;
            }
        }
        if (kmin < 0) {
            for (i = 0; i < q; ++i) {
                if (w->lam[i] < (mpcg_real)0) {
                    w->lam[i] = 0;
                }
            }
            break;
        }
        (void)exact_drop(w, p, kmin); /* 0 <= kmin < q */
        ++iters;
        if (w->n_active == 0) {
            break;
        }
    }
    return iters;
}

/** Initializer of the six rows' distances (n^T f - b) / |n| of the forces f of foot k
 *  (negative: violated), in row order: the one formula of every sweep over the rows (an
 *  initializer, not a function, so that the values stay in registers). */
#define MPCG_EXACT_FOOT_DIST(p, f, k)                                                       \
    {                                                                                      \
        ((f)[2] + (p)->c * (f)[0]) * (p)->pscale, ((f)[2] - (p)->c * (f)[0]) * (p)->pscale, \
        ((f)[2] + (p)->c * (f)[1]) * (p)->pscale, ((f)[2] - (p)->c * (f)[1]) * (p)->pscale, \
        (f)[2], (p)->fmax[k] - (f)[2]                                                      \
    }

/**
 * The most violated inactive row of foot k at z whose violation, as a distance
 * (n^T f - b) / |n|, is below *best: its row (and *best lowered to its distance), or -1.
 */
static int exact_foot_violated(const mpcg_exact_work *w, const exact_prob *p,
                               const mpcg_real *z, int k, mpcg_real *best)
{
    const mpcg_real *f = z + 3 * k;
    const mpcg_real v[MPCG_EXACT_ROWS] = MPCG_EXACT_FOOT_DIST(p, f, k);
    const int mask = w->amask[k];
    int r, best_r = -1;
    MPCG_UNROLL
    for (r = 0; r < MPCG_EXACT_ROWS; ++r) {
        if (v[r] < *best && !((mask >> r) & 1)) {
            *best = v[r];
            best_r = r;
        }
    }
    return best_r;
}

/* Warm start, the rows violated at z: for each foot, its most violated row that is not
 * active (a distance below -tol), appended to the guess after its first n ids, in foot
 * order. Returns the guess's new length. */
static int exact_warm_violated(mpcg_exact_work *w, const exact_prob *p, const mpcg_real *z,
                               mpcg_real tol, int n)
{
    int k;
    for (k = 0; k < p->m && n < MPCG_EXACT_NGUESS_MAX; ++k) {
        mpcg_real best = -tol;
        const int r = exact_foot_violated(w, p, z, k, &best);
        if (r >= 0) {
            w->guess[n++] = MPCG_EXACT_ROWS * k + r;
        }
    }
    return n;
}

/** Distance of row @p id from its bound at z (negative: violated), as the row sweep
 * measures it. */
static mpcg_real exact_distance(const exact_prob *p, int id, const mpcg_real *z)
{
    const mpcg_real v = exact_cdot(p, id, z) - exact_rhs(p, id);
    return ((id % MPCG_EXACT_ROWS) < 4) ? v * p->pscale : v;
}

/** 1 if @p id is already in guess[0..n) (round 0 runs before any row is active). */
static int exact_guessed(const mpcg_exact_work *w, int id, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (w->guess[i] == id) {
            return 1;
        }
    }
    return 0;
}

/* Warm start, round 0's neighbours (see mpcg_exact_set_feet()): for each row in
 * guess[0..n) (violated at z0), the same row of the same leg one step earlier and later,
 * when its slack at z0 is below half that row's violation. Returns the guess's new length.
 * The feet are distinct and ascending, at most 4 a step, so the feet one step away from
 * foot k lie within k - 4 .. k + 4. */
static int exact_warm_neighbours(mpcg_exact_work *w, const exact_prob *p, int n)
{
    const int n0 = n;
    int i, j;
    for (i = 0; i < n0 && w->feet != 0; ++i) {
        const int k = w->guess[i] / MPCG_EXACT_ROWS, row = w->guess[i] % MPCG_EXACT_ROWS;
        const int jl = (k > 4) ? k - 4 : 0, jh = (k + 5 < p->m) ? k + 5 : p->m;
        const mpcg_real viol = exact_distance(p, w->guess[i], w->z0);
        for (j = jl; j < jh && n < MPCG_EXACT_NGUESS_MAX; ++j) {
            const int d = w->feet[j] - w->feet[k]; /* same leg one step away: +-4 */
            const int id = MPCG_EXACT_ROWS * j + row;
            mpcg_real s;
            if (d != 4 && d != -4) {
                continue;
            }
            s = exact_distance(p, id, w->z0);
            if (s >= (mpcg_real)0 && s < (mpcg_real)-0.5 * viol && !exact_guessed(w, id, n)) {
                w->guess[n++] = id;
            }
        }
    }
    return n;
}

/**
 * Warm start in rounds from z = z0. A round adds, as one batch with multiplier 0, rows
 * violated at z (round 0: the stored rows when @p own, else the stored rows violated at
 * z0 and then each foot's most violated row; later rounds: each foot's most violated row
 * at the new z), solves for the multipliers of the equality-constrained problem, drops
 * the most negative multiplier until lambda >= 0 and sets z = z0 + W^T lambda. Rounds
 * stop when nothing new joins, the objective does not grow or the budget is spent; the
 * start is dual feasible, so the dual loop takes over from there. Each round counts one
 * iteration plus one per row it drops. With @p pdas_ok (and the PDAS phase built in),
 * rounds also stop before a batch that would bring the active rows to MPCG_EXACT_PDAS_AT:
 * every row of a batch after round 0 is violated at z, so the dual loop's first test hands
 * the set to the phase. Returns the iterations used.
 */
static int exact_warm_start(mpcg_exact_work *w, const exact_prob *p,
                            const mpcg_exact_settings *set, int own, int pdas_ok, mpcg_real *z)
{
    const int nv = p->nv;
    int i, n = 0, iters = 0;
    mpcg_real gain = -1;
    for (i = 0; i < w->n_guess; ++i) { /* the stored rows (violated at z0), in order */
        const int id = w->guess[i];
        if (id < MPCG_EXACT_ROWS * p->m
            && (own || exact_distance(p, id, w->z0) < -set->tol_primal)) {
            w->guess[n++] = id;
        }
    }
    exact_copy(z, w->z0, nv);
    while (iters < set->max_iter) {
        const int q0 = w->n_active;
        mpcg_real f = 0; /* 2 (f(z) - f(z0)) = lambda^T (b_A - N_A^T z0) */
        w->n_guess = (own && n > 0) ? n : exact_warm_violated(w, p, z, set->tol_primal, n);
        if (iters == 0 && !own) {
            w->n_guess = exact_warm_neighbours(w, p, w->n_guess);
        }
#if MPCG_EXACT_GROWS
        if (q0 == 0) {
            w->grows = w->n_guess >= MPCG_EXACT_GROWS_AT; /* round 0, no row active yet */
        }
#endif
#if MPCG_EXACT_HAVE_PDAS
        if (pdas_ok && iters > 0 && set->max_iter - iters >= MPCG_EXACT_PDAS_MAX_ITER
            && w->n_active + w->n_guess >= MPCG_EXACT_PDAS_AT) {
            break; /* a large set: the dual loop hands it to the PDAS phase */
        }
#else
        (void)pdas_ok;
#endif
        n = 0;
        exact_warm_add_guess(w, p);
        if (w->n_active == q0) {
            break; /* nothing (new) violated, or only dependent rows */
        }
        iters += exact_warm_drop_negative(w, p);
        exact_z_from_lam(w, p, z);
        for (i = 0; i < w->n_active; ++i) {
            const int id = w->active[i];
            f += w->lam[i] * (exact_rhs(p, id) - exact_cdot(p, id, w->z0));
        }
        if (!(f > gain)) {
            break; /* no progress: the dual loop goes on from here */
        }
        gain = f;
    }
    return iters;
}

/**
 * One step of iterative refinement of the final equality-constrained solve:
 * dlam = S^-1 (b_A - N_A z), lambda += dlam, z += W^T dlam. Restores the
 * active rows to equality to working precision (matters in float, where
 * S = N_A^T H^-1 N_A is ill-conditioned for large active sets).
 */
static void exact_refine(mpcg_exact_work *w, const exact_prob *p, mpcg_real *z)
{
    const int q = w->n_active;
    int i;
    if (q == 0) {
        return;
    }
    for (i = 0; i < q; ++i) {
        const int id = w->active[i];
        w->y[i] = exact_rhs(p, id) - exact_cdot(p, id, z);
    }
    exact_r_solve_t(w, q, w->y);
    exact_r_solve(w, q, w->y);
    for (i = 0; i < q; ++i) {
        const mpcg_real l0 = w->lam[i];
        const mpcg_real l = l0 + w->y[i];
        w->lam[i] = (l > (mpcg_real)0) ? l : (mpcg_real)0;
        w->rdir[i] = l0 - w->lam[i];
    }
#if MPCG_EXACT_GROWS
    if (w->grows) {
        exact_sub_wt_g(w, p, w->rdir, z);
        return;
    }
#endif
    if (q > MPCG_EXACT_W_ROWS) {
        exact_hinv_rest(w, p, w->rdir, MPCG_EXACT_W_ROWS, -1, w->step);
        for (i = 0; i < p->nv; ++i) {
            z[i] += w->step[i];
        }
    }
    exact_sub_wstored(w, p->nv, w->rdir, z);
}

/**
 * Most violated inactive row at z (violation measured as a distance,
 * (n^T f - b) / |n|), or -1 if none is violated by more than tol.
 */
static int exact_most_violated(const mpcg_exact_work *w, const exact_prob *p,
                               const mpcg_real *z, mpcg_real tol)
{
    mpcg_real best = -tol;
    int best_id = -1;
    int k;
    for (k = 0; k < p->m; ++k) {
        const int r = exact_foot_violated(w, p, z, k, &best);
        if (r >= 0) {
            best_id = MPCG_EXACT_ROWS * k + r;
        }
    }
    return best_id;
}

static int exact_core(mpcg_exact_work *w, const exact_prob *pr, const mpcg_real *H,
                      const mpcg_real *g, const mpcg_exact_settings *sp, mpcg_real *z,
                      mpcg_exact_info *info);

/** Max over rows of max(0, b - n^T f) (info.primal_residual, N) into *raw, and the same
 *  as a Euclidean distance, (b - n^T f) / |n|, into *dist. */
static void exact_residuals(const exact_prob *p, const mpcg_real *z, mpcg_real *raw,
                            mpcg_real *dist)
{
    mpcg_real pres = 0, pdist = 0;
    int k, r;
    for (k = 0; k < p->m; ++k) {
        const mpcg_real *f = z + 3 * k;
        MPCG_UNROLL
        for (r = 0; r < MPCG_EXACT_ROWS; ++r) {
            const mpcg_real v = exact_rhs(p, MPCG_EXACT_ROWS * k + r) - exact_row_dot(r, p->c, f);
            const mpcg_real d = (r < 4) ? v * p->pscale : v;
            if (v > pres) {
                pres = v;
            }
            if (!(d <= pdist)) { /* NaN counts as the worst */
                pdist = d;
            }
        }
    }
    *raw = pres;
    *dist = pdist;
}

/** 1 if z may be reported as solved, from its residuals res (exact_residuals' raw and
 *  distance): finite, and every row within MPCG_EXACT_TOL_SOLVED (see mpcg_exact.h) as a
 *  distance. */
static int exact_accept(const exact_prob *p, const mpcg_real *res, mpcg_real tol_primal)
{
    mpcg_real fmax = 1;
    int k;
    for (k = 0; k < p->m; ++k) {
        fmax = (p->fmax[k] > fmax) ? p->fmax[k] : fmax;
    }
    return exact_is_finite(res[0]) && res[1] <= MPCG_EXACT_TOL_SOLVED(tol_primal, fmax);
}

/** Fills info's residuals and objective for the returned z (rows of the active set, and
 *  the row being added when the budget ran out, pend_id >= 0, with its multiplier); res:
 *  z's primal residuals (exact_finish). */
static void exact_report(mpcg_exact_work *w, const exact_prob *pr, int compute_residuals,
                         const mpcg_real *H, const mpcg_real *g, const mpcg_real *z,
                         int pend_id, mpcg_real pend_lam, const mpcg_real *res,
                         mpcg_exact_info *info)
{
    const exact_prob prob = *pr;
    const int nv = prob.nv;
    int i, j;
    info->n_active = w->n_active;
    info->primal_residual = res[0];
    if (compute_residuals) {
        /* step <- H z; wp <- H z + g - N^T lambda. */
        mpcg_real dres = 0, obj = 0;
#ifdef MPCG_EXACT_RICCATI
        (void)H;
        mpcg_ric_multiply(prob.ric, z, w->step);
#else
        mpcg_symv_upper(H, nv, z, w->step);
#endif
        for (i = 0; i < nv; ++i) {
            obj += z[i] * ((mpcg_real)0.5 * w->step[i] + g[i]);
            w->wp[i] = w->step[i] + g[i];
        }
        for (j = 0; j < w->n_active; ++j) {
            const int id = w->active[j];
            exact_row_axpy(id % MPCG_EXACT_ROWS, prob.c, -w->lam[j],
                           w->wp + 3 * (id / MPCG_EXACT_ROWS));
        }
        if (pend_id >= 0) {
            exact_row_axpy(pend_id % MPCG_EXACT_ROWS, prob.c, -pend_lam,
                           w->wp + 3 * (pend_id / MPCG_EXACT_ROWS));
        }
        for (i = 0; i < nv; ++i) {
            const mpcg_real a = MPCG_EXACT_FABS(w->wp[i]);
            if (a > dres) {
                dres = a;
            }
        }
        info->dual_residual = dres;
        info->objective = obj;
    } else {
        /* f(z) = f(z0) + 1/2 (z - z0)^T H (z - z0), H (z - z0) = N^T lambda. */
        mpcg_real obj = 0;
        for (i = 0; i < nv; ++i) {
            obj += g[i] * w->z0[i];
        }
        for (j = 0; j < w->n_active; ++j) {
            const int id = w->active[j];
            obj += w->lam[j] * (exact_cdot(&prob, id, z) - exact_cdot(&prob, id, w->z0));
        }
        if (pend_id >= 0) {
            obj += pend_lam
                   * (exact_cdot(&prob, pend_id, z) - exact_cdot(&prob, pend_id, w->z0));
        }
        info->dual_residual = -1;
        info->objective = (mpcg_real)0.5 * obj;
    }
}

/* Checks the arguments both entry points share and fills prob and set; returns -1 if
 * they are valid, else the status already reported through exact_fail. */
static int exact_setup(mpcg_exact_work *w, int m, const void *h, const mpcg_real *g,
                       mpcg_real mu, const mpcg_real *fmax, const mpcg_exact_settings *s,
                       mpcg_real *z, mpcg_exact_info *info, exact_prob *prob,
                       mpcg_exact_settings *set)
{
    int nv, i, k, bad = 0;
    if (s != 0) {
        *set = *s;
    } else {
        mpcg_exact_default_settings(set);
    }
    if (m < 1 || m > MPCG_EXACT_M_MAX) {
        return exact_fail(MPCG_EXACT_INVALID_INPUT, 0, z, info);
    }
    nv = 3 * m;
    if (w == 0 || h == 0 || g == 0 || fmax == 0 || z == 0) {
        return exact_fail(MPCG_EXACT_INVALID_INPUT, nv, z, info);
    }
    if (!(mu >= MPCG_EXACT_MU_MIN && mu <= MPCG_EXACT_MU_MAX)) {
        return exact_fail(MPCG_EXACT_INVALID_INPUT, nv, z, info);
    }
    for (k = 0; k < m; ++k) {
        bad |= !(fmax[k] > (mpcg_real)0) || !exact_is_finite(fmax[k]);
    }
    for (i = 0; i < nv; ++i) {
        bad |= !exact_is_finite(g[i]);
    }
    /* H is checked by its factorisation (a non-finite entry always makes a pivot
     * fail), and scanned only then. */
    if (bad) {
        return exact_fail(MPCG_EXACT_INVALID_INPUT, nv, z, info);
    }
    prob->m = m;
    prob->nv = nv;
    prob->c = (mpcg_real)1 / mu;
    prob->pscale = (mpcg_real)1 / MPCG_EXACT_SQRT((mpcg_real)1 + prob->c * prob->c);
    prob->fmax = fmax;
    if (set->max_iter < 0) {
        set->max_iter = 0;
    }
    return -1;
}

#ifndef MPCG_EXACT_RICCATI
int mpcg_exact_solve(mpcg_exact_work *w, int m, const mpcg_real *H,
                     const mpcg_real *g, mpcg_real mu, const mpcg_real *fmax,
                     const mpcg_exact_settings *s, mpcg_real *z,
                     mpcg_exact_info *info)
{
    mpcg_exact_settings set;
    exact_prob prob;
    int nv, i, j;
    const int st = exact_setup(w, m, H, g, mu, fmax, s, z, info, &prob, &set);
    if (st >= 0) {
        return st;
    }
    nv = prob.nv;
    /* ---- factor H = U^T U ---- */
    if (!(set.reuse_factor && w->factor_nv == nv)) {
        w->factor_nv = 0;
        for (i = 0; i < nv; ++i) {
            const mpcg_real *hi = H + i * nv;
            mpcg_real *ui = w->u + i * nv;
            for (j = i; j < nv; ++j) {
                ui[j] = hi[j];
            }
        }
        if (mpcg_chol_upper(w->u, nv, w->udinv) != 0) {
            int bad = 0;
            for (i = 0; i < nv; ++i) {
                const mpcg_real *hi = H + i * nv;
                for (j = i; j < nv; ++j) {
                    bad |= !exact_is_finite(hi[j]);
                }
            }
            w->n_active = 0;
            w->n_guess = 0;
            return exact_fail(bad ? MPCG_EXACT_INVALID_INPUT : MPCG_EXACT_NUMERICAL_ERROR, nv,
                              z, info);
        }
        w->factor_nv = nv;
    }
    return exact_core(w, &prob, H, g, &set, z, info);
}
#else
int mpcg_exact_solve_stagewise(mpcg_exact_work *w, mpcg_ric *H, const mpcg_real *g,
                               mpcg_real mu, const mpcg_real *fmax,
                               const mpcg_exact_settings *s, mpcg_real *z,
                               mpcg_exact_info *info)
{
    mpcg_exact_settings set;
    exact_prob prob;
    const int st = exact_setup(w, H ? H->m : 0, H, g, mu, fmax, s, z, info, &prob, &set);
    if (st >= 0) {
        return st;
    }
    if (!H->factored) { /* mpcg_ric_factor() not run or failed */
        return exact_fail(MPCG_EXACT_INVALID_INPUT, prob.nv, z, info);
    }
    prob.ric = H;
    return exact_core(w, &prob, 0, g, &set, z, info);
}
#endif

/* The unconstrained minimiser z0 = -H^-1 g, and an empty active set. Returns 1 if the
 * stored set is this solver's own last active set (exact_start). */
static int exact_unconstrained(mpcg_exact_work *w, const exact_prob *prob, const mpcg_real *g)
{
    const int m = prob->m, nv = prob->nv;
    int i, k, own = w->n_guess == w->n_active;
    for (i = 0; i < w->n_guess && own; ++i) {
        own = w->guess[i] == w->active[i];
    }
    for (i = 0; i < nv; ++i) {
        w->z0[i] = -g[i];
    }
#ifdef MPCG_EXACT_RICCATI
    mpcg_ric_solve(prob->ric, w->z0, prob->ric->n - 1);
#else
    mpcg_trsv_upper_t(w->u, w->udinv, nv, 0, w->z0);
    mpcg_trsv_upper(w->u, w->udinv, nv, w->z0);
#endif
    w->n_active = 0;
    for (k = 0; k < m; ++k) {
        w->amask[k] = 0;
    }
#if MPCG_EXACT_GROWS
    w->grows = 0; /* no row yet (a warm start chooses, see MPCG_EXACT_GROWS) */
#endif
    return own;
}

/* Start from z0: a warm (rows violated at z0 and the stored active set, exact_warm_start)
 * or cold (z = z0) start. The stored set is taken whole when it is this solver's own last
 * active set (own: a re-solve or a slowly varying problem with the same rows), else only
 * its rows violated at z0 (a set mapped from another problem, e.g. the MPC shift). Returns
 * the iterations used. */
static int exact_start(mpcg_exact_work *w, const exact_prob *prob, int own,
                       const mpcg_exact_settings *set, mpcg_real *z)
{
    if (set->warm_start) {
        return exact_warm_start(w, prob, set, own, 1, z);
    }
    exact_copy(z, w->z0, prob->nv);
    return 0;
}

/* Step direction in the dual: y = R^-T N_A^T H^-1 n_p, rdir = S^-1 N_A^T H^-1 n_p = R^-1 y
 * and d2 = n_p^T H^-1 n_p - |y|^2. Returns 1 when row p depends on the active rows
 * (structurally or numerically). */
static int exact_step_direction(mpcg_exact_work *w, const exact_prob *prob, int p, mpcg_real *d2)
{
    const int q = w->n_active;
    int i, dep = exact_dependent(w, p, w->rdir);
    if (!dep) {
        const mpcg_real spp = exact_cdot(prob, p, w->wp);
        mpcg_real d = spp;
        for (i = 0; i < q; ++i) {
            w->y[i] = exact_cdot(prob, w->active[i], w->wp);
        }
        exact_r_solve_t(w, q, w->y);
        for (i = 0; i < q; ++i) {
            d -= w->y[i] * w->y[i];
            w->rdir[i] = w->y[i];
        }
        exact_r_solve(w, q, w->rdir);
        *d2 = d;
        if (!(d > MPCG_EXACT_TOL_PIVOT * spp)) {
            dep = 1; /* numerically dependent */
        }
    }
    return dep;
}

/* Dual step length: the largest t1 keeping lambda - t1 rdir >= 0 (MPCG_EXACT_BIG when no
 * multiplier blocks) and in *kd its blocking row, or -1. */
static mpcg_real exact_dual_step_length(const mpcg_exact_work *w, int q, int *kd)
{
    mpcg_real t1 = MPCG_EXACT_BIG;
    int i;
    *kd = -1;
    for (i = 0; i < q; ++i) {
        if (w->rdir[i] > (mpcg_real)0) {
            const mpcg_real t = w->lam[i] / w->rdir[i];
            if (t < t1) {
                t1 = t;
                *kd = i;
            }
        }
    }
    return t1;
}

/* Primal step length: step = H^-1 (n_p - N_A rdir) = wp - W^T rdir (the rows of W not
 * stored by one solve of n_p minus their part) and the t2 >= 0 that makes row p hold with
 * equality. Returns 0, or MPCG_EXACT_NUMERICAL_ERROR. */
static int exact_primal_step_length(mpcg_exact_work *w, const exact_prob *prob, int p,
                                    const mpcg_real *z, mpcg_real *t2)
{
    const int nv = prob->nv;
    mpcg_real ns, viol, t;
    if (w->n_active > MPCG_EXACT_W_ROWS) {
        exact_hinv_rest(w, prob, w->rdir, MPCG_EXACT_W_ROWS, p, w->step);
    } else {
        exact_copy(w->step, w->wp, nv);
    }
    exact_sub_wstored(w, nv, w->rdir, w->step);
    ns = exact_cdot(prob, p, w->step);
    if (!(ns > (mpcg_real)0)) {
        return MPCG_EXACT_NUMERICAL_ERROR;
    }
    viol = exact_cdot(prob, p, z) - exact_rhs(prob, p);
    t = -viol / ns;
    if (t < (mpcg_real)0) {
        t = 0;
    }
    if (!exact_is_finite(t)) {
        return MPCG_EXACT_NUMERICAL_ERROR; /* step length overflowed */
    }
    *t2 = t;
    return 0;
}

/* Take the full step and add: z += t2 step, lambda follows and row p becomes active with
 * multiplier lam_p. Returns MPCG_EXACT_SOLVED, or MPCG_EXACT_NUMERICAL_ERROR. */
static int exact_full_step_add(mpcg_exact_work *w, const exact_prob *prob, int p, mpcg_real t2,
                               mpcg_real lam_p, mpcg_real d2, mpcg_real *z)
{
    const int q = w->n_active, nv = prob->nv;
    int i;
    for (i = 0; i < nv; ++i) {
        z[i] += t2 * w->step[i];
    }
    exact_dual_update(w, q, t2, -1);
    exact_store_w(w, q, nv, w->wp);
    if (exact_push(w, p, lam_p, w->y, MPCG_EXACT_SQRT(d2)) != 0) {
        return MPCG_EXACT_NUMERICAL_ERROR;
    }
    return MPCG_EXACT_SOLVED;
}

/* Take the partial step and drop: z += t1 step, lambda follows and row kd
 * (0 <= kd < q) leaves the active set. */
static void exact_partial_step_drop(mpcg_exact_work *w, const exact_prob *prob, mpcg_real t1,
                                    int kd, mpcg_real *z)
{
    const int nv = prob->nv;
    int i;
    for (i = 0; i < nv; ++i) {
        z[i] += t1 * w->step[i];
    }
    exact_dual_update(w, w->n_active, t1, kd);
    (void)exact_drop(w, prob, kd);
}

/* Adds the most violated row p: dual-only steps (p dependent: a row leaves), partial steps
 * (a blocking row leaves) and a final full step (p joins). Counts iterations in *iter;
 * termination when the budget runs out mid-way reports p and its multiplier in *pend_id,
 * *pend_lam. Returns MPCG_EXACT_SOLVED (p added), _MAX_ITER or _NUMERICAL_ERROR. */
static int exact_add_row(mpcg_exact_work *w, const exact_prob *prob, int max_iter, int p,
                         mpcg_real *z, int *iter, int *pend_id, mpcg_real *pend_lam)
{
    mpcg_real lam_p = 0;
    exact_hinv_normal(w, prob, p, w->wp);
    for (;;) {
        const int q = w->n_active;
        int dep, kd;
        mpcg_real t1, d2 = 0, t2 = 0;
        if (*iter >= max_iter) {
            *pend_id = p;
            *pend_lam = lam_p;
            return MPCG_EXACT_MAX_ITER;
        }
        ++*iter;
        dep = exact_step_direction(w, prob, p, &d2);
        t1 = exact_dual_step_length(w, q, &kd);
        if (dep) {
            /* Pure dual step: z does not move, a row of the foot leaves. */
            if (kd < 0) {
                return MPCG_EXACT_NUMERICAL_ERROR; /* would be infeasible */
            }
            exact_dual_update(w, q, t1, kd);
            lam_p += t1;
            if (exact_drop(w, prob, kd) != 0) {
                return MPCG_EXACT_NUMERICAL_ERROR;
            }
            continue;
        }
        if (exact_primal_step_length(w, prob, p, z, &t2) != 0) {
            return MPCG_EXACT_NUMERICAL_ERROR;
        }
        if (kd < 0 || t2 <= t1) {
            /* Full step: p becomes active (also when no multiplier blocks, however
             * long the step: t1 = big then only marks "no blocking row"). */
            lam_p += t2;
            return exact_full_step_add(w, prob, p, t2, lam_p, d2, z);
        }
        exact_partial_step_drop(w, prob, t1, kd, z);
        lam_p += t1;
    }
}

/* Finish and refine: recompute z from the multipliers (removes drift) and refine once
 * (not after the PDAS phase, whose z solves its equality QP directly),
 * zero a non-finite z, check every row (z's primal residuals into res[0..1]: raw, distance),
 * and keep the active set for the next warm start. Returns the final status. */
static int exact_finish(mpcg_exact_work *w, const exact_prob *prob, mpcg_real tol_primal,
                        int status, int from_pdas, mpcg_real *z, mpcg_real *res)
{
    const int nv = prob->nv;
    int i, bad = 0;
    if (status == MPCG_EXACT_SOLVED && !from_pdas) { /* (PDAS keeps no W, R: its z is exact) */
        exact_z_from_lam(w, prob, z);
        exact_refine(w, prob, z);
    }
    for (i = 0; i < nv; ++i) {
        bad |= !exact_is_finite(z[i]);
    }
    if (bad) {
        w->n_active = 0;
        w->n_guess = 0;
        status = MPCG_EXACT_NUMERICAL_ERROR;
        for (i = 0; i < nv; ++i) {
            z[i] = 0;
        }
    }
    exact_residuals(prob, z, &res[0], &res[1]);
    if (status == MPCG_EXACT_SOLVED && !exact_accept(prob, res, tol_primal)) {
        status = MPCG_EXACT_NUMERICAL_ERROR; /* the answer does not satisfy every row */
    }
    if (status == MPCG_EXACT_NUMERICAL_ERROR) {
        w->n_guess = 0;
    } else {
        for (i = 0; i < w->n_active; ++i) {
            w->guess[i] = w->active[i];
        }
        w->n_guess = w->n_active;
    }
    return status;
}

/* ---- PDAS phase (stage-wise builds, see MPCG_EXACT_PDAS_AT in mpcg_exact.h) -------- */
#if MPCG_EXACT_HAVE_PDAS

/** Rows are numerically dependent on a foot's earlier ones when their remainder after
 *  projection is below this fraction of their norm (the structural minimum is 0.577). */
#define MPCG_EXACT_PDAS_TOL_DEP ((mpcg_real)1e-3)

/** n = the normal of @p row (c = 1/mu). */
static void pdas_normal(mpcg_real c, int row, mpcg_real *n)
{
    int a;
    for (a = 0; a < 3; ++a) {
        n[a] = exact_normal1[row][a];
    }
    n[0] *= c;
    n[1] *= c;
}

/** T of foot k: an orthonormal basis of the complement of the span of its nr normals
 *  (the identity when no row is active, so that the rows are those of H). */
static void pdas_null_basis(mpcg_exact_pdas *pd, int k)
{
    mpcg_real *t = pd->t[k];
    const mpcg_real *q = pd->q[k];
    int a, im = 0;
    for (a = 0; a < 9; ++a) {
        t[a] = (a % 4 == 0) ? (mpcg_real)1 : (mpcg_real)0;
    }
    if (pd->nr[k] == 1) { /* t1 = e_im minus its q part, t2 = q x t1 */
        mpcg_real s, t1[3];
        for (a = 1; a < 3; ++a) {
            im = (MPCG_EXACT_FABS(q[a]) < MPCG_EXACT_FABS(q[im])) ? a : im;
        }
        for (a = 0; a < 3; ++a) {
            t1[a] = ((a == im) ? (mpcg_real)1 : (mpcg_real)0) - q[im] * q[a];
        }
        s = (mpcg_real)1 / MPCG_EXACT_SQRT(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
        for (a = 0; a < 3; ++a) {
            t[3 * a] = t1[a] * s;
        }
        t[1] = q[1] * t[6] - q[2] * t[3];
        t[4] = q[2] * t[0] - q[0] * t[6];
        t[7] = q[0] * t[3] - q[1] * t[0];
    } else if (pd->nr[k] == 2) { /* t = q0 x q1 */
        t[0] = q[1] * q[5] - q[2] * q[4];
        t[3] = q[2] * q[3] - q[0] * q[5];
        t[6] = q[0] * q[4] - q[1] * q[3];
    }
}

/** Foot k's active rows from the candidates cand[0..nc) in order: Gram-Schmidt keeps each
 *  row independent of the ones before it (at most 3), giving Q, R (N_A = Q R), the
 *  particular forces fp = Q R^-T b_A and the null basis T. */
static void pdas_foot_rows(mpcg_exact_pdas *pd, const exact_prob *p, int k,
                           const unsigned char *cand, int nc)
{
    mpcg_real *q = pd->q[k], *rr = pd->rr[k], beta[3];
    int i, l, a, nr = 0;
    for (i = 0; i < nc && nr < 3; ++i) {
        mpcg_real n[3], v[3], nn, s;
        pdas_normal(p->c, cand[i], n);
        for (a = 0; a < 3; ++a) {
            v[a] = n[a];
        }
        for (l = 0; l < nr; ++l) {
            const mpcg_real d = q[3 * l] * n[0] + q[3 * l + 1] * n[1] + q[3 * l + 2] * n[2];
            rr[3 * l + nr] = d;
            for (a = 0; a < 3; ++a) {
                v[a] -= d * q[3 * l + a];
            }
        }
        nn = MPCG_EXACT_SQRT(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        s = MPCG_EXACT_SQRT(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (!(s > MPCG_EXACT_PDAS_TOL_DEP * nn)) {
            continue; /* dependent on the rows before it */
        }
        rr[3 * nr + nr] = s;
        for (a = 0; a < 3; ++a) {
            q[3 * nr + a] = v[a] / s;
        }
        pd->rid[k][nr++] = cand[i];
    }
    pd->nr[k] = (unsigned char)nr;
    pd->dirty[k] = 1;
    pd->last = (p->ric->fstage[k] > pd->last) ? p->ric->fstage[k] : pd->last;
#if MPCG_EXACT_PDAS_DENSE_NY > 0
    pd->dkmin = (k < pd->dkmin) ? k : pd->dkmin;
#endif
    for (i = 0; i < nr; ++i) { /* R^T beta = b_A */
        mpcg_real s = exact_rhs(p, MPCG_EXACT_ROWS * k + pd->rid[k][i]);
        for (l = 0; l < i; ++l) {
            s -= rr[3 * l + i] * beta[l];
        }
        beta[i] = s / rr[3 * i + i];
    }
    for (a = 0; a < 3; ++a) {
        mpcg_real s = 0;
        for (l = 0; l < nr; ++l) {
            s += q[3 * l + a] * beta[l];
        }
        pd->fp[k][a] = s;
    }
    pdas_null_basis(pd, k);
}

/** out = B_k T_k e_j (12 states): direction j of foot k's free forces through B (a term
 *  with T(a, j) = 0 is skipped: it adds nothing). */
static void pdas_bt_dir(const mpcg_exact_pdas *pd, const mpcg_ric *h, int k, int j, mpcg_real *out)
{
    const int st = h->fstage[k], j0 = 3 * k - h->off[st];
    int a, i;
    MPCG_UNROLL
    for (i = 0; i < MPCG_RIC_NX; ++i) {
        out[i] = 0;
    }
    for (a = 0; a < 3; ++a) {
        const mpcg_real ta = pd->t[k][3 * a + j];
        const mpcg_real *b = h->brow + h->bstride * st + h->boff[st][j0 + a];
        if (ta != (mpcg_real)0) {
            MPCG_UNROLL
            for (i = 0; i < MPCG_RIC_NX; ++i) {
                out[i] += ta * b[i];
            }
        }
    }
}

/** Foot k's B^T rows T_k^T B_k^T into its slots 3 p .. 3 p + 2 of its stage's rows (p: its
 *  place among the stage's feet), with their non-zero lists. */
static void pdas_foot_b(mpcg_exact_pdas *pd, const mpcg_ric *h, int k)
{
    const int st = h->fstage[k], j0 = 3 * k - h->off[st], d = 3 - pd->nr[k];
    int j, i;
    for (j = 0; j < d; ++j) {
        const int row = MPCG_RIC_NU_MAX * st + j0 + j;
        mpcg_real *out = pd->rows + MPCG_RIC_NX * row;
        unsigned char *nz = pd->nz[row];
        int cnt = 0;
        pdas_bt_dir(pd, h, k, j, out);
        MPCG_UNROLL
        for (i = 0; i < MPCG_RIC_NX; ++i) {
            if (out[i] != (mpcg_real)0) {
                nz[++cnt] = (unsigned char)i;
            }
        }
        nz[0] = (unsigned char)cnt;
    }
    pd->dirty[k] = 0;
}

/** The restricted Hessian T^T H T (mpcg_ric_setup_rows) from the rows of every foot,
 *  reloading those that changed, and its factorisation from the latest changed stage. */
static int pdas_factor(mpcg_exact_pdas *pd, const exact_prob *p)
{
    const mpcg_ric *h = p->ric;
    int nu[MPCG_N];
    int t, k, j;
    for (t = 0; t < h->n; ++t) {
        nu[t] = 0;
    }
    for (k = 0; k < p->m; ++k) {
        const int st = h->fstage[k], j0 = 3 * k - h->off[st];
        if (pd->dirty[k]) {
            pdas_foot_b(pd, h, k);
        }
        for (j = 0; j < 3 - pd->nr[k]; ++j) {
            pd->boff[MPCG_RIC_NU_MAX * st + nu[st]++] = (unsigned char)(MPCG_RIC_NX * (j0 + j));
        }
    }
    if (mpcg_ric_setup_rows(&pd->ric, h, nu, pd->boff, pd->rows, pd->nz[0]) != 0
        || mpcg_ric_refactor(&pd->ric, pd->last, pd->pst) != 0) {
        return -1;
    }
    pd->last = -1;
    return 0;
}

#if MPCG_EXACT_PDAS_DENSE_NY > 0
/* Entry (i, c) of the dense factor L (lower, row-major, row stride MPCG_EXACT_PDAS_DENSE_NY). */
#define PDAS_L(pd, i, c) ((pd)->dl[MPCG_EXACT_PDAS_DENSE_NY * (i) + (c)])

/** The unknowns of the restricted problem: 3 per foot minus its active rows. */
static int pdas_unknowns(const mpcg_exact_pdas *pd, int m)
{
    int k, ny = 0;
    for (k = 0; k < m; ++k) {
        ny += 3 - pd->nr[k];
    }
    return ny;
}

/** x[0..17] . y[0..17]. */
static mpcg_real pdas_dot18(const mpcg_real *x, const mpcg_real *y)
{
    mpcg_real s0 = 0, s1 = 0, s2 = 0;
    int i;
    MPCG_UNROLL
    for (i = 0; i < 18; i += 3) {
        s0 += x[i] * y[i];
        s1 += x[i + 1] * y[i + 1];
        s2 += x[i + 2] * y[i + 2];
    }
    return (s0 + s1) + s2;
}

/** ab = a | b of unknown u: a = n U_u + t1 V_u, b = t1 U_u + t2 V_u (n = N - s_u,
 *  t1 = n (n - 1) / 2, t2 = (n - 1) n (2 n - 1) / 6; see pdas_dense_row()). */
static void pdas_dense_ab(const mpcg_exact_pdas *pd, int nstages, int u, mpcg_real *ab)
{
    const mpcg_real n = (mpcg_real)(nstages - pd->dstage[u]); /* (in reals: no int overflow) */
    const mpcg_real t1 = n * (n - 1) / 2, t2 = (n - 1) * n * (2 * n - 1) / 6;
    const mpcg_real *x = pd->dcol[u];
    int i;
    for (i = 0; i < MPCG_RIC_NF; ++i) {
        ab[i] = n * x[i] + t1 * x[MPCG_RIC_NF + i];
        ab[MPCG_RIC_NF + i] = t1 * x[i] + t2 * x[MPCG_RIC_NF + i];
    }
}

/** Unknown u of the dense factor := direction j of foot k: its stage and weighted state
 *  columns U | V | W (see mpcg_exact_pdas.dcol), from T_k and the full
 *  problem's B^T rows (the column is B_k T_k e_j). */
static void pdas_dense_col(mpcg_exact_pdas *pd, const exact_prob *p, int k, int j, int u)
{
    const mpcg_ric *h = p->ric;
    mpcg_real col[MPCG_RIC_NX], *d = pd->dcol[u];
    int i, c;
    pdas_bt_dir(pd, h, k, j, col);
    for (i = 0; i < MPCG_RIC_NF; ++i) {
        mpcg_real v = 0;
        MPCG_UNROLL
        for (c = 0; c < MPCG_RIC_NF; ++c) {
            v += h->f[MPCG_RIC_NF * i + c] * col[MPCG_RIC_NF + c];
        }
        d[i] = pd->sq[i] * col[i];
        d[MPCG_RIC_NF + i] = pd->sq[i] * v;
        d[2 * MPCG_RIC_NF + i] = pd->sq[MPCG_RIC_NF + i] * col[MPCG_RIC_NF + i];
    }
    pd->dstage[u] = h->fstage[k];
}

/** The middle third of a row vector of pdas_dense_row(): d a + b. */
static void pdas_dense_mid(const mpcg_real *ab, mpcg_real d, mpcg_real *row)
{
    int i;
    for (i = 0; i < MPCG_RIC_NF; ++i) {
        row[MPCG_RIC_NF + i] = d * ab[i] + ab[MPCG_RIC_NF + i];
    }
}

/** Row j of T^T H T against unknowns e = 0..j-1 of stages s_e <= s_j, into out: the sum over
 *  the n = N - s_j steps i after stage s_j of (U_j + i V_j) . (U_e + (d + i) V_e) + W_j . W_e,
 *  d = s_j - s_e (A^k B = [B1 + k F B2; B2]), that is U_e . a + V_e . (d a + b) + W_e . n W_j
 *  with a = n U_j + t1 V_j, b = t1 U_j + t2 V_j, t1 = sum i, t2 = sum i^2: one 18-entry dot
 *  product per entry (the row vector's middle third changes once per stage); out[j] is the
 *  diagonal, plus 2 alpha. */
static void pdas_dense_row(const mpcg_exact_pdas *pd, const mpcg_ric *h, int j, mpcg_real *out)
{
    const mpcg_real rn = (mpcg_real)(h->n - pd->dstage[j]);
    mpcg_real row[18], ab[2 * MPCG_RIC_NF];
    int i, e, se = pd->dstage[0];
    pdas_dense_ab(pd, h->n, j, ab);
    for (i = 0; i < MPCG_RIC_NF; ++i) {
        row[i] = ab[i];
        row[2 * MPCG_RIC_NF + i] = rn * pd->dcol[j][2 * MPCG_RIC_NF + i];
    }
    pdas_dense_mid(ab, (mpcg_real)(pd->dstage[j] - se), row);
    for (e = 0; e <= j; ++e) {
        if (pd->dstage[e] != se) {
            se = pd->dstage[e];
            pdas_dense_mid(ab, (mpcg_real)(pd->dstage[j] - se), row);
        }
        out[e] = pdas_dot18(row, pd->dcol[e]);
    }
    out[j] += h->alpha2;
}

/** Row j of L from row j of the matrix in lj[0..j], rows 0..j-1 of L done. Returns 0, or -1
 *  if the pivot is not positive and finite. */
static int pdas_dense_eliminate(mpcg_exact_pdas *pd, int j, mpcg_real *lj)
{
    int e, c;
    for (e = 0; e < j; ++e) {
        const mpcg_real *le = &PDAS_L(pd, e, 0);
        mpcg_real v = lj[e];
        for (c = 0; c < e; ++c) {
            v -= lj[c] * le[c];
        }
        lj[e] = v / le[e];
    }
    {
        mpcg_real v = lj[j];
        for (c = 0; c < j; ++c) {
            v -= lj[c] * lj[c];
        }
        if (!(v > (mpcg_real)0 && exact_is_finite(v))) {
            return -1;
        }
        lj[j] = MPCG_EXACT_SQRT(v);
    }
    return 0;
}

/** T^T H T (ny unknowns, feet in order) assembled and factored by rows into pd->dl. The
 *  rows of the unknowns of the feet before pd->dkmin (unchanged since the last dense
 *  factorisation, so their rows of the factor are too) are kept; only the later ones are
 *  built. Returns 0, or -1 if a pivot is not positive and finite (the caller then takes the
 *  Riccati route). */
static int pdas_dense_factor(mpcg_exact_pdas *pd, const exact_prob *p, int ny)
{
    int k, j, u = 0;
    for (k = 0; k < pd->dkmin && k < p->m; ++k) {
        u += 3 - pd->nr[k];
    }
    for (j = u; k < p->m; ++k) {
        int d;
        for (d = 0; d < 3 - pd->nr[k]; ++d) {
            pdas_dense_col(pd, p, k, d, u++);
        }
    }
    pd->dkmin = 0; /* until the rows below are complete */
    for (; j < ny; ++j) {
        mpcg_real *lj = &PDAS_L(pd, j, 0);
        pdas_dense_row(pd, p->ric, j, lj);
        if (pdas_dense_eliminate(pd, j, lj) != 0) {
            return -1;
        }
    }
    pd->dkmin = p->m;
    return 0;
}

/** y <- (L L^T)^-1 y with the factor of pdas_dense_factor(). */
static void pdas_dense_solve(const mpcg_exact_pdas *pd, int ny, mpcg_real *y)
{
    int j, c;
    for (j = 0; j < ny; ++j) {
        const mpcg_real *lj = &PDAS_L(pd, j, 0);
        mpcg_real v = y[j];
        for (c = 0; c < j; ++c) {
            v -= lj[c] * y[c];
        }
        y[j] = v / lj[j];
    }
    for (j = ny - 1; j >= 0; --j) {
        const mpcg_real *lj = &PDAS_L(pd, j, 0);
        y[j] /= lj[j];
        for (c = 0; c < j; ++c) {
            y[c] -= lj[c] * y[j];
        }
    }
}
#endif

/** z = fp, grad = H fp with the states of fp in the full problem's x (zeros when fp = 0). */
static void pdas_fp_product(mpcg_exact_pdas *pd, const exact_prob *p)
{
    int k, a, i, any_fp = 0;
    for (k = 0; k < p->m; ++k) {
        for (a = 0; a < 3; ++a) {
            pd->z[3 * k + a] = pd->fp[k][a];
            any_fp |= pd->fp[k][a] != (mpcg_real)0;
        }
    }
    if (any_fp) {
        mpcg_ric_multiply(p->ric, pd->z, pd->grad); /* H fp, and the states of fp */
        return;
    }
    for (i = 0; i < p->nv; ++i) {
        pd->grad[i] = 0;
    }
    for (i = 0; i < MPCG_RIC_NX * (p->ric->n + 1); ++i) {
        p->ric->x[i] = 0;
    }
}

/** y's right-hand side -T^T (H fp + g), feet in order (= stage order). */
static void pdas_rhs(mpcg_exact_pdas *pd, const exact_prob *p, const mpcg_real *g)
{
    int k, j, a, ny = 0;
    for (k = 0; k < p->m; ++k) {
        for (j = 0; j < 3 - pd->nr[k]; ++j) {
            mpcg_real s = 0;
            for (a = 0; a < 3; ++a) {
                s -= pd->t[k][3 * a + j] * (pd->grad[3 * k + a] + g[3 * k + a]);
            }
            pd->y[ny++] = s;
        }
    }
}

/** z += T y. */
static void pdas_add_ty(mpcg_exact_pdas *pd, const exact_prob *p)
{
    int k, j, a, ny = 0;
    for (k = 0; k < p->m; ++k) {
        for (j = 0; j < 3 - pd->nr[k]; ++j, ++ny) {
            for (a = 0; a < 3; ++a) {
                pd->z[3 * k + a] += pd->t[k][3 * a + j] * pd->y[ny];
            }
        }
    }
}

/** Each foot's multipliers from R lambda = Q^T grad_k, grad = H z + g. */
static void pdas_multipliers(mpcg_exact_pdas *pd, const exact_prob *p, const mpcg_real *g)
{
    int k, i, j;
    for (k = 0; k < p->m; ++k) {
        const int nr = pd->nr[k];
        const mpcg_real *q = pd->q[k], *rr = pd->rr[k];
        mpcg_real *lam = pd->lam[k];
        for (i = 0; i < nr; ++i) {
            lam[i] = q[3 * i] * (pd->grad[3 * k] + g[3 * k])
                     + q[3 * i + 1] * (pd->grad[3 * k + 1] + g[3 * k + 1])
                     + q[3 * i + 2] * (pd->grad[3 * k + 2] + g[3 * k + 2]);
        }
        for (i = nr - 1; i >= 0; --i) {
            for (j = i + 1; j < nr; ++j) {
                lam[i] -= rr[3 * i + j] * lam[j];
            }
            lam[i] /= rr[3 * i + i];
        }
    }
}

/** Solves the QP with the active rows of every foot as equalities: z = fp + T y with
 *  T^T H T y = -T^T (H fp + g), then grad = H z + g and each foot's multipliers from
 *  R lambda = Q^T grad_k. With at most MPCG_EXACT_PDAS_DENSE_NY unknowns T^T H T is
 *  assembled and factored densely (pdas_dense_factor()) and H z is one product;
 *  else it is a Riccati refactorisation and H z takes only the adjoint half of a product:
 *  the states of z are those of fp (from H fp) plus those of T y (from the restricted
 *  solve's forward sweep). Returns 0, or -1 if the restricted Hessian failed to factor. */
static int pdas_solve_eqp(mpcg_exact_pdas *pd, const exact_prob *p, const mpcg_real *g)
{
#if MPCG_EXACT_PDAS_DENSE_NY > 0
    const int ny = pdas_unknowns(pd, p->m);
    const int dense = ny <= MPCG_EXACT_PDAS_DENSE_NY && pdas_dense_factor(pd, p, ny) == 0;
#else
    const int dense = 0;
#endif
    if (!dense && pdas_factor(pd, p) != 0) {
        return -1;
    }
    pdas_fp_product(pd, p);
    pdas_rhs(pd, p, g);
    if (dense) {
#if MPCG_EXACT_PDAS_DENSE_NY > 0
        pdas_dense_solve(pd, ny, pd->y);
#endif
        pdas_add_ty(pd, p);
        mpcg_ric_multiply(p->ric, pd->z, pd->grad);
    } else {
        mpcg_ric_solve_back(&pd->ric, pd->y, pd->ric.n - 1);
        mpcg_ric_solve_fwd_states(&pd->ric, pd->y, p->ric->x); /* + the states of T y */
        pdas_add_ty(pd, p);
        mpcg_ric_multiply_adj(p->ric, pd->z, pd->grad); /* H z from the states of fp + T y */
    }
    pdas_multipliers(pd, p, g);
    return 0;
}

/** The most violated row of foot k at the PDAS iterate that is not among its active rows,
 *  with a distance below *best: its row (and *best lowered), or -1. */
static int pdas_most_violated(const mpcg_exact_pdas *pd, const exact_prob *p, int k,
                                    mpcg_real *best)
{
    const mpcg_real *f = pd->z + 3 * k;
    const mpcg_real v[MPCG_EXACT_ROWS] = MPCG_EXACT_FOOT_DIST(p, f, k);
    int r, i, mask = 0, best_r = -1;
    for (i = 0; i < pd->nr[k]; ++i) {
        mask |= 1 << pd->rid[k][i];
    }
    for (r = 0; r < MPCG_EXACT_ROWS; ++r) {
        if (v[r] < *best && !((mask >> r) & 1)) {
            *best = v[r];
            best_r = r;
        }
    }
    return best_r;
}

/** Foot k's violated rows at z (distance below -tol), not already in cand[0..n), appended
 *  most violated first. Returns the new length. */
static int pdas_add_violated(const exact_prob *p, const mpcg_real *z, int k, mpcg_real tol,
                             unsigned char *cand, int n)
{
    const mpcg_real *f = z + 3 * k;
    const mpcg_real dist[MPCG_EXACT_ROWS] = MPCG_EXACT_FOOT_DIST(p, f, k);
    int r, i, taken = 0;
    for (i = 0; i < n; ++i) {
        taken |= 1 << cand[i];
    }
    if (!(dist[0] < -tol || dist[1] < -tol || dist[2] < -tol || dist[3] < -tol
          || dist[4] < -tol || dist[5] < -tol)) {
        return n;
    }
    for (;;) {
        int best = -1;
        for (r = 0; r < MPCG_EXACT_ROWS; ++r) {
            if (!((taken >> r) & 1) && dist[r] < -tol && (best < 0 || dist[r] < dist[best])) {
                best = r;
            }
        }
        if (best < 0) {
            return n;
        }
        taken |= 1 << best;
        cand[n++] = (unsigned char)best;
    }
}

/** The PDAS update at the iterate: each foot keeps its rows with lambda >= 0 and takes its
 *  violated rows. Returns 1 if nothing is dropped or violated (z is the KKT point), 0 if
 *  the active rows changed, -1 if they did not although some row is (a violated row
 *  dependent on the kept ones: the phase stops). */
static int pdas_update(mpcg_exact_pdas *pd, const exact_prob *p, mpcg_real tol, int *e)
{
    int k, i, kkt = 1, changed = 0;
    *e = 0;
    for (k = 0; k < p->m; ++k) {
        unsigned char cand[MPCG_EXACT_ROWS], old[3];
        const int nr = pd->nr[k];
        int n = 0, kept;
        for (i = 0; i < nr; ++i) {
            old[i] = pd->rid[k][i];
            if (pd->lam[k][i] >= (mpcg_real)0) {
                cand[n++] = pd->rid[k][i];
            }
        }
        kept = n;
        n = pdas_add_violated(p, pd->z, k, tol, cand, n);
        *e += (nr - kept) + (n - kept);
        if (n == nr && kept == nr) {
            continue; /* every row kept, none violated */
        }
        kkt = 0;
        pdas_foot_rows(pd, p, k, cand, n);
        changed |= pd->nr[k] != nr;
        for (i = 0; i < pd->nr[k] && i < nr; ++i) {
            changed |= pd->rid[k][i] != old[i];
        }
    }
    return kkt ? 1 : (changed ? 0 : -1);
}

/** A 32-bit FNV-1a hash of every foot's active rows. */
static unsigned long pdas_hash(const mpcg_exact_pdas *pd, int m)
{
    unsigned long h = 2166136261UL;
    int k, i;
    for (k = 0; k < m; ++k) {
        for (i = 0; i < pd->nr[k]; ++i) {
            h = ((h ^ (unsigned long)(8 * k + pd->rid[k][i])) * 16777619UL) & 0xffffffffUL;
        }
    }
    return h;
}

/** The cycle breaker: the most violated row at the iterate joins its foot, or if none is
 *  violated, the row with the most negative multiplier leaves. Returns 1 if neither exists
 *  (z is the KKT point), else 0. */
static int pdas_one_change(mpcg_exact_pdas *pd, const exact_prob *p, mpcg_real tol)
{
    mpcg_real best = -tol, lmin = 0;
    int k, i, kv = -1, rv = 0, kl = -1, il = 0;
    for (k = 0; k < p->m; ++k) {
        const int r = pdas_most_violated(pd, p, k, &best);
        if (r >= 0) {
            kv = k;
            rv = r;
        }
        for (i = 0; i < pd->nr[k]; ++i) {
            if (pd->lam[k][i] < lmin) {
                lmin = pd->lam[k][i];
                kl = k;
                il = i;
            }
        }
    }
    if (kv >= 0) {
        unsigned char cand[4];
        for (i = 0; i < pd->nr[kv]; ++i) {
            cand[i] = pd->rid[kv][i];
        }
        cand[i] = (unsigned char)rv;
        pdas_foot_rows(pd, p, kv, cand, i + 1);
        return 0;
    }
    if (kl >= 0) {
        unsigned char cand[3];
        int n = 0;
        for (i = 0; i < pd->nr[kl]; ++i) {
            if (i != il) {
                cand[n++] = pd->rid[kl][i];
            }
        }
        pdas_foot_rows(pd, p, kl, cand, n);
        return 0;
    }
    return 1;
}

/** The KKT point found: its active set and multipliers, for the report and the next warm
 *  start. */
static void pdas_commit(mpcg_exact_work *w, const exact_prob *p)
{
    mpcg_exact_pdas *pd = &w->pd;
    int k, i, q = 0;
    for (k = 0; k < p->m; ++k) {
        w->amask[k] = 0;
        for (i = 0; i < pd->nr[k]; ++i) {
            w->active[q] = MPCG_EXACT_ROWS * k + pd->rid[k][i];
            w->lam[q++] = pd->lam[k][i];
            w->amask[k] |= 1 << pd->rid[k][i];
        }
    }
    w->n_active = q;
}

/** Copies the per-foot active rows (nr, rid) of m feet to (nr2, rid2). */
static void pdas_copy_set(const unsigned char *nr, unsigned char (*rid)[3],
                          unsigned char *nr2, unsigned char (*rid2)[3], int m)
{
    int k, i;
    for (k = 0; k < m; ++k) {
        nr2[k] = nr[k];
        for (i = 0; i < nr[k]; ++i) {
            rid2[k][i] = rid[k][i];
        }
    }
}

/** After a PDAS phase that did not converge: its best active set as the warm-start guess
 *  (ids in foot order). Returns its size (0 if no iteration was counted). */
static int pdas_best_guess(mpcg_exact_work *w, const exact_prob *p)
{
    const mpcg_exact_pdas *pd = &w->pd;
    int k, i, n = 0;
    if (pd->best_e < 0) {
        return 0;
    }
    for (k = 0; k < p->m; ++k) {
        for (i = 0; i < pd->best_nr[k]; ++i) {
            w->guess[n++] = MPCG_EXACT_ROWS * k + pd->best_rid[k][i];
        }
    }
    w->n_guess = n;
    return n;
}

/** The PDAS phase from the rows ids[0..n) (ids out of range are skipped) and the rows
 *  violated at z. Returns 1 (w->pd.z, the active set and multipliers are the minimiser's)
 *  or 0 (nothing changed but *iter: the dual loop goes on). */
static int exact_pdas(mpcg_exact_work *w, const exact_prob *p, const mpcg_real *g,
                      mpcg_real tol, const mpcg_real *z, const int *ids, int nids, int *iter)
{
    mpcg_exact_pdas *pd = &w->pd;
    unsigned char cand[MPCG_EXACT_M_MAX][MPCG_EXACT_ROWS], ncand[MPCG_EXACT_M_MAX];
    int k, i, it, st;
    pd->last = p->ric->n - 1;
    pd->best_e = -1;
#if MPCG_EXACT_PDAS_DENSE_NY > 0
    pd->dkmin = 0;
    for (k = 0; k < MPCG_RIC_NX; ++k) {
        pd->sq[k] = MPCG_EXACT_SQRT(p->ric->q2[k]);
    }
#endif
    for (k = 0; k < p->m; ++k) {
        ncand[k] = 0;
    }
    for (i = 0; i < nids; ++i) { /* each foot's rows among ids, in their order, once */
        const int id = ids[i], kf = id / MPCG_EXACT_ROWS;
        if (id >= 0 && kf < p->m) {
            const unsigned char r = (unsigned char)(id % MPCG_EXACT_ROWS);
            int j, dup = 0;
            for (j = 0; j < ncand[kf]; ++j) {
                dup |= cand[kf][j] == r;
            }
            if (!dup) {
                cand[kf][ncand[kf]++] = r;
            }
        }
    }
    for (k = 0; k < p->m; ++k) {
        const int n = pdas_add_violated(p, z, k, tol, cand[k], ncand[k]);
        pdas_foot_rows(pd, p, k, cand[k], n);
    }
    for (it = 0; it < MPCG_EXACT_PDAS_MAX_ITER; ++it) {
        ++*iter;
        if (pdas_solve_eqp(pd, p, g) != 0) {
            return 0;
        }
        {
            const unsigned long h = pdas_hash(pd, p->m);
            int j, cycle = 0, e = -1;
            unsigned char nr0[MPCG_EXACT_M_MAX], rid0[MPCG_EXACT_M_MAX][3];
            for (j = 0; j < MPCG_EXACT_PDAS_HISTORY && j < it; ++j) {
                cycle |= pd->seen[j] == h;
            }
            pd->seen[it % MPCG_EXACT_PDAS_HISTORY] = h;
            pdas_copy_set(pd->nr, pd->rid, nr0, rid0, p->m);
            st = cycle ? pdas_one_change(pd, p, tol) : pdas_update(pd, p, tol, &e);
            if (e >= 0 && (pd->best_e < 0 || e < pd->best_e)) {
                pd->best_e = e;
                pdas_copy_set(nr0, rid0, pd->best_nr, pd->best_rid, p->m);
            }
        }
        switch (st) {
        case 1:
            pdas_commit(w, p);
            return 1;
        case 0:
            break;
        default:
            return 0;
        }
    }
    return 0;
}

/** n (active or guessed rows) plus the inactive rows violated at z, counted until it
 *  reaches MPCG_EXACT_PDAS_AT; -1 if n plus every row of every foot stays below it (not
 *  counted). */
static int pdas_count(const mpcg_exact_work *w, const exact_prob *p, const mpcg_real *z,
                      mpcg_real tol, int n)
{
    int k, r;
    if (n + MPCG_EXACT_ROWS * p->m < MPCG_EXACT_PDAS_AT) {
        return -1;
    }
    for (k = 0; k < p->m && n < MPCG_EXACT_PDAS_AT; ++k) {
        const mpcg_real *f = z + 3 * k;
        const mpcg_real v[MPCG_EXACT_ROWS] = MPCG_EXACT_FOOT_DIST(p, f, k);
        MPCG_UNROLL
        for (r = 0; r < MPCG_EXACT_ROWS; ++r) {
            n += v[r] < -tol && !((w->amask[k] >> r) & 1);
        }
    }
    return n;
}

#endif /* MPCG_EXACT_HAVE_PDAS */

/* z0, then the start: with the PDAS phase, a large guess or many rows violated at z0 try
 * the phase first (if it does not converge, the warm start takes its best set whole), and
 * z0 violating no row is the answer whatever the guess; else exact_start. Counts the
 * iterations in *iter; returns the dual loop's pdas state (see exact_core). */
static int exact_begin(mpcg_exact_work *w, const exact_prob *prob, const mpcg_real *g,
                       const mpcg_exact_settings *set, mpcg_real *z, int *iter)
{
    const int own = exact_unconstrained(w, prob, g);
    int pdas = 0;
#if MPCG_EXACT_HAVE_PDAS
    const int ng = set->warm_start ? w->n_guess : 0;
    const int cnt = pdas_count(w, prob, w->z0, set->tol_primal, ng);
    if (cnt >= MPCG_EXACT_PDAS_AT && set->max_iter >= MPCG_EXACT_PDAS_MAX_ITER) {
        pdas = 1 + exact_pdas(w, prob, g, set->tol_primal, w->z0, w->guess, ng, iter);
    } else if (cnt == ng && cnt < MPCG_EXACT_PDAS_AT) {
        pdas = 3;
    }
    if (pdas >= 2) {
        exact_copy(z, pdas == 2 ? w->pd.z : w->z0, prob->nv);
        return pdas;
    }
    if (pdas == 1 && pdas_best_guess(w, prob) > 0) {
        mpcg_exact_settings left = *set; /* the budget the phase left */
        left.max_iter -= *iter;
        *iter += exact_warm_start(w, prob, &left, 1, 0, z); /* from its best set, taken whole */
        return pdas;
    }
#endif
    *iter += exact_start(w, prob, own, set, z);
    return pdas;
}

/* The dual active-set loop and the report, once H's factor (dense or stage-wise) is in
 * place. */
static int exact_core(mpcg_exact_work *w, const exact_prob *pr, const mpcg_real *H,
                      const mpcg_real *g, const mpcg_exact_settings *sp, mpcg_real *z,
                      mpcg_exact_info *info)
{
    const exact_prob prob = *pr;
    const mpcg_exact_settings set = *sp;
    int iter, status = MPCG_EXACT_SOLVED;
    int pend_id = -1;          /* row being added when the budget ran out */
    mpcg_real pend_lam = 0;
    mpcg_real res[2]; /* primal residuals (raw, distance) of the returned z */

    int pdas; /* 1: the PDAS phase was tried, 2: it found the minimiser, 3: z0 is it */

    iter = 0;
    pdas = exact_begin(w, &prob, g, &set, z, &iter);
    /* ---- dual active-set loop: pick the most violated row, add it ---- */
    while (pdas < 2) {
        const int p = exact_most_violated(w, &prob, z, set.tol_primal);
        if (p < 0) {
            break; /* termination: every row holds */
        }
        if (iter >= set.max_iter) {
            status = MPCG_EXACT_MAX_ITER; /* termination: budget spent */
            break;
        }
#if MPCG_EXACT_HAVE_PDAS
        if (!pdas && set.max_iter - iter >= MPCG_EXACT_PDAS_MAX_ITER
            && pdas_count(w, &prob, z, set.tol_primal, w->n_active) >= MPCG_EXACT_PDAS_AT) {
            pdas = 1 + exact_pdas(w, &prob, g, set.tol_primal, z, w->active, w->n_active, &iter);
            if (pdas == 2) {
                exact_copy(z, w->pd.z, prob.nv);
                break; /* termination: the KKT point */
            }
            continue;
        }
#endif
#if MPCG_EXACT_GROWS
        exact_w_from_g(w, &prob);
#endif
        status = exact_add_row(w, &prob, set.max_iter, p, z, &iter, &pend_id, &pend_lam);
        if (status != MPCG_EXACT_SOLVED) {
            break;
        }
    }
    status = exact_finish(w, &prob, set.tol_primal, status, pdas == 2, z, res);
    if (info != 0) {
        exact_report(w, &prob, set.compute_residuals, H, g, z, pend_id, pend_lam, res, info);
        info->status = status;
        info->iterations = iter;
    }
    return status;
}
