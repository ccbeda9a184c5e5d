/**
 * @file fuzz_solve.c
 * @brief libFuzzer target: arbitrary bytes as the parameter vector of the generated
 *        problem's one-call update (<problem>_solve), exact or ADMM build.
 *
 * Input: byte 0 = flags (bits 0-1: solves - 1 on the same workspace, so warm starts
 * and repeated huge states are covered; bits 2-3 unused; bit 4: warm start; bits 5-7: iteration
 * budget from {default, 1, 2, 3, 5, 10, 50, 1000}); byte 1 = mode (bit 0: raw, bit 1:
 * warm shift 1 instead of 0). Raw: the remaining bytes, 8 per double, overwrite the
 * parameter vector from its first entry (the rest keeps the nominal standing case).
 * Else records of 11 bytes (offset u16 mod NP, op u8, value f64) edit the nominal
 * case: op 0 sets the entry, 1 scales it, 2 adds to it, 3 flips a contact.
 * Every solve's outcome is checked by fz_check_solve() (fuzz_common.h).
 */
#include "fuzz_common.h"

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static MPC_P_(workspace) fz_ws;

static void fz_edit(fz_reader *r, double *p, unsigned mode)
{
    if (mode & 1u) {
        int i;
        for (i = 0; i < MPC_NP && !fz_short(r, 8); ++i) {
            p[i] = fz_f64(r);
        }
        return;
    }
    while (!fz_short(r, 11)) {
        const int off = (int)(fz_u16(r) % (unsigned)MPC_NP);
        const unsigned op = fz_u8(r) % 4u;
        const double v = fz_f64(r);
        if (op == 0u) {
            p[off] = v;
        } else if (op == 1u) {
            p[off] *= v;
        } else if (op == 2u) {
            p[off] += v;
        } else {
            const int c = FZ_OFF(CONTACTS) + off % (4 * MPC_N);
            p[c] = p[c] == 0.0 ? 1.0 : 0.0;
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const int budgets[8] = {0, 1, 2, 3, 5, 10, 50, 1000};
    static double p[MPC_NP], u[MPC_NU];
    fz_reader r;
    MPC_P_(settings) s;
    MPC_P_(info) info;
    unsigned flags, mode;
    int n, k;
    r.data = data;
    r.size = size;
    r.pos = 0;
    flags = fz_u8(&r);
    mode = fz_u8(&r);
    fz_nominal_params(p);
    fz_edit(&r, p, mode);
    MPC_P_(default_settings)(&s);
    s.max_iter = budgets[flags >> 5];
    s.warm_start = (int)((flags >> 4) & 1u);
    s.warm_shift = (int)((mode >> 1) & 1u);
    MPC_P_(init)(&fz_ws);
    n = 1 + (int)(flags & 3u);
    for (k = 0; k < n; ++k) {
        const int st = MPC_P_(solve)(&fz_ws, p, &s, u, &info);
        if (st != info.status) {
            fz_check_solve(-1, p, u, 0.0); /* returned and reported status differ */
        }
        fz_check_solve(st, p, u, info.primal_residual);
    }
    return 0;
}
