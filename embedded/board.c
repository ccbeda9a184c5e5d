/**
 * @file board.c
 * @brief Semihosting, timer and stack helpers of the MPS2 harness (see board.h).
 */
#include "board.h"

#define SYS_WRITE0 0x04
#define SYS_EXIT 0x18
#define ADP_STOPPED_APPLICATION_EXIT 0x20026
#define ADP_STOPPED_RUNTIME_ERROR 0x20023

#define TIMER0_BASE 0x40000000u
#define TIMER_CTRL (*(volatile uint32_t *)(TIMER0_BASE + 0x00u))
#define TIMER_VALUE (*(volatile uint32_t *)(TIMER0_BASE + 0x04u))
#define TIMER_RELOAD (*(volatile uint32_t *)(TIMER0_BASE + 0x08u))

#define STACK_PAINT 0xA5A5A5A5u
#define TICKS_PER_US 25u /* the MPS2 board clock, 25 MHz */

static uint32_t g_clock_last = 0xFFFFFFFFu; /* timer value at the last board_clock_us */
static uint32_t g_clock_rem;                /* ticks not yet counted as a whole microsecond */
static uint32_t g_clock_us;                 /* microseconds so far, modulo 2^32 */

extern uint32_t __stack_bottom; /* linker script: lowest stack word */
extern uint32_t __stack_top;    /* linker script: initial stack pointer */

static int semihost(int op, const void *arg)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void board_puts(const char *s) { (void)semihost(SYS_WRITE0, s); }

void board_exit(int ok)
{
    /* 32-bit ARM semihosting: r1 holds the reason code itself */
    const uintptr_t reason = ok ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUNTIME_ERROR;
    for (;;) (void)semihost(SYS_EXIT, (const void *)reason);
}

void board_timer_start(void)
{
    TIMER_CTRL = 0u;
    TIMER_RELOAD = 0xFFFFFFFFu;
    TIMER_VALUE = 0xFFFFFFFFu;
    TIMER_CTRL = 1u; /* enable, board clock, no interrupt */
    g_clock_last = 0xFFFFFFFFu;
    g_clock_rem = g_clock_us = 0u;
}

uint32_t board_timer_now(void) { return TIMER_VALUE; }

uint32_t board_clock_us(void)
{
    const uint32_t now = TIMER_VALUE;
    const uint32_t ticks = g_clock_last - now; /* down counter; right across one reload */
    g_clock_last = now;
    g_clock_rem += ticks % TICKS_PER_US;
    g_clock_us += ticks / TICKS_PER_US + g_clock_rem / TICKS_PER_US;
    g_clock_rem %= TICKS_PER_US;
    return g_clock_us;
}

void board_spin(uint32_t n)
{
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

uint32_t board_stack_used(void)
{
    const uint32_t *p = &__stack_bottom;
    while (p < &__stack_top && *p == STACK_PAINT) ++p;
    return (uint32_t)((uintptr_t)&__stack_top - (uintptr_t)p);
}

uint32_t board_stack_size(void) { return (uint32_t)((uintptr_t)&__stack_top - (uintptr_t)&__stack_bottom); }
