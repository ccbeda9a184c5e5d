/**
 * @file mpc_clock_posix.h
 * @brief A clock for mpc_set_clock() on hosted POSIX systems (Linux, macOS): not for
 *        microcontroller builds, which give the runtime a hardware timer instead.
 *
 * Problem-independent: link mpc_clock_posix.c once, whatever number of problems.
 */
#ifndef MPC_CLOCK_POSIX_H
#define MPC_CLOCK_POSIX_H

#include <stdint.h>

/**
 * @brief CLOCK_MONOTONIC in whole microseconds, modulo 2^32 (wraps every ~71 minutes;
 *        the runtime's differences are wrap-safe). Matches ::mpc_clock_us_fn.
 */
uint32_t mpc_clock_posix_us(void);

#endif /* MPC_CLOCK_POSIX_H */
