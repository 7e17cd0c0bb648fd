/*
 * src/mcu - the bare-metal Cortex-M platform layer (as src/linux is the POSIX one): reset
 * handler and vector table, linker scripts per QEMU machine, and ARM semihosting for output and
 * the exit status. Used by the test and measurement images of `make mcu` / `make test`; the
 * core itself needs none of it. No heap, no C library beyond memcpy/memset (and, in the float
 * builds, what the core calls: sqrtf, sinf, cosf).
 *
 * Semihosting works only under a debugger or an emulator (QEMU: -semihosting-config
 * enable=on,target=native); on a bare chip the bkpt instruction would fault.
 */
#ifndef RTD_MCU_H
#define RTD_MCU_H

#include <stdint.h>

/* Semihosting SYS_WRITE0: a NUL-terminated string to the host (QEMU: its stderr). */
void rtd_mcu_puts(const char *s);
/* Unsigned and signed decimal, and a double with `decimals` digits after the point. */
void rtd_mcu_putu(uint32_t v);
void rtd_mcu_puti(int32_t v);
void rtd_mcu_putd(double v, int decimals);
/* SYS_EXIT_EXTENDED: end the program with this status (QEMU exits with it). Never returns. */
__attribute__((noreturn)) void rtd_mcu_exit(int status);
/* The stack pointer now. */
uintptr_t rtd_mcu_sp(void);

#endif
