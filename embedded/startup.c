/**
 * @file startup.c
 * @brief Vector table and reset handler of the MPS2 harness (Cortex-M4F / M7): enables
 *        the FPU, copies .data, zeroes .bss, paints the stack, calls main, exits QEMU.
 */
#include <stdint.h>

#include "board.h"

extern uint32_t __data_load, __data_start, __data_end; /* linker script */
extern uint32_t __bss_start, __bss_end;
extern uint32_t __stack_bottom, __stack_top;

int main(void);
void reset_handler(void);
void fault_handler(void);

#define CPACR (*(volatile uint32_t *)0xE000ED88u)
#define STACK_PAINT 0xA5A5A5A5u

/** The vector table: initial stack pointer, then 15 system exception handlers. */
typedef struct vector_table {
    uint32_t *initial_sp;
    void (*handler[15])(void);
} vector_table;

const vector_table emb_vectors __attribute__((section(".vectors"), used)) = {
    &__stack_top,
    {reset_handler, fault_handler, fault_handler, fault_handler, fault_handler, fault_handler, 0, 0, 0, 0,
     fault_handler, fault_handler, 0, fault_handler, fault_handler},
};

void fault_handler(void)
{
    board_puts("FAULT\n");
    board_exit(0);
}

void reset_handler(void)
{
    uint32_t *dst;
    const uint32_t *src;
    uint32_t sp;
    CPACR |= 0xFu << 20; /* CP10, CP11 full access: the FPU */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    for (src = &__data_load, dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
    for (dst = &__bss_start; dst < &__bss_end;) *dst++ = 0u;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (dst = &__stack_bottom; (uintptr_t)dst + 64u < sp;) *dst++ = STACK_PAINT;
    board_exit(main() == 0);
}
