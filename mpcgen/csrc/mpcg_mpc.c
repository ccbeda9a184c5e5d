/**
 * @file mpcg_mpc.c
 * @brief One MPC update: validate, generated model, structured condensing, QP solve.
 */
#include "mpcg_mpc.h"

#include <math.h>

#define MPCG_MODEL_NOUT 7 /* outputs of the generated model function */

void mpcg_default_settings(mpcg_settings *s)
{
    s->max_iter = 0;
    s->warm_start = 1; /* measured on the recorded hard sets (see mpcg_settings) */
    s->warm_shift = 1;
}

int mpcg_init(mpcg_workspace *ws)
{
#ifdef MPCG_SOLVER_ADMM
    mpcg_admm_init(&ws->solver);
#else
    mpcg_exact_init(&ws->solver);
#endif
    ws->prev_m = 0;
    return 0;
}

/* First offset in [off, off + n) whose |value| is outside [lo, hi] (every value finite,
 * lo = 0 means no lower bound on |value|), or -1. */
static int out_of_range(const double *p, int off, int n, double lo, double hi)
{
    int i;
    for (i = off; i < off + n; ++i) {
        if (!(fabs(p[i]) >= lo && fabs(p[i]) <= hi)) return i;
    }
    return -1;
}

/* 1 if p[0..MPCG_NP) are all finite: x - x is 0 for a finite x and NaN for inf or NaN
 * (four sums, so that the common case is one short pass; the caller then finds the first
 * bad entry only when there is one). */
static int all_finite(const double *p)
{
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    int i;
    for (i = 0; i + 4 <= MPCG_NP; i += 4) {
        s[0] += p[i] - p[i];
        s[1] += p[i + 1] - p[i + 1];
        s[2] += p[i + 2] - p[i + 2];
        s[3] += p[i + 3] - p[i + 3];
    }
    for (i = MPCG_NP - MPCG_NP % 4; i < MPCG_NP; ++i) {
        s[0] += p[i] - p[i];
    }
    return (s[0] + s[1]) + (s[2] + s[3]) == 0.0;
}

/* The reference's bounds on |value|, per group of three entries of each step (roll, pitch,
 * yaw | position | angular velocity | velocity). */
static const double ref_max[4] = {MPCG_ANGLE_MAX, MPCG_POSITION_MAX, MPCG_ANGULAR_VELOCITY_MAX,
                                  MPCG_VELOCITY_MAX};

/* The first reference entry out of its range, group by group as the table of
 * check_ranges() would order them (every angle of the horizon first), or -1. The common
 * case is one pass without early exits: the largest |value| of each of the 12 entries over
 * the horizon (every value is finite here), against its group's bound. */
static int reference_out_of_range(const double *p)
{
    double big[12] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    int t, c, g, ok = 1;
    for (t = 0; t < MPCG_N; ++t) {
        const double *r = p + MPCG_P_REFERENCE + 12 * t;
        for (c = 0; c < 12; ++c) {
            const double a = fabs(r[c]);
            big[c] = a > big[c] ? a : big[c];
        }
    }
    for (c = 0; c < 12; ++c) {
        ok &= big[c] <= ref_max[c / 3];
    }
    for (g = 0; !ok && g < 4; ++g) {
        for (t = 0; t < MPCG_N; ++t) {
            const int bad = out_of_range(p, MPCG_P_REFERENCE + 3 * g + 12 * t, 3, 0.0, ref_max[g]);
            if (bad >= 0) return bad;
        }
    }
    return -1;
}

/* Ranges of mpcg_check_params() (see mpcg_mpc.h), in the order they are checked (the
 * reference last, reference_out_of_range()). */
static int check_ranges(const double *p)
{
    static const struct { int off, n, stride, len; double lo, hi; } r[] = {
        {MPCG_P_MASS, 1, 1, 1, MPCG_MASS_MIN, MPCG_MASS_MAX},
        {MPCG_P_MU, 1, 1, 1, MPCG_MU_MIN, MPCG_MU_MAX},
        {MPCG_P_F_MAX, 1, 1, 1, MPCG_F_MAX_MIN, MPCG_F_MAX_MAX},
        {MPCG_P_DT, 1, 1, 1, MPCG_DT_MIN, MPCG_DT_MAX},
        {MPCG_P_ALPHA, 1, 1, 1, MPCG_ALPHA_MIN, MPCG_ALPHA_MAX},
        {MPCG_P_GRAVITY, 1, 1, 1, MPCG_GRAVITY_MIN, MPCG_GRAVITY_MAX},
        {MPCG_P_WEIGHTS, 1, 1, 12, 0.0, MPCG_WEIGHT_MAX},
        {MPCG_P_INERTIA, 3, 4, 1, MPCG_INERTIA_MIN, MPCG_INERTIA_MAX},
        {MPCG_P_POSITION, 1, 1, 3, 0.0, MPCG_POSITION_MAX},
        {MPCG_P_VELOCITY, 1, 1, 3, 0.0, MPCG_VELOCITY_MAX},
        {MPCG_P_ANGULAR_VELOCITY, 1, 1, 3, 0.0, MPCG_ANGULAR_VELOCITY_MAX},
        {MPCG_P_FEET, 12 * MPCG_N_FEET_SETS, 1, 1, 0.0, MPCG_FOOT_MAX},
    };
    unsigned k;
    int j, bad;
    for (k = 0; k < sizeof r / sizeof r[0]; ++k) {
        for (j = 0; j < r[k].n; ++j) {
            bad = out_of_range(p, r[k].off + j * r[k].stride, r[k].len, r[k].lo, r[k].hi);
            if (bad >= 0) return bad;
        }
    }
    return reference_out_of_range(p);
}

int mpcg_check_params(const double *p)
{
    int i;
    if (!all_finite(p)) {
        for (i = 0; i < MPCG_NP; ++i) {
            if (!isfinite(p[i])) {
                return i; /* the first one */
            }
        }
    }
    if (!(p[MPCG_P_MASS] > 0.0)) return MPCG_P_MASS; /* signs first: |value| is checked below */
    if (!(p[MPCG_P_MU] > 0.0)) return MPCG_P_MU;
    if (!(p[MPCG_P_F_MAX] > 0.0)) return MPCG_P_F_MAX;
    if (!(p[MPCG_P_DT] > 0.0)) return MPCG_P_DT;
    if (!(p[MPCG_P_ALPHA] > 0.0)) return MPCG_P_ALPHA;
    if (!(p[MPCG_P_GRAVITY] > 0.0)) return MPCG_P_GRAVITY;
    for (i = 0; i < 12; ++i) {
        if (p[MPCG_P_WEIGHTS + i] < 0.0) return MPCG_P_WEIGHTS + i;
    }
    i = check_ranges(p);
    if (i >= 0) return i;
    {
        const double *I = p + MPCG_P_INERTIA;
        const double scale = fabs(I[0]) + fabs(I[4]) + fabs(I[8]);
        const double m2 = I[0] * I[4] - I[1] * I[3];
        const double det = I[0] * (I[4] * I[8] - I[5] * I[7]) - I[1] * (I[3] * I[8] - I[5] * I[6]) +
                           I[2] * (I[3] * I[7] - I[4] * I[6]);
        if (fabs(I[1] - I[3]) > 1e-9 * scale || fabs(I[2] - I[6]) > 1e-9 * scale ||
            fabs(I[5] - I[7]) > 1e-9 * scale || !(I[0] > 0.0) || !(m2 > 0.0) || !(det > 0.0)) {
            return MPCG_P_INERTIA;
        }
    }
    {
        const double *q = p + MPCG_P_QUATERNION;
        const double nrm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (fabs(nrm - 1.0) > 1e-2) return MPCG_P_QUATERNION;
    }
    for (i = 0; i < 4 * MPCG_N; ++i) {
        const double c = p[MPCG_P_CONTACTS + i];
        if (c != 0.0 && c != 1.0) return MPCG_P_CONTACTS + i;
    }
    return -1;
}

const char *mpcg_status_message(int status)
{
    switch (status) {
    case MPCG_SOLVED: return "solved";
    case MPCG_MAX_ITER: return "max_iter";
    case MPCG_NUMERICAL_ERROR: return "numerical_error";
    case MPCG_INVALID_INPUT: return "invalid_input";
    default: return "unknown status";
    }
}

unsigned long mpcg_workspace_size(void)
{
    return (unsigned long)sizeof(mpcg_workspace);
}

unsigned long mpcg_info_size(void)
{
    return (unsigned long)sizeof(mpcg_info);
}

unsigned long mpcg_settings_size(void)
{
    return (unsigned long)sizeof(mpcg_settings);
}

static void zero(double *u, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        u[i] = 0.0;
    }
}

static int finish(mpcg_info *info, mpcg_info *local, int status)
{
    local->status = status;
    if (info) {
        *info = *local;
    }
    return status;
}

#ifndef MPCG_SOLVER_ADMM
/* Map the previous update's active set onto the current stance feet. */
static void seed_active(mpcg_workspace *ws, int shift)
{
    int n_prev, i, n = 0, fa = 0;
    const int m = ws->qp.m;
    n_prev = mpcg_exact_get_active(&ws->solver, ws->act);
    for (i = 0; i < n_prev; ++i) {
        const int k_prev = ws->act[i] / MPCG_EXACT_ROWS_PER_FOOT;
        const int row = ws->act[i] % MPCG_EXACT_ROWS_PER_FOOT;
        int foot, target;
        if (k_prev >= ws->prev_m) {
            continue;
        }
        foot = ws->prev_foot[k_prev];
        target = foot - 4 * shift;
        if (target < 0) {
            continue;
        }
        /* stance feet are sorted; find target (advance monotonically) */
        while (fa < m && ws->qp.foot[fa] < target) {
            ++fa;
        }
        if (fa < m && ws->qp.foot[fa] == target) {
            ws->act[n++] = MPCG_EXACT_ROWS_PER_FOOT * fa + row;
        }
    }
    mpcg_exact_set_active(&ws->solver, ws->act, n);
}
#endif

/* Budget used up: make every foot's force of the last iterate satisfy its rows exactly
 * (fz clamped to [0, fmax], then fx, fy to [-mu fz, mu fz]; a force exactly on a face
 * stays there), so a robot is never handed forces outside its friction pyramid. */
static void project_feet(mpcg_real *z, int m, mpcg_real mu, const mpcg_real *fmax)
{
    int k;
    for (k = 0; k < m; ++k) {
        mpcg_real *f = z + 3 * k;
        mpcg_real lim;
        f[2] = f[2] < (mpcg_real)0 ? (mpcg_real)0 : (f[2] > fmax[k] ? fmax[k] : f[2]);
        lim = mu * f[2];
        f[0] = f[0] < -lim ? -lim : (f[0] > lim ? lim : f[0]);
        f[1] = f[1] < -lim ? -lim : (f[1] > lim ? lim : f[1]);
    }
}

static int build(mpcg_workspace *ws, const double *p, int *bad)
{
    mpcg_condense_input in;
    const double *arg[MPCG_MODEL_SZ_ARG + 1];
    double *res[MPCG_MODEL_SZ_RES + MPCG_MODEL_NOUT];
    *bad = mpcg_check_params(p);
    if (*bad >= 0) {
        return MPCG_INVALID_INPUT;
    }
    arg[0] = p;
    res[0] = ws->x0;
    res[1] = ws->a_d;
    res[2] = ws->b_d;
    res[3] = ws->p1;
    res[4] = ws->p2;
    res[5] = ws->q;
    res[6] = ws->x_ref;
    if (mpcg_model(arg, res, ws->model_iw, ws->model_w, 0) != 0) {
        return MPCG_NUMERICAL_ERROR;
    }
    in.x0 = ws->x0;
    in.a_d = ws->a_d;
    in.p1 = ws->p1;
    in.p2 = ws->p2;
    in.q = ws->q;
    in.x_ref = ws->x_ref;
    in.contacts = p + MPCG_P_CONTACTS;
    in.alpha = p[MPCG_P_ALPHA];
    in.f_max = p[MPCG_P_F_MAX];
    in.full = 0; /* both solvers read only the upper triangle of H */
    if (mpcg_condense(&in, &ws->qp) != 0) {
        return MPCG_INVALID_INPUT;
    }
#ifdef MPCG_EXACT_RICCATI /* the stage data of H (H itself is never formed) */
    if (mpcg_ric_setup(&ws->ric, ws->a_d, ws->b_d, ws->q, in.alpha, ws->qp.foot, ws->qp.m) != 0) {
        return MPCG_NUMERICAL_ERROR; /* cannot happen: mpcg_condense lists the feet */
    }
#endif
    return 0;
}

int mpcg_build_qp(mpcg_workspace *ws, const double *p)
{
    int bad, status;
    if (!ws || !p) {
        return MPCG_INVALID_INPUT;
    }
    ws->qp.m = 0;
    status = build(ws, p, &bad);
    return status;
}

int mpcg_get_reduced_qp(mpcg_workspace *ws, int *foot, double *h, double *g)
{
    const int m = ws->qp.m, nv = 3 * ws->qp.m;
    int i;
    for (i = 0; i < m && foot; ++i) {
        foot[i] = ws->qp.foot[i];
    }
#ifdef MPCG_EXACT_RICCATI
    /* H is never formed: column j is H e_j from the stage-wise factorisation's product
     * (the solver's scratch vectors hold e_j and the column). */
    for (i = 0; i < nv && h; ++i) {
        mpcg_real *e = ws->solver.wp, *col = ws->solver.step;
        int j;
        for (j = 0; j < nv; ++j) {
            e[j] = (mpcg_real)(j == i);
        }
        mpcg_ric_multiply(&ws->ric, e, col);
        for (j = 0; j < nv; ++j) {
            h[j * nv + i] = (double)col[j];
        }
    }
#else
    for (i = 0; i < nv && h; ++i) { /* the build holds the upper triangle: mirror it */
        int j;
        for (j = 0; j < nv; ++j) {
            h[i * nv + j] = (double)(j >= i ? ws->qp.h[i * nv + j] : ws->qp.h[j * nv + i]);
        }
    }
#endif
    for (i = 0; i < nv && g; ++i) {
        g[i] = (double)ws->qp.g[i];
    }
    return m;
}

/* Empty report: invalid input, nothing solved yet. */
static void info_reset(mpcg_info *loc)
{
    loc->status = MPCG_INVALID_INPUT;
    loc->iterations = 0;
    loc->n_stance = 0;
    loc->n_active = 0;
    loc->bad_param = -1;
    loc->primal_residual = 0.0;
    loc->dual_residual = 0.0;
    loc->objective = 0.0;
}

#ifdef MPCG_SOLVER_ADMM
/* QP solve (ADMM) of the condensed problem into ws->z; fills the solver part of *loc.
 * Returns the solver's status. */
static int solve_qp(mpcg_workspace *ws, const mpcg_settings *s, int m, mpcg_real mu, mpcg_info *loc)
{
    mpcg_admm_settings as;
    mpcg_admm_info ai;
    int st;
    mpcg_admm_default_settings(&as);
    if (s->max_iter > 0) as.max_iter = s->max_iter;
    as.warm_start = s->warm_start && ws->prev_m == m;
    st = mpcg_admm_solve(&ws->solver, m, ws->qp.h, ws->qp.g, mu, ws->qp.fmax, &as, ws->z, &ai);
    loc->iterations = ai.iterations;
    loc->primal_residual = (double)ai.primal_residual;
    loc->dual_residual = (double)ai.dual_residual;
    loc->objective = (double)ai.objective;
    return st;
}
#else
/* QP solve (exact active set, warm started from the shifted previous active set) of the
 * condensed problem into ws->z; fills the solver part of *loc. Returns the solver's
 * status (MPCG_INVALID_INPUT / _NUMERICAL_ERROR when the stage-wise factor fails). */
static int solve_qp(mpcg_workspace *ws, const mpcg_settings *s, int m, mpcg_real mu, mpcg_info *loc)
{
    mpcg_exact_settings es;
    mpcg_exact_info ei;
    int st;
    mpcg_exact_default_settings(&es);
    if (s->max_iter > 0) es.max_iter = s->max_iter;
    mpcg_exact_set_feet(&ws->solver, ws->qp.foot);
    es.warm_start = 0;
    if (s->warm_start && ws->prev_m > 0) {
        seed_active(ws, s->warm_shift);
        es.warm_start = 1;
    }
#ifdef MPCG_EXACT_RICCATI
    (void)m; /* the stage data know their feet */
    if (mpcg_ric_factor(&ws->ric) != 0) {
        /* finite parameters can still overflow in the model (e.g. a huge alpha or dt):
         * invalid input, as the dense build reports a non-finite H */
        mpcg_exact_init(&ws->solver);
        return mpcg_ric_finite(&ws->ric) ? MPCG_NUMERICAL_ERROR : MPCG_INVALID_INPUT;
    }
    st = mpcg_exact_solve_stagewise(&ws->solver, &ws->ric, ws->qp.g, mu, ws->qp.fmax, &es, ws->z,
                                    &ei);
#else
    st = mpcg_exact_solve(&ws->solver, m, ws->qp.h, ws->qp.g, mu, ws->qp.fmax, &es, ws->z, &ei);
#endif
    loc->iterations = ei.iterations;
    loc->n_active = ei.n_active;
    loc->primal_residual = (double)ei.primal_residual;
    loc->dual_residual = (double)ei.dual_residual;
    loc->objective = (double)ei.objective;
    return st;
}
#endif

/* Output: check the solver's answer, project it on the friction cones after an iteration
 * limit and scatter the stance-foot forces into u. Returns the MPC status. */
static int output_forces(mpcg_workspace *ws, int st, mpcg_real mu, double *u)
{
    const int m = ws->qp.m;
    int i;
    if (st != MPCG_SOLVED && st != MPCG_MAX_ITER) {
        ws->prev_m = 0;
        return st == MPCG_INVALID_INPUT ? MPCG_INVALID_INPUT : MPCG_NUMERICAL_ERROR;
    }
    for (i = 0; i < 3 * m; ++i) {
        if (!isfinite((double)ws->z[i])) {
            zero(u, MPCG_NU);
            ws->prev_m = 0;
            return MPCG_NUMERICAL_ERROR;
        }
    }
    if (st == MPCG_MAX_ITER) {
        project_feet(ws->z, m, mu, ws->qp.fmax);
    }
    for (i = 0; i < m; ++i) {
        const int k = ws->qp.foot[i];
        u[3 * k] = (double)ws->z[3 * i];
        u[3 * k + 1] = (double)ws->z[3 * i + 1];
        u[3 * k + 2] = (double)ws->z[3 * i + 2];
    }
    return st;
}

int mpcg_solve(mpcg_workspace *ws, const double *p, const mpcg_settings *s, double *u, mpcg_info *info)
{
    mpcg_settings defaults;
    mpcg_info loc;
    int i, st, m;
    mpcg_real mu;

    info_reset(&loc);
    if (!ws || !p || !u) {
        if (u) zero(u, MPCG_NU);
        return finish(info, &loc, MPCG_INVALID_INPUT);
    }
    if (!s) {
        mpcg_default_settings(&defaults);
        s = &defaults;
    }
    zero(u, MPCG_NU);
    st = build(ws, p, &loc.bad_param);
    if (st != 0) {
        ws->prev_m = 0;
        return finish(info, &loc, st);
    }
    m = ws->qp.m;
    loc.n_stance = m;
    if (m == 0) { /* all feet in swing over the whole horizon: nothing to decide */
        ws->prev_m = 0;
        return finish(info, &loc, MPCG_SOLVED);
    }
    mu = (mpcg_real)p[MPCG_P_MU];
    st = solve_qp(ws, s, m, mu, &loc);
    ws->prev_m = m;
    for (i = 0; i < m; ++i) {
        ws->prev_foot[i] = ws->qp.foot[i];
    }
    return finish(info, &loc, output_forces(ws, st, mu, u));
}
