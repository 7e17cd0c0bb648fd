/* bench-load.h - the machine's load, printed with every real-time figure (tools/bench-ctl,
 * tools/bench-sim): these machines are shared, and a figure means little without it. */
#ifndef RTD_BENCH_LOAD_H
#define RTD_BENCH_LOAD_H

#include <stdio.h>

/* The 1, 5 and 15 minute load averages as /proc/loadavg gives them ("?" where it cannot be read). */
static inline const char *rtd_bench_loadavg(void)
{
    static char buf[64];
    FILE *f = fopen("/proc/loadavg", "r");
    double a = 0, b = 0, c = 0;
    if (!f || fscanf(f, "%lf %lf %lf", &a, &b, &c) != 3) {
        if (f) fclose(f);
        return "?";
    }
    fclose(f);
    snprintf(buf, sizeof buf, "%.2f %.2f %.2f", a, b, c);
    return buf;
}

#endif
