/**
 * @file fuzz_common.h
 * @brief Shared pieces of the libFuzzer targets (tests/fuzz/): a nominal parameter
 *        vector, a little-endian byte reader and the invariants every solve must keep.
 *
 * Built with -DMPC_PROBLEM=<name> -DMPC_PROBLEM_UPPER=<NAME> and the problem's folder
 * and runtime/ on the include path (the runtime header names the problem's symbols).
 * A violated invariant prints one line to stderr and calls abort(), which libFuzzer
 * (and the replay driver) reports as a crash with the input that caused it.
 */
#ifndef FUZZ_COMMON_H
#define FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "mpc_runtime.h"

/** Offset of parameter NAME in the problem's parameter vector. */
#define FZ_OFF(name) MPC_M_(MPC_CAT_(P_, name))

/** @brief Reads bytes of a fuzz input front to back; past the end everything reads 0. */
typedef struct fz_reader {
    const uint8_t *data; /**< input */
    size_t size;         /**< its length */
    size_t pos;          /**< bytes consumed */
} fz_reader;

/** @brief Next byte (0 past the end). */
unsigned fz_u8(fz_reader *r);
/** @brief Next 2 bytes, little endian. */
unsigned fz_u16(fz_reader *r);
/** @brief Next 8 bytes as an IEEE double (any bit pattern: NaN, inf, subnormal). */
double fz_f64(fz_reader *r);
/** @brief 1 when fewer than @p n bytes are left. */
int fz_short(const fz_reader *r, size_t n);

/** @brief A standing Mini Cheetah: MIT robot and cost numbers, all feet in stance,
 *         reference = the current pose. */
void fz_nominal_params(double *p);

/**
 * @brief Checks one solve's outcome; abort()s on a violation. @p status is what the
 *        problem's _solve returned, @p p the parameters it solved, @p u its forces
 *        (MPC_NU), @p primal_residual the info it reported.
 *
 * Invariants: the status is one of the documented values; every force is finite;
 * invalid input and numerical error give all-zero forces; swing feet get exactly 0;
 * and `solved` means every constraint row of every stance foot holds within the
 * tolerance the problem header states (exact solver: as a Euclidean distance,
 * 10 tol_primal + 100 eps max(1, f_max); ADMM: eps_abs + eps_rel ||A z||_inf on the
 * rows as ADMM writes them), with a finite reported residual; `max_iter` forces keep
 * 0 <= fz <= f_max and |fx|, |fy| <= mu fz to 1e-9 max(1, f_max).
 */
void fz_check_solve(int status, const double *p, const double *u, double primal_residual);

#endif /* FUZZ_COMMON_H */
