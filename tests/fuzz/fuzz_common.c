/**
 * @file fuzz_common.c
 * @brief Nominal parameters, byte reader and solve invariants of the fuzz targets
 *        (see fuzz_common.h).
 */
#include "fuzz_common.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FZ_UPPER(x) MPC_M_(x)

unsigned fz_u8(fz_reader *r)
{
    if (r->pos >= r->size) {
        r->pos = r->size;
        return 0u;
    }
    return (unsigned)r->data[r->pos++];
}

unsigned fz_u16(fz_reader *r)
{
    const unsigned lo = fz_u8(r);
    return lo | (fz_u8(r) << 8);
}

double fz_f64(fz_reader *r)
{
    uint64_t bits = 0;
    double v;
    int i;
    for (i = 0; i < 8; ++i) {
        bits |= (uint64_t)fz_u8(r) << (8 * i);
    }
    memcpy(&v, &bits, sizeof v);
    return v;
}

int fz_short(const fz_reader *r, size_t n)
{
    return r->size - r->pos < n;
}

void fz_nominal_params(double *p)
{
    static const double hips[4][2] = {{0.19, -0.11}, {0.19, 0.11}, {-0.19, -0.11}, {-0.19, 0.11}};
    static const double weights[12] = {0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1};
    int i, k;
    for (i = 0; i < MPC_NP; ++i) {
        p[i] = 0.0;
    }
    p[FZ_OFF(POSITION) + 2] = 0.29;
    p[FZ_OFF(QUATERNION)] = 1.0;
    for (k = 0; k < 4 * MPC_N_FEET_SETS; ++k) {
        p[FZ_OFF(FEET) + 3 * k] = hips[k % 4][0];
        p[FZ_OFF(FEET) + 3 * k + 1] = hips[k % 4][1];
        p[FZ_OFF(FEET) + 3 * k + 2] = -0.29;
    }
    for (i = 0; i < MPC_N; ++i) {
        p[FZ_OFF(REFERENCE) + 12 * i + 5] = 0.29;
    }
    for (i = 0; i < 4 * MPC_N; ++i) {
        p[FZ_OFF(CONTACTS) + i] = 1.0;
    }
    p[FZ_OFF(MASS)] = 9.0;
    p[FZ_OFF(INERTIA)] = 0.07;
    p[FZ_OFF(INERTIA) + 4] = 0.26;
    p[FZ_OFF(INERTIA) + 8] = 0.242;
    p[FZ_OFF(MU)] = 0.4;
    p[FZ_OFF(F_MAX)] = 120.0;
    for (i = 0; i < 12; ++i) {
        p[FZ_OFF(WEIGHTS) + i] = weights[i];
    }
    p[FZ_OFF(ALPHA)] = 4e-5;
    p[FZ_OFF(GRAVITY)] = 9.81;
    p[FZ_OFF(DT)] = 0.026;
}

static void fz_fail(const char *what, int index, double value)
{
    fprintf(stderr, "fuzz invariant violated: %s (index %d, value %.17g)\n", what, index, value);
    abort();
}

/* Largest violation of the 5 (ADMM) / 6 (exact) rows of one stance foot, in the unit
 * the solver's tolerance is stated in; *az gets max |a_i^T f| of the ADMM rows. */
static double fz_foot_violation(const double *f, double mu, double fmax, double *az)
{
    const double c = 1.0 / mu;
    const double rows[4] = {f[2] + c * f[0], f[2] - c * f[0], f[2] + c * f[1], f[2] - c * f[1]};
    double worst = 0.0, a = fabs(f[2]);
    int r;
#ifdef FZ_ADMM
    for (r = 0; r < 4; ++r) {
        worst = -rows[r] > worst ? -rows[r] : worst;
        a = fabs(rows[r]) > a ? fabs(rows[r]) : a;
    }
#else
    /* distance to the face fz + c fx = 0, written without c (mu = 1e-200 overflows c^2) */
    const double rows_mu[4] = {mu * f[2] + f[0], mu * f[2] - f[0], mu * f[2] + f[1], mu * f[2] - f[1]};
    const double scale = 1.0 / sqrt(1.0 + mu * mu);
    (void)rows;
    for (r = 0; r < 4; ++r) {
        const double v = -rows_mu[r] * scale;
        worst = v > worst ? v : worst;
    }
#endif
    worst = -f[2] > worst ? -f[2] : worst;
    worst = f[2] - fmax > worst ? f[2] - fmax : worst;
    *az = a;
    return worst;
}

#ifdef FZ_ADMM
/* white-box: the ADMM tolerances come from the solver's own default settings, which the
 * public header does not declare (they live in the folder's internal header) */
#include MPC_STR_(MPC_CAT_(MPC_PROBLEM, _internal).h)
#endif

static double fz_tolerance(double fmax, double az_norm)
{
#ifdef FZ_ADMM
    MPC_P_(admm_settings) s;
    MPC_P_(admm_default_settings)(&s);
    (void)fmax;
    /* the solver evaluates in its precision: allow the re-evaluation's rounding */
    return (double)s.eps_abs + (double)s.eps_rel * az_norm + 1e-12 * (1.0 + az_norm);
#else
    const double eps = (double)FZ_UPPER(EPS);
    (void)az_norm;
    return 10.0 * (double)FZ_UPPER(EXACT_TOL_PRIMAL_DEFAULT) + 100.0 * eps * (fmax > 1.0 ? fmax : 1.0);
#endif
}

void fz_check_solve(int status, const double *p, const double *u, double primal_residual)
{
    const double mu = p[FZ_OFF(MU)], fmax = p[FZ_OFF(F_MAX)];
    double worst = 0.0, az_norm = 0.0;
    int i, k, worst_k = -1;
    if (status < 0 || status > 4) fz_fail("status out of range", 0, (double)status);
    for (i = 0; i < MPC_NU; ++i) {
        if (!isfinite(u[i])) fz_fail("non-finite force", i, u[i]);
        if ((status == 2 || status == 3) && u[i] != 0.0) fz_fail("error status with a non-zero force", i, u[i]);
    }
    for (k = 0; k < 4 * MPC_N; ++k) {
        const double *f = u + 3 * k;
        double az, v;
        if (p[FZ_OFF(CONTACTS) + k] == 0.0) {
            if (f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0) fz_fail("swing foot with a force", k, f[2]);
            continue;
        }
        if (status == 1) { /* budget used up: the projected iterate keeps every row */
            const double t = 1e-9 * (fmax > 1.0 ? fmax : 1.0);
            if (!(f[2] >= -t && f[2] <= fmax + t)) fz_fail("max_iter force outside [0, f_max]", k, f[2]);
            if (!(fabs(f[0]) <= mu * f[2] + t && fabs(f[1]) <= mu * f[2] + t)) {
                fz_fail("max_iter force outside the friction pyramid", k, f[0]);
            }
        }
        if (status != 0) continue;
        v = fz_foot_violation(f, mu, fmax, &az);
        az_norm = az > az_norm ? az : az_norm;
        if (!(v <= worst)) { /* NaN counts as the worst */
            worst = v;
            worst_k = k;
        }
    }
    if (status == 0) {
        if (!isfinite(primal_residual)) fz_fail("solved with a non-finite residual", -1, primal_residual);
        const double tol = fz_tolerance(fmax, az_norm);
        if (!isfinite(tol) || !(worst <= tol)) fz_fail("solved with a constraint violated", worst_k, worst);
    }
}
