/**
 * @file mpc_clock_posix.c
 * @brief CLOCK_MONOTONIC for the runtime's clock hook (see mpc_clock_posix.h).
 */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 199309L
#endif
#include "mpc_clock_posix.h"

#include <time.h>

uint32_t mpc_clock_posix_us(void)
{
    struct timespec t;
    uint64_t us;
    if (clock_gettime(CLOCK_MONOTONIC, &t) != 0) return 0u;
    us = (uint64_t)t.tv_sec * 1000000u + (uint64_t)t.tv_nsec / 1000u;
    return (uint32_t)(us & 0xFFFFFFFFu);
}
