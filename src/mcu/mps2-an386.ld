/* QEMU mps2-an386: Cortex-M4F, code memory at 0 (4 MB), SRAM at 0x20000000 (4 MB; 256 KB used). */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
    RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}
INCLUDE sections.ld
