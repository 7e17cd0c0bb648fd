/* Sections of the Cortex-M images (src/mcu); the machine's script defines FLASH and RAM and
 * includes this one. The stack grows down from the top of RAM; there is no heap. */
ENTRY(rtd_mcu_reset)
SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    .data : {
        __data_start = .;
        *(.data*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);
    .bss (NOLOAD) : {
        __bss_start = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM
    __stack_top = ORIGIN(RAM) + LENGTH(RAM);
    __stack_limit = __bss_end;
    ASSERT(__stack_top - __bss_end >= 4096, "less than 4 KB left for the stack")
}
