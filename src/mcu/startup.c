/* Reset handler and vector table for the Cortex-M images: copy .data, zero .bss, enable the FPU
 * in hard-float builds (before any float instruction), run main, exit with its status through
 * semihosting. Any fault ends the run with status 3 and a message, so a crash fails a test
 * instead of hanging it (the run also sits under a timeout). */
#include <stdint.h>

#include "mcu.h"

extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[], __stack_top[];
int main(void);
void rtd_mcu_reset(void);

static void fault(void)
{
    rtd_mcu_puts("mcu: fault (hard fault, NMI or an unexpected exception)\n");
    rtd_mcu_exit(3);
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))(uintptr_t)__stack_top, rtd_mcu_reset, fault, fault, fault, fault, fault, 0, 0, 0, 0,
    fault, fault, 0, fault, fault,
};

void rtd_mcu_reset(void)
{
    /* volatile: keep gcc from turning these loops into memcpy/memset calls before .data exists */
    volatile uint32_t *dst = __data_start;
    const uint32_t *src = __data_load;
    while (dst < __data_end) {
        *dst++ = *src++;
    }
    for (dst = __bss_start; dst < __bss_end;) {
        *dst++ = 0;
    }
#if defined(__ARM_FP)
    volatile uint32_t *const CPACR = (volatile uint32_t *)0xE000ED88u;
    *CPACR |= 0xFu << 20; /* CP10 and CP11: full access */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
    rtd_mcu_exit(main());
}
