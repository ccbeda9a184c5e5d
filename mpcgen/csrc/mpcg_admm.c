/**
 * @file mpcg_admm.c
 * @brief OSQP-style ADMM for the reduced MIT Cheetah MPC QP (see mpcg_admm.h
 *        and DESIGN_admm.md).
 *
 * Notation: nv = 3 m variables, nc = 5 m rows. The solver works on the scaled
 * problem  Hbar = c D H D,  gbar = c D g,  Abar = E A D,  bounds E l, E u,
 * with x = D xbar, (A x) = E^-1 (Abar xbar), y = E ybar / c. H itself is never
 * copied: products with Hbar are products with the caller's H between diagonal
 * scalings. Residuals and tolerances are always evaluated unscaled, on the point
 * that is returned.
 *
 * Polish: every foot gets an active-set code (CODE_* below) from the signs of its
 * duals. Each code fixes the foot's force to an affine set f_k = T_k phi_k + t_k
 * (T_k: 3 x r_k, r_k <= 3): a zero foot is f_k = 0, an active pyramid face ties fx
 * (or fy) to +-mu fz, an active upper bound fixes fz = fmax_k. The equality
 * constrained QP is then the unconstrained QP in phi with reduced Hessian
 * T^T H T (one dense Cholesky of size sum r_k). The duals follow per foot from
 * the gradient H z + g, so no KKT matrix is ever formed,
 * and the degenerate apex f = 0 (five active rows on three variables) is handled
 * exactly: its rows' duals are any non-negative combination with A_k^T lam =
 * gradient, which exists iff the gradient lies in the dual cone
 * gz >= mu (|gx| + |gy|).
 */
#include "mpcg_admm.h"
#include "mpcg_linalg.h"

#include <math.h>

#define ADMM_RHO_MIN ((mpcg_real)1e-6)   /* OSQP's RHO_MIN / RHO_MAX */
#define ADMM_RHO_MAX ((mpcg_real)1e6)
#define ADMM_SCALE_MIN ((mpcg_real)1e-4) /* OSQP's MIN_SCALING / MAX_SCALING */
#define ADMM_SCALE_MAX ((mpcg_real)1e4)
#define ADMM_DIV_TOL ((mpcg_real)1e-10)  /* OSQP's DIVISION_TOL */
#define ADMM_EPS_FLOOR (10 * MPCG_EPS)   /* tightest internal tolerance of a retry */

#ifdef MPCG_USE_FLOAT
#define ADMM_POLISH_TOL_DEFAULT 1e-5f
#else
#define ADMM_POLISH_TOL_DEFAULT 1e-9
#endif

/* Active-set code of one foot (bit set). */
#define CODE_XLO 1   /* row 0 active: fz + fx / mu = 0, fx = -mu fz */
#define CODE_XHI 2   /* row 1 active: fz - fx / mu = 0, fx = +mu fz */
#define CODE_YLO 4   /* row 2 active: fy = -mu fz */
#define CODE_YHI 8   /* row 3 active: fy = +mu fz */
#define CODE_UP 16   /* row 4 at its upper bound: fz = fmax */
#define CODE_ZERO 32 /* fz = 0 (row 4 at its lower bound, or two opposite faces): f = 0 */

/* ------------------------------------------------------------------------- */
/* Small helpers                                                              */
/* ------------------------------------------------------------------------- */

static mpcg_real r_abs(mpcg_real v) { return v < (mpcg_real)0 ? -v : v; }
static mpcg_real r_max(mpcg_real a, mpcg_real b) { return a > b ? a : b; }
static mpcg_real r_min(mpcg_real a, mpcg_real b) { return a < b ? a : b; }
static int r_finite(mpcg_real v) { return isfinite(v) ? 1 : 0; }
static mpcg_real r_sqrt(mpcg_real v) { return (mpcg_real)sqrt((double)v); }

static mpcg_real norm_inf(const mpcg_real *v, int n)
{
    mpcg_real s = 0;
    int i;
    for (i = 0; i < n; ++i) {
        s = r_max(s, r_abs(v[i]));
    }
    return s;
}

/** OSQP's limit_scaling: tiny norms leave the scale alone, huge ones are capped. */
static mpcg_real limit_scaling(mpcg_real v)
{
    if (v < ADMM_SCALE_MIN) {
        return (mpcg_real)1;
    }
    return v > ADMM_SCALE_MAX ? ADMM_SCALE_MAX : v;
}

/** v += t * (column j of H), H symmetric with only its upper triangle read. */
static void add_col(const mpcg_real *H, int n, int j, mpcg_real t, mpcg_real *v)
{
    const mpcg_real *hj = H + j * n;
    int i;
    for (i = 0; i < j; ++i) {
        v[i] += t * H[i * n + j];
    }
    for (i = j; i < n; ++i) {
        v[i] += t * hj[i];
    }
}

/** Solves (U^T U) x = b in place, U upper n x n and dinv from mpcg_chol_upper. */
static void chol_solve_upper(const mpcg_real *u, const mpcg_real *dinv, int n,
                             mpcg_real *b)
{
    mpcg_trsv_upper_t(u, dinv, n, 0, b);
    mpcg_trsv_upper(u, dinv, n, b);
}

/* ------------------------------------------------------------------------- */
/* Constraint rows (unscaled)                                                 */
/* ------------------------------------------------------------------------- */

/** v (5) = A_k f (3), rows as in mpcg_admm.h; c = 1 / mu. */
static void foot_rows(mpcg_real c, const mpcg_real *f, mpcg_real *v)
{
    v[0] = f[2] + c * f[0];
    v[1] = f[2] - c * f[0];
    v[2] = f[2] + c * f[1];
    v[3] = f[2] - c * f[1];
    v[4] = f[2];
}

/** out (3) = A_k^T y (5). */
static void foot_rows_t(mpcg_real c, const mpcg_real *y, mpcg_real *out)
{
    out[0] = c * (y[0] - y[1]);
    out[1] = c * (y[2] - y[3]);
    out[2] = y[0] + y[1] + y[2] + y[3] + y[4];
}

/** Residuals of a point (see the file comment of mpcg_admm.h). */
typedef struct admm_res {
    mpcg_real rp, rd;               /* primal (incl. complementarity) and dual residuals */
    mpcg_real az_n, hz_n, aty_n, g_n; /* inf-norms for the relative tolerances */
    mpcg_real obj;
} admm_res;

/**
 * Evaluates the residuals of (z, y) given hz = H z: fills w->az (A z) and
 * w->aty (A^T y). Unscaled.
 */
static void residuals(mpcg_admm_work *w, int m, const mpcg_real *g, mpcg_real mu,
                      const mpcg_real *fmax, const mpcg_real *z, const mpcg_real *hz,
                      const mpcg_real *y, admm_res *r)
{
    const mpcg_real c = (mpcg_real)1 / mu;
    const int n = 3 * m;
    int k, i;
    mpcg_real rp = 0, rd = 0, obj = 0;
    for (k = 0; k < m; ++k) {
        mpcg_real *v = w->az + 5 * k;
        const mpcg_real *yk = y + 5 * k;
        foot_rows(c, z + 3 * k, v);
        foot_rows_t(c, yk, w->aty + 3 * k);
        for (i = 0; i < 5; ++i) {
            const mpcg_real up = i == 4 ? fmax[k] : (mpcg_real)HUGE_VAL;
            mpcg_real p;
            if (yk[i] < (mpcg_real)0) {
                p = r_abs(v[i]);
            } else if (yk[i] > (mpcg_real)0) {
                p = i == 4 ? r_abs(v[i] - up) : (mpcg_real)HUGE_VAL;
            } else {
                p = r_max(r_max(-v[i], v[i] - up), (mpcg_real)0);
            }
            rp = r_max(rp, p);
        }
    }
    for (i = 0; i < n; ++i) {
        rd = r_max(rd, r_abs(hz[i] + g[i] + w->aty[i]));
        obj += z[i] * ((mpcg_real)0.5 * hz[i] + g[i]);
    }
    r->rp = rp;
    r->rd = rd;
    r->az_n = norm_inf(w->az, 5 * m);
    r->hz_n = norm_inf(hz, n);
    r->aty_n = norm_inf(w->aty, n);
    r->g_n = norm_inf(g, n);
    r->obj = obj;
}

static mpcg_real eps_primal(const admm_res *r, mpcg_real ea, mpcg_real er)
{
    return ea + er * r->az_n;
}

static mpcg_real eps_dual(const admm_res *r, mpcg_real ea, mpcg_real er)
{
    return ea + er * r_max(r_max(r->hz_n, r->aty_n), r->g_n);
}

/** Finite point and gradient (rp may be +inf only for an impossible sign pattern). */
static int res_finite(const admm_res *r)
{
    return r_finite(r->rd) && r_finite(r->obj) && r_finite(r->hz_n) &&
           r_finite(r->az_n) && r_finite(r->aty_n);
}

/* ------------------------------------------------------------------------- */
/* Scaling and the ADMM matrix                                                */
/* ------------------------------------------------------------------------- */

/** hn_i = inf-norm of row i of c D H D (H symmetric, upper triangle read). */
static void row_norms(const mpcg_real *H, int n, const mpcg_real *d, mpcg_real c,
                      mpcg_real *hn)
{
    int i, j;
    for (i = 0; i < n; ++i) {
        hn[i] = 0;
    }
    for (i = 0; i < n; ++i) {
        const mpcg_real *hi = H + i * n;
        const mpcg_real di = d[i];
        mpcg_real s = hn[i];
        for (j = i; j < n; ++j) {
            const mpcg_real v = r_abs(hi[j]);
            s = r_max(s, v * d[j]);
            hn[j] = r_max(hn[j], v * di);
        }
        hn[i] = s;
    }
    for (i = 0; i < n; ++i) {
        hn[i] *= c * d[i];
    }
}

/** Unit scaling (c = 1, D = I, E = I) and Abar = A. */
static void scaling_identity(mpcg_admm_work *w, int m, mpcg_real mu)
{
    const mpcg_real c_mu = (mpcg_real)1 / mu;
    int i, k;
    w->c = 1;
    for (i = 0; i < 3 * m; ++i) {
        w->d[i] = 1;
    }
    for (k = 0; k < m; ++k) {
        mpcg_real *a = w->abar + 15 * k;
        for (i = 0; i < 15; ++i) {
            a[i] = 0;
        }
        a[0] = c_mu;  a[2] = 1;         /* row 0 */
        a[3] = -c_mu; a[5] = 1;         /* row 1 */
        a[7] = c_mu;  a[8] = 1;         /* row 2 */
        a[10] = -c_mu; a[11] = 1;       /* row 3 */
        a[14] = 1;                      /* row 4 */
        for (i = 0; i < 5; ++i) {
            w->e[5 * k + i] = 1;
        }
    }
}

/** One Ruiz pass: D and E updates from the KKT column / row norms (hn: row norms of
 *  Hbar, updated), then the cost scaling c. */
static void ruiz_pass(mpcg_admm_work *w, int m, const mpcg_real *H, const mpcg_real *g,
                      mpcg_real *hn)
{
    const int n = 3 * m;
    mpcg_real *dt = w->xt;   /* nv: this pass's D update */
    mpcg_real *et = w->yu;   /* nc: this pass's E update */
    mpcg_real mean = 0, gn = 0, ct;
    int i, j, k;
    for (k = 0; k < m; ++k) {
        const mpcg_real *a = w->abar + 15 * k;
        for (j = 0; j < 3; ++j) {
            mpcg_real cn = hn[3 * k + j];
            for (i = 0; i < 5; ++i) {
                cn = r_max(cn, r_abs(a[3 * i + j]));
            }
            dt[3 * k + j] = (mpcg_real)1 / r_sqrt(limit_scaling(cn));
        }
        for (i = 0; i < 5; ++i) {
            mpcg_real rn = r_max(r_max(r_abs(a[3 * i]), r_abs(a[3 * i + 1])),
                                 r_abs(a[3 * i + 2]));
            et[5 * k + i] = (mpcg_real)1 / r_sqrt(limit_scaling(rn));
        }
    }
    for (k = 0; k < m; ++k) {
        mpcg_real *a = w->abar + 15 * k;
        for (i = 0; i < 5; ++i) {
            for (j = 0; j < 3; ++j) {
                a[3 * i + j] *= et[5 * k + i] * dt[3 * k + j];
            }
            w->e[5 * k + i] *= et[5 * k + i];
        }
    }
    for (i = 0; i < n; ++i) {
        w->d[i] *= dt[i];
    }
    /* Row norms of Hbar = c D H D with the new D. */
    row_norms(H, n, w->d, w->c, hn);
    for (i = 0; i < n; ++i) {
        mean += hn[i];
        gn = r_max(gn, r_abs(w->c * w->d[i] * g[i]));
    }
    mean /= (mpcg_real)n;
    ct = (mpcg_real)1 / limit_scaling(r_max(mean, gn));
    w->c *= ct;
    for (i = 0; i < n; ++i) {
        hn[i] *= ct;
    }
}

/** Ruiz equilibration of [[H, A^T], [A, 0]] plus cost scaling (OSQP scale_data). */
static void scale_problem(mpcg_admm_work *w, int m, const mpcg_real *H,
                          const mpcg_real *g, mpcg_real mu, const mpcg_real *fmax,
                          int passes)
{
    const int n = 3 * m;
    mpcg_real *hn = w->zu;   /* nv: inf-norms of the rows of Hbar */
    int it, i, k;

    scaling_identity(w, m, mu);
    if (passes > 0) {
        row_norms(H, n, w->d, (mpcg_real)1, hn);
    }
    for (it = 0; it < passes; ++it) {
        ruiz_pass(w, m, H, g, hn);
    }
    for (i = 0; i < n; ++i) {
        w->gbar[i] = w->c * w->d[i] * g[i];
    }
    for (k = 0; k < m; ++k) {
        w->ubar[k] = w->e[5 * k + 4] * fmax[k];
    }
}

/** Forms and factors Hbar + sigma I + rho Abar^T Abar = U^T U into w->kkt. */
static int factor_kkt(mpcg_admm_work *w, int m, const mpcg_real *H, mpcg_real sigma)
{
    const int n = 3 * m;
    mpcg_real *p = w->kkt;
    int i, j, k, r;
    for (i = 0; i < n; ++i) {
        const mpcg_real *hi = H + i * n;
        mpcg_real *pi = p + i * n;
        const mpcg_real s = w->c * w->d[i];
        for (j = i; j < n; ++j) {
            pi[j] = s * hi[j] * w->d[j];
        }
        pi[i] += sigma;
    }
    for (k = 0; k < m; ++k) {
        const mpcg_real *a = w->abar + 15 * k;
        for (i = 0; i < 3; ++i) {
            for (j = i; j < 3; ++j) {
                mpcg_real s = 0;
                for (r = 0; r < 5; ++r) {
                    s += a[3 * r + i] * a[3 * r + j];
                }
                p[(3 * k + i) * n + 3 * k + j] += w->rho * s;
            }
        }
    }
    return mpcg_chol_upper(p, n, w->kkt_dinv) != 0;
}

/* ------------------------------------------------------------------------- */
/* Polishing                                                                  */
/* ------------------------------------------------------------------------- */

/** Active-set code of one foot from its active rows (lo: rows 0..4 at their lower
 *  bound, up4: row 4 at its upper bound). */
static int code_from_rows(int lo0, int lo1, int lo2, int lo3, int lo4, int up4)
{
    int code = 0;
    if (lo4 || (lo0 && lo1) || (lo2 && lo3)) {
        return CODE_ZERO;
    }
    code |= lo0 ? CODE_XLO : (lo1 ? CODE_XHI : 0);
    code |= lo2 ? CODE_YLO : (lo3 ? CODE_YHI : 0);
    code |= up4 ? CODE_UP : 0;
    return code;
}

/** Active-set code of one foot from the signs of its five duals. */
static int foot_code(const mpcg_real *y)
{
    const mpcg_real zero = 0;
    return code_from_rows(y[0] < zero, y[1] < zero, y[2] < zero, y[3] < zero, y[4] < zero,
                          y[4] > zero);
}

/**
 * One primal-dual active-set correction of a foot's code after a polish that was
 * not accepted: drops the rows whose multiplier (from the gradient gk) has the
 * wrong sign by more than tol_d, adds the rows that f violates by more than tol_p.
 */
static int foot_correct(int code, mpcg_real mu, mpcg_real fmax, const mpcg_real *f,
                        const mpcg_real *gk, mpcg_real tol_p, mpcg_real tol_d)
{
    const mpcg_real c = (mpcg_real)1 / mu;
    int lo0 = (code & CODE_XLO) != 0, lo1 = (code & CODE_XHI) != 0;
    int lo2 = (code & CODE_YLO) != 0, lo3 = (code & CODE_YHI) != 0;
    int lo4 = 0, up4 = (code & CODE_UP) != 0;
    mpcg_real v[5];
    if (code & CODE_ZERO) {
        /* f = 0 is optimal for the foot iff gk is in the dual cone. */
        return gk[2] - mu * (r_abs(gk[0]) + r_abs(gk[1])) < -tol_d ? 0 : CODE_ZERO;
    }
    if (up4) {
        mpcg_real y4 = -gk[2];
        y4 -= lo0 ? -mu * gk[0] : (lo1 ? mu * gk[0] : (mpcg_real)0);
        y4 -= lo2 ? -mu * gk[1] : (lo3 ? mu * gk[1] : (mpcg_real)0);
        up4 = y4 >= -tol_d;
    }
    lo0 = lo0 && -mu * gk[0] <= tol_d;
    lo1 = lo1 && mu * gk[0] <= tol_d;
    lo2 = lo2 && -mu * gk[1] <= tol_d;
    lo3 = lo3 && mu * gk[1] <= tol_d;
    v[0] = f[2] + c * f[0];
    v[1] = f[2] - c * f[0];
    v[2] = f[2] + c * f[1];
    v[3] = f[2] - c * f[1];
    v[4] = f[2];
    lo0 = lo0 || v[0] < -tol_p;
    lo1 = lo1 || v[1] < -tol_p;
    lo2 = lo2 || v[2] < -tol_p;
    lo3 = lo3 || v[3] < -tol_p;
    lo4 = v[4] < -tol_p;
    up4 = up4 || v[4] > fmax + tol_p;
    return code_from_rows(lo0, lo1, lo2, lo3, lo4, up4);
}

/**
 * Affine set f = T phi + t of a foot with this code: writes the r <= 3 columns
 * of T into cols (3 each) and t (3); returns r.
 */
static int foot_basis(int code, mpcg_real mu, mpcg_real fmax, mpcg_real *cols,
                      mpcg_real *t)
{
    const mpcg_real sx = (code & CODE_XLO) ? -mu : ((code & CODE_XHI) ? mu : (mpcg_real)0);
    const mpcg_real sy = (code & CODE_YLO) ? -mu : ((code & CODE_YHI) ? mu : (mpcg_real)0);
    const int x_tied = (code & (CODE_XLO | CODE_XHI)) != 0;
    const int y_tied = (code & (CODE_YLO | CODE_YHI)) != 0;
    int r = 0, i;
    t[0] = 0;
    t[1] = 0;
    t[2] = 0;
    for (i = 0; i < 9; ++i) {
        cols[i] = 0;
    }
    if (code & CODE_ZERO) {
        return 0;
    }
    if (!x_tied) {
        cols[3 * r] = 1;
        ++r;
    }
    if (!y_tied) {
        cols[3 * r + 1] = 1;
        ++r;
    }
    if (code & CODE_UP) {
        t[0] = sx * fmax;
        t[1] = sy * fmax;
        t[2] = fmax;
    } else {
        cols[3 * r] = sx;
        cols[3 * r + 1] = sy;
        cols[3 * r + 2] = 1;
        ++r;
    }
    return r;
}

/**
 * Duals (5, OSQP sign) of a foot with this code from its gradient gr = (H z + g)_k,
 * clamped to the right sign (any clamping shows up in the dual residual).
 */
static void foot_duals(int code, mpcg_real mu, const mpcg_real *gr, mpcg_real *y)
{
    int i;
    for (i = 0; i < 5; ++i) {
        y[i] = 0;
    }
    if (code & CODE_ZERO) {
        /* gr = A_k^T lam, lam >= 0 (y = -lam): lam0 - lam1 = mu gx,
           lam2 - lam3 = mu gy, lam0 + .. + lam3 = gz. */
        const mpcg_real lx = mu * gr[0], ly = mu * gr[1];
        mpcg_real s = (gr[2] - r_abs(lx) - r_abs(ly)) * (mpcg_real)0.25;
        s = r_max(s, (mpcg_real)0);
        y[0] = -(r_max(lx, (mpcg_real)0) + s);
        y[1] = -(r_max(-lx, (mpcg_real)0) + s);
        y[2] = -(r_max(ly, (mpcg_real)0) + s);
        y[3] = -(r_max(-ly, (mpcg_real)0) + s);
        return;
    }
    /* A_k^T y = -gr. Row 0 normal (1/mu, 0, 1): y0 = -mu gx; row 1: y1 = mu gx. */
    if (code & CODE_XLO) {
        y[0] = r_min(-mu * gr[0], (mpcg_real)0);
    } else if (code & CODE_XHI) {
        y[1] = r_min(mu * gr[0], (mpcg_real)0);
    }
    if (code & CODE_YLO) {
        y[2] = r_min(-mu * gr[1], (mpcg_real)0);
    } else if (code & CODE_YHI) {
        y[3] = r_min(mu * gr[1], (mpcg_real)0);
    }
    if (code & CODE_UP) {
        y[4] = r_max(-gr[2] - (y[0] + y[1] + y[2] + y[3]), (mpcg_real)0);
    }
}

/** Affine set of every foot (f_k = T_k phi_k + t_k, phi_k at w->poff[k]); returns sum r_k. */
static int polish_bases(mpcg_admm_work *w, int m, mpcg_real mu, const mpcg_real *fmax,
                        const int *codes)
{
    int k, nr = 0;
    for (k = 0; k < m; ++k) {
        w->poff[k] = nr;
        w->prank[k] = foot_basis(codes[k], mu, fmax[k], w->pbasis + 9 * k, w->pfix + 3 * k);
        nr += w->prank[k];
    }
    return nr;
}

/** Diagonal block T_k^T H_kk T_k of the reduced Hessian (H_kk from its upper triangle). */
static void reduced_diag_block(mpcg_admm_work *w, int n, const mpcg_real *H, int k, int nr)
{
    const mpcg_real *tk = w->pbasis + 9 * k;
    const int rk = w->prank[k], ok = w->poff[k];
    mpcg_real *red = w->red;
    mpcg_real blk[9], tmp[9];
    int a, b, p, q;
    for (p = 0; p < 3; ++p) {
        for (q = 0; q < 3; ++q) {
            blk[3 * p + q] = q >= p ? H[(3 * k + p) * n + 3 * k + q]
                                    : H[(3 * k + q) * n + 3 * k + p];
        }
    }
    for (p = 0; p < 3; ++p) {
        for (b = 0; b < rk; ++b) {
            tmp[3 * p + b] = blk[3 * p] * tk[3 * b] + blk[3 * p + 1] * tk[3 * b + 1] +
                             blk[3 * p + 2] * tk[3 * b + 2];
        }
    }
    for (a = 0; a < rk; ++a) {
        for (b = a; b < rk; ++b) {
            red[(ok + a) * nr + ok + b] =
                tk[3 * a] * tmp[b] + tk[3 * a + 1] * tmp[3 + b] + tk[3 * a + 2] * tmp[6 + b];
        }
    }
}

/** Off-diagonal blocks of row block k: rows T_k^T H[3k:3k+3, :], then T_l (l > k). */
static void reduced_offdiag_blocks(mpcg_admm_work *w, int m, const mpcg_real *H,
                                   const int *codes, int k, int nr)
{
    const int n = 3 * m;
    const mpcg_real *tk = w->pbasis + 9 * k;
    int a, b, l, q;
    for (a = 0; a < w->prank[k]; ++a) {
        const mpcg_real *u = tk + 3 * a;
        mpcg_real *dst = w->red + (w->poff[k] + a) * nr;
        const mpcg_real *src;
        if (codes[k] == 0) {
            src = H + (3 * k + a) * n;      /* T_k = I: row 3k + a of H */
        } else {
            const mpcg_real *h0 = H + 3 * k * n;
            for (q = 3 * k + 3; q < n; ++q) {
                w->xt[q] = u[0] * h0[q] + u[1] * h0[n + q] + u[2] * h0[2 * n + q];
            }
            src = w->xt;
        }
        for (l = k + 1; l < m; ++l) {
            const mpcg_real *sl = src + 3 * l;
            const mpcg_real *tl = w->pbasis + 9 * l;
            const int ol = w->poff[l];
            if (codes[l] == 0) {
                dst[ol] = sl[0];
                dst[ol + 1] = sl[1];
                dst[ol + 2] = sl[2];
            } else {
                for (b = 0; b < w->prank[l]; ++b) {
                    dst[ol + b] = sl[0] * tl[3 * b] + sl[1] * tl[3 * b + 1] +
                                  sl[2] * tl[3 * b + 2];
                }
            }
        }
    }
}

/** Reduced gradient w->gr = -T^T (g + H t), with g + H t left in w->zp. */
static void reduced_gradient(mpcg_admm_work *w, int m, const mpcg_real *H, const mpcg_real *g)
{
    const int n = 3 * m;
    int k, a, p, q;
    for (p = 0; p < n; ++p) {
        w->zp[p] = g[p];
    }
    for (k = 0; k < m; ++k) {
        for (q = 0; q < 3; ++q) {
            if (w->pfix[3 * k + q] != (mpcg_real)0) {
                add_col(H, n, 3 * k + q, w->pfix[3 * k + q], w->zp);
            }
        }
    }
    for (k = 0; k < m; ++k) {
        const mpcg_real *tk = w->pbasis + 9 * k;
        const mpcg_real *vk = w->zp + 3 * k;
        for (a = 0; a < w->prank[k]; ++a) {
            w->gr[w->poff[k] + a] = -(tk[3 * a] * vk[0] + tk[3 * a + 1] * vk[1] +
                                      tk[3 * a + 2] * vk[2]);
        }
    }
}

/** Polished point w->zp = T phi + t, phi in w->gr. */
static void expand_point(mpcg_admm_work *w, int m)
{
    int k, a, p;
    for (k = 0; k < m; ++k) {
        const mpcg_real *tk = w->pbasis + 9 * k;
        mpcg_real *f = w->zp + 3 * k;
        for (p = 0; p < 3; ++p) {
            f[p] = w->pfix[3 * k + p];
        }
        for (a = 0; a < w->prank[k]; ++a) {
            const mpcg_real ph = w->gr[w->poff[k] + a];
            f[0] += tk[3 * a] * ph;
            f[1] += tk[3 * a + 1] * ph;
            f[2] += tk[3 * a + 2] * ph;
        }
    }
}

/** Acceptance test of a polished point: polish_tol and the ADMM tolerances. */
static int polish_accepted(const admm_res *r, const mpcg_admm_settings *s)
{
    return r->rp <= s->polish_tol * r_max((mpcg_real)1, r->az_n) &&
           r->rd <= s->polish_tol * r_max(r_max(r->hz_n, r->aty_n), r->g_n) &&
           r->rp <= eps_primal(r, s->eps_abs, s->eps_rel) &&
           r->rd <= eps_dual(r, s->eps_abs, s->eps_rel);
}

/**
 * One polish attempt for the per-foot codes @p codes. On return w->zp, w->yp hold
 * the polished point and r its residuals (unless the reduced Hessian could not
 * be factored: returns -1). Returns 1 if accepted, 0 if not.
 */
static int polish(mpcg_admm_work *w, int m, const mpcg_real *H, const mpcg_real *g,
                  mpcg_real mu, const mpcg_real *fmax, const int *codes,
                  const mpcg_admm_settings *s, admm_res *r)
{
    const int n = 3 * m;
    const int nr = polish_bases(w, m, mu, fmax, codes);
    int k, q;

    /* Upper triangle of T^T H T (nr x nr, leading dimension nr), row block by row block. */
    for (k = 0; k < m; ++k) {
        if (w->prank[k] == 0) {
            continue;
        }
        reduced_diag_block(w, n, H, k, nr);
        reduced_offdiag_blocks(w, m, H, codes, k, nr);
    }
    if (nr > 0 && mpcg_chol_upper(w->red, nr, w->red_dinv) != 0) {
        return -1;
    }
    reduced_gradient(w, m, H, g);
    if (nr > 0) {
        chol_solve_upper(w->red, w->red_dinv, nr, w->gr);
    }
    expand_point(w, m);
    /* Gradient, duals, residuals. */
    mpcg_symv_upper(H, n, w->zp, w->hz);
    for (k = 0; k < m; ++k) {
        mpcg_real gk[3];
        for (q = 0; q < 3; ++q) {
            gk[q] = w->hz[3 * k + q] + g[3 * k + q];
        }
        foot_duals(codes[k], mu, gk, w->yp + 5 * k);
    }
    residuals(w, m, g, mu, fmax, w->zp, w->hz, w->yp, r);
    if (!res_finite(r)) {
        return 0;
    }
    return polish_accepted(r, s);
}

/**
 * Polishes on @p codes0, then, while not accepted and at most settings.polish_refine
 * times, corrects the codes (foot_correct) and polishes again. Counts every
 * reduced solve in *attempts. Returns 1 if a polished point was accepted.
 */
static int polish_refine(mpcg_admm_work *w, int m, const mpcg_real *H, const mpcg_real *g,
                         mpcg_real mu, const mpcg_real *fmax, const int *codes0,
                         const mpcg_admm_settings *s, admm_res *r, int *attempts)
{
    int k, step, changed;
    for (k = 0; k < m; ++k) {
        w->pcode[k] = codes0[k];
    }
    for (step = 0;; ++step) {
        int st;
        mpcg_real tol_p, tol_d;
        ++*attempts;
        st = polish(w, m, H, g, mu, fmax, w->pcode, s, r);
        if (st == 1) {
            return 1;
        }
        if (st < 0 || step >= s->polish_refine) {
            return 0;
        }
        tol_p = s->polish_tol * r_max((mpcg_real)1, r->az_n);
        tol_d = s->polish_tol * r_max(r_max(r->hz_n, r->aty_n), r->g_n);
        changed = 0;
        for (k = 0; k < m; ++k) {
            mpcg_real gk[3];
            int c;
            gk[0] = w->hz[3 * k] + g[3 * k];
            gk[1] = w->hz[3 * k + 1] + g[3 * k + 1];
            gk[2] = w->hz[3 * k + 2] + g[3 * k + 2];
            c = foot_correct(w->pcode[k], mu, fmax[k], w->zp + 3 * k, gk, tol_p, tol_d);
            changed |= c != w->pcode[k];
            w->pcode[k] = c;
        }
        if (!changed) {
            return 0;
        }
    }
}

/* ------------------------------------------------------------------------- */
/* Public API                                                                 */
/* ------------------------------------------------------------------------- */

void mpcg_admm_default_settings(mpcg_admm_settings *s)
{
    if (s == 0) {
        return;
    }
    s->rho = (mpcg_real)1e-3;
    s->sigma = (mpcg_real)1e-6;
    s->alpha = (mpcg_real)1.6;
    s->eps_abs = (mpcg_real)1e-4;
    s->eps_rel = (mpcg_real)1e-4;
    s->max_iter = 4000;
    s->check_termination = 5;
    s->scaling = 1;
    s->adaptive_rho = 1;
    s->adaptive_rho_interval = 10;
    s->adaptive_rho_tolerance = (mpcg_real)5;
    s->warm_start = 1;
    s->polish = 1;
    s->polish_early = 10;
    s->polish_refine = 2;
    s->polish_retries = 3;
    s->polish_tol = (mpcg_real)ADMM_POLISH_TOL_DEFAULT;
}

void mpcg_admm_init(mpcg_admm_work *w)
{
    if (w == 0) {
        return;
    }
    w->n_stored = 0;
    w->last_try_valid = 0;
    w->rho_stored = 0;
}

static int settings_valid(const mpcg_admm_settings *s)
{
    return r_finite(s->rho) && s->rho > (mpcg_real)0 &&
           r_finite(s->sigma) && s->sigma > (mpcg_real)0 &&
           s->alpha > (mpcg_real)0 && s->alpha < (mpcg_real)2 &&
           r_finite(s->eps_abs) && s->eps_abs >= (mpcg_real)0 &&
           r_finite(s->eps_rel) && s->eps_rel >= (mpcg_real)0 &&
           s->max_iter >= 1 && s->check_termination >= 1 &&
           s->scaling >= 0 && s->scaling <= 50 &&
           s->adaptive_rho_interval >= 1 &&
           r_finite(s->adaptive_rho_tolerance) &&
           s->adaptive_rho_tolerance >= (mpcg_real)1 &&
           s->polish_early >= 0 && s->polish_refine >= 0 && s->polish_retries >= 0 &&
           s->polish_tol > (mpcg_real)0 && s->polish_tol < (mpcg_real)1;
}

static int input_valid(int m, const mpcg_real *H, const mpcg_real *g, mpcg_real mu,
                       const mpcg_real *fmax)
{
    int i, j, n;
    if (m < 1 || m > MPCG_ADMM_M_MAX || H == 0 || g == 0 || fmax == 0) {
        return 0;
    }
    if (!(mu >= MPCG_ADMM_MU_MIN && mu <= MPCG_ADMM_MU_MAX)) {
        return 0; /* also NaN; c = 1/mu and c^2 must stay finite */
    }
    n = 3 * m;
    for (i = 0; i < m; ++i) {
        if (!r_finite(fmax[i]) || !(fmax[i] > (mpcg_real)0)) {
            return 0;
        }
    }
    for (i = 0; i < n; ++i) {
        if (!r_finite(g[i])) {
            return 0;
        }
    }
    for (i = 0; i < n; ++i) {
        for (j = i; j < n; ++j) {
            if (!r_finite(H[i * n + j])) {
                return 0;
            }
        }
    }
    return 1;
}

static void fill_info(mpcg_admm_info *info, int status, int polish_status, int iters,
                      int rho_updates, int attempts, int warm, mpcg_real rho,
                      const admm_res *r, mpcg_real ep, mpcg_real ed)
{
    if (info == 0) {
        return;
    }
    info->status = status;
    info->polish_status = polish_status;
    info->iterations = iters;
    info->rho_updates = rho_updates;
    info->polish_attempts = attempts;
    info->warm_started = warm;
    info->rho = rho;
    info->primal_residual = r ? r->rp : (mpcg_real)0;
    info->dual_residual = r ? r->rd : (mpcg_real)0;
    info->eps_primal = ep;
    info->eps_dual = ed;
    info->objective = r ? r->obj : (mpcg_real)0;
}

/** Stores the accepted polished point as the solution (z, warm start, duals). */
static void store_polished(mpcg_admm_work *w, int m, const mpcg_real *fmax, mpcg_real *z)
{
    int i, k;
    for (i = 0; i < 3 * m; ++i) {
        z[i] = w->zp[i];
        w->xs[i] = w->zp[i];
    }
    for (k = 0; k < m; ++k) {
        for (i = 0; i < 5; ++i) {
            const mpcg_real up = i == 4 ? fmax[k] : (mpcg_real)HUGE_VAL;
            w->zs[5 * k + i] = r_min(r_max(w->az[5 * k + i], (mpcg_real)0), up);
            w->ys[5 * k + i] = w->yp[5 * k + i];
        }
    }
}

/** State of one mpcg_admm_solve call shared by its steps (problem, counters, tolerances). */
typedef struct admm_run {
    const mpcg_admm_settings *s;
    const mpcg_real *H, *g, *fmax;
    mpcg_real mu;
    int m;
    admm_res res, pres;              /* last checked iterate, last polished point */
    int codes[MPCG_ADMM_M_MAX];      /* active-set codes of the next polish */
    int warm, attempts, rho_updates, retries, polished, tried, have_res, early_left;
    mpcg_real ea, er, rho_inv;       /* current (tightened) tolerances, 1 / rho */
} admm_run;

/** What one ADMM iteration tells the loop. */
enum { ADMM_STEP_CONTINUE, ADMM_STEP_STOP, ADMM_STEP_ERROR };

/** Invalid input: z = 0 (when it can be written) and the info of the failure. */
static int fail_invalid_input(int m, mpcg_real *z, mpcg_admm_info *info)
{
    int i;
    if (z != 0 && m >= 1) {     /* z holds 3 m entries by contract */
        for (i = 0; i < 3 * m; ++i) {
            z[i] = 0;
        }
    }
    fill_info(info, MPCG_ADMM_INVALID_INPUT, MPCG_ADMM_POLISH_NOT_RUN, 0, 0, 0, 0,
              (mpcg_real)0, 0, (mpcg_real)0, (mpcg_real)0);
    return MPCG_ADMM_INVALID_INPUT;
}

/** Runs polish_refine on run->codes and remembers them as the last tried set. */
static int polish_codes(admm_run *run, mpcg_admm_work *w)
{
    int k;
    run->tried = 1;
    for (k = 0; k < run->m; ++k) {
        w->try_code[k] = run->codes[k];
    }
    w->last_try_valid = 1;
    return polish_refine(w, run->m, run->H, run->g, run->mu, run->fmax, run->codes, run->s,
                         &run->pres, &run->attempts);
}

/** Polish before any iteration on the stored active set (warm) or the empty one. */
static int polish_first(admm_run *run, mpcg_admm_work *w)
{
    int k;
    --run->early_left;
    for (k = 0; k < run->m; ++k) {
        run->codes[k] = run->warm ? foot_code(w->ys + 5 * k) : 0;
    }
    return polish_codes(run, w);
}

/** ADMM start point (stored solution rescaled, or zero) and rho. */
static void start_point(admm_run *run, mpcg_admm_work *w)
{
    const int m = run->m, n = 3 * m, nc = 5 * m;
    int i, k, r;
    if (run->warm) {
        w->rho = r_min(r_max(w->rho_stored, ADMM_RHO_MIN), ADMM_RHO_MAX);
        for (i = 0; i < n; ++i) {
            w->xbar[i] = w->xs[i] / w->d[i];
        }
        for (k = 0; k < m; ++k) {
            for (r = 0; r < 5; ++r) {
                const int ir = 5 * k + r;
                mpcg_real zb = r_max(w->e[ir] * w->zs[ir], (mpcg_real)0);
                if (r == 4) {
                    zb = r_min(zb, w->ubar[k]);
                }
                w->zbar[ir] = zb;
                w->ybar[ir] = w->c * w->ys[ir] / w->e[ir];
            }
        }
        return;
    }
    w->rho = run->s->rho;
    for (i = 0; i < n; ++i) {
        w->xbar[i] = 0;
    }
    for (i = 0; i < nc; ++i) {
        w->zbar[i] = 0;
        w->ybar[i] = 0;
    }
}

/** Linear solve: x tilde = (Hbar + sigma I + rho Abar^T Abar)^-1 (sigma xbar - gbar
 *  + Abar^T (rho zbar - ybar)), into w->xt. */
static void solve_x_tilde(mpcg_admm_work *w, int m, mpcg_real sigma)
{
    int k, r, i;
    for (k = 0; k < m; ++k) {
        const mpcg_real *a = w->abar + 15 * k;
        mpcg_real wv[5];
        for (r = 0; r < 5; ++r) {
            wv[r] = w->rho * w->zbar[5 * k + r] - w->ybar[5 * k + r];
        }
        for (i = 0; i < 3; ++i) {
            const int iv = 3 * k + i;
            w->xt[iv] = sigma * w->xbar[iv] - w->gbar[iv] + a[i] * wv[0] +
                        a[3 + i] * wv[1] + a[6 + i] * wv[2] + a[9 + i] * wv[3] +
                        a[12 + i] * wv[4];
        }
    }
    chol_solve_upper(w->kkt, w->kkt_dinv, 3 * m, w->xt);
}

/** Slack and dual update: relaxed z, projection on the bounds, y += rho (zr - zn). */
static void project_slack_dual(mpcg_admm_work *w, int m, mpcg_real alpha, mpcg_real rho_inv)
{
    int k, r;
    for (k = 0; k < m; ++k) {
        const mpcg_real *a = w->abar + 15 * k;
        const mpcg_real *xk = w->xt + 3 * k;
        for (r = 0; r < 5; ++r) {
            const int ir = 5 * k + r;
            const mpcg_real zt = a[3 * r] * xk[0] + a[3 * r + 1] * xk[1] +
                                 a[3 * r + 2] * xk[2];
            const mpcg_real zr = alpha * zt + ((mpcg_real)1 - alpha) * w->zbar[ir];
            /* y + rho (zr - zn) = rho (v - zn): exactly 0 when v is not clipped. */
            const mpcg_real v = zr + w->ybar[ir] * rho_inv;
            mpcg_real zn = r_max(v, (mpcg_real)0);
            if (r == 4) {
                zn = r_min(zn, w->ubar[k]);
            }
            w->ybar[ir] = w->rho * (v - zn);
            w->zbar[ir] = zn;
        }
    }
}

/** Relaxed primal update xbar = alpha x tilde + (1 - alpha) xbar. */
static void relax_x(mpcg_admm_work *w, int m, mpcg_real alpha)
{
    int i;
    for (i = 0; i < 3 * m; ++i) {
        w->xbar[i] = alpha * w->xt[i] + ((mpcg_real)1 - alpha) * w->xbar[i];
    }
}

/** Cost and residuals of the unscaled iterate (w->zu, w->yu, w->hz) into run->res. */
static void iterate_residuals(admm_run *run, mpcg_admm_work *w)
{
    const int n = 3 * run->m, nc = 5 * run->m;
    int i;
    for (i = 0; i < n; ++i) {
        w->zu[i] = w->d[i] * w->xbar[i];
    }
    for (i = 0; i < nc; ++i) {
        w->yu[i] = w->e[i] * w->ybar[i] / w->c;
    }
    mpcg_symv_upper(run->H, n, w->zu, w->hz);
    residuals(w, run->m, run->g, run->mu, run->fmax, w->zu, w->hz, w->yu, &run->res);
    run->have_res = 1;
}

/** OSQP compute_rho_estimate on the scaled residuals of the last check. */
static mpcg_real rho_estimate(const mpcg_admm_work *w, int m, const mpcg_real *g)
{
    const int n = 3 * m, nc = 5 * m;
    mpcg_real pr = 0, pn = 0, dr = 0, dn = 0, rho_new;
    int i;
    for (i = 0; i < nc; ++i) {
        const mpcg_real ax = w->e[i] * w->az[i];
        pr = r_max(pr, r_abs(ax - w->zbar[i]));
        pn = r_max(pn, r_max(r_abs(ax), r_abs(w->zbar[i])));
    }
    for (i = 0; i < n; ++i) {
        const mpcg_real sc = w->c * w->d[i];
        dr = r_max(dr, r_abs(sc * (w->hz[i] + g[i] + w->aty[i])));
        dn = r_max(dn, r_max(r_max(r_abs(sc * w->hz[i]), r_abs(sc * w->aty[i])),
                             r_abs(w->gbar[i])));
    }
    pr /= pn + ADMM_DIV_TOL;
    dr /= dn + ADMM_DIV_TOL;
    rho_new = w->rho * r_sqrt(pr / (dr + ADMM_DIV_TOL));
    return r_min(r_max(rho_new, ADMM_RHO_MIN), ADMM_RHO_MAX);
}

/** Polish step: polishes on the iterate's active set unless it is the last one tried;
 *  returns 1 if a polished point was accepted. */
static int polish_iterate(admm_run *run, mpcg_admm_work *w, int conv)
{
    int k, same = w->last_try_valid;
    for (k = 0; k < run->m; ++k) {
        run->codes[k] = foot_code(w->yu + 5 * k);
        same = same && run->codes[k] == w->try_code[k];
    }
    if (same) {
        return 0;
    }
    if (!conv) {
        --run->early_left;
    }
    return polish_codes(run, w);
}

/** Termination check on a converged iterate: 1 to stop, 0 after tightening the
 *  tolerances (a polish retry), never below what the precision can reach. */
static int converged_stop(admm_run *run)
{
    if (!run->s->polish || run->retries >= run->s->polish_retries) {
        return 1;
    }
    if (run->er * (mpcg_real)0.1 < ADMM_EPS_FLOOR && run->ea * (mpcg_real)0.1 < ADMM_EPS_FLOOR) {
        return 1;
    }
    ++run->retries;
    run->ea *= (mpcg_real)0.1;
    run->er *= (mpcg_real)0.1;
    return 0;
}

/** Rho update: refactors when the estimate is off by more than the tolerance factor;
 *  returns nonzero if the factorisation failed. */
static int update_rho(admm_run *run, mpcg_admm_work *w, mpcg_real rho_new)
{
    const mpcg_real tol = run->s->adaptive_rho_tolerance;
    if (!(rho_new > w->rho * tol || rho_new * tol < w->rho)) {
        return 0;
    }
    w->rho = rho_new;
    run->rho_inv = (mpcg_real)1 / w->rho;
    ++run->rho_updates;
    return factor_kkt(w, run->m, run->H, run->s->sigma);
}

/** One ADMM iteration: linear solve, slack and dual update, then on check iterations
 *  residuals, rho estimate, polish, termination and rho update. */
static int admm_iteration(admm_run *run, mpcg_admm_work *w, int iter)
{
    const mpcg_admm_settings *s = run->s;
    const int adapt = s->adaptive_rho && iter % s->adaptive_rho_interval == 0;
    int conv;
    mpcg_real rho_new = w->rho;
    solve_x_tilde(w, run->m, s->sigma);
    project_slack_dual(w, run->m, s->alpha, run->rho_inv);
    relax_x(w, run->m, s->alpha);
    if (!(iter % s->check_termination == 0 || iter == s->max_iter || adapt)) {
        return ADMM_STEP_CONTINUE;
    }
    iterate_residuals(run, w);
    if (!res_finite(&run->res)) {
        return ADMM_STEP_ERROR;
    }
    conv = run->res.rp <= eps_primal(&run->res, run->ea, run->er) &&
           run->res.rd <= eps_dual(&run->res, run->ea, run->er);
    if (adapt) {
        rho_new = rho_estimate(w, run->m, run->g);
    }
    if (s->polish && (conv || run->early_left > 0) && polish_iterate(run, w, conv)) {
        run->polished = 1;
        return ADMM_STEP_STOP;
    }
    if (conv && converged_stop(run)) {
        return ADMM_STEP_STOP;
    }
    if (adapt && update_rho(run, w, rho_new) != 0) {
        return ADMM_STEP_ERROR;
    }
    return ADMM_STEP_CONTINUE;
}

/** Numerical error: z = 0, the stored solution forgotten, the info of the failure. */
static int fail_numerical(const admm_run *run, mpcg_admm_work *w, mpcg_real *z,
                          mpcg_admm_info *info)
{
    int i;
    for (i = 0; i < 3 * run->m; ++i) {
        z[i] = 0;
    }
    w->n_stored = 0;
    fill_info(info, MPCG_ADMM_NUMERICAL_ERROR, run->tried ? MPCG_ADMM_POLISH_FAILED :
              MPCG_ADMM_POLISH_NOT_RUN, 0, run->rho_updates, run->attempts, run->warm, w->rho, 0,
              (mpcg_real)0, (mpcg_real)0);
    return MPCG_ADMM_NUMERICAL_ERROR;
}

/** Returns the accepted polished point as the solution, stored for the warm start. */
static int finish_polished(const admm_run *run, mpcg_admm_work *w, int iter, mpcg_real rho,
                           mpcg_real *z, mpcg_admm_info *info)
{
    const mpcg_admm_settings *s = run->s;
    store_polished(w, run->m, run->fmax, z);
    w->n_stored = run->m;
    w->rho_stored = rho;
    fill_info(info, MPCG_ADMM_SOLVED, MPCG_ADMM_POLISH_SUCCESS, iter, run->rho_updates,
              run->attempts, run->warm, rho, &run->pres,
              eps_primal(&run->pres, s->eps_abs, s->eps_rel),
              eps_dual(&run->pres, s->eps_abs, s->eps_rel));
    return MPCG_ADMM_SOLVED;
}

/** Returns the ADMM iterate of the last check (not touched after it), stored for the
 *  warm start; solved iff it meets the caller's tolerances. */
static int finish_iterate(const admm_run *run, mpcg_admm_work *w, int iter, mpcg_real *z,
                          mpcg_admm_info *info)
{
    const int n = 3 * run->m, nc = 5 * run->m;
    const mpcg_real ep = eps_primal(&run->res, run->s->eps_abs, run->s->eps_rel);
    const mpcg_real ed = eps_dual(&run->res, run->s->eps_abs, run->s->eps_rel);
    const int st = (run->res.rp <= ep && run->res.rd <= ed) ? MPCG_ADMM_SOLVED
                                                            : MPCG_ADMM_MAX_ITER;
    int i;
    for (i = 0; i < n; ++i) {
        z[i] = w->d[i] * w->xbar[i];
        w->xs[i] = z[i];
    }
    for (i = 0; i < nc; ++i) {
        w->zs[i] = w->zbar[i] / w->e[i];
        w->ys[i] = w->e[i] * w->ybar[i] / w->c;
    }
    w->n_stored = run->m;
    w->rho_stored = w->rho;
    fill_info(info, st, run->tried ? MPCG_ADMM_POLISH_FAILED : MPCG_ADMM_POLISH_NOT_RUN,
              iter, run->rho_updates, run->attempts, run->warm, w->rho, &run->res, ep, ed);
    return st;
}

/** Scaling, start point, factorisation and the ADMM loop, then the answer. */
static int admm_run_loop(admm_run *run, mpcg_admm_work *w, mpcg_real *z, mpcg_admm_info *info)
{
    const mpcg_admm_settings *s = run->s;
    int iter, step = ADMM_STEP_CONTINUE;
    scale_problem(w, run->m, run->H, run->g, run->mu, run->fmax, s->scaling);
    start_point(run, w);
    if (factor_kkt(w, run->m, run->H, s->sigma) != 0) {
        return fail_numerical(run, w, z, info);
    }
    run->rho_inv = (mpcg_real)1 / w->rho;
    run->ea = s->eps_abs;
    run->er = s->eps_rel;
    for (iter = 1; iter <= s->max_iter && step == ADMM_STEP_CONTINUE; ++iter) {
        step = admm_iteration(run, w, iter);
    }
    if (step == ADMM_STEP_ERROR) {
        return fail_numerical(run, w, z, info);
    }
    iter = step == ADMM_STEP_STOP ? iter - 1 : s->max_iter;
    if (run->polished) {
        return finish_polished(run, w, iter, w->rho, z, info);
    }
    if (!run->have_res) {
        return fail_numerical(run, w, z, info); /* unreachable: the last iteration checks */
    }
    return finish_iterate(run, w, iter, z, info);
}

int mpcg_admm_solve(mpcg_admm_work *w, int m, const mpcg_real *H,
                    const mpcg_real *g, mpcg_real mu, const mpcg_real *fmax,
                    const mpcg_admm_settings *s, mpcg_real *z,
                    mpcg_admm_info *info)
{
    mpcg_admm_settings def;
    admm_run run;

    if (s == 0) {
        mpcg_admm_default_settings(&def);
        s = &def;
    }
    if (w == 0 || z == 0 || !settings_valid(s) || !input_valid(m, H, g, mu, fmax)) {
        return fail_invalid_input(m, z, info);
    }
    run.s = s;
    run.H = H;
    run.g = g;
    run.mu = mu;
    run.fmax = fmax;
    run.m = m;
    run.warm = s->warm_start && w->n_stored == m;
    run.attempts = run.rho_updates = run.retries = 0;
    run.polished = run.tried = run.have_res = 0;
    run.early_left = s->polish ? s->polish_early : 0;
    w->last_try_valid = 0;
    if (run.early_left > 0 && polish_first(&run, w)) {
        /* Solved before any iteration: rho stays the stored one (cold: the setting). */
        return finish_polished(&run, w, 0, run.warm ? w->rho_stored : s->rho, z, info);
    }
    return admm_run_loop(&run, w, z, info);
}

void mpcg_admm_get_y(const mpcg_admm_work *w, int m, mpcg_real *y)
{
    int i;
    if (w == 0 || y == 0 || m < 1 || m > MPCG_ADMM_M_MAX) {
        return;
    }
    for (i = 0; i < 5 * m; ++i) {
        y[i] = w->n_stored == m ? w->ys[i] : (mpcg_real)0;
    }
}

void mpcg_admm_get_dual(const mpcg_admm_work *w, int m, mpcg_real *lam)
{
    int k, r;
    if (w == 0 || lam == 0 || m < 1 || m > MPCG_ADMM_M_MAX) {
        return;
    }
    for (k = 0; k < m; ++k) {
        const mpcg_real *y = w->ys + 5 * k;
        mpcg_real *l = lam + 6 * k;
        for (r = 0; r < 6; ++r) {
            l[r] = 0;
        }
        if (w->n_stored != m) {
            continue;
        }
        for (r = 0; r < 4; ++r) {
            l[r] = -y[r];
        }
        l[4] = r_max(-y[4], (mpcg_real)0);
        l[5] = r_max(y[4], (mpcg_real)0);
    }
}

const char *mpcg_admm_status_message(int status)
{
    switch (status) {
    case MPCG_ADMM_SOLVED:
        return "solved";
    case MPCG_ADMM_MAX_ITER:
        return "maximum iterations reached";
    case MPCG_ADMM_NUMERICAL_ERROR:
        return "numerical error (H not positive definite or non-finite iterate)";
    case MPCG_ADMM_INVALID_INPUT:
        return "invalid input";
    default:
        return "unknown status";
    }
}
