/* mps2-an500 (Cortex-M7): ZBT SSRAM1 at 0 holds code and constants (the board's
   "flash"), ZBT SSRAM2/3 at 0x20000000 the data. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 4M
}
STACK_SIZE = 0x10000;
INCLUDE sections.ld
