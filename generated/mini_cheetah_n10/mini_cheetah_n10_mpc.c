#include "mini_cheetah_n10_internal.h"
/**
 * @file mini_cheetah_n10_mpc.c
 * @brief One MPC update: validate, generated model, structured condensing, QP solve.
 */

#include <math.h>

#define MINI_CHEETAH_N10_MODEL_NOUT 7 /* outputs of the generated model function */

void mini_cheetah_n10_default_settings(mini_cheetah_n10_settings *s)
{
    s->max_iter = 0;
    s->warm_start = 1; /* measured on the recorded hard sets (see mini_cheetah_n10_settings) */
    s->warm_shift = 1;
}

int mini_cheetah_n10_init(mini_cheetah_n10_workspace *ws)
{
#ifdef MINI_CHEETAH_N10_SOLVER_ADMM
    mini_cheetah_n10_admm_init(&ws->solver);
#else
    mini_cheetah_n10_exact_init(&ws->solver);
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

/* 1 if p[0..MINI_CHEETAH_N10_NP) are all finite: x - x is 0 for a finite x and NaN for inf or NaN
 * (four sums, so that the common case is one short pass; the caller then finds the first
 * bad entry only when there is one). */
static int all_finite(const double *p)
{
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    int i;
    for (i = 0; i + 4 <= MINI_CHEETAH_N10_NP; i += 4) {
        s[0] += p[i] - p[i];
        s[1] += p[i + 1] - p[i + 1];
        s[2] += p[i + 2] - p[i + 2];
        s[3] += p[i + 3] - p[i + 3];
    }
    for (i = MINI_CHEETAH_N10_NP - MINI_CHEETAH_N10_NP % 4; i < MINI_CHEETAH_N10_NP; ++i) {
        s[0] += p[i] - p[i];
    }
    return (s[0] + s[1]) + (s[2] + s[3]) == 0.0;
}

/* The reference's bounds on |value|, per group of three entries of each step (roll, pitch,
 * yaw | position | angular velocity | velocity). */
static const double ref_max[4] = {MINI_CHEETAH_N10_ANGLE_MAX, MINI_CHEETAH_N10_POSITION_MAX,
    MINI_CHEETAH_N10_ANGULAR_VELOCITY_MAX,
                                  MINI_CHEETAH_N10_VELOCITY_MAX};

/* The first reference entry out of its range, group by group as the table of
 * check_ranges() would order them (every angle of the horizon first), or -1. The common
 * case is one pass without early exits: the largest |value| of each of the 12 entries over
 * the horizon (every value is finite here), against its group's bound. */
static int reference_out_of_range(const double *p)
{
    double big[12] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    int t, c, g, ok = 1;
    for (t = 0; t < MINI_CHEETAH_N10_N; ++t) {
        const double *r = p + MINI_CHEETAH_N10_P_REFERENCE + 12 * t;
        for (c = 0; c < 12; ++c) {
            const double a = fabs(r[c]);
            big[c] = a > big[c] ? a : big[c];
        }
    }
    for (c = 0; c < 12; ++c) {
        ok &= big[c] <= ref_max[c / 3];
    }
    for (g = 0; !ok && g < 4; ++g) {
        for (t = 0; t < MINI_CHEETAH_N10_N; ++t) {
            const int bad = out_of_range(p, MINI_CHEETAH_N10_P_REFERENCE + 3 * g + 12 * t, 3, 0.0,
                                         ref_max[g]);
            if (bad >= 0) return bad;
        }
    }
    return -1;
}

/* Ranges of mini_cheetah_n10_check_params() (see mini_cheetah_n10.h), in the order they are checked
 * (the
 * reference last, reference_out_of_range()). */
static int check_ranges(const double *p)
{
    static const struct { int off, n, stride, len; double lo, hi; } r[] = {
        {MINI_CHEETAH_N10_P_MASS, 1, 1, 1, MINI_CHEETAH_N10_MASS_MIN, MINI_CHEETAH_N10_MASS_MAX},
        {MINI_CHEETAH_N10_P_MU, 1, 1, 1, MINI_CHEETAH_N10_MU_MIN, MINI_CHEETAH_N10_MU_MAX},
        {MINI_CHEETAH_N10_P_F_MAX, 1, 1, 1, MINI_CHEETAH_N10_F_MAX_MIN, MINI_CHEETAH_N10_F_MAX_MAX},
        {MINI_CHEETAH_N10_P_DT, 1, 1, 1, MINI_CHEETAH_N10_DT_MIN, MINI_CHEETAH_N10_DT_MAX},
        {MINI_CHEETAH_N10_P_ALPHA, 1, 1, 1, MINI_CHEETAH_N10_ALPHA_MIN, MINI_CHEETAH_N10_ALPHA_MAX},
        {MINI_CHEETAH_N10_P_GRAVITY, 1, 1, 1, MINI_CHEETAH_N10_GRAVITY_MIN,
            MINI_CHEETAH_N10_GRAVITY_MAX},
        {MINI_CHEETAH_N10_P_WEIGHTS, 1, 1, 12, 0.0, MINI_CHEETAH_N10_WEIGHT_MAX},
        {MINI_CHEETAH_N10_P_INERTIA, 3, 4, 1, MINI_CHEETAH_N10_INERTIA_MIN,
            MINI_CHEETAH_N10_INERTIA_MAX},
        {MINI_CHEETAH_N10_P_POSITION, 1, 1, 3, 0.0, MINI_CHEETAH_N10_POSITION_MAX},
        {MINI_CHEETAH_N10_P_VELOCITY, 1, 1, 3, 0.0, MINI_CHEETAH_N10_VELOCITY_MAX},
        {MINI_CHEETAH_N10_P_ANGULAR_VELOCITY, 1, 1, 3, 0.0, MINI_CHEETAH_N10_ANGULAR_VELOCITY_MAX},
        {MINI_CHEETAH_N10_P_FEET, 12 * MINI_CHEETAH_N10_N_FEET_SETS, 1, 1, 0.0,
            MINI_CHEETAH_N10_FOOT_MAX},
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

int mini_cheetah_n10_check_params(const double *p)
{
    int i;
    if (!all_finite(p)) {
        for (i = 0; i < MINI_CHEETAH_N10_NP; ++i) {
            if (!isfinite(p[i])) {
                return i; /* the first one */
            }
        }
    }
    /* signs first: |value| is checked below
     * */
    if (!(p[MINI_CHEETAH_N10_P_MASS] > 0.0)) return MINI_CHEETAH_N10_P_MASS;
    if (!(p[MINI_CHEETAH_N10_P_MU] > 0.0)) return MINI_CHEETAH_N10_P_MU;
    if (!(p[MINI_CHEETAH_N10_P_F_MAX] > 0.0)) return MINI_CHEETAH_N10_P_F_MAX;
    if (!(p[MINI_CHEETAH_N10_P_DT] > 0.0)) return MINI_CHEETAH_N10_P_DT;
    if (!(p[MINI_CHEETAH_N10_P_ALPHA] > 0.0)) return MINI_CHEETAH_N10_P_ALPHA;
    if (!(p[MINI_CHEETAH_N10_P_GRAVITY] > 0.0)) return MINI_CHEETAH_N10_P_GRAVITY;
    for (i = 0; i < 12; ++i) {
        if (p[MINI_CHEETAH_N10_P_WEIGHTS + i] < 0.0) return MINI_CHEETAH_N10_P_WEIGHTS + i;
    }
    i = check_ranges(p);
    if (i >= 0) return i;
    {
        const double *I = p + MINI_CHEETAH_N10_P_INERTIA;
        const double scale = fabs(I[0]) + fabs(I[4]) + fabs(I[8]);
        const double m2 = I[0] * I[4] - I[1] * I[3];
        const double det = I[0] * (I[4] * I[8] - I[5] * I[7]) - I[1] * (I[3] * I[8] - I[5] * I[6]) +
                           I[2] * (I[3] * I[7] - I[4] * I[6]);
        if (fabs(I[1] - I[3]) > 1e-9 * scale || fabs(I[2] - I[6]) > 1e-9 * scale ||
            fabs(I[5] - I[7]) > 1e-9 * scale || !(I[0] > 0.0) || !(m2 > 0.0) || !(det > 0.0)) {
            return MINI_CHEETAH_N10_P_INERTIA;
        }
    }
    {
        const double *q = p + MINI_CHEETAH_N10_P_QUATERNION;
        const double nrm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (fabs(nrm - 1.0) > 1e-2) return MINI_CHEETAH_N10_P_QUATERNION;
    }
    for (i = 0; i < 4 * MINI_CHEETAH_N10_N; ++i) {
        const double c = p[MINI_CHEETAH_N10_P_CONTACTS + i];
        if (c != 0.0 && c != 1.0) return MINI_CHEETAH_N10_P_CONTACTS + i;
    }
    return -1;
}

const char *mini_cheetah_n10_status_message(int status)
{
    switch (status) {
    case MINI_CHEETAH_N10_SOLVED: return "solved";
    case MINI_CHEETAH_N10_MAX_ITER: return "max_iter";
    case MINI_CHEETAH_N10_NUMERICAL_ERROR: return "numerical_error";
    case MINI_CHEETAH_N10_INVALID_INPUT: return "invalid_input";
    default: return "unknown status";
    }
}

unsigned long mini_cheetah_n10_workspace_size(void)
{
    return (unsigned long)sizeof(mini_cheetah_n10_workspace);
}

unsigned long mini_cheetah_n10_info_size(void)
{
    return (unsigned long)sizeof(mini_cheetah_n10_info);
}

unsigned long mini_cheetah_n10_settings_size(void)
{
    return (unsigned long)sizeof(mini_cheetah_n10_settings);
}

static void zero(double *u, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        u[i] = 0.0;
    }
}

static int finish(mini_cheetah_n10_info *info, mini_cheetah_n10_info *local, int status)
{
    local->status = status;
    if (info) {
        *info = *local;
    }
    return status;
}

#ifndef MINI_CHEETAH_N10_SOLVER_ADMM
/* Map the previous update's active set onto the current stance feet. */
static void seed_active(mini_cheetah_n10_workspace *ws, int shift)
{
    int n_prev, i, n = 0, fa = 0;
    const int m = ws->qp.m;
    n_prev = mini_cheetah_n10_exact_get_active(&ws->solver, ws->act);
    for (i = 0; i < n_prev; ++i) {
        const int k_prev = ws->act[i] / MINI_CHEETAH_N10_EXACT_ROWS_PER_FOOT;
        const int row = ws->act[i] % MINI_CHEETAH_N10_EXACT_ROWS_PER_FOOT;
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
            ws->act[n++] = MINI_CHEETAH_N10_EXACT_ROWS_PER_FOOT * fa + row;
        }
    }
    mini_cheetah_n10_exact_set_active(&ws->solver, ws->act, n);
}
#endif

/* Budget used up: make every foot's force of the last iterate satisfy its rows exactly
 * (fz clamped to [0, fmax], then fx, fy to [-mu fz, mu fz]; a force exactly on a face
 * stays there), so a robot is never handed forces outside its friction pyramid. */
static void project_feet(mini_cheetah_n10_real *z, int m, mini_cheetah_n10_real mu,
                         const mini_cheetah_n10_real *fmax)
{
    int k;
    for (k = 0; k < m; ++k) {
        mini_cheetah_n10_real *f = z + 3 * k;
        mini_cheetah_n10_real lim;
        f[2] = f[2] < (mini_cheetah_n10_real)0 ? (mini_cheetah_n10_real)0
            : (f[2] > fmax[k] ? fmax[k] : f[2]);
        lim = mu * f[2];
        f[0] = f[0] < -lim ? -lim : (f[0] > lim ? lim : f[0]);
        f[1] = f[1] < -lim ? -lim : (f[1] > lim ? lim : f[1]);
    }
}

static int build(mini_cheetah_n10_workspace *ws, const double *p, int *bad)
{
    mini_cheetah_n10_condense_input in;
    const double *arg[MINI_CHEETAH_N10_MODEL_SZ_ARG + 1];
    double *res[MINI_CHEETAH_N10_MODEL_SZ_RES + MINI_CHEETAH_N10_MODEL_NOUT];
    *bad = mini_cheetah_n10_check_params(p);
    if (*bad >= 0) {
        return MINI_CHEETAH_N10_INVALID_INPUT;
    }
    arg[0] = p;
    res[0] = ws->x0;
    res[1] = ws->a_d;
    res[2] = ws->b_d;
    res[3] = ws->p1;
    res[4] = ws->p2;
    res[5] = ws->q;
    res[6] = ws->x_ref;
    if (mini_cheetah_n10_model(arg, res, ws->model_iw, ws->model_w, 0) != 0) {
        return MINI_CHEETAH_N10_NUMERICAL_ERROR;
    }
    in.x0 = ws->x0;
    in.a_d = ws->a_d;
    in.p1 = ws->p1;
    in.p2 = ws->p2;
    in.q = ws->q;
    in.x_ref = ws->x_ref;
    in.contacts = p + MINI_CHEETAH_N10_P_CONTACTS;
    in.alpha = p[MINI_CHEETAH_N10_P_ALPHA];
    in.f_max = p[MINI_CHEETAH_N10_P_F_MAX];
    in.full = 0; /* both solvers read only the upper triangle of H */
    if (mini_cheetah_n10_condense(&in, &ws->qp) != 0) {
        return MINI_CHEETAH_N10_INVALID_INPUT;
    }
#ifdef MINI_CHEETAH_N10_EXACT_RICCATI /* the stage data of H (H itself is never formed) */
    if (mini_cheetah_n10_ric_setup(&ws->ric, ws->a_d, ws->b_d, ws->q, in.alpha, ws->qp.foot,
                                   ws->qp.m) != 0) {
        /* cannot happen: mini_cheetah_n10_condense lists the feet
         * */
        return MINI_CHEETAH_N10_NUMERICAL_ERROR;
    }
#endif
    return 0;
}

int mini_cheetah_n10_build_qp(mini_cheetah_n10_workspace *ws, const double *p)
{
    int bad, status;
    if (!ws || !p) {
        return MINI_CHEETAH_N10_INVALID_INPUT;
    }
    ws->qp.m = 0;
    status = build(ws, p, &bad);
    return status;
}

int mini_cheetah_n10_get_reduced_qp(mini_cheetah_n10_workspace *ws, int *foot, double *h, double *g)
{
    const int m = ws->qp.m, nv = 3 * ws->qp.m;
    int i;
    for (i = 0; i < m && foot; ++i) {
        foot[i] = ws->qp.foot[i];
    }
#ifdef MINI_CHEETAH_N10_EXACT_RICCATI
    /* H is never formed: column j is H e_j from the stage-wise factorisation's product
     * (the solver's scratch vectors hold e_j and the column). */
    for (i = 0; i < nv && h; ++i) {
        mini_cheetah_n10_real *e = ws->solver.wp, *col = ws->solver.step;
        int j;
        for (j = 0; j < nv; ++j) {
            e[j] = (mini_cheetah_n10_real)(j == i);
        }
        mini_cheetah_n10_ric_multiply(&ws->ric, e, col);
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
static void info_reset(mini_cheetah_n10_info *loc)
{
    loc->status = MINI_CHEETAH_N10_INVALID_INPUT;
    loc->iterations = 0;
    loc->n_stance = 0;
    loc->n_active = 0;
    loc->bad_param = -1;
    loc->primal_residual = 0.0;
    loc->dual_residual = 0.0;
    loc->objective = 0.0;
}

#ifdef MINI_CHEETAH_N10_SOLVER_ADMM
/* QP solve (ADMM) of the condensed problem into ws->z; fills the solver part of *loc.
 * Returns the solver's status. */
static int solve_qp(mini_cheetah_n10_workspace *ws, const mini_cheetah_n10_settings *s, int m,
                    mini_cheetah_n10_real mu, mini_cheetah_n10_info *loc)
{
    mini_cheetah_n10_admm_settings as;
    mini_cheetah_n10_admm_info ai;
    int st;
    mini_cheetah_n10_admm_default_settings(&as);
    if (s->max_iter > 0) as.max_iter = s->max_iter;
    as.warm_start = s->warm_start && ws->prev_m == m;
    st = mini_cheetah_n10_admm_solve(&ws->solver, m, ws->qp.h, ws->qp.g, mu, ws->qp.fmax, &as,
                                     ws->z, &ai);
    loc->iterations = ai.iterations;
    loc->primal_residual = (double)ai.primal_residual;
    loc->dual_residual = (double)ai.dual_residual;
    loc->objective = (double)ai.objective;
    return st;
}
#else
/* QP solve (exact active set, warm started from the shifted previous active set) of the
 * condensed problem into ws->z; fills the solver part of *loc. Returns the solver's
 * status (MINI_CHEETAH_N10_INVALID_INPUT / _NUMERICAL_ERROR when the stage-wise factor fails). */
static int solve_qp(mini_cheetah_n10_workspace *ws, const mini_cheetah_n10_settings *s, int m,
                    mini_cheetah_n10_real mu, mini_cheetah_n10_info *loc)
{
    mini_cheetah_n10_exact_settings es;
    mini_cheetah_n10_exact_info ei;
    int st;
    mini_cheetah_n10_exact_default_settings(&es);
    if (s->max_iter > 0) es.max_iter = s->max_iter;
    mini_cheetah_n10_exact_set_feet(&ws->solver, ws->qp.foot);
    es.warm_start = 0;
    if (s->warm_start && ws->prev_m > 0) {
        seed_active(ws, s->warm_shift);
        es.warm_start = 1;
    }
#ifdef MINI_CHEETAH_N10_EXACT_RICCATI
    (void)m; /* the stage data know their feet */
    if (mini_cheetah_n10_ric_factor(&ws->ric) != 0) {
        /* finite parameters can still overflow in the model (e.g. a huge alpha or dt):
         * invalid input, as the dense build reports a non-finite H */
        mini_cheetah_n10_exact_init(&ws->solver);
        return mini_cheetah_n10_ric_finite(&ws->ric) ? MINI_CHEETAH_N10_NUMERICAL_ERROR
            : MINI_CHEETAH_N10_INVALID_INPUT;
    }
    st = mini_cheetah_n10_exact_solve_stagewise(&ws->solver, &ws->ric, ws->qp.g, mu, ws->qp.fmax,
                                                &es, ws->z,
                                    &ei);
#else
    st = mini_cheetah_n10_exact_solve(&ws->solver, m, ws->qp.h, ws->qp.g, mu, ws->qp.fmax, &es,
                                      ws->z, &ei);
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
static int output_forces(mini_cheetah_n10_workspace *ws, int st, mini_cheetah_n10_real mu,
                         double *u)
{
    const int m = ws->qp.m;
    int i;
    if (st != MINI_CHEETAH_N10_SOLVED && st != MINI_CHEETAH_N10_MAX_ITER) {
        ws->prev_m = 0;
        return st == MINI_CHEETAH_N10_INVALID_INPUT ? MINI_CHEETAH_N10_INVALID_INPUT
            : MINI_CHEETAH_N10_NUMERICAL_ERROR;
    }
    for (i = 0; i < 3 * m; ++i) {
        if (!isfinite((double)ws->z[i])) {
            zero(u, MINI_CHEETAH_N10_NU);
            ws->prev_m = 0;
            return MINI_CHEETAH_N10_NUMERICAL_ERROR;
        }
    }
    if (st == MINI_CHEETAH_N10_MAX_ITER) {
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

int mini_cheetah_n10_solve(mini_cheetah_n10_workspace *ws, const double *p,
                           const mini_cheetah_n10_settings *s, double *u,
                               mini_cheetah_n10_info *info)
{
    mini_cheetah_n10_settings defaults;
    mini_cheetah_n10_info loc;
    int i, st, m;
    mini_cheetah_n10_real mu;

    info_reset(&loc);
    if (!ws || !p || !u) {
        if (u) zero(u, MINI_CHEETAH_N10_NU);
        return finish(info, &loc, MINI_CHEETAH_N10_INVALID_INPUT);
    }
    if (!s) {
        mini_cheetah_n10_default_settings(&defaults);
        s = &defaults;
    }
    zero(u, MINI_CHEETAH_N10_NU);
    st = build(ws, p, &loc.bad_param);
    if (st != 0) {
        ws->prev_m = 0;
        return finish(info, &loc, st);
    }
    m = ws->qp.m;
    loc.n_stance = m;
    if (m == 0) { /* all feet in swing over the whole horizon: nothing to decide */
        ws->prev_m = 0;
        return finish(info, &loc, MINI_CHEETAH_N10_SOLVED);
    }
    mu = (mini_cheetah_n10_real)p[MINI_CHEETAH_N10_P_MU];
    st = solve_qp(ws, s, m, mu, &loc);
    ws->prev_m = m;
    for (i = 0; i < m; ++i) {
        ws->prev_foot[i] = ws->qp.foot[i];
    }
    return finish(info, &loc, output_forces(ws, st, mu, u));
}
