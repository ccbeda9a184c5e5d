/**
 * @file board.h
 * @brief Bare-metal support for the QEMU MPS2 boards (mps2-an386 Cortex-M4,
 *        mps2-an500 Cortex-M7): semihosting output and exit, and the CMSDK APB
 *        timer 0 as a free-running down counter (25 MHz board clock).
 *
 * Nothing here allocates; output goes through semihosting SYS_WRITE0, so QEMU must run
 * with `-semihosting-config enable=on,target=native`.
 */
#ifndef EMB_BOARD_H
#define EMB_BOARD_H

#include <stdint.h>

/** @brief Writes the NUL-terminated string @p s to the host's stdout (semihosting). */
void board_puts(const char *s);

/** @brief Ends the emulation: exit status 0 if @p ok, else 1 (semihosting SYS_EXIT). */
void board_exit(int ok);

/** @brief Starts timer 0 counting down from 0xFFFFFFFF at the board clock, no interrupt. */
void board_timer_start(void);

/** @brief Current value of timer 0 (counts down; elapsed ticks = earlier - later). */
uint32_t board_timer_now(void);

/**
 * @brief Microseconds since board_timer_start() from timer 0, modulo 2^32: the runtime's
 *        clock hook (mpc_set_clock, ::mpc_clock_us_fn). Call it at least once every 2^32
 *        ticks (171 s at 25 MHz) so that no timer wrap is missed.
 */
uint32_t board_clock_us(void);

/** @brief Runs a loop of exactly 2 n + 1 Thumb instructions (n >= 1): calibrates the timer. */
void board_spin(uint32_t n);

/** @brief Deepest stack use so far in bytes (the stack is painted at reset). */
uint32_t board_stack_used(void);

/** @brief Stack size reserved by the linker script in bytes. */
uint32_t board_stack_size(void);

#endif /* EMB_BOARD_H */
