/*
 * rtd/err.h - error codes of set-up, configuration and I/O calls.
 *
 * 0 is success, every failure is a negative code with a one-line text for humans
 * (rtd_err_str). Hot-path functions (dynamics, a control step) have no failure modes on
 * validated input and return nothing. Thread safety: rtd_err_str is pure.
 */
#ifndef RTD_ERR_H
#define RTD_ERR_H

#if defined(__GNUC__)
#define RTD_MUST_USE __attribute__((warn_unused_result))
#else
#define RTD_MUST_USE
#endif

typedef enum {
    RTD_OK = 0,
    RTD_E_ARG = -1,             /* a null pointer or an argument out of its domain */
    RTD_E_TOO_MANY_LINKS = -2,  /* more links than RTD_MODEL_MAX_N (or than a workspace holds), or none */
    RTD_E_PARENT = -3,          /* parent index not below the link's own index */
    RTD_E_JOINT_TYPE = -4,      /* joint type not revolute or prismatic */
    RTD_E_MASS = -5,            /* mass negative (a non-finite one is RTD_E_NOT_FINITE) */
    RTD_E_INERTIA = -6,         /* inertia not positive semi-definite */
    RTD_E_TRIANGLE = -7,        /* principal moments violate the triangle inequality */
    RTD_E_LIMITS = -8,          /* a lower limit above its upper limit, or a negative bound */
    RTD_E_ROTATION = -9,        /* a fixed rotation that is not orthonormal with det +1 */
    RTD_E_TOOL = -10,           /* tool frame on a link that does not exist */
    RTD_E_NOT_FINITE = -11,     /* a parameter is NaN or infinite */
    RTD_E_FRICTION = -12,       /* negative armature, damping or Coulomb friction; coulomb_v <= 0 */
    RTD_E_MASSLESS = -13,       /* a joint that moves no mass, inertia or armature */
    RTD_E_URDF = -14,           /* a URDF file that cannot be read as a robot (rtd/urdf.h) */
    RTD_E_DERIVED = -15,        /* a link's derived constants (h, J, perm) disagree with its data */
    RTD_E__COUNT_NEG = -16,
    /* CAN (rtd/mit.h, rtd/can.h): a block of its own, so other modules can append above. */
    RTD_E_CAN_CONFIG = -30,     /* a CAN joint or bus configuration is invalid */
    RTD_E_CAN_BUS_LOAD = -31,   /* a bus would carry more than the configured load limit */
    RTD_E_CAN_NO_CAN = -32,     /* the kernel has no CAN (EAFNOSUPPORT, EPROTONOSUPPORT) */
    RTD_E_CAN_NO_IFACE = -33,   /* no such CAN interface (ENODEV), or its name is too long */
    RTD_E_CAN_DOWN = -34,       /* the interface is down (ENETDOWN) */
    RTD_E_CAN_TX_FULL = -35,    /* the transmit queue is full (ENOBUFS): frame dropped */
    RTD_E_CAN_AGAIN = -36,      /* the socket would block (EAGAIN): frame dropped */
    RTD_E_CAN_PERM = -37,       /* not permitted (EPERM, EACCES) */
    RTD_E_CAN_FRAME = -38,      /* the kernel refused the frame (EINVAL: length, flags) */
    RTD_E_CAN_FILTER = -39,     /* more receive ids than the filter holds */
    RTD_E_CAN_RESOURCE = -40,   /* out of descriptors or kernel memory (EMFILE, ENFILE, ENOMEM) */
    RTD_E_CAN_IO = -41,         /* any other socket error, or a short read or write */
    /* LCM (rtd/lcmio.h): messages in from LCM and the LCM transport. */
    RTD_E_LCM_DECODE = -50,     /* a message that does not decode (truncated or malformed) */
    RTD_E_LCM_FINGERPRINT = -51,/* a message of another type or type version (fingerprint) */
    RTD_E_LCM_SIZE = -52,       /* wrong joint or waypoint count, or bytes past the message */
    RTD_E_LCM_MODE = -53,       /* an unknown mode in a mode command */
    RTD_E_LCM_INIT = -54,       /* LCM could not be opened (URL, multicast route) or subscribed */
    RTD_E_LCM_THREAD = -55,     /* a thread could not be started */
    RTD_E_LCM_PUBLISH = -56,    /* a publish or send failed (message dropped) */
    RTD_E_LCM_STALE = -57       /* a message not newer than the last accepted one (seq, utime) */
} rtd_err_t;

/* One line, no trailing newline, never NULL. */
const char *rtd_err_str(int err);

#endif /* RTD_ERR_H */
