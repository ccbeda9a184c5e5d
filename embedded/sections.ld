/* Output sections of the MPS2 harness; included by mps2_an386.ld / mps2_an500.ld,
   which define the FLASH (code, read-only data) and RAM regions and STACK_SIZE.
   The compiled-in case table gets its own section (.cases) so that the sizes of the
   solver build (.text, .rodata, .data, .bss) do not include it. */
ENTRY(reset_handler)

SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > FLASH
    .text : { *(.text*) *(.glue_7*) *(.vfp11_veneer) } > FLASH
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
    .cases : { *emb_cases*.o(.rodata*) } > FLASH
    .rodata : { *(.rodata*) . = ALIGN(4); } > FLASH
    .data : {
        __data_start = .;
        *(.data*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);
    .bss (NOLOAD) : {
        __bss_start = .;
        *(.bss*) *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM
    .stack (NOLOAD) : {
        . = ALIGN(8);
        __stack_bottom = .;
        . += STACK_SIZE;
        __stack_top = .;
    } > RAM
    /DISCARD/ : { *(.init) *(.fini) }
}
