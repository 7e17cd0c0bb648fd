/*
 * rtd/err.h - the core's error codes: of the model's check and of the MIT codec's joint table.
 *
 * 0 is success, every failure is a negative code with a one-line text for humans
 * (rtd_err_str). Hot-path functions (dynamics, a control step) have no failure modes on
 * validated input and return nothing. Thread safety: rtd_err_str is pure.
 *
 * rtd_err_t is an int, not an enum: a platform adds codes of its own in a block the core leaves
 * free (the Linux layer's CAN sockets and LCM: rtd/linux/err.h, -32 and below), and an
 * interface of the core (rtd/transport.h) hands them on unchanged.
 */
#ifndef RTD_ERR_H
#define RTD_ERR_H

#if defined(__GNUC__)
#define RTD_MUST_USE __attribute__((warn_unused_result))
#else
#define RTD_MUST_USE
#endif

/*
 * Every code once, with its value and its text: X(NAME, VALUE, TEXT). The enum below and
 * rtd_err_str (src/core/model.c) are generated from this list; a new code is one line here.
 * The model's codes come first (to RTD_E__COUNT_NEG, exclusive), then the codec's.
 */
#define RTD_ERR_LIST(X) \
    X(RTD_E_ARG, -1, "invalid argument") \
    X(RTD_E_TOO_MANY_LINKS, -2, "link count is zero, above RTD_MODEL_MAX_N or above what the workspace holds") \
    X(RTD_E_PARENT, -3, "parent index is not below the link's own index") \
    X(RTD_E_JOINT_TYPE, -4, "joint type is neither revolute nor prismatic") \
    X(RTD_E_MASS, -5, "mass is negative") \
    X(RTD_E_INERTIA, -6, "inertia tensor is not positive semi-definite") \
    X(RTD_E_TRIANGLE, -7, "principal moments of inertia violate the triangle inequality") \
    X(RTD_E_LIMITS, -8, "limits out of order (need q_min <= q_soft_min <= q_soft_max <= q_max, qd_max >= 0, tau_max >= 0)") \
    X(RTD_E_ROTATION, -9, "fixed rotation is not orthonormal with determinant +1") \
    X(RTD_E_TOOL, -10, "tool frame is fixed to a link that does not exist") \
    X(RTD_E_NOT_FINITE, -11, "a parameter is not finite") \
    X(RTD_E_FRICTION, -12, "armature, damping or Coulomb friction is negative, or coulomb_v is not positive") \
    X(RTD_E_MASSLESS, -13, "a joint moves no mass, inertia or armature (singular mass matrix)") \
    X(RTD_E_URDF, -14, "the URDF file cannot be read as a robot") \
    X(RTD_E_DERIVED, -15, "derived constants (h = m com, J, perm) disagree with mass, com, inertia or E: regenerate the table, or call rtd_link_derive") \
    /* the MIT codec's joint table (rtd/mit.h): a block of its own */ \
    X(RTD_E_CAN_CONFIG, -30, "invalid CAN joint configuration (ids, bus, reply length, sign or ranges)") \
    X(RTD_E_CAN_BUS_LOAD, -31, "a CAN bus would be loaded above its configured limit")

typedef int rtd_err_t;
enum {
    RTD_OK = 0,
#define RTD_ERR_ENUM_(name, value, text) name = value,
    RTD_ERR_LIST(RTD_ERR_ENUM_)
#undef RTD_ERR_ENUM_
    RTD_E__COUNT_NEG = -16 /* one below the model's last code */
};

/* One line, no trailing newline, never NULL; "unknown error" for a code not in the list (a
 * platform's: rtd_linux_err_str knows those too). */
const char *rtd_err_str(int err);

#endif /* RTD_ERR_H */
