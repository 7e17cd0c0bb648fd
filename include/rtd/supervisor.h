/*
 * rtd/supervisor.h - the safety state machine of the control loop.
 *
 * States (faults-and-safety.md):
 *   INIT       no torque. Every drive is polled with exit-motor-mode frames (a drive answers
 *              every frame) until every joint has been fresh for `fresh_needed` periods in a
 *              row (rows 23, 25); then one period of enter-motor-mode frames and RUN.
 *   RUN        the controller runs; its torque ramps in from gravity compensation over
 *              `ramp_s` (ramp goes 0 -> 1). A period with a missing joint holds the previous
 *              command (row 1); `miss_stop` missing periods in a row stop (row 2).
 *   SOFT_STOP  controlled stop: gravity compensation plus damping (stop category 2). Latched.
 *   DISABLED   exit motor mode on every drive, every period. Latched.
 *
 * Faults latch: the state never goes back towards RUN without an explicit reset, which is
 * honoured only in SOFT_STOP and DISABLED and returns to INIT (so 10 fresh periods and a new
 * ramp-in follow). Severity only grows: a disable fault in SOFT_STOP disables; a stop fault in
 * DISABLED changes nothing but its latched bit. In INIT no torque flows, so a fault there
 * disables.
 *
 * The supervisor is pure bookkeeping on events the control step has judged (rtd/ctl.h); it
 * reads no clock and touches no bus. Memory: the caller's rtd_sup_t. O(1). Not reentrant per
 * object; one object per loop.
 */
#ifndef RTD_SUPERVISOR_H
#define RTD_SUPERVISOR_H

#include <stdint.h>

#include "rtd/real.h"

typedef enum {
    RTD_SUP_INIT = 0,
    RTD_SUP_RUN = 1,
    RTD_SUP_SOFT_STOP = 2,
    RTD_SUP_DISABLED = 3
} rtd_sup_state_t;

/* Latched fault causes (bits of rtd_sup_t.faults); the row of the fault table in brackets. */
#define RTD_FAULT_MISSING      0x0001u /* [2,4,6,8] replies missing miss_stop periods in a row: stop */
#define RTD_FAULT_SILENT       0x0002u /* [3] replies missing miss_disable periods in a row: disable */
#define RTD_FAULT_NONFINITE    0x0004u /* [11] a non-finite torque from the controller: stop */
#define RTD_FAULT_POSITION     0x0008u /* [14] a joint beyond its position limit + margin: stop */
#define RTD_FAULT_VELOCITY     0x0010u /* [15] a joint well beyond its velocity limit: stop */
#define RTD_FAULT_DRIVE        0x0020u /* [16] a drive reports an error code: stop */
#define RTD_FAULT_OVERTEMP     0x0040u /* [16] a drive at or over its temperature limit: stop */
#define RTD_FAULT_TX           0x0080u /* [18] transmit refused txfail_stop periods in a row: stop */
#define RTD_FAULT_TX_LONG      0x0100u /* [18] transmit refused txfail_disable periods: disable */
#define RTD_FAULT_LINK_DOWN    0x0200u /* [19] interface down: disable */
#define RTD_FAULT_BUS_OFF      0x0400u /* [20] bus-off: disable */
#define RTD_FAULT_OVERRUN      0x0800u /* [21] overrun_stop overrunning periods in a row: stop */
#define RTD_FAULT_STOP_REQ     0x1000u /* an operator's stop request: stop */
#define RTD_FAULT_DISABLE_REQ  0x2000u /* an operator's disable request: disable */
/*
 * Every fault once, with its short name: the one list that rtd_sup_fault_name, RTD_FAULT__ALL and
 * tools/rtd-plot (which reads this header) take their names and bits from. A new fault gets its
 * bit above and its line here; tests/test_supervisor.c checks that the list covers the bits.
 */
#define RTD_FAULT_LIST(X)                                                                          \
    X(RTD_FAULT_MISSING, "missing")                                                                \
    X(RTD_FAULT_SILENT, "silent")                                                                  \
    X(RTD_FAULT_NONFINITE, "nonfinite")                                                            \
    X(RTD_FAULT_POSITION, "position")                                                              \
    X(RTD_FAULT_VELOCITY, "velocity")                                                              \
    X(RTD_FAULT_DRIVE, "drive")                                                                    \
    X(RTD_FAULT_OVERTEMP, "overtemp")                                                              \
    X(RTD_FAULT_TX, "tx")                                                                          \
    X(RTD_FAULT_TX_LONG, "tx_long")                                                                \
    X(RTD_FAULT_LINK_DOWN, "link_down")                                                            \
    X(RTD_FAULT_BUS_OFF, "bus_off")                                                                \
    X(RTD_FAULT_OVERRUN, "overrun")                                                                \
    X(RTD_FAULT_STOP_REQ, "stop_request")                                                          \
    X(RTD_FAULT_DISABLE_REQ, "disable_request")
#define RTD_FAULT_OR_(bit, name) | (bit)
#define RTD_FAULT__ALL (0u RTD_FAULT_LIST(RTD_FAULT_OR_)) /* every bit of the list */
#define RTD_FAULT__DISABLING   (RTD_FAULT_SILENT | RTD_FAULT_TX_LONG | RTD_FAULT_LINK_DOWN | \
                                RTD_FAULT_BUS_OFF | RTD_FAULT_DISABLE_REQ)

/* The numbers of the fault table (defaults for 1 kHz in rtd_sup_params_default). */
typedef struct {
    uint16_t miss_stop;      /* missing periods in a row that stop (3); fewer are held */
    uint16_t miss_disable;   /* missing periods in a row that disable (20) */
    uint16_t fresh_needed;   /* fresh periods in a row before motor mode is entered (10) */
    uint16_t txfail_stop;    /* refused-transmit periods in a row that stop (3) */
    uint16_t txfail_disable; /* ... that disable (20) */
    uint16_t overrun_stop;   /* overrunning periods in a row that stop (3) */
    rtd_real_t ramp_s;       /* ramp-in time from gravity compensation to the controller, s (1) */
} rtd_sup_params_t;

/* What the control step judged this period. Flags are 0 or 1. */
typedef struct {
    uint8_t all_fresh;     /* every joint's state is fresh and plausible */
    uint8_t tx_refused;    /* the previous period's send was (partly) refused */
    uint8_t link_down;     /* the interface is down */
    uint8_t bus_off;       /* the controller reports bus-off */
    uint8_t overrun;       /* this period started late (true dt >= overrun_ratio T) */
    uint8_t drive_fault;   /* a fresh reply carries a drive error code */
    uint8_t over_temp;     /* a fresh reply is at or over the temperature limit */
    uint8_t pos_fault;     /* a fresh position beyond its limit by more than the margin */
    uint8_t vel_fault;     /* a fresh velocity well beyond its limit */
    uint8_t reset;         /* operator: reset (honoured in SOFT_STOP and DISABLED) */
    uint8_t stop;          /* operator: controlled stop */
    uint8_t disable;       /* operator: disable */
} rtd_sup_events_t;

typedef struct {
    rtd_sup_state_t state;
    uint32_t faults;        /* latched RTD_FAULT_* bits since the last reset */
    uint32_t first_fault;   /* the bits raised in the period that left RUN (or INIT), 0 if none:
                             * several when one period raised several (position and velocity) */
    uint16_t consec_miss;   /* periods in a row with a joint missing */
    uint16_t consec_tx;     /* periods in a row with a refused transmit */
    uint16_t consec_overrun;
    uint16_t fresh_run;     /* periods in a row with every joint fresh (INIT) */
    uint8_t hold;           /* RUN: this period repeats the previous command */
    uint8_t entering;       /* this period sends enter-motor-mode frames */
    rtd_real_t ramp;        /* RUN: 0 = gravity compensation only .. 1 = controller only */
    uint32_t transitions;   /* state changes, for the diagnostics */
    uint32_t resets;        /* honoured resets */
    uint32_t resets_refused;/* reset requests outside SOFT_STOP / DISABLED */
} rtd_sup_t;

/* The fault table's numbers at 1 kHz. */
rtd_sup_params_t rtd_sup_params_default(void);

/* Start in INIT with nothing latched. */
void rtd_sup_init(rtd_sup_t *s);

/* One period: apply the events, then set state, hold, entering and ramp for this period.
 * dt: the true time since the previous period, s (for the ramp). */
void rtd_sup_step(rtd_sup_t *s, const rtd_sup_params_t *p, const rtd_sup_events_t *ev, rtd_real_t dt);

/* Latch a fault found after rtd_sup_step in the same period (a non-finite torque): moves to
 * SOFT_STOP or DISABLED by the fault's severity, at once. */
void rtd_sup_raise(rtd_sup_t *s, uint32_t fault);

/* "INIT", "RUN", "SOFT_STOP", "DISABLED". */
const char *rtd_sup_state_name(rtd_sup_state_t state);
/* A fault bit's short name ("missing", "silent", ...); "none" for 0, "?" for others. */
const char *rtd_sup_fault_name(uint32_t fault);

#endif /* RTD_SUPERVISOR_H */
