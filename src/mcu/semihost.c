/* ARM semihosting (bkpt 0xab; r0 operation, r1 argument) and a little number formatting, so
 * that the images need no printf (newlib's allocates). */
#include "mcu.h"

static int semihost(const int op, const void *arg)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void rtd_mcu_puts(const char *s) { (void)semihost(0x04, s); }

void rtd_mcu_putu(uint32_t v)
{
    char buf[12];
    int k = (int)sizeof buf - 1;
    buf[k] = 0;
    do {
        buf[--k] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v != 0 && k > 0);
    rtd_mcu_puts(&buf[k]);
}

void rtd_mcu_puti(const int32_t v)
{
    if (v < 0) {
        rtd_mcu_puts("-");
        rtd_mcu_putu((uint32_t)0 - (uint32_t)v);
    } else {
        rtd_mcu_putu((uint32_t)v);
    }
}

void rtd_mcu_putd(double v, const int decimals)
{
    if (!(v == v)) {
        rtd_mcu_puts("nan");
        return;
    }
    if (v < 0) {
        rtd_mcu_puts("-");
        v = -v;
    }
    if (v > 4e9) {
        rtd_mcu_puts("big");
        return;
    }
    double scale = 1;
    for (int k = 0; k < decimals; k++) {
        scale *= 10;
    }
    const double r = v * scale + 0.5;
    const uint32_t whole = (uint32_t)(r / scale);
    uint32_t frac = (uint32_t)(r - (double)whole * scale);
    rtd_mcu_putu(whole);
    if (decimals > 0) {
        char buf[12];
        buf[decimals] = 0;
        for (int k = decimals - 1; k >= 0; k--) {
            buf[k] = (char)('0' + frac % 10u);
            frac /= 10u;
        }
        rtd_mcu_puts(".");
        rtd_mcu_puts(buf);
    }
}

void rtd_mcu_exit(const int status)
{
    const uint32_t block[2] = { 0x20026u, (uint32_t)status }; /* ADP_Stopped_ApplicationExit */
    (void)semihost(0x20, block);
    for (;;) {
    }
}

uintptr_t rtd_mcu_sp(void)
{
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}
